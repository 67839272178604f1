//! Where the camera is and what it looks at, and the moves that change them.

use glam::Vec3;

/// How far the view may tilt from horizontal, in degrees; orbiting stops
/// here so the view never turns over the pole (where "up" is undefined).
pub(crate) const MAX_ELEVATION_DEGREES: f32 = 89.0;

/// The camera's position and the point it looks at; world up is +Y.
/// Invariant (checked by `CameraDef` validation, kept by every move): the
/// two differ and the view tilts at most [`MAX_ELEVATION_DEGREES`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pose {
    pub(crate) position: Vec3,
    pub(crate) target: Vec3,
}

impl Pose {
    /// Unit vector from the position towards the target.
    pub(crate) fn forward(&self) -> Vec3 {
        (self.target - self.position).normalize()
    }

    /// Unit vector to the right of the view, horizontal.
    pub(crate) fn right(&self) -> Vec3 {
        self.forward().cross(Vec3::Y).normalize()
    }

    /// Unit vector up in the view (perpendicular to forward and right).
    pub(crate) fn up(&self) -> Vec3 {
        self.right().cross(self.forward())
    }

    pub(crate) fn distance(&self) -> f32 {
        self.position.distance(self.target)
    }

    /// Angle (radians) of the view direction below horizontal; negative
    /// when looking up.
    pub(crate) fn elevation(&self) -> f32 {
        (-self.forward().y).clamp(-1.0, 1.0).asin()
    }

    /// Moves position and target together.
    pub(crate) fn translate(&mut self, offset: Vec3) {
        self.position += offset;
        self.target += offset;
    }

    /// Turns the position around the target at the same distance: `yaw`
    /// radians about world up (positive: counter-clockwise seen from above),
    /// then `pitch` radians raising the position (elevation clamped).
    pub(crate) fn orbit(&mut self, yaw: f32, pitch: f32) {
        let distance = self.distance();
        let offset = self.position - self.target;
        let azimuth = offset.x.atan2(offset.z) + yaw;
        let limit = MAX_ELEVATION_DEGREES.to_radians();
        let elevation = (self.elevation() + pitch).clamp(-limit, limit);
        let direction = Vec3::new(elevation.cos() * azimuth.sin(), elevation.sin(), elevation.cos() * azimuth.cos());
        self.position = self.target + distance * direction;
    }

    /// Scales the distance to the target by `factor`, never closer than
    /// `min_distance`; the target and the view direction stay.
    pub(crate) fn zoom(&mut self, factor: f32, min_distance: f32) {
        let distance = (self.distance() * factor).max(min_distance);
        self.position = self.target - distance * self.forward();
    }
}
