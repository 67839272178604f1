#version 330 core
// Sphere impostors, stage 2 of 3: a camera-facing quad that just covers the
// sphere's silhouette.
//
// Orthographic projection: a square of half-size `radius` in the view plane,
// centred on the sphere. Perspective projection: the silhouette is the cone
// from the eye tangent to the sphere; it touches the sphere along a circle of
// radius r * sqrt(d^2 - r^2) / d, centred at c * (1 - r^2 / d^2) (d = distance
// from the eye to the centre c), in the plane perpendicular to the view ray.
// The square circumscribing that circle covers every ray that hits the sphere.

layout(points) in;
layout(triangle_strip, max_vertices = 4) out;

uniform mat4 projection;
uniform float radius;

in vec3 vertex_color[];

out vec3 color;
flat out vec3 center;
out vec3 quad_point;

void main() {
    vec3 c = gl_in[0].gl_Position.xyz;
    vec3 middle = c;
    vec3 right = vec3(1.0, 0.0, 0.0);
    vec3 up = vec3(0.0, 1.0, 0.0);
    float half_size = radius;
    if (projection[3][3] == 0.0) {
        float d = length(c);
        if (d <= radius) {
            return; // the eye is inside the sphere: nothing to draw
        }
        vec3 toward = c / d;
        vec3 helper = abs(toward.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
        right = normalize(cross(toward, helper));
        up = cross(right, toward);
        middle = c * (1.0 - radius * radius / (d * d));
        half_size = radius * sqrt(d * d - radius * radius) / d;
    }
    for (int corner = 0; corner < 4; ++corner) {
        vec2 offset = vec2(corner % 2 == 0 ? -1.0 : 1.0, corner < 2 ? -1.0 : 1.0);
        quad_point = middle + half_size * (offset.x * right + offset.y * up);
        center = c;
        color = vertex_color[0];
        gl_Position = projection * vec4(quad_point, 1.0);
        EmitVertex();
    }
    EndPrimitive();
}
