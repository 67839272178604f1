#version 330 core
// Sphere impostors, stage 1 of 2: one point sprite per particle, a
// screen-aligned square that covers the sphere's silhouette, coloured by
// the particle's scalar through the colour map. A point is one primitive
// where a quad from a geometry shader was two triangles; with the fragment
// stage's cheaper ray (billboard.frag), Mesa's llvmpipe draws the 3D dam
// break's 31k spheres in about three quarters of the time (BENCHMARKS.md).
//
// Its side: orthographic, 2 r in the view plane. Perspective: along each
// of x and y, the planes through the eye that contain the other axis and
// touch the sphere bound its silhouette. In the (k, z) plane (k = x or y)
// the sphere is a circle of radius r about (c_k, c_z), at angle
// theta = atan(c_k / -c_z) from the view axis and distance rho, so its
// silhouette spans k / -z = tan(theta +- asin(r / rho)) along k; the
// square about the projected centre c_k / -c_z covers both spans exactly.
// A sprite wider than the GL's largest point (255 pixels on llvmpipe) is
// cut to a square that wide: a close-up from nearer than about 5 radii at
// 1280x720 shows the sphere's square cut.

in vec3 position;
in float value;

uniform mat4 view;
uniform mat4 projection;
uniform float radius;
// The framebuffer's size in pixels.
uniform vec2 viewport;
// The scalar range spread over the colour map: x maps to its first texel,
// y to its last; values outside are clamped.
uniform vec2 value_range;
uniform sampler1D color_map;
// Multiplies the mapped colour (1 for the fluid; grey for walls).
uniform vec3 tint;

out vec3 color;
flat out vec3 center;

void main() {
    float span = max(value_range.y - value_range.x, 1e-30);
    float t = clamp((value - value_range.x) / span, 0.0, 1.0);
    // Texel centres, so t = 0 and t = 1 read the first and last texels exactly.
    float texels = float(textureSize(color_map, 0));
    color = tint * texture(color_map, (t * (texels - 1.0) + 0.5) / texels).rgb;

    vec3 c = (view * vec4(position, 1.0)).xyz;
    center = c;
    gl_Position = projection * vec4(c, 1.0);
    vec2 scale = vec2(projection[0][0], projection[1][1]);
    // half the sprite's side in normalised device coordinates
    vec2 half_side = scale * radius;
    if (projection[3][3] == 0.0) {
        float depth = -c.z;
        if (depth <= radius) {
            // the sphere reaches the eye's plane: not drawn
            gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
            gl_PointSize = 1.0;
            return;
        }
        vec2 rho = sqrt(c.xy * c.xy + depth * depth);
        vec2 theta = atan(c.xy / depth);
        vec2 spread = asin(min(radius / rho, vec2(1.0)));
        vec2 centre = c.xy / depth;
        half_side = scale * max(abs(tan(theta + spread) - centre), abs(tan(theta - spread) - centre));
    }
    // half a pixel spare each side for the rasteriser's rounding
    gl_PointSize = max(half_side.x * viewport.x, half_side.y * viewport.y) + 1.0;
}
