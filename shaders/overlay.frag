#version 330 core
// The overlay panel's pixels as rasterised on the CPU (row 0 at the top),
// blended over the frame by their alpha.

in vec2 texel;
uniform sampler2D panel;
out vec4 frag_color;

void main() {
    frag_color = texture(panel, texel);
}
