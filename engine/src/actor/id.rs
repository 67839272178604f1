//! The actor itself: an id and where it came from.

use std::path::{Path, PathBuf};

slotmap::new_key_type! {
    /// Names an actor in a [`World`](super::World); stale after the actor is removed.
    pub struct ActorId;
}

/// An actor's own data; its components live in the [`World`](super::World).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Actor {
    name: String,
    source: PathBuf,
}

impl Actor {
    pub(crate) fn new(name: String, source: PathBuf) -> Self {
        Self { name, source }
    }

    /// The name written in the actor file.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The file the actor was loaded from.
    pub fn source(&self) -> &Path {
        &self.source
    }
}
