//! Studies over many runs: where each model goes unstable
//! ([`stability`]) and what accuracy each costs ([`speed_accuracy`]).

pub mod speed_accuracy;
pub mod stability;
mod variant;

pub use crate::validation::ModelKind;
pub use variant::Variant;
