#version 330 core
// fur_shell.vert: one shell of the fur (or every shell, instanced).
// Layer k of N (k = 0 is the skin) sits at normalised height h = k / N on
// its strand; the strand starts at the base mesh vertex. Instance i draws
// layer u_layer_first + i * u_layer_stride. With FUR_BATCH, FUR_BATCH objects of one mesh and
// parameters in one call: instance i draws the shells of object i / u_batch_layers.

#define FUR_STAGE_VERTEX
#include "fur_common.glsl"
#include "fur_pose_pars_vertex.glsl"
#include "fur_wind_pars_vertex.glsl"
#ifdef FUR_LIGHT_VERTEX
// the strands' lighting where it varies: at the vertices (fur_light_pars.glsl)
#include "fur_light_pars.glsl"
out vec3 v_light_ambient;
#if FUR_N_LIGHTS > 0
out vec3 v_light_rad[FUR_N_LIGHTS];
out vec3 v_light_dir[FUR_N_LIGHTS];
out vec4 v_light_spec[FUR_N_LIGHTS];
#endif
#endif

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_tangent;   // xyz tangent, w handedness
layout(location = 3) in vec2 a_uv;
layout(location = 4) in float a_curvature;  // mean curvature, object units (the march uses it)
#ifdef FUR_HARD_EDGES
// offset direction shared by all vertices at one location (xyz) and its
// length scale (w): split normals would tear the shells apart at hard edges
layout(location = 8) in vec4 a_offset;
#endif
#ifdef FUR_COLOR_VERTEX
layout(location = 9) in vec3 a_color;     // the asset's linear colour factor
out vec3 v_color;
#endif
#ifdef FUR_COLOR_TEXTURE
layout(location = 10) in vec2 a_color_uv;  // where the asset's texture is sampled
out vec2 v_color_uv;
#endif

FUR_PLACED mat4 u_model;
FUR_PLACED mat3 u_normal_matrix;   // inverse transpose of u_model's 3x3
FUR_PLACED mat4 u_view_proj;
#ifdef FUR_BATCH
// each object's placement, FUR_BATCH_TEXELS vec4 (furscene.render.batch.placements): u_model's columns,
// u_normal_matrix's, u_view_proj's, (u_cam_pos, u_length), (u_radius_world, u_radius, 0, 0), (u_center, 0),
// (u_lean_dir, 0) (the wind's and the lean's where on)
uniform vec4 u_batch[FUR_BATCH * FUR_BATCH_TEXELS];
uniform int u_batch_layers;     // instances per object
flat out float u_radius_world;  // (the fragments' only)
  #if !defined(FUR_LIGHT_VERTEX) && !(defined(FUR_STRANDS) && (defined(FUR_VOLUME) || defined(FUR_JITTER)))
flat out vec3 u_cam_pos;        // (the fragments' only)
  #endif
#endif
uniform int u_layers;           // N
uniform int u_layer_first;      // layer of instance 0
uniform int u_layer_stride;     // layers between instances: 1 (shells), the slab for the sliced march

#ifdef FUR_HAIR_SPACING
out vec3 v_fur_map;           // the length and density maps at this vertex, and the hair spacing's scale
#elif defined(FUR_LENGTH_MAP) || defined(FUR_DENSITY_MAP)
out vec2 v_fur_map;           // the length and density maps at this vertex
#endif
#ifdef FUR_CONSERVE
out vec3 v_straight_pos;      // where the vertex would be unbent (hair coverage is conserved)
#endif
out vec3 v_world_pos;
out vec3 v_normal;
out vec3 v_tangent;
out vec3 v_binormal;
out vec2 v_uv;
out vec3 v_obj_pos;
flat out float v_h;
out float v_curvature;        // world units
out vec4 v_bend;              // the strand's tangential wind direction and tip angle (the march)
#if defined(FUR_STRANDS) && (defined(FUR_VOLUME) || defined(FUR_JITTER))
out float v_view_cos;         // |n.v|: the view's path through a layer (volume opacity, jittered heights)
  #ifndef FUR_LIGHT_VERTEX
FUR_PLACED vec3 u_cam_pos;
  #endif
#endif
#if defined(FUR_STRANDS) && defined(FUR_JITTER)
out vec3 v_jitter;            // jittered heights: the root's shift per unit of the drop below the layer
#endif

void main()
{
#ifdef FUR_BATCH
    int object = gl_InstanceID / max(u_batch_layers, 1);
    int layer = u_layer_first + (gl_InstanceID - object * max(u_batch_layers, 1)) * max(u_layer_stride, 1);
    int b = object * FUR_BATCH_TEXELS;
    u_model = mat4(u_batch[b], u_batch[b + 1], u_batch[b + 2], u_batch[b + 3]);
    u_normal_matrix = mat3(u_batch[b + 4].xyz, u_batch[b + 5].xyz, u_batch[b + 6].xyz);
    u_view_proj = mat4(u_batch[b + 7], u_batch[b + 8], u_batch[b + 9], u_batch[b + 10]);
    u_cam_pos = u_batch[b + 11].xyz;
    u_length = u_batch[b + 11].w;
    u_radius_world = u_batch[b + 12].x;
  #ifdef FUR_WIND
    u_radius = u_batch[b + 12].y;
    u_center = u_batch[b + 13].xyz;
  #endif
  #ifdef FUR_LEAN
    u_lean_dir = u_batch[b + 14].xyz;
  #endif
#else
    int layer = u_layer_first + gl_InstanceID * max(u_layer_stride, 1);
#endif
    float h = float(layer) / float(max(u_layers, 1));

#ifdef FUR_POSED
    // the pose moves the surface; a_position stays the rest pose the hairs are placed by
    vec3 p0 = (u_model * vec4(fur_pose_begin(a_position, a_normal), 1.0)).xyz;
    vec3 n = safe_normalize(u_normal_matrix * fur_pose_normal(a_normal), vec3(0.0, 0.0, 1.0));
    vec3 t = mat3(u_model) * fur_pose_direction(a_tangent.xyz);
    fur_pose_rest_frame(a_normal, a_tangent);
  #if defined(FUR_LEAN) && defined(FUR_SKINNED)
    fur_lean_pose(mat3(u_model), u_normal_matrix);   // the flow turns with the bones
  #endif
#else
    vec3 p0 = (u_model * vec4(a_position, 1.0)).xyz;
    vec3 n = safe_normalize(u_normal_matrix * a_normal, vec3(0.0, 0.0, 1.0));
    vec3 t = mat3(u_model) * a_tangent.xyz;
#endif
    // (a tangent along n: one made from n and the axis it is least along; a vertex computes both sides
    // of a choice, so the choice picks the axis, not one of two normalised crosses)
    bool off_x = abs(n.x) < 0.9;
    t = safe_normalize(t - n * dot(n, t), safe_normalize(cross(n, off_x ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0)),
                                                         off_x ? vec3(0.0, 1.0, 0.0) : vec3(0.0, 0.0, 1.0)));
    float w = a_tangent.w < 0.0 ? -1.0 : 1.0;

    vec3 extra = strand_extra(a_position, n);
    vec4 bend = strand_bend(p0, n, extra);
#ifdef FUR_HARD_EDGES
  #ifdef FUR_POSED
    vec3 m = safe_normalize(u_normal_matrix * fur_pose_normal(a_offset.xyz), n);
  #else
    vec3 m = safe_normalize(u_normal_matrix * a_offset.xyz, n);
  #endif
    vec3 p = p0 + a_offset.w * strand_offset(m, h, strand_bend(p0, m, strand_extra(a_position, m)));
    // (the causes that depend on the normal, the lean and gravity, take the shared direction m:
    // the split normals' would tear the shells apart)
#else
    vec3 p = p0 + strand_offset(n, h, bend);
#endif
#if defined(FUR_LENGTH_MAP) || defined(FUR_DENSITY_MAP)
  #ifdef FUR_HAIR_SPACING
    v_fur_map = vec3(strand_length_fraction(), a_fur_map.yz);
  #else
    v_fur_map = vec2(strand_length_fraction(), a_fur_map.y);
  #endif
#endif
#ifdef FUR_CONSERVE
  #ifdef FUR_HARD_EDGES
    v_straight_pos = p0 + a_offset.w * u_length * h * m;
  #else
    v_straight_pos = p0 + u_length * h * n;
  #endif
#endif
    v_bend = bend;

    v_world_pos = p;
#if defined(FUR_STRANDS) && (defined(FUR_VOLUME) || defined(FUR_JITTER))
    vec3 view = safe_normalize(u_cam_pos - p, n);
    v_view_cos = abs(dot(view, n));
#endif
#if defined(FUR_STRANDS) && (defined(FUR_JITTER) || defined(FUR_LIGHT_VERTEX))
    // the strand's angle at this height, theta h: its sine and cosine from the two sines bend_offsets
    // took (strand_offset: sin(theta h), and the half angle's, cos = 1 - 2 sin^2(theta h / 2)), no more
    // sines and cosines (llvmpipe evaluates each by a polynomial)
    float s_half = sin(0.5 * bend.w * h);
    vec2 cs_h = vec2(1.0 - 2.0 * s_half * s_half, sin(bend.w * h));
#endif
#if defined(FUR_STRANDS) && defined(FUR_JITTER)
    {
        // A fragment of this layer samples the strands dz below it along the view ray (fur_shell.frag): the
        // point's root lies back by the ray's lateral drift and the strand's own bend between the heights,
        // b(h) - b(h - dz) of the bend's offsets (bend_offsets), to first order dz b'(h_mid) with
        // b' = (cos, sin)(theta h), at the mean drop's midpoint h_mid (second order in dz: a slab is 1/N).
        // (cos, sin) of theta h_mid: theta h's turned back by the small angle d = theta (h - h_mid), at most
        // theta / (4 N), by its series to d^5 (within 3e-6 at N = 1, 1e-14 at 30)
        float d = bend.w * (h - max(h - 0.25 / float(max(u_layers, 1)), 0.0));
        float d2 = d * d;
        float cos_d = 1.0 - d2 * (0.5 - d2 / 24.0), sin_d = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0));
        vec2 cs = vec2(cs_h.x * cos_d + cs_h.y * sin_d, cs_h.y * cos_d - cs_h.x * sin_d);
        float cv = max(v_view_cos, FUR_JITTER_MIN_COS);
        v_jitter = -(view - n * dot(view, n)) * (u_length * cs.x / cv) + (u_length * cs.y) * bend.xyz;
    }
#endif
#ifdef FUR_LIGHT_VERTEX
    {
        // the smooth part of fur_shade_hair: the strand's direction at this height, the view, each light
        fur_skin_normal = n;
        vec3 t_hair = safe_normalize(cs_h.x * n + cs_h.y * bend.xyz, n);
        vec3 v = safe_normalize(u_cam_pos - p, n);
        v_light_ambient = (u_ambient + u_ambient_light) * fur_ambient_atten(h);
  #if FUR_N_LIGHTS > 0
        for (int i = 0; i < FUR_N_LIGHTS; ++i) {
            fur_hair_light(i, t_hair, n, p, h, v, v_light_rad[i], v_light_dir[i], v_light_spec[i]);
    #ifndef FUR_DEPTH
            v_light_rad[i] *= fur_atten(h, 1.0);
    #endif
        }
  #endif
    }
#endif
    v_normal = n;
    v_tangent = t;
    v_binormal = w * cross(n, t);
    v_uv = a_uv;
#ifdef FUR_COLOR_VERTEX
    v_color = a_color;
#endif
#ifdef FUR_COLOR_TEXTURE
    v_color_uv = a_color_uv;
#endif
    v_obj_pos = a_position;
    v_h = h;
    // curvature scales inversely with the model's (uniform part of its) scale
    v_curvature = a_curvature * pow(abs(determinant(u_normal_matrix)), 1.0 / 3.0);
    gl_Position = u_view_proj * vec4(p, 1.0);
}
