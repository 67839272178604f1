//! Time to render one frame of sphere impostors offscreen (headless EGL),
//! rendering alone: the particles are uploaded once before timing.
//!
//! `cargo bench -p engine --bench render_frame [-- N,N,...]` (default
//! 100k, 1M and 4M particles). The particles fill a cube on a lattice,
//! touching, coloured by height, seen in perspective from the front at
//! 1280x720. Each time is one clear + draw until the GL finishes; the
//! median of the repeats is reported, with the upload time and the GL
//! renderer string.

use std::error::Error;
use std::time::{Duration, Instant};

use engine::render::{BillboardRenderer, Lighting, OpenGLSystem, Particles};
use glam::Vec3;
use glam::camera::rh::proj::opengl;
use glam::camera::rh::view::look_at_mat4;

const SIZES: [usize; 3] = [100_000, 1_000_000, 4_000_000];
const WIDTH: u32 = 1280;
const HEIGHT: u32 = 720;
/// Repeats per size: at least this many, and for at least `MIN_TIME`.
const MIN_REPEATS: usize = 3;
const MIN_TIME: Duration = Duration::from_secs(2);

fn main() -> Result<(), Box<dyn Error>> {
    let sizes = match std::env::args().skip(1).find(|arg| !arg.starts_with("--")) {
        Some(list) => list.split(',').map(str::parse).collect::<Result<Vec<usize>, _>>()?,
        None => SIZES.to_vec(),
    };
    let mut gl = OpenGLSystem::headless(WIDTH, HEIGHT)?;
    let mut renderer = BillboardRenderer::new(&gl, Lighting::default())?;
    println!("renderer: {} at {WIDTH}x{HEIGHT}", gl.renderer());
    println!("{:>10} {:>11} {:>12} {:>8}", "particles", "upload ms", "ms/frame", "frames");
    for n in sizes {
        let (points, radius) = lattice_cube(n);
        let particles = Particles { points: &points, value_range: [0.0, 1.0], radius };
        let upload = Instant::now();
        renderer.upload(&gl, &particles)?;
        gl.finish();
        let upload = upload.elapsed();

        let view = look_at_mat4(Vec3::new(0.4, 0.9, 2.4), Vec3::splat(0.5), Vec3::Y);
        let projection = opengl::perspective(45f32.to_radians(), WIDTH as f32 / HEIGHT as f32, 0.1, 10.0);
        let background = [0.08, 0.09, 0.11, 1.0];
        gl.draw_pass(background, (view, projection), &[&renderer])?;
        gl.finish();
        let mut times = Vec::new();
        let started = Instant::now();
        while times.len() < MIN_REPEATS || started.elapsed() < MIN_TIME {
            let start = Instant::now();
            gl.draw_pass(background, (view, projection), &[&renderer])?;
            gl.finish();
            times.push(start.elapsed());
        }
        times.sort();
        let median = times[times.len() / 2].as_secs_f64();
        println!("{n:>10} {:>11.1} {:>12.1} {:>8}", upload.as_secs_f64() * 1e3, median * 1e3, times.len());
    }
    Ok(())
}

/// `n` particles on a cubic lattice filling the unit cube (the last layer
/// partly filled), radius half the spacing, valued by height.
fn lattice_cube(n: usize) -> (Vec<[f32; 4]>, f32) {
    let side = (n as f64).cbrt().ceil() as usize;
    let spacing = 1.0 / side as f32;
    let points = (0..n)
        .map(|i| {
            let (x, y, z) = (i % side, (i / side) % side, i / (side * side));
            let [x, y, z] = [x, y, z].map(|k| (k as f32 + 0.5) * spacing);
            [x, y, z, y]
        })
        .collect();
    (points, 0.5 * spacing)
}
