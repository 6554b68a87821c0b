#version 330 core
// fur_march.frag: all shells in one pass. Drawn on the outermost shell
// only; each fragment walks its view ray down through the N-1 shell
// heights (front to back) in the local tangent plane, evaluates the fur
// function where the ray crosses each height, and composites the hairs it
// meets over the skin already in the framebuffer (premultiplied "over").
// Sliced (FurParams.march_slabs > 1): one shell per slab, drawn inside out;
// each walks the u_layer_stride layers from its own height down to the next
// slab's top and composites over the slabs below.
// One noise fetch per sample and one lighting evaluation per fragment
// (with the composite's weighted mean height, depth and normal, and the
// lean of the hair that shows most), no per-layer geometry, rasterisation
// or blending (shading every sample costs more for little gain: docs/NOTES.md).
//
// Model: over the ray's path the surface is locally a sphere of the base's
// mean curvature (a plane where it is flat or hollow): the ray crosses each
// shell height where a shell renderer's front face would be, and a ray
// that passes above a height (near the outline) stops there, as shells do.
// Drift in the tangent plane maps to uv through the screen derivatives.
// The strand's bend (wind, gravity, comb, lag) is followed per sample:
// each height's strand base shifts
// by the bend's sideways offset there, and the heights sit lower along the
// normal as the bent strand keeps its length. Defines as fur_shell.frag, plus
// FUR_VOLUME (opacity corrected for the path length). With FUR_STRANDS each
// sample takes the strand pattern's alpha and the strand normal's sideways
// part instead of the report's function and lean.

#include "fur_common.glsl"
#include "fur_function_pars.glsl"
#include "fur_lighting_pars_fragment.glsl"
#include "fur_strand_pars.glsl"
#ifdef FUR_NOISE
#include "fur_noise_pars_fragment.glsl"
#endif
#if defined(FUR_LENGTH_MAP) || defined(FUR_DENSITY_MAP)
#include "fur_maps_pars_fragment.glsl"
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

uniform mat3 u_normal_matrix;
uniform mat4 u_model_inv;   // world to object
uniform float u_tilt;
uniform vec3 u_obj_center;
uniform float u_obj_radius;
uniform int u_layers;
uniform float u_length;
uniform float u_radius_world;
uniform float u_march_min_cos;
uniform int u_layer_stride; // the slab's layers (the vertex stage's stride): those this fragment walks
#if defined(FUR_STRANDS)
uniform mat4 u_model;       // object to world (the strands' object-space normal)
#endif
#include "fur_pose_pars_fragment.glsl"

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
    float a_ = f / FUR_PI;
  #ifdef FUR_AA
    float aa = fur_aa_weight(a_ * max(length(dFdx(q0)), length(dFdy(q0))));
  #endif
  #ifdef FUR_STRANDS
    float footprint = u_strand_scale * max(length(dFdx(q0)), length(dFdy(q0)));
    vec3 n_lat = fur_domain_point(fur_obj_normal(n));   // the object-space normal, turned
  #endif
#else
    vec2 st0 = v_uv;
    // world displacement on the surface -> uv, from the screen derivatives
    vec3 px = dFdx(v_world_pos), py = dFdy(v_world_pos);
    vec2 ux = dFdx(st0), uy = dFdy(st0);
    float g11 = dot(px, px), g12 = dot(px, py), g22 = dot(py, py);
    float det = g11 * g22 - g12 * g12;
    vec2 c_ = det > 1e-30 ? vec2(g22 * dot(px, d_dir) - g12 * dot(py, d_dir),
                                 g11 * dot(py, d_dir) - g12 * dot(px, d_dir)) / det : vec2(0.0);
    vec2 dst = ux * c_.x + uy * c_.y;           // uv drift per unit of lateral drift
    vec3 w_dir = v_bend.xyz;
    vec2 cw = det > 1e-30 ? vec2(g22 * dot(px, w_dir) - g12 * dot(py, w_dir),
                                 g11 * dot(py, w_dir) - g12 * dot(px, w_dir)) / det : vec2(0.0);
    vec2 dst_w = ux * cw.x + uy * cw.y;         // uv per unit of displacement along the wind
  #ifdef FUR_AA
    float aa = fur_aa_weight(max(2.0 * f * length(vec2(ux.x, uy.x)), f * length(vec2(ux.y, uy.y))));
  #endif
  #ifdef FUR_STRANDS
    float footprint = max(length(ux * u_strand_cells), length(uy * u_strand_cells));
  #endif
#endif

    float N = float(u_layers);
    // the layers this fragment walks: from its own shell's (the slab's top)
    // down to the next slab's top, or to layer 1 (the skin is drawn apart)
    int k_top = int(v_h * N + 0.5);
    int k_end = max(k_top - max(u_layer_stride, 1) + 1, 1);
#ifdef FUR_AA
    float shift = u_length * sqrt(max(1.0 - cos_v * cos_v, 0.0)) / cos_v;
  #ifdef FUR_SOLID
    float period = 2.0 * FUR_PI * FUR_PI / f * u_radius_world;
  #else
    float per_uv = sqrt(max(g11, g22)) / max(max(length(ux), length(uy)), 1e-30);
    float period = 2.0 * FUR_PI / f * per_uv;
  #endif
    float rho = clamp(shift / max(period, 1e-30), 0.0, 1.0);
    float lean_var = aa * u_tilt * u_tilt * 0.625;
#else
    float lean_var = 0.0;
#endif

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
#if defined(FUR_MARCH_NOISE_ENDS) && defined(FUR_NOISE) && !defined(FUR_SOLID) && !defined(FUR_STRANDS)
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
#ifdef FUR_STRANDS
        float h_strand = h;
  #ifdef FUR_LENGTH_MAP
        h_strand = h < v_fur_map.x ? h / v_fur_map.x : 1.0;   // as fur_shell.frag
  #endif
#endif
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
#ifdef FUR_SOLID
        vec3 q = q0 + dq * lateral;
  #ifdef FUR_BEND
        q += dq_w * (u_length * (side_top - side));   // as the UV case's bend
  #endif
  #ifdef FUR_STRANDS
        FurStrand fs = fur_strand_solid(fur_domain_point(q), n_lat, h_strand, footprint);
        vec3 lean = fur_obj_to_world(fur_domain_back(fs.side), T, B, n);
        lean -= n * dot(n, lean);
        lean *= length(fs.side) / max(length(lean), 1e-30);
  #else
        float f_s = f;                          // the local frequency
    #ifdef FUR_NOISE
        // the jitter where the ray crosses this height (as the UV case)
        q = noise_jitter_solid(q, fur_rest_normal(n), f, f_s);
    #endif
        FurValue3 fv = fur_value_solid(q, f_s);
        vec3 gw = fur_grad_to_world(fv.grad, T, B, n);
        gw *= length(fv.grad) / max(length(gw), 1e-30);
        vec3 lean = gw - n * dot(n, gw);
  #endif
#else
        vec2 drift = dst * lateral;
  #ifdef FUR_BEND
        // the sample at height h lies on a strand bent by the wind: its base
        // is where the outer shell's strand base is, moved by the difference
        // of the two heights' sideways offsets
        drift += dst_w * (u_length * (side_top - side));
  #endif
        vec2 st = st0 + drift;
  #ifdef FUR_STRANDS
        FurStrand fs = fur_strand_uv(st, h_strand, footprint);
        vec3 lean = fs.side.x * T + fs.side.y * B;
  #else
        float f_s = f;                          // the local frequency
    #ifdef FUR_NOISE
        // the jitter where the ray crosses this height, fetched per sample:
        // it changes within a hair period, so a linearisation about the
        // entry point is not accurate enough (docs/NOTES.md)
      #ifdef FUR_MARCH_NOISE_ENDS
        st = noise_jitter_uv_from(mix(nz_top, nz_end, float(k_top - k) * nz_step), st, f, f_s);
      #else
        st = noise_jitter_uv(st, f, f_s);
      #endif
    #endif
        FurValue fv = fur_value_uv(st, f_s);
        vec3 lean = fv.grad.x * T + fv.grad.y * B;
  #endif
#endif
#ifdef FUR_STRANDS
        float a = fs.alpha;
#else
        float a = fur_alpha(fv.x, h);
#ifdef FUR_LENGTH_MAP
        a = fur_length_alpha(fv.x, h);          // a strand the length map shortens ends below h
#endif
#endif
#ifdef FUR_AA
        a = mix(a, fur_mean_alpha(h, u_layers, rho), aa);
#endif
#ifdef FUR_VOLUME
        // the report's alpha is per reference spacing L/30 along the normal
        a = 1.0 - exp2(log2(max(1.0 - a, 1e-6)) * (float(FUR_REPORT_LAYERS) / N) / cos_v);
#endif
#if defined(FUR_LENGTH_MAP) || defined(FUR_DENSITY_MAP)
        a *= fur_map_coverage();                // the density map
#endif
        float w = trans * a;
        w_sum += w;
        h_sum += w * h;
        t_sum += w * t;
        phi_sum += w * (curved ? lateral / R1 : 0.0);
        // the lean of the hair that shows most: averaging leans over
        // different hairs would flatten the hairs' shading
        if (w > w_best) { w_best = w; lean_sum = lean; }
#ifdef FUR_UNDERCOAT
        under_sum += w * fs.under;
#endif
        trans *= 1.0 - a;
        if (trans < 1.0 / 512.0) break;         // nothing below can show
    }
    vec3 color = vec3(0.0);
    if (w_sum > 0.0) {
        vec3 lean = lean_sum;
#ifdef FUR_AA
        lean *= 1.0 - aa;
#endif
        float h = h_sum / w_sum;
        float phi = phi_sum / w_sum;
        vec3 n_m = n * cos(phi) + d_dir * sin(phi);
#ifdef FUR_STRANDS
        vec3 nt = safe_normalize(fur_strand_normal(n_m, lean - n_m * dot(n_m, lean)), n_m);
#else
        vec3 nt = safe_normalize(n_m - u_tilt * lean, n_m);
#endif
#ifdef FUR_STRANDS
        fur_skin_normal = n_m;
#endif
#ifdef FUR_KAJIYA_KAY
        // the strand's direction at the mean height: the normal bent by the wind
        float th = v_bend.w * h;
        vec3 t_hair = safe_normalize(cos(th) * n_m + sin(th) * v_bend.xyz, n_m);
        vec3 c_lin = fur_shade_hair(nt, t_hair, v_world_pos + (t_sum / w_sum) * d, h);
#else
        vec3 c_lin = fur_shade(nt, v_world_pos + (t_sum / w_sum) * d, h, lean_var);
#endif
#ifdef FUR_UNDERCOAT
        c_lin *= mix(1.0, u_under_color, under_sum / w_sum);   // the undercoat's colour factor
#endif
        // the straight colour clamped to [0, 1], as every shell's is
        color = w_sum * clamp(pow(max(c_lin, vec3(0.0)), vec3(1.0 / FUR_DISPLAY_GAMMA)), 0.0, 1.0);
    }
    // premultiplied: the framebuffer (the skin, the slabs below) shows
    // through what is left. A colour above its coverage would make "over"
    // leave [0, 1] (a bright highlight over the skin, brighter with each slab)
    float alpha = clamp(1.0 - trans, 0.0, 1.0);
    frag_color = vec4(min(color, vec3(alpha)), alpha);
}
