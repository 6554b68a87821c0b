#version 330 core
// fur_march.frag: all shells in one pass. Drawn on the outermost shell
// only; each fragment walks its view ray down through the N-1 shell
// heights (front to back) in the local tangent plane, evaluates the fur
// function where the ray crosses each height, and composites the hairs it
// meets over the skin already in the framebuffer (premultiplied "over").
// Sliced (FurParams.march_slabs > 1): one shell per slab, drawn inside out;
// each walks the u_layer_stride layers from its own height down to the next
// slab's top and composites over the slabs below.
// Each sample is the fur sample the shells take (fur_sample_pars_fragment.glsl:
// the pattern, its filter, opacity and maps), lit once per fragment (with the
// composite's weighted mean height, depth and normal, and the lean of the hair
// that shows most), no per-layer geometry, rasterisation or blending (shading
// every sample costs more for little gain: docs/NOTES.md). With one slab per
// layer it is the shells' image (tests/test_march_slabs.py).
//
// Model: over the ray's path the surface is locally a sphere of the base's
// mean curvature (a plane where it is flat or hollow): the ray crosses each
// shell height where a shell renderer's front face would be, and a ray
// that passes above a height (near the outline) stops there, as shells do.
// Drift in the tangent plane maps to uv through the screen derivatives.
// The strand's bend (wind, gravity, comb, lag) is followed per sample:
// each height's strand base shifts
// by the bend's sideways offset there, and the heights sit lower along the
// normal as the bent strand keeps its length. Its own: the ray's walk and
// the composite. Defines: the sample's, plus FUR_BEND and
// FUR_MARCH_NOISE_ENDS (the report's noise read at a slab's two ends).

#include "fur_common.glsl"
#include "fur_sample_pars_fragment.glsl"
#include "fur_strand_pars.glsl"
#if defined(FUR_MARCH_NOISE_ENDS) && defined(FUR_NOISE) && !defined(FUR_SOLID) && !defined(FUR_STRANDS)
#define FUR_NOISE_ENDS_HERE 1
#endif

in vec3 v_world_pos;
in vec3 v_normal;
in vec3 v_tangent;
in vec3 v_binormal;
in vec2 v_uv;
in vec3 v_obj_pos;
flat in float v_h;          // height of the shell drawn (the outermost)
in float v_curvature;       // mean curvature at the base, world units
in vec4 v_bend;             // the bend's tangential direction (xyz) and tip angle (w)

uniform float u_march_min_cos;
uniform int u_layer_stride; // the slab's layers (the vertex stage's stride): those this fragment walks

out vec4 frag_color;

// atan(y / x) for y >= 0 and x > 0 (the angle the ray's point sweeps round
// the local sphere's centre), within 1.7e-6 rad: an odd polynomial on
// [0, 1] and pi/2 minus it above. llvmpipe's atan serves every quadrant
// at about twice the cost (docs/NOTES.md, march slabs).
float march_angle(float y, float x)
{
    float a = min(y, x) / max(max(y, x), 1e-30);
    float s = a * a;
    float r = a * (0.99997726 + s * (-0.33262347 + s * (0.19354346 + s * (-0.11643287
                   + s * (0.05265332 - 0.01172120 * s)))));
    return y > x ? 0.5 * FUR_PI - r : r;
}

// The lateral drift over the surface a ray length t below the outer shell
// (radius R1 round the local sphere's centre; flat: R1 unused), measured on
// that shell: the arc the ray's point sweeps round the centre.
float march_lateral(bool curved, float R1, float t, float tan_len, float c_true)
{
    return curved ? R1 * march_angle(t * tan_len, max(R1 - t * c_true, 1e-30)) : t * tan_len;
}

void main()
{
    fur_color_prefetch();   // the asset's texture, in uniform control flow
    vec3 n = safe_normalize(v_normal, vec3(0.0, 0.0, 1.0));
    vec3 T = safe_normalize(v_tangent, vec3(1.0, 0.0, 0.0));
    vec3 B = safe_normalize(v_binormal, vec3(0.0, 1.0, 0.0));
    float f = u_frequency;
    vec3 d = safe_normalize(v_world_pos - u_cam_pos, -n);
    float cos_v = max(-dot(d, n), u_march_min_cos);
    vec3 d_tan = d - n * dot(d, n);            // lateral drift per unit of ray length
    float tan_len = length(d_tan);
    vec3 d_dir = tan_len > 1e-12 ? d_tan / tan_len : vec3(0.0);

#ifdef FUR_SOLID
    vec3 q0 = (v_obj_pos - u_obj_center) / max(u_obj_radius, 1e-30);
    // object-space drift per unit of ray length, in bounding radii
    vec3 dq = fur_world_to_obj(d_dir, T, B, n) / max(u_obj_radius, 1e-30);   // per unit of lateral drift
    vec3 dq_w = fur_world_to_obj(v_bend.xyz, T, B, n) / max(u_obj_radius, 1e-30);   // per unit along the wind
    float footprint = fur_footprint_solid(dFdx(q0), dFdy(q0));
    vec3 n_lat = fur_domain_point(fur_obj_normal(n));   // the object-space normal, turned
  #ifdef FUR_AA
    // the filter as a shell at this point takes it: from the jittered point and its local frequency
    float f_top;
    vec3 q_top = fur_jitter_solid(q0, n, f, f_top);
    float aa = fur_aa_solid(dFdx(q_top), dFdy(q_top), f_top);
    float period = fur_period_solid(f_top);
  #endif
#else
    vec2 st0 = v_uv;
    vec3 px = dFdx(v_world_pos), py = dFdy(v_world_pos);
    vec2 ux = dFdx(st0), uy = dFdy(st0);
    vec2 dst = fur_world_to_uv(d_dir, px, py, ux, uy);        // uv drift per unit of lateral drift
    vec2 dst_w = fur_world_to_uv(v_bend.xyz, px, py, ux, uy); // uv per unit of displacement along the wind
    float footprint = fur_footprint_uv(ux, uy);
  #ifdef FUR_AA
    float f_top;
    vec2 st_top = fur_jitter_uv(st0, f, f_top);
    float aa = fur_aa_uv(dFdx(st_top), dFdy(st_top), f_top);
    float period = fur_period_uv(f_top, fur_uv_scale(px, py, ux, uy));
  #endif
#endif
    // the volume path's |n.v| floored at the march's own bound (its ray's geometry assumes it): the
    // shells floor it at FUR_VOLUME_MIN_COS, so grazing pixels of the two differ there
    FurFilter flt = FurFilter(0.0, 0.0, cos_v);
#ifdef FUR_AA
    flt.aa = aa;
    flt.rho = fur_parallax(fur_view_cos(d, n), period);
#endif

    float N = float(u_layers);
    // the layers this fragment walks: from its own shell's (the slab's top)
    // down to the next slab's top, or to layer 1 (the skin is drawn apart)
    int k_top = int(v_h * N + 0.5);
    int k_end = max(k_top - max(u_layer_stride, 1) + 1, 1);

    // front to back: the weight each layer's hairs show with, and the
    // weighted height and lean; shading once with the weighted means
    // (albedo and attenuation are linear in h, so only the product of the
    // two and the specular lobe's curvature are approximated)
    float trans = 1.0;
    float w_sum = 0.0, h_sum = 0.0, w_best = 0.0, t_sum = 0.0, phi_sum = 0.0;
    vec3 lean_sum = vec3(0.0);
    float under_sum = 0.0;             // the undercoat's share, weighted as h_sum
    // the local sphere: radius Rc under the base; the ray starts on the
    // outer shell at radius R1 with incidence cos_v
    float kappa = v_curvature;
    bool curved = kappa * u_length > 1e-3;
    float Rc = curved ? 1.0 / kappa : 0.0;
#ifdef FUR_BEND
    // the bend keeps strands at constant length: each shell height sits
    // lower along the normal and shifted along the wind (bend_offsets);
    // sin and cos of theta h are stepped down one layer per sample by a
    // rotation instead of evaluated
    float theta = v_bend.w;                     // the strand's tip angle
    vec2 bend_top = bend_offsets(theta, v_h);
    float z_top = bend_top.x, side_top = bend_top.y;
    float h_first = float(k_top) / N;
    float sk = sin(theta * h_first), ck = cos(theta * h_first);
    float s_step = sin(theta / N), c_step = cos(theta / N);
#else
    float z_top = v_h;
#endif
    float R1 = Rc + z_top * u_length;
    float c_true = max(-dot(d, n), 0.0);
    float b = R1 * c_true;
#ifdef FUR_NOISE_ENDS_HERE
    // the noise read at the slab's two ends only (its top: this shell's own
    // point) and interpolated between them by layer: a slab's ray crosses
    // a few layers, along which the smooth noise hardly bends (docs/NOTES.md)
    vec4 nz_top = textureLod(u_noise, st0, 0.0);
    vec4 nz_end;
    {
        float h_end = float(k_end) / N;
  #ifdef FUR_BEND
        vec2 bend_end = bend_offsets(theta, h_end);
        float z_end = bend_end.x, side_end = bend_end.y;
  #else
        float z_end = h_end, side_end = 0.0, side_top = 0.0;
  #endif
        float rk = Rc + z_end * u_length;
        // a ray passing above the slab's bottom: its closest approach
        float t_end = curved ? b - sqrt(max(b * b - (R1 * R1 - rk * rk), 0.0))
                             : (z_top - z_end) * u_length / cos_v;
        float lat_end = march_lateral(curved, R1, t_end, tan_len, c_true);
        nz_end = textureLod(u_noise, st0 + dst * lat_end + dst_w * (u_length * (side_top - side_end)), 0.0);
    }
    float nz_step = k_top > k_end ? 1.0 / float(k_top - k_end) : 0.0;
#endif
    for (int k = k_top; k >= k_end; --k) {
        float h = float(k) / N;
#ifdef FUR_BEND
        vec2 bend = bend_offsets_sc(theta, h, sk, 1.0 - ck);
        float z = bend.x, side = bend.y;
        float s_next = sk * c_step - ck * s_step;
        ck = ck * c_step + sk * s_step;
        sk = s_next;
#else
        float z = h;
#endif
        float t;
        if (curved) {
            // |p0 + t d - centre| = Rc + z L, nearest root (the front crossing)
            float rk = Rc + z * u_length;
            float disc = b * b - (R1 * R1 - rk * rk);
            if (disc < 0.0) break;              // the ray passes above this height
            t = b - sqrt(disc);
        } else {
            t = (z_top - z) * u_length / cos_v; // ray length from the outer shell
        }
        float lateral = march_lateral(curved, R1, t, tan_len, c_true);
        fur_spacing_dither(gl_FragCoord.xy, h);
        fur_pole_dither(gl_FragCoord.xy, h);
        float f_s;                              // the local frequency
#ifdef FUR_SOLID
        vec3 q = q0 + dq * lateral;
  #ifdef FUR_BEND
        q += dq_w * (u_length * (side_top - side));   // as the UV case's bend
  #endif
        // the jitter where the ray crosses this height (as the UV case)
        q = fur_jitter_solid(q, n, f, f_s);
        FurSample s = fur_sample_solid(q, n_lat, f_s, fur_pattern_height(h), footprint, T, B, n);
#else
        vec2 drift = dst * lateral;
  #ifdef FUR_BEND
        // the sample at height h lies on a strand bent by the wind: its base
        // is where the outer shell's strand base is, moved by the difference
        // of the two heights' sideways offsets
        drift += dst_w * (u_length * (side_top - side));
  #endif
        vec2 st = st0 + drift;
        // the jitter where the ray crosses this height, fetched per sample:
        // it changes within a hair period, so a linearisation about the
        // entry point is not accurate enough (docs/NOTES.md)
  #ifdef FUR_NOISE_ENDS_HERE
        st = noise_jitter_uv_from(mix(nz_top, nz_end, float(k_top - k) * nz_step), st, f, f_s);
  #else
        st = fur_jitter_uv(st, f, f_s);
  #endif
        FurSample s = fur_sample_uv(st, f_s, fur_pattern_height(h), footprint, T, B);
#endif
        float a = fur_coverage(s.alpha, h, flt);
        float w = trans * a;
        w_sum += w;
        h_sum += w * h;
        t_sum += w * t;
        phi_sum += w * (curved ? lateral / R1 : 0.0);
        // the lean of the hair that shows most: averaging leans over
        // different hairs would flatten the hairs' shading
        if (w > w_best) { w_best = w; lean_sum = s.lean; }
        under_sum += w * s.under;
        trans *= 1.0 - a;
        if (trans < FUR_MARCH_MIN_TRANSMITTANCE) break;   // nothing below can show
    }
    vec3 color = vec3(0.0);
    if (w_sum > 0.0) {
        float h = h_sum / w_sum;
        float phi = phi_sum / w_sum;
        vec3 n_m = n * cos(phi) + d_dir * sin(phi);
        vec3 lean = lean_sum;
#ifdef FUR_STRANDS
        lean -= n_m * dot(n_m, lean);          // sideways of the mean normal
#endif
        // the straight colour clamped to [0, 1], as every shell's is
        color = w_sum * fur_shade_sample(fur_shading(n_m, lean, flt.aa), n_m, v_bend,
                                         v_world_pos + (t_sum / w_sum) * d, h, under_sum / w_sum);
    }
    // premultiplied: the framebuffer (the skin, the slabs below) shows
    // through what is left. A colour above its coverage would make "over"
    // leave [0, 1] (a bright highlight over the skin, brighter with each slab)
    float alpha = clamp(1.0 - trans, 0.0, 1.0);
    frag_color = vec4(min(color, vec3(alpha)), alpha);
}
