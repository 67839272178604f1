//! The state a failed batch of steps goes back to (the adaptive time
//! step's retries). It takes 36 to 44 bytes per fluid particle, a third of
//! what the step itself needs, for a state that is read back only when a
//! batch fails, so it is kept where the device has room for it
//! ([`Placement`]): on the device, where saving it is a copy of a few
//! microseconds, or else in host memory, where saving it is a read of the
//! state at the start of each batch, and the largest runs fit. The batch
//! is made long enough that its check, the save included, costs at most a
//! twentieth of its steps (`Simulation`'s batching).

use ocl::prm::Float4;
use ocl::{Buffer, OclPrm, Queue};

use engine::compute::ComputeError;

use super::buffers::{Buffers, buffer};
use super::pipeline::Launcher;
use super::{Model, Stage, StepRecord};
use crate::scene::DensityMethod;

/// Where a snapshot is kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Placement {
    /// In device buffers: saved and restored by device copies.
    Device,
    /// In host memory: saved by a read, restored by a write.
    Host,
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

    /// Bytes of a snapshot with these parts of `fluid` particles, wherever
    /// it is kept (DFSPH's stiffness is two per particle: the density and
    /// the divergence solve's).
    pub fn bytes(&self, fluid: usize) -> u64 {
        let per_particle = 16
            + 16
            + 4
            + 4 * (self.carried_density as u64 + self.density_rate as u64 + 2 * self.carried_stiffness as u64);
        fluid as u64 * per_particle + size_of::<StepRecord>() as u64
    }
}

/// What `integrate` changes and the next sort permutes, of the active
/// fluid particles, with the step record.
pub struct Snapshot {
    position: Slot<Float4>,
    velocity: Slot<Float4>,
    particle_id: Slot<u32>,
    /// The density the continuity equation carries (a summation finds it again).
    density: Option<Slot<f32>>,
    /// The fused interaction's last density rate, which its next
    /// prediction extrapolates with.
    density_rate: Option<Slot<f32>>,
    /// DFSPH's stiffness carried per particle id (its warm start): a
    /// retried step starts from the last kept step's, not from the failed
    /// attempt's.
    carried_stiffness: Option<Slot<f32>>,
    record: Slot<StepRecord>,
    /// The active particles when it was saved.
    saved: usize,
}

impl Snapshot {
    /// A snapshot of `buffers`' state with `parts`, kept at `placement`.
    pub(super) fn new(
        queue: &Queue,
        buffers: &Buffers,
        parts: SnapshotParts,
        placement: Placement,
    ) -> Result<Self, ComputeError> {
        let n = buffers.plan.counts.fluid;
        let stiffness = buffers.carried_stiffness.len();
        Ok(Self {
            position: Slot::new(queue, placement, n)?,
            velocity: Slot::new(queue, placement, n)?,
            particle_id: Slot::new(queue, placement, n)?,
            density: parts.carried_density.then(|| Slot::new(queue, placement, n)).transpose()?,
            density_rate: parts.density_rate.then(|| Slot::new(queue, placement, n)).transpose()?,
            carried_stiffness: parts.carried_stiffness.then(|| Slot::new(queue, placement, stiffness)).transpose()?,
            record: Slot::new(queue, placement, 1)?,
            saved: 0,
        })
    }

    pub fn placement(&self) -> Placement {
        match self.record {
            Slot::Device(_) => Placement::Device,
            Slot::Host(_) => Placement::Host,
        }
    }

    /// Saves the state of `buffers` (blocking where it is kept in host memory).
    pub(super) fn save(&mut self, buffers: &Buffers, launcher: &mut Launcher) -> Result<(), ComputeError> {
        let (n, s) = (buffers.active, &buffers.state);
        self.saved = n;
        self.position.save(&s.position, n, launcher, "saving positions")?;
        self.velocity.save(&s.velocity, n, launcher, "saving velocities")?;
        self.particle_id.save(&s.particle_id, n, launcher, "saving particle ids")?;
        if let Some(density) = &mut self.density {
            density.save(&s.density, n, launcher, "saving densities")?;
        }
        if let Some(rate) = &mut self.density_rate {
            rate.save(&buffers.density_rate, n, launcher, "saving the density rate")?;
        }
        if let Some(stiffness) = &mut self.carried_stiffness {
            let len = buffers.carried_stiffness.len();
            stiffness.save(&buffers.carried_stiffness, len, launcher, "saving the carried stiffness")?;
        }
        self.record.save(&buffers.record, 1, launcher, "saving the record")
    }

    /// Puts the saved state back into `buffers`. The active count must be
    /// the one it was saved with.
    pub(super) fn restore(&self, buffers: &Buffers, launcher: &mut Launcher) -> Result<(), ComputeError> {
        let (n, s) = (self.saved, &buffers.state);
        if n != buffers.active {
            return Err(ComputeError::ocl(
                "restoring the snapshot",
                format!("it holds {n} particles where {} are active", buffers.active),
            ));
        }
        self.position.restore(&s.position, n, launcher, "restoring positions")?;
        self.velocity.restore(&s.velocity, n, launcher, "restoring velocities")?;
        self.particle_id.restore(&s.particle_id, n, launcher, "restoring particle ids")?;
        if let Some(density) = &self.density {
            density.restore(&s.density, n, launcher, "restoring densities")?;
        }
        if let Some(rate) = &self.density_rate {
            rate.restore(&buffers.density_rate, n, launcher, "restoring the density rate")?;
        }
        if let Some(stiffness) = &self.carried_stiffness {
            let len = buffers.carried_stiffness.len();
            stiffness.restore(&buffers.carried_stiffness, len, launcher, "restoring the carried stiffness")?;
        }
        self.record.restore(&buffers.record, 1, launcher, "restoring the record")
    }

    /// Bytes it holds (where [`Snapshot::placement`] says).
    pub fn bytes(&self) -> u64 {
        let f = |slot: &Option<Slot<f32>>| slot.as_ref().map_or(0, Slot::bytes);
        self.position.bytes()
            + self.velocity.bytes()
            + self.particle_id.bytes()
            + f(&self.density)
            + f(&self.density_rate)
            + f(&self.carried_stiffness)
            + self.record.bytes()
    }
}

/// One saved buffer: a device twin, or host memory.
enum Slot<T: OclPrm> {
    Device(Buffer<T>),
    Host(Vec<T>),
}

impl<T: OclPrm> Slot<T> {
    fn new(queue: &Queue, placement: Placement, len: usize) -> Result<Self, ComputeError> {
        Ok(match placement {
            Placement::Device => Slot::Device(buffer(queue, len)?),
            Placement::Host => Slot::Host(vec![T::default(); len]),
        })
    }

    /// The first `len` entries of `from`.
    fn save(
        &mut self,
        from: &Buffer<T>,
        len: usize,
        launcher: &mut Launcher,
        doing: &'static str,
    ) -> Result<(), ComputeError> {
        match self {
            _ if len == 0 => Ok(()),
            Slot::Device(to) => launcher.buffer(Stage::Snapshot, from.copy(to, None, Some(len)), doing),
            Slot::Host(to) => launcher.read(Stage::Snapshot, from, &mut to[..len], doing),
        }
    }

    /// Back into the first `len` entries of `to`.
    fn restore(
        &self,
        to: &Buffer<T>,
        len: usize,
        launcher: &mut Launcher,
        doing: &'static str,
    ) -> Result<(), ComputeError> {
        match self {
            _ if len == 0 => Ok(()),
            Slot::Device(from) => launcher.buffer(Stage::Snapshot, from.copy(to, None, Some(len)), doing),
            Slot::Host(from) => launcher.write(Stage::Snapshot, to, &from[..len], doing),
        }
    }

    fn bytes(&self) -> u64 {
        let len = match self {
            Slot::Device(b) => b.len(),
            Slot::Host(v) => v.len(),
        };
        (len * size_of::<T>()) as u64
    }
}
