//! The host side of the SPH step: the model, the grid, the device buffers,
//! the kernel pipeline, the time-step control, the instability watch and
//! the CPU reference.

mod bodies;
mod buffers;
pub mod checkpoint;
mod dfsph;
pub mod distributed;
mod drive;
mod fluid_view;
mod front;
mod health;
pub mod interrupt;
mod kernel;
mod kernel_args;
mod model;
mod pipeline;
pub mod reference;
mod simulation;
mod snapshot;
mod stage;
mod step_record;
mod timestep;
mod tuning;
mod watch;

pub use crate::scene::Grid;
pub use buffers::{BufferPlan, Buffers, Counts, ParticleState};
pub use checkpoint::{Checkpoint, CheckpointError};
pub use dfsph::SolverStats;
pub use drive::{Driven, End, Sampler, Stop, drive};
pub use fluid_view::FluidView;
pub use front::surge_front;
pub use health::{GHOST_ID, Health};
pub use kernel::SmoothingKernel;
pub use model::{Model, SearchSizes};
pub use pipeline::{
    BoundarySet, Carried, DeviceParticles, Moved, Pipeline, SOURCES, ViewField, mass_of, packed_position,
};
pub use simulation::{DEVICE_MEMORY_SHARE, Frame, MemoryEstimate, Passed, Simulation, SimulationError};
pub use snapshot::{Placement, Snapshot, SnapshotParts};
pub use stage::{Stage, StageTimings};
pub use step_record::{STEP_RECORD_SOURCE, StepRecord, StepStatus};
pub use timestep::{Backoff, MAX_HALVINGS, RECOVERY_STEPS, adaptive_dt};
pub use tuning::Tuning;
pub use watch::{Cause, ENERGY_TOLERANCE, Instability, Quantity, Watch, WorstParticle, elastic_energy};
#[cfg(test)]
mod dfsph_tests;
#[cfg(test)]
mod pipeline_tests;
#[cfg(test)]
mod step_tests;
#[cfg(test)]
mod wall_tests;
