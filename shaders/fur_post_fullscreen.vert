#version 330 core
// fur_post_fullscreen.vert: one triangle that covers the viewport, made from
// gl_VertexID alone (drawn with an empty VAO, no vertex buffer).
// Vertices (-1,-1), (3,-1), (-1,3): a single triangle has no diagonal seam
// where two would meet, and its clipped parts cost nothing.

void main()
{
    vec2 p = vec2(float((gl_VertexID & 1) << 2), float((gl_VertexID & 2) << 1)) - 1.0;
    gl_Position = vec4(p, 0.0, 1.0);
}
