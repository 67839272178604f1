//! The app's own events: frames, quit, pause and single steps (the game
//! defines its events the same way, as plain types).

/// A frame starts; `dt` is the time (seconds) since the previous one began.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameBegin {
    pub frame: u64,
    pub dt: f64,
}

/// A frame ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameEnd {
    pub frame: u64,
}

/// The app should quit at the end of this frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AppQuit;

/// The simulation is now paused (`true`) or running (`false`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AppPause {
    pub paused: bool,
}

/// While paused, advance the simulation by one frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AppStep;
