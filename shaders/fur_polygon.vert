#version 330 core
// fur_polygon.vert: the report's silhouette fix for the sphere: one
// camera-facing square through the object's centre, covering the bounding
// sphere and its fur. Four vertices from gl_VertexID (a triangle strip).

uniform mat4 u_view_proj;
uniform vec3 u_center;        // world
uniform vec3 u_right;         // camera right, world, unit
uniform vec3 u_up;            // camera up, world, unit
uniform float u_extent;       // half size: radius + fur length, with margin

out vec2 v_plane;             // position in the polygon, world units from the centre
out vec3 v_world_pos;

void main()
{
    vec2 corner = vec2((gl_VertexID & 1) == 0 ? -1.0 : 1.0, (gl_VertexID & 2) == 0 ? -1.0 : 1.0);
    v_plane = corner * u_extent;
    v_world_pos = u_center + v_plane.x * u_right + v_plane.y * u_up;
    gl_Position = u_view_proj * vec4(v_world_pos, 1.0);
}
