//! `sph run --movie`: the run filmed, a picture every so many simulated
//! seconds drawn as `preview.png` is, into a movie (`output::movie`).

use std::path::Path;

use crate::components::WaterRenderDef;
use crate::error::GameError;
use crate::output::movie::{Made, Movie, frames_dir};
use crate::render::{SNAPSHOT_SIZE, Snapshotter};
use crate::scene::Scene;
use crate::sph::{FluidView, Frame, Sampler};

use super::verbosity::say;

/// Films the run: a picture every `every` simulated seconds, drawn as
/// `preview.png` is, into a [`Movie`].
pub(super) struct MovieWriter {
    camera: Snapshotter,
    movie: Movie,
    every: f64,
}

/// The movie's frame rate.
const MOVIE_FPS: f64 = 25.0;

impl MovieWriter {
    /// Simulated seconds between two pictures: `--movie-every`, or real
    /// time at the movie's frame rate.
    pub(super) fn interval(every: Option<f64>) -> Result<f64, GameError> {
        let every = every.unwrap_or(1.0 / MOVIE_FPS);
        if !(every.is_finite() && every > 0.0) {
            return Err(GameError::Usage(format!("--movie-every must be a positive number of seconds, found {every}")));
        }
        Ok(every)
    }

    pub(super) fn start(path: &Path, scene: &Scene, every: Option<f64>) -> Result<Self, GameError> {
        let every = Self::interval(every)?;
        let camera = Snapshotter::new(scene, &WaterRenderDef::default(), SNAPSHOT_SIZE)?;
        let movie = Movie::start(path, SNAPSHOT_SIZE, MOVIE_FPS)?;
        if !movie.encodes() {
            say!(
                "note: ffmpeg not found (install it, or name it in SPH_FFMPEG): the movie's frames go to {} as PNG",
                frames_dir(path).display()
            );
        }
        Ok(Self { camera, movie, every })
    }

    pub(super) fn finish(self) -> Result<(), GameError> {
        let frames = self.movie.frames();
        match self.movie.finish()? {
            Made::Movie(path) => say!("wrote {} ({frames} frames)", path.display()),
            Made::Pictures(dir) => say!("wrote {frames} movie frames to {}", dir.display()),
        }
        Ok(())
    }
}

impl<D: ?Sized> Sampler<GameError, D> for MovieWriter {
    fn interval(&self) -> f64 {
        self.every
    }

    fn sample(&mut self, _sim: &D, frame: &Frame) -> Result<(), GameError> {
        let picture = self.camera.picture(&FluidView::from(frame), frame.time)?;
        self.movie.push(&picture)?;
        Ok(())
    }
}
