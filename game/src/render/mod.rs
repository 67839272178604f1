//! Drawing the fluid with the engine's sphere-impostor renderer: a frame's
//! particles as billboard data, a camera that frames the scene, and a
//! snapshot PNG for headless runs.

mod overview;
mod snapshot;
mod water_particles;

pub use overview::{Overview, framing};
pub use snapshot::{BACKGROUND, SNAPSHOT_SIZE, save_snapshot};
pub use water_particles::{DENSITY_SPREAD, WaterParticles};
