use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use engine::compute::OpenCLSystem;
use engine::data::DataError;

use crate::components::{GameContext, WaterModel, WaterModelDef};
use crate::error::GameError;
use crate::output::{DensityFigures, FailedState, FrameFormat, Outcome, Summary};
use crate::probe::ProbeRecorder;
use crate::scene::{Scene, TimeStep, limits, load_scene_at};
use crate::sph::distributed::launched_ranks;
use crate::sph::{End, Sampler, Simulation, SimulationError, Stage, Stop, drive, interrupt};

use super::film::MovieWriter;
pub use super::progress::progress_bar;
use super::resume::{self, CheckpointWriter, Shared};
use super::run_outputs::{FrameWriter, write_last_state, write_probes};
use super::verbosity::{detail, say};
use super::{exit, run_folder};

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The scene file (data/scenes/*.ron).
    pub scene: PathBuf,
    /// OpenCL device: a substring of "platform / device" (see `sph devices`).
    #[arg(long)]
    pub device: Option<String>,
    /// Number of steps to run.
    #[arg(long, conflicts_with = "until")]
    pub steps: Option<u64>,
    /// Simulated seconds to run [default: 1, unless --steps].
    #[arg(long)]
    pub until: Option<f64>,
    /// Output folder.
    #[arg(long, default_value = "out/run")]
    pub out: PathBuf,
    /// Write a frame every this many simulated seconds (0: first and last only).
    #[arg(long, default_value_t = 0.0)]
    pub every: f64,
    /// Frame file format.
    #[arg(long, value_enum, default_value_t = FrameFormat::Csv)]
    pub format: FrameFormat,
    /// Override the scene's particle spacing (metres); the smoothing length
    /// and a fixed time step scale with it.
    #[arg(long)]
    pub spacing: Option<f64>,
    /// Force a fixed time step of this many seconds.
    #[arg(long, conflicts_with = "cfl")]
    pub dt: Option<f64>,
    /// Override the CFL number of an adaptive time step.
    #[arg(long)]
    pub cfl: Option<f64>,
    /// Clear another run's outputs from `--out` first (without it, such a
    /// folder is refused).
    #[arg(long)]
    pub overwrite: bool,
    /// Run even when the run is expected to take more than 10^8 steps.
    #[arg(long)]
    pub force: bool,
    /// Also write the boundary particles (walls and obstacles) once, as
    /// `walls.csv` / `.vtp` / `.vtk` in the frames' format.
    #[arg(long)]
    pub walls: bool,
    /// Write `checkpoint.bin` into `--out` every this many simulated seconds.
    #[arg(long)]
    pub checkpoint_every: Option<f64>,
    /// Go on from the checkpoint in `--out` (same scene and options), as if
    /// the run had not stopped; the frames and probes carry on.
    #[arg(long, conflicts_with = "overwrite")]
    pub resume: bool,
    /// Also film the run into this movie (e.g. run.mp4; H.264 by ffmpeg,
    /// or `SPH_FFMPEG`'s program; without ffmpeg, its frames as PNGs in
    /// `<name>_frames/`), drawn as `preview.png` is, at 25 frames a second.
    #[arg(long, conflicts_with = "resume")]
    pub movie: Option<PathBuf>,
    /// Simulated seconds between the movie's frames [default: 0.04, real
    /// time at 25 frames a second].
    #[arg(long, requires = "movie")]
    pub movie_every: Option<f64>,
}

/// Applies `--dt` / `--cfl` to the scene's time step and validates the result.
fn with_time_step(mut scene: Scene, path: &Path, dt: Option<f64>, cfl: Option<f64>) -> Result<Scene, GameError> {
    match (dt, cfl, &mut scene.physics.time_step) {
        (Some(dt), _, step) => *step = TimeStep::Fixed(dt),
        (None, Some(cfl), TimeStep::Adaptive { cfl: c, .. }) => *c = cfl,
        (None, Some(_), TimeStep::Fixed(_)) => {
            return Err(GameError::Usage(format!(
                "--cfl needs a scene with an adaptive time step; {} has a fixed one",
                path.display()
            )));
        }
        (None, None, _) => return Ok(scene),
    }
    scene.validate().map_err(|issue| {
        DataError::new(path, None, format!("with --dt/--cfl: {}: {}", issue.path.join("."), issue.message))
    })?;
    Ok(scene)
}

/// `sph run SCENE ...` (never a window: `sph app` opens one).
pub fn run(args: &RunArgs) -> Result<ExitCode, GameError> {
    let scene = load_scene_at(&args.scene, args.spacing)?;
    let scene = with_time_step(scene, &args.scene, args.dt, args.cfl)?;
    let (steps, until) = match (args.steps, args.until) {
        (Some(n), _) => (Some(n), None),
        (None, Some(t)) if t > 0.0 && t.is_finite() => (None, Some(t)),
        (None, Some(t)) => {
            return Err(GameError::Usage(format!("--until must be a positive number of seconds, found {t}")));
        }
        (None, None) => (None, Some(1.0)),
    };
    if !args.every.is_finite() || args.every < 0.0 {
        return Err(GameError::Usage(format!("--every must be zero or positive, found {}", args.every)));
    }
    if args.every > 0.0 && args.every < scene.time_floor() {
        return Err(GameError::Usage(format!(
            "--every {:e} s is below the scene's floor of {:.3e} s (a fraction {:e} of h / c0)",
            args.every,
            scene.time_floor(),
            limits::TIME_FLOOR
        )));
    }
    let expected = match (steps, until) {
        (Some(n), _) => n as f64,
        (None, t) => scene.expected_steps(t.unwrap_or(1.0)),
    };
    if expected > limits::MAX_EXPECTED_STEPS && !args.force {
        return Err(GameError::Usage(format!(
            "this run is expected to take {expected:.3e} steps (over {:e}); pass --force to run it anyway",
            limits::MAX_EXPECTED_STEPS
        )));
    }
    if let Some(every) = args.checkpoint_every
        && !(every.is_finite() && every >= scene.time_floor())
    {
        return Err(GameError::Usage(format!(
            "--checkpoint-every must be at least the scene's floor of {:.3e} s, found {every}",
            scene.time_floor()
        )));
    }
    let stop = match (steps, until) {
        (Some(n), _) => Stop::Steps(n),
        (_, Some(t)) => Stop::Time(t),
        (None, None) => unreachable!("a default stop time is set above"),
    };
    if let Some(ranks) = launched_ranks().filter(|&ranks| ranks > 1) {
        return super::run_ranks::run(args, &scene, stop, ranks);
    }
    if args.resume {
        if !args.out.join(resume::CHECKPOINT).exists() {
            return Err(GameError::Usage(format!("--resume: {} holds no {}", args.out.display(), resume::CHECKPOINT)));
        }
    } else {
        run_folder::prepare_out(&args.out, args.overwrite)?;
    }
    if let Some(warning) = &scene.warning {
        say!("warning: {warning}");
    }
    let cl = OpenCLSystem::new(args.device.as_deref())?;
    if let Some(notice) = cl.notice() {
        say!("note: {notice}");
    }
    // the fluid lives in a WaterModel, as the app's water actor holds it
    let context = GameContext { cl: Some(cl.clone()) };
    let settings = WaterModelDef { scene: args.scene.clone() };
    let mut model = WaterModel::with_scene(&context, settings, scene.clone(), &args.scene)?;
    let sim = model.simulation_mut().ok_or_else(|| GameError::Usage("the model was built without a device".into()))?;
    sim.pipeline_mut().enable_timings();
    detail!("kernel options: {}", sim.model().defines().options());
    say!(
        "{}: {} fluid + {} boundary particles on {}",
        scene.name,
        sim.fluid_count(),
        sim.particle_count() - sim.fluid_count(),
        cl.device().label()
    );
    if let Some((crate::sph::Placement::Host, bytes)) = sim.snapshot() {
        say!(
            "the retry snapshot ({:.0} MiB) is kept in host memory: the device has room for the step's buffers only",
            bytes as f64 / (1u64 << 20) as f64
        );
    }

    if args.walls {
        let walls = sim.boundary_frame()?;
        let path = args.format.write_named(&args.out, "walls", &walls)?;
        say!("wrote {} ({} boundary particles)", path.display(), walls.position.len());
    }
    let progress = progress_bar(stop);
    interrupt::stop_on_signals();
    let started = Instant::now();
    let mut frames = FrameWriter::new(&args.out, args.format, args.every);
    let mut probes = ProbeRecorder::new(&scene);
    if args.resume {
        *sim = resume::resume(&cl, &scene, &args.out, &mut frames, &mut probes)?;
        sim.pipeline_mut().enable_timings();
    }
    let (frames, probes) = (RefCell::new(frames), RefCell::new(probes));
    let (mut frame_sampler, mut probe_sampler) = (Shared(&frames), Shared(&probes));
    let mut checkpoints = args.checkpoint_every.map(|every| CheckpointWriter {
        path: args.out.join(resume::CHECKPOINT),
        every,
        frames: &frames,
        probes: &probes,
    });
    let mut movie = args.movie.as_deref().map(|path| MovieWriter::start(path, &scene, args.movie_every)).transpose()?;
    let mut samplers: Vec<&mut dyn Sampler<GameError>> = vec![&mut frame_sampler];
    if !probes.borrow().set.is_empty() {
        samplers.push(&mut probe_sampler);
    }
    if let Some(writer) = &mut checkpoints {
        samplers.push(writer);
    }
    if let Some(writer) = &mut movie {
        samplers.push(writer);
    }
    let end = match drive(sim, stop, &mut samplers, &progress) {
        Ok(end) => end,
        Err(GameError::Output(error)) => {
            // the run stops at a write error; the summary says so if it can
            progress.finish_and_clear();
            let outcome = Outcome::Error { cause: error.to_string() };
            let _ = summarise(sim, &cl, started.elapsed().as_secs_f64(), outcome)
                .map(|summary| summary.write(&args.out.join("summary.json")));
            return Err(error.into());
        }
        Err(e) => return Err(e),
    };
    drop(samplers);
    if let Some(writer) = movie {
        writer.finish()?;
    }
    write_probes(&args.out, &probes.into_inner(), &scene)?;
    let frames = frames.into_inner().written;
    progress.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let outcome = Outcome::ended(&end, sim.retries(), sim.steps(), sim.time());
    let summary = summarise(sim, &cl, wall, outcome)?;
    summary.write(&args.out.join("summary.json"))?;
    let unstable_frame = write_last_state(args, &end, &sim.frame()?, &scene)?;
    say!(
        "{} steps, {:.3} s simulated in {:.1} s ({:.3e} particle-steps/s); wrote {frames} frames to {}",
        summary.steps,
        summary.simulated_seconds,
        wall,
        summary.particle_steps_per_second,
        args.out.display()
    );
    let percent = |x: f64| format!("{:.2}%", 100.0 * x);
    match (summary.max_rarefaction, summary.mean_density_error) {
        (Some(rarefaction), Some(mean)) => say!(
            "density against rest: max compression {} (rho/rho0 - 1), max rarefaction {} (1 - rho/rho0, at free \
             surfaces), mean |rho/rho0 - 1| {}; {} particles escaped",
            percent(summary.max_compression),
            percent(rarefaction),
            percent(mean),
            summary.escaped_particles
        ),
        _ => say!(
            "density against rest at the last state that passed the watch: max compression {}",
            percent(summary.max_compression)
        ),
    }
    if summary.neighbour_overflow > 0 {
        eprintln!(
            "warning: {} particles had more neighbours than neighbours_to_find = {} in the last step; raise it in the scene",
            summary.neighbour_overflow,
            scene.physics.neighbour_list_length().unwrap_or(0)
        );
    }
    // an unstable run's line gives its retries itself
    if sim.retries() > 0 && !matches!(end, End::Unstable(_)) {
        say!("recovered: {} retries of a failed step with a halved time step", sim.retries());
    }
    match &end {
        End::Finished => {}
        End::Unstable(instability) => {
            eprintln!("{instability}");
            if let Some(path) = unstable_frame {
                say!("the state that failed the watch: {}", path.display());
            }
        }
        End::Interrupted => eprintln!(
            "interrupted at step {} (t = {:.6} s): the outputs hold the state reached",
            sim.steps(),
            sim.time()
        ),
    }
    Ok(exit::ended(&end))
}

pub fn summarise(sim: &Simulation, cl: &OpenCLSystem, wall: f64, outcome: Outcome) -> Result<Summary, GameError> {
    let DensityFigures { max_density_error, max_compression, max_rarefaction, mean_density_error } =
        DensityFigures::of(&sim.frame()?, sim.model().rest_density);
    let mut kernel_ms_per_step = BTreeMap::new();
    if let Some(t) = sim.pipeline().timings() {
        for stage in Stage::ALL {
            kernel_ms_per_step.insert(stage.name().to_string(), t.per_step(stage));
        }
        kernel_ms_per_step.insert("total".to_string(), t.total_per_step());
    }
    // a failed run: the top level is the last state that passed, the failed one goes under "failure"
    let failed = matches!(outcome, Outcome::Unstable { .. });
    let passed = sim.last_passed();
    let failure = failed.then(|| FailedState {
        steps: sim.steps(),
        simulated_seconds: sim.time(),
        max_density_error,
        max_compression,
        escaped_particles: sim.health().escaped as usize,
        non_finite_particles: sim.health().non_finite,
    });
    let (steps, time) = if failed { (passed.steps, passed.time) } else { (sim.steps(), sim.time()) };
    Ok(Summary {
        scene: sim.scene().name.clone(),
        device: cl.device().label(),
        particles: sim.fluid_count(),
        boundary_particles: sim.particle_count() - sim.fluid_count(),
        steps,
        simulated_seconds: time,
        wall_seconds: wall,
        particle_steps_per_second: sim.fluid_count() as f64 * sim.steps() as f64 / wall.max(1e-9),
        max_density_error: (!failed).then_some(max_density_error),
        max_compression: if failed { passed.health.max_compression } else { max_compression },
        max_rarefaction: (!failed).then_some(max_rarefaction),
        mean_density_error: (!failed).then_some(mean_density_error),
        escaped_particles: if failed { passed.health.escaped } else { sim.health().escaped } as usize,
        neighbour_overflow: sim.pipeline().overflow().map_err(SimulationError::from)?,
        last_dt: sim.last_dt(),
        kernel_ms_per_step,
        pressure_solver: sim.solver_stats().copied(),
        outcome,
        failure,
        ranks: None,
    })
}
