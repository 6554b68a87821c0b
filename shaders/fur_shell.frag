#version 330 core
// fur_shell.frag: one layer of shells (an instance of the instanced draw, a
// layer node, or a fin's fragment): the fur sample at the layer's height
// (fur_sample_pars_fragment.glsl: the pattern, its coverage and its
// shading), lit once.
//
// Its own: the layer's height and the skin's and fins' cases, the screen
// derivatives the sample takes, the strands' jittered layer heights, the
// report's derivative tilt and the bent hairs' kept thickness. Defines:
// the sample's, plus FUR_SKIN (opaque layer 0), FUR_FIN (the fins'
// fragments), FUR_TILT_DERIVATIVES (the lean from dFdx/dFdy of the fur
// value), FUR_CONSERVE, FUR_JITTER (strands: each shell fragment samples a
// random point of its slab along the view ray, so layers show no slices).

#include "fur_common.glsl"
#include "fur_sample_pars_fragment.glsl"
#if defined(FUR_CONSERVE) && !defined(FUR_SKIN) && !defined(FUR_FIN)
#include "fur_conserve_pars_fragment.glsl"
#endif
#if defined(FUR_JITTER) && !defined(FUR_SKIN) && !defined(FUR_FIN)
#define FUR_JITTER_HERE 1
#include "fur_strand_pars.glsl"
#endif

in vec3 v_world_pos;
in vec3 v_normal;
in vec3 v_tangent;
in vec3 v_binormal;
in vec2 v_uv;
in vec3 v_obj_pos;
in vec4 v_bend;                // the strand's tangential wind direction (xyz) and tip angle (w)
#if defined(FUR_STRANDS) && (defined(FUR_VOLUME) || defined(FUR_JITTER)) && !defined(FUR_FIN)
#define FUR_VIEW_COS_VERTEX 1
in float v_view_cos;           // |n.v| at the vertices (the strands: it varies smoothly)
#endif
#if defined(FUR_STRANDS) && defined(FUR_JITTER_HERE)
in vec3 v_jitter;              // jittered heights: the root's shift per unit of the drop (fur_shell.vert)
#endif
#ifdef FUR_FIN
in float v_h;        // the fin runs from the skin (0) to the tips (1)
in float v_fade;     // 0 where the edge faces the camera
#else
flat in float v_h;
#endif

out vec4 frag_color;

#ifdef FUR_JITTER_HERE
// a share in [0, 1) per pixel and layer (lowbias32 of the pixel and the height)
float fur_layer_jitter(vec2 frag, float h)
{
    uvec2 p = uvec2(frag);
    return fur_byte(fur_hash((p.x * FUR_CELL_KEY_X) ^ (p.y * FUR_CELL_KEY_Y) ^ (uint(h * 4096.0) * FUR_CELL_KEY_Z)), 1);
}
#endif

void main()
{
    fur_color_prefetch();   // the asset's texture, in uniform control flow
    vec3 n = safe_normalize(v_normal, vec3(0.0, 0.0, 1.0));
    vec3 T = safe_normalize(v_tangent, vec3(1.0, 0.0, 0.0));
    vec3 B = safe_normalize(v_binormal, vec3(0.0, 1.0, 0.0));
    vec3 vdir = safe_normalize(u_cam_pos - v_world_pos, n);
    float f = u_frequency;

    // the sample's height in the pattern (the skin's is its own)
#ifdef FUR_SKIN
    float h_s = v_h;
#else
    float h_s = fur_pattern_height(v_h);
#endif
#ifdef FUR_JITTER_HERE
    // Jittered layer heights: this fragment stands for its slab, the ray from
    // its shell down to the next one below; it samples the strands at a point
    // of that ray a random share u of the slab down (per pixel and layer), so
    // the layers' discrete heights show as fine noise, not as slices. The
    // point's root: the ray's lateral drift plus the strand's own bend between
    // the two heights (the lower part of a bent strand sits back along it).
    // (the strands: the shift per unit of the drop is the vertices', v_jitter, to second order in it)
    float dz = fur_layer_jitter(gl_FragCoord.xy, v_h) / float(max(u_layers, 1));
    float h_low = max(v_h - dz, 0.0);
  #ifdef FUR_STRANDS
    vec3 to_root = dz * v_jitter;
  #else
    float cv = max(abs(dot(vdir, n)), FUR_JITTER_MIN_COS);
    vec2 b_top = bend_offsets(v_bend.w, v_h), b_low = bend_offsets(v_bend.w, h_low);
    vec3 to_root = -(vdir - n * dot(vdir, n)) * (u_length * (b_top.x - b_low.x) / cv)
                 + (u_length * (b_top.y - b_low.y)) * v_bend.xyz;
  #endif
    h_s = fur_pattern_height(h_low);   // on the shortened strand: past its tip above it
#endif

    fur_spacing_dither(gl_FragCoord.xy, v_h);   // which of two octaves the local spacing samples
    fur_pole_dither(gl_FragCoord.xy, v_h);      // which lattice a lat-long layout's pole samples
    float f_s;   // the local frequency (the noise varies it)
#ifdef FUR_SOLID
    vec3 q = (v_obj_pos - u_obj_center) / max(u_obj_radius, 1e-30);
    float footprint = fur_footprint_solid(dFdx(q), dFdy(q));
  #ifdef FUR_JITTER_HERE
    #ifdef FUR_POSED
    q += fur_world_to_obj(to_root, T, B, n) / max(u_obj_radius, 1e-30);   // the root's shift, object space
    #else
    q += (to_root * u_normal_matrix) / max(u_obj_radius, 1e-30);   // inverse(M) to_root: object space
    #endif
  #endif
    q = fur_jitter_solid(q, n, f, f_s);
    FurSample s = fur_sample_solid(q, fur_domain_point(fur_obj_normal(n)), f_s, h_s, footprint, T, B, n);
  #ifdef FUR_AA
    float aa = fur_aa_solid(dFdx(q), dFdy(q), f_s);
    float period = fur_period_solid(f_s);
  #endif
#else
    vec2 st = v_uv;
    float footprint = fur_footprint_uv(dFdx(st), dFdy(st));
  #ifdef FUR_JITTER_HERE
    st += fur_world_to_uv(to_root, dFdx(v_world_pos), dFdy(v_world_pos), dFdx(v_uv), dFdy(v_uv));
  #endif
    st = fur_jitter_uv(st, f, f_s);
    FurSample s = fur_sample_uv(st, f_s, h_s, footprint, T, B);
  #ifdef FUR_AA
    float aa = fur_aa_uv(dFdx(st), dFdy(st), f_s);
    float period = fur_period_uv(f_s, fur_uv_scale(dFdx(v_world_pos), dFdy(v_world_pos), dFdx(v_uv), dFdy(v_uv)));
  #endif
#endif
#ifdef FUR_TILT_DERIVATIVES
    // the report's way: screen-space derivatives of the continuous value
    s.lean = dFdx(s.x) * T + dFdy(s.x) * B;
#endif

#ifdef FUR_VIEW_COS_VERTEX
    FurFilter flt = FurFilter(0.0, 0.0, max(v_view_cos, FUR_VOLUME_MIN_COS));   // fur_path_cos, from the vertices
#else
    FurFilter flt = FurFilter(0.0, 0.0, fur_path_cos(vdir, n));
#endif
#ifdef FUR_AA
    flt.aa = aa;
    flt.rho = fur_parallax(fur_view_cos(vdir, n), period);
#endif
#ifdef FUR_SKIN
    float alpha = 1.0;
#else
  #ifdef FUR_FIN
    // the side view of the hairs: the pattern cut along the edge, with the
    // skin's own layer (h < 1/N) left to the skin
    float alpha = v_h * float(u_layers) < 1.0 ? 0.0 : s.alpha;
  #else
    float alpha = s.alpha;
  #endif
    alpha = fur_coverage(alpha, v_h, flt);
#endif
#if defined(FUR_CONSERVE) && !defined(FUR_SKIN) && !defined(FUR_FIN)
    alpha = fur_conserve_coverage(alpha, v_world_pos, v_straight_pos);   // bent hairs keep their thickness
#endif
#ifdef FUR_FIN
    // the fin's lower part fades in: the skin and the dense lower shells
    // already cover it, and an opaque, shadowed base draws a dark line along
    // the outline (the fade's edges were chosen by measurement: docs/NOTES.md)
    alpha *= v_fade * smoothstep(0.3, 0.8, v_h);
#endif

    vec3 c = fur_shade_sample(fur_shading(n, s.lean, flt.aa), n, v_bend, v_world_pos, v_h, s.under);
    frag_color = clamp(vec4(c, alpha), 0.0, 1.0);
}
