//! The input manager: turns winit's window events into the engine's input
//! and window events, queued on the [`EventManager`]. Nothing else in the
//! engine sees winit's types; the camera and the app control read events.

use glam::Vec2;
use winit::event::{ElementState, MouseScrollDelta, WindowEvent};
use winit::keyboard::{KeyCode, PhysicalKey};

use super::{
    ButtonState, Key, KeyInput, MouseButton, MouseButtonInput, MouseMoved, MouseScrolled, WindowClosed, WindowResized,
};
use crate::event::EventManager;

/// Pixels of a touchpad's pixel-precise scroll that count as one wheel line.
const PIXELS_PER_LINE: f32 = 20.0;

/// Remembers the cursor position, to send moves with their delta.
#[derive(Debug, Default)]
pub struct InputManager {
    cursor: Option<Vec2>,
}

impl InputManager {
    /// Queues the engine event for a winit window event, if it has one:
    /// keys (not auto-repeats) as [`KeyInput`], mouse buttons, moves and the
    /// wheel, [`WindowResized`] and [`WindowClosed`]. Keys the engine has no
    /// name for are dropped.
    pub fn handle(&mut self, event: &WindowEvent, events: &mut EventManager) {
        match event {
            WindowEvent::KeyboardInput { event, .. } if !event.repeat => {
                if let PhysicalKey::Code(code) = event.physical_key
                    && let Some(key) = key_from_winit(code)
                {
                    events.queue(KeyInput { key, state: button_state(event.state) });
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                if let Some(button) = mouse_button_from_winit(*button) {
                    let position = self.cursor.unwrap_or(Vec2::ZERO);
                    events.queue(MouseButtonInput { button, state: button_state(*state), position });
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                let position = Vec2::new(position.x as f32, position.y as f32);
                let delta = self.cursor.map_or(Vec2::ZERO, |previous| position - previous);
                self.cursor = Some(position);
                events.queue(MouseMoved { position, delta });
            }
            WindowEvent::CursorLeft { .. } => self.cursor = None,
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => *y,
                    MouseScrollDelta::PixelDelta(pixels) => pixels.y as f32 / PIXELS_PER_LINE,
                };
                events.queue(MouseScrolled { delta: lines });
            }
            WindowEvent::Resized(size) => events.queue(WindowResized { width: size.width, height: size.height }),
            WindowEvent::CloseRequested => events.queue(WindowClosed),
            _ => {}
        }
    }
}

fn button_state(state: ElementState) -> ButtonState {
    match state {
        ElementState::Pressed => ButtonState::Pressed,
        ElementState::Released => ButtonState::Released,
    }
}

fn mouse_button_from_winit(button: winit::event::MouseButton) -> Option<MouseButton> {
    use winit::event::MouseButton as W;
    Some(match button {
        W::Left => MouseButton::Left,
        W::Right => MouseButton::Right,
        W::Middle => MouseButton::Middle,
        W::Back => MouseButton::Back,
        W::Forward => MouseButton::Forward,
        W::Other(_) => return None,
    })
}

/// The engine's name for a physical key (US layout position), if it has one.
pub fn key_from_winit(code: KeyCode) -> Option<Key> {
    use KeyCode as C;
    Some(match code {
        C::KeyA => Key::A,
        C::KeyB => Key::B,
        C::KeyC => Key::C,
        C::KeyD => Key::D,
        C::KeyE => Key::E,
        C::KeyF => Key::F,
        C::KeyG => Key::G,
        C::KeyH => Key::H,
        C::KeyI => Key::I,
        C::KeyJ => Key::J,
        C::KeyK => Key::K,
        C::KeyL => Key::L,
        C::KeyM => Key::M,
        C::KeyN => Key::N,
        C::KeyO => Key::O,
        C::KeyP => Key::P,
        C::KeyQ => Key::Q,
        C::KeyR => Key::R,
        C::KeyS => Key::S,
        C::KeyT => Key::T,
        C::KeyU => Key::U,
        C::KeyV => Key::V,
        C::KeyW => Key::W,
        C::KeyX => Key::X,
        C::KeyY => Key::Y,
        C::KeyZ => Key::Z,
        C::Digit0 => Key::Digit0,
        C::Digit1 => Key::Digit1,
        C::Digit2 => Key::Digit2,
        C::Digit3 => Key::Digit3,
        C::Digit4 => Key::Digit4,
        C::Digit5 => Key::Digit5,
        C::Digit6 => Key::Digit6,
        C::Digit7 => Key::Digit7,
        C::Digit8 => Key::Digit8,
        C::Digit9 => Key::Digit9,
        C::Space => Key::Space,
        C::Backspace => Key::Backspace,
        C::Enter => Key::Enter,
        C::Escape => Key::Escape,
        C::Tab => Key::Tab,
        C::ArrowUp => Key::ArrowUp,
        C::ArrowDown => Key::ArrowDown,
        C::ArrowLeft => Key::ArrowLeft,
        C::ArrowRight => Key::ArrowRight,
        C::Insert => Key::Insert,
        C::Delete => Key::Delete,
        C::Home => Key::Home,
        C::End => Key::End,
        C::PageUp => Key::PageUp,
        C::PageDown => Key::PageDown,
        C::Minus => Key::Minus,
        C::Equal => Key::Equal,
        C::Comma => Key::Comma,
        C::Period => Key::Period,
        C::Slash => Key::Slash,
        C::F1 => Key::F1,
        C::F2 => Key::F2,
        C::F3 => Key::F3,
        C::F4 => Key::F4,
        C::F5 => Key::F5,
        C::F6 => Key::F6,
        C::F7 => Key::F7,
        C::F8 => Key::F8,
        C::F9 => Key::F9,
        C::F10 => Key::F10,
        C::F11 => Key::F11,
        C::F12 => Key::F12,
        C::ShiftLeft => Key::ShiftLeft,
        C::ShiftRight => Key::ShiftRight,
        C::ControlLeft => Key::ControlLeft,
        C::ControlRight => Key::ControlRight,
        C::AltLeft => Key::AltLeft,
        C::AltRight => Key::AltRight,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::event::EventReader;
    use std::collections::HashSet;
    use std::time::Duration;
    use winit::dpi::{PhysicalPosition, PhysicalSize};
    use winit::event::{DeviceId, TouchPhase};

    #[test]
    fn keys_map_by_position_and_unnamed_keys_are_dropped() {
        assert_eq!(key_from_winit(KeyCode::KeyW), Some(Key::W));
        assert_eq!(key_from_winit(KeyCode::Digit1), Some(Key::Digit1));
        assert_eq!(key_from_winit(KeyCode::Space), Some(Key::Space));
        assert_eq!(key_from_winit(KeyCode::Backspace), Some(Key::Backspace));
        assert_eq!(key_from_winit(KeyCode::Escape), Some(Key::Escape));
        assert_eq!(key_from_winit(KeyCode::F12), Some(Key::F12));
        assert_eq!(key_from_winit(KeyCode::NumLock), None);
        assert_eq!(key_from_winit(KeyCode::MediaPlayPause), None);
    }

    #[test]
    fn no_two_winit_keys_share_an_engine_key() {
        use KeyCode as C;
        let codes = [
            C::KeyA,
            C::KeyB,
            C::KeyC,
            C::KeyD,
            C::KeyE,
            C::KeyF,
            C::KeyG,
            C::KeyH,
            C::KeyI,
            C::KeyJ,
            C::KeyK,
            C::KeyL,
            C::KeyM,
            C::KeyN,
            C::KeyO,
            C::KeyP,
            C::KeyQ,
            C::KeyR,
            C::KeyS,
            C::KeyT,
            C::KeyU,
            C::KeyV,
            C::KeyW,
            C::KeyX,
            C::KeyY,
            C::KeyZ,
            C::Digit0,
            C::Digit1,
            C::Digit2,
            C::Digit3,
            C::Digit4,
            C::Digit5,
            C::Digit6,
            C::Digit7,
            C::Digit8,
            C::Digit9,
            C::Space,
            C::Backspace,
            C::Enter,
            C::Escape,
            C::Tab,
        ];
        let mapped: HashSet<Key> = codes.iter().filter_map(|&code| key_from_winit(code)).collect();
        assert_eq!(mapped.len(), codes.len(), "every letter, digit and control key maps, each to its own key");
    }

    fn deliver<T: crate::event::Event + Copy>(events: &mut EventManager, reader: &mut EventReader<T>) -> Vec<T> {
        events.update(Duration::MAX);
        reader.read(events).copied().collect()
    }

    #[test]
    fn cursor_moves_carry_the_delta_from_the_previous_position() {
        let (mut input, mut events) = (InputManager::default(), EventManager::new());
        let mut moves = events.reader::<MouseMoved>();
        let device_id = DeviceId::dummy();
        for (x, y) in [(10.0, 20.0), (15.0, 18.0)] {
            input.handle(&WindowEvent::CursorMoved { device_id, position: PhysicalPosition::new(x, y) }, &mut events);
        }
        let seen = deliver(&mut events, &mut moves);
        assert_eq!(seen[0], MouseMoved { position: Vec2::new(10.0, 20.0), delta: Vec2::ZERO });
        assert_eq!(seen[1], MouseMoved { position: Vec2::new(15.0, 18.0), delta: Vec2::new(5.0, -2.0) });
    }

    #[test]
    fn buttons_wheel_resize_and_close_become_engine_events() {
        let (mut input, mut events) = (InputManager::default(), EventManager::new());
        let (mut buttons, mut scrolls) = (events.reader::<MouseButtonInput>(), events.reader::<MouseScrolled>());
        let (mut resizes, mut closes) = (events.reader::<WindowResized>(), events.reader::<WindowClosed>());
        let device_id = DeviceId::dummy();
        let button = winit::event::MouseButton::Right;
        input.handle(&WindowEvent::MouseInput { device_id, state: ElementState::Pressed, button }, &mut events);
        let wheel = |delta| WindowEvent::MouseWheel { device_id, delta, phase: TouchPhase::Moved };
        input.handle(&wheel(MouseScrollDelta::LineDelta(0.0, 2.0)), &mut events);
        input.handle(&wheel(MouseScrollDelta::PixelDelta(PhysicalPosition::new(0.0, -40.0))), &mut events);
        input.handle(&WindowEvent::Resized(PhysicalSize::new(640, 480)), &mut events);
        input.handle(&WindowEvent::CloseRequested, &mut events);
        events.update(Duration::MAX);
        let pressed =
            MouseButtonInput { button: MouseButton::Right, state: ButtonState::Pressed, position: Vec2::ZERO };
        assert_eq!(buttons.read(&events).copied().collect::<Vec<_>>(), [pressed]);
        let lines: Vec<f32> = scrolls.read(&events).map(|s| s.delta).collect();
        assert_eq!(lines, [2.0, -2.0]);
        assert_eq!(resizes.read(&events).copied().collect::<Vec<_>>(), [WindowResized { width: 640, height: 480 }]);
        assert_eq!(closes.read(&events).count(), 1);
    }
}
