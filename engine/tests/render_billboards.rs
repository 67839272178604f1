//! Sphere impostors drawn by Mesa (headless EGL, no display needed), checked
//! pixel by pixel: background, colour at the centre, projected radius, depth.
//! A failing test saves its image and prints the path.

use std::path::PathBuf;

use engine::render::{BillboardRenderer, ColorMap, Lighting, OpenGLSystem, Particles};
use glam::camera::rh::proj::opengl;
use glam::camera::rh::view::look_at_mat4;
use glam::{Mat4, Vec3};
use image::{Rgba, RgbaImage};

const BACKGROUND: [u8; 4] = [20, 30, 40, 255];

/// A square orthographic view of [-half, half]^2 looking down -Z from z = 5.
fn orthographic_view(half: f32) -> (Mat4, Mat4) {
    let view = look_at_mat4(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y);
    (view, opengl::orthographic(-half, half, -half, half, 0.1, 10.0))
}

/// Draws the particles into a `size` x `size` target and reads it back.
fn render(size: u32, particles: &Particles, (view, projection): (Mat4, Mat4)) -> (RgbaImage, Lighting) {
    let mut gl = OpenGLSystem::headless(size, size).expect("a headless EGL context (Mesa)");
    let mut renderer = BillboardRenderer::new(&gl, Lighting::default()).expect("the shaders build");
    renderer.upload(&gl, particles).expect("upload");
    gl.draw_pass(BACKGROUND.map(|c| c as f32 / 255.0), (view, projection), &[&renderer]).expect("draw");
    (gl.read_frame(), renderer.lighting())
}

/// Panics with `problems` after saving the image where a person can look
/// (`$RENDER_TEST_ARTIFACTS`, else a folder in the temp dir).
fn check(name: &str, image: &RgbaImage, problems: Vec<String>) {
    if problems.is_empty() {
        return;
    }
    let dir = std::env::var_os("RENDER_TEST_ARTIFACTS")
        .map_or_else(|| std::env::temp_dir().join("render-tests"), PathBuf::from);
    std::fs::create_dir_all(&dir).expect("artifact folder");
    let path = dir.join(format!("{name}.png"));
    image.save(&path).expect("save the failing image");
    panic!("{name}: {}\nimage saved to {}", problems.join("; "), path.display());
}

/// Half the number of non-background pixels in row `y`.
fn half_width_of_row(image: &RgbaImage, y: u32) -> f32 {
    (0..image.width()).filter(|&x| image.get_pixel(x, y).0 != BACKGROUND).count() as f32 / 2.0
}

/// Half the number of non-background pixels in column `x`.
fn half_height_of_column(image: &RgbaImage, x: u32) -> f32 {
    (0..image.height()).filter(|&y| image.get_pixel(x, y).0 != BACKGROUND).count() as f32 / 2.0
}

fn near(actual: Rgba<u8>, expected: [f32; 3], tolerance: i32) -> bool {
    let expected = expected.map(|c| (c * 255.0).round() as i32);
    (0..3).all(|i| (actual.0[i] as i32 - expected[i]).abs() <= tolerance)
}

/// The colour of value `t` where the sphere's normal faces the viewer.
fn facing_colour(t: f32, lighting: Lighting) -> [f32; 3] {
    let shade = lighting.ambient + lighting.diffuse * lighting.direction.normalize().z;
    ColorMap.rgb(t).map(|c| c * shade)
}

fn check_radius(image: &RgbaImage, centre: u32, expected: f32, problems: &mut Vec<String>) {
    let measured = [("row", half_width_of_row(image, centre)), ("column", half_height_of_column(image, centre))];
    for (axis, radius) in measured {
        if (radius - expected).abs() > 1.0 {
            problems.push(format!("radius along the {axis} {radius} px, expected {expected} px"));
        }
    }
}

#[test]
fn orthographic_sphere_has_its_colour_at_the_centre_and_the_expected_radius() {
    // 65 pixels over [-2, 2]: the origin falls on the centre of pixel 32.
    let (size, half, radius) = (65, 2.0, 0.5);
    let particles = Particles { points: &[[0.0, 0.0, 0.0, 1.0]], value_range: [0.0, 1.0], radius };
    let (image, lighting) = render(size, &particles, orthographic_view(half));

    let mut problems = Vec::new();
    for (x, y) in [(0, 0), (64, 64), (5, 32), (32, 60)] {
        if image.get_pixel(x, y).0 != BACKGROUND {
            problems.push(format!("pixel ({x}, {y}) is {:?}, not the background", image.get_pixel(x, y).0));
        }
    }
    let expected = facing_colour(1.0, lighting);
    if !near(*image.get_pixel(32, 32), expected, 2) {
        problems.push(format!("centre pixel {:?}, expected {expected:?} * 255", image.get_pixel(32, 32).0));
    }
    check_radius(&image, 32, radius * size as f32 / (2.0 * half), &mut problems);
    check("orthographic_sphere", &image, problems);
}

#[test]
fn a_tint_multiplies_the_mapped_colour() {
    let particles = Particles { points: &[[0.0, 0.0, 0.0, 0.5]], value_range: [0.0, 1.0], radius: 0.5 };
    let mut gl = OpenGLSystem::headless(65, 65).expect("a headless EGL context (Mesa)");
    let mut renderer = BillboardRenderer::new(&gl, Lighting::default()).expect("the shaders build");
    renderer.upload(&gl, &particles).expect("upload");
    renderer.set_tint(Vec3::new(0.45, 0.45, 0.5));
    let (view, projection) = orthographic_view(2.0);
    gl.draw_pass(BACKGROUND.map(|c| c as f32 / 255.0), (view, projection), &[&renderer]).expect("draw");
    let image = gl.read_frame();
    let white = facing_colour(0.5, renderer.lighting());
    let expected = [white[0] * 0.45, white[1] * 0.45, white[2] * 0.5];
    let mut problems = Vec::new();
    if !near(*image.get_pixel(32, 32), expected, 2) {
        problems.push(format!("centre pixel {:?}, expected {expected:?} * 255", image.get_pixel(32, 32).0));
    }
    check("tinted_sphere", &image, problems);
}

#[test]
fn perspective_sphere_covers_its_tangent_cone() {
    // Seen from distance d, a sphere of radius r subtends asin(r / d).
    let (size, fov, distance, radius) = (81, 60f32.to_radians(), 4.0f32, 1.0f32);
    let view = look_at_mat4(Vec3::new(0.0, 0.0, distance), Vec3::ZERO, Vec3::Y);
    let projection = opengl::perspective(fov, 1.0, 0.1, 20.0);
    let particles = Particles { points: &[[0.0, 0.0, 0.0, 0.0]], value_range: [0.0, 1.0], radius };
    let (image, lighting) = render(size, &particles, (view, projection));

    let mut problems = Vec::new();
    let expected = facing_colour(0.0, lighting);
    if !near(*image.get_pixel(40, 40), expected, 2) {
        problems.push(format!("centre pixel {:?}, expected {expected:?} * 255", image.get_pixel(40, 40).0));
    }
    let expected_radius = (radius / distance).asin().tan() / (fov / 2.0).tan() * size as f32 / 2.0;
    check_radius(&image, 40, expected_radius, &mut problems);
    check("perspective_sphere", &image, problems);
}

#[test]
fn the_nearer_surface_wins_where_spheres_overlap() {
    // Red A at the origin, blue B behind it at x = 1, both of radius 1. Near
    // A's centre A's surface is nearer; near B's centre B's is (z 0.80 against
    // 0.44 at x = 0.9), though B's centre is farther: only a per-pixel sphere
    // depth gets both right. Either drawing order must give the same image.
    let (size, half) = (101, 2.5);
    let pixel = |x: f32| ((x + half) / (2.0 * half) * size as f32 - 0.5).round() as u32;
    let red = |p: &Rgba<u8>| p.0[0] > 100 && p.0[2] < 20;
    let blue = |p: &Rgba<u8>| p.0[2] > 100 && p.0[0] < 20;
    for (name, points) in [
        ("overlap_a_first", [[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, -0.2, 0.0]]),
        ("overlap_b_first", [[1.0, 0.0, -0.2, 0.0], [0.0, 0.0, 0.0, 1.0]]),
    ] {
        let particles = Particles { points: &points, value_range: [0.0, 1.0], radius: 1.0 };
        let (image, _) = render(size, &particles, orthographic_view(half));
        let row = pixel(0.0);
        let (at_a, at_b) = (image.get_pixel(pixel(0.1), row), image.get_pixel(pixel(0.9), row));
        let mut problems = Vec::new();
        if !red(at_a) {
            problems.push(format!("at x = 0.1 expected red (A), got {:?}", at_a.0));
        }
        if !blue(at_b) {
            problems.push(format!("at x = 0.9 expected blue (B), got {:?}", at_b.0));
        }
        check(name, &image, problems);
    }
}

#[test]
fn threads_render_side_by_side_each_with_its_own_context() {
    let threads: Vec<_> = (0..4)
        .map(|i| {
            std::thread::spawn(move || {
                let value = i as f32 / 3.0;
                let particles = Particles { points: &[[0.0, 0.0, 0.0, value]], value_range: [0.0, 1.0], radius: 0.5 };
                let (image, lighting) = render(33, &particles, orthographic_view(1.0));
                let expected = facing_colour(value, lighting);
                assert!(near(*image.get_pixel(16, 16), expected, 3), "thread {i}: {:?}", image.get_pixel(16, 16));
            })
        })
        .collect();
    for thread in threads {
        thread.join().expect("a rendering thread panicked");
    }
}

#[test]
fn bad_input_is_an_error_not_a_crash() {
    let gl = OpenGLSystem::headless(8, 8).expect("a headless EGL context (Mesa)");
    let mut renderer = BillboardRenderer::new(&gl, Lighting::default()).expect("the shaders build");
    let flat = Particles { points: &[[0.0; 4]], value_range: [0.0, 1.0], radius: 0.0 };
    assert!(renderer.upload(&gl, &flat).expect_err("zero radius").to_string().contains("radius"));
    assert!(OpenGLSystem::headless(0, 8).is_err(), "a 0x8 frame");
}

#[test]
fn an_off_axis_perspective_sphere_is_drawn_whole() {
    // A sphere near a corner of a 90-degree view projects to an ellipse
    // wider than its distance says and off its projected centre (here by
    // about 3 pixels at its outer edge); every pixel whose ray hits it (cast
    // here, on the CPU) must be drawn, and no other, but for those the
    // silhouette grazes.
    let (size, fov, radius) = (101u32, 90f32.to_radians(), 0.7f32);
    let view = look_at_mat4(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y);
    let projection = opengl::perspective(fov, 1.0, 0.1, 20.0);
    // (1.9, -1.6, -3.0) in view space
    let centre = Vec3::new(1.9, -1.6, 1.0);
    let particles = Particles { points: &[[centre.x, centre.y, centre.z, 0.0]], value_range: [0.0, 1.0], radius };
    let (image, _) = render(size, &particles, (view, projection));

    let (c, inverse) = (view.transform_point3(centre), projection.inverse());
    let mut problems = Vec::new();
    let mut hits = 0;
    for y in 0..size {
        for x in 0..size {
            // the pixel's centre; image rows run top down
            let ndc =
                Vec3::new((x as f32 + 0.5) / size as f32 * 2.0 - 1.0, 1.0 - (y as f32 + 0.5) / size as f32 * 2.0, -1.0);
            let direction = inverse.project_point3(ndc).normalize();
            let b = -direction.dot(c);
            // how far inside the silhouette the ray passes, as a fraction of the radius
            let inside = (b * b - (c.length_squared() - radius * radius)) / (radius * radius);
            let drawn = image.get_pixel(x, y).0 != BACKGROUND;
            hits += drawn as usize;
            if inside.abs() > 0.05 && drawn != (inside > 0.0) {
                problems.push(format!(
                    "pixel ({x}, {y}) drawn {drawn}, its ray {} the sphere",
                    if inside > 0.0 { "hits" } else { "misses" }
                ));
            }
        }
    }
    if hits < 100 {
        problems.push(format!("only {hits} pixels drawn"));
    }
    problems.truncate(5);
    check("off_axis_perspective_sphere", &image, problems);
}

#[test]
fn a_small_orthographic_sphere_far_from_the_eye_keeps_its_outline() {
    // 50 m from the eye a sphere 2 cm across: its outline must be the disc
    // of its radius (a ray test that subtracts squared distances from the
    // eye loses it in float there), pixel by pixel but for those it grazes.
    let (size, half, radius) = (101u32, 0.04f32, 0.02f32);
    let view = look_at_mat4(Vec3::new(0.0, 0.0, 50.0), Vec3::ZERO, Vec3::Y);
    let projection = opengl::orthographic(-half, half, -half, half, 0.1, 100.0);
    let centre = [0.006f32, -0.004];
    let particles = Particles { points: &[[centre[0], centre[1], 0.0, 0.0]], value_range: [0.0, 1.0], radius };
    let (image, _) = render(size, &particles, (view, projection));
    let mut problems = Vec::new();
    for y in 0..size {
        for x in 0..size {
            let world = |k: u32| (k as f32 + 0.5) / size as f32 * 2.0 * half - half;
            let (dx, dy) = (world(x) - centre[0], -world(y) - centre[1]);
            let inside = 1.0 - (dx * dx + dy * dy) / (radius * radius);
            let drawn = image.get_pixel(x, y).0 != BACKGROUND;
            if inside.abs() > 0.05 && drawn != (inside > 0.0) {
                problems.push(format!("pixel ({x}, {y}) drawn {drawn}, inside the disc {}", inside > 0.0));
            }
        }
    }
    problems.truncate(5);
    check("far_orthographic_sphere", &image, problems);
}
