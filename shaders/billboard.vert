#version 330 core
// Sphere impostors, stage 1 of 3: one point per particle. Colours the point
// by its scalar through the colour map and moves it to view space; the
// geometry shader makes the quad, the fragment shader the sphere.

in vec3 position;
in float value;

uniform mat4 view;
// The scalar range spread over the colour map: x maps to its first texel,
// y to its last; values outside are clamped.
uniform vec2 value_range;
uniform sampler1D color_map;
// Multiplies the mapped colour (1 for the fluid; grey for walls).
uniform vec3 tint;

out vec3 vertex_color;

void main() {
    float span = max(value_range.y - value_range.x, 1e-30);
    float t = clamp((value - value_range.x) / span, 0.0, 1.0);
    // Texel centres, so t = 0 and t = 1 read the first and last texels exactly.
    float texels = float(textureSize(color_map, 0));
    vertex_color = tint * texture(color_map, (t * (texels - 1.0) + 0.5) / texels).rgb;
    gl_Position = view * vec4(position, 1.0);
}
