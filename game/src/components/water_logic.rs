//! WaterLogic: how the simulation advances each frame. For now it holds the
//! validated data; the SPH step is wired in later.

use engine::actor::{Component, ComponentError};
use serde::Deserialize;

/// `WaterLogic(substeps_per_frame: 4, paused: false)`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaterLogicDef {
    /// SPH steps per rendered frame, >= 1.
    pub substeps_per_frame: u32,
    /// Start paused (default false).
    #[serde(default)]
    pub paused: bool,
}

/// The fluid's logic component.
#[derive(Debug)]
pub struct WaterLogic {
    settings: WaterLogicDef,
}

impl WaterLogicDef {
    /// Validates the data and makes the component.
    pub fn build(self) -> Result<WaterLogic, ComponentError> {
        if self.substeps_per_frame == 0 {
            return Err(ComponentError::new("substeps_per_frame", "must be at least 1 (got 0)"));
        }
        Ok(WaterLogic { settings: self })
    }
}

impl WaterLogic {
    /// The data from the actor file.
    pub fn settings(&self) -> &WaterLogicDef {
        &self.settings
    }
}

impl Component for WaterLogic {}
