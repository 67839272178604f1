//! Frames without a window: mocked input events drive the shipped camera
//! actor, the app-control system turns keys into app events, and a zero
//! event budget spreads input over frames without reordering it.

use std::path::Path;
use std::time::Duration;

use engine::actor::{ActorId, World};
use engine::app::{AppControl, AppPause, AppQuit, ControlKeys};
use engine::camera::Camera;
use engine::event::{EventManager, UpdateReport};
use engine::input::{ButtonState, Key, MouseButton};
use engine::input::{KeyInput, MouseButtonInput, MouseMoved};
use game::components::GameActorFactory;
use glam::{Vec2, Vec3};

const DT: f64 = 0.5;

/// What the app's main loop owns, minus the window and the renderer.
struct Headless {
    events: EventManager,
    world: World,
    control: AppControl,
    camera: ActorId,
}

impl Headless {
    fn new() -> Self {
        let actors = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/actors");
        let factory = GameActorFactory::new();
        let mut world = World::new();
        let camera = factory.load_file(&actors.join("camera.ron"), &mut world).expect("camera.ron");
        factory.load_file(&actors.join("water.ron"), &mut world).expect("water.ron");
        Self { events: EventManager::new(), world, control: AppControl::new(ControlKeys::default()), camera }
    }

    /// One frame: deliver events within the budget, update the actors, run app control.
    fn frame(&mut self, budget: Duration) -> UpdateReport {
        let report = self.events.update(budget);
        self.world.update(DT, &mut self.events);
        self.control.run(&mut self.events);
        report
    }

    fn camera(&self) -> &Camera {
        self.world.get::<Camera>(self.camera).expect("the camera actor has a Camera")
    }

    fn key(&mut self, key: Key, state: ButtonState) {
        self.events.queue(KeyInput { key, state });
    }
}

fn assert_near(actual: Vec3, expected: Vec3) {
    assert!(actual.abs_diff_eq(expected, 1e-5), "{actual} != {expected}");
}

#[test]
fn camera_flies_on_wasd_and_orbits_on_left_drag() {
    let mut app = Headless::new();
    let start = app.camera().position();
    let forward = (app.camera().target() - start).normalize();
    let right = forward.cross(Vec3::Y).normalize();
    let step = app.camera().settings().fly_speed * DT as f32;

    app.key(Key::W, ButtonState::Pressed);
    app.frame(Duration::MAX);
    assert_near(app.camera().position(), start + forward * step);

    app.key(Key::W, ButtonState::Released);
    app.key(Key::D, ButtonState::Pressed);
    app.frame(Duration::MAX);
    assert_near(app.camera().position(), start + (forward + right) * step);

    app.key(Key::D, ButtonState::Released);
    app.key(Key::S, ButtonState::Pressed);
    app.key(Key::A, ButtonState::Pressed);
    app.frame(Duration::MAX);
    let diagonal = forward + right;
    assert_near(app.camera().position(), start + diagonal * step - diagonal.normalize() * step);

    app.key(Key::S, ButtonState::Released);
    app.key(Key::A, ButtonState::Released);
    let before = app.camera().position() - app.camera().target();
    app.events.queue(MouseButtonInput { button: MouseButton::Left, state: ButtonState::Pressed, position: Vec2::ZERO });
    app.events.queue(MouseMoved { position: Vec2::new(40.0, 0.0), delta: Vec2::new(40.0, 0.0) });
    app.frame(Duration::MAX);
    let camera = app.camera();
    let after = camera.position() - camera.target();
    assert!((after.length() - before.length()).abs() < 1e-5, "orbiting keeps the distance");
    let swept = before.with_y(0.0).angle_between(after.with_y(0.0));
    assert!((swept - camera.settings().orbit_speed * 40.0).abs() < 1e-5, "orbited {swept} rad");
}

#[test]
fn app_control_emits_quit_and_pause_seen_by_fresh_readers() {
    let mut app = Headless::new();
    let mut quits = app.events.reader::<AppQuit>();
    let mut pauses = app.events.reader::<AppPause>();
    app.key(Key::Space, ButtonState::Pressed);
    app.key(Key::Escape, ButtonState::Pressed);
    app.frame(Duration::MAX);
    assert_eq!(quits.read(&app.events).count(), 0, "queued by the system, delivered next frame");
    app.frame(Duration::MAX);
    assert_eq!(quits.read(&app.events).count(), 1);
    assert_eq!(pauses.read(&app.events).copied().collect::<Vec<_>>(), [AppPause { paused: true }]);
}

#[test]
fn zero_budget_spreads_input_over_frames_in_order() {
    let mut app = Headless::new();
    let start = app.camera().position();
    app.key(Key::W, ButtonState::Pressed);
    app.key(Key::W, ButtonState::Released);
    app.key(Key::R, ButtonState::Pressed);

    assert_eq!(app.frame(Duration::ZERO), UpdateReport { delivered: 1, remaining: 2 });
    let after_press = app.camera().position();
    assert!(after_press.distance(start) > 0.0, "only the press arrived: W is held for this frame");
    assert_eq!(app.frame(Duration::ZERO), UpdateReport { delivered: 1, remaining: 1 });
    assert_eq!(app.camera().position(), after_press, "the release arrived: no more flying");
    assert_eq!(app.frame(Duration::ZERO), UpdateReport { delivered: 1, remaining: 0 });
    assert_eq!(app.camera().position(), start, "the reset arrived last");
}
