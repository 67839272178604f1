//! The fluid on the engine: scenes, the SPH step on the device, the water
//! components and the `sph` command line.

pub mod scene;
pub mod sph;
pub mod cli;
pub mod output;
