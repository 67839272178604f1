//! Running a simulation to its end while samplers (frame writers, probes,
//! validation cases) look at it on their own schedules.

use indicatif::ProgressBar;

use super::interrupt::stop_requested;
use super::{Frame, Instability, Simulation, SimulationError};

/// What [`drive`] runs: a simulation on one device, or one rank of a
/// distributed run (every rank drives its own through the same stops and
/// samples; only rank 0 gets the frames).
pub trait Driven {
    fn steps(&self) -> u64;
    fn time(&self) -> f64;
    /// The steps a batch holds at most (see [`Simulation::batch_steps`]).
    fn batch_steps(&self) -> u64;
    /// See [`Simulation::advance`].
    fn advance(&mut self, max_steps: u64, until: f64) -> Result<(), SimulationError>;
    /// The fluid now, ordered by particle id; `None` on the ranks that do
    /// not sample (a distributed run's other than 0).
    fn frame(&self) -> Result<Option<Frame>, SimulationError>;
    /// Whether a stop was asked for (on any rank of a distributed run).
    fn stop_requested(&self) -> Result<bool, SimulationError> {
        Ok(stop_requested())
    }
}

impl Driven for Simulation {
    fn steps(&self) -> u64 {
        Simulation::steps(self)
    }

    fn time(&self) -> f64 {
        Simulation::time(self)
    }

    fn batch_steps(&self) -> u64 {
        Simulation::batch_steps(self)
    }

    fn advance(&mut self, max_steps: u64, until: f64) -> Result<(), SimulationError> {
        Simulation::advance(self, max_steps, until)
    }

    fn frame(&self) -> Result<Option<Frame>, SimulationError> {
        Simulation::frame(self).map(Some)
    }
}

/// How a driven run ended.
#[derive(Debug)]
pub enum End {
    /// It reached its stop.
    Finished,
    /// A step failed the watch; nothing after it was sampled.
    Unstable(Box<Instability>),
    /// A stop was asked for (`interrupt::request_stop`, SIGINT or SIGTERM):
    /// the state reached, which passed the watch, was sampled last.
    Interrupted,
}

/// When a run ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stop {
    Steps(u64),
    /// Simulated seconds.
    Time(f64),
}

impl Stop {
    fn reached(self, sim: &(impl Driven + ?Sized)) -> bool {
        match self {
            Stop::Steps(n) => sim.steps() >= n,
            Stop::Time(t) => sim.time() >= t - 1e-12,
        }
    }

    /// The progress bar's length and unit.
    pub fn progress_units(self) -> (u64, &'static str) {
        match self {
            Stop::Steps(n) => (n, "steps"),
            Stop::Time(t) => ((t * 1000.0) as u64, "ms simulated"),
        }
    }

    /// The next batch towards this stop and a sample due at `sample`
    /// seconds: at most one batch's steps (the progress shows between
    /// batches), ending at whichever comes first.
    fn batch(self, sim: &(impl Driven + ?Sized), sample: f64) -> (u64, f64) {
        let steps = sim.batch_steps();
        match self {
            Stop::Steps(n) => (steps.min(n - sim.steps()), sample),
            Stop::Time(t) => (steps, sample.min(t)),
        }
    }

    fn progress(self, sim: &(impl Driven + ?Sized)) -> u64 {
        match self {
            Stop::Steps(_) => sim.steps(),
            Stop::Time(_) => (sim.time() * 1000.0) as u64,
        }
    }
}

/// Something that looks at the fluid every `interval` simulated seconds
/// (0: at the start and the end only), always at the start and the end,
/// of a run of `D`.
pub trait Sampler<E, D: ?Sized = Simulation> {
    fn interval(&self) -> f64;
    fn sample(&mut self, sim: &D, frame: &Frame) -> Result<(), E>;
}

/// Steps `sim` until `stop` or an instability, calling each sampler when it
/// is due (one frame read serves all samplers due at a step): batches of
/// steps run on the device up to the next sample or the end, stopping at
/// the first step that reaches it ([`Simulation::advance`]). An unstable
/// end is returned as [`End::Unstable`], not as an error, and samples
/// nothing after the failure, so no sampler sees a state that failed the
/// watch. A stop asked for between batches ends the run as at its stop. A
/// resumed simulation (`Simulation::resume`) is not sampled at its start:
/// its samplers go on from their next times after it.
pub fn drive<E: From<SimulationError>, D: Driven + ?Sized>(
    sim: &mut D,
    stop: Stop,
    samplers: &mut [&mut dyn Sampler<E, D>],
    progress: &ProgressBar,
) -> Result<End, E> {
    // a resumed run (steps taken) was sampled up to now: each sampler's next time is after it
    let start =
        |interval: f64| if sim.steps() == 0 || interval <= 0.0 { 0.0 } else { next_after(sim.time(), interval) };
    let mut next: Vec<f64> = samplers.iter().map(|s| start(s.interval())).collect();
    loop {
        let interrupted = sim.stop_requested()?;
        let done = interrupted || stop.reached(sim);
        let (time, first) = (sim.time(), sim.steps() == 0);
        let due = |interval: f64, next: f64| first || done || (interval > 0.0 && time >= next - 1e-12);
        if samplers.iter().zip(&next).any(|(s, &n)| due(s.interval(), n)) {
            let frame = sim.frame()?;
            for (sampler, next) in samplers.iter_mut().zip(next.iter_mut()) {
                let interval = sampler.interval();
                if !due(interval, *next) {
                    continue;
                }
                if let Some(frame) = &frame {
                    sampler.sample(sim, frame)?;
                }
                if interval > 0.0 {
                    *next = next.max(next_after(time, interval));
                }
            }
        }
        if done {
            return Ok(if interrupted { End::Interrupted } else { End::Finished });
        }
        let sample = samplers.iter().zip(&next).filter(|(s, _)| s.interval() > 0.0).map(|(_, &n)| n);
        let (steps, until) = stop.batch(sim, sample.fold(f64::INFINITY, f64::min));
        match sim.advance(steps, until) {
            Ok(()) => {}
            Err(SimulationError::Unstable(instability)) => return Ok(End::Unstable(instability)),
            Err(e) => return Err(e.into()),
        }
        progress.set_position(stop.progress(sim));
    }
}

/// The first multiple of `interval` after `time`: a sampler's next time,
/// found by arithmetic (an interval far below the step must not loop).
fn next_after(time: f64, interval: f64) -> f64 {
    interval * ((time + 1e-12) / interval).floor() + interval
}
