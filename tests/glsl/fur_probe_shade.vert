#version 330 core
// Test probe (tests/test_fur_model.py): evaluates fur_shade of
// fur_lighting_pars_fragment.glsl on given inputs, read back by transform feedback.

#include "fur_common.glsl"
#include "fur_lighting_pars_fragment.glsl"

layout(location = 0) in vec3 a_normal;
layout(location = 1) in vec3 a_pos;
layout(location = 2) in vec2 a_h_lean;   // height, lean variance

out vec3 v_out;

void main()
{
    v_out = fur_shade(a_normal, a_pos, a_h_lean.x, a_h_lean.y);
    gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
