//! The state a failed batch of steps goes back to (the adaptive time
//! step's retries), held in host memory: a copy on the device would cost
//! 40 to 48 bytes per fluid particle, a third of all the device holds,
//! for a state that is read back only when a batch fails. Saving it is a
//! read of the state at the start of a batch; the batch is made long
//! enough that its check, this read included, costs at most a twentieth of
//! its steps (`Simulation`'s batching).

use ocl::prm::Float4;

use engine::compute::ComputeError;

use super::buffers::Buffers;
use super::pipeline::Launcher;
use super::{Model, Stage, StepRecord};
use crate::scene::DensityMethod;

/// What `integrate` changes and the next sort permutes, of the active
/// fluid particles, with the step record.
#[derive(Clone, Debug, Default)]
pub struct Snapshot {
    position: Vec<Float4>,
    velocity: Vec<Float4>,
    particle_id: Vec<u32>,
    /// The density the continuity equation carries (empty with a
    /// summation, which finds it again).
    density: Vec<f32>,
    /// The fused interaction's last density rate, which its next
    /// prediction extrapolates with (empty otherwise).
    density_rate: Vec<f32>,
    /// DFSPH's stiffness carried per particle id (its warm start): a
    /// retried step starts from the last kept step's, not from the failed
    /// attempt's (empty without DFSPH).
    carried_stiffness: Vec<f32>,
    record: StepRecord,
}

/// Which of the state's buffers a snapshot holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SnapshotParts {
    pub carried_density: bool,
    pub density_rate: bool,
    pub carried_stiffness: bool,
}

impl SnapshotParts {
    pub fn of(model: &Model) -> Self {
        Self {
            carried_density: matches!(model.density, DensityMethod::Continuity { .. }),
            density_rate: model.fused(),
            carried_stiffness: model.dfsph(),
        }
    }

    /// Host bytes of a snapshot with these parts of `fluid` particles
    /// (DFSPH's stiffness is two per particle: the density and the
    /// divergence solve's).
    pub fn host_bytes(&self, fluid: usize) -> u64 {
        let per_particle = 16
            + 16
            + 4
            + 4 * (self.carried_density as u64 + self.density_rate as u64 + 2 * self.carried_stiffness as u64);
        fluid as u64 * per_particle + size_of::<StepRecord>() as u64
    }
}

impl Snapshot {
    /// Reads the state of `buffers` into host memory (blocking), reusing
    /// what the last save allocated.
    pub(super) fn save(
        &mut self,
        buffers: &Buffers,
        parts: SnapshotParts,
        launcher: &mut Launcher,
    ) -> Result<(), ComputeError> {
        let (n, s) = (buffers.active, &buffers.state);
        launcher.read(Stage::Snapshot, &s.position, sized(&mut self.position, n), "saving positions")?;
        launcher.read(Stage::Snapshot, &s.velocity, sized(&mut self.velocity, n), "saving velocities")?;
        launcher.read(Stage::Snapshot, &s.particle_id, sized(&mut self.particle_id, n), "saving particle ids")?;
        let n_if = |on: bool| if on { n } else { 0 };
        let density = sized(&mut self.density, n_if(parts.carried_density));
        launcher.read(Stage::Snapshot, &s.density, density, "saving densities")?;
        let rate = sized(&mut self.density_rate, n_if(parts.density_rate));
        launcher.read(Stage::Snapshot, &buffers.density_rate, rate, "saving the density rate")?;
        let stiffness = buffers.carried_stiffness.len();
        let stiffness = sized(&mut self.carried_stiffness, if parts.carried_stiffness { stiffness } else { 0 });
        launcher.read(Stage::Snapshot, &buffers.carried_stiffness, stiffness, "saving the carried stiffness")?;
        launcher.read(Stage::Snapshot, &buffers.record, std::slice::from_mut(&mut self.record), "saving the record")
    }

    /// Writes the saved state back into `buffers` (blocking). The active
    /// count must be the one it was saved with.
    pub(super) fn restore(&self, buffers: &Buffers, launcher: &mut Launcher) -> Result<(), ComputeError> {
        if self.position.len() != buffers.active {
            return Err(ComputeError::ocl(
                "restoring the snapshot",
                format!("it holds {} particles where {} are active", self.position.len(), buffers.active),
            ));
        }
        let s = &buffers.state;
        launcher.write(Stage::Snapshot, &s.position, &self.position, "restoring positions")?;
        launcher.write(Stage::Snapshot, &s.velocity, &self.velocity, "restoring velocities")?;
        launcher.write(Stage::Snapshot, &s.particle_id, &self.particle_id, "restoring particle ids")?;
        launcher.write(Stage::Snapshot, &s.density, &self.density, "restoring densities")?;
        launcher.write(Stage::Snapshot, &buffers.density_rate, &self.density_rate, "restoring the density rate")?;
        let stiffness = &buffers.carried_stiffness;
        launcher.write(Stage::Snapshot, stiffness, &self.carried_stiffness, "restoring the carried stiffness")?;
        launcher.write(Stage::Snapshot, &buffers.record, std::slice::from_ref(&self.record), "restoring the record")
    }

    /// Host bytes it holds.
    pub fn host_bytes(&self) -> u64 {
        (16 * (self.position.len() + self.velocity.len())
            + 4 * (self.particle_id.len()
                + self.density.len()
                + self.density_rate.len()
                + self.carried_stiffness.len())
            + size_of::<StepRecord>()) as u64
    }
}

/// `values` holding `len` entries (their old ones, or zeros where it grew).
fn sized<T: Clone + Default>(values: &mut Vec<T>, len: usize) -> &mut [T] {
    values.resize(len, T::default());
    values
}
