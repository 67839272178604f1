//! Why an actor file did not produce an actor.

use std::fmt;
use std::path::{Path, PathBuf};

use crate::data::{self, DataError, Location};
use crate::input::Key;

/// An actor file failed to load: where, and what kind of failure. Displays
/// as `FILE:LINE:COL: message`, like [`DataError`] (which it converts into).
#[derive(Debug, Clone, PartialEq)]
pub struct ActorError {
    /// Boxed to keep `Result<_, ActorError>` small.
    file: Box<Path>,
    location: Option<Location>,
    kind: Box<ActorErrorKind>,
}

/// What went wrong in an actor file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ActorErrorKind {
    /// The file could not be read.
    #[error("{0}")]
    Read(String),
    /// RON rejected the file (syntax, unknown component or field, wrong
    /// type, missing field); RON's own message.
    #[error("{0}")]
    Parse(String),
    /// A component's data failed validation when it was built or post-initialised.
    #[error("actor `{actor}`: component {component}: {field}: {message}")]
    InvalidComponent { actor: String, component: &'static str, field: &'static str, message: String },
    /// Two components of the same type in one actor.
    #[error("actor `{actor}`: component {component} appears more than once; an actor has at most one of each")]
    DuplicateComponent { actor: String, component: &'static str },
    /// A key bound by two components (of this actor or of one already live).
    #[error("actor `{actor}`: component {component}: {field}: {key:?} is already bound by {other}")]
    KeyBoundTwice { actor: String, component: &'static str, field: String, key: Key, other: String },
    /// `name: ""`.
    #[error("actor name is empty")]
    EmptyName,
    /// `components: []`.
    #[error("actor `{actor}` has no components")]
    NoComponents { actor: String },
}

impl ActorError {
    pub(crate) fn new(file: impl Into<PathBuf>, location: Option<Location>, kind: ActorErrorKind) -> Self {
        Self { file: file.into().into_boxed_path(), location, kind: Box::new(kind) }
    }

    /// The actor file.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// Where in the file; `None` only when the file could not be read.
    pub fn location(&self) -> Option<Location> {
        self.location
    }

    pub fn kind(&self) -> &ActorErrorKind {
        &self.kind
    }
}

impl fmt::Display for ActorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        data::write_located(f, &self.file, self.location, &self.kind)
    }
}

impl std::error::Error for ActorError {}

impl From<ActorError> for DataError {
    fn from(error: ActorError) -> Self {
        DataError::new(error.file.into_path_buf(), error.location, error.kind.to_string())
    }
}
