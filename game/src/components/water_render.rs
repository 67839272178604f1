//! WaterRender: how the particles are drawn (which field colours them, how
//! big the spheres are); the app reads it each frame.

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

impl ColorField {
    /// The next field in the order Speed, Density, Pressure, Speed, ...
    pub fn next(self) -> Self {
        match self {
            Self::Speed => Self::Density,
            Self::Density => Self::Pressure,
            Self::Pressure => Self::Speed,
        }
    }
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

    /// Colours by the next field (see [`ColorField::next`]).
    pub fn cycle_color_field(&mut self) {
        self.settings.color_field = self.settings.color_field.next();
    }

    /// Shows or hides the boundary particles (walls and obstacles).
    pub fn toggle_boundary(&mut self) {
        self.settings.show_boundary = !self.settings.show_boundary;
    }
}

impl Component for WaterRender {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cycling_visits_every_field_and_comes_back() {
        let mut render = WaterRenderDef::default().build().expect("valid render settings");
        let mut seen = Vec::new();
        for _ in 0..3 {
            render.cycle_color_field();
            seen.push(render.settings().color_field);
        }
        assert_eq!(seen, [ColorField::Density, ColorField::Pressure, ColorField::Speed]);
    }
}
