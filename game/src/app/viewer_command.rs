//! The viewer's own keys (beside the engine's quit/pause/step and the
//! camera's): reset the scene, switch scenes, cycle the colour field, show
//! or hide the info line and the walls.

use engine::input::Key;

/// What a viewer key asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViewerCommand {
    /// Backspace: restart the current scene from its initial state.
    ResetScene,
    /// 1-9: the n-th scene of `data/scenes/` (0-based here), sorted by file name.
    SwitchScene(usize),
    /// C: colour by the next field (speed, density, pressure).
    CycleColorField,
    /// F: show or hide the frame statistics in the title.
    ToggleInfo,
    /// B: show or hide the boundary particles (walls and obstacles).
    ToggleBoundary,
}

impl ViewerCommand {
    /// The command a key press means, if any.
    pub fn for_key(key: Key) -> Option<Self> {
        let digits =
            [Key::Digit1, Key::Digit2, Key::Digit3, Key::Digit4, Key::Digit5, Key::Digit6, Key::Digit7, Key::Digit8];
        match key {
            Key::Backspace => Some(Self::ResetScene),
            Key::C => Some(Self::CycleColorField),
            Key::F => Some(Self::ToggleInfo),
            Key::B => Some(Self::ToggleBoundary),
            Key::Digit9 => Some(Self::SwitchScene(8)),
            _ => digits.iter().position(|&digit| digit == key).map(Self::SwitchScene),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_map_to_commands() {
        assert_eq!(ViewerCommand::for_key(Key::Backspace), Some(ViewerCommand::ResetScene));
        assert_eq!(ViewerCommand::for_key(Key::Digit1), Some(ViewerCommand::SwitchScene(0)));
        assert_eq!(ViewerCommand::for_key(Key::Digit5), Some(ViewerCommand::SwitchScene(4)));
        assert_eq!(ViewerCommand::for_key(Key::Digit9), Some(ViewerCommand::SwitchScene(8)));
        assert_eq!(ViewerCommand::for_key(Key::C), Some(ViewerCommand::CycleColorField));
        assert_eq!(ViewerCommand::for_key(Key::F), Some(ViewerCommand::ToggleInfo));
        assert_eq!(ViewerCommand::for_key(Key::B), Some(ViewerCommand::ToggleBoundary));
        assert_eq!(ViewerCommand::for_key(Key::Digit0), None);
        assert_eq!(ViewerCommand::for_key(Key::W), None, "camera keys are the camera's");
    }
}
