//! The game's events, in the book's manner: plain types the logic and the
//! views exchange through the engine's event manager.

use std::path::PathBuf;

use engine::actor::ActorId;

/// An actor's model loaded a scene (when the actor was made, or a restart or
/// a switch since), with that many fluid particles.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneLoaded {
    pub actor: ActorId,
    pub name: String,
    pub path: PathBuf,
    pub fluid: usize,
}

/// An actor's fluid advanced by a batch of steps (`taken`), to `time`
/// simulated seconds and `steps` in all, in `milliseconds` of wall time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluidStepped {
    pub actor: ActorId,
    pub time: f64,
    pub steps: u64,
    pub taken: u64,
    pub milliseconds: f64,
}

/// An actor's fluid failed the instability watch: `report` is the
/// `unstable at step N (t = ...): cause; worst: ...` line. The model keeps
/// the failed state and steps no more until a scene is loaded again.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationUnstable {
    pub actor: ActorId,
    pub report: String,
}
