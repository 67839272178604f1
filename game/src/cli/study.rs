//! `sph study stability` and `sph study speed-accuracy`: sweeps over many
//! runs, written as CSV and PNG charts, with a table on stdout.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use engine::compute::OpenCLSystem;

use super::run::progress_bar;
use super::{csv_value, percent};
use crate::error::GameError;
use crate::output::{Outcome, OutputError};
use crate::plot::{ChartText, OutcomeCell, OutcomeKind, Series, SeriesStyle, font_notice, outcome_map, pareto_chart};
use crate::scene::load_scene;
use crate::sph::Stop;
use crate::study::speed_accuracy::{AccuracyCase, AccuracyPoint, accuracy_point, configurations};
use crate::study::stability::{DT_MULTIPLES, SOUND_MULTIPLES, StabilityCell, StabilityMap, stability_cell};
use crate::study::{ModelKind, Variant};
use crate::validation::Case;

#[derive(Debug, clap::Subcommand)]
pub enum StudyCommand {
    /// Outcome maps over dt / dt_CFL and c0 / v_expected for both models on the dam break and the tank.
    Stability(StabilityArgs),
    /// Wall seconds per simulated second against error, per model, with the Pareto front.
    SpeedAccuracy(SpeedAccuracyArgs),
}

#[derive(Debug, clap::Args)]
pub struct StudyOptions {
    /// OpenCL device: a substring of "platform / device".
    #[arg(long)]
    pub device: Option<String>,
    /// Where the cases' scenes are.
    #[arg(long, default_value = "data/scenes")]
    pub scenes: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct StabilityArgs {
    #[command(flatten)]
    pub options: StudyOptions,
    #[arg(long, default_value = "out/study/stability")]
    pub out: PathBuf,
    /// Time steps as multiples of dt_CFL = 0.2 h / c0.
    #[arg(long, value_delimiter = ',', default_values_t = DT_MULTIPLES)]
    pub dt_multiples: Vec<f64>,
    /// Speeds of sound as multiples of sqrt(2 g H).
    #[arg(long, value_delimiter = ',', default_values_t = SOUND_MULTIPLES)]
    pub sound_multiples: Vec<f64>,
    /// Resolution: a/dp of the dam break and H/dp of the tank.
    #[arg(long, default_value_t = 20.0)]
    pub resolution: f64,
    /// Simulated seconds per run.
    #[arg(long, default_value_t = 0.4)]
    pub until: f64,
}

#[derive(Debug, clap::Args)]
pub struct SpeedAccuracyArgs {
    #[command(flatten)]
    pub options: StudyOptions,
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
    /// Also run the salva3d peer at these a/dp (needs the `salva` feature).
    #[arg(long, value_delimiter = ',')]
    pub peer: Vec<f64>,
}

fn open(options: &StudyOptions, out: &Path) -> Result<OpenCLSystem, GameError> {
    let cl = OpenCLSystem::new(options.device.as_deref())?;
    if let Some(notice) = cl.notice() {
        eprintln!("note: {notice}");
    }
    if let Some(notice) = font_notice() {
        eprintln!("note: {notice}");
    }
    eprintln!("device: {}", cl.device().label());
    std::fs::create_dir_all(out).map_err(OutputError::at(out))?;
    Ok(cl)
}

fn write(path: &Path, text: &str) -> Result<(), GameError> {
    Ok(std::fs::write(path, text).map_err(OutputError::at(path))?)
}

pub fn study(command: &StudyCommand) -> Result<ExitCode, GameError> {
    match command {
        StudyCommand::Stability(args) => stability(args),
        StudyCommand::SpeedAccuracy(args) => speed_accuracy(args),
    }
}

/// A cell's colour and label on the map.
fn outcome_cell(cell: &StabilityCell, x: usize, y: usize) -> OutcomeCell {
    let (kind, label) = match &cell.outcome {
        Outcome::Stable => (OutcomeKind::Stable, format!("{:.0}%", 100.0 * cell.max_compression)),
        Outcome::Recovered { retries } => (OutcomeKind::Recovered, format!("{retries} retries")),
        Outcome::Unstable { step, .. } => (OutcomeKind::Unstable, format!("step {step}")),
    };
    OutcomeCell { x, y, kind, label }
}

fn stability(args: &StabilityArgs) -> Result<ExitCode, GameError> {
    let cl = open(&args.options, &args.out)?;
    let mut csv = String::from(
        "case,model,dt_multiple,sound_multiple,outcome,failure_step,failure_time,steps,simulated_s,wall_s,max_compression,cause\n",
    );
    let x_labels: Vec<String> = args.dt_multiples.iter().map(|m| format!("{m}x")).collect();
    let y_labels: Vec<String> = args.sound_multiples.iter().map(|m| format!("{m}x")).collect();
    for case in [Case::DamBreak, Case::Hydrostatic] {
        for model in [ModelKind::Improved, ModelKind::Thesis] {
            let path = args.options.scenes.join(case.scene_file(model).expect("both models have a scene"));
            let file = load_scene(&path)?;
            let base = Variant { spacing: Some(case.spacing(&file, args.resolution)), ..Variant::default() }
                .apply(&file)
                .map_err(|issue| {
                    GameError::Usage(format!("{}: {}: {}", path.display(), issue.path.join("."), issue.message))
                })?;
            let map = StabilityMap { case: case.name().to_string(), model, base, until: args.until };
            let mut cells = Vec::new();
            for (y, &sound) in args.sound_multiples.iter().enumerate() {
                for (x, &dt) in args.dt_multiples.iter().enumerate() {
                    let progress = progress_bar(Stop::Time(args.until));
                    let cell = stability_cell(&cl, &map, dt, sound, &progress)?;
                    progress.finish_and_clear();
                    let (failure_step, failure_time, cause) = match &cell.outcome {
                        Outcome::Unstable { step, time, cause, .. } => {
                            (step.to_string(), format!("{time:.6}"), cause.replace(',', ";"))
                        }
                        Outcome::Stable | Outcome::Recovered { .. } => (String::new(), String::new(), String::new()),
                    };
                    let kind = outcome_cell(&cell, x, y);
                    println!(
                        "{case:>11} {:>8} dt {dt:>4}x c0 {sound:>4}x: {:<9} {:>7} steps, compression {:>5.1}% {}",
                        model.name(),
                        format!("{:?}", kind.kind).to_lowercase(),
                        cell.steps,
                        100.0 * cell.max_compression,
                        if cause.is_empty() { String::new() } else { format!("at t = {failure_time} s: {cause}") }
                    );
                    let _ = writeln!(
                        csv,
                        "{case},{},{dt},{sound},{:?},{failure_step},{failure_time},{},{:.6},{:.3},{:.5},{cause}",
                        model.name(),
                        kind.kind,
                        cell.steps,
                        cell.simulated_seconds,
                        cell.wall_seconds,
                        cell.max_compression
                    );
                    cells.push(kind);
                }
            }
            let text = ChartText {
                title: format!("Stability: {case}, {} model (a/dp or H/dp = {})", model.name(), args.resolution),
                x_label: "time step / dt_CFL (dt_CFL = 0.2 h / c0)".into(),
                y_label: "speed of sound / sqrt(2 g H)".into(),
            };
            outcome_map(&args.out.join(format!("{case}_{}.png", model.name())), &text, &x_labels, &y_labels, &cells)?;
        }
    }
    write(&args.out.join("stability.csv"), &csv)?;
    eprintln!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

fn speed_accuracy(args: &SpeedAccuracyArgs) -> Result<ExitCode, GameError> {
    let cl = open(&args.options, &args.out)?;
    let mut csv = String::from(
        "case,series,resolution,neighbours_to_find,cfl,particles,steps,wall_s,wall_s_per_simulated_s,particle_steps_per_s,error,outcome\n",
    );
    let list = configurations(&args.resolutions, &args.caps, &args.cfls);
    for case in [AccuracyCase::DamBreak, AccuracyCase::Hydrostatic] {
        let until = if case == AccuracyCase::DamBreak { args.until_t } else { args.tank_seconds };
        let mut points: Vec<AccuracyPoint> = Vec::new();
        for configuration in &list {
            let file = case.case().scene_file(configuration.model).expect("both models have a scene");
            let base = load_scene(&args.options.scenes.join(file))?;
            let progress = progress_bar(Stop::Time(1.0));
            progress.set_message(format!("{} {} {}", case.name(), configuration.label, configuration.resolution));
            let point = accuracy_point(&cl, case, &base, configuration, until, &progress)?;
            progress.finish_and_clear();
            let scene_cap = base.physics.neighbour_list_length();
            let (cap, cfl) = (
                configuration.variant.neighbours_to_find.or(scene_cap).map_or(String::from("none"), |c| c.to_string()),
                configuration.variant.cfl.map_or(String::from("scene"), |c| c.to_string()),
            );
            println!(
                "{:>11} {:<42} res {:>5} cap {cap:>3} cfl {cfl:>5}: {:>9.2} wall s/sim s, {:.3e} p-s/s, error {:>7}",
                case.name(),
                configuration.label,
                configuration.resolution,
                point.run.wall_per_simulated_second(),
                point.run.particle_steps_per_second(),
                percent(point.error)
            );
            let _ = writeln!(
                csv,
                "{},\"{}\",{},{cap},{cfl},{},{},{:.3},{:.4},{:.4e},{},{}",
                case.name(),
                configuration.label,
                configuration.resolution,
                point.run.particles,
                point.run.steps,
                point.run.wall_seconds,
                point.run.wall_per_simulated_second(),
                point.run.particle_steps_per_second(),
                csv_value(point.error),
                if matches!(point.run.outcome, Outcome::Unstable { .. }) { "unstable" } else { "stable" }
            );
            points.push(point);
        }
        let mut series: Vec<Series> = Vec::new();
        for point in &points {
            let xy = (point.run.wall_per_simulated_second(), point.error);
            match series.iter_mut().find(|s| s.name == point.configuration.label) {
                Some(s) => s.points.push(xy),
                None => series.push(Series {
                    name: point.configuration.label.clone(),
                    points: vec![xy],
                    style: SeriesStyle::Markers,
                }),
            }
        }
        if case == AccuracyCase::DamBreak {
            for &resolution in &args.peer {
                let peer = peer_point(resolution, args.until_t)?;
                let _ = writeln!(csv, "{}", peer.1);
                println!("{}", peer.1);
                series.push(Series {
                    name: "salva3d 0.11 DFSPH (CPU)".into(),
                    points: vec![peer.0],
                    style: SeriesStyle::Markers,
                });
            }
        }
        let y_label = match case {
            AccuracyCase::DamBreak => format!("mean front error vs Martin & Moyce, T <= {}", args.until_t),
            AccuracyCase::Hydrostatic => "mean |p / (rho0 g d) - 1| of two probes".into(),
        };
        let text = ChartText {
            title: format!("Speed against accuracy: {} on {}", case.name(), cl.device().name),
            x_label: "wall seconds per simulated second".into(),
            y_label,
        };
        pareto_chart(&args.out.join(format!("{}.png", case.name())), &text, &series, true)?;
    }
    write(&args.out.join("speed_accuracy.csv"), &csv)?;
    eprintln!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

/// The salva3d peer's dam break at `resolution` a/dp (a = 0.5 m, as our
/// scene; `game::peer` says how its tank matches ours) to T = `until_t`:
/// its (wall s per simulated s, mean front error) and its CSV row.
#[cfg(feature = "salva")]
fn peer_point(resolution: f64, until_t: f64) -> Result<((f64, f64), String), GameError> {
    use crate::peer::{PeerDamBreak, run_salva_dam_break};
    use crate::validation::experiment::{MARTIN_MOYCE_A225, martin_moyce};
    use crate::validation::metrics::mean_relative_error;

    let a = 0.5;
    let config = PeerDamBreak { column_width: a, spacing: a / resolution, until_t, sample_every_t: 0.1 };
    let progress = progress_bar(Stop::Time(until_t));
    let run = run_salva_dam_break(&config, |t| progress.set_position((t * 1000.0) as u64))?;
    progress.finish_and_clear();
    let (error, _) = mean_relative_error(&run.front, &martin_moyce(MARTIN_MOYCE_A225), until_t);
    let row = format!(
        "dam_break,\"{} ({} threads)\",{resolution},,,{},{},{:.3},{:.4},{:.4e},{error:.5},stable",
        run.solver,
        run.threads,
        run.fluid_particles,
        run.steps,
        run.wall_seconds,
        run.wall_seconds_per_simulated_second(),
        run.particle_steps_per_second()
    );
    Ok(((run.wall_seconds_per_simulated_second(), error), row))
}

/// Without the `salva` feature there is no peer to run.
#[cfg(not(feature = "salva"))]
fn peer_point(_resolution: f64, _until_t: f64) -> Result<((f64, f64), String), GameError> {
    Err(GameError::Usage("--peer needs the salva3d peer: build with `cargo build --release --features salva`".into()))
}
