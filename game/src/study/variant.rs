//! One configuration of a study: a base scene with its sound speed, time
//! step, resolution, kernel and neighbour cap changed.

use crate::scene::{
    EquationOfState, KernelChoice, NeighbourSearch, PressureSolver, Scene, SceneIssue, TimeStep, Viscosity,
};

/// The CFL number the time-step multiples of a study refer to: dt_CFL =
/// 0.2 h / c0 (h the smoothing length; the support radius for Mueller's
/// kernels), the number the shipped scenes use.
pub const REFERENCE_CFL: f64 = 0.2;

/// Changes to a base scene; `None` keeps the scene's own value.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Variant {
    pub spacing: Option<f64>,
    /// c0 as a multiple of the expected largest speed sqrt(2 |g| H) (H: the
    /// first fluid block's height); the thesis's linear EOS gets k = c0^2.
    pub sound_multiple: Option<f64>,
    /// The time step as a multiple of dt_CFL = [`REFERENCE_CFL`] h / c0: a
    /// fixed step becomes that step, an adaptive one gets its CFL number
    /// (and its cap) multiplied.
    pub dt_multiple: Option<f64>,
    /// The CFL number of an adaptive step (ignored with a fixed one).
    pub cfl: Option<f64>,
    /// A fixed step of this multiple of dt_CFL, whatever step the scene
    /// has (`dt_multiple` and `cfl` are then ignored): the stability maps probe the method, not a step controller
    /// (which would retreat from a step too long, or refuse a CFL number over 1).
    pub fixed_dt_multiple: Option<f64>,
    /// The dynamic viscosity mu (Pa s) of a physical viscosity (Laplacian
    /// or Morris; ignored with another).
    pub dynamic_viscosity: Option<f64>,
    pub kernel: Option<KernelChoice>,
    /// A neighbour cap: the octant map's stored lists of this length.
    pub neighbours_to_find: Option<u32>,
    /// DFSPH's density tolerance (ignored without DFSPH).
    pub density_tolerance: Option<f64>,
}

/// The largest speed a scene's flow is expected to reach: free fall over
/// the height of its first fluid block, sqrt(2 |g| H).
pub fn expected_speed(scene: &Scene) -> f64 {
    let g = scene.gravity_magnitude();
    let height = scene.fluid.first().map_or(0.0, |b| b.max[1] - b.min[1]);
    (2.0 * g * height).sqrt()
}

impl Variant {
    /// The base scene with these changes, validated.
    pub fn apply(&self, base: &Scene) -> Result<Scene, SceneIssue> {
        let mut scene = match self.spacing {
            Some(dp) => base.at_spacing(dp)?,
            None => base.clone(),
        };
        let physics = &mut scene.physics;
        if let Some(kernel) = self.kernel {
            physics.kernel = kernel;
        }
        if let Some(n) = self.neighbours_to_find {
            physics.neighbour_search = NeighbourSearch::OctantMap;
            physics.neighbours_to_find = Some(n);
        }
        if let Some(multiple) = self.sound_multiple {
            let c0 = multiple * expected_speed(base);
            match &mut physics.equation_of_state {
                Some(EquationOfState::Linear { stiffness }) => *stiffness = c0 * c0,
                Some(EquationOfState::Tait { speed_of_sound, .. }) => *speed_of_sound = c0,
                // DFSPH's fluid has no sound
                None => {}
            }
        }
        if let (Some(tolerance), PressureSolver::Dfsph { density_tolerance, .. }) =
            (self.density_tolerance, &mut physics.pressure)
        {
            *density_tolerance = tolerance;
        }
        if let Some(mu) = self.dynamic_viscosity {
            match &mut physics.viscosity {
                Viscosity::Laplacian { dynamic_viscosity } | Viscosity::Morris { dynamic_viscosity } => {
                    *dynamic_viscosity = mu
                }
                Viscosity::None | Viscosity::Artificial { .. } => {}
            }
        }
        let dt_cfl = REFERENCE_CFL * scene.acoustic_time();
        if let Some(multiple) = self.fixed_dt_multiple {
            scene.physics.time_step = TimeStep::Fixed(multiple * dt_cfl);
        } else {
            match (&mut scene.physics.time_step, self.dt_multiple, self.cfl) {
                (TimeStep::Fixed(dt), Some(m), _) => *dt = m * dt_cfl,
                (TimeStep::Adaptive { cfl, max }, Some(m), _) => {
                    *cfl = m * REFERENCE_CFL;
                    *max = m * dt_cfl;
                }
                (TimeStep::Adaptive { cfl, max }, None, Some(c)) => {
                    *cfl = c;
                    *max = max.max(c / REFERENCE_CFL * dt_cfl);
                }
                _ => {}
            }
        }
        scene.validate()?;
        Ok(scene)
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::scene::load_scene;

    #[test]
    fn multiples_set_the_sound_speed_and_the_step_of_both_models() {
        for (file, thesis) in [("dam_break_2d_thesis.ron", true), ("dam_break_2d.ron", false)] {
            let base = load_scene(&Path::new("../data/scenes").join(file)).unwrap();
            let v = Variant { sound_multiple: Some(20.0), dt_multiple: Some(0.5), ..Variant::default() };
            let scene = v.apply(&base).unwrap();
            let expected = 20.0 * (2.0f64 * 9.81 * 1.0).sqrt();
            let h = scene.smoothing_length();
            match (scene.physics.equation_of_state, scene.physics.time_step) {
                (Some(EquationOfState::Linear { stiffness }), TimeStep::Fixed(dt)) if thesis => {
                    assert!((stiffness.sqrt() / expected - 1.0).abs() < 1e-12);
                    assert!((dt / (0.5 * 0.2 * h / expected) - 1.0).abs() < 1e-12);
                }
                (Some(EquationOfState::Tait { speed_of_sound, .. }), TimeStep::Adaptive { cfl, max }) if !thesis => {
                    assert!((speed_of_sound / expected - 1.0).abs() < 1e-12);
                    assert!((cfl - 0.1).abs() < 1e-12);
                    assert!((max / (0.5 * 0.2 * h / expected) - 1.0).abs() < 1e-12);
                }
                other => panic!("{file}: unexpected {other:?}"),
            }
            let fixed =
                Variant { fixed_dt_multiple: Some(8.0), dynamic_viscosity: Some(0.05), ..v }.apply(&base).unwrap();
            let dt_cfl = 0.2 * fixed.smoothing_length() / fixed.physics.speed_of_sound();
            assert_eq!(fixed.physics.time_step, TimeStep::Fixed(8.0 * dt_cfl), "{file}: fixed, beyond a CFL of 1");
            if thesis {
                assert_eq!(fixed.physics.viscosity, Viscosity::Laplacian { dynamic_viscosity: 0.05 });
            }
        }
    }
}
