//! The app-control system: turns key presses into [`AppQuit`], [`AppPause`]
//! and [`AppStep`] events, with configurable keys.

use serde::Deserialize;

use super::{AppPause, AppQuit, AppStep};
use crate::actor::{Component, KeyBinding};
use crate::event::{EventManager, EventReader};
use crate::input::{ButtonState, Key, KeyInput};

/// Which keys control the app.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControlKeys {
    /// Queues [`AppQuit`] (default Escape).
    pub quit: Key,
    /// Toggles the pause: queues [`AppPause`] with the new state (default Space).
    pub pause: Key,
    /// While paused, queues [`AppStep`] (default N).
    pub step: Key,
}

impl Default for ControlKeys {
    fn default() -> Self {
        Self { quit: Key::Escape, pause: Key::Space, step: Key::N }
    }
}

/// The keys as a component of an actor file (`AppControls(quit: Escape, ...)`),
/// so the factory checks them against every other binding.
impl Component for ControlKeys {
    fn key_bindings(&self) -> Vec<KeyBinding> {
        vec![
            KeyBinding { field: &["quit"], key: self.quit },
            KeyBinding { field: &["pause"], key: self.pause },
            KeyBinding { field: &["step"], key: self.step },
        ]
    }
}

/// Watches key presses and queues app events; they are delivered at the
/// event manager's next update. It follows [`AppPause`] events from any
/// sender, so its toggle always starts from the current state, and a
/// [`ControlKeys`] event (an edited actor file) rebinds its keys.
pub struct AppControl {
    keys: ControlKeys,
    paused: bool,
    key_input: EventReader<KeyInput>,
    pause_changes: EventReader<AppPause>,
    key_changes: EventReader<ControlKeys>,
}

impl AppControl {
    /// Running (not paused); the first run reads every key press the
    /// manager still retains.
    pub fn new(keys: ControlKeys) -> Self {
        Self {
            keys,
            paused: false,
            key_input: EventReader::default(),
            pause_changes: EventReader::default(),
            key_changes: EventReader::default(),
        }
    }

    /// Whether the app is paused, as of the last run.
    pub fn is_paused(&self) -> bool {
        self.paused
    }

    /// Handles the events delivered since the last run, once per frame.
    pub fn run(&mut self, events: &mut EventManager) {
        if let Some(keys) = self.key_changes.read(events).last() {
            self.keys = *keys;
        }
        if let Some(change) = self.pause_changes.read(events).last() {
            self.paused = change.paused;
        }
        let pressed: Vec<Key> = self
            .key_input
            .read(events)
            .filter(|input| input.state == ButtonState::Pressed)
            .map(|input| input.key)
            .collect();
        for key in pressed {
            if key == self.keys.quit {
                events.queue(AppQuit);
            } else if key == self.keys.pause {
                self.paused = !self.paused;
                events.queue(AppPause { paused: self.paused });
            } else if key == self.keys.step && self.paused {
                events.queue(AppStep);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    fn press(events: &mut EventManager, key: Key) {
        events.queue(KeyInput { key, state: ButtonState::Pressed });
    }

    /// Delivers the queued events, runs the system, delivers what it queued.
    fn frame(control: &mut AppControl, events: &mut EventManager) {
        events.update(Duration::MAX);
        control.run(events);
        events.update(Duration::MAX);
    }

    #[test]
    fn quit_key_queues_app_quit() {
        let (mut control, mut events) = (AppControl::new(ControlKeys::default()), EventManager::new());
        let mut quits = events.reader::<AppQuit>();
        press(&mut events, Key::Escape);
        events.queue(KeyInput { key: Key::Escape, state: ButtonState::Released });
        events.update(Duration::MAX);
        control.run(&mut events);
        assert_eq!(quits.read(&events).count(), 0, "queued, not yet delivered");
        events.update(Duration::MAX);
        assert_eq!(quits.read(&events).count(), 1);
    }

    #[test]
    fn pause_key_toggles_and_step_works_only_while_paused() {
        let (mut control, mut events) = (AppControl::new(ControlKeys::default()), EventManager::new());
        let (mut pauses, mut steps) = (events.reader::<AppPause>(), events.reader::<AppStep>());
        press(&mut events, Key::N);
        press(&mut events, Key::Space);
        press(&mut events, Key::N);
        frame(&mut control, &mut events);
        assert!(control.is_paused());
        assert_eq!(steps.read(&events).count(), 1);
        assert_eq!(pauses.read(&events).copied().collect::<Vec<_>>(), [AppPause { paused: true }]);
        press(&mut events, Key::Space);
        frame(&mut control, &mut events);
        assert!(!control.is_paused());
        assert_eq!(pauses.read(&events).copied().collect::<Vec<_>>(), [AppPause { paused: false }]);
        press(&mut events, Key::N);
        frame(&mut control, &mut events);
        assert_eq!(steps.read(&events).count(), 0);
    }

    #[test]
    fn toggle_follows_pauses_sent_by_others() {
        let (mut control, mut events) = (AppControl::new(ControlKeys::default()), EventManager::new());
        events.trigger(AppPause { paused: true });
        press(&mut events, Key::Space);
        let mut pauses = events.reader::<AppPause>();
        frame(&mut control, &mut events);
        assert_eq!(pauses.read(&events).copied().collect::<Vec<_>>(), [AppPause { paused: false }]);
    }

    #[test]
    fn keys_are_configurable_in_ron() {
        let keys: ControlKeys =
            crate::data::parse_ron(std::path::Path::new("k.ron"), "(quit: Q)").expect("valid control keys");
        assert_eq!(keys, ControlKeys { quit: Key::Q, ..ControlKeys::default() });
        let (mut control, mut events) = (AppControl::new(keys), EventManager::new());
        let mut quits = events.reader::<AppQuit>();
        press(&mut events, Key::Escape);
        frame(&mut control, &mut events);
        assert_eq!(quits.read(&events).count(), 0);
        press(&mut events, Key::Q);
        frame(&mut control, &mut events);
        assert_eq!(quits.read(&events).count(), 1);
        // rebound by an event, as live editing does
        events.queue(ControlKeys { quit: Key::X, ..keys });
        press(&mut events, Key::Q);
        press(&mut events, Key::X);
        frame(&mut control, &mut events);
        assert_eq!(quits.read(&events).count(), 1, "only X quits now");
    }
}
