//! Input vocabulary (keys, mouse buttons) and [`InputState`], which turns
//! input events into what is held and dragged. Nothing here talks to a
//! window: the window code queues input events, systems read them.

mod button;
mod key;
mod state;

pub use button::{ButtonState, MouseButton};
pub use key::Key;
pub use state::InputState;
