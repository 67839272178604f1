use std::process::ExitCode;
use std::time::Instant;

use engine::compute::OpenCLSystem;

use super::CliError;
use super::run::scene_with_spacing;
use crate::scene::SmoothingLength;
use crate::sph::{Simulation, Stage, Tuning};

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// OpenCL device: a substring of "platform / device".
    #[arg(long)]
    pub device: Option<String>,
    /// The scene to time (its fluid volume sets the spacing for each size).
    #[arg(long, default_value = "data/scenes/dam_break_3d.ron")]
    pub scene: std::path::PathBuf,
    /// Target fluid particle counts.
    #[arg(long, value_delimiter = ',', default_values_t = [16_000usize, 130_000, 1_000_000])]
    pub sizes: Vec<usize>,
    /// Timed steps per size.
    #[arg(long, default_value_t = 20)]
    pub steps: u64,
    /// Untimed steps before timing (lets a GPU reach its clocks).
    #[arg(long, default_value_t = 3)]
    pub warmup: u64,
    /// Override the smoothing length, in spacings (e.g. 2.0 to match DualSPHysics's h = 2 dp).
    #[arg(long)]
    pub smoothing: Option<f64>,
    /// Override neighbours_to_find (raise it with the smoothing length).
    #[arg(long)]
    pub neighbours: Option<u32>,
    /// Work-group size of the particle kernels (default: per device kind).
    #[arg(long)]
    pub work_group: Option<usize>,
    /// Neighbour map layout: k-major (`true`) or particle-major (`false`); default per device kind.
    #[arg(long)]
    pub interleaved: Option<bool>,
}

/// `sph bench`: ms per step per kernel and particle-steps per second at
/// each size, on one device.
pub fn bench(args: &BenchArgs) -> Result<ExitCode, CliError> {
    let cl = OpenCLSystem::new(args.device.as_deref())?;
    let base = scene_with_spacing(&args.scene, None)?;
    let volume: f64 = base.fluid.iter().map(|b| (0..3).map(|a| b.max[a] - b.min[a]).product::<f64>()).sum();
    println!("device: {}", cl.device().label());
    println!("scene: {} ({} timed steps after {} warm-up steps)", base.name, args.steps, args.warmup);
    let default = Tuning::for_device(cl.device());
    println!(
        "work group {}, neighbour map {}",
        args.work_group.unwrap_or(default.work_group),
        if args.interleaved.unwrap_or(default.interleaved_neighbours) { "k-major" } else { "particle-major" }
    );
    let mut header = format!("{:>9} {:>9} {:>9}", "fluid", "boundary", "spacing");
    for stage in Stage::ALL {
        header += &format!(" {:>9}", short(stage));
    }
    header += &format!(" {:>9} {:>11} {:>11}", "total ms", "wall ms", "fluid p-s/s");
    println!("{header}");
    for &target in &args.sizes {
        let spacing = (volume / target as f64).cbrt();
        let mut scene = scene_with_spacing(&args.scene, Some(spacing))?;
        if let Some(k) = args.smoothing {
            scene.physics.smoothing_length = SmoothingLength::Spacings(k);
        }
        if let Some(n) = args.neighbours {
            scene.physics.neighbours_to_find = Some(n);
        }
        scene.validate().map_err(|issue| CliError::Usage(format!("{}: {}", issue.path.join("."), issue.message)))?;
        let default = Tuning::for_device(cl.device());
        let tuning = Tuning {
            work_group: args.work_group.unwrap_or(default.work_group),
            interleaved_neighbours: args.interleaved.unwrap_or(default.interleaved_neighbours),
        };
        let mut sim = Simulation::with_tuning(&cl, &scene, tuning)?;
        for _ in 0..args.warmup {
            sim.step()?;
        }
        cl.finish()?;
        sim.pipeline_mut().enable_timings();
        let started = Instant::now();
        for _ in 0..args.steps {
            sim.step()?;
        }
        cl.finish()?;
        let wall_ms = started.elapsed().as_secs_f64() * 1e3 / args.steps as f64;
        let timings = sim.pipeline().timings().cloned().unwrap_or_default();
        let mut line =
            format!("{:>9} {:>9} {:>9.5}", sim.fluid_count(), sim.particle_count() - sim.fluid_count(), spacing);
        for stage in Stage::ALL {
            line += &format!(" {:>9.3}", timings.per_step(stage));
        }
        let rate = sim.fluid_count() as f64 / (wall_ms * 1e-3);
        line += &format!(" {:>9.3} {:>11.3} {:>11.3e}", timings.total_per_step(), wall_ms, rate);
        println!("{line}");
        let overflow = sim.pipeline().overflow()?;
        if overflow > 0 {
            println!(
                "          ({overflow} particles hit neighbours_to_find = {})",
                scene.physics.neighbour_list_length().unwrap_or(0)
            );
        }
    }
    println!("(per-kernel columns: device ms per step from profiling events; sort: host-timed around its kernels)");
    Ok(ExitCode::SUCCESS)
}

fn short(stage: Stage) -> &'static str {
    match stage {
        Stage::HashParticles => "hash",
        Stage::Sort => "sort",
        Stage::SortPostPass => "reorder",
        Stage::FindIndex => "index",
        Stage::IndexPostPass => "idx_post",
        Stage::NeighbourMap => "neighbour",
        Stage::DensityRate => "rate",
        Stage::DensityPressure => "density",
        Stage::Acceleration => "accel",
        Stage::Health => "health",
        Stage::Snapshot => "snapshot",
        Stage::Integrate => "integrate",
        Stage::Shift => "shift",
    }
}
