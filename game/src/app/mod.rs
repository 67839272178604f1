//! `sph app`: the sample app in a window. The engine's loop turns window
//! input into events; [`WaterApp`] steps the fluid `substeps_per_frame`
//! times per frame (Space pauses, N steps one frame while paused) and draws
//! it through the camera actor. Viewer keys: Backspace resets the scene,
//! 1-9 switch to the sorted scenes of `data/scenes/`, C cycles the colour
//! field, F shows or hides the statistics in the title, Escape quits.

mod capture;
mod frame_stats;
mod scene_list;
mod water_app;

pub use capture::{Capture, CaptureSettings};
pub use frame_stats::{FrameStats, SceneInfo};
pub use scene_list::SceneList;
pub use water_app::{AppSetup, WaterApp};
