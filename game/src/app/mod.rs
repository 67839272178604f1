//! `sph app`: the sample app in a window. The engine's loop turns window
//! input into events; the water actor's `WaterModel` owns the simulation and
//! its `WaterLogic` steps it `substeps_per_frame` times per frame
//! (`components::step_fluid`, which sends `FluidStepped` and
//! `SimulationUnstable`); [`WaterApp`] draws what the model holds through the
//! camera actor and follows the viewer keys of `data/actors/controls.ron`.

mod capture;
mod frame_stats;
mod scene_list;
mod water_app;

pub use capture::{Capture, CaptureSettings};
pub use frame_stats::{FrameStats, SceneInfo};
pub use scene_list::SceneList;
pub use water_app::{AppSetup, WaterApp};
