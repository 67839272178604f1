use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use super::OutputError;
use crate::sph::{End, Frame, Instability, SolverStats, WorstParticle};

/// How a run ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Outcome {
    /// Every step passed the instability watch at once.
    Stable,
    /// The run finished after `retries` retries of a failed step with a
    /// halved (adaptive) time step.
    Recovered { retries: u32 },
    /// A step failed the watch (see [`Instability`]).
    Unstable {
        step: u64,
        time: f64,
        /// The check that tripped (`Cause::check`: nan, compression, escape, energy).
        check: String,
        cause: String,
        #[serde(skip_serializing_if = "Option::is_none")]
        worst_particle: Option<WorstParticle>,
        retries: u32,
        /// What failed the batch whose retries led here, where it differs
        /// (`Instability::halvings_began_with`).
        #[serde(skip_serializing_if = "Option::is_none")]
        halvings_began_with: Option<String>,
    },
    /// Stopped by SIGINT or SIGTERM at `step` (`time` s); the outputs hold
    /// the state it reached, which passed the watch.
    Interrupted { step: u64, time: f64 },
    /// An output could not be written (`cause`); the run stopped there.
    Error { cause: String },
}

impl Outcome {
    /// The outcome of a driven run that ended with `end` at `steps` and
    /// `time` s, after `retries` retries of a failed step.
    pub fn ended(end: &End, retries: u32, steps: u64, time: f64) -> Self {
        match end {
            End::Finished => Self::new(None, retries),
            End::Unstable(instability) => Self::new(Some(instability), retries),
            End::Interrupted => Outcome::Interrupted { step: steps, time },
        }
    }

    /// The outcome in one word, as `summary.json` names it.
    pub fn word(&self) -> &'static str {
        match self {
            Outcome::Stable => "stable",
            Outcome::Recovered { .. } => "recovered",
            Outcome::Unstable { .. } => "unstable",
            Outcome::Interrupted { .. } => "interrupted",
            Outcome::Error { .. } => "error",
        }
    }

    /// The outcome of a run that ended with `failure`, or finished after `retries` retries.
    pub fn new(failure: Option<&Instability>, retries: u32) -> Self {
        match failure {
            Some(i) => Outcome::Unstable {
                step: i.step,
                time: i.time,
                check: i.cause.check().to_string(),
                cause: i.cause.to_string(),
                worst_particle: i.worst.clone(),
                retries: i.retries,
                halvings_began_with: i.halvings_began_with.as_ref().map(|c| c.to_string()),
            },
            None if retries > 0 => Outcome::Recovered { retries },
            None => Outcome::Stable,
        }
    }
}

/// The figures of the state a failed step left, under `"failure"` in
/// `summary.json` (the top level describes the last state that passed).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FailedState {
    pub steps: u64,
    pub simulated_seconds: f64,
    /// Over the finite fluid values only.
    pub max_density_error: f64,
    pub max_compression: f64,
    pub escaped_particles: usize,
    pub non_finite_particles: u64,
}

/// `summary.json`: what a run did and how fast. With an unstable outcome
/// the steps, time, compression and escapes are those of the last state
/// that passed the watch, and the failed state's are under `failure`.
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
    /// max |rho/rho0 - 1| over the fluid at the end (not known for the last
    /// passed state of a failed run: left out there).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_density_error: Option<f64>,
    /// max(rho/rho0 - 1) over the fluid at the end: the compression, without
    /// the free surface's density deficit of summation SPH.
    pub max_compression: f64,
    /// max(1 - rho/rho0) over the fluid at the end: the rarefaction (a free
    /// surface's truncated kernel, or tension), not known for the last
    /// passed state of a failed run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_rarefaction: Option<f64>,
    /// The mean of |rho/rho0 - 1| over the fluid at the end (likewise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_density_error: Option<f64>,
    /// Fluid particles outside the domain at the last step's check.
    pub escaped_particles: usize,
    /// Particles whose neighbours did not all fit the neighbour map (last step).
    pub neighbour_overflow: u32,
    pub last_dt: f64,
    /// Device milliseconds per step, per kernel.
    pub kernel_ms_per_step: BTreeMap<String, f64>,
    /// DFSPH's solver iterations per step (DFSPH scenes only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pressure_solver: Option<SolverStats>,
    #[serde(flatten)]
    pub outcome: Outcome,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<FailedState>,
    /// A distributed run's ranks (`mpirun -n K sph run`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ranks: Option<Vec<RankReport>>,
}

/// One rank of a distributed run at its end.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RankReport {
    pub rank: usize,
    pub device: String,
    /// Its own fluid particles, and the ghosts of its neighbours' it holds.
    pub particles: usize,
    pub ghosts: usize,
    /// The fluid particles its buffers hold, and their device bytes.
    pub capacity: usize,
    pub device_bytes: u64,
    /// Wall milliseconds per step spent exchanging particles (host copies and MPI).
    pub exchange_ms_per_step: f64,
}

impl Summary {
    pub fn write(&self, path: &Path) -> Result<(), OutputError> {
        let text = serde_json::to_string_pretty(self).map_err(|e| OutputError::at(path)(std::io::Error::other(e)))?;
        super::write_file(path, |out| writeln!(out, "{text}"))
    }
}

/// The fluid's density against rest at the end of a run, for `summary.json`.
pub struct DensityFigures {
    pub max_density_error: f64,
    pub max_compression: f64,
    pub max_rarefaction: f64,
    pub mean_density_error: f64,
}

impl DensityFigures {
    pub fn of(frame: &Frame, rho0: f64) -> Self {
        // non-finite values (an unstable end) are left out: no NaN reaches summary.json
        let finite = || frame.density.iter().filter(|rho| rho.is_finite());
        Self {
            max_density_error: finite().map(|rho| (rho / rho0 - 1.0).abs()).fold(0.0, f64::max),
            max_compression: finite().map(|rho| rho / rho0 - 1.0).fold(0.0, f64::max),
            max_rarefaction: finite().map(|rho| 1.0 - rho / rho0).fold(0.0, f64::max),
            mean_density_error: finite().map(|rho| (rho / rho0 - 1.0).abs()).sum::<f64>()
                / finite().count().max(1) as f64,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::{Cause, Quantity};

    fn json(outcome: &Outcome) -> String {
        serde_json::to_string(outcome).unwrap()
    }

    #[test]
    fn the_outcome_is_stable_recovered_with_its_retries_or_unstable_with_its_report() {
        assert_eq!(json(&Outcome::new(None, 0)), r#"{"outcome":"stable"}"#);
        assert_eq!(json(&Outcome::new(None, 3)), r#"{"outcome":"recovered","retries":3}"#);
        let mut failure = Instability {
            step: 12,
            time: 0.25,
            cause: Cause::NonFinite { particles: 4 },
            worst: Some(WorstParticle { id: 7, position: None, quantity: Quantity::Velocity, value: None }),
            retries: 6,
            halvings_began_with: None,
        };
        assert_eq!(
            json(&Outcome::new(Some(&failure), 6)),
            r#"{"outcome":"unstable","step":12,"time":0.25,"check":"nan","cause":"4 fluid particles hold NaN or infinite values","worst_particle":{"id":7,"quantity":"velocity"},"retries":6}"#
        );
        // no null where there is no worst particle
        failure.worst = None;
        assert!(!json(&Outcome::new(Some(&failure), 6)).contains("null"));
        // the cause that began the halvings, where it differs
        failure.halvings_began_with = Some(Cause::Escaped { particles: 2 });
        let text = json(&Outcome::new(Some(&failure), 6));
        assert!(
            text.ends_with(
                r#","retries":6,"halvings_began_with":"2 fluid particles left the domain (through a wall)"}"#
            ),
            "{text}"
        );
        assert!(
            failure.to_string().ends_with("(after 6 retries with a halved time step, which began with: 2 fluid particles left the domain (through a wall))"),
            "{failure}"
        );
    }
}
