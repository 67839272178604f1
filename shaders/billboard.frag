#version 330 core
// Sphere impostors, stage 2 of 2: casts the fragment's view ray against the
// sphere (from the eye for a perspective projection; along -Z from the
// sphere's own depth for an orthographic one), discards misses, shades the hit with ambient +
// diffuse light and writes the hit's depth so overlapping spheres
// intersect properly. The ray and the depth come from the projection's
// entries, not from matrix products: the fragment stage is most of a
// frame on a software rasteriser.

uniform mat4 projection;
uniform vec2 viewport;
uniform float radius;
// View space, unit length, pointing towards the light.
uniform vec3 light_direction;
uniform float ambient;
uniform float diffuse;
// 1: opaque; below 1 the sphere is blended over what lies behind it.
uniform float opacity;

in vec3 color;
flat in vec3 center;

out vec4 frag_color;

void main() {
    vec2 ndc = 2.0 * gl_FragCoord.xy / viewport - 1.0;
    vec2 scale = vec2(projection[0][0], projection[1][1]);
    bool perspective = projection[3][3] == 0.0;
    vec3 origin, direction;
    if (perspective) {
        // x_ndc = (P00 x + P20 z) / -z: the ray through the eye and (x, y, -1)
        origin = vec3(0.0);
        direction = normalize(vec3((ndc + vec2(projection[2][0], projection[2][1])) / scale, -1.0));
    } else {
        // x_ndc = P00 x + P30
        origin = vec3((ndc - vec2(projection[3][0], projection[3][1])) / scale, center.z);
        direction = vec3(0.0, 0.0, -1.0);
    }
    vec3 to_origin = origin - center;
    float b = dot(to_origin, direction);
    // r^2 less the squared distance from the centre to the ray's line (the
    // cross product's, not |o - c|^2 - b^2: that difference of two large
    // numbers lost the sphere's edge in float far from the eye)
    vec3 off_line = cross(to_origin, direction);
    float discriminant = radius * radius - dot(off_line, off_line);
    if (discriminant < 0.0) {
        discard;
    }
    vec3 hit = origin + (-b - sqrt(discriminant)) * direction;
    vec3 normal = (hit - center) / radius;
    float light = ambient + diffuse * max(dot(normal, light_direction), 0.0);
    frag_color = vec4(color * light, opacity);

    // z_ndc = (P22 z + P32) / -z (perspective) or P22 z + P32 (orthographic)
    float depth = projection[2][2] * hit.z + projection[3][2];
    float ndc_depth = perspective ? depth / -hit.z : depth;
    gl_FragDepth = 0.5 * (gl_DepthRange.diff * ndc_depth + gl_DepthRange.near + gl_DepthRange.far);
}
