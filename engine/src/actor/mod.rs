//! Actors: an id plus components, assembled from RON files (after *Game
//! Coding Complete*, chapter 6).
//!
//! The game implements [`ComponentDefinition`] for a closed serde enum of its
//! component definitions; an [`ActorFactory`] over that enum reads an actor
//! file, builds every component (init, where data is validated), lets each
//! see its siblings (post-init), and only then inserts the actor into the
//! [`World`], so a bad file inserts nothing and reports an [`ActorError`]
//! with the file, line and column.

mod component;
mod error;
mod events;
mod factory;
mod id;
mod siblings;
#[cfg(test)]
mod test_support;
mod world;

pub use component::{Component, ComponentDefinition, ComponentError, KeyBinding};
pub use error::{ActorError, ActorErrorKind};
pub use events::ActorCreated;
pub use factory::ActorFactory;
pub use id::{Actor, ActorId};
pub use siblings::Siblings;
pub use world::World;
