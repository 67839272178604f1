//! `sph bench --render`: whole frames as the app makes them, headless: the
//! frame's SPH steps, the copy of the packed view from the device into the
//! GL vertex buffer, and the draw pass of the app's layers (the fluid with
//! the scene's outline) into a 1280 x 720 frame.

use std::time::Instant;

use engine::compute::OpenCLSystem;
use engine::render::OpenGLSystem;

use crate::components::WaterRenderDef;
use crate::error::GameError;
use crate::render::{BACKGROUND, FluidLayers, Overview, SNAPSHOT_SIZE, WaterParticles};
use crate::scene::Scene;
use crate::sph::{Simulation, Tuning};

/// The parts of the frames of one size, in milliseconds per frame (medians).
pub struct FrameTimes {
    pub fluid: usize,
    pub boundary: usize,
    pub step_ms: f64,
    pub copy_ms: f64,
    pub draw_ms: f64,
    pub frame_ms: f64,
    pub renderer: String,
}

impl FrameTimes {
    pub fn header() -> String {
        format!(
            "{:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>7}  GL renderer",
            "fluid", "boundary", "step ms", "copy ms", "draw ms", "frame ms", "fps"
        )
    }

    pub fn line(&self) -> String {
        format!(
            "{:>9} {:>9} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>7.1}  {}",
            self.fluid,
            self.boundary,
            self.step_ms,
            self.copy_ms,
            self.draw_ms,
            self.frame_ms,
            1e3 / self.frame_ms,
            self.renderer
        )
    }
}

/// Times `frames` frames of `substeps` steps each (after `warmup` frames),
/// coloured by speed as the app starts.
pub fn time_frames(
    cl: &OpenCLSystem,
    scene: &Scene,
    tuning: Tuning,
    substeps: u64,
    warmup: u64,
    frames: u64,
) -> Result<FrameTimes, GameError> {
    let mut sim = Simulation::with_tuning(cl, scene, tuning)?;
    let (width, height) = SNAPSHOT_SIZE;
    let mut gl = OpenGLSystem::headless(width, height)?;
    let mut layers = FluidLayers::new(&gl)?;
    let overview = Overview::new(scene, width as f32 / height as f32);
    let settings = WaterRenderDef::default();
    let field = WaterParticles::view_field(settings.color_field);
    let mut points = Vec::new();
    let radius = WaterParticles::packed(Vec::new(), scene, &settings).radius;
    layers.set_scene(&gl, scene, sim.boundary_positions(), radius)?;
    let (mut step, mut copy, mut draw, mut whole) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for frame in 0..warmup + frames {
        let started = Instant::now();
        let end = sim.steps() + substeps;
        while sim.steps() < end {
            sim.advance(end - sim.steps(), f64::INFINITY)?;
        }
        cl.finish()?;
        let stepped = Instant::now();
        sim.packed_view(field, &mut points)?;
        let particles = WaterParticles::packed(std::mem::take(&mut points), scene, &settings);
        layers.set_fluid(&gl, &particles)?;
        points = particles.points;
        let copied = Instant::now();
        gl.draw_pass(BACKGROUND, (overview.view, overview.projection), &[&layers])?;
        gl.finish();
        let drawn = Instant::now();
        if frame >= warmup {
            step.push((stepped - started).as_secs_f64() * 1e3);
            copy.push((copied - stepped).as_secs_f64() * 1e3);
            draw.push((drawn - copied).as_secs_f64() * 1e3);
            whole.push((drawn - started).as_secs_f64() * 1e3);
        }
    }
    Ok(FrameTimes {
        fluid: sim.fluid_count(),
        boundary: sim.particle_count() - sim.fluid_count(),
        step_ms: median(step),
        copy_ms: median(copy),
        draw_ms: median(draw),
        frame_ms: median(whole),
        renderer: gl.renderer().to_string(),
    })
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(f64::NAN)
}
