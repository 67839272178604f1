//! The `sph` command line: one module per subcommand.

mod app;
mod bench;
mod bench_render;
mod bench_table;
mod case_report;
mod check;
mod convergence;
mod devices;
pub mod exit;
mod film;
mod progress;
mod resume;
mod run;
mod run_folder;
mod run_outputs;
mod run_ranks;
mod study;
mod validate;
pub mod verbosity;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::error::GameError;

/// Simulates water with smoothed particle hydrodynamics on an OpenCL device
/// (a GPU, or the CPU through PoCL): watch a scene live, run it headless to
/// CSV/VTK frames and a preview, validate against experiments, benchmark.
#[derive(Debug, Parser)]
#[command(
    name = "sph",
    version,
    about,
    long_about = None,
    arg_required_else_help = true,
    after_help = "Examples:
  sph app data/scenes/dam_break_2d.ron          watch a dam break live (a window)
  sph run data/scenes/dam_break_2d.ron --until 2 --every 0.1 --out out/dam
  sph check data/scenes/*.ron                   validate scene files, with their device memory
  sph validate dam-break --resolutions 25,50    a validation case, CSV and plots
  sph devices                                   the OpenCL devices to choose with --device"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Print only errors and the reason a run failed (no progress, notes or results).
    #[arg(short, long, global = true, conflicts_with = "verbose")]
    pub quiet: bool,
    /// Also print what the step was built with (the model's kernel options).
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    pub verbose: u8,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// The sample app in a window: the fluid stepped and drawn live.
    App(app::AppArgs),
    /// Runs a scene without a window, writing frames and summary.json.
    #[command(after_help = "Examples:
  sph run data/scenes/dam_break_2d.ron                         1 s, first and last frames into out/run
  sph run data/scenes/dam_break_2d.ron --until 3 --every 0.05 --format vtk --out out/dam
  sph run data/scenes/spheric_test2.ron --device nvidia --checkpoint-every 0.5 --out out/s2
  sph run data/scenes/spheric_test2.ron --device nvidia --out out/s2 --resume")]
    Run(run::RunArgs),
    /// Times the step (or, with --render, whole frames) on the dam break at about 16k, 130k and 1M particles.
    Bench(bench::BenchArgs),
    /// Validates actor and scene files; prints FILE:LINE:COL: message for each error.
    Check {
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Lists OpenCL platforms and devices.
    Devices,
    /// Validation against experiments and analytic solutions: CSV, plots and an error table.
    Validate(validate::ValidateArgs),
    /// Studies over many runs: stability maps, speed against accuracy.
    #[command(subcommand)]
    Study(study::StudyCommand),
}

/// A number for a CSV cell: 5 decimals, or an empty cell for a value an
/// unstable run could not give (no NaN in any output).
fn csv_value(x: f64) -> String {
    if x.is_finite() { format!("{x:.5}") } else { String::new() }
}

/// The footer of a chart made on `device`: the device and the commit.
fn made_on(device: &str) -> String {
    format!("{device}  |  sph commit {}", crate::COMMIT)
}

/// A relative error as a percentage for a table, or "none" where an
/// unstable run gave no value.
fn percent(x: f64) -> String {
    if x.is_finite() { format!("{:.1}%", 100.0 * x) } else { "none".to_string() }
}

pub fn run_cli(cli: Cli) -> Result<ExitCode, GameError> {
    verbosity::Verbosity::from_flags(cli.quiet, cli.verbose).set();
    match cli.command {
        None => Err(GameError::Usage("no command given (see `sph --help`)".into())),
        Some(Command::App(args)) => app::app(&args),
        Some(Command::Run(args)) => run::run(&args),
        Some(Command::Bench(args)) => bench::bench(&args),
        Some(Command::Check { files }) => Ok(check::check(&files)),
        Some(Command::Devices) => devices::devices(),
        Some(Command::Validate(args)) => validate::validate(&args),
        Some(Command::Study(command)) => study::study(&command),
    }
}
