//! Frame capture: the window's picture drawn again, by the same renderer,
//! into an offscreen texture of the window's size, and saved as PNG
//! (reading the window's front buffer returns zeros on Mesa).

use std::path::PathBuf;

use engine::render::{OffscreenTarget, RenderError};
use glium::backend::Facade;

/// Where and how often frames are saved.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CaptureSettings {
    pub dir: PathBuf,
    /// Save every `every`-th frame (>= 1), starting with the first.
    pub every: u64,
}

/// The capture target, re-made when the window's size changes.
pub struct Capture {
    settings: CaptureSettings,
    target: Option<OffscreenTarget>,
}

impl Capture {
    pub fn new(settings: CaptureSettings) -> Self {
        Self { settings, target: None }
    }

    /// The folder the PNGs go to.
    pub fn dir(&self) -> &std::path::Path {
        &self.settings.dir
    }

    /// Whether frame number `frame` (0-based) is saved.
    pub fn wants(&self, frame: u64) -> bool {
        frame.is_multiple_of(self.settings.every.max(1))
    }

    /// A target of `size`, reused while the size stays the same.
    pub fn target(&mut self, facade: &impl Facade, size: (u32, u32)) -> Result<&OffscreenTarget, RenderError> {
        if self.target.as_ref().is_none_or(|target| target.size() != size) {
            self.target = Some(OffscreenTarget::new(facade, size.0, size.1)?);
        }
        self.target.as_ref().ok_or_else(|| RenderError::InvalidInput("no capture target".into()))
    }

    /// Saves what was drawn into the target as `DIR/frame_NNNNN.png`.
    pub fn save(&self, frame: u64) -> Result<PathBuf, RenderError> {
        let path = self.settings.dir.join(format!("frame_{frame:05}.png"));
        match &self.target {
            Some(target) => target.save_png(&path).map(|()| path),
            None => Err(RenderError::InvalidInput("nothing drawn to capture".into())),
        }
    }
}
