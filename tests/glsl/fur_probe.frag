#version 330 core
// Test probe: nothing is rasterised (transform feedback only).
out vec4 frag_color;

void main()
{
    frag_color = vec4(0.0);
}
