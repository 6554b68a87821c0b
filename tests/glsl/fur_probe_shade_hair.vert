#version 330 core
// Test probe (tests/test_fur_model.py): evaluates fur_shade_hair (FUR_KAJIYA_KAY) or fur_shade
// of fur_lighting_pars_fragment.glsl on given inputs, with the strand pattern's skin normal
// (FUR_STRANDS), read back by transform feedback.

#include "fur_common.glsl"
#include "fur_lighting_pars_fragment.glsl"

layout(location = 0) in vec3 a_normal;
layout(location = 1) in vec3 a_pos;
layout(location = 2) in vec2 a_h;        // height, lean variance
layout(location = 3) in vec3 a_tangent;  // strand direction
layout(location = 4) in vec3 a_skin;     // the skin's normal

out vec3 v_out;

void main()
{
#ifdef FUR_STRANDS
    fur_skin_normal = a_skin;
#endif
#ifdef FUR_KAJIYA_KAY
    v_out = fur_shade_hair(a_normal, a_tangent, a_pos, a_h.x);
#else
    v_out = fur_shade(a_normal, a_pos, a_h.x, a_h.y);
#endif
    gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
