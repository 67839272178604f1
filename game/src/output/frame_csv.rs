use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use super::OutputError;
use crate::sph::Frame;

/// The CSV header of frames: `id` is the particle's index in the scene, stable across frames.
pub const CSV_HEADER: &str = "id,x,y,z,vx,vy,vz,density,pressure";

/// Writes the fluid particles of a frame, one line each, ordered by id.
pub fn write_csv(path: &Path, frame: &Frame) -> Result<(), OutputError> {
    let err = OutputError::at(path);
    let mut out = BufWriter::new(File::create(path).map_err(&err)?);
    writeln!(out, "{CSV_HEADER}").map_err(&err)?;
    for i in 0..frame.position.len() {
        let (p, v) = (frame.position[i], frame.velocity[i]);
        writeln!(
            out,
            "{i},{},{},{},{},{},{},{},{}",
            p[0] as f32,
            p[1] as f32,
            p[2] as f32,
            v[0] as f32,
            v[1] as f32,
            v[2] as f32,
            frame.density[i] as f32,
            frame.pressure[i] as f32
        )
        .map_err(&err)?;
    }
    out.flush().map_err(&err)
}
