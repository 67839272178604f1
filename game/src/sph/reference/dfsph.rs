//! The CPU reference of DFSPH's solver kernels (kernels/dfsph.cl; Bender &
//! Koschier 2017), in f64: the factor, the warm start, one iteration's
//! stiffness and the velocity change it makes.

use super::{Particles, dot, length, sub};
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
            let (mut fluid, mut wall, mut mirrored) = ([0.0; 3], [0.0; 3], [0.0; 3]);
            let mut squares = 0.0;
            for &j in &neighbours[i] {
                let d = model.grid.displacement(p.position[i], p.position[j]);
                let grad = k.gradient(d);
                rho += p.mass[j] * k.w(length(d));
                if p.boundary[j] {
                    let n = normal(p, j);
                    for a in 0..3 {
                        wall[a] += p.mass[j] * grad[a];
                        mirrored[a] += 2.0 * p.mass[j] * dot(n, grad) * n[a];
                    }
                } else {
                    for a in 0..3 {
                        fluid[a] += p.mass[j] * grad[a];
                    }
                    squares += p.mass[i] * p.mass[j] * dot(grad, grad);
                }
            }
            let pushed = [0, 1, 2].map(|a| fluid[a] + 2.0 * wall[a]);
            let seen = [0, 1, 2].map(|a| fluid[a] + mirrored[a]);
            let denominator = dot(pushed, seen) + squares;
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
    let rate = density_rate(model, p, neighbours);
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

/// The wall normal of boundary particle `b` (its wall site, into the fluid).
fn normal(p: &Particles, b: usize) -> [f64; 3] {
    [p.wall[b][0], p.wall[b][1], p.wall[b][2]]
}

/// DENSITY_RATE: the continuity equation's rate at each fluid particle, the
/// walls' part with the particle's velocity relative to the wall mirrored
/// along the wall's normal, 2 Psi_b ((v_i - v_b) . n) (n . grad W_ib).
fn density_rate(model: &Model, p: &Particles, neighbours: &[Vec<usize>]) -> Vec<f64> {
    super::pair_sums(model, p, neighbours, |i, j, grad| {
        let v_ij = sub(p.velocity[i], p.velocity[j]);
        if p.boundary[j] {
            let n = normal(p, j);
            2.0 * p.mass[j] * dot(v_ij, n) * dot(n, grad)
        } else {
            p.mass[j] * dot(v_ij, grad)
        }
    })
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
                let s = if p.boundary[j] { 2.0 * k_i } else { k_i + kappa[j] / density[j] };
                for a in 0..3 {
                    v[a] -= dt * p.mass[j] * s * grad[a];
                }
            }
            v
        })
        .collect()
}
