#version 330 core
// fur_fin.vert: a fin, the quad standing on a mesh edge from the skin
// (h = 0) to the fur's tips (h = 1), on the same strands as the shells, so
// the wind bends it with them. Faded out as the edge turns to face the
// camera (Lengyel et al. 2001): only edges near the silhouette show.

#include "fur_common.glsl"
#include "fur_pose_pars_vertex.glsl"
#include "fur_wind_pars_vertex.glsl"

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_tangent;
layout(location = 3) in vec2 a_uv;
layout(location = 4) in vec4 a_fin;       // x: h (0 or 1); yzw: edge normal
layout(location = 5) in vec3 a_midpoint;  // the edge's midpoint (the same for the fin's 4 vertices)
// the mesh's own look, as in fur_shell.vert (same locations)
#ifdef FUR_HARD_EDGES
layout(location = 8) in vec4 a_offset;
#endif
#ifdef FUR_COLOR_VERTEX
layout(location = 9) in vec3 a_color;
out vec3 v_color;
#endif
#ifdef FUR_COLOR_TEXTURE
layout(location = 10) in vec2 a_color_uv;
out vec2 v_color_uv;
#endif

uniform mat4 u_model;
uniform mat3 u_normal_matrix;
uniform mat4 u_view_proj;
uniform vec3 u_cam_pos;
uniform float u_fin_fade;                 // |edge normal . view| at which a fin is gone

#ifdef FUR_HAIR_SPACING
out vec3 v_fur_map;           // the length and density maps at this vertex, and the hair spacing's scale
#elif defined(FUR_LENGTH_MAP) || defined(FUR_DENSITY_MAP)
out vec2 v_fur_map;           // the length and density maps at this vertex
#endif
out vec3 v_world_pos;
out vec3 v_normal;
out vec3 v_tangent;
out vec3 v_binormal;
out vec2 v_uv;
out vec3 v_obj_pos;
out float v_h;
out float v_fade;
out vec4 v_bend;              // the strand's bend (strand lighting's direction)

void main()
{
    float h = a_fin.x;
#ifdef FUR_POSED
    vec3 pose_p = fur_pose_begin(a_position, a_normal);
    vec3 p0 = (u_model * vec4(pose_p, 1.0)).xyz;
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
    t = safe_normalize(t - n * dot(n, t), safe_normalize(cross(n, abs(n.x) < 0.9 ? vec3(1.0, 0.0, 0.0)
                                                                          : vec3(0.0, 1.0, 0.0)), vec3(0.0, 1.0, 0.0)));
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

    // the fade uses the edge's midpoint, so all four vertices of a fin agree
#ifdef FUR_POSED
    // the edge's midpoint moves with this vertex's pose (the two ends' poses differ a little)
    vec3 en = safe_normalize(u_normal_matrix * fur_pose_normal(a_fin.yzw), n);
    vec3 mid = (u_model * vec4(pose_p + fur_pose_direction(a_midpoint - a_position), 1.0)).xyz;
#else
    vec3 en = safe_normalize(u_normal_matrix * a_fin.yzw, n);
    vec3 mid = (u_model * vec4(a_midpoint, 1.0)).xyz;
#endif
    vec3 view = safe_normalize(u_cam_pos - mid, en);
    v_fade = 1.0 - smoothstep(0.0, max(u_fin_fade, 1e-4), abs(dot(en, view)));

    v_world_pos = p;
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
    v_bend = bend;
    gl_Position = u_view_proj * vec4(p, 1.0);
    // a fin facing the camera is invisible: collapse it (all four vertices
    // agree) so it is never rasterised
    if (v_fade <= 0.0) gl_Position = vec4(0.0, 0.0, -2.0, 1.0);
}
