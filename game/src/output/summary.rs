use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use super::OutputError;

/// How a run ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Outcome {
    Stable,
    Unstable { step: u64, time: f64, cause: String },
}

/// `summary.json`: what a run did and how fast.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub scene: String,
    pub device: String,
    /// Fluid particles.
    pub particles: usize,
    pub boundary_particles: usize,
    pub steps: u64,
    pub simulated_seconds: f64,
    pub wall_seconds: f64,
    /// Fluid particle-steps per wall second.
    pub particle_steps_per_second: f64,
    /// max |rho/rho0 - 1| over the fluid at the end.
    pub max_density_error: f64,
    /// max(rho/rho0 - 1) over the fluid at the end: the compression, without
    /// the free surface's density deficit of summation SPH.
    pub max_compression: f64,
    /// Fluid particles outside the domain at the last step's check.
    pub escaped_particles: usize,
    /// Particles whose neighbours did not all fit the neighbour map (last step).
    pub neighbour_overflow: u32,
    pub last_dt: f64,
    /// Device milliseconds per step, per kernel.
    pub kernel_ms_per_step: BTreeMap<String, f64>,
    #[serde(flatten)]
    pub outcome: Outcome,
}

impl Summary {
    pub fn write(&self, path: &Path) -> Result<(), OutputError> {
        let text = serde_json::to_string_pretty(self).map_err(|e| OutputError::at(path)(std::io::Error::other(e)))?;
        std::fs::write(path, text + "\n").map_err(OutputError::at(path))
    }
}
