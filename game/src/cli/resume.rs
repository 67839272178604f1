//! `sph run --checkpoint-every S` and `--resume`: the run's checkpoint
//! (`sph::Checkpoint`) written atomically into its folder, holding besides
//! the simulation the frames written and the probe rows recorded so far,
//! and the run taken up again from it.

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use engine::compute::OpenCLSystem;

use super::run_outputs::FrameWriter;
use super::verbosity::say;
use crate::error::GameError;
use crate::output::{FrameIndex, OutputError, write_bytes};
use crate::probe::{ProbeRecorder, ProbeSeries};
use crate::scene::Scene;
use crate::sph::checkpoint::{Decoder, Encoder};
use crate::sph::{Checkpoint, CheckpointError, Frame, Sampler, Simulation};

/// The checkpoint's name in a run's folder.
pub const CHECKPOINT: &str = "checkpoint.bin";

/// A sampler shared with the checkpoint writer, which reads its state.
pub struct Shared<'a, S>(pub &'a RefCell<S>);

impl<D: ?Sized, S: Sampler<GameError, D>> Sampler<GameError, D> for Shared<'_, S> {
    fn interval(&self) -> f64 {
        self.0.borrow().interval()
    }

    fn sample(&mut self, sim: &D, frame: &Frame) -> Result<(), GameError> {
        self.0.borrow_mut().sample(sim, frame)
    }
}

/// Writes `DIR/checkpoint.bin` every `every` simulated seconds, after the
/// frames and probes due at the same time (it comes last among the samplers).
pub struct CheckpointWriter<'a, 'b> {
    pub path: PathBuf,
    pub every: f64,
    pub frames: &'a RefCell<FrameWriter<'b>>,
    pub probes: &'a RefCell<ProbeRecorder>,
}

impl Sampler<GameError> for CheckpointWriter<'_, '_> {
    fn interval(&self) -> f64 {
        self.every
    }

    fn sample(&mut self, sim: &Simulation, _: &Frame) -> Result<(), GameError> {
        if sim.steps() == 0 {
            return Ok(()); // the scene itself is the start
        }
        let mut own = Encoder::default();
        own.u64(self.frames.borrow().written as u64);
        let probes = self.probes.borrow();
        let series = &probes.series;
        own.u64(series.names.len() as u64);
        for name in &series.names {
            own.text(name);
        }
        own.f64s(&series.times);
        own.f64s(&series.rows.concat());
        let bytes = sim.checkpoint(own.0)?.encode();
        write_bytes(&self.path, &bytes)?;
        Ok(())
    }
}

/// The simulation, the frames written and the probe rows of the run saved in `dir`.
pub fn resume(
    cl: &OpenCLSystem,
    scene: &Scene,
    dir: &Path,
    frames: &mut FrameWriter,
    probes: &mut ProbeRecorder,
) -> Result<Simulation, GameError> {
    let path = dir.join(CHECKPOINT);
    let refused = |source: CheckpointError| GameError::Checkpoint { path: path.clone(), source };
    let bytes = std::fs::read(&path).map_err(OutputError::at(&path))?;
    let saved = Checkpoint::decode(&bytes, scene).map_err(refused)?;
    let (written, series) = decode_samplers(&saved.samplers).map_err(refused)?;
    if series.names != probes.series.names {
        return Err(refused(CheckpointError::Corrupt("its probes are not the scene's".into())));
    }
    frames.written = written;
    frames.index = FrameIndex::load(dir, frames.written);
    probes.series = series;
    let sim = Simulation::resume(cl, scene, &saved)?;
    say!("resumed from {} at step {} (t = {:.6} s)", path.display(), sim.steps(), sim.time());
    Ok(sim)
}

/// The frames written and the probe rows, as `CheckpointWriter` encodes them.
fn decode_samplers(bytes: &[u8]) -> Result<(usize, ProbeSeries), CheckpointError> {
    let mut own = Decoder(bytes);
    let written = own.u64()? as usize;
    let columns = own.u64()? as usize;
    let names = (0..columns.min(1 << 16)).map(|_| own.text()).collect::<Result<Vec<_>, _>>()?;
    let times = own.f64s()?;
    let flat = own.f64s()?;
    if flat.len() != times.len() * names.len() {
        return Err(CheckpointError::Corrupt("the probe rows do not fit their columns".into()));
    }
    let rows = if names.is_empty() {
        vec![Vec::new(); times.len()]
    } else {
        flat.chunks(names.len()).map(<[f64]>::to_vec).collect()
    };
    Ok((written, ProbeSeries { names, times, rows }))
}
