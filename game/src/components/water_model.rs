//! WaterModel: which scene the fluid comes from. For now it holds the
//! validated data; loading the scene (particles, domain, physics) is wired
//! in later.

use std::path::{Path, PathBuf};

use engine::actor::{Component, ComponentError};
use serde::Deserialize;

/// `WaterModel(scene: "data/scenes/dam_break.ron")`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaterModelDef {
    /// The scene file; checked for being non-empty only, not loaded here.
    pub scene: PathBuf,
}

/// The fluid's model component.
#[derive(Debug)]
pub struct WaterModel {
    settings: WaterModelDef,
}

impl WaterModelDef {
    /// Validates the data (a non-empty scene path) and makes the component.
    pub fn build(self) -> Result<WaterModel, ComponentError> {
        if self.scene.to_string_lossy().trim().is_empty() {
            return Err(ComponentError::new("scene", "must name a scene file"));
        }
        Ok(WaterModel { settings: self })
    }
}

impl WaterModel {
    /// The scene file named in the actor file.
    pub fn scene(&self) -> &Path {
        &self.settings.scene
    }
}

impl Component for WaterModel {}
