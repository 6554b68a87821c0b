#version 330 core
// fur_polygon.frag: imitates the fur seen edge-on at the rim. Alpha comes
// from the distance to the centre (the height in the fur ring) and the
// angle around it (against the camera's up vector), through a sine and the
// fur's smoothstep; the normal leans away from the centre; the sine's
// phase follows the object's rotation so the rim seems to turn with it.

#include "fur_common.glsl"
#include "fur_function_pars.glsl"
#include "fur_lighting_pars_fragment.glsl"

in vec2 v_plane;
in vec3 v_world_pos;

uniform float u_radius;       // the sphere's radius, world
uniform float u_length;       // fur length, world
uniform float u_hairs;        // hairs around the rim
uniform float u_phase;        // follows the object's rotation (radians)
uniform vec3 u_right;
uniform vec3 u_up;

out vec4 frag_color;

void main()
{
    float d = length(v_plane);
    float h = (d - u_radius) / max(u_length, 1e-30);
    if (h <= 0.0 || h >= 1.0) discard;
    float angle = atan(v_plane.y, v_plane.x);
    // the report's form: a sine around the rim, thresholded like a shell
    float x = 0.5 + 0.5 * sin(u_hairs * angle + u_phase);
    float alpha = fur_alpha(x, h);
    vec3 radial = safe_normalize(v_plane.x * u_right + v_plane.y * u_up, u_up);
    vec3 toward = safe_normalize(u_cam_pos - v_world_pos, radial);
    vec3 n = safe_normalize(radial * (0.5 + 0.5 * h) + toward * (1.0 - 0.5 * h), toward);
    vec3 c = fur_shade(n, v_world_pos, h, 0.0);
    frag_color = clamp(vec4(pow(max(c, vec3(0.0)), vec3(1.0 / FUR_DISPLAY_GAMMA)), alpha), 0.0, 1.0);
}
