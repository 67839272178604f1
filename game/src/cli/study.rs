//! `sph study stability` and `sph study speed-accuracy`: sweeps over many
//! runs, written as CSV and PNG charts, with a table on stdout.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use engine::compute::OpenCLSystem;

use super::run::progress_bar;
use super::verbosity::say;
use super::{csv_value, percent};
use crate::error::GameError;
use crate::output::{Outcome, OutputError};
use crate::plot::{ChartText, OutcomeCell, OutcomeKind, ParetoSeries, font_notice, outcome_map, pareto_chart};
use crate::scene::load_scene;
use crate::sph::Stop;
use crate::study::speed_accuracy::{AccuracyCase, AccuracyPoint, accuracy_point, configurations};
use crate::study::stability::{
    BISECTIONS, DFSPH_TOLERANCES, DT_MULTIPLES, RowBoundary, SOUND_MULTIPLES, StabilityCell, StabilityMap, VISCOSITIES,
    alarm_sample, column_position, next_start, search_row,
};
use crate::study::{ModelKind, Variant};
use crate::validation::Case;

#[derive(Debug, clap::Subcommand)]
pub enum StudyCommand {
    /// Where each model fails: the largest stable fixed dt per speed of sound (and viscosity), both cases.
    Stability(StabilityArgs),
    /// Wall seconds per simulated second against error, per model, with the Pareto front.
    SpeedAccuracy(SpeedAccuracyArgs),
}

#[derive(Clone, Debug, clap::Args)]
pub struct StudyOptions {
    /// OpenCL device: a substring of "platform / device".
    #[arg(long)]
    pub device: Option<String>,
    /// Where the cases' scenes are.
    #[arg(long, default_value = "data/scenes")]
    pub scenes: PathBuf,
}

#[derive(Clone, Debug, clap::Args)]
pub struct StabilityArgs {
    #[command(flatten)]
    pub options: StudyOptions,
    /// A reduced study (about a minute on 2 CPU cores): speeds of sound 2,
    /// 10 and 40x, viscosities 0.1 and 8 Pa s, a/dp 12.5, runs of 0.2 s, 4
    /// alarm rechecks.
    #[arg(long)]
    pub quick: bool,
    #[arg(long, default_value = "out/study/stability")]
    pub out: PathBuf,
    /// The grid of fixed time steps, multiples of dt_CFL = 0.2 h / c0; each
    /// row is searched along it for its largest stable step.
    #[arg(long, value_delimiter = ',', default_values_t = DT_MULTIPLES)]
    pub dt_multiples: Vec<f64>,
    /// Speeds of sound as multiples of sqrt(2 g H) (the thesis model's k = c0^2).
    #[arg(long, value_delimiter = ',', default_values_t = SOUND_MULTIPLES)]
    pub sound_multiples: Vec<f64>,
    /// The thesis model's dynamic viscosities (Pa s), a map of their own.
    #[arg(long, value_delimiter = ',', default_values_t = VISCOSITIES)]
    pub viscosities: Vec<f64>,
    /// DFSPH's density tolerances, the rows of its maps (it has no speed of sound).
    #[arg(long, value_delimiter = ',', default_values_t = DFSPH_TOLERANCES)]
    pub tolerances: Vec<f64>,
    /// Halvings of each row's bracket around its boundary.
    #[arg(long, default_value_t = BISECTIONS)]
    pub bisections: u32,
    /// How many of the runs the energy check stopped are run again without
    /// it, to count its false alarms (alarms.csv).
    #[arg(long, default_value_t = 12)]
    pub alarm_sample: usize,
    /// How long (simulated seconds) a rerun must stay bounded to count as a
    /// false alarm (default: 4 times --until).
    #[arg(long)]
    pub alarm_until: Option<f64>,
    /// Resolution: a/dp of the dam break and H/dp of the tank.
    #[arg(long, default_value_t = 20.0)]
    pub resolution: f64,
    /// Simulated seconds per run.
    #[arg(long, default_value_t = 0.4)]
    pub until: f64,
}

#[derive(Clone, Debug, clap::Args)]
pub struct SpeedAccuracyArgs {
    #[command(flatten)]
    pub options: StudyOptions,
    /// A reduced study (about a minute on 2 CPU cores): resolutions 12.5 and
    /// 25, no neighbour caps, CFL 0.4 only.
    #[arg(long)]
    pub quick: bool,
    #[arg(long, default_value = "out/study/speed_accuracy")]
    pub out: PathBuf,
    /// Resolutions a/dp (dam break) and H/dp (tank), coarse to fine.
    #[arg(long, value_delimiter = ',', default_values_t = [12.5, 25.0, 50.0])]
    pub resolutions: Vec<f64>,
    /// Neighbour caps tried at the middle resolution.
    #[arg(long, value_delimiter = ',', default_values_t = [30u32, 36])]
    pub caps: Vec<u32>,
    /// CFL numbers tried at the middle resolution.
    #[arg(long, value_delimiter = ',', default_values_t = [0.1, 0.4])]
    pub cfls: Vec<f64>,
    /// The dam break runs to this T = t sqrt(2g/a).
    #[arg(long, default_value_t = 3.0)]
    pub until_t: f64,
    /// The tank runs this many seconds (the second half is the settled window).
    #[arg(long, default_value_t = 1.0)]
    pub tank_seconds: f64,
    /// Also run the salva3d peer, at every resolution it is expected to
    /// finish within --peer-limit (needs the `salva` feature).
    #[arg(long)]
    pub peer: bool,
    /// Wall seconds a peer run may be expected to take.
    #[arg(long, default_value_t = 900.0)]
    pub peer_limit: f64,
}

fn open(options: &StudyOptions, out: &Path) -> Result<OpenCLSystem, GameError> {
    let cl = OpenCLSystem::new(options.device.as_deref())?;
    if let Some(notice) = cl.notice() {
        say!("note: {notice}");
    }
    if let Some(notice) = font_notice() {
        say!("note: {notice}");
    }
    say!("device: {}", cl.device().label());
    std::fs::create_dir_all(out).map_err(OutputError::at(out))?;
    Ok(cl)
}

fn write(path: &Path, text: &str) -> Result<(), GameError> {
    Ok(std::fs::write(path, text).map_err(OutputError::at(path))?)
}

pub fn study(command: &StudyCommand) -> Result<ExitCode, GameError> {
    match command {
        StudyCommand::Stability(args) if args.quick => {
            let quick = StabilityArgs {
                sound_multiples: vec![2.0, 10.0, 40.0],
                viscosities: vec![0.1, 8.0],
                tolerances: vec![1e-2, 1e-3],
                resolution: 12.5,
                until: 0.2,
                alarm_sample: 4,
                ..args.clone()
            };
            eprintln!(
                "quick: c0 at 2, 10, 40x, viscosities 0.1 and 8 Pa s, DFSPH tolerances 1% and 0.1%, a/dp = H/dp = \
                 12.5, runs of 0.2 s; left out: the other speeds, viscosities and tolerances, the default \
                 resolution 20 and 0.4 s (run without --quick)"
            );
            stability(&quick)
        }
        StudyCommand::Stability(args) => stability(args),
        StudyCommand::SpeedAccuracy(args) if args.quick => {
            let quick =
                SpeedAccuracyArgs { resolutions: vec![12.5, 25.0], caps: vec![], cfls: vec![0.4], ..args.clone() };
            eprintln!(
                "quick: resolutions 12.5 and 25, CFL 0.4 only; left out: resolution 50, the neighbour caps and \
                 CFL 0.1 (run without --quick)"
            );
            speed_accuracy(&quick)
        }
        StudyCommand::SpeedAccuracy(args) => speed_accuracy(args),
    }
}

/// A cell's colour and label on the map: a stable run's largest
/// compression, a recovered run's retries, an unstable run's tripped check
/// and step.
fn outcome_cell(cell: &StabilityCell, x: usize, y: usize) -> OutcomeCell {
    let (kind, label) = match &cell.outcome {
        Outcome::Stable => (OutcomeKind::Stable, percent_label(cell.max_compression)),
        Outcome::Recovered { retries } => (OutcomeKind::Recovered, format!("{retries} retries")),
        Outcome::Unstable { step, check, .. } => {
            let check = if check == "compression" { "compr." } else { check.as_str() };
            (OutcomeKind::Unstable, format!("{check} {step}"))
        }
        Outcome::Interrupted { .. } | Outcome::Error { .. } => (OutcomeKind::NotRun, cell.outcome.word().to_string()),
    };
    OutcomeCell { x, y, kind, label }
}

/// A compression as a cell shows it: "0.4%", "12%".
fn percent_label(fraction: f64) -> String {
    let percent = 100.0 * fraction;
    if percent < 9.95 { format!("{percent:.1}%") } else { format!("{percent:.0}%") }
}

/// The grid cells a row's search did not run, coloured by what the
/// boundary implies: stable at or below its largest stable step, unstable
/// at or above its smallest unstable one.
fn inferred_cells(grid: &[f64], y: usize, run: &[OutcomeCell], found: &RowBoundary) -> Vec<OutcomeCell> {
    let kind = |dt: f64| {
        if found.largest_stable.is_some_and(|stable| dt <= stable) {
            Some(OutcomeKind::InferredStable)
        } else if found.smallest_unstable.is_some_and(|unstable| dt >= unstable) {
            Some(OutcomeKind::InferredUnstable)
        } else {
            None
        }
    };
    (0..grid.len())
        .filter(|&x| !run.iter().any(|c| c.x == x && c.y == y))
        .filter_map(|x| Some(OutcomeCell { x, y, kind: kind(grid[x])?, label: String::new() }))
        .collect()
}

/// One map's rows: what each row changes, its label and value.
struct MapRows {
    /// The file name's suffix and the rows' axis description.
    name: &'static str,
    axis: String,
    rows: Vec<(String, f64, Variant)>,
}

/// The map of speeds of sound (the thesis model's stiffness), both weakly
/// compressible models; DFSPH's of density tolerances.
fn sound_rows(args: &StabilityArgs, model: ModelKind) -> MapRows {
    if model == ModelKind::Dfsph {
        let rows = args
            .tolerances
            .iter()
            .map(|&t| (format!("{}%", 100.0 * t), t, Variant { density_tolerance: Some(t), ..Variant::default() }))
            .collect();
        return MapRows { name: "", axis: "density tolerance (mean rho*/rho0 - 1)".into(), rows };
    }
    let rows = args
        .sound_multiples
        .iter()
        .map(|&m| (format!("{m}x"), m, Variant { sound_multiple: Some(m), ..Variant::default() }))
        .collect();
    let axis = match model {
        ModelKind::Improved => "speed of sound c0 / sqrt(2 g H)",
        ModelKind::Thesis => "c0 / sqrt(2 g H), stiffness k = c0^2 (m^2/s^2)",
        ModelKind::Dfsph => unreachable!("DFSPH's rows are its tolerances"),
    };
    MapRows { name: "", axis: axis.into(), rows }
}

/// The thesis model's map of viscosities, at the speed of sound whose row
/// held the longest step (the scene's own where none held).
fn viscosity_rows(args: &StabilityArgs, sound: Option<f64>) -> MapRows {
    let rows = args
        .viscosities
        .iter()
        .map(|&mu| {
            let variant = Variant { dynamic_viscosity: Some(mu), sound_multiple: sound, ..Variant::default() };
            (format!("{mu} Pa s"), mu, variant)
        })
        .collect();
    let axis = match sound {
        Some(sound) => format!("dynamic viscosity mu (Pa s), at c0 = {sound}x (its row held the longest step)"),
        None => "dynamic viscosity mu (Pa s), at the scene's own stiffness".into(),
    };
    MapRows { name: "_viscosity", axis, rows }
}

fn stability(args: &StabilityArgs) -> Result<ExitCode, GameError> {
    let cl = open(&args.options, &args.out)?;
    if let Some(m) = args.dt_multiples.iter().find(|m| !(m.is_finite() && **m > 0.0)) {
        return Err(GameError::Usage(format!("--dt-multiples must be positive numbers, found {m}")));
    }
    let mut grid = args.dt_multiples.clone();
    grid.sort_by(f64::total_cmp);
    let mut csv = String::from(
        "case,model,row,row_value,dt_multiple,on_grid,outcome,check,failure_step,failure_time,steps,simulated_s,wall_s,max_compression,largest_stable_dt,smallest_unstable_dt,cause\n",
    );
    let x_labels: Vec<String> = grid.iter().map(|m| format!("{m}x")).collect();
    let mut runs = 0;
    // the runs the energy check stopped: (map, row, its label, dt multiple, where it stopped)
    let mut maps: Vec<StabilityMap> = Vec::new();
    let mut stopped: Vec<(usize, Variant, String, f64, Outcome)> = Vec::new();
    for case in [Case::DamBreak, Case::Hydrostatic] {
        for model in [ModelKind::Improved, ModelKind::Thesis, ModelKind::Dfsph] {
            let path = crate::data_dir::locate(
                &args.options.scenes.join(case.scene_file(model).expect("each model has a scene of both cases")),
            );
            let file = load_scene(&path)?;
            let base = Variant { spacing: Some(case.spacing(&file, args.resolution)), ..Variant::default() }
                .apply(&file)
                .map_err(|issue| {
                    GameError::Usage(format!("{}: {}: {}", path.display(), issue.path.join("."), issue.message))
                })?;
            let map = StabilityMap { case: case.name().to_string(), model, base, until: args.until };
            let mut best_sound: Option<(f64, f64)> = None; // (largest stable dt, its c0 multiple)
            let mut next_rows = Some(sound_rows(args, model));
            while let Some(rows) = next_rows.take() {
                let (mut cells, mut inferred, mut boundary) = (Vec::new(), Vec::new(), Vec::new());
                let mut start = 0;
                for (y, (label, value, row)) in rows.rows.iter().enumerate() {
                    let (row_cells, found) = search_row(&grid, start, args.bisections, |dt, on_grid| {
                        let progress = progress_bar(Stop::Time(args.until));
                        let cell = map.run(&cl, row, dt, on_grid, &progress);
                        progress.finish_and_clear();
                        cell
                    })?;
                    start = next_start(&grid, &found);
                    if rows.name.is_empty()
                        && let Some(dt) = found.largest_stable
                        && best_sound.is_none_or(|(best, _)| dt >= best)
                    {
                        best_sound = Some((dt, *value));
                    }
                    runs += row_cells.len();
                    for cell in &row_cells {
                        report_cell(&mut csv, &map, label, *value, cell, &found);
                        if matches!(&cell.outcome, Outcome::Unstable { check, .. } if check == "energy") {
                            stopped.push((maps.len(), *row, label.clone(), cell.dt_multiple, cell.outcome.clone()));
                        }
                        if cell.on_grid
                            && let Some(x) = grid.iter().position(|&g| g == cell.dt_multiple)
                        {
                            cells.push(outcome_cell(cell, x, y));
                        }
                    }
                    inferred.extend(inferred_cells(&grid, y, &cells, &found));
                    boundary.push(
                        found
                            .largest_stable
                            .filter(|_| found.smallest_unstable.is_some())
                            .map(|dt| column_position(&grid, dt)),
                    );
                }
                let note = tried_note(&cells, &grid);
                cells.extend(inferred);
                let y_labels: Vec<String> = rows.rows.iter().map(|(label, ..)| label.clone()).collect();
                let text = ChartText {
                    title: format!(
                        "Stability: {case}, {} model, a/dp or H/dp = {}, {} s{}",
                        model.name(),
                        args.resolution,
                        args.until,
                        note
                    ),
                    x_label: if model == ModelKind::Dfsph {
                        "fixed time step / dt_CFL (dt_CFL = 0.2 h / sqrt(2 g H), H the domain's height); line: \
                         largest stable step"
                            .into()
                    } else {
                        "fixed time step / dt_CFL (dt_CFL = 0.2 h / c0); line: largest stable step".into()
                    },
                    y_label: rows.axis.clone(),
                    footer: super::made_on(&cl.device().label()),
                };
                let chart = args.out.join(format!("{case}_{}{}.png", model.name(), rows.name));
                outcome_map(&chart, &text, &x_labels, &y_labels, &cells, &boundary)?;
                if model == ModelKind::Thesis && rows.name.is_empty() {
                    next_rows = Some(viscosity_rows(args, best_sound.map(|(_, sound)| sound)));
                }
            }
            maps.push(map);
        }
    }
    write(&args.out.join("stability.csv"), &csv)?;
    let rechecked = recheck_alarms(&cl, &maps, &stopped, args)?;
    say!("{} runs; wrote {}", runs + rechecked, args.out.display());
    Ok(ExitCode::SUCCESS)
}

/// Runs a sample of the runs the energy check stopped again without it and
/// writes alarms.csv: a rerun that stays bounded to the end was a false
/// alarm. Returns how many runs it made.
fn recheck_alarms(
    cl: &OpenCLSystem,
    maps: &[StabilityMap],
    stopped: &[(usize, Variant, String, f64, Outcome)],
    args: &StabilityArgs,
) -> Result<usize, GameError> {
    let mut csv = String::from(
        "case,model,row,dt_multiple,stopped_step,stopped_time,rerun_outcome,rerun_check,rerun_step,rerun_time,rerun_max_compression,rerun_max_energy_gain,verdict\n",
    );
    let sample = alarm_sample(stopped, args.alarm_sample);
    let until = args.alarm_until.unwrap_or(4.0 * args.until);
    let mut false_alarms = 0;
    for (map, row, label, dt, outcome) in &sample {
        let map = &maps[*map];
        let progress = progress_bar(Stop::Time(until));
        let rerun = map.recheck(cl, row, *dt, until, &progress)?;
        progress.finish_and_clear();
        let at = |outcome: &Outcome| match outcome {
            Outcome::Unstable { step, time, check, .. } => (check.clone(), step.to_string(), format!("{time:.6}")),
            _ => (String::new(), String::new(), String::new()),
        };
        let ((_, stopped_step, stopped_time), (check, step, time)) = (at(outcome), at(&rerun.outcome));
        let verdict = if check.is_empty() { "false alarm" } else { "confirmed" };
        false_alarms += usize::from(check.is_empty());
        println!(
            "recheck {:>11} {:>8} {label:>10} dt {dt:>7.3}x: stopped at step {stopped_step}; without the energy check: {}",
            map.case,
            map.model.name(),
            if check.is_empty() {
                format!(
                    "bounded to {until} s (compression {}, energy gain up to {:.1}x the allowed)",
                    percent_label(rerun.max_compression),
                    rerun.max_energy_gain
                )
            } else {
                format!(
                    "{check} at step {step} (t = {time} s; energy gain up to {:.1}x the allowed)",
                    rerun.max_energy_gain
                )
            }
        );
        let _ = writeln!(
            csv,
            "{},{},\"{label}\",{dt:.5},{stopped_step},{stopped_time},{},{check},{step},{time},{:.5},{:.3},{verdict}",
            map.case,
            map.model.name(),
            rerun.outcome.word(),
            rerun.max_compression,
            rerun.max_energy_gain
        );
    }
    write(&args.out.join("alarms.csv"), &csv)?;
    println!(
        "energy check: {false_alarms} false alarms in {} rechecked of {} stopped runs",
        sample.len(),
        stopped.len()
    );
    Ok(sample.len())
}

/// What the title adds when a map has no boundary: how far it was tried.
fn tried_note(cells: &[OutcomeCell], grid: &[f64]) -> String {
    let (first, last) = (grid.first().copied().unwrap_or_default(), grid.last().copied().unwrap_or_default());
    if cells.iter().all(|c| c.kind != OutcomeKind::Unstable) {
        format!(" (stable everywhere tried, up to {last}x)")
    } else if cells.iter().all(|c| c.kind == OutcomeKind::Unstable) {
        format!(" (unstable everywhere tried, down to {first}x)")
    } else {
        String::new()
    }
}

/// Prints a run and adds its CSV row.
fn report_cell(csv: &mut String, map: &StabilityMap, row: &str, value: f64, cell: &StabilityCell, found: &RowBoundary) {
    let (check, failure_step, failure_time, cause) = match &cell.outcome {
        Outcome::Unstable { step, time, check, cause, .. } => {
            (check.as_str(), step.to_string(), format!("{time:.6}"), cause.replace(',', ";"))
        }
        _ => ("", String::new(), String::new(), String::new()),
    };
    let kind = outcome_cell(cell, 0, 0).kind;
    let (case, model, dt) = (&map.case, map.model.name(), cell.dt_multiple);
    println!(
        "{case:>11} {model:>8} {row:>10} dt {dt:>7.3}x{}: {:<9} {:>7} steps, compression {:>6.1}% {}",
        if cell.on_grid { " " } else { "*" },
        format!("{kind:?}").to_lowercase(),
        cell.steps,
        100.0 * cell.max_compression,
        if cause.is_empty() { String::new() } else { format!("at t = {failure_time} s: {cause}") }
    );
    let bound = |b: Option<f64>| b.map_or(String::new(), |b| format!("{b:.4}"));
    let _ = writeln!(
        csv,
        "{case},{model},\"{row}\",{value},{dt:.5},{},{kind:?},{check},{failure_step},{failure_time},{},{:.6},{:.3},{:.5},{},{},{cause}",
        cell.on_grid,
        cell.steps,
        cell.simulated_seconds,
        cell.wall_seconds,
        cell.max_compression,
        bound(found.largest_stable),
        bound(found.smallest_unstable),
    );
}

fn speed_accuracy(args: &SpeedAccuracyArgs) -> Result<ExitCode, GameError> {
    let cl = open(&args.options, &args.out)?;
    let mut csv = String::from(
        "case,series,resolution,neighbours_to_find,cfl,particles,steps,wall_s,wall_s_per_simulated_s,particle_steps_per_s,error_a,error_b,outcome\n",
    );
    let list = configurations(&args.resolutions, &args.caps, &args.cfls);
    let device = cl.device();
    let ours = format!("{} ({} compute units)", device.label(), device.compute_units);
    for case in [AccuracyCase::DamBreak, AccuracyCase::Hydrostatic] {
        let until = if case == AccuracyCase::DamBreak { args.until_t } else { args.tank_seconds };
        let mut series: Vec<ParetoSeries> = Vec::new();
        for configuration in &list {
            let file = case.case().scene_file(configuration.model).expect("both models have a scene");
            let base = load_scene(&crate::data_dir::locate(&args.options.scenes.join(file)))?;
            let progress = progress_bar(Stop::Time(1.0));
            progress.set_message(format!("{} {} {}", case.name(), configuration.label, configuration.resolution));
            let point = accuracy_point(&cl, case, &base, configuration, until, &progress)?;
            progress.finish_and_clear();
            report_point(&mut csv, case, &base, &point);
            let cost_errors = (point.run.wall_per_simulated_second(), point.errors.to_vec());
            match series.iter_mut().find(|s| s.name == configuration.label) {
                Some(s) => s.points.push(cost_errors),
                None => series.push(ParetoSeries { name: configuration.label.clone(), points: vec![cost_errors] }),
            }
        }
        if case == AccuracyCase::DamBreak
            && args.peer
            && let Some(peer) = peer_series(&args.resolutions, args.until_t, args.peer_limit, &mut csv)?
        {
            series.push(peer);
        }
        let [first, second] = case.error_names();
        let until_note = match case {
            AccuracyCase::DamBreak => format!("T <= {}", args.until_t),
            AccuracyCase::Hydrostatic => format!("{} s, settled half", args.tank_seconds),
        };
        let text = ChartText {
            title: format!("Speed against accuracy: {} ({until_note})", case.name()),
            x_label: "wall seconds per simulated second (s/s)".into(),
            y_label: String::new(),
            footer: super::made_on(&ours),
        };
        let errors = [first.to_string(), second.to_string()];
        pareto_chart(&args.out.join(format!("{}.png", case.name())), &text, &errors, &series, true)?;
    }
    write(&args.out.join("speed_accuracy.csv"), &csv)?;
    say!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

/// Prints a point and adds its CSV row (error_a, error_b: the case's two
/// errors, see `AccuracyCase::error_names`).
fn report_point(csv: &mut String, case: AccuracyCase, base: &crate::scene::Scene, point: &AccuracyPoint) {
    let configuration = &point.configuration;
    let scene_cap = base.physics.neighbour_list_length();
    let (cap, cfl) = (
        configuration.variant.neighbours_to_find.or(scene_cap).map_or(String::from("none"), |c| c.to_string()),
        configuration.variant.cfl.map_or(String::from("scene"), |c| c.to_string()),
    );
    let [a, b] = point.errors;
    println!(
        "{:>11} {:<44} res {:>5} cap {cap:>4} cfl {cfl:>5}: {:>9.2} wall s/sim s, {:.3e} p-s/s, errors {:>7} {:>7}",
        case.name(),
        configuration.label,
        configuration.resolution,
        point.run.wall_per_simulated_second(),
        point.run.particle_steps_per_second(),
        percent(a),
        percent(b)
    );
    let _ = writeln!(
        csv,
        "{},\"{}\",{},{cap},{cfl},{},{},{:.3},{:.4},{:.4e},{},{},{}",
        case.name(),
        configuration.label,
        configuration.resolution,
        point.run.particles,
        point.run.steps,
        point.run.wall_seconds,
        point.run.wall_per_simulated_second(),
        point.run.particle_steps_per_second(),
        csv_value(a),
        csv_value(b),
        if matches!(point.run.outcome, Outcome::Unstable { .. }) { "unstable" } else { "stable" }
    );
}

/// The salva3d peer's dam break at each of `resolutions` (coarse to fine)
/// whose run is expected to finish within `limit` wall seconds (from the
/// last run's time, scaled as a/dp^4: particles^(3/2) in 3D, times the
/// steps), in the same run as ours. Its compression is not measured (salva
/// keeps its densities private), so its points have the front error only:
/// they stand on the first panel and are not counted in the front.
fn peer_series(
    resolutions: &[f64],
    until_t: f64,
    limit: f64,
    csv: &mut String,
) -> Result<Option<ParetoSeries>, GameError> {
    let mut points = Vec::new();
    let mut name = None;
    let mut last: Option<(f64, f64)> = None; // (resolution, wall seconds)
    for &resolution in resolutions {
        if resolution.fract() != 0.0 {
            println!("salva3d peer: a/dp = {resolution} left out: its tank is built of whole spacings");
            continue;
        }
        if let Some((r, wall)) = last {
            let expected = wall * (resolution / r).powi(4);
            if expected > limit {
                println!(
                    "salva3d peer: a/dp = {resolution} left out: expected {expected:.0} s > --peer-limit {limit} s"
                );
                continue;
            }
        }
        let peer = peer_point(resolution, until_t)?;
        let _ = writeln!(csv, "{}", peer.row);
        println!("{}", peer.row);
        points.push((peer.cost, vec![peer.front_error, f64::NAN]));
        name = Some(peer.name);
        last = Some((resolution, peer.wall_seconds));
    }
    Ok(name.map(|name| ParetoSeries { name, points }))
}

/// One run of the peer.
struct PeerPoint {
    /// The series name, with its thread count.
    name: String,
    cost: f64,
    front_error: f64,
    wall_seconds: f64,
    row: String,
}

/// The salva3d peer's dam break at `resolution` a/dp (a = 0.5 m, as our
/// scene; `game::peer` says how its tank matches ours) to T = `until_t`.
#[cfg(feature = "salva")]
fn peer_point(resolution: f64, until_t: f64) -> Result<PeerPoint, GameError> {
    use crate::peer::{PeerDamBreak, run_salva_dam_break};
    use crate::validation::experiment::{MARTIN_MOYCE_A225, martin_moyce};
    use crate::validation::metrics::mean_relative_error;

    let a = 0.5;
    let config = PeerDamBreak { column_width: a, spacing: a / resolution, until_t, sample_every_t: 0.1 };
    let progress = progress_bar(Stop::Time(until_t));
    let run = run_salva_dam_break(&config, |t| progress.set_position((t * 1000.0) as u64))?;
    progress.finish_and_clear();
    let (error, _) = mean_relative_error(&run.front, &martin_moyce(MARTIN_MOYCE_A225), until_t);
    let name = format!("{} (CPU, {} threads)", run.solver, run.threads);
    let row = format!(
        "dam_break,\"{name}\",{resolution},,,{},{},{:.3},{:.4},{:.4e},{error:.5},,stable",
        run.fluid_particles,
        run.steps,
        run.wall_seconds,
        run.wall_seconds_per_simulated_second(),
        run.particle_steps_per_second()
    );
    Ok(PeerPoint {
        name,
        cost: run.wall_seconds_per_simulated_second(),
        front_error: error,
        wall_seconds: run.wall_seconds,
        row,
    })
}

/// Without the `salva` feature there is no peer to run.
#[cfg(not(feature = "salva"))]
fn peer_point(_resolution: f64, _until_t: f64) -> Result<PeerPoint, GameError> {
    Err(GameError::Usage("--peer needs the salva3d peer: build with `cargo build --release --features salva`".into()))
}
