//! The adaptive time step (Monaghan 1992; Morris, Fox & Zhu 1997) and its
//! back-off after a step that failed the instability watch.

use super::{Health, Model};

/// dt = min(cfl h / (c0 + |v|max), 0.25 sqrt(h / |a|max), the model's own bound
/// ([`Model::time_step_bound`]: viscous, DFSPH's hydrostatic)), capped at `max`
/// (the f64 twin of `choose_time_step` in kernels/step_control.cl).
pub fn adaptive_dt(model: &Model, health: &Health, cfl: f64, max: f64) -> f64 {
    let h = model.kernel.smoothing_length;
    let courant = cfl * h / (model.speed_of_sound() + health.max_speed);
    let force = if health.max_acceleration > 0.0 { 0.25 * (h / health.max_acceleration).sqrt() } else { f64::INFINITY };
    let bound = model.time_step_bound().unwrap_or(f64::INFINITY);
    courant.min(force).min(bound).min(max)
}

/// The most halvings of the adaptive time step: a step is retried with dt
/// halved until it passes the watch or dt is 2^-6 = 1/64 of what the
/// criteria above give; then the run is unstable.
pub const MAX_HALVINGS: u32 = 6;

/// After a retry dt grows back by one halving per this many steps that
/// pass (by 2^(1/4) a step), up to the adaptive dt: from 1/2 in 4 steps,
/// from 1/64 in 24. Step-size controllers of ODE solvers do the same: a
/// rejected step is not followed by a larger one at once, and growth is
/// limited (Hairer, Norsett & Wanner 1993, II.4). A failure on the adaptive
/// step comes from a transient (an impact, a splash) that lasts several
/// steps; doubling back at once would meet it again at full dt, paying a
/// failed step and its retry each time.
pub const RECOVERY_STEPS: u32 = 4;

/// The factor 2^-halvings on the adaptive time step: 1, or less for a while
/// after a step failed the watch and was retried with dt halved.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Backoff {
    /// How many halvings are in force; drops by 1 / RECOVERY_STEPS per
    /// passing step (exact in binary while RECOVERY_STEPS is a power of two).
    halvings: f64,
}

impl Backoff {
    /// The halvings in force (a checkpoint keeps them).
    pub fn halvings(&self) -> f64 {
        self.halvings
    }

    /// A back-off with `halvings` in force (from a checkpoint).
    pub fn with_halvings(halvings: f64) -> Self {
        Self { halvings: halvings.clamp(0.0, MAX_HALVINGS as f64) }
    }

    pub fn factor(&self) -> f64 {
        0.5f64.powf(self.halvings)
    }

    /// Halves dt for a retry, never below 2^-MAX_HALVINGS; false (and
    /// unchanged) once it is there.
    pub fn halve(&mut self) -> bool {
        let limit = MAX_HALVINGS as f64;
        let can = self.halvings < limit;
        self.halvings = (self.halvings + 1.0).min(limit);
        can
    }

    /// After a step that passed the watch: grows back towards the adaptive dt.
    pub fn grow(&mut self) {
        self.halvings = (self.halvings - 1.0 / RECOVERY_STEPS as f64).max(0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::parse_scene;

    #[test]
    fn the_viscous_limit_holds_for_both_physical_viscosities_only() {
        let h = 0.03;
        let dt = |viscosity: &str| {
            let text = format!(
                r#"Scene(
                    name: "dt",
                    domain: (min: (0.0, 0.0, 0.0), max: (1.0, 1.0, 1.0)),
                    spacing: 0.02,
                    fluid: [(min: (0.0, 0.0, 0.0), max: (0.5, 0.5, 0.5))],
                    physics: (smoothing_length: Metres({h}), kernel: Wendland, equation_of_state: Tait(speed_of_sound: 10.0),
                              viscosity: {viscosity}, time_step: Adaptive(cfl: 1.0, max: 1.0)),
                )"#
            );
            let model = Model::new(&parse_scene(std::path::Path::new("inline"), &text).unwrap());
            adaptive_dt(&model, &Health::default(), 1.0, 1.0)
        };
        // at rest the Courant limit is h / c0 = 3 ms; 0.125 h^2 rho0 / mu is 1.125 ms at mu = 100 Pa s
        for viscosity in ["Laplacian(dynamic_viscosity: 100.0)", "Morris(dynamic_viscosity: 100.0)"] {
            assert!((dt(viscosity) - 0.125 * h * h * 1000.0 / 100.0).abs() < 1e-12, "{viscosity}");
        }
        assert!((dt("Artificial(alpha: 0.1)") - h / 10.0).abs() < 1e-12);
    }

    #[test]
    fn the_back_off_halves_down_to_its_floor_and_grows_back_to_one() {
        let mut backoff = Backoff::default();
        backoff.grow();
        assert_eq!(backoff.factor(), 1.0);
        for n in 1..=MAX_HALVINGS {
            assert!(backoff.halve());
            assert_eq!(backoff.factor(), 0.5f64.powi(n as i32));
        }
        assert!(!backoff.halve(), "no more than MAX_HALVINGS halvings");
        assert_eq!(backoff.factor(), 1.0 / 64.0);
        let mut steps = 0;
        while backoff.factor() < 1.0 {
            backoff.grow();
            steps += 1;
        }
        assert_eq!(steps, 24, "from 1/64 back to 1 at 2^(1/4) a step");
        // the floor holds across steps: from 2^-0.75 (half, grown once) the
        // halvings go 2^-1.75, ..., 2^-5.75 and stop at 1/64
        let mut backoff = Backoff::default();
        backoff.halve();
        backoff.grow();
        let halvings = std::iter::from_fn(|| backoff.halve().then_some(())).count();
        assert_eq!((halvings, backoff.factor()), (6, 1.0 / 64.0));
    }
}
