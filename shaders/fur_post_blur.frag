#version 330 core
// fur_post_blur.frag: one axis of a separable Gaussian blur.
//
// Defines:
//   POST_MAX_TAPS  size of the one-sided weight arrays (largest half-width)
//   POST_PASS      1: first axis (reads the display-encoded source);
//                  2: second axis (reads the pass-1 intermediate, writes
//                  the display-encoded result)
//   POST_LINEAR    1: blur in linear light (decode each source tap in pass
//                  1, keep the intermediate linear, encode in pass 2), as
//                  the supersampled reference averages; 0: blur the
//                  display-encoded values as they are (the report's blur)
//   POST_TAPS      the kernel's half-width: the loops are unrolled for it
//   POST_EDGES     0: mode 'full'. 1: mode 'edges': pass 1 also dilates the
//                  edge mark along its axis (second output), pass 2
//                  finishes the mask and adds the blurred fur under the
//                  sharp one beyond the outline (fringe(), furscene/render/post.py)
//
// Weights come from the CPU (furscene.render.post.gaussian_weights), normalised
// over the 2 POST_TAPS + 1 taps. Each tap is its own texelFetch, not the
// bilinear two-taps-per-fetch trick: a NaN texel must be seen alone to be
// left out.

#include "fur_post_pars_fragment.glsl"

uniform sampler2D u_color;   // this axis' input (source or intermediate)
uniform int u_axis;          // 0: along x, 1: along y
uniform float u_weights[POST_MAX_TAPS + 1];  // weight of offsets +-k
#if POST_LINEAR
uniform float u_gamma;
#endif

#if POST_EDGES
uniform sampler2D u_mask;    // pass 1: edge mark (0/1); pass 2: pass-1 mask
uniform float u_profile[POST_MAX_TAPS + 1];  // mask falloff at offset |k|
#if POST_PASS == 2
uniform sampler2D u_sharp;   // the unblurred source
uniform sampler2D u_depth;   // its window depth, 1.0 = background
uniform vec4 u_background;   // the clear colour, linear RGB (or as is) + alpha
#endif
#endif

#ifndef POST_TAPS
#error "POST_TAPS missing: build the blur's defines with furscene.render.variant.post_defines"
#endif

layout(location = 0) out vec4 o_color;
#if POST_EDGES && POST_PASS == 1
layout(location = 1) out float o_mask;
#endif

vec4 blur_axis(ivec2 p, ivec2 dir, ivec2 size)
{
    vec4 acc = vec4(0.0);
    float wsum = 0.0;
    for (int k = -POST_TAPS; k <= POST_TAPS; ++k) {
        vec4 c = post_fetch(u_color, p + k * dir, size);
        float w = u_weights[abs(k)];
        // a NaN or inf texel is left out and the rest renormalised, so it
        // cannot spread beyond its own pixel
        if (post_finite(c)) {
#if POST_LINEAR && POST_PASS == 1
            c = post_linear(c, u_gamma);
#endif
            acc += w * c;
            wsum += w;
        }
    }
    return wsum > 0.0 ? acc / wsum : vec4(0.0);
}

#if POST_EDGES
// max_k mask(p + k dir) * profile(|k|); done along both axes this is the
// largest edge mark within the (2 taps + 1)^2 square, times the product
// of the two axes' falloffs
float dilate_axis(ivec2 p, ivec2 dir, ivec2 size)
{
    float m = 0.0;
    for (int k = -POST_TAPS; k <= POST_TAPS; ++k) {
        m = max(m, post_fetch(u_mask, p + k * dir, size).r * u_profile[abs(k)]);
    }
    return m;
}
#endif

#if POST_EDGES && POST_PASS == 2
// The fringe beyond the outline: the blurred fur is added under the sharp
// one with weight w. Colours are "object over background", c = P + (1 - a) B
// with P premultiplied. When the background is not opaque the image holds
// the coverage a, and the sum of the two coverages is capped at 1 with the
// colour scaled alike, so the colour stays a mix of the two images' colours.
// An opaque background hides a: the result is kept between the sharp and
// the blurred pixel, which an uncapped add would overshoot (a bright or
// dark ring at the outline).
vec4 fringe(vec4 s, vec4 b, float w)
{
    vec4 B = u_background;
    if (B.a < 1.0) {
        float as = clamp((s.a - B.a) / (1.0 - B.a), 0.0, 1.0);
        float ab = clamp((b.a - B.a) / (1.0 - B.a), 0.0, 1.0);
        vec3 P = s.rgb - (1.0 - as) * B.rgb + w * (b.rgb - (1.0 - ab) * B.rgb);
        float a = as + w * ab;
        float k = max(a, 1.0);
        P /= k;
        a /= k;
        return vec4(P + (1.0 - a) * B.rgb, a + (1.0 - a) * B.a);
    }
    return clamp(s + w * (b - B), min(s, b), max(s, b));
}
#endif

void main()
{
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 size = textureSize(u_color, 0);
    ivec2 dir = u_axis == 0 ? ivec2(1, 0) : ivec2(0, 1);
#if POST_PASS == 1
    o_color = blur_axis(p, dir, size);
#if POST_EDGES
    o_mask = dilate_axis(p, dir, size);
#endif
#elif !POST_EDGES
#if POST_LINEAR
    o_color = post_display(blur_axis(p, dir, size), u_gamma);
#else
    o_color = blur_axis(p, dir, size);
#endif
#else
    vec4 sharp = post_sanitize(texelFetch(u_sharp, p, 0));
    // only background pixels (no skin) near the outline change; the object
    // and everything out of reach of its outline is the input, bit for bit
    float w = texelFetch(u_depth, p, 0).r >= 1.0 ? dilate_axis(p, dir, size) : 0.0;
    if (w <= 0.0) {
        o_color = sharp;
    } else {
        vec4 blurred = blur_axis(p, dir, size);
#if POST_LINEAR
        o_color = post_display(fringe(post_linear(sharp, u_gamma), blurred, w), u_gamma);
#else
        o_color = fringe(sharp, blurred, w);
#endif
    }
#endif
}
