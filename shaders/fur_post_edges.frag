#version 330 core
// fur_post_edges.frag: marks the outline of the object's skin (1) for the
// 'edges' blur; everything else is 0.
//
// A pixel is on the outline when it is background (window depth 1.0, the
// cleared value) and one of its four neighbours is not, or the other way
// round. The shells write no depth, so this is the skin's outline; the fur
// fringe lies on its background side, which is where the blur is added.

uniform sampler2D u_depth;

out float o_edge;

bool background_at(ivec2 p, ivec2 size)
{
    return texelFetch(u_depth, clamp(p, ivec2(0), size - 1), 0).r >= 1.0;
}

void main()
{
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 size = textureSize(u_depth, 0);
    bool bg = background_at(p, size);
    bool edge = bg != background_at(p + ivec2(1, 0), size) || bg != background_at(p - ivec2(1, 0), size)
             || bg != background_at(p + ivec2(0, 1), size) || bg != background_at(p - ivec2(0, 1), size);
    o_edge = edge ? 1.0 : 0.0;
}
