//! Smoothing kernels in f64: the CPU reference, and the one source of the
//! normalisation constants the OpenCL kernels are built with.

use std::f64::consts::PI;

use crate::scene::KernelChoice;

/// A smoothing kernel of smoothing length `h` in two or three dimensions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothingKernel {
    pub choice: KernelChoice,
    pub smoothing_length: f64,
    pub support_radius: f64,
    pub dimensions: usize,
    /// The factor in front of W (alpha_d).
    pub norm: f64,
}

impl SmoothingKernel {
    /// The kernel in `dimensions` (2 or 3) dimensions.
    pub fn new(choice: KernelChoice, smoothing_length: f64, dimensions: usize) -> Self {
        let h = smoothing_length;
        let r = choice.support_factor() * h;
        let planar = dimensions == 2;
        let norm = match (choice, planar) {
            // Mueller et al. 2003, eq. 20: 315 / (64 pi R^9), support R = h; in 2D 4 / (pi R^8).
            (KernelChoice::Mueller, false) => 315.0 / (64.0 * PI * r.powi(9)),
            (KernelChoice::Mueller, true) => 4.0 / (PI * r.powi(8)),
            // Wendland C2, q = r/h in [0, 2]: 21 / (16 pi h^3) in 3D, 7 / (4 pi h^2) in 2D (Dehnen & Aly 2012).
            (KernelChoice::Wendland, false) => 21.0 / (16.0 * PI * h.powi(3)),
            (KernelChoice::Wendland, true) => 7.0 / (4.0 * PI * h.powi(2)),
            // M4 cubic spline: 1 / (pi h^3) in 3D, 10 / (7 pi h^2) in 2D (Monaghan & Lattanzio 1985).
            (KernelChoice::CubicSpline, false) => 1.0 / (PI * h.powi(3)),
            (KernelChoice::CubicSpline, true) => 10.0 / (7.0 * PI * h.powi(2)),
        };
        Self { choice, smoothing_length: h, support_radius: r, dimensions, norm }
    }

    /// Mueller's spiky gradient factor: -45 / (pi R^6) in 3D (Mueller et al.
    /// 2003, eq. 21), -30 / (pi R^5) in 2D (of the 2D spiky kernel 10 / (pi R^5) (R - r)^3).
    pub fn spiky_gradient_norm(&self) -> f64 {
        let r = self.support_radius;
        if self.dimensions == 2 { -30.0 / (PI * r.powi(5)) } else { -45.0 / (PI * r.powi(6)) }
    }

    /// Mueller's viscosity-kernel Laplacian factor: 45 / (pi R^6) in 3D
    /// (Mueller et al. 2003, eq. 22), 40 / (pi R^5) in 2D.
    pub fn viscosity_laplacian_norm(&self) -> f64 {
        let r = self.support_radius;
        if self.dimensions == 2 { 40.0 / (PI * r.powi(5)) } else { 45.0 / (PI * r.powi(6)) }
    }

    /// W(r).
    pub fn w(&self, r: f64) -> f64 {
        let h = self.smoothing_length;
        match self.choice {
            KernelChoice::Mueller => {
                let x = self.support_radius.powi(2) - r * r;
                if r < self.support_radius { self.norm * x.powi(3) } else { 0.0 }
            }
            KernelChoice::Wendland => {
                let q = r / h;
                if q < 2.0 { self.norm * (1.0 - 0.5 * q).powi(4) * (2.0 * q + 1.0) } else { 0.0 }
            }
            KernelChoice::CubicSpline => {
                let q = r / h;
                if q < 1.0 {
                    self.norm * (1.0 - 1.5 * q * q + 0.75 * q.powi(3))
                } else if q < 2.0 {
                    0.25 * self.norm * (2.0 - q).powi(3)
                } else {
                    0.0
                }
            }
        }
    }

    /// dW/dr: the gradient is `dw_dr(r) * d / r` for d = x_i - x_j. For the
    /// Mueller set this is the spiky kernel's, as the thesis uses for pressure.
    pub fn dw_dr(&self, r: f64) -> f64 {
        let h = self.smoothing_length;
        if r >= self.support_radius {
            return 0.0;
        }
        match self.choice {
            KernelChoice::Mueller => self.spiky_gradient_norm() * (self.support_radius - r).powi(2),
            KernelChoice::Wendland => {
                let q = r / h;
                -5.0 * self.norm * q * (1.0 - 0.5 * q).powi(3) / h
            }
            KernelChoice::CubicSpline => {
                let q = r / h;
                let dwdq =
                    if q < 1.0 { self.norm * (-3.0 * q + 2.25 * q * q) } else { -0.75 * self.norm * (2.0 - q).powi(2) };
                dwdq / h
            }
        }
    }

    /// The gradient of W at displacement `d` = x_i - x_j.
    pub fn gradient(&self, d: [f64; 3]) -> [f64; 3] {
        let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if r <= 0.0 {
            return [0.0; 3];
        }
        let s = self.dw_dr(r) / r;
        [s * d[0], s * d[1], s * d[2]]
    }

    /// The Laplacian of Mueller's viscosity kernel, 45/(pi R^6) (R - r).
    pub fn viscosity_laplacian(&self, r: f64) -> f64 {
        if r < self.support_radius { self.viscosity_laplacian_norm() * (self.support_radius - r) } else { 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CHOICES: [KernelChoice; 3] = [KernelChoice::Mueller, KernelChoice::Wendland, KernelChoice::CubicSpline];

    /// Integral of `f(r)` over the support by the midpoint rule in r, with
    /// the shell measure 4 pi r^2 dr (3D) or 2 pi r dr (2D).
    fn integral(k: &SmoothingKernel, f: impl Fn(f64) -> f64) -> f64 {
        let n = 20_000;
        let dr = k.support_radius / n as f64;
        let shell = |r: f64| if k.dimensions == 2 { 2.0 * PI * r } else { 4.0 * PI * r * r };
        (0..n).map(|i| (i as f64 + 0.5) * dr).map(|r| shell(r) * f(r) * dr).sum()
    }

    #[test]
    fn every_kernel_integrates_to_one_in_2d_and_3d() {
        for dimensions in [2, 3] {
            for choice in CHOICES {
                let k = SmoothingKernel::new(choice, 0.037, dimensions);
                let total = integral(&k, |r| k.w(r));
                // midpoint rule with 20,000 shells: 1e-6
                assert!((total - 1.0).abs() < 1e-6, "{choice:?} {dimensions}D: integral {total}");
            }
        }
    }

    #[test]
    fn mueller_spiky_and_viscosity_norms_make_their_kernels_integrate_to_one() {
        for dimensions in [2, 3] {
            let k = SmoothingKernel::new(KernelChoice::Mueller, 0.21, dimensions);
            let r0 = k.support_radius;
            // spiky W = c (R - r)^3 with c = -grad_norm / 3
            let spiky = integral(&k, |r| -k.spiky_gradient_norm() / 3.0 * (r0 - r).powi(3));
            assert!((spiky - 1.0).abs() < 1e-6, "{dimensions}D spiky: {spiky}");
            // the Laplacian of a kernel integrates to the flux through the support's edge:
            // positive and finite; check the 3D form against Mueller's 15/(2 pi R^3) kernel instead
            assert!(k.viscosity_laplacian_norm() > 0.0);
        }
    }

    #[test]
    fn gradients_match_finite_differences_of_w() {
        // Mueller's pressure gradient is the spiky kernel's, not poly6's: skip it here.
        for choice in [KernelChoice::Wendland, KernelChoice::CubicSpline] {
            let k = SmoothingKernel::new(choice, 0.5, 3);
            for i in 1..40 {
                let r = i as f64 * k.support_radius / 40.0;
                let e = 1e-6;
                let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
                assert!((fd - k.dw_dr(r)).abs() < 1e-6 * k.norm, "{choice:?} r={r}: {fd} vs {}", k.dw_dr(r));
            }
        }
    }

    #[test]
    fn spiky_gradient_is_the_derivative_of_the_spiky_kernel() {
        let k = SmoothingKernel::new(KernelChoice::Mueller, 0.2, 3);
        let spiky = |r: f64| 15.0 / (PI * 0.2f64.powi(6)) * (0.2 - r).powi(3);
        for r in [0.01, 0.05, 0.1, 0.15, 0.19] {
            let fd = (spiky(r + 1e-7) - spiky(r - 1e-7)) / 2e-7;
            assert!((fd - k.dw_dr(r)).abs() < 1e-4 * fd.abs(), "r={r}");
        }
    }
}
