//! The stages of one step, and the per-stage device time of the last steps.

use std::fmt;

/// One kernel (or kernel group) of the pipeline, in the thesis's order (a
/// [`Simulation`](super::Simulation) batch starts with its Snapshot, a step
/// with Integrate, and a step ends with the neighbours, forces and Health
/// of the moved state).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Stage {
    HashParticles,
    Sort,
    SortPostPass,
    FindIndex,
    IndexPostPass,
    NeighbourMap,
    DensityRate,
    DensityPressure,
    Acceleration,
    /// The fused density rate and acceleration (`compute_interaction`).
    Interaction,
    Health,
    /// The device copy of the state before `integrate` (adaptive time step only).
    Snapshot,
    Integrate,
    /// Particle shifting: `compute_shift` with the forces, `apply_shift` after `integrate`.
    Shift,
    /// DFSPH's factor alpha with the summed density (`compute_dfsph_factor`).
    DfsphFactor,
    /// DFSPH's divergence solve, every iteration (kernels/dfsph.cl).
    DivergenceSolve,
    /// DFSPH's prediction v* and density solve, every iteration.
    DensitySolve,
    /// Moving obstacles: the boundary set placed, sorted and tabled again (kernels/motion.cl).
    Bodies,
}

impl Stage {
    pub const ALL: [Stage; 18] = [
        Stage::HashParticles,
        Stage::Sort,
        Stage::SortPostPass,
        Stage::FindIndex,
        Stage::IndexPostPass,
        Stage::NeighbourMap,
        Stage::DensityRate,
        Stage::DensityPressure,
        Stage::Acceleration,
        Stage::Interaction,
        Stage::Health,
        Stage::Snapshot,
        Stage::Integrate,
        Stage::Shift,
        Stage::DfsphFactor,
        Stage::DivergenceSolve,
        Stage::DensitySolve,
        Stage::Bodies,
    ];

    /// The kernel's name in kernels/*.cl (the sort is several kernels).
    pub fn name(self) -> &'static str {
        match self {
            Stage::HashParticles => "hash_particles",
            Stage::Sort => "sort",
            Stage::SortPostPass => "sort_post_pass",
            Stage::FindIndex => "find_index",
            Stage::IndexPostPass => "index_post_pass",
            Stage::NeighbourMap => "neighbour_map",
            Stage::DensityRate => "compute_density_rate",
            Stage::DensityPressure => "compute_density_pressure",
            Stage::Acceleration => "compute_acceleration",
            Stage::Interaction => "compute_interaction",
            Stage::Health => "reduce_health",
            Stage::Snapshot => "snapshot",
            Stage::Integrate => "integrate",
            Stage::Shift => "shift",
            Stage::DfsphFactor => "compute_dfsph_factor",
            Stage::DivergenceSolve => "divergence_solve",
            Stage::DensitySolve => "density_solve",
            Stage::Bodies => "move_bodies",
        }
    }
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Accumulated device milliseconds per stage over a number of steps.
#[derive(Clone, Debug, Default)]
pub struct StageTimings {
    milliseconds: [f64; Stage::ALL.len()],
    steps: u64,
}

impl StageTimings {
    pub fn add(&mut self, stage: Stage, milliseconds: f64) {
        self.milliseconds[stage as usize] += milliseconds;
    }

    /// Counts a step enqueued (the times of its commands add up as they are read).
    pub fn finish_step(&mut self) {
        self.steps += 1;
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Mean milliseconds per step of a stage.
    pub fn per_step(&self, stage: Stage) -> f64 {
        if self.steps == 0 { 0.0 } else { self.milliseconds[stage as usize] / self.steps as f64 }
    }

    /// Mean milliseconds per step of all stages together.
    pub fn total_per_step(&self) -> f64 {
        Stage::ALL.iter().map(|&s| self.per_step(s)).sum()
    }
}
