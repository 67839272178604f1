//! `sph app`: the sample app, a [`WaterGame`] in the engine's loop, in a
//! window (or headless, as the tests run it). The engine turns window input
//! into events; the water actor's `WaterModel` owns the simulation and its
//! `WaterLogic` steps it a batch per frame, as many steps as keep its
//! frame rate or `substeps_per_frame` (`components::step_fluid`, which sends `FluidStepped` and
//! `SimulationUnstable`); the viewer keys of `data/actors/controls.ron`
//! become commands and events; [`WaterView`] draws what the model holds
//! through the camera actor, with the scene's outline and an overlay;
//! with `--watch`, [`LiveEdit`] applies edited actor and scene files.

mod capture;
mod frame_stats;
mod live_edit;
mod scene_list;
mod water_game;
mod water_view;

pub use capture::{Capture, Recorder, Recording};
pub use frame_stats::{FrameStats, SceneInfo};
pub use live_edit::{ACTOR_FILES, LiveEdit, QUIET};
pub use scene_list::SceneList;
pub use water_game::{AppActors, AppSetup, WaterGame};
pub use water_view::WaterView;
