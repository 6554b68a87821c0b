#version 330 core
// Test probe (tests/test_hair_scale.py): the strands at the local hair
// spacing (fur_maps_pars_fragment.glsl, FUR_HAIR_SPACING) against the plain
// strands at the two octaves it stands between, read back by transform
// feedback. v_fur_map (the chunk's input) is a vertex input here.

#include "fur_common.glsl"
#include "fur_sample_pars_fragment.glsl"

layout(location = 0) in vec4 a_in;   // s, t, strand height h, the dither's pick

out vec4 o_out;   // the spaced strand's alpha, the plain strand's at 2^k and 2^(k+1) x the cells, the multiple

void main()
{
    g_fur_spacing_pick = a_in.w;
    vec2 o = fur_spacing_octaves();
    float fp = 0.05;                 // the pixel's footprint in cells of the body's lattice
    FurStrand s = fur_strand_uv_spaced(a_in.xy, a_in.z, fp);
    FurStrand a = fur_strand_uv(a_in.xy * o.x, a_in.z, fp * o.x);
    FurStrand b = fur_strand_uv(a_in.xy * (2.0 * o.x), a_in.z, fp * (2.0 * o.x));
    o_out = vec4(s.alpha, a.alpha, b.alpha, fur_spacing_multiple());
    gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
