//! The adaptive time step (Monaghan 1992; Morris, Fox & Zhu 1997).

use super::{Health, Model};
use crate::scene::Viscosity;

/// dt = min(cfl h / (c0 + |v|max), 0.25 sqrt(h / |a|max), 0.125 h^2 / nu), capped at `max`.
pub fn adaptive_dt(model: &Model, health: &Health, cfl: f64, max: f64) -> f64 {
    let h = model.kernel.smoothing_length;
    let courant = cfl * h / (model.speed_of_sound() + health.max_speed);
    let force = if health.max_acceleration > 0.0 { 0.25 * (h / health.max_acceleration).sqrt() } else { f64::INFINITY };
    let viscous = match model.viscosity {
        Viscosity::Laplacian { dynamic_viscosity } if dynamic_viscosity > 0.0 => {
            0.125 * h * h * model.rest_density / dynamic_viscosity
        }
        _ => f64::INFINITY,
    };
    courant.min(force).min(viscous).min(max)
}
