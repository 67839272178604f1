use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use engine::compute::OpenCLSystem;

use super::bench_render::{FrameTimes, time_frames};
use super::bench_table::{Row, csv, header, line};
use crate::error::GameError;
use crate::output::write_bytes;
use crate::plot::{Axes, ChartText, Series, line_chart};
use crate::scene::load_scene_at;
use crate::scene::{
    CellOrder, CellWidth, Grid, Interaction, NeighbourSearch, Scene, SmoothingLength, lattice_neighbours,
};
use crate::sph::{Placement, Simulation, Tuning};

/// A neighbour search (and, for the cell list, how the passes are made) to time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SearchChoice {
    /// The thesis's octant search with stored lists.
    OctantMap,
    /// The cell list, cells one support radius wide (`cell_width: SupportRadius`), numbered x fastest.
    CellList,
    /// The cell list, cells one support radius wide in Morton order.
    CellListMorton,
    /// The cell list (cells one support radius wide) with the density rate
    /// and forces in one pass (`interaction: Fused`; continuity density).
    CellListFused,
    /// The cell list, cells half the support radius wide (`cell_width: HalfSupportRadius`).
    CellListHalf,
    /// The fused pass over half-width cells.
    CellListFusedHalf,
}

impl SearchChoice {
    /// The search, cell order, passes and cell width this choice times.
    fn settings(self) -> (NeighbourSearch, CellOrder, Interaction, CellWidth) {
        use CellWidth::{HalfSupportRadius as Half, SupportRadius as Whole};
        use Interaction::{Fused, Separate};
        use NeighbourSearch::{CellList, OctantMap};
        match self {
            SearchChoice::OctantMap => (OctantMap, CellOrder::Index, Separate, Whole),
            SearchChoice::CellList => (CellList, CellOrder::Index, Separate, Whole),
            SearchChoice::CellListMorton => (CellList, CellOrder::Morton, Separate, Whole),
            SearchChoice::CellListFused => (CellList, CellOrder::Index, Fused, Whole),
            SearchChoice::CellListHalf => (CellList, CellOrder::Index, Separate, Half),
            SearchChoice::CellListFusedHalf => (CellList, CellOrder::Index, Fused, Half),
        }
    }

    fn apply(self, scene: &mut Scene) {
        let physics = &mut scene.physics;
        (physics.neighbour_search, physics.cell_order, physics.interaction, physics.cell_width) = self.settings();
    }

    fn of(scene: &Scene) -> Self {
        let physics = &scene.physics;
        let half = Grid::new(scene).reach == 2;
        match (physics.neighbour_search, physics.cell_order, physics.interaction, half) {
            (NeighbourSearch::OctantMap, ..) => SearchChoice::OctantMap,
            (NeighbourSearch::CellList, _, Interaction::Fused, false) => SearchChoice::CellListFused,
            (NeighbourSearch::CellList, _, Interaction::Fused, true) => SearchChoice::CellListFusedHalf,
            (NeighbourSearch::CellList, CellOrder::Index, _, false) => SearchChoice::CellList,
            (NeighbourSearch::CellList, CellOrder::Index, _, true) => SearchChoice::CellListHalf,
            // the bench's Morton order is over cells of the support radius
            (NeighbourSearch::CellList, CellOrder::Morton, ..) => SearchChoice::CellListMorton,
        }
    }

    pub(super) fn name(self) -> &'static str {
        match self {
            SearchChoice::OctantMap => "octant-map",
            SearchChoice::CellList => "cell-list",
            SearchChoice::CellListMorton => "cell-list-morton",
            SearchChoice::CellListFused => "cell-list-fused",
            SearchChoice::CellListHalf => "cell-list-half",
            SearchChoice::CellListFusedHalf => "cell-list-fused-half",
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// OpenCL device: a substring of "platform / device".
    #[arg(long)]
    pub device: Option<String>,
    /// The scene to time (its fluid volume sets the spacing for each size).
    #[arg(long, default_value = "data/scenes/dam_break_3d.ron")]
    pub scene: PathBuf,
    /// Target fluid particle counts.
    #[arg(long, value_delimiter = ',', default_values_t = [16_000usize, 130_000, 1_000_000])]
    pub sizes: Vec<usize>,
    /// Neighbour searches to time, each at every size (default: the scene's).
    #[arg(long, value_delimiter = ',')]
    pub searches: Vec<SearchChoice>,
    /// Timed steps per size.
    #[arg(long, default_value_t = 20)]
    pub steps: u64,
    /// Untimed steps before timing (lets a GPU reach its clocks).
    #[arg(long, default_value_t = 3)]
    pub warmup: u64,
    /// Override the smoothing length, in spacings (e.g. 2.0 to match DualSPHysics's h = 2 dp).
    #[arg(long)]
    pub smoothing: Option<f64>,
    /// The octant map's list length (default: 1.6 times the lattice's neighbour count).
    #[arg(long)]
    pub neighbours: Option<u32>,
    /// Work-group size of the particle kernels (default: per device kind).
    #[arg(long)]
    pub work_group: Option<usize>,
    /// Neighbour map layout: k-major (`true`) or particle-major (`false`); default per device kind.
    #[arg(long)]
    pub interleaved: Option<bool>,
    /// Write the table as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Draw wall milliseconds per step against particles, log-log, one line per search, into this PNG.
    #[arg(long)]
    pub chart: Option<PathBuf>,
    /// Time whole frames instead, as the app makes them, headless (EGL,
    /// 1280 x 720): the substeps, the copy of the view to GL, the draw.
    #[arg(long)]
    pub render: bool,
    /// SPH steps per frame, with --render.
    #[arg(long, default_value_t = 1)]
    pub substeps: u64,
    /// Timed frames per size, with --render (after `--warmup` frames).
    #[arg(long, default_value_t = 30)]
    pub frames: u64,
}

/// `sph bench`: ms per step per kernel, the host's share, particle-steps per
/// second and device bytes per particle at each size and search, on one device.
pub fn bench(args: &BenchArgs) -> Result<ExitCode, GameError> {
    let cl = OpenCLSystem::new(args.device.as_deref())?;
    let scene_path = crate::data_dir::locate(&args.scene);
    let base = load_scene_at(&scene_path, None)?;
    let dims = base.dimensions as usize;
    // the fluid's volume (area in 2D), which holds `size` particles at spacing (volume / size)^(1/D)
    let volume: f64 = base.fluid.iter().map(|b| (0..dims).map(|a| b.max[a] - b.min[a]).product::<f64>()).sum();
    let default = Tuning::for_device(cl.device());
    let tuning = Tuning {
        work_group: args.work_group.unwrap_or(default.work_group),
        interleaved_neighbours: args.interleaved.unwrap_or(default.interleaved_neighbours),
    };
    println!("device: {}", cl.device().label());
    println!("scene: {} ({} timed steps after {} warm-up steps)", base.name, args.steps, args.warmup);
    println!(
        "work group {}, neighbour map {}",
        tuning.work_group,
        if tuning.interleaved_neighbours { "k-major" } else { "particle-major" }
    );
    let searches = if args.searches.is_empty() { vec![SearchChoice::of(&base)] } else { args.searches.clone() };
    if args.render {
        println!("frames: {} SPH steps each, {} timed after {} (medians)", args.substeps, args.frames, args.warmup);
        println!("{:<20} {}", "search", FrameTimes::header());
    } else {
        println!("{}", header());
    }
    let mut rows = Vec::new();
    for &search in &searches {
        for &target in &args.sizes {
            let spacing = (volume / target as f64).powf(1.0 / dims as f64);
            let mut scene = load_scene_at(&scene_path, Some(spacing))?;
            configure(&mut scene, search, args);
            scene
                .validate()
                .map_err(|issue| GameError::Usage(format!("{}: {}", issue.path.join("."), issue.message)))?;
            if args.render {
                let frames = time_frames(&cl, &scene, tuning, args.substeps, args.warmup, args.frames)?;
                println!("{:<20} {}", search.name(), frames.line());
                continue;
            }
            let row = time(&cl, &scene, search, spacing, tuning, args)?;
            println!("{}", line(&row));
            if row.overflow > 0 {
                let cap = scene.physics.neighbour_list_length().unwrap_or(0);
                println!("          ({} particles hit neighbours_to_find = {cap})", row.overflow);
            }
            if let Some(s) = &row.solver {
                println!(
                    "          (DFSPH iterations per step: density solve {:.1} mean, {} most; divergence solve {:.1} mean, {} most)",
                    s.density_iterations_mean,
                    s.density_iterations_max,
                    s.divergence_iterations_mean,
                    s.divergence_iterations_max
                );
            }
            rows.push(row);
        }
    }
    if args.render {
        println!(
            "(step: the frame's steps until the device is done; copy: the packed view device -> host -> GL; draw: until GL is done)"
        );
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "(per-kernel columns: device ms per step from profiling events, in a run of their own (the sort: all its \
         kernels); wall: the same steps unprofiled, in batches; host: wall minus the kernels)"
    );
    if let Some(path) = &args.csv {
        write_bytes(path, csv(&rows).as_bytes())?;
        println!("table: {}", path.display());
    }
    if let Some(path) = &args.chart {
        chart(path, &rows, &base.name, &cl.device().label())?;
        println!("chart: {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// The scene's search, smoothing length and list length as the bench asks.
fn configure(scene: &mut Scene, search: SearchChoice, args: &BenchArgs) {
    search.apply(scene);
    if let Some(k) = args.smoothing {
        scene.physics.smoothing_length = SmoothingLength::Spacings(k);
    }
    scene.physics.neighbours_to_find = match search.settings().0 {
        NeighbourSearch::OctantMap => {
            let support = scene.support_radius() / scene.spacing;
            let lattice = lattice_neighbours(scene.dimensions as usize, support) as f64;
            // room for the compression of an impact (1.2 times the lattice overflowed in SPHERIC test 2)
            Some(args.neighbours.unwrap_or(((1.6 * lattice / 8.0).ceil() * 8.0) as u32))
        }
        NeighbourSearch::CellList => None,
    };
}

/// Warms up, times `args.steps` steps in batches, then the same number with
/// a profiling event per kernel.
fn time(
    cl: &OpenCLSystem,
    scene: &Scene,
    search: SearchChoice,
    spacing: f64,
    tuning: Tuning,
    args: &BenchArgs,
) -> Result<Row, GameError> {
    let mut sim = Simulation::with_tuning(cl, scene, tuning)?;
    let run = |sim: &mut Simulation, steps: u64| -> Result<(), GameError> {
        let end = sim.steps() + steps;
        while sim.steps() < end {
            sim.advance(end - sim.steps(), f64::INFINITY)?;
        }
        Ok(cl.finish()?)
    };
    run(&mut sim, args.warmup)?;
    let started = Instant::now();
    run(&mut sim, args.steps)?;
    let wall_ms = started.elapsed().as_secs_f64() * 1e3 / args.steps as f64;
    sim.pipeline_mut().enable_timings();
    run(&mut sim, args.steps)?;
    let timings = sim.pipeline().timings().cloned().unwrap_or_default();
    Ok(Row {
        search,
        fluid: sim.fluid_count(),
        boundary: sim.particle_count() - sim.fluid_count(),
        spacing,
        timings,
        wall_ms,
        bytes: sim.device_bytes(),
        snapshot_bytes: match sim.snapshot() {
            Some((Placement::Device, bytes)) => bytes,
            _ => 0,
        },
        overflow: sim.pipeline().overflow()?,
        solver: sim.solver_stats().copied(),
    })
}

/// Wall ms per step against all particles, log-log, a line per search, and
/// the slope of a constant cost per particle through the largest run.
fn chart(path: &std::path::Path, rows: &[Row], scene: &str, device: &str) -> Result<(), GameError> {
    let mut series = Vec::new();
    let mut searches: Vec<SearchChoice> = rows.iter().map(|r| r.search).collect();
    searches.dedup();
    for search in searches {
        let points = rows.iter().filter(|r| r.search == search).map(|r| (r.particles() as f64, r.wall_ms)).collect();
        series.push(Series::line(search.name(), points));
    }
    if let Some(largest) = rows.iter().max_by_key(|r| r.particles()) {
        let smallest = rows.iter().map(Row::particles).min().unwrap_or(1) as f64;
        let per_particle = largest.wall_ms / largest.particles() as f64;
        let points = vec![(smallest, smallest * per_particle), (largest.particles() as f64, largest.wall_ms)];
        series.push(Series::line("constant cost per particle", points));
    }
    let text = ChartText {
        title: format!("{scene}: wall time per step ({device})"),
        x_label: "particles (fluid + boundary)".into(),
        y_label: "ms per step".into(),
        footer: super::made_on(device),
    };
    line_chart(path, &text, &series, Axes::LogLog)?;
    Ok(())
}
