//! The camera as written in an actor file, with its defaults and validation.

use glam::Vec3;
use serde::Deserialize;

use super::Camera;
use super::pose::MAX_ELEVATION_DEGREES;
use crate::actor::{ComponentError, KeyBinding};
use crate::input::Key;

/// A camera's data: its home pose (where `reset` returns), lens and speeds.
/// Every field has a default, so `Camera()` is a valid component.
/// See [`Camera`] for what each speed means exactly.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraDef {
    /// Where the camera starts (world units).
    pub position: Vec3,
    /// The point it looks at and orbits around.
    pub target: Vec3,
    /// Vertical field of view, in (0, 180) degrees.
    pub fov_degrees: f32,
    /// Near clipping distance, > 0; also the closest zoom.
    pub near: f32,
    /// Far clipping distance, > `near`.
    pub far: f32,
    /// Radians of orbit per pixel of left drag.
    pub orbit_speed: f32,
    /// World units of pan per pixel of right or middle drag.
    pub pan_speed: f32,
    /// Distance scale exponent per wheel line: one line multiplies the
    /// distance to the target by `exp(-zoom_speed)`.
    pub zoom_speed: f32,
    /// World units per second of flight while a movement key is held.
    pub fly_speed: f32,
    pub bindings: KeyBindings,
    /// Let the app replace the home pose by one that frames each scene it
    /// loads ([`Camera::set_home`]); `false` keeps `position` and `target`.
    pub frame_scene: bool,
}

/// The camera's keys; each must be different, and free of every other
/// component's (the actor factory checks them all together).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KeyBindings {
    pub forward: Key,
    pub back: Key,
    pub left: Key,
    pub right: Key,
    pub up: Key,
    pub down: Key,
    /// Returns the camera to its home pose.
    pub reset: Key,
}

impl Default for CameraDef {
    fn default() -> Self {
        Self {
            position: Vec3::new(0.0, 1.0, 3.0),
            target: Vec3::new(0.0, 0.5, 0.0),
            fov_degrees: 60.0,
            near: 0.01,
            far: 100.0,
            orbit_speed: 0.005,
            pan_speed: 0.002,
            zoom_speed: 0.1,
            fly_speed: 1.0,
            bindings: KeyBindings::default(),
            frame_scene: true,
        }
    }
}

impl Default for KeyBindings {
    fn default() -> Self {
        Self { forward: Key::W, back: Key::S, left: Key::A, right: Key::D, up: Key::E, down: Key::Q, reset: Key::R }
    }
}

impl KeyBindings {
    /// Each key with the path of the field that binds it in a camera definition.
    pub fn all(&self) -> [KeyBinding; 7] {
        let bind = |field, key| KeyBinding { field, key };
        [
            bind(&["bindings", "forward"], self.forward),
            bind(&["bindings", "back"], self.back),
            bind(&["bindings", "left"], self.left),
            bind(&["bindings", "right"], self.right),
            bind(&["bindings", "up"], self.up),
            bind(&["bindings", "down"], self.down),
            bind(&["bindings", "reset"], self.reset),
        ]
    }
}

impl CameraDef {
    /// Validates the data and makes the camera, at its home pose.
    pub fn build(self) -> Result<Camera, ComponentError> {
        self.validate()?;
        Ok(Camera::new(self))
    }

    fn validate(&self) -> Result<(), ComponentError> {
        for (field, point) in [("position", self.position), ("target", self.target)] {
            if !point.is_finite() {
                return Err(ComponentError::new(field, format!("must be finite (got {point})")));
            }
        }
        let view = self.target - self.position;
        if view.length() <= f32::EPSILON * self.position.length().max(1.0) {
            return Err(ComponentError::new("target", "must differ from position"));
        }
        let tilt = view.normalize().y.abs().clamp(0.0, 1.0).asin().to_degrees();
        if tilt > MAX_ELEVATION_DEGREES {
            let message = format!("the view tilts {tilt:.1} degrees from horizontal; at most {MAX_ELEVATION_DEGREES}");
            return Err(ComponentError::new("target", message));
        }
        if !(self.fov_degrees > 0.0 && self.fov_degrees < 180.0) {
            return Err(ComponentError::new(
                "fov_degrees",
                format!("must be between 0 and 180 degrees (got {})", self.fov_degrees),
            ));
        }
        if !(self.near > 0.0 && self.near.is_finite()) {
            return Err(ComponentError::new("near", format!("must be > 0 (got {})", self.near)));
        }
        if !(self.far > self.near && self.far.is_finite()) {
            return Err(ComponentError::new(
                "far",
                format!("must be greater than near = {} (got {})", self.near, self.far),
            ));
        }
        let speeds = [
            ("orbit_speed", self.orbit_speed),
            ("pan_speed", self.pan_speed),
            ("zoom_speed", self.zoom_speed),
            ("fly_speed", self.fly_speed),
        ];
        for (field, speed) in speeds {
            if !(speed >= 0.0 && speed.is_finite()) {
                return Err(ComponentError::new(field, format!("must be >= 0 (got {speed})")));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::parse_ron;
    use std::path::Path;

    fn parse(text: &str) -> CameraDef {
        parse_ron(Path::new("c.ron"), text).expect("valid camera RON")
    }

    fn invalid_field(def: CameraDef) -> &'static str {
        def.build().err().expect("invalid camera").field
    }

    #[test]
    fn every_field_has_a_default_and_keys_are_written_by_name() {
        assert_eq!(parse("()"), CameraDef::default());
        let def = parse("(position: (1.0, 2.0, 3.0), bindings: (forward: ArrowUp, reset: Digit0))");
        assert_eq!(def.position, Vec3::new(1.0, 2.0, 3.0));
        assert_eq!((def.bindings.forward, def.bindings.reset, def.bindings.back), (Key::ArrowUp, Key::Digit0, Key::S));
        assert!(def.build().is_ok());
    }

    #[test]
    fn unknown_fields_are_rejected() {
        let error = parse_ron::<CameraDef>(Path::new("c.ron"), "(fov: 60.0)").expect_err("unknown field");
        assert!(error.message.contains("fov_degrees"), "{error}");
    }

    #[test]
    fn validation_names_the_offending_field() {
        let base = CameraDef::default();
        assert_eq!(invalid_field(CameraDef { fov_degrees: 0.0, ..base.clone() }), "fov_degrees");
        assert_eq!(invalid_field(CameraDef { fov_degrees: 180.0, ..base.clone() }), "fov_degrees");
        assert_eq!(invalid_field(CameraDef { fov_degrees: f32::NAN, ..base.clone() }), "fov_degrees");
        assert_eq!(invalid_field(CameraDef { near: 0.0, ..base.clone() }), "near");
        assert_eq!(invalid_field(CameraDef { far: 0.005, ..base.clone() }), "far");
        assert_eq!(invalid_field(CameraDef { far: f32::INFINITY, ..base.clone() }), "far");
        assert_eq!(invalid_field(CameraDef { pan_speed: -1.0, ..base.clone() }), "pan_speed");
        assert_eq!(invalid_field(CameraDef { position: Vec3::NAN, ..base.clone() }), "position");
        assert_eq!(invalid_field(CameraDef { target: base.position, ..base.clone() }), "target");
        assert_eq!(invalid_field(CameraDef { target: base.position - Vec3::Y, ..base.clone() }), "target");
    }
}
