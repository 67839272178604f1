//! The fluid on the engine: scenes, the SPH step on the device, the water
//! components (WaterModel, WaterLogic, WaterRender and the engine's Camera)
//! declared in actor files, and the `sph` command line.

pub mod cli;
pub mod components;
pub mod output;
pub mod scene;
pub mod sph;
