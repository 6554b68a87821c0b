// fur_function_pars.glsl: the report's procedural fur function and its
// gradient, in normalised form.
//
// The report: value = |sin(2 f s) + sin(f t)|,
//             threshold = (2 / sqrt(f)) * (layer - 1) / N,
//             alpha = smoothstep(threshold, softness * threshold, value / sqrt(f)).
// Dividing value / sqrt(f) and both edges by the same positive 2 / sqrt(f)
// leaves smoothstep unchanged, so with x = value / 2 in [0, 1] and the
// layer's normalised height h = (layer - 1) / N:
//             alpha = smoothstep(h, softness * h, x).
// This is the same function, without sqrt(f) in the arithmetic.

#include "fur_domain_pars.glsl"

uniform float u_frequency;   // f: strand density
uniform float u_softness;    // hair edge softness (report: 1.4), >= 1

#ifdef FUR_STRANDS
// the strand pattern (pattern='strands'), beside the report's function
#include "fur_strands_pars.glsl"
#endif

struct FurValue {
    float x;       // value / 2, in [0, 1]; the same on every layer
    vec2 grad;     // d x / d(s, t) divided by f: in [-1, 1], zoom independent
};

// The fur function over texture coordinates st (already jittered) with the
// local frequency f.
FurValue fur_value_uv(vec2 st, float f)
{
    float a = 2.0 * f * st.x;
    float b = f * st.y;
    float S = sin(a) + sin(b);
    float sgn = S >= 0.0 ? 1.0 : -1.0;
    FurValue r;
    r.x = 0.5 * abs(S);
    // d|S|/ds = sgn * 2 f cos(a); d|S|/dt = sgn * f cos(b); then / 2 and / f
    r.grad = sgn * vec2(cos(a), 0.5 * cos(b));
    return r;
}

// Solid (3-D) fur for meshes without texture coordinates: the same kind of
// function over the object-space base position q (in bounding radii), so it
// has no seam and no pole. a = f / pi gives the same hair spacing as the UV
// function on a sphere of radius 1 (whose UVs span 2 pi by pi).
struct FurValue3 {
    float x;
    vec3 grad;     // d x / d q divided by a
};

FurValue3 fur_value_solid(vec3 q, float f)
{
    float a = f / FUR_PI;
    vec3 p = a * fur_domain_point(q);   // off the axes: fur_domain_pars.glsl
    float S = sin(p.x) + sin(p.y) + sin(p.z);
    float sgn = S >= 0.0 ? 1.0 : -1.0;
    FurValue3 r;
    r.x = abs(S) / 3.0;
    r.grad = fur_domain_back(sgn * cos(p) / 3.0);
    return r;
}

// Alpha of the shell at normalised height h for a fur value x.
// h = 0 (the report's layer 1) has threshold 0: defined as opaque skin.
float fur_alpha(float x, float h)
{
    return safe_smoothstep(h, u_softness * h, x);
}

#ifdef FUR_AA
// Analytic anti-aliasing (the report's open problem). When a hair shrinks
// below a pixel, the pixel shows the average of the fur over the hair
// pattern; the shells then take per-layer alphas that reproduce that
// average exactly (computed on the CPU, furmath.layer_alphas: one hair runs
// through all layers, so it is not each layer's mean coverage). The blend
// weight comes from the fur phase's change per pixel: a sinusoid of w
// radians per pixel keeps exp(-(0.6 w)^2 / 2) of its amplitude through a
// Gaussian pixel filter (sigma 0.6 px: constants.AA_FILTER_SIGMA).
//
// Parallax decides which average: seen straight on, a pixel's layers cut
// the same hairs (row 0: furmath.layer_alphas); seen obliquely, each layer
// is shifted by up to L tan(theta) and cuts other hairs, so the layers are
// unrelated (row 1: their mean coverage). rho in [0, 1] moves between them.
uniform sampler2D u_coverage;   // (N x 2) averaged alphas: row 0 related, row 1 unrelated layers

float fur_aa_weight(float phase_per_pixel)
{
    return 1.0 - exp(-FUR_AA_PHASE_DAMPING * phase_per_pixel * phase_per_pixel);
}

float fur_mean_alpha(float h, int layers, float rho)
{
    int k = clamp(int(h * float(layers) + 0.5), 0, layers - 1);
    return mix(texelFetch(u_coverage, ivec2(k, 0), 0).r, texelFetch(u_coverage, ivec2(k, 1), 0).r, rho);
}
#endif
