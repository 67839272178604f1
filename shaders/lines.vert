#version 330 core
// Coloured line segments in world space (the domain's outline, obstacles,
// the floor): moved to clip space, the colour passed on.

in vec3 position;
in vec3 color;

uniform mat4 view;
uniform mat4 projection;

out vec3 line_color;

void main() {
    line_color = color;
    gl_Position = projection * view * vec4(position, 1.0);
}
