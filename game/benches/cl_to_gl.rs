//! What the app pays per frame to move the particles from OpenCL to OpenGL
//! without cl_khr_gl_sharing: device -> host (the positions alone; the
//! `FluidView` the app reads: four buffers in device order; and, for
//! comparison, a whole `Frame` reordered by particle id in f64), then
//! host -> GL vertex buffer.
//!
//! `cargo bench -p game --bench cl_to_gl [-- PARTICLES]` (default 1M fluid
//! particles of the thesis scene, reflecting walls, so no boundary
//! particles). Medians of at least 5 repeats; prints the OpenCL device and
//! the GL renderer.

use std::error::Error;
use std::path::Path;
use std::time::Instant;

use engine::compute::OpenCLSystem;
use engine::render::{BillboardRenderer, Lighting, OpenGLSystem};
use game::components::WaterRenderDef;
use game::render::WaterParticles;
use game::scene::load_scene;
use game::sph::Simulation;

const REPEATS: usize = 5;

fn median_ms(mut f: impl FnMut() -> Result<(), Box<dyn Error>>) -> Result<f64, Box<dyn Error>> {
    let mut times = Vec::with_capacity(REPEATS);
    for _ in 0..REPEATS {
        let start = Instant::now();
        f()?;
        times.push(start.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    Ok(times[REPEATS / 2])
}

fn main() -> Result<(), Box<dyn Error>> {
    let target: f64 = match std::env::args().skip(1).find(|arg| !arg.starts_with("--")) {
        Some(n) => n.parse()?,
        None => 1e6,
    };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/thesis_default.ron");
    let mut scene = load_scene(&path)?;
    let volume: f64 = scene.fluid.iter().map(|b| (0..3).map(|a| b.max[a] - b.min[a]).product::<f64>()).sum();
    scene.spacing = (volume / target).cbrt();
    scene.validate().map_err(|issue| format!("{}: {}", issue.path.join("."), issue.message))?;
    let cl = OpenCLSystem::new(None)?;
    let mut sim = Simulation::new(&cl, &scene)?;
    sim.step()?;
    cl.finish()?;
    let gl = OpenGLSystem::headless(1280, 720)?;
    let mut renderer = BillboardRenderer::new(&gl, Lighting::default())?;
    println!("OpenCL: {}; GL: {}", cl.device().label(), gl.renderer());
    println!("{} fluid particles (median of {REPEATS})", sim.fluid_count());

    let positions = median_ms(|| {
        sim.pipeline().read(|b| &b.state.position)?;
        Ok(())
    })?;
    let velocities = median_ms(|| {
        sim.pipeline().read(|b| &b.state.velocity)?;
        Ok(())
    })?;
    let densities = median_ms(|| {
        sim.pipeline().read(|b| &b.state.density)?;
        Ok(())
    })?;
    println!("{:<44} {:>8.1} ms", "device -> host, velocities only", velocities);
    println!("{:<44} {:>8.1} ms", "device -> host, densities only", densities);
    let frame = median_ms(|| {
        sim.frame()?;
        Ok(())
    })?;
    let view = median_ms(|| {
        sim.fluid_view()?;
        Ok(())
    })?;
    let data = sim.fluid_view()?;
    let settings = WaterRenderDef::default();
    let upload = median_ms(|| {
        renderer.upload(&gl, &WaterParticles::new(&data, &scene, &settings).particles())?;
        gl.finish();
        Ok(())
    })?;
    println!("{:<44} {:>8.1} ms", "device -> host, positions only", positions);
    println!("{:<44} {:>8.1} ms", "device -> host, a whole Frame (by id, f64)", frame);
    println!("{:<44} {:>8.1} ms", "device -> host, the app's FluidView", view);
    println!("{:<44} {:>8.1} ms", "host -> GL vertex buffer (with colours)", upload);
    println!("{:<44} {:>8.1} ms", "per frame in the app (FluidView + upload)", view + upload);
    Ok(())
}
