//! What accuracy costs: runs of the dam break (front error against Martin
//! & Moyce) and the hydrostatic tank (pressure error) over resolution,
//! model, kernel, neighbour cap and CFL number, each a point of wall
//! seconds per simulated second against error.

use indicatif::ProgressBar;

use engine::compute::OpenCLSystem;

use super::{ModelKind, Variant};
use crate::output::Outcome;
use crate::scene::{KernelChoice, Scene};
use crate::validation::{self, Case, CaseRun, ValidationError};

/// The two cases of the study.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AccuracyCase {
    /// Mean relative front error against Martin & Moyce up to T.
    DamBreak,
    /// Mean |p / (rho0 g d) - 1| of the mid-depth and bottom probes after settling.
    Hydrostatic,
}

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

/// The configurations for `resolutions` (coarse to fine): each model and
/// kernel at each resolution, and at the middle resolution the improved
/// Wendland model with a lower neighbour cap and other CFL numbers.
pub fn configurations(resolutions: &[f64], caps: &[u32], cfls: &[f64]) -> Vec<Configuration> {
    let models = [
        (ModelKind::Thesis, "thesis (Mueller)", None),
        (ModelKind::Improved, "improved, Wendland", Some(KernelChoice::Wendland)),
        (ModelKind::Improved, "improved, cubic spline", Some(KernelChoice::CubicSpline)),
    ];
    let mut list = Vec::new();
    for &(model, label, kernel) in &models {
        for &resolution in resolutions {
            let variant = Variant { kernel, ..Variant::default() };
            list.push(Configuration { model, label: label.to_string(), resolution, variant });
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
    /// NaN when the run was unstable.
    pub error: f64,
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
    let (run, error) = match case {
        AccuracyCase::DamBreak => {
            let r = validation::dam_break(cl, &scene, until, progress)?;
            (r.run, r.mean_error)
        }
        AccuracyCase::Hydrostatic => {
            let r = validation::hydrostatic(cl, &scene, until, progress)?;
            let error = r.pressures.iter().map(|p| p.4.abs()).sum::<f64>() / r.pressures.len() as f64;
            (r.run, error)
        }
    };
    let error = if matches!(run.outcome, Outcome::Unstable { .. }) { f64::NAN } else { error };
    Ok(AccuracyPoint { case, configuration: configuration.clone(), run, error })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_model_at_each_resolution_and_the_variations_at_the_middle_one() {
        let list = configurations(&[12.5, 25.0, 50.0], &[30, 36], &[0.1, 0.4]);
        assert_eq!(list.len(), 3 * 3 + 2 + 2);
        let middle: Vec<&Configuration> = list.iter().filter(|c| c.label.contains("cap / CFL")).collect();
        assert!(middle.iter().all(|c| c.resolution == 25.0 && c.model == ModelKind::Improved));
        assert_eq!(middle.iter().filter_map(|c| c.variant.neighbours_to_find).collect::<Vec<_>>(), vec![30, 36]);
        assert_eq!(middle.iter().filter_map(|c| c.variant.cfl).collect::<Vec<_>>(), vec![0.1, 0.4]);
        let thesis = list.iter().filter(|c| c.model == ModelKind::Thesis).count();
        assert_eq!(thesis, 3, "one thesis point per resolution");
    }
}
