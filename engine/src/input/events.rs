//! The events of the window system, as the input manager queues them: keys,
//! mouse, and the window's size and close button.
//!
//! Positions and deltas are in window pixels, x to the right, y down.

use glam::Vec2;

use super::{ButtonState, Key, MouseButton};

/// The window's drawable area changed size (pixels).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WindowResized {
    pub width: u32,
    pub height: u32,
}

/// The user asked to close the window.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WindowClosed;

/// A key went down or up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KeyInput {
    pub key: Key,
    pub state: ButtonState,
}

/// A mouse button went down or up at `position`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MouseButtonInput {
    pub button: MouseButton,
    pub state: ButtonState,
    pub position: Vec2,
}

/// The cursor moved to `position`, by `delta` since the previous move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MouseMoved {
    pub position: Vec2,
    pub delta: Vec2,
}

/// The wheel turned by `delta` lines (positive: away from the user).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MouseScrolled {
    pub delta: f32,
}
