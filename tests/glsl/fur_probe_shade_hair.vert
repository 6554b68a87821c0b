#version 330 core
// Test probe (tests/test_fur_model.py): evaluates fur_shade_hair of
// fur_lighting_pars_fragment.glsl (FUR_KAJIYA_KAY) on given inputs, read back by transform feedback.

#include "fur_common.glsl"
#include "fur_lighting_pars_fragment.glsl"

layout(location = 0) in vec3 a_normal;
layout(location = 1) in vec3 a_pos;
layout(location = 2) in vec2 a_h;        // height, unused
layout(location = 3) in vec3 a_tangent;  // strand direction

out vec3 v_out;

void main()
{
    v_out = fur_shade_hair(a_normal, a_tangent, a_pos, a_h.x);
    gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
