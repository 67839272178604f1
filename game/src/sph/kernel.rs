//! Smoothing kernels in f64: the CPU reference, and the one source of the
//! normalisation constants the OpenCL kernels are built with.

use std::f64::consts::PI;

use crate::scene::KernelChoice;

/// A smoothing kernel of smoothing length `h` in three dimensions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothingKernel {
    pub choice: KernelChoice,
    pub smoothing_length: f64,
    pub support_radius: f64,
    /// The factor in front of W (alpha_d).
    pub norm: f64,
}

impl SmoothingKernel {
    pub fn new(choice: KernelChoice, smoothing_length: f64) -> Self {
        let h = smoothing_length;
        let support_radius = choice.support_factor() * h;
        let norm = match choice {
            // Mueller et al. 2003, eq. 20: 315 / (64 pi h^9), support h.
            KernelChoice::Mueller => 315.0 / (64.0 * PI * support_radius.powi(9)),
            // Wendland C2 in 3D, q = r/h in [0, 2]: 21 / (16 pi h^3) (Dehnen & Aly 2012).
            KernelChoice::Wendland => 21.0 / (16.0 * PI * h.powi(3)),
            // M4 cubic spline in 3D: 1 / (pi h^3) (Monaghan & Lattanzio 1985).
            KernelChoice::CubicSpline => 1.0 / (PI * h.powi(3)),
        };
        Self { choice, smoothing_length: h, support_radius, norm }
    }

    /// Mueller's spiky gradient factor -45 / (pi R^6) (Mueller et al. 2003, eq. 21).
    pub fn spiky_gradient_norm(&self) -> f64 {
        -45.0 / (PI * self.support_radius.powi(6))
    }

    /// Mueller's viscosity-kernel Laplacian factor 45 / (pi R^6) (Mueller et al. 2003, eq. 22).
    pub fn viscosity_laplacian_norm(&self) -> f64 {
        45.0 / (PI * self.support_radius.powi(6))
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

    /// Integral of W over its support by the midpoint rule in r (4 pi r^2 dr).
    fn integral(k: &SmoothingKernel) -> f64 {
        let n = 20_000;
        let dr = k.support_radius / n as f64;
        (0..n).map(|i| (i as f64 + 0.5) * dr).map(|r| 4.0 * PI * r * r * k.w(r) * dr).sum()
    }

    #[test]
    fn every_kernel_integrates_to_one() {
        for choice in [KernelChoice::Mueller, KernelChoice::Wendland, KernelChoice::CubicSpline] {
            let k = SmoothingKernel::new(choice, 0.037);
            let total = integral(&k);
            assert!((total - 1.0).abs() < 1e-6, "{choice:?}: integral {total}");
        }
    }

    #[test]
    fn gradients_match_finite_differences_of_w() {
        // Mueller's pressure gradient is the spiky kernel's, not poly6's: skip it here.
        for choice in [KernelChoice::Wendland, KernelChoice::CubicSpline] {
            let k = SmoothingKernel::new(choice, 0.5);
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
        let k = SmoothingKernel::new(KernelChoice::Mueller, 0.2);
        let spiky = |r: f64| 15.0 / (PI * 0.2f64.powi(6)) * (0.2 - r).powi(3);
        for r in [0.01, 0.05, 0.1, 0.15, 0.19] {
            let fd = (spiky(r + 1e-7) - spiky(r - 1e-7)) / 2e-7;
            assert!((fd - k.dw_dr(r)).abs() < 1e-4 * fd.abs(), "r={r}");
        }
    }
}
