//! `sph validate CASE`: runs a validation case at several resolutions and
//! models, writes CSV and PNG plots into its folder and prints the errors.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use engine::compute::OpenCLSystem;
use engine::data::DataError;

use super::case_report::CaseReport;
use super::run::progress_bar;
use super::verbosity::say;
use crate::error::GameError;
use crate::output::OutputError;
use crate::scene::{Scene, load_scene};
use crate::sph::Stop;
use crate::validation::{Case, ModelKind};

/// The validation cases.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum CaseName {
    /// Martin & Moyce (1952) surge front, thesis and improved model.
    DamBreak,
    /// Pressure, density and calm of water at rest in a closed tank.
    Hydrostatic,
    /// Kinetic-energy decay of the Taylor-Green vortex at Re = 100.
    TaylorGreen,
    /// SPHERIC test 2: pressure and water-height probes of a dam break onto a box.
    Spheric2,
    /// A tank shaken along x off resonance, then free: elevation against
    /// linear theory, free sloshing frequency against w1.
    Sloshing,
    /// A piston paddle's waves at kh = 0.5 to 2 against Biesel's transfer function.
    WaveMaker,
    /// Every case, one after the other.
    All,
    /// Every case over its ladder of four resolutions: log-log charts of
    /// error against spacing, with the observed order.
    Convergence,
}

#[derive(Debug, clap::Args)]
pub struct ValidateArgs {
    #[arg(value_enum)]
    pub case: CaseName,
    /// OpenCL device: a substring of "platform / device".
    #[arg(long)]
    pub device: Option<String>,
    /// Output folder (one subfolder per case).
    #[arg(long, default_value = "out/validate")]
    pub out: PathBuf,
    /// Resolutions: a/dp (dam break), H/dp (tank), L/dp (vortex, sloshing),
    /// the spacing in metres (SPHERIC) or h/dp (wave maker). Default:
    /// 25,50,100 / 20,40,80 / 25,50,100 / 0.02,0.01 / 25,50,100 / 10,20,40.
    #[arg(long, value_delimiter = ',')]
    pub resolutions: Option<Vec<f64>>,
    /// How long to run: T = t sqrt(2g/a) for the dam break (default 6), the
    /// wave periods measured at each probe for the wave maker (4), seconds
    /// otherwise (tank 2, vortex 1, SPHERIC 6, sloshing 10.5).
    #[arg(long)]
    pub until: Option<f64>,
    /// Where the cases' scenes are.
    #[arg(long, default_value = "data/scenes")]
    pub scenes: PathBuf,
    /// A reduced plan (a few minutes on 2 CPU cores): each case at the two
    /// coarsest resolutions of its convergence ladder (SPHERIC at 0.04 m to
    /// 1.4 s); with `convergence`, two rungs. Says what it leaves out.
    #[arg(long, conflicts_with_all = ["resolutions", "until"])]
    pub quick: bool,
    /// `convergence`: how many rungs of each case's ladder to run, from the
    /// coarsest (the ladders: 12.5-100 a/dp, 10-80 H/dp, 25-200 L/dp,
    /// 0.04-0.014 m, 12.5-100 L/dp, 10-80 h/dp).
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u8).range(2..=4))]
    pub levels: u8,
    /// `wave-maker`: the wave numbers kh to run (default 0.5,1,1.5,2).
    #[arg(long, value_delimiter = ',')]
    pub kh: Option<Vec<f64>>,
    /// `wave-maker`: the paddle, a piston stroking along the flume or a
    /// flap swinging about a hinge at the floor, each against its own
    /// Biesel transfer function [default: piston].
    #[arg(long, value_enum)]
    pub paddle: Option<crate::validation::Paddle>,
}

impl CaseName {
    /// The cases it names.
    fn cases(self) -> Vec<Case> {
        match self {
            CaseName::DamBreak => vec![Case::DamBreak],
            CaseName::Hydrostatic => vec![Case::Hydrostatic],
            CaseName::TaylorGreen => vec![Case::TaylorGreen],
            CaseName::Spheric2 => vec![Case::Spheric2],
            CaseName::Sloshing => vec![Case::Sloshing],
            CaseName::WaveMaker => vec![Case::WaveMaker],
            CaseName::All | CaseName::Convergence => Case::ALL.to_vec(),
        }
    }
}

/// `sph validate CASE`.
pub fn validate(args: &ValidateArgs) -> Result<ExitCode, GameError> {
    if let Some(kh) = &args.kh {
        if args.case != CaseName::WaveMaker {
            return Err(GameError::Usage("--kh is the wave maker's: run it with `sph validate wave-maker`".into()));
        }
        if kh.is_empty() {
            return Err(GameError::Usage("--kh needs at least one wave number".into()));
        }
        if let Some(bad) = kh.iter().find(|k| !(k.is_finite() && **k > 0.0)) {
            return Err(GameError::Usage(format!("--kh takes positive wave numbers, found {bad}")));
        }
    }
    if args.paddle.is_some() && args.case != CaseName::WaveMaker {
        return Err(GameError::Usage("--paddle is the wave maker's: run it with `sph validate wave-maker`".into()));
    }
    if args.case == CaseName::Convergence && (args.resolutions.is_some() || args.until.is_some()) {
        return Err(GameError::Usage(
            "convergence runs each case's own ladder: --resolutions and --until are not for it (--levels is)".into(),
        ));
    }
    let cl = OpenCLSystem::new(args.device.as_deref())?;
    if let Some(notice) = cl.notice() {
        say!("note: {notice}");
    }
    say!("device: {}", cl.device().label());
    if args.case == CaseName::Convergence {
        let converged = super::convergence::convergence(&cl, args)?;
        return Ok(super::exit::finished(converged));
    }
    let mut all_stable = true;
    for case in args.case.cases() {
        all_stable &= validate_case(&cl, case, args)?;
    }
    Ok(super::exit::finished(all_stable))
}

/// Runs one case over its models and resolutions; false if a run was unstable.
fn validate_case(cl: &OpenCLSystem, case: Case, args: &ValidateArgs) -> Result<bool, GameError> {
    let plan = case.plan();
    // a flap's figures beside the piston's, not over them
    let dir = match args.paddle {
        Some(crate::validation::Paddle::Flap) => args.out.join(format!("{}_flap", case.name())),
        _ => args.out.join(case.name()),
    };
    std::fs::create_dir_all(&dir).map_err(OutputError::at(&dir))?;
    let (resolutions, until) = if args.quick {
        let ladder = case.ladder();
        let rungs = if matches!(case, Case::Spheric2 | Case::WaveMaker) { 1 } else { 2 };
        let until = if case == Case::Spheric2 { ladder.until } else { plan.until };
        eprintln!(
            "quick: {case} at {:?} to {until} (left out: {:?}, the full plan's {:?} to {})",
            &ladder.resolutions[..rungs],
            &ladder.resolutions[rungs..],
            plan.resolutions,
            plan.until
        );
        (ladder.resolutions[..rungs].to_vec(), until)
    } else {
        (args.resolutions.clone().unwrap_or_else(|| plan.resolutions.to_vec()), args.until.unwrap_or(plan.until))
    };
    if !(until.is_finite() && until > 0.0) {
        return Err(GameError::Usage(format!("--until must be a positive number, found {until}")));
    }
    let mut report =
        CaseReport::new(case, super::made_on(&cl.device().label())).with_paddle(args.paddle.unwrap_or_default());
    if let Some(kh) = &args.kh {
        report.wave_numbers = kh.clone();
    }
    let mut scenes = Vec::new();
    for &model in plan.models {
        scenes.push((model.name(), CaseScene::load(&args.scenes, case, model)?));
    }
    for &(name, file) in plan.variants {
        scenes.push((name, CaseScene::load_file(&args.scenes, case, file)?));
    }
    // Each run's lines are printed, and the case's files rewritten, as it
    // ends: a validation stopped part-way keeps the runs it finished.
    let mut printed = 0;
    for (model, base) in &scenes {
        for &resolution in &resolutions {
            let scene = base.at(resolution)?;
            let progress = progress_bar(Stop::Time(until));
            progress.set_message(format!("{} {model} at {resolution}", case.name()));
            report.run(cl, model, resolution, &scene, until, &progress)?;
            progress.finish_and_clear();
            print!("{}", &report.table[printed..]);
            printed = report.table.len();
            report.write(&dir)?;
        }
    }
    say!("wrote {}", dir.display());
    Ok(report.stable)
}

/// A case's scene for a model, as shipped, to be set to a resolution.
pub(super) struct CaseScene {
    case: Case,
    path: PathBuf,
    scene: Scene,
}

impl CaseScene {
    pub(super) fn load(scenes: &Path, case: Case, model: ModelKind) -> Result<Self, GameError> {
        let file = case
            .scene_file(model)
            .ok_or_else(|| GameError::Usage(format!("{case} has no scene for the {} model", model.name())))?;
        Self::load_file(scenes, case, file)
    }

    /// The case's scene in `file` (a plan's variant).
    pub(super) fn load_file(scenes: &Path, case: Case, file: &str) -> Result<Self, GameError> {
        let path = crate::data_dir::locate(&scenes.join(file));
        let scene = load_scene(&path)?;
        Ok(Self { case, path, scene })
    }

    /// The scene at `resolution` (`Case::spacing`), h/dp and the CFL number kept.
    pub(super) fn at(&self, resolution: f64) -> Result<Scene, GameError> {
        let spacing = self.case.spacing(&self.scene, resolution);
        let scene = self.scene.at_spacing(spacing).map_err(|issue| {
            DataError::new(
                &self.path,
                None,
                format!("at resolution {resolution}: {}: {}", issue.path.join("."), issue.message),
            )
        })?;
        Ok(scene)
    }
}
