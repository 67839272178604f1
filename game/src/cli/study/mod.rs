//! `sph study stability` and `sph study speed-accuracy`: sweeps over many
//! runs, written as CSV and PNG charts, with a table on stdout; each study's
//! command in its own module.

mod speed_accuracy;
mod stability;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use engine::compute::OpenCLSystem;

use super::verbosity::say;
use crate::error::GameError;
use crate::output::{OutputError, write_bytes};
use crate::plot::font_notice;
use crate::study::stability::{BISECTIONS, DFSPH_TOLERANCES, DT_MULTIPLES, SOUND_MULTIPLES, VISCOSITIES};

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
    Ok(write_bytes(path, text.as_bytes())?)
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
            stability::stability(&quick)
        }
        StudyCommand::Stability(args) => stability::stability(args),
        StudyCommand::SpeedAccuracy(args) if args.quick => {
            let quick =
                SpeedAccuracyArgs { resolutions: vec![12.5, 25.0], caps: vec![], cfls: vec![0.4], ..args.clone() };
            eprintln!(
                "quick: resolutions 12.5 and 25, CFL 0.4 only; left out: resolution 50, the neighbour caps and \
                 CFL 0.1 (run without --quick)"
            );
            speed_accuracy::speed_accuracy(&quick)
        }
        StudyCommand::SpeedAccuracy(args) => speed_accuracy::speed_accuracy(args),
    }
}
