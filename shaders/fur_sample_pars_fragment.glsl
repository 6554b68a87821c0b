// fur_sample_pars_fragment.glsl: one fur sample, the fur model both fur
// fragment stages call: fur_shell.frag once per layer (one shell instance),
// fur_march.frag once per layer its ray crosses. Per sample: the pattern
// (the report's function or the strands) and its lean, the coverage
// (anti-aliasing, volume opacity, the maps), and once per fragment the
// shading inputs (normal, lean variance, the strand's direction) and the
// shaded, display-encoded colour.
//
// Mirrored function for function by furscene.fur.sample (numpy); the probe
// tests/glsl/fur_probe_sample.vert compares the two (tests/test_fur_sample.py).
// Nothing here takes a screen derivative: the callers take dFdx/dFdy and
// pass them in, so every function runs in any stage (the probe is a
// vertex shader).
//
// Defines read here: FUR_STRANDS, FUR_SOLID, FUR_NOISE, FUR_AA,
// FUR_TILT_ANALYTIC / FUR_TILT_DERIVATIVES, FUR_VOLUME, FUR_LENGTH_MAP,
// FUR_DENSITY_MAP, FUR_UNDERCOAT, FUR_KAJIYA_KAY, FUR_DEPTH (the strands' deep shadow), FUR_SKINNED /
// FUR_DEFORMED, and FUR_LIGHT_VERTEX (the shells only, not the march nor the probe: the strands' smooth
// lighting terms from the shell vertices, fur_shell.vert).

#include "fur_function_pars.glsl"
#include "fur_lighting_pars_fragment.glsl"
#ifdef FUR_NOISE
#include "fur_noise_pars_fragment.glsl"
#endif
#if defined(FUR_LENGTH_MAP) || defined(FUR_DENSITY_MAP)
#include "fur_maps_pars_fragment.glsl"
#endif
#if !defined(FUR_HAIR_SPACING) || !defined(FUR_STRANDS)
#define fur_spacing_dither(frag, h)
#endif
#if defined(FUR_UV_POLES) && defined(FUR_STRANDS) && !defined(FUR_SOLID)
#include "fur_poles_pars_fragment.glsl"
#else
#define fur_pole_dither(frag, h)
#endif

FUR_PLACED mat3 u_normal_matrix;  // inverse transpose of the model's 3x3
FUR_PLACED mat4 u_model;          // object to world (solid fur's directions)
uniform mat4 u_model_inv;      // world to object
uniform float u_tilt;          // how far the normal leans along the hair gradient
uniform vec3 u_obj_center;     // object-space centre (solid fur)
uniform float u_obj_radius;    // object-space bounding radius (solid fur)
uniform int u_layers;
FUR_PLACED float u_length;        // fur length, world
FUR_PLACED float u_radius_world;  // bounding radius, world
#include "fur_pose_pars_fragment.glsl"

struct FurSample {
    float alpha;   // coverage at this point and height
    vec3 lean;     // report: the value's gradient / f in world space (tangential);
                   // strands: the rounded strand normal's sideways part (world)
    float x;       // report: the fur value in [0, 1] (strands: 0)
    float under;   // the undercoat's share of alpha (0 without FUR_UNDERCOAT)
};

// ------------------------------------------------------------ the pattern

// The report's alpha for value x at height h: a strand the length map
// shortens ends below h.
float fur_report_alpha(float x, float h)
{
#ifdef FUR_LENGTH_MAP
    return fur_length_alpha(x, h);
#else
    return fur_alpha(x, h);
#endif
}

// The strands' height at layer height h: the length map shortens every
// strand here to a fraction of the fur length, its taper squeezed below it,
// nothing above (1: past the tips).
float fur_strand_height(float h)
{
#ifdef FUR_LENGTH_MAP
    return h < v_fur_map.x ? h / v_fur_map.x : 1.0;
#else
    return h;
#endif
}

// The noise's jitter of the pattern point and the local frequency (no
// noise, or the strands: the point and f unchanged).
vec2 fur_jitter_uv(vec2 st, float f, out float f_local)
{
#if defined(FUR_NOISE) && !defined(FUR_STRANDS)
    return noise_jitter_uv(st, f, f_local);
#else
    f_local = f;
    return st;
#endif
}

vec3 fur_jitter_solid(vec3 q, vec3 n, float f, out float f_local)
{
#if defined(FUR_NOISE) && !defined(FUR_STRANDS)
    return noise_jitter_solid(q, fur_rest_normal(n), f, f_local);
#else
    f_local = f;
    return q;
#endif
}

// The height a sample takes in the pattern at layer height h: the
// strands' (fur_strand_height) or h (the report's alpha takes the length
// map itself).
float fur_pattern_height(float h)
{
#ifdef FUR_STRANDS
    return fur_strand_height(h);
#else
    return h;
#endif
}

#ifdef FUR_STRANDS
// the strands at uv st and strand height h (fur_strand_height), footprint:
// the pixel's size in cells; T, B: the world tangent frame
FurSample fur_sample_uv(vec2 st, float f, float h, float footprint, vec3 T, vec3 B)
{
#ifdef FUR_HAIR_SPACING
    FurStrand fs = fur_strand_uv_spaced(st, h, footprint);   // the spacing follows the local hair scale
#elif defined(FUR_UV_POLES)
    FurStrand fs = fur_strand_poles(fur_pole_lattice(st, footprint), h);   // a lat-long layout's poles
#else
    FurStrand fs = fur_strand_uv(st, h, footprint);
#endif
    return FurSample(fs.alpha, fs.side.x * T + fs.side.y * B, 0.0, fs.under);
}

// the strands at object-space point q (bounding radii) with the lattice
// frame's normal n_lat, the world frame T, B, n
FurSample fur_sample_solid(vec3 q, vec3 n_lat, float f, float h, float footprint, vec3 T, vec3 B, vec3 n)
{
#ifdef FUR_HAIR_SPACING
    FurStrand fs = fur_strand_solid_spaced(fur_domain_point(q), n_lat, h, footprint);
#else
    FurStrand fs = fur_strand_solid(fur_domain_point(q), n_lat, h, footprint);
#endif
    vec3 side = fur_obj_to_world(fur_domain_back(fs.side), T, B, n);
    side -= n * dot(n, side);
    side *= length(fs.side) / max(length(side), 1e-30);
    return FurSample(fs.alpha, side, 0.0, fs.under);
}
#else
// the report's function at uv st (jittered: fur_jitter_uv) with local
// frequency f, at height h
FurSample fur_sample_uv(vec2 st, float f, float h, float footprint, vec3 T, vec3 B)
{
    FurValue fv = fur_value_uv(st, f);
    return FurSample(fur_report_alpha(fv.x, h), fv.grad.x * T + fv.grad.y * B, fv.x, 0.0);
}

// ... at object-space point q (jittered: fur_jitter_solid); a gradient maps
// to world space by the inverse transpose, keeping its size
FurSample fur_sample_solid(vec3 q, vec3 n_lat, float f, float h, float footprint, vec3 T, vec3 B, vec3 n)
{
    FurValue3 fv = fur_value_solid(q, f);
    vec3 gw = fur_grad_to_world(fv.grad, T, B, n);
    gw *= length(fv.grad) / max(length(gw), 1e-30);
    return FurSample(fur_report_alpha(fv.x, h), gw - n * dot(n, gw), fv.x, 0.0);
}
#endif

// ------------------------------------------------------------ filtering and coverage

// The strands' footprint: the pixel's size in lattice cells, from the
// screen derivatives of uv (ux = dFdx, uy = dFdy) or of q (bounding radii).
float fur_footprint_uv(vec2 ux, vec2 uy)
{
#if defined(FUR_UV_POLES) && defined(FUR_STRANDS)
    g_fur_duv = vec4(ux, uy);      // the pole's cap takes its own footprint
#endif
#ifdef FUR_STRANDS
    return max(length(ux * u_strand_cells), length(uy * u_strand_cells));
#else
    return 0.0;
#endif
}

float fur_footprint_solid(vec3 qx, vec3 qy)
{
#ifdef FUR_STRANDS
    return u_strand_scale * max(length(qx), length(qy));
#else
    return 0.0;
#endif
}

// World length per unit of uv, from the screen derivatives of the world
// position (px, py) and uv (ux, uy): the larger of the two directions'.
float fur_uv_scale(vec3 px, vec3 py, vec2 ux, vec2 uy)
{
    return max(length(py) / max(length(uy), 1e-30), length(px) / max(length(ux), 1e-30));
}

// A world displacement d on the surface -> uv, from the screen derivatives.
// The determinant's test is relative: the same at any scale of the object
// (the derivatives' squares may be far below 1e-30).
vec2 fur_world_to_uv(vec3 d, vec3 px, vec3 py, vec2 ux, vec2 uy)
{
    float g11 = dot(px, px), g12 = dot(px, py), g22 = dot(py, py);
    float det = g11 * g22 - g12 * g12;
    vec2 c = det > 1e-6 * g11 * g22 && det > 0.0
           ? vec2(g22 * dot(px, d) - g12 * dot(py, d), g11 * dot(py, d) - g12 * dot(px, d)) / det : vec2(0.0);
    return ux * c.x + uy * c.y;
}

// Per fragment: how the samples are filtered and their path through the fur.
struct FurFilter {
    float aa;        // analytic AA's weight towards the averaged fur (0: none)
    float rho;       // parallax: 0 the layers cut the same hairs, 1 unrelated ones
    float cos_path;  // |n.v| of the path through a layer (volume opacity), floored by the caller
};

#ifdef FUR_AA
// the weight of the averaged fur for the phase change per pixel of the
// fastest-varying term: from the derivatives of the (jittered) uv or q
float fur_aa_uv(vec2 ux, vec2 uy, float f)
{
    return fur_aa_weight(max(2.0 * f * length(vec2(ux.x, uy.x)), f * length(vec2(ux.y, uy.y))));
}

float fur_aa_solid(vec3 qx, vec3 qy, float f)
{
    float a_ = f / FUR_PI;
    return fur_aa_weight(a_ * max(length(qx), length(qy)));
}

// the hair period along the surface (world): uv from the world length per
// unit of uv (fur_uv_scale), solid from the bounding radius
float fur_period_uv(float f, float per_uv)
{
    return 2.0 * FUR_PI / f * per_uv;
}

float fur_period_solid(float f)
{
    return 2.0 * FUR_PI * FUR_PI / f * u_radius_world;
}

// parallax across the fur height, in hair periods, for a view at |n.v| = cos_v
float fur_parallax(float cos_v, float period)
{
    float shift = u_length * sqrt(max(1.0 - cos_v * cos_v, 0.0)) / cos_v;
    return clamp(shift / max(period, 1e-30), 0.0, 1.0);
}
#endif

// |n.v| of the view direction v (either way) for the parallax, bounded at grazing angles
float fur_view_cos(vec3 v, vec3 n)
{
    return clamp(abs(dot(v, n)), 1e-3, 1.0);
}

// |n.v| of the view direction v (either way) for a layer's path, bounded at grazing angles
float fur_path_cos(vec3 v, vec3 n)
{
    return max(abs(dot(v, n)), FUR_VOLUME_MIN_COS);
}

// volume rendering's opacity correction: the report's alpha holds for a
// path of one reference spacing L/30 along the normal; a layer's path is
// (L/N) / cos_path
float fur_volume_alpha(float a, float cos_path)
{
    return 1.0 - exp2(log2(max(1.0 - a, 1e-6)) * (float(FUR_REPORT_LAYERS) / float(u_layers)) / cos_path);
}

// A sample's alpha at layer height h after the filter (AA's average), the
// volume correction and the density map.
float fur_coverage(float a, float h, FurFilter flt)
{
#ifdef FUR_AA
    a = mix(a, fur_mean_alpha(h, u_layers, flt.rho), flt.aa);
#endif
#ifdef FUR_VOLUME
    a = fur_volume_alpha(a, flt.cos_path);
#endif
#if defined(FUR_LENGTH_MAP) || defined(FUR_DENSITY_MAP)
    a *= fur_map_coverage();      // the density map
#endif
    return a;
}

// ------------------------------------------------------------ the shading inputs

struct FurShading {
    vec3 normal;      // the shading normal
    float lean_var;   // the spread of sub-pixel hairs' normals (widens the highlight)
};

// The shading normal for the surface normal n and a sample's lean: the
// strands' rounded normal, or the normal leaning away from the hair's
// centre (where x peaks). With AA, sub-pixel hairs average out to the
// surface normal, and their spread of normals E|grad|^2 (FUR_LEAN_VAR_UV,
// FUR_LEAN_VAR_SOLID) widens the highlight instead.
FurShading fur_shading(vec3 n, vec3 lean, float aa)
{
    FurShading s;
    s.lean_var = 0.0;
#ifdef FUR_STRANDS
    s.normal = safe_normalize(fur_strand_normal(n, lean), n);
#elif defined(FUR_TILT_ANALYTIC) || defined(FUR_TILT_DERIVATIVES)
  #ifdef FUR_AA
    lean *= 1.0 - aa;
    #ifdef FUR_SOLID
    s.lean_var = aa * u_tilt * u_tilt * FUR_LEAN_VAR_SOLID;
    #else
    s.lean_var = aa * u_tilt * u_tilt * FUR_LEAN_VAR_UV;
    #endif
  #endif
    s.normal = safe_normalize(n - u_tilt * lean, n);
#else
    s.normal = n;
#endif
    return s;
}

// The strand's direction at height h: the normal n bent by the wind (bend:
// its tangential direction xyz and tip angle w).
vec3 fur_hair_direction(vec3 n, vec4 bend, float h)
{
    float th = bend.w * h;
    return safe_normalize(cos(th) * n + sin(th) * bend.xyz, n);
}

// The shaded colour at world point pos and height h, display-encoded as
// pyrender's (so fur and plain meshes share a framebuffer), clamped to
// [0, 1]; n: the skin's normal, under: the undercoat's share.
vec3 fur_shade_sample(FurShading s, vec3 n, vec4 bend, vec3 pos, float h, float under)
{
#if defined(FUR_STRANDS) && FUR_N_LIGHTS > 0
    fur_skin_normal = n;
#endif
#if defined(FUR_KAJIYA_KAY) && defined(FUR_LIGHT_VERTEX)
    vec3 c = fur_shade_hair_lit(s.normal, h);   // the shells: the smooth part from their vertices
#elif defined(FUR_KAJIYA_KAY)
    vec3 c = fur_shade_hair(s.normal, fur_hair_direction(n, bend, h), pos, h);
#else
    vec3 c = fur_shade(s.normal, pos, h, s.lean_var);
#endif
#ifdef FUR_UNDERCOAT
    c *= mix(1.0, u_under_color, under);   // the undercoat's colour factor
#endif
    c += fur_emission();   // the asset's glow, unlit (FUR_EMISSIVE)
    return clamp(pow(max(c, vec3(0.0)), vec3(1.0 / FUR_DISPLAY_GAMMA)), 0.0, 1.0);
}
