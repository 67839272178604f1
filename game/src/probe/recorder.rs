//! Sampling a probe set while a simulation runs.

use super::{ProbeSeries, ProbeSet};
use crate::scene::Scene;
use crate::sph::{Driven, Frame, Sampler};

/// Samples a set of probes into a series every `every` simulated seconds.
pub struct ProbeRecorder {
    pub set: ProbeSet,
    pub series: ProbeSeries,
    pub every: f64,
}

impl ProbeRecorder {
    /// The scene's own probes, every `probes.every` seconds.
    pub fn new(scene: &Scene) -> Self {
        Self::with_set(ProbeSet::new(scene), scene.probes.every)
    }

    pub fn with_set(set: ProbeSet, every: f64) -> Self {
        Self { series: set.series(), set, every }
    }
}

impl<E, D: Driven + ?Sized> Sampler<E, D> for ProbeRecorder {
    fn interval(&self) -> f64 {
        self.every
    }

    fn sample(&mut self, sim: &D, frame: &Frame) -> Result<(), E> {
        self.series.push(sim.time(), self.set.sample(frame));
        Ok(())
    }
}
