//! Input: its vocabulary (keys, mouse buttons), the events of the window
//! system, the [`InputManager`] that turns winit's window events into them,
//! and [`InputState`], which turns them into what is held and dragged.

mod button;
mod events;
mod key;
mod manager;
mod state;

pub use button::{ButtonState, MouseButton};
pub use events::{KeyInput, MouseButtonInput, MouseMoved, MouseScrolled, WindowClosed, WindowResized};
pub use key::Key;
pub use manager::{InputManager, key_from_winit};
pub use state::InputState;
