//! Frame capture: the frame the OpenGL system drew (overlay included, as
//! the window shows it) saved as PNG every so many frames.

use std::path::{Path, PathBuf};

use engine::render::{OpenGLSystem, RenderError};

/// Where and how often frames are saved.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Capture {
    pub dir: PathBuf,
    /// Save every `every`-th frame (>= 1), starting with the first.
    pub every: u64,
}

impl Capture {
    /// The folder the PNGs go to.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Whether frame number `frame` (0-based) is saved.
    pub fn wants(&self, frame: u64) -> bool {
        frame.is_multiple_of(self.every.max(1))
    }

    /// Saves the last frame drawn as `DIR/frame_NNNNN.png`.
    pub fn save(&self, gl: &OpenGLSystem, frame: u64) -> Result<PathBuf, RenderError> {
        let path = self.dir.join(format!("frame_{frame:05}.png"));
        gl.save_frame(&path).map(|()| path)
    }
}
