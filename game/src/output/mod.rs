//! What a run writes: frames (CSV or VTK), `summary.json` and a preview PNG.

mod atomic;
mod frame_csv;
mod frame_index;
mod frame_vtk;
mod frame_vtp;
pub mod movie;
mod preview;
mod summary;

pub use atomic::{partial_path, write_bytes, write_file, write_via};
pub use frame_csv::write_csv;
pub use frame_index::{FrameIndex, INDEX_CSV, INDEX_PVD, IndexEntry};
pub use frame_vtk::write_vtk;
pub use frame_vtp::write_vtp;
pub use preview::write_preview;
pub use summary::{DensityFigures, FailedState, Outcome, RankReport, Summary};

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::sph::Frame;

#[derive(Debug, Error)]
#[error("cannot write {path}: {source}")]
pub struct OutputError {
    pub path: PathBuf,
    #[source]
    pub source: std::io::Error,
}

impl OutputError {
    pub fn at(path: &Path) -> impl Fn(std::io::Error) -> OutputError + '_ {
        move |source| OutputError { path: path.to_path_buf(), source }
    }
}

type FrameWriter = fn(&Path, &Frame) -> Result<(), OutputError>;

/// Frame file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FrameFormat {
    /// One line per particle (scripts, spreadsheets).
    Csv,
    /// VTK XML poly data, with a `frames.pvd` time series (ParaView, meshio, pyvista).
    Vtp,
    /// Legacy ASCII VTK poly data.
    Vtk,
}

impl FrameFormat {
    /// Writes `frame` as `frame_NNNNN.csv` / `.vtp` / `.vtk` in `dir`.
    pub fn write(self, dir: &Path, index: usize, frame: &Frame) -> Result<PathBuf, OutputError> {
        self.write_named(dir, &format!("frame_{index:05}"), frame)
    }

    /// Writes `frame` as `NAME.csv` / `.vtp` / `.vtk` in `dir`.
    pub fn write_named(self, dir: &Path, name: &str, frame: &Frame) -> Result<PathBuf, OutputError> {
        let (ext, write): (&str, FrameWriter) = match self {
            FrameFormat::Csv => ("csv", write_csv),
            FrameFormat::Vtp => ("vtp", write_vtp),
            FrameFormat::Vtk => ("vtk", write_vtk),
        };
        let path = dir.join(format!("{name}.{ext}"));
        write(&path, frame)?;
        Ok(path)
    }
}
