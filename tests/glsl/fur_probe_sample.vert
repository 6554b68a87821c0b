#version 330 core
// Test probe (tests/test_fur_sample.py): evaluates the functions of
// fur_sample_pars_fragment.glsl, the fur sample both fur fragment stages
// call, on given inputs, read back by transform feedback. The sample's
// defines select its code as in the renderer (FUR_SOLID: the solid
// functions; the derivative inputs are then q's).

#include "fur_common.glsl"
#include "fur_sample_pars_fragment.glsl"

layout(location = 0) in vec4 a_stfh;     // uv (s, t), frequency, layer height
layout(location = 1) in vec4 a_duv;      // ux = dFdx(uv), uy = dFdy(uv)
layout(location = 2) in vec3 a_px;       // dFdx of the world position (solid: of q)
layout(location = 3) in vec3 a_py;       // dFdy ...
layout(location = 4) in vec3 a_n;        // the skin's world normal, unit
layout(location = 5) in vec3 a_t;        // the world tangent, unit
layout(location = 6) in vec3 a_b;        // the world binormal, unit
layout(location = 7) in vec3 a_q;        // the object-space point (solid)
layout(location = 8) in vec4 a_view;     // |n.v| for the parallax, |n.v| of the path, the footprint, -
layout(location = 9) in vec4 a_bend;     // the bend (also the displacement for fur_world_to_uv)
layout(location = 10) in vec3 a_pos;     // the world position (shading)

out vec4 o_sample;   // alpha, x, under, the coverage of alpha
out vec3 o_lean;
out vec4 o_filter;   // footprint, AA weight, world length per uv (uv) or 0, parallax
out vec2 o_to_uv;    // fur_world_to_uv(bend.xyz)
out vec4 o_normal;   // the shading normal, the lean variance
out vec3 o_color;    // the shaded, display-encoded colour
out vec2 o_height;   // fur_pattern_height(h), fur_strand_height(h)
out vec2 o_cos;      // fur_view_cos, fur_path_cos of bend.xyz
out vec4 o_jitter;   // the jittered point (uv: xy; solid: xyz) and the local frequency

void main()
{
    float f = a_stfh.z, h = a_stfh.w;
    vec2 ux = a_duv.xy, uy = a_duv.zw;
    float h_s = fur_pattern_height(h);
#ifdef FUR_SOLID
    vec3 n_lat = fur_domain_point(fur_obj_normal(a_n));
    FurSample s = fur_sample_solid(a_q, n_lat, f, h_s, a_view.z, a_t, a_b, a_n);
    float footprint = fur_footprint_solid(a_px, a_py);
    float per_uv = 0.0;
  #ifdef FUR_AA
    float aa = fur_aa_solid(a_px, a_py, f);
    float period = fur_period_solid(f);
  #endif
#else
    FurSample s = fur_sample_uv(a_stfh.xy, f, h_s, a_view.z, a_t, a_b);
    float footprint = fur_footprint_uv(ux, uy);
    float per_uv = fur_uv_scale(a_px, a_py, ux, uy);
  #ifdef FUR_AA
    float aa = fur_aa_uv(ux, uy, f);
    float period = fur_period_uv(f, per_uv);
  #endif
#endif
    FurFilter flt = FurFilter(0.0, 0.0, a_view.y);
#ifdef FUR_AA
    flt.aa = aa;
    flt.rho = fur_parallax(a_view.x, period);
#endif
    o_sample = vec4(s.alpha, s.x, s.under, fur_coverage(s.alpha, h, flt));
    o_lean = s.lean;
    o_filter = vec4(footprint, flt.aa, per_uv, flt.rho);
    o_to_uv = fur_world_to_uv(a_bend.xyz, a_px, a_py, ux, uy);
    FurShading sh = fur_shading(a_n, s.lean, flt.aa);
    o_normal = vec4(sh.normal, sh.lean_var);
    o_color = fur_shade_sample(sh, a_n, a_bend, a_pos, h, s.under);
    o_height = vec2(h_s, fur_strand_height(h));
    o_cos = vec2(fur_view_cos(a_bend.xyz, a_n), fur_path_cos(a_bend.xyz, a_n));
    float f_local;
#ifdef FUR_SOLID
    o_jitter.xyz = fur_jitter_solid(a_q, a_n, f, f_local);
#else
    o_jitter.xyz = vec3(fur_jitter_uv(a_stfh.xy, f, f_local), 0.0);
#endif
    o_jitter.w = f_local;
    gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
