//! An orbit/fly camera component, driven by input events only.
//!
//! Input sets intent, [`Camera::update`] applies it (as in glium's example
//! camera): each update reads the input events delivered since the last one
//! (through its own readers, so it never polls a window), then moves:
//!
//! | input | motion |
//! |---|---|
//! | movement key held (`forward` W, `back` S, `left` A, `right` D, `up` E, `down` Q) | position and target move together by exactly `fly_speed * dt` world units along the sum of the held directions (forward = towards the target, right = horizontal right of the view, up = the view's up), normalised so diagonals are not faster; opposite keys cancel |
//! | left drag by (dx, dy) pixels | the position orbits the target at the same distance: `orbit_speed * dx` radians about world up (dragging right turns the camera clockwise seen from above, so the scene follows the cursor) and `orbit_speed * dy` radians up (dragging down raises the camera); the view's tilt stops at 89 degrees |
//! | right or middle drag by (dx, dy) pixels | position and target pan by `pan_speed * (-dx * right + dy * up)` world units, so the scene follows the cursor |
//! | wheel by s lines | the distance to the target is multiplied by `exp(-zoom_speed * s)` (away from the user zooms in), never below `near` |
//! | `reset` (R) pressed | back to the home pose (the actor file's, or the one [`Camera::set_home`] gave), after this frame's other moves |
//!
//! Held keys scale with `dt`; drags and the wheel are distances already and
//! do not. A key counts as held if it is down after the frame's events.

mod def;
mod pose;

pub use def::{CameraDef, KeyBindings};

use glam::{Mat4, Vec2, Vec3};

use crate::actor::{Component, KeyBinding};
use crate::event::EventManager;
use crate::input::{InputState, MouseButton};
use pose::Pose;

/// The camera component; make one with [`CameraDef::build`].
pub struct Camera {
    settings: CameraDef,
    pose: Pose,
    input: InputState,
}

impl Camera {
    fn new(settings: CameraDef) -> Self {
        Self { pose: home_pose(&settings), settings, input: InputState::default() }
    }

    /// The data it was built from (its home pose, lens and speeds).
    pub fn settings(&self) -> &CameraDef {
        &self.settings
    }

    pub fn position(&self) -> Vec3 {
        self.pose.position
    }

    pub fn target(&self) -> Vec3 {
        self.pose.target
    }

    /// Moves the home pose (where `reset` returns) and the camera to it. Apps
    /// call it to frame each scene they load when `frame_scene` is set.
    /// A `position` equal to `target` is ignored.
    pub fn set_home(&mut self, position: Vec3, target: Vec3) {
        if position != target {
            self.settings.position = position;
            self.settings.target = target;
            self.pose = home_pose(&self.settings);
        }
    }

    /// Takes edited settings (live editing): lens, speeds and keys apply at
    /// once, the camera stays where it is, and `reset` goes to the new home
    /// pose (a scene-framed home stays the framed one).
    pub fn apply_settings(&mut self, mut settings: CameraDef) {
        if settings.frame_scene && self.settings.frame_scene {
            settings.position = self.settings.position;
            settings.target = self.settings.target;
        }
        self.settings = settings;
    }

    /// World to view space (right-handed, looking down -Z, +Y up).
    pub fn view_matrix(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.pose.position, self.pose.target, Vec3::Y)
    }

    /// View to OpenGL clip space for a viewport of `aspect` = width / height.
    pub fn projection_matrix(&self, aspect: f32) -> Mat4 {
        let lens = &self.settings;
        glam::camera::rh::proj::opengl::perspective(lens.fov_degrees.to_radians(), aspect, lens.near, lens.far)
    }

    fn fly(&mut self, dt: f32) {
        let keys = &self.settings.bindings;
        let axis = |plus, minus| match (self.input.is_held(plus), self.input.is_held(minus)) {
            (true, false) => 1.0,
            (false, true) => -1.0,
            _ => 0.0,
        };
        let direction = axis(keys.forward, keys.back) * self.pose.forward()
            + axis(keys.right, keys.left) * self.pose.right()
            + axis(keys.up, keys.down) * self.pose.up();
        if direction != Vec3::ZERO {
            self.pose.translate(direction.normalize() * self.settings.fly_speed * dt);
        }
    }

    fn orbit(&mut self) {
        let drag = self.input.drag(MouseButton::Left);
        if drag != Vec2::ZERO {
            self.pose.orbit(-self.settings.orbit_speed * drag.x, self.settings.orbit_speed * drag.y);
        }
    }

    fn pan(&mut self) {
        let right_drag = self.input.drag(MouseButton::Right);
        let drag = if right_drag != Vec2::ZERO { right_drag } else { self.input.drag(MouseButton::Middle) };
        let offset = -drag.x * self.pose.right() + drag.y * self.pose.up();
        self.pose.translate(self.settings.pan_speed * offset);
    }

    fn zoom(&mut self) {
        let scroll = self.input.scroll();
        if scroll != 0.0 {
            self.pose.zoom((-self.settings.zoom_speed * scroll).exp(), self.settings.near);
        }
    }
}

impl Component for Camera {
    fn key_bindings(&self) -> Vec<KeyBinding> {
        self.settings.bindings.all().to_vec()
    }

    /// Reads this frame's input events, then flies, orbits, pans, zooms and
    /// resets, as the [module docs](self) describe.
    fn update(&mut self, dt: f64, events: &mut EventManager) {
        self.input.update(events);
        self.fly(dt as f32);
        self.orbit();
        self.pan();
        self.zoom();
        if self.input.was_pressed(self.settings.bindings.reset) {
            self.pose = home_pose(&self.settings);
        }
    }
}

fn home_pose(settings: &CameraDef) -> Pose {
    Pose { position: settings.position, target: settings.target }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::{ButtonState, Key};
    use crate::input::{KeyInput, MouseButtonInput, MouseMoved, MouseScrolled};
    use std::time::Duration;

    const EPS: f32 = 1e-5;
    const START: Vec3 = Vec3::new(0.0, 0.0, 4.0);

    /// Four units in front of the origin, looking at it along -Z.
    fn camera() -> Camera {
        CameraDef { position: START, target: Vec3::ZERO, ..CameraDef::default() }.build().expect("valid camera")
    }

    /// Delivers the queued events and updates the camera once.
    fn frame(camera: &mut Camera, events: &mut EventManager, dt: f64) {
        events.update(Duration::MAX);
        camera.update(dt, events);
    }

    fn press(events: &mut EventManager, key: Key) {
        events.queue(KeyInput { key, state: ButtonState::Pressed });
    }

    fn drag(events: &mut EventManager, button: MouseButton, delta: Vec2) {
        events.queue(MouseButtonInput { button, state: ButtonState::Pressed, position: Vec2::ZERO });
        events.queue(MouseMoved { position: delta, delta });
        events.queue(MouseButtonInput { button, state: ButtonState::Released, position: delta });
    }

    fn assert_near(actual: Vec3, expected: Vec3) {
        assert!(actual.abs_diff_eq(expected, EPS), "{actual} != {expected}");
    }

    #[test]
    fn held_forward_key_flies_fly_speed_times_dt_per_update() {
        let (mut camera, mut events) = (camera(), EventManager::new());
        let speed = camera.settings().fly_speed;
        press(&mut events, Key::W);
        frame(&mut camera, &mut events, 0.25);
        assert_near(camera.position(), START - Vec3::Z * speed * 0.25);
        assert_near(camera.target(), -Vec3::Z * speed * 0.25);
        frame(&mut camera, &mut events, 0.5);
        assert_near(camera.position(), START - Vec3::Z * speed * 0.75);
        events.queue(KeyInput { key: Key::W, state: ButtonState::Released });
        frame(&mut camera, &mut events, 0.5);
        assert_near(camera.position(), START - Vec3::Z * speed * 0.75);
    }

    #[test]
    fn movement_keys_fly_along_the_view_axes_at_fly_speed() {
        let cases = [(Key::S, Vec3::Z), (Key::A, -Vec3::X), (Key::D, Vec3::X), (Key::E, Vec3::Y), (Key::Q, -Vec3::Y)];
        for (key, direction) in cases {
            let (mut camera, mut events) = (camera(), EventManager::new());
            press(&mut events, key);
            frame(&mut camera, &mut events, 1.0);
            assert_near(camera.position() - START, direction * camera.settings().fly_speed);
        }
        let (mut camera, mut events) = (camera(), EventManager::new());
        press(&mut events, Key::W);
        press(&mut events, Key::D);
        frame(&mut camera, &mut events, 1.0);
        let moved = camera.position() - START;
        assert!((moved.length() - camera.settings().fly_speed).abs() < EPS, "diagonal flies at fly_speed: {moved}");
    }

    #[test]
    fn left_drag_orbits_by_orbit_speed_per_pixel_at_constant_distance() {
        let (mut camera, mut events) = (camera(), EventManager::new());
        let pixels = 100.0;
        drag(&mut events, MouseButton::Left, Vec2::new(pixels, 0.0));
        frame(&mut camera, &mut events, 0.016);
        let angle = camera.settings().orbit_speed * pixels;
        assert_near(camera.position(), 4.0 * Vec3::new(-angle.sin(), 0.0, angle.cos()));
        assert_near(camera.target(), Vec3::ZERO);

        drag(&mut events, MouseButton::Left, Vec2::new(0.0, 1e6));
        frame(&mut camera, &mut events, 0.016);
        let tilt = camera.pose.elevation().to_degrees();
        assert!((tilt - pose::MAX_ELEVATION_DEGREES).abs() < 1e-3, "tilt stops at the limit: {tilt}");
        assert!((camera.pose.distance() - 4.0).abs() < EPS);
    }

    #[test]
    fn right_drag_pans_by_pan_speed_per_pixel() {
        let (mut camera, mut events) = (camera(), EventManager::new());
        drag(&mut events, MouseButton::Right, Vec2::new(50.0, 20.0));
        frame(&mut camera, &mut events, 0.016);
        let offset = camera.settings().pan_speed * Vec3::new(-50.0, 20.0, 0.0);
        assert_near(camera.position(), START + offset);
        assert_near(camera.target(), offset);
    }

    #[test]
    fn scroll_scales_the_distance_to_the_target() {
        let (mut camera, mut events) = (camera(), EventManager::new());
        events.queue(MouseScrolled { delta: 2.0 });
        frame(&mut camera, &mut events, 0.016);
        assert_near(camera.position(), START * (-camera.settings().zoom_speed * 2.0).exp());
        events.queue(MouseScrolled { delta: 1e4 });
        frame(&mut camera, &mut events, 0.016);
        assert_near(camera.position(), Vec3::Z * camera.settings().near);
    }

    #[test]
    fn reset_returns_to_the_pose_of_the_actor_file() {
        let (mut camera, mut events) = (camera(), EventManager::new());
        drag(&mut events, MouseButton::Left, Vec2::new(30.0, 10.0));
        press(&mut events, Key::W);
        frame(&mut camera, &mut events, 0.5);
        assert!(camera.position() != START);
        press(&mut events, Key::R);
        frame(&mut camera, &mut events, 0.5);
        assert_eq!((camera.position(), camera.target()), (START, Vec3::ZERO));
    }

    #[test]
    fn set_home_moves_the_camera_and_where_reset_returns() {
        let (mut camera, mut events) = (camera(), EventManager::new());
        let (home, target) = (Vec3::new(5.0, 2.0, 9.0), Vec3::new(5.0, 1.0, 0.0));
        camera.set_home(home, target);
        assert_eq!((camera.position(), camera.target()), (home, target));
        press(&mut events, Key::W);
        frame(&mut camera, &mut events, 0.5);
        press(&mut events, Key::R);
        frame(&mut camera, &mut events, 0.5);
        assert_eq!((camera.position(), camera.target()), (home, target));
        camera.set_home(target, target);
        assert_eq!(camera.position(), home, "a degenerate pose is ignored");
    }

    #[test]
    fn matrices_put_the_target_in_front_of_the_camera() {
        let camera = camera();
        let in_view = camera.view_matrix().transform_point3(camera.target());
        assert_near(in_view, Vec3::new(0.0, 0.0, -4.0));
        let clip = camera.projection_matrix(16.0 / 9.0).project_point3(in_view);
        assert!(clip.x.abs() < EPS && clip.y.abs() < EPS && clip.z > -1.0 && clip.z < 1.0, "{clip}");
    }
}
