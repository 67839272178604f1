//! Input state rebuilt from input events: what is held, what went down, how
//! far the mouse dragged. Systems read intent from it and never poll a window.

use std::collections::{HashMap, HashSet};

use glam::Vec2;

use super::{ButtonState, Key, MouseButton};
use super::{KeyInput, MouseButtonInput, MouseMoved, MouseScrolled};
use crate::event::{EventManager, EventReader};

/// Follows [`KeyInput`], [`MouseButtonInput`], [`MouseMoved`] and
/// [`MouseScrolled`] events through its own readers. Call
/// [`update`](Self::update) once per frame, after the event manager's update;
/// the per-frame values (pressed keys, drags, scroll) then describe the
/// events delivered since the previous call.
///
/// Each event type has its own reader, so the order between, say, a button
/// press and a mouse move of the same frame is not known: a move counts as a
/// drag with a button if that button was down at any time during the frame.
pub struct InputState {
    key_input: EventReader<KeyInput>,
    button_input: EventReader<MouseButtonInput>,
    mouse_moved: EventReader<MouseMoved>,
    mouse_scrolled: EventReader<MouseScrolled>,
    held_keys: HashSet<Key>,
    held_buttons: HashSet<MouseButton>,
    pressed_keys: HashSet<Key>,
    drags: HashMap<MouseButton, Vec2>,
    scroll: f32,
}

impl Default for InputState {
    /// Nothing held; the first update reads every input event the manager
    /// still retains.
    fn default() -> Self {
        Self {
            key_input: EventReader::default(),
            button_input: EventReader::default(),
            mouse_moved: EventReader::default(),
            mouse_scrolled: EventReader::default(),
            held_keys: HashSet::new(),
            held_buttons: HashSet::new(),
            pressed_keys: HashSet::new(),
            drags: HashMap::new(),
            scroll: 0.0,
        }
    }
}

impl InputState {
    /// Reads the input events delivered since the last call.
    pub fn update(&mut self, events: &EventManager) {
        self.pressed_keys.clear();
        for input in self.key_input.read(events) {
            match input.state {
                ButtonState::Pressed => {
                    self.held_keys.insert(input.key);
                    self.pressed_keys.insert(input.key);
                }
                ButtonState::Released => {
                    self.held_keys.remove(&input.key);
                }
            }
        }

        let mut down_this_frame = self.held_buttons.clone();
        for input in self.button_input.read(events) {
            match input.state {
                ButtonState::Pressed => {
                    self.held_buttons.insert(input.button);
                    down_this_frame.insert(input.button);
                }
                ButtonState::Released => {
                    self.held_buttons.remove(&input.button);
                }
            }
        }
        let moved: Vec2 = self.mouse_moved.read(events).map(|moved| moved.delta).sum();
        self.drags = down_this_frame.into_iter().map(|button| (button, moved)).collect();

        self.scroll = self.mouse_scrolled.read(events).map(|scrolled| scrolled.delta).sum();
    }

    /// Whether the key is down after this frame's events.
    pub fn is_held(&self, key: Key) -> bool {
        self.held_keys.contains(&key)
    }

    /// Whether the key went down during this frame.
    pub fn was_pressed(&self, key: Key) -> bool {
        self.pressed_keys.contains(&key)
    }

    /// How far (pixels, y down) the mouse moved this frame while `button` was down.
    pub fn drag(&self, button: MouseButton) -> Vec2 {
        self.drags.get(&button).copied().unwrap_or(Vec2::ZERO)
    }

    /// How far the wheel turned this frame (lines; positive away from the user).
    pub fn scroll(&self) -> f32 {
        self.scroll
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    fn frame(events: &mut EventManager, input: &mut InputState) {
        events.update(Duration::MAX);
        input.update(events);
    }

    #[test]
    fn keys_are_held_until_released_and_pressed_for_one_frame() {
        let mut events = EventManager::new();
        let mut input = InputState::default();
        events.queue(KeyInput { key: Key::W, state: ButtonState::Pressed });
        frame(&mut events, &mut input);
        assert!(input.is_held(Key::W) && input.was_pressed(Key::W));
        frame(&mut events, &mut input);
        assert!(input.is_held(Key::W) && !input.was_pressed(Key::W));
        events.queue(KeyInput { key: Key::W, state: ButtonState::Released });
        frame(&mut events, &mut input);
        assert!(!input.is_held(Key::W));
    }

    #[test]
    fn moves_count_as_drags_of_buttons_down_during_the_frame() {
        let mut events = EventManager::new();
        let mut input = InputState::default();
        let moved = |x: f32| MouseMoved { position: Vec2::ZERO, delta: Vec2::new(x, 0.0) };
        events.queue(moved(3.0));
        frame(&mut events, &mut input);
        assert_eq!(input.drag(MouseButton::Left), Vec2::ZERO);

        events.queue(MouseButtonInput { button: MouseButton::Left, state: ButtonState::Pressed, position: Vec2::ZERO });
        events.queue(moved(2.0));
        events.queue(moved(5.0));
        events.queue(MouseButtonInput {
            button: MouseButton::Left,
            state: ButtonState::Released,
            position: Vec2::ZERO,
        });
        events.queue(MouseScrolled { delta: 1.5 });
        frame(&mut events, &mut input);
        assert_eq!(input.drag(MouseButton::Left), Vec2::new(7.0, 0.0));
        assert_eq!(input.drag(MouseButton::Right), Vec2::ZERO);
        assert_eq!(input.scroll(), 1.5);

        frame(&mut events, &mut input);
        assert_eq!(input.drag(MouseButton::Left), Vec2::ZERO);
        assert_eq!(input.scroll(), 0.0);
    }
}
