//! The health of a state: the maxima, counts and energy sums over the fluid
//! that reduce_health finds (kernels/health.cl), for the time step and the
//! instability watch.

/// The bit of a particle id that marks a ghost: a copy of a particle that
/// another rank of a distributed run owns, there as a neighbour only.
/// reduce_health skips ghosts (kernels/health.cl), so a rank's health is
/// that of its own particles.
pub const GHOST_ID: u32 = 1 << 31;

/// The largest values, counts and energy sums over the fluid.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Health {
    pub max_speed: f64,
    pub max_acceleration: f64,
    /// max(rho/rho0 - 1): compression, without the free surface's deficit.
    pub max_compression: f64,
    /// Fluid particles holding a NaN or an infinity (position, velocity,
    /// acceleration, density or pressure).
    pub non_finite: u64,
    /// Fluid particles more than half a spacing outside the domain.
    pub escaped: u64,
    /// sum m |v|^2 / 2 over the finite fluid particles, in J (J/m in 2D).
    pub kinetic_energy: f64,
    /// sum -m g.(x - grid min) over the finite fluid particles, in J (J/m in 2D).
    pub potential_energy: f64,
}

impl Health {
    /// The fluid's mechanical energy: kinetic plus potential.
    pub fn mechanical_energy(&self) -> f64 {
        self.kinetic_energy + self.potential_energy
    }
}
