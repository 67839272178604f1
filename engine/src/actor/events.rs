//! The actors' own events: an actor went live (whoever loaded it queues
//! it: the app, for each actor file it loads).

use std::path::PathBuf;

use super::ActorId;

/// An actor was built from `file` and is live.
#[derive(Debug, Clone, PartialEq)]
pub struct ActorCreated {
    pub actor: ActorId,
    pub name: String,
    pub file: PathBuf,
}
