//! The app and its main loop (after *Game Coding Complete*, chapter 2),
//! the same with a window or headless. One [`App::frame`]:
//!
//! 1. input: the window's events became engine events (the winit runner's
//!    [`InputManager`]; headless, the caller queues them),
//! 2. events: [`FrameBegin`], then [`EventManager::update`] within a time
//!    budget, then [`AppControl`] (quit, pause, step keys),
//! 3. logic: [`World::update`] (every component at its step), then the
//!    game's systems ([`Game::update`]),
//! 4. views: [`Game::draw`] draws the frame through the [`OpenGLSystem`].
//!
//! The loop quits after the frame in which [`AppQuit`] or [`WindowClosed`]
//! is delivered, or when the game says so. It knows no game: what the game
//! adds is its [`Game`] implementation.

use std::time::{Duration, Instant};

use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::WindowId;

mod control;
mod events;

pub use control::{AppControl, ControlKeys};
pub use events::{AppPause, AppQuit, AppStep, FrameBegin, FrameEnd};

use crate::actor::World;
use crate::event::{EventManager, EventReader};
use crate::input::{InputManager, WindowClosed};
use crate::render::{OpenGLSystem, RenderError, WindowSettings};

/// Time per frame the event manager may spend delivering events.
pub const EVENT_BUDGET: Duration = Duration::from_millis(2);

/// What a game adds to the loop: its systems and its views.
pub trait Game {
    /// The game's error; the loop's and the GL system's failures convert into it.
    type Error: From<AppError> + From<RenderError>;

    /// Once, when the OpenGL system exists, before the first frame (the
    /// views make their GL objects here or on first use).
    fn start(&mut self, world: &mut World, events: &mut EventManager, gl: &OpenGLSystem) -> Result<(), Self::Error>;

    /// The logic's systems, after every component's update; `dt` seconds
    /// since the previous frame.
    fn update(&mut self, world: &mut World, events: &mut EventManager, dt: f64) -> Result<Flow, Self::Error>;

    /// The views: upload what changed and draw the frame through `gl`.
    fn draw(&mut self, world: &mut World, events: &mut EventManager, gl: &mut OpenGLSystem) -> Result<(), Self::Error>;

    /// Once, after the last frame of a loop that ended without an error:
    /// the views finish what they write (a recording).
    fn stop(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// Whether the loop goes on after a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    Continue,
    Quit,
}

/// Why the loop could not run.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    #[error("no window system to open a window on: {0}")]
    NoDisplay(winit::error::EventLoopError),
    #[error("the event loop failed: {0}")]
    EventLoop(winit::error::EventLoopError),
    #[error(transparent)]
    Render(#[from] RenderError),
}

/// The world, the event manager, app control and the game: everything a
/// frame runs, whatever it is drawn on.
pub struct App<G: Game> {
    world: World,
    events: EventManager,
    control: AppControl,
    game: G,
    quit: EventReader<AppQuit>,
    closed: EventReader<WindowClosed>,
    budget: Duration,
    frame: u64,
    started: bool,
}

impl<G: Game> App<G> {
    /// An app over `world` (its actors loaded) and `events` (which may
    /// already hold events, say the actors' creation), with app control on `keys`.
    pub fn new(world: World, events: EventManager, keys: ControlKeys, game: G) -> Self {
        Self {
            quit: events.reader(),
            closed: events.reader(),
            world,
            events,
            control: AppControl::new(keys),
            game,
            budget: EVENT_BUDGET,
            frame: 0,
            started: false,
        }
    }

    /// Sets the time each frame may spend delivering events (default [`EVENT_BUDGET`]).
    pub fn set_event_budget(&mut self, budget: Duration) {
        self.budget = budget;
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    pub fn events(&self) -> &EventManager {
        &self.events
    }

    /// The event manager, to queue input (headless) or read events (tests).
    pub fn events_mut(&mut self) -> &mut EventManager {
        &mut self.events
    }

    pub fn game(&self) -> &G {
        &self.game
    }

    /// Frames run so far.
    pub fn frames(&self) -> u64 {
        self.frame
    }

    /// One frame (see the [module docs](self)), `dt` seconds after the
    /// previous one; the first call also starts the game.
    pub fn frame(&mut self, gl: &mut OpenGLSystem, dt: f64) -> Result<Flow, G::Error> {
        if !self.started {
            self.game.start(&mut self.world, &mut self.events, gl)?;
            self.started = true;
        }
        self.events.queue(FrameBegin { frame: self.frame, dt });
        self.events.update(self.budget);
        self.control.run(&mut self.events);
        if self.quit.read(&self.events).count() + self.closed.read(&self.events).count() > 0 {
            return Ok(Flow::Quit);
        }
        self.world.update(dt, &mut self.events);
        let flow = self.game.update(&mut self.world, &mut self.events, dt)?;
        self.game.draw(&mut self.world, &mut self.events, gl)?;
        self.events.queue(FrameEnd { frame: self.frame });
        self.frame += 1;
        Ok(flow)
    }

    /// Ends the run: the game's [`Game::stop`] (the window loop calls it
    /// when it ends without an error; a headless run's owner, when done).
    pub fn stop(&mut self) -> Result<(), G::Error> {
        self.game.stop()
    }

    /// Runs frames on a headless `gl`, each `dt` seconds long, until the
    /// game or a quit event ends the loop or `frames` frames ran; returns
    /// how many ran.
    pub fn run_headless(&mut self, gl: &mut OpenGLSystem, frames: u64, dt: f64) -> Result<u64, G::Error> {
        let start = self.frame;
        while self.frame - start < frames {
            if self.frame(gl, dt)? == Flow::Quit {
                break;
            }
        }
        Ok(self.frame - start)
    }

    /// Opens a window and runs frames in it until the game, the user (quit
    /// key, close button) or an error ends the loop. Fails with
    /// [`AppError::NoDisplay`] where there is no window system (no
    /// `DISPLAY`). One event loop may exist per process, on the main thread,
    /// so this runs from `main`, not from tests (they use [`App::run_headless`]).
    pub fn run_window(self, settings: WindowSettings) -> Result<(), G::Error> {
        let event_loop = EventLoop::new().map_err(AppError::NoDisplay)?;
        event_loop.set_control_flow(ControlFlow::Poll);
        let mut runner =
            Runner { app: self, gl: None, input: InputManager::default(), settings, last_frame: None, error: None };
        let result = event_loop.run_app(&mut runner);
        match runner.error.take() {
            Some(error) => Err(error),
            None => {
                result.map_err(|e| G::Error::from(AppError::EventLoop(e)))?;
                runner.app.stop()
            }
        }
    }
}

/// The window loop's state between winit callbacks. Fields drop in order:
/// the app (the views' GL objects) before the GL system whose context they live in.
struct Runner<G: Game> {
    app: App<G>,
    gl: Option<OpenGLSystem>,
    input: InputManager,
    settings: WindowSettings,
    last_frame: Option<Instant>,
    error: Option<G::Error>,
}

impl<G: Game> Runner<G> {
    fn fail(&mut self, event_loop: &ActiveEventLoop, error: G::Error) {
        self.error = Some(error);
        event_loop.exit();
    }

    fn run_frame(&mut self, event_loop: &ActiveEventLoop) {
        let Some(gl) = &mut self.gl else { return };
        let now = Instant::now();
        let dt = self.last_frame.map_or(0.0, |last| (now - last).as_secs_f64());
        self.last_frame = Some(now);
        match self.app.frame(gl, dt) {
            Ok(Flow::Continue) => {}
            Ok(Flow::Quit) => event_loop.exit(),
            Err(error) => self.fail(event_loop, error),
        }
    }
}

impl<G: Game> ApplicationHandler for Runner<G> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gl.is_some() {
            return;
        }
        match OpenGLSystem::window(event_loop, &self.settings) {
            Ok(gl) => self.gl = Some(gl),
            Err(error) => self.fail(event_loop, AppError::from(error).into()),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        self.input.handle(&event, self.app.events_mut());
        match event {
            WindowEvent::Resized(size) => {
                if let Some(gl) = &mut self.gl
                    && let Err(error) = gl.resize(size.width, size.height)
                {
                    self.fail(event_loop, AppError::from(error).into());
                }
            }
            WindowEvent::RedrawRequested => self.run_frame(event_loop),
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(window) = self.gl.as_ref().and_then(OpenGLSystem::window_handle) {
            window.request_redraw();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::{ButtonState, Key, KeyInput};
    use std::sync::{Arc, Mutex};

    /// What the loop called, in order.
    type Log = Arc<Mutex<Vec<String>>>;

    /// A component that logs its updates and the frames it saw begin.
    struct Ticker {
        log: Log,
        frames: EventReader<FrameBegin>,
    }

    impl crate::actor::Component for Ticker {
        fn update(&mut self, _dt: f64, events: &mut EventManager) {
            let frames: Vec<u64> = self.frames.read(events).map(|f| f.frame).collect();
            self.log.lock().unwrap().push(format!("component {frames:?}"));
        }
    }

    /// A game that logs its systems and views and quits after `frames`.
    struct Recorder {
        log: Log,
        frames: u64,
    }

    impl Game for Recorder {
        type Error = AppError;

        fn start(&mut self, _: &mut World, _: &mut EventManager, gl: &OpenGLSystem) -> Result<(), AppError> {
            self.log.lock().unwrap().push(format!("start {:?}", gl.size()));
            Ok(())
        }

        fn update(&mut self, _: &mut World, _: &mut EventManager, dt: f64) -> Result<Flow, AppError> {
            self.log.lock().unwrap().push(format!("update {dt}"));
            self.frames -= 1;
            Ok(if self.frames == 0 { Flow::Quit } else { Flow::Continue })
        }

        fn draw(&mut self, _: &mut World, _: &mut EventManager, gl: &mut OpenGLSystem) -> Result<(), AppError> {
            self.log.lock().unwrap().push("draw".into());
            gl.draw_pass([0.0; 4], (glam::Mat4::IDENTITY, glam::Mat4::IDENTITY), &[])?;
            Ok(())
        }
    }

    fn app(frames: u64) -> (App<Recorder>, Log) {
        let log = Log::default();
        let mut world = World::new();
        let ticker = Ticker { log: log.clone(), frames: EventReader::default() };
        world.spawn(crate::actor::Actor::new("ticker".into(), "t.ron".into()), vec![("Ticker", Box::new(ticker))]);
        let mut app =
            App::new(world, EventManager::new(), ControlKeys::default(), Recorder { log: log.clone(), frames });
        // every queued event in its frame, however busy the machine
        app.set_event_budget(Duration::MAX);
        (app, log)
    }

    #[test]
    fn a_frame_runs_events_then_components_then_systems_then_views() {
        let (mut app, log) = app(2);
        let mut gl = OpenGLSystem::headless(4, 4).expect("a headless EGL context (Mesa)");
        assert_eq!(app.run_headless(&mut gl, 10, 0.25).expect("frames run"), 2, "the game quit after two");
        assert_eq!(
            *log.lock().unwrap(),
            ["start (4, 4)", "component [0]", "update 0.25", "draw", "component [1]", "update 0.25", "draw"]
        );
    }

    #[test]
    fn the_quit_key_ends_the_loop_before_the_next_frames_logic() {
        let (mut app, log) = app(100);
        let mut gl = OpenGLSystem::headless(4, 4).expect("a headless EGL context (Mesa)");
        app.events_mut().queue(KeyInput { key: Key::Escape, state: ButtonState::Pressed });
        assert_eq!(app.run_headless(&mut gl, 10, 0.1).expect("frames run"), 1, "quit is delivered in frame 2");
        assert_eq!(log.lock().unwrap().iter().filter(|line| *line == "draw").count(), 1);
    }
}
