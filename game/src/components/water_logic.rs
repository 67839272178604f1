//! WaterLogic: how many SPH steps each frame runs. It follows the app's
//! [`AppPause`] and [`AppStep`] events; the app asks it how many steps are
//! due and runs them on the simulation.

use engine::actor::{Component, ComponentError};
use engine::app::{AppPause, AppStep};
use engine::event::{EventManager, EventReader};
use serde::Deserialize;

/// `WaterLogic(substeps_per_frame: 4, paused: false)`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaterLogicDef {
    /// SPH steps per rendered frame, >= 1.
    pub substeps_per_frame: u32,
    /// Start paused (default false).
    #[serde(default)]
    pub paused: bool,
}

/// The fluid's logic component.
pub struct WaterLogic {
    settings: WaterLogicDef,
    paused: bool,
    /// Single frames asked for while paused, not yet run.
    frames_to_step: u32,
    pauses: EventReader<AppPause>,
    steps: EventReader<AppStep>,
}

impl WaterLogicDef {
    /// Validates the data and makes the component.
    pub fn build(self) -> Result<WaterLogic, ComponentError> {
        if self.substeps_per_frame == 0 {
            return Err(ComponentError::new("substeps_per_frame", "must be at least 1 (got 0)"));
        }
        Ok(WaterLogic {
            paused: self.paused,
            settings: self,
            frames_to_step: 0,
            pauses: EventReader::default(),
            steps: EventReader::default(),
        })
    }
}

impl WaterLogic {
    /// The data from the actor file.
    pub fn settings(&self) -> &WaterLogicDef {
        &self.settings
    }

    /// Whether the simulation is paused, as of the last update.
    pub fn is_paused(&self) -> bool {
        self.paused
    }

    /// The SPH steps to run this frame: `substeps_per_frame` while running;
    /// while paused, that many for each [`AppStep`] since the last call, else 0.
    pub fn take_due_steps(&mut self) -> u32 {
        let frames = if self.paused { std::mem::take(&mut self.frames_to_step) } else { 1 };
        frames * self.settings.substeps_per_frame
    }
}

impl Component for WaterLogic {
    /// Follows the pause state and counts single-frame steps.
    fn update(&mut self, _dt: f64, events: &mut EventManager) {
        if let Some(change) = self.pauses.read(events).last() {
            self.paused = change.paused;
        }
        let steps = self.steps.read(events).count() as u32;
        if self.paused {
            self.frames_to_step += steps;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    fn frame(logic: &mut WaterLogic, events: &mut EventManager) -> u32 {
        events.update(Duration::MAX);
        logic.update(0.016, events);
        logic.take_due_steps()
    }

    #[test]
    fn runs_substeps_each_frame_until_paused_then_one_frame_per_step() {
        let mut logic = WaterLogicDef { substeps_per_frame: 3, paused: false }.build().expect("valid logic");
        let mut events = EventManager::new();
        assert_eq!(frame(&mut logic, &mut events), 3);
        events.queue(AppPause { paused: true });
        assert_eq!(frame(&mut logic, &mut events), 0);
        events.queue(AppStep);
        events.queue(AppStep);
        assert_eq!(frame(&mut logic, &mut events), 6);
        assert_eq!(frame(&mut logic, &mut events), 0);
        events.queue(AppPause { paused: false });
        events.queue(AppStep);
        assert_eq!(frame(&mut logic, &mut events), 3, "steps while running add nothing");
    }

    #[test]
    fn can_start_paused() {
        let mut logic = WaterLogicDef { substeps_per_frame: 2, paused: true }.build().expect("valid logic");
        assert!(logic.is_paused());
        assert_eq!(frame(&mut logic, &mut EventManager::new()), 0);
    }
}
