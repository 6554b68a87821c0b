#version 330 core
// Test probe (tests/test_fur_model.py): evaluates fur_strand_pars.glsl's
// functions on given inputs, read back by transform feedback.

#include "fur_common.glsl"
#include "fur_strand_pars.glsl"

layout(location = 0) in vec4 a_in;   // theta, h, s = sin(theta h), omc = 1 - cos(theta h)

out vec4 v_out;                      // bend_offsets(theta, h), bend_offsets_sc(theta, h, s, omc)

void main()
{
    v_out = vec4(bend_offsets(a_in.x, a_in.y), bend_offsets_sc(a_in.x, a_in.y, a_in.z, a_in.w));
    gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
