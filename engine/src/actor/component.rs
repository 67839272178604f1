//! What a component is, and how one is made from data.

use std::any::Any;

use std::path::Path;

use serde::de::DeserializeOwned;

use super::Siblings;
use crate::event::EventManager;
use crate::input::Key;

/// A piece of an actor's state and behaviour. Components of one actor are
/// reached by type ([`World::get`](super::World::get),
/// [`Siblings::get`]), never by downcasting at call sites.
pub trait Component: Any {
    /// Called once all components of the actor are built, before it goes
    /// live, with a view of the others; fails the actor on error.
    fn post_init(&mut self, _siblings: &Siblings) -> Result<(), ComponentError> {
        Ok(())
    }

    /// Called every tick with the tick length (seconds) and the app's events.
    fn update(&mut self, _dt: f64, _events: &mut EventManager) {}

    /// The keys this component answers to, each with the field that binds
    /// it. The factory refuses an actor that binds a key another component
    /// of any live actor already binds, so every key has one meaning.
    fn key_bindings(&self) -> Vec<KeyBinding> {
        Vec::new()
    }
}

/// A key a component answers to, and the field of its definition that
/// binds it: a path of field names as written (`["bindings", "reset"]`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KeyBinding {
    pub field: &'static [&'static str],
    pub key: Key,
}

/// A component's data is unusable: which field, and why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct ComponentError {
    /// The field as written in the actor file.
    pub field: &'static str,
    pub message: String,
}

impl ComponentError {
    pub fn new(field: &'static str, message: impl Into<String>) -> Self {
        Self { field, message: message.into() }
    }
}

/// The game's closed enum of component definitions, as written in actor
/// files (`Camera(fov_degrees: 60.0)`); the factory is generic over it.
pub trait ComponentDefinition: DeserializeOwned {
    /// What building a component may use besides its data: the app's
    /// systems (its OpenCL device, say), given to the factory once.
    type Context;

    /// The variant's name as written in files (`"Camera"`), for errors and
    /// duplicate detection.
    fn name(&self) -> &'static str;

    /// Validates the data and builds the component (the book's `VInit`).
    /// `origin` is the actor file it was read from: a file the component
    /// names is found relative to it, wherever the app was started.
    fn build(self, context: &Self::Context, origin: &Path) -> Result<Box<dyn Component>, ComponentError>;
}
