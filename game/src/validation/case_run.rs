//! One run of a validation case: a scene, its probes, and what it cost.

use std::time::Instant;

use indicatif::ProgressBar;
use thiserror::Error;

use engine::compute::OpenCLSystem;

use crate::output::{Outcome, OutputError};
use crate::probe::{ProbeRecorder, ProbeSeries, ProbeSet};
use crate::scene::{Probe, Scene, SceneIssue};
use crate::sph::{Frame, Sampler, Simulation, SimulationError, Stop, drive};

#[derive(Debug, Error)]
pub enum ValidationError {
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error("scene {scene}: {}: {}", .issue.path.join("."), .issue.message)]
    Scene { scene: String, issue: SceneIssue },
    #[error("scene {scene} cannot be used for {case}: {reason}")]
    Unsuitable { scene: String, case: &'static str, reason: String },
}

impl ValidationError {
    pub(crate) fn unsuitable(scene: &Scene, case: &'static str, reason: impl Into<String>) -> Self {
        ValidationError::Unsuitable { scene: scene.name.clone(), case, reason: reason.into() }
    }
}

/// What one run of a case did and cost.
#[derive(Clone, Debug)]
pub struct CaseRun {
    pub scene: String,
    pub spacing: f64,
    pub particles: usize,
    pub boundary_particles: usize,
    pub steps: u64,
    pub simulated_seconds: f64,
    pub wall_seconds: f64,
    pub outcome: Outcome,
    pub series: ProbeSeries,
    /// max(rho / rho0 - 1) over the fluid at the samples: the compression
    /// (summation density's free-surface deficit left out).
    pub max_compression: f64,
    /// The largest rise of the mechanical energy over its start at the
    /// samples, in units of the gain the watch allows (over 1: the energy
    /// check trips).
    pub max_energy_gain: f64,
}

impl CaseRun {
    pub fn wall_per_simulated_second(&self) -> f64 {
        self.wall_seconds / self.simulated_seconds.max(1e-12)
    }

    pub fn particle_steps_per_second(&self) -> f64 {
        self.particles as f64 * self.steps as f64 / self.wall_seconds.max(1e-12)
    }
}

/// Runs `scene` until `until` simulated seconds, sampling `probes` every
/// `every` seconds; returns the run and the simulation in its final state.
/// An unstable run is not an error: its outcome says where it failed, and
/// its series ends before the failure.
pub fn run_with_probes(
    cl: &OpenCLSystem,
    scene: &Scene,
    probes: Vec<Probe>,
    every: f64,
    until: f64,
    progress: &ProgressBar,
) -> Result<(CaseRun, Simulation), ValidationError> {
    run(Simulation::new(cl, scene)?, scene, probes, every, until, progress)
}

/// [`run_with_probes`] without probes and with the watch's energy check
/// off (NaN, compression and escape still stop the run): whether a run the
/// energy check stopped was really failing.
pub fn run_without_energy_check(
    cl: &OpenCLSystem,
    scene: &Scene,
    every: f64,
    until: f64,
    progress: &ProgressBar,
) -> Result<CaseRun, ValidationError> {
    let mut sim = Simulation::new(cl, scene)?;
    sim.ignore_energy_growth()?;
    Ok(run(sim, scene, Vec::new(), every, until, progress)?.0)
}

fn run(
    mut sim: Simulation,
    scene: &Scene,
    probes: Vec<Probe>,
    every: f64,
    until: f64,
    progress: &ProgressBar,
) -> Result<(CaseRun, Simulation), ValidationError> {
    let mut recorder = ProbeRecorder::with_set(ProbeSet::with_probes(scene, probes), every);
    let mut extremes = Extremes { every, rest_density: scene.physics.rest_density, compression: 0.0, energy_gain: 0.0 };
    progress.set_length(Stop::Time(until).progress_units().0);
    progress.set_position(0);
    let started = Instant::now();
    let end = drive::<ValidationError, _>(&mut sim, Stop::Time(until), &mut [&mut recorder, &mut extremes], progress)?;
    let outcome = Outcome::ended(&end, sim.retries(), sim.steps(), sim.time());
    let run = CaseRun {
        scene: scene.name.clone(),
        spacing: scene.spacing,
        particles: sim.fluid_count(),
        boundary_particles: sim.particle_count() - sim.fluid_count(),
        steps: sim.steps(),
        simulated_seconds: sim.time(),
        wall_seconds: started.elapsed().as_secs_f64(),
        outcome,
        series: recorder.series,
        max_compression: extremes.compression,
        max_energy_gain: extremes.energy_gain,
    };
    Ok((run, sim))
}

/// The largest compression and energy gain seen at the samples.
struct Extremes {
    every: f64,
    rest_density: f64,
    compression: f64,
    energy_gain: f64,
}

impl Sampler<ValidationError> for Extremes {
    fn interval(&self) -> f64 {
        self.every
    }

    fn sample(&mut self, sim: &Simulation, frame: &Frame) -> Result<(), ValidationError> {
        let finite = frame.density.iter().filter(|rho| rho.is_finite());
        self.compression = finite.map(|rho| rho / self.rest_density - 1.0).fold(self.compression, f64::max);
        let gain = sim.energy_gain();
        if gain.is_finite() {
            self.energy_gain = self.energy_gain.max(gain);
        }
        Ok(())
    }
}
