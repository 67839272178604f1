#version 330 core
// The overlay panel: a quad placed in pixels (origin top-left, y down),
// mapped to clip space for a target of `target_size` pixels.

in vec2 corner; // (0, 0) .. (1, 1) over the panel, y down

uniform vec2 panel_origin; // pixels from the target's top-left corner
uniform vec2 panel_size;   // pixels
uniform vec2 target_size;  // pixels

out vec2 texel;

void main() {
    texel = corner;
    vec2 pixel = panel_origin + corner * panel_size;
    vec2 ndc = vec2(2.0 * pixel.x / target_size.x - 1.0, 1.0 - 2.0 * pixel.y / target_size.y);
    gl_Position = vec4(ndc, 0.0, 1.0);
}
