//! WaterRender: how the particles are drawn. For now it holds the validated
//! data; the renderer is wired in later.

use engine::actor::{Component, ComponentError};
use serde::Deserialize;

/// Which particle quantity colours the particles.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
pub enum ColorField {
    #[default]
    Speed,
    Density,
    Pressure,
}

/// `WaterRender(color_field: Density, particle_scale: 1.5, show_boundary: true)`;
/// every field has a default.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WaterRenderDef {
    /// Default `Speed`.
    pub color_field: ColorField,
    /// Drawn radius over the particle radius, > 0 (default 1).
    pub particle_scale: f32,
    /// Also draw the boundary particles (default false).
    pub show_boundary: bool,
}

impl Default for WaterRenderDef {
    fn default() -> Self {
        Self { color_field: ColorField::Speed, particle_scale: 1.0, show_boundary: false }
    }
}

/// The fluid's render component.
#[derive(Debug)]
pub struct WaterRender {
    settings: WaterRenderDef,
}

impl WaterRenderDef {
    /// Validates the data and makes the component.
    pub fn build(self) -> Result<WaterRender, ComponentError> {
        let scale = self.particle_scale;
        if !(scale > 0.0 && scale.is_finite()) {
            return Err(ComponentError::new("particle_scale", format!("must be > 0 (got {scale})")));
        }
        Ok(WaterRender { settings: self })
    }
}

impl WaterRender {
    /// The data from the actor file.
    pub fn settings(&self) -> &WaterRenderDef {
        &self.settings
    }
}

impl Component for WaterRender {}
