//! The main loop of a windowed app (after *Game Coding Complete*, chapter 2):
//! winit events -> [`InputManager`] -> queued engine events ->
//! [`EventManager::update`] within a time budget -> [`AppControl`] -> the
//! game's [`AppLogic::frame`] (simulate, draw, swap) -> next frame.
//!
//! The loop quits after the frame in which [`AppQuit`] or [`WindowClosed`]
//! is delivered, or when the logic says so. One event loop may exist per
//! process, on the main thread, so this runs from `main`, not from tests.

use std::time::{Duration, Instant};

use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::WindowId;

mod control;
mod events;

pub use control::{AppControl, ControlKeys};
pub use events::{AppPause, AppQuit, AppStep, FrameBegin, FrameEnd};

use crate::event::{EventManager, EventReader};
use crate::input::{InputManager, WindowClosed};
use crate::render::{AppWindow, RenderError, WindowSettings};

/// Time per frame the event manager may spend delivering events.
pub const EVENT_BUDGET: Duration = Duration::from_millis(2);

/// What the app does once it has a window; the game implements it.
pub trait AppLogic {
    /// The game's error; the loop's own failures convert into it.
    type Error: From<AppError>;

    /// Called once, when the window and its GL display exist.
    fn start(&mut self, window: &AppWindow, events: &mut EventManager) -> Result<(), Self::Error>;

    /// One frame, after this frame's events were delivered: advance the
    /// logic by `dt` seconds, draw into `window.display()` and swap.
    fn frame(&mut self, window: &AppWindow, events: &mut EventManager, dt: f64) -> Result<Flow, Self::Error>;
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
    Window(#[from] RenderError),
}

/// Opens the window and runs `logic` until it, the user (quit key, close
/// button) or an error ends the loop. Fails with [`AppError::NoDisplay`]
/// where there is no window system (no `DISPLAY`).
pub fn run_app<L: AppLogic>(settings: WindowSettings, keys: ControlKeys, logic: L) -> Result<(), L::Error> {
    let event_loop = EventLoop::new().map_err(AppError::NoDisplay)?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let events = EventManager::new();
    let mut runner = Runner {
        logic,
        quit: events.reader(),
        closed: events.reader(),
        events,
        input: InputManager::default(),
        control: AppControl::new(keys),
        settings,
        window: None,
        last_frame: None,
        frame: 0,
        error: None,
    };
    let result = event_loop.run_app(&mut runner);
    match runner.error.take() {
        Some(error) => Err(error),
        None => result.map_err(|e| AppError::EventLoop(e).into()),
    }
}

/// The loop's state between winit callbacks. Fields drop in order: the
/// logic's GL objects before the window that owns their context.
struct Runner<L: AppLogic> {
    logic: L,
    window: Option<AppWindow>,
    events: EventManager,
    input: InputManager,
    control: AppControl,
    quit: EventReader<AppQuit>,
    closed: EventReader<WindowClosed>,
    settings: WindowSettings,
    last_frame: Option<Instant>,
    frame: u64,
    error: Option<L::Error>,
}

impl<L: AppLogic> Runner<L> {
    fn fail(&mut self, event_loop: &ActiveEventLoop, error: L::Error) {
        self.error = Some(error);
        event_loop.exit();
    }

    fn run_frame(&mut self, event_loop: &ActiveEventLoop) {
        let Some(window) = &self.window else { return };
        let now = Instant::now();
        let dt = self.last_frame.map_or(0.0, |last| (now - last).as_secs_f64());
        self.last_frame = Some(now);
        self.events.queue(FrameBegin { frame: self.frame, dt });
        self.events.update(EVENT_BUDGET);
        self.control.run(&mut self.events);
        let asked_to_quit = self.quit.read(&self.events).count() + self.closed.read(&self.events).count() > 0;
        if asked_to_quit {
            event_loop.exit();
            return;
        }
        match self.logic.frame(window, &mut self.events, dt) {
            Ok(Flow::Continue) => {}
            Ok(Flow::Quit) => event_loop.exit(),
            Err(error) => return self.fail(event_loop, error),
        }
        self.events.queue(FrameEnd { frame: self.frame });
        self.frame += 1;
    }
}

impl<L: AppLogic> ApplicationHandler for Runner<L> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        let window = match AppWindow::open(event_loop, &self.settings) {
            Ok(window) => window,
            Err(error) => return self.fail(event_loop, AppError::from(error).into()),
        };
        if let Err(error) = self.logic.start(&window, &mut self.events) {
            return self.fail(event_loop, error);
        }
        self.window = Some(window);
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        self.input.handle(&event, &mut self.events);
        match event {
            WindowEvent::Resized(size) => {
                if let Some(window) = &self.window {
                    window.resize(size.width, size.height);
                }
            }
            WindowEvent::RedrawRequested => self.run_frame(event_loop),
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(window) = &self.window {
            window.window().request_redraw();
        }
    }
}
