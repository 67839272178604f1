//! The CPU reference of DFSPH's solver kernels (kernels/dfsph.cl; Bender &
//! Koschier 2017), in f64: the factor, the warm start, one iteration's
//! stiffness and the velocity change it makes.

use super::{Particles, dot, length};
use crate::sph::Model;

/// `compute_dfsph_factor`: the summed density and the factor alpha of each
/// particle (rest density and 0 for boundary particles).
pub fn factor(model: &Model, p: &Particles, neighbours: &[Vec<usize>]) -> (Vec<f64>, Vec<f64>) {
    let k = &model.kernel;
    (0..p.position.len())
        .map(|i| {
            if p.boundary[i] {
                return (model.rest_density, 0.0);
            }
            let mut rho = p.mass[i] * k.w(0.0);
            let mut gradient = [0.0; 3];
            let mut squares = 0.0;
            for &j in &neighbours[i] {
                let d = model.grid.displacement(p.position[i], p.position[j]);
                let grad = k.gradient(d);
                rho += p.mass[j] * k.w(length(d));
                for a in 0..3 {
                    gradient[a] += p.mass[j] * grad[a];
                }
                if !p.boundary[j] {
                    squares += p.mass[i] * p.mass[j] * dot(grad, grad);
                }
            }
            let denominator = dot(gradient, gradient) + squares;
            (rho, if denominator > model.dfsph_denominator_floor() { rho / denominator } else { 0.0 })
        })
        .unzip()
}

/// `dfsph_stiffness`: each particle's error (the density solve's predicted
/// excess, or the divergence solve's compression over one step, none with
/// fewer than `Model::dfsph_min_neighbours` neighbours) and the stiffness
/// e alpha / dt^2 that removes it, for the velocities in `p`.
pub fn stiffness(
    model: &Model,
    p: &Particles,
    neighbours: &[Vec<usize>],
    (density, alpha): (&[f64], &[f64]),
    dt: f64,
    divergence: bool,
) -> (Vec<f64>, Vec<f64>) {
    let rate = super::continuity_rate(model, p, neighbours);
    (0..p.position.len())
        .map(|i| {
            if p.boundary[i] {
                return (0.0, 0.0);
            }
            let source = if divergence { 0.0 } else { density[i] - model.rest_density };
            let deficient = neighbours[i].len() < model.dfsph_min_neighbours() as usize;
            let error = if divergence && deficient { 0.0 } else { (source + dt * rate[i]).max(0.0) };
            (error, error * alpha[i] / (dt * dt))
        })
        .unzip()
}

/// `dfsph_begin_solve`: the stiffness a solve starts from, half of each
/// particle's `carried` total of the last step, but in the divergence
/// solve none for a particle the flow does not compress now (its error at
/// the velocities in `p` is 0).
pub fn warm_start(
    model: &Model,
    p: &Particles,
    neighbours: &[Vec<usize>],
    (density, alpha): (&[f64], &[f64]),
    carried: &[f64],
    dt: f64,
    divergence: bool,
) -> Vec<f64> {
    let (error, _) = stiffness(model, p, neighbours, (density, alpha), dt, divergence);
    (0..p.position.len())
        .map(|i| if p.boundary[i] || (divergence && error[i] == 0.0) { 0.0 } else { 0.5 * carried[i] })
        .collect()
}

/// `dfsph_velocity`: the velocities after the stiffness `kappa` acted for dt.
pub fn velocity(
    model: &Model,
    p: &Particles,
    neighbours: &[Vec<usize>],
    density: &[f64],
    kappa: &[f64],
    dt: f64,
) -> Vec<[f64; 3]> {
    (0..p.position.len())
        .map(|i| {
            if p.boundary[i] {
                return [0.0; 3];
            }
            let k_i = kappa[i] / density[i];
            let mut v = p.velocity[i];
            for &j in &neighbours[i] {
                let grad = model.kernel.gradient(model.grid.displacement(p.position[i], p.position[j]));
                let s = if p.boundary[j] { k_i } else { k_i + kappa[j] / density[j] };
                for a in 0..3 {
                    v[a] -= dt * p.mass[j] * s * grad[a];
                }
            }
            v
        })
        .collect()
}
