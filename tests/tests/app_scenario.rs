//! The sample app without a window: the real loop of `engine::app` runs the
//! shipped actors (camera, water, controls) on PoCL and draws each frame
//! with Mesa's headless EGL; mocked input events stand in for the keyboard
//! and mouse, and the frames are checked pixel by pixel.

use std::path::{Path, PathBuf};
use std::time::Duration;

use engine::app::{App, AppPause, Flow};
use engine::camera::Camera;
use engine::input::{ButtonState, Key, KeyInput, MouseButton, MouseButtonInput, MouseMoved};
use engine::render::OpenGLSystem;
use game::app::{AppSetup, WaterGame};
use game::components::{ColorField, WaterRender};
use game::render::DOMAIN_COLOR;
use glam::{Vec2, Vec3};
use image::RgbaImage;

const DT: f64 = 0.5;
const SIZE: (u32, u32) = (480, 270);

fn data(dir: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../data").join(dir)
}

/// What `sph app --spacing --substeps` sets up, the shipped actors and scenes.
fn setup(spacing: Option<f64>, substeps: Option<u32>) -> AppSetup {
    AppSetup {
        actors_dir: data("actors"),
        scene: None,
        scenes_dir: data("scenes"),
        device: None,
        frames: None,
        capture: None,
        record: None,
        watch: None,
        spacing,
        substeps,
        // every frame's steps done when it returns: the counts are exact
        lockstep: true,
    }
}

/// The app as `sph app` makes it, with a headless OpenGL system.
struct Headless {
    app: App<WaterGame>,
    gl: OpenGLSystem,
}

impl Headless {
    fn new() -> Self {
        Self::with_spacing(None)
    }

    /// As `sph app --spacing`.
    fn with_spacing(spacing: Option<f64>) -> Self {
        Self::with_options(spacing, None)
    }

    /// As `sph app --spacing --substeps`.
    fn with_options(spacing: Option<f64>, substeps: Option<u32>) -> Self {
        Self::with_setup(setup(spacing, substeps))
    }

    fn with_setup(setup: AppSetup) -> Self {
        let mut app = WaterGame::load(setup).expect("the shipped actors load on PoCL");
        // every event queued before a frame is delivered in it, however busy
        // the machine: the 2 ms default may run out between two key events
        // on a loaded CI runner (the budget's own test sets it to zero)
        app.set_event_budget(Duration::MAX);
        let gl = OpenGLSystem::headless(SIZE.0, SIZE.1).expect("a headless EGL context (Mesa)");
        Self { app, gl }
    }

    fn frame(&mut self) -> Flow {
        self.app.frame(&mut self.gl, DT).expect("a frame runs")
    }

    fn camera(&self) -> &Camera {
        let camera = self.app.game().actors().camera;
        self.app.world().get::<Camera>(camera).expect("the camera actor has a Camera")
    }

    fn render(&self) -> &WaterRender {
        let water = self.app.game().actors().water;
        self.app.world().get::<WaterRender>(water).expect("the water actor has a WaterRender")
    }

    fn key(&mut self, key: Key) {
        self.app.events_mut().queue(KeyInput { key, state: ButtonState::Pressed });
        self.app.events_mut().queue(KeyInput { key, state: ButtonState::Released });
    }
}

fn assert_near(actual: Vec3, expected: Vec3) {
    assert!(actual.abs_diff_eq(expected, 1e-5), "{actual} != {expected}");
}

#[test]
fn camera_flies_on_wasd_and_orbits_on_left_drag() {
    let mut app = Headless::new();
    app.frame(); // the first frame frames the scene: the home pose is set
    let start = app.camera().position();
    let forward = (app.camera().target() - start).normalize();
    let right = forward.cross(Vec3::Y).normalize();
    let step = app.camera().settings().fly_speed * DT as f32;

    app.app.events_mut().queue(KeyInput { key: Key::W, state: ButtonState::Pressed });
    app.frame();
    assert_near(app.camera().position(), start + forward * step);

    app.app.events_mut().queue(KeyInput { key: Key::W, state: ButtonState::Released });
    app.app.events_mut().queue(KeyInput { key: Key::D, state: ButtonState::Pressed });
    app.frame();
    assert_near(app.camera().position(), start + (forward + right) * step);

    app.app.events_mut().queue(KeyInput { key: Key::D, state: ButtonState::Released });
    let before = app.camera().position() - app.camera().target();
    let events = app.app.events_mut();
    events.queue(MouseButtonInput { button: MouseButton::Left, state: ButtonState::Pressed, position: Vec2::ZERO });
    events.queue(MouseMoved { position: Vec2::new(40.0, 0.0), delta: Vec2::new(40.0, 0.0) });
    app.frame();
    let camera = app.camera();
    let after = camera.position() - camera.target();
    assert!((after.length() - before.length()).abs() < 1e-5, "orbiting keeps the distance");
    let swept = before.with_y(0.0).angle_between(after.with_y(0.0));
    assert!((swept - camera.settings().orbit_speed * 40.0).abs() < 1e-5, "orbited {swept} rad");
}

#[test]
fn a_coarser_spacing_holds_for_the_scene_shown_and_the_scenes_switched_to() {
    let fluid = |app: &Headless| {
        let water = app.app.game().actors().water;
        let model = app.app.world().get::<game::components::WaterModel>(water).expect("a model");
        (model.scene().spacing, model.simulation().expect("a simulation on PoCL").fluid_count())
    };
    // the shipped dam break: 25 x 50 particles at 0.02 m; at 0.04 m the 0.5 x 1 m
    // column holds 12 x 25
    let (spacing, count) = fluid(&Headless::new());
    assert_eq!((spacing, count), (0.02, 1250));
    let mut coarse = Headless::with_spacing(Some(2.0 * spacing));
    assert_eq!(fluid(&coarse), (0.04, 300));
    coarse.key(Key::Backspace); // the reset key reloads the scene, still coarse
    coarse.frame();
    coarse.frame();
    assert_eq!(fluid(&coarse).0, 2.0 * spacing);
}

#[test]
fn substeps_from_the_command_line_set_the_steps_of_a_frame() {
    let steps = |app: &Headless| {
        let water = app.app.game().actors().water;
        let model = app.app.world().get::<game::components::WaterModel>(water).expect("a model");
        model.simulation().expect("a simulation on PoCL").steps()
    };
    for substeps in [1, 7] {
        let mut app = Headless::with_options(None, Some(substeps));
        let before = steps(&app);
        app.frame();
        app.frame();
        assert_eq!(steps(&app) - before, 2 * substeps as u64, "--substeps {substeps}");
    }
}

#[test]
fn the_pause_key_stops_the_fluid_and_the_quit_key_ends_the_loop() {
    let mut app = Headless::new();
    let mut pauses = app.app.events().reader::<AppPause>();
    app.frame();
    let time = |app: &Headless| {
        let water = app.app.game().actors().water;
        let model = app.app.world().get::<game::components::WaterModel>(water).expect("a model");
        model.simulation().expect("a simulation on PoCL").time()
    };
    let running = time(&app);
    assert!(running > 0.0, "the first frame stepped the fluid");
    app.key(Key::Space);
    app.frame(); // app control queues the pause
    app.frame(); // ... delivered now
    assert_eq!(pauses.read(app.app.events()).copied().collect::<Vec<_>>(), [AppPause { paused: true }]);
    let paused = time(&app);
    app.frame();
    assert_eq!(time(&app), paused, "paused: no steps");
    assert!(overlay_text(&app).iter().any(|line| line == "paused"), "{:?}", overlay_text(&app));
    app.key(Key::Escape);
    assert_eq!(app.frame(), Flow::Continue, "queued by app control, delivered next frame");
    assert_eq!(app.frame(), Flow::Quit);
}

#[test]
fn viewer_keys_change_the_colour_field_and_the_walls_through_events() {
    let mut app = Headless::new();
    app.frame();
    assert_eq!(app.render().settings().color_field, ColorField::Speed);
    app.key(Key::C);
    app.frame();
    assert_eq!(app.render().settings().color_field, ColorField::Density, "ColorFieldChanged reached the render");
    assert!(app.render().legend().is_some_and(|legend| legend.title.starts_with("density")));
    let shown = app.render().settings().show_boundary;
    app.key(Key::B);
    app.frame();
    assert_eq!(app.render().settings().show_boundary, !shown, "WallsShown reached the render");
}

#[test]
fn a_zero_event_budget_spreads_input_over_frames_in_order() {
    let mut app = Headless::new();
    app.app.set_event_budget(Duration::ZERO);
    for _ in 0..8 {
        app.frame(); // deliver the start-up events one a frame
    }
    let start = app.camera().position();
    let events = app.app.events_mut();
    events.queue(KeyInput { key: Key::W, state: ButtonState::Pressed });
    events.queue(KeyInput { key: Key::W, state: ButtonState::Released });
    events.queue(KeyInput { key: Key::R, state: ButtonState::Pressed });
    let positions: Vec<Vec3> = (0..40)
        .map(|_| {
            app.frame();
            app.camera().position()
        })
        .collect();
    let moved = positions.iter().position(|p| p.distance(start) > 0.0).expect("the press arrived");
    let back = positions.iter().rposition(|p| p.distance(start) > 0.0).expect("then it stopped") + 1;
    assert!(back > moved && back < positions.len(), "the reset arrived after the press");
    assert!(positions[back..].iter().all(|p| *p == start), "and last: {positions:?}");
}

/// The water actor's model.
fn model(app: &Headless) -> &game::components::WaterModel {
    let water = app.app.game().actors().water;
    app.app.world().get::<game::components::WaterModel>(water).expect("a model")
}

/// The overlay's lines as they are drawn now.
fn overlay_text(app: &Headless) -> Vec<String> {
    app.app.game().view().overlay_content(app.app.world()).lines.into_iter().map(|line| line.text).collect()
}

#[test]
fn a_frame_shows_the_domain_outline_and_the_overlay() {
    let mut app = Headless::new();
    for _ in 0..3 {
        app.frame();
    }
    let image = app.gl.read_frame();
    assert_eq!(image.dimensions(), SIZE);
    let lines = overlay_text(&app);
    assert!(lines[0].contains("particles") && lines[1].contains("fps"), "{lines:?}");

    // the outline: the middle of the domain's left wall, where the camera puts it
    let water = app.app.game().actors().water;
    let model = app.app.world().get::<game::components::WaterModel>(water).expect("a model");
    let domain = model.scene().domain;
    let wall_middle = Vec3::new(domain.min[0] as f32, 0.5 * (domain.min[1] + domain.max[1]) as f32, 0.0);
    let camera = app.camera();
    let ndc =
        (camera.projection_matrix(SIZE.0 as f32 / SIZE.1 as f32) * camera.view_matrix()).project_point3(wall_middle);
    let pixel = (0.5 * (ndc.x + 1.0) * SIZE.0 as f32, 0.5 * (1.0 - ndc.y) * SIZE.1 as f32);
    let outline = DOMAIN_COLOR.map(|c| (c * 255.0).round() as i32);
    assert!(
        near(&image, pixel, 2, |p| (0..3).all(|c| (p[c] as i32 - outline[c]).abs() <= 3)),
        "no outline pixel near {pixel:?} (ndc {ndc})"
    );

    // the overlay: light text and the legend's blue and red ends in the top-left panel
    let panel =
        |f: &dyn Fn([u8; 4]) -> bool| (0..SIZE.1 / 2).any(|y| (0..SIZE.0 * 3 / 4).any(|x| f(image.get_pixel(x, y).0)));
    assert!(panel(&|p| p[0] > 200 && p[1] > 200 && p[2] > 200), "no overlay text");
    assert!(panel(&|p| p == [0, 0, 255, 255]) && panel(&|p| p == [255, 0, 0, 255]), "no colour legend");
}

/// Whether a pixel within `radius` of `at` matches.
fn near(image: &RgbaImage, at: (f32, f32), radius: i64, matches: impl Fn([u8; 4]) -> bool) -> bool {
    let (x0, y0) = (at.0.round() as i64, at.1.round() as i64);
    (-radius..=radius).any(|dy| {
        (-radius..=radius).any(|dx| {
            let (x, y) = (x0 + dx, y0 + dy);
            x >= 0
                && y >= 0
                && (x as u32) < image.width()
                && (y as u32) < image.height()
                && matches(image.get_pixel(x as u32, y as u32).0)
        })
    })
}

#[test]
fn a_recording_holds_every_drawn_frame_once_the_app_stops() {
    use std::os::unix::fs::PermissionsExt;
    // a stand-in encoder that keeps the raw RGBA frames in the file named last
    let dir = std::env::temp_dir().join(format!("sph-record-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let encoder = dir.join("keeps");
    std::fs::write(&encoder, "#!/bin/sh\nfor last; do :; done\ncat > \"$last\"\n").unwrap();
    std::fs::set_permissions(&encoder, std::fs::Permissions::from_mode(0o755)).unwrap();
    let movie = dir.join("app.mp4");
    let recording = game::app::Recording { path: movie.clone(), encoder: encoder.to_string_lossy().into_owned() };
    let setup = AppSetup { record: Some(recording), ..setup(Some(0.05), Some(1)) };
    let mut app = WaterGame::load(setup).expect("the shipped actors load on PoCL");
    let mut gl = OpenGLSystem::headless(SIZE.0, SIZE.1).expect("a headless EGL context (Mesa)");
    assert_eq!(app.run_headless(&mut gl, 3, DT).unwrap(), 3);
    assert!(!movie.exists(), "the movie appears only when finished");
    app.stop().unwrap();
    let bytes = std::fs::metadata(&movie).expect("the movie once the app stopped").len() as usize;
    assert_eq!(bytes, 3 * (SIZE.0 * SIZE.1 * 4) as usize);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_camera_moves_every_frame_while_a_slow_batch_of_steps_runs() {
    // as `sph app --substeps 2000` without --lockstep: a batch far longer
    // than a frame (a second or more on PoCL) steps on its own thread while frames go on
    let setup = AppSetup { lockstep: false, ..setup(None, Some(2000)) };
    let mut app = Headless::with_setup(setup);
    app.frame(); // drawn, then its batch went to the thread
    assert!(model(&app).is_stepping());
    app.frame(); // drawn while the batch steps
    assert!(model(&app).is_stepping() && model(&app).progress().steps == 0, "2000 steps take longer than a frame");
    let while_stepping = app.gl.read_frame();
    app.app.events_mut().queue(KeyInput { key: Key::W, state: ButtonState::Pressed });
    let mut positions = vec![app.camera().position()];
    while model(&app).progress().steps == 0 {
        app.frame();
        positions.push(app.camera().position());
        assert!(positions.len() < 100_000, "the batch never came back");
    }
    assert!(positions.len() > 2, "frames went on while the 2000 steps ran: {}", positions.len());
    assert!(positions.windows(2).all(|pair| pair[1] != pair[0]), "the camera flew on every frame");
    // blue (at rest) in the lower half, below the overlay
    let fluid =
        while_stepping.enumerate_pixels().filter(|(_, y, p)| *y > SIZE.1 / 2 && p.0[2] > 150 && p.0[0] < 100).count();
    assert!(fluid > 100, "the fluid is drawn while it steps: {fluid} pixels");
    assert_eq!(model(&app).progress().steps, 2000, "one whole batch");
    app.frame(); // its FluidStepped delivered
    assert!(overlay_text(&app)[1].contains("2000 steps in"), "{:?}", overlay_text(&app));
}

#[test]
fn the_scene_list_marks_the_scenes_that_go_unstable_and_their_warning_shows_when_loaded() {
    let mut app = Headless::new();
    app.frame();
    assert!(!overlay_text(&app).iter().any(|line| line.starts_with("scenes")), "hidden at first");
    app.key(Key::L);
    app.frame();
    let content = app.app.game().view().overlay_content(app.app.world());
    let thesis = content.lines.iter().find(|line| line.text.contains("hydrostatic_tank_thesis")).expect("listed");
    assert_eq!(thesis.tone, engine::render::Tone::Warning);
    assert!(thesis.text.contains("goes unstable"), "{}", thesis.text);
    assert!(content.lines.iter().any(|line| line.text == ">   1  dam_break_2d"), "the scene shown is marked");
    // its key, as listed, loads it: the warning stays in the frame
    let key = thesis.text.split_whitespace().next().expect("a key").to_string();
    assert_eq!(key, "0", "{}", thesis.text);
    app.key(Key::Digit0);
    app.frame();
    app.frame();
    let lines = overlay_text(&app);
    assert!(lines[0].starts_with("hydrostatic_tank_thesis"), "{lines:?}");
    assert!(lines.iter().any(|line| line.starts_with("warning: goes unstable")), "{lines:?}");
}
