//! What accuracy costs: runs of the dam break and the hydrostatic tank
//! over resolution, model, kernel, neighbour cap and CFL number, each a
//! point of wall seconds per simulated second against two errors: the dam
//! break's front error (against Martin & Moyce) and its largest
//! compression, the tank's pressure error and its interior density error.

use indicatif::ProgressBar;

use engine::compute::OpenCLSystem;

use super::{ModelKind, Variant};
use crate::output::Outcome;
use crate::scene::{KernelChoice, Scene};
use crate::validation::{self, Case, CaseRun, ValidationError};

/// The two cases of the study.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AccuracyCase {
    /// Mean relative front error against Martin & Moyce up to T, and the
    /// largest compression max(rho / rho0 - 1) over the run.
    DamBreak,
    /// Mean |p / (rho0 g d) - 1| of the mid-depth and bottom probes after
    /// settling, and max |rho / rho0 - 1| of the interior at the end.
    Hydrostatic,
}

/// The thesis model as the thesis ran it: a soft linear equation of state
/// (k = c0^2 with c0 this multiple of sqrt(2 g H)) and a fixed step (this
/// multiple of dt_CFL), inside the stable region of its stability maps
/// (`sph study stability`: stable up to about 1.2 dt_CFL at 2x on the dam
/// break, 2 dt_CFL in the tank, at a/dp = H/dp = 20), where its points
/// reach the chart; at the scenes' own stiffness it is unstable.
pub const THESIS_SOUND_MULTIPLE: f64 = 2.0;
pub const THESIS_DT_MULTIPLE: f64 = 0.5;

impl AccuracyCase {
    /// The validation case it measures (its scenes and resolutions).
    pub fn case(self) -> Case {
        match self {
            AccuracyCase::DamBreak => Case::DamBreak,
            AccuracyCase::Hydrostatic => Case::Hydrostatic,
        }
    }

    pub fn name(self) -> &'static str {
        self.case().name()
    }

    /// What the two errors are, with their units, as the chart's panels say.
    pub fn error_names(self) -> [&'static str; 2] {
        match self {
            AccuracyCase::DamBreak => {
                ["mean front error vs Martin & Moyce (fraction)", "largest compression rho/rho0 - 1 (fraction)"]
            }
            AccuracyCase::Hydrostatic => {
                ["pressure error |p / (rho0 g d) - 1| (fraction)", "interior density error |rho/rho0 - 1| (fraction)"]
            }
        }
    }
}

/// One configuration of the study.
#[derive(Clone, Debug)]
pub struct Configuration {
    pub model: ModelKind,
    /// The series the point belongs to, e.g. "improved, Wendland".
    pub label: String,
    /// a/dp or H/dp.
    pub resolution: f64,
    pub variant: Variant,
}

/// DFSPH's density tolerances the study charts, each a series over resolution.
pub const DFSPH_TOLERANCES: [f64; 2] = [1e-3, 1e-2];

/// The configurations for `resolutions` (coarse to fine): each model and
/// kernel at each resolution, DFSPH at each of [`DFSPH_TOLERANCES`], and at
/// the middle resolution the improved Wendland model with a lower neighbour
/// cap and other CFL numbers.
pub fn configurations(resolutions: &[f64], caps: &[u32], cfls: &[f64]) -> Vec<Configuration> {
    let thesis = Variant {
        sound_multiple: Some(THESIS_SOUND_MULTIPLE),
        fixed_dt_multiple: Some(THESIS_DT_MULTIPLE),
        ..Variant::default()
    };
    let models = [
        (ModelKind::Thesis, "thesis (Mueller, soft linear EOS, fixed dt)", thesis),
        (
            ModelKind::Improved,
            "improved, Wendland",
            Variant { kernel: Some(KernelChoice::Wendland), ..Variant::default() },
        ),
        (
            ModelKind::Improved,
            "improved, cubic spline",
            Variant { kernel: Some(KernelChoice::CubicSpline), ..Variant::default() },
        ),
    ];
    let mut list = Vec::new();
    for &(model, label, variant) in &models {
        for &resolution in resolutions {
            list.push(Configuration { model, label: label.to_string(), resolution, variant });
        }
    }
    for tolerance in DFSPH_TOLERANCES {
        for &resolution in resolutions {
            list.push(Configuration {
                model: ModelKind::Dfsph,
                label: format!("DFSPH, density tolerance {}%", 100.0 * tolerance),
                resolution,
                variant: Variant { density_tolerance: Some(tolerance), ..Variant::default() },
            });
        }
    }
    if let Some(&middle) = resolutions.get(resolutions.len() / 2) {
        let wendland = Variant { kernel: Some(KernelChoice::Wendland), ..Variant::default() };
        for &cap in caps {
            let variant = Variant { neighbours_to_find: Some(cap), ..wendland };
            list.push(Configuration {
                model: ModelKind::Improved,
                label: "improved, Wendland, neighbour cap / CFL".into(),
                resolution: middle,
                variant,
            });
        }
        for &cfl in cfls {
            let variant = Variant { cfl: Some(cfl), ..wendland };
            list.push(Configuration {
                model: ModelKind::Improved,
                label: "improved, Wendland, neighbour cap / CFL".into(),
                resolution: middle,
                variant,
            });
        }
    }
    list
}

/// A measured point.
#[derive(Clone, Debug)]
pub struct AccuracyPoint {
    pub case: AccuracyCase,
    pub configuration: Configuration,
    pub run: CaseRun,
    /// The case's two errors ([`AccuracyCase::error_names`]); NaN when the
    /// run was unstable.
    pub errors: [f64; 2],
}

/// Runs one configuration of `case` on `base` (the scene of its model):
/// the dam break to T = `until` (dimensionless), the tank to `until` s.
pub fn accuracy_point(
    cl: &OpenCLSystem,
    case: AccuracyCase,
    base: &Scene,
    configuration: &Configuration,
    until: f64,
    progress: &ProgressBar,
) -> Result<AccuracyPoint, ValidationError> {
    let variant =
        Variant { spacing: Some(case.case().spacing(base, configuration.resolution)), ..configuration.variant };
    let scene = variant.apply(base).map_err(|issue| ValidationError::Scene { scene: base.name.clone(), issue })?;
    let (run, errors) = match case {
        AccuracyCase::DamBreak => {
            let r = validation::dam_break(cl, &scene, until, progress)?;
            let compression = r.run.max_compression;
            (r.run, [r.mean_error, compression])
        }
        AccuracyCase::Hydrostatic => {
            let r = validation::hydrostatic(cl, &scene, until, progress)?;
            let pressure = r.pressures.iter().map(|p| p.4.abs()).sum::<f64>() / r.pressures.len() as f64;
            (r.run, [pressure, r.interior_density_error])
        }
    };
    let errors = if matches!(run.outcome, Outcome::Unstable { .. }) { [f64::NAN; 2] } else { errors };
    Ok(AccuracyPoint { case, configuration: configuration.clone(), run, errors })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_model_at_each_resolution_and_the_variations_at_the_middle_one() {
        let list = configurations(&[12.5, 25.0, 50.0], &[30, 36], &[0.1, 0.4]);
        assert_eq!(list.len(), 3 * 3 + 2 * 3 + 2 + 2);
        let dfsph: Vec<&Configuration> = list.iter().filter(|c| c.model == ModelKind::Dfsph).collect();
        assert_eq!(
            dfsph.iter().filter_map(|c| c.variant.density_tolerance).collect::<Vec<_>>(),
            [1e-3, 1e-3, 1e-3, 1e-2, 1e-2, 1e-2]
        );
        let middle: Vec<&Configuration> = list.iter().filter(|c| c.label.contains("cap / CFL")).collect();
        assert!(middle.iter().all(|c| c.resolution == 25.0 && c.model == ModelKind::Improved));
        assert_eq!(middle.iter().filter_map(|c| c.variant.neighbours_to_find).collect::<Vec<_>>(), vec![30, 36]);
        assert_eq!(middle.iter().filter_map(|c| c.variant.cfl).collect::<Vec<_>>(), vec![0.1, 0.4]);
        let thesis = list.iter().filter(|c| c.model == ModelKind::Thesis).count();
        assert_eq!(thesis, 3, "one thesis point per resolution");
    }
}
