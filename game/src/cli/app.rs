use std::path::{Path, PathBuf};
use std::process::ExitCode;

use engine::render::WindowSettings;

use crate::app::{AppSetup, Capture, QUIET, Recording, WaterGame};
use crate::error::GameError;
use crate::output::movie;

#[derive(Debug, clap::Args)]
pub struct AppArgs {
    /// The scene file (default: the one data/actors/water.ron names).
    pub scene: Option<PathBuf>,
    /// OpenCL device: a substring of "platform / device" (see `sph devices`).
    #[arg(long)]
    pub device: Option<String>,
    /// Quit after this many frames.
    #[arg(long)]
    pub frames: Option<u64>,
    /// Save frames as PNG into this folder (frame_00000.png, ...).
    #[arg(long)]
    pub capture: Option<PathBuf>,
    /// With --capture, save every this many frames.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub capture_every: u64,
    /// Record every drawn frame into this movie (e.g. app.mp4), played at
    /// 25 frames a second: H.264 by ffmpeg (or `SPH_FFMPEG`'s program),
    /// written when the app quits; without ffmpeg, PNGs in `<name>_frames/`.
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Window size, pixels.
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    #[arg(long, default_value_t = 720)]
    pub height: u32,
    /// Set every scene shown to this particle spacing (metres; coarser runs
    /// faster on a CPU): the smoothing length in spacings and a fixed time
    /// step scale with it.
    #[arg(long)]
    pub spacing: Option<f64>,
    /// SPH steps per drawn frame, a fixed count (default: the water
    /// actor's, as many as keep its `frame_rate`, 30 frames a second, and
    /// no more than real time needs).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub substeps: Option<u32>,
    /// Every frame waits for its steps, however long they take (default:
    /// the steps run on their own thread and a frame waits for them at
    /// most the water actor's `frame_wait`, 0.02 s, so the window keeps
    /// drawing and reading input on a slow device).
    #[arg(long)]
    pub lockstep: bool,
    /// Do not wait for the vertical blank (run as fast as possible).
    #[arg(long)]
    pub no_vsync: bool,
    /// Live editing: apply edits of data/actors/{camera,water,controls}.ron
    /// and of the scene shown while the app runs.
    #[arg(long)]
    pub watch: bool,
}

/// `sph app [SCENE] ...`.
pub fn app(args: &AppArgs) -> Result<ExitCode, GameError> {
    let setup = AppSetup {
        actors_dir: crate::data_dir::locate(Path::new("data/actors")),
        scene: args.scene.clone(),
        scenes_dir: crate::data_dir::locate(Path::new("data/scenes")),
        device: args.device.clone(),
        frames: args.frames,
        capture: args.capture.clone().map(|dir| Capture { dir, every: args.capture_every }),
        record: args.record.clone().map(|path| Recording { path, encoder: movie::encoder_program() }),
        watch: args.watch.then_some(QUIET),
        spacing: args.spacing,
        substeps: args.substeps,
        lockstep: args.lockstep,
    };
    let app = WaterGame::load(setup)?;
    let window = WindowSettings { title: "sph".into(), width: args.width, height: args.height, vsync: !args.no_vsync };
    app.run_window(window)?;
    Ok(ExitCode::SUCCESS)
}
