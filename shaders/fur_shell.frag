#version 330 core
// fur_shell.frag: alpha from the fur function at the layer's height, and
// per-pixel lighting with the normal tilted along the hair's gradient.
//
// Defines (code that changes): FUR_NOISE, FUR_SOLID (3-D fur, no UVs),
// FUR_TILT_ANALYTIC or FUR_TILT_DERIVATIVES, FUR_SKIN (opaque layer 0),
// FUR_AA (analytic anti-aliasing), FUR_FIN (the fins' fragments),
// FUR_STRANDS (the strand pattern instead of the report's function: its
// alpha and strand-shaped normal), FUR_KAJIYA_KAY (strand lighting),
// FUR_JITTER (strands: each shell fragment samples a random point of its
// slab along the view ray, so layers show no slices).

#include "fur_common.glsl"
#include "fur_function_pars.glsl"
#include "fur_lighting_pars_fragment.glsl"
#ifdef FUR_NOISE
#include "fur_noise_pars_fragment.glsl"
#endif
#if defined(FUR_LENGTH_MAP) || defined(FUR_DENSITY_MAP)
#include "fur_maps_pars_fragment.glsl"
#endif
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
#ifdef FUR_FIN
in float v_h;        // the fin runs from the skin (0) to the tips (1)
in float v_fade;     // 0 where the edge faces the camera
#else
flat in float v_h;
#endif

uniform mat3 u_normal_matrix; // inverse transpose of the model's 3x3
uniform float u_tilt;       // how far the normal leans along the hair gradient
uniform vec3 u_obj_center;  // object-space centre (solid fur)
uniform float u_obj_radius; // object-space bounding radius (solid fur)
uniform int u_layers;
uniform float u_length;        // fur length, world
uniform float u_radius_world;  // bounding radius, world
#if defined(FUR_STRANDS) || defined(FUR_KAJIYA_KAY)
uniform mat4 u_model;          // object to world (the strands' object-space normal)
in vec4 v_bend;                // the strand's tangential wind direction (xyz) and tip angle (w)
#endif
#include "fur_pose_pars_fragment.glsl"

out vec4 frag_color;

#ifdef FUR_JITTER_HERE
// a share in [0, 1) per pixel and layer (lowbias32 of the pixel and the height)
float fur_layer_jitter(vec2 frag, float h)
{
    uvec2 p = uvec2(frag);
    return fur_byte(fur_hash((p.x * 0x8da6b343u) ^ (p.y * 0xd8163841u) ^ (uint(h * 4096.0) * 0xcb1ab31fu)), 1);
}

// a world displacement on the surface -> uv, from the screen derivatives (as the march's)
vec2 fur_world_to_uv(vec3 d, vec3 pos, vec2 uv)
{
    vec3 px = dFdx(pos), py = dFdy(pos);
    float g11 = dot(px, px), g12 = dot(px, py), g22 = dot(py, py);
    float det = g11 * g22 - g12 * g12;
    // relative: the same at any scale of the object (its derivatives' squares may be far below 1e-30)
    vec2 c = det > 1e-6 * g11 * g22 && det > 0.0 ? vec2(g22 * dot(px, d) - g12 * dot(py, d), g11 * dot(py, d) - g12 * dot(px, d)) / det
                         : vec2(0.0);
    return dFdx(uv) * c.x + dFdy(uv) * c.y;
}
#endif

void main()
{
    fur_color_prefetch();   // the asset's texture, in uniform control flow
    vec3 n = safe_normalize(v_normal, vec3(0.0, 0.0, 1.0));
    vec3 T = safe_normalize(v_tangent, vec3(1.0, 0.0, 0.0));
    vec3 B = safe_normalize(v_binormal, vec3(0.0, 1.0, 0.0));
    float f = u_frequency;

#ifdef FUR_STRANDS
    // the strand pattern: the hairs' disks at this height, and the normal
    // of the rounded strand under the fragment
    float h_strand = v_h;
  #if defined(FUR_LENGTH_MAP) && !defined(FUR_SKIN)
    // the length map shortens every strand here to a fraction of the fur
    // length: their tapers squeezed below it, nothing above
    h_strand = v_h < v_fur_map.x ? v_h / v_fur_map.x : 1.0;
  #endif
  #ifdef FUR_JITTER_HERE
    // Jittered layer heights: this fragment stands for its slab, the ray from
    // its shell down to the next one below; it samples the strands at a point
    // of that ray a random share u of the slab down (per pixel and layer), so
    // the layers' discrete heights show as fine noise, not as slices. The
    // point's root: the ray's lateral drift plus the strand's own bend between
    // the two heights (the lower part of a bent strand sits back along it).
    float dz = fur_layer_jitter(gl_FragCoord.xy, v_h) / float(max(u_layers, 1));
    vec3 vdir = safe_normalize(u_cam_pos - v_world_pos, n);
    float cv = max(abs(dot(vdir, n)), FUR_JITTER_MIN_COS);
    float h_low = max(v_h - dz, 0.0);
    vec2 b_top = bend_offsets(v_bend.w, v_h), b_low = bend_offsets(v_bend.w, h_low);
    vec3 to_root = -(vdir - n * dot(vdir, n)) * (u_length * (b_top.x - b_low.x) / cv)
                 + (u_length * (b_top.y - b_low.y)) * v_bend.xyz;
    h_strand *= h_low / max(v_h, 1e-6);
  #endif
  #ifdef FUR_SOLID
    vec3 q = (v_obj_pos - u_obj_center) / max(u_obj_radius, 1e-30);
    float footprint = u_strand_scale * max(length(dFdx(q)), length(dFdy(q)));
    #ifdef FUR_JITTER_HERE
      #ifdef FUR_POSED
    q += fur_world_to_obj(to_root, T, B, n) / max(u_obj_radius, 1e-30);   // the root's shift, object space
      #else
    q += (to_root * u_normal_matrix) / max(u_obj_radius, 1e-30);   // inverse(M) to_root: object space
      #endif
    #endif
    vec3 n_obj = fur_obj_normal(n);     // transpose(M) n: the object-space normal
    FurStrand fs = fur_strand_solid(fur_domain_point(q), fur_domain_point(n_obj), h_strand, footprint);
    vec3 side = fur_obj_to_world(fur_domain_back(fs.side), T, B, n);
    side -= n * dot(n, side);
    side *= length(fs.side) / max(length(side), 1e-30);
  #else
    vec2 st = v_uv;
    float footprint = max(length(dFdx(st) * u_strand_cells), length(dFdy(st) * u_strand_cells));
    #ifdef FUR_JITTER_HERE
    st += fur_world_to_uv(to_root, v_world_pos, v_uv);
    #endif
    FurStrand fs = fur_strand_uv(st, h_strand, footprint);
    vec3 side = fs.side.x * T + fs.side.y * B;
  #endif
  #ifdef FUR_SKIN
    float alpha = 1.0;
  #elif defined(FUR_FIN)
    float alpha = v_h * float(u_layers) < 1.0 ? 0.0 : fs.alpha;
  #else
    float alpha = fs.alpha;
  #endif
#else  // the report's function
#ifdef FUR_SOLID
    vec3 q = (v_obj_pos - u_obj_center) / max(u_obj_radius, 1e-30);
  #ifdef FUR_NOISE
    q = noise_jitter_solid(q, fur_rest_normal(n), f, f);
  #endif
    FurValue3 fv = fur_value_solid(q, f);
    float x = fv.x;
  #ifdef FUR_TILT_ANALYTIC
    // a gradient maps to world space by the inverse transpose; keep its size
    vec3 gw = fur_grad_to_world(fv.grad, T, B, n);
    gw *= length(fv.grad) / max(length(gw), 1e-30);
    vec3 lean = gw - n * dot(n, gw);
  #endif
#else
    vec2 st = v_uv;
  #ifdef FUR_NOISE
    st = noise_jitter_uv(st, f, f);
  #endif
    FurValue fv = fur_value_uv(st, f);
    float x = fv.x;
  #ifdef FUR_TILT_ANALYTIC
    vec3 lean = fv.grad.x * T + fv.grad.y * B;
  #endif
#endif

#ifdef FUR_TILT_DERIVATIVES
    // the report's way: screen-space derivatives of the continuous value
    vec3 lean = dFdx(x) * T + dFdy(x) * B;
#endif

#ifdef FUR_SKIN
    float alpha = 1.0;
#elif defined(FUR_FIN)
    // the side view of the hairs: the fur function cut along the edge,
    // with the skin's own layer (h < 1/N) left to the skin
    float alpha = v_h * float(u_layers) < 1.0 ? 0.0 : fur_alpha(x, v_h);
#else
    float alpha = fur_alpha(x, v_h);
#endif
#endif  // FUR_STRANDS

#if defined(FUR_LENGTH_MAP) && !defined(FUR_SKIN) && !defined(FUR_STRANDS)
  #ifdef FUR_FIN
    if (v_h * float(u_layers) >= 1.0)
  #endif
    alpha = fur_length_alpha(x, v_h);   // a strand the length map shortens ends below v_h
#endif

#ifdef FUR_AA
    // phase change per pixel of the fastest-varying term of the fur function
  #ifdef FUR_SOLID
    float a_ = f / FUR_PI;
    float w_ph = a_ * max(length(dFdx(q)), length(dFdy(q)));
  #else
    float w_ph = max(2.0 * f * length(vec2(dFdx(st.x), dFdy(st.x))),
                     f * length(vec2(dFdx(st.y), dFdy(st.y))));
  #endif
    float aa = fur_aa_weight(w_ph);
  #ifndef FUR_SKIN
    // parallax across the fur height, in hair periods
    vec3 view_dir = safe_normalize(u_cam_pos - v_world_pos, n);
    float cos_v = clamp(abs(dot(view_dir, n)), 1e-3, 1.0);
    float shift = u_length * sqrt(1.0 - cos_v * cos_v) / cos_v;
    #ifdef FUR_SOLID
    float period = 2.0 * FUR_PI * FUR_PI / f * u_radius_world;
    #else
    // world length per unit of t, from the screen derivatives
    float per_uv = length(dFdy(v_world_pos)) / max(length(dFdy(v_uv)), 1e-30);
    per_uv = max(per_uv, length(dFdx(v_world_pos)) / max(length(dFdx(v_uv)), 1e-30));
    float period = 2.0 * FUR_PI / f * per_uv;
    #endif
    float rho = clamp(shift / max(period, 1e-30), 0.0, 1.0);
    alpha = mix(alpha, fur_mean_alpha(v_h, u_layers, rho), aa);
  #endif
#endif

#if defined(FUR_VOLUME) && !defined(FUR_SKIN)
    // volume rendering's opacity correction: the report's alpha holds for a
    // path of one reference spacing L/30 along the normal; this shell's
    // path is (L/N) / |n.v| (bounded at grazing angles)
    {
        vec3 vdir = safe_normalize(u_cam_pos - v_world_pos, n);
        float cv = max(abs(dot(vdir, n)), FUR_VOLUME_MIN_COS);
        alpha = 1.0 - exp2(log2(max(1.0 - alpha, 1e-6)) * (float(FUR_REPORT_LAYERS) / float(u_layers)) / cv);
    }
#endif

#if (defined(FUR_LENGTH_MAP) || defined(FUR_DENSITY_MAP)) && !defined(FUR_SKIN)
    alpha *= fur_map_coverage();      // the density map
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

    // the normal leans away from the hair's centre (where x peaks)
    float lean_var = 0.0;
#ifdef FUR_STRANDS
    vec3 nt = safe_normalize(fur_strand_normal(n, side), n);
#elif defined(FUR_TILT_ANALYTIC) || defined(FUR_TILT_DERIVATIVES)
  #ifdef FUR_AA
    // sub-pixel hairs average out to the surface normal, and their spread
    // of normals (E|grad|^2 = 5/8 for the UV function, 1/6 solid) widens
    // the highlight instead
    lean *= 1.0 - aa;
    #ifdef FUR_SOLID
    lean_var = aa * u_tilt * u_tilt * (1.0 / 6.0);
    #else
    lean_var = aa * u_tilt * u_tilt * 0.625;
    #endif
  #endif
    vec3 nt = safe_normalize(n - u_tilt * lean, n);
#else
    vec3 nt = n;
#endif
#ifdef FUR_STRANDS
    fur_skin_normal = n;
#endif
#ifdef FUR_KAJIYA_KAY
    // the strand's direction at this height: the normal bent by the wind
    float th = v_bend.w * v_h;
    vec3 c = fur_shade_hair(nt, safe_normalize(cos(th) * n + sin(th) * v_bend.xyz, n), v_world_pos, v_h);
#else
    vec3 c = fur_shade(nt, v_world_pos, v_h, lean_var);
#endif
#ifdef FUR_UNDERCOAT
    c *= mix(1.0, u_under_color, fs.under);   // the undercoat's colour factor
#endif
    // pyrender's display encoding, so fur and plain meshes share a framebuffer
    frag_color = vec4(pow(max(c, vec3(0.0)), vec3(1.0 / FUR_DISPLAY_GAMMA)), alpha);
    frag_color = clamp(frag_color, 0.0, 1.0);
}
