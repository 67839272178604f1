//! The actors' own events: an actor went live or was removed (whoever
//! loaded or removed it queues them: the app at start, live editing on a
//! changed actor file).

use std::path::PathBuf;

use super::ActorId;

/// An actor was built from `file` and is live.
#[derive(Debug, Clone, PartialEq)]
pub struct ActorCreated {
    pub actor: ActorId,
    pub name: String,
    pub file: PathBuf,
}

/// An actor and its components were removed.
#[derive(Debug, Clone, PartialEq)]
pub struct ActorDestroyed {
    pub actor: ActorId,
    pub name: String,
}
