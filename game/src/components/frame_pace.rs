//! How many SPH steps a frame's batch holds when the water logic keeps a
//! frame rate (`WaterLogic(frame_rate: Some(30.0))`): as many as the
//! machine can take while the frames still come at that rate and each
//! batch is back within a frame (so the fluid moves on every frame drawn),
//! and never so many that the fluid runs ahead of real time. A
//! multiplicative increase and decrease, as a congestion controller sizes
//! its window (Chiu & Jain 1989): the count grows by a tenth after a batch
//! while frames come faster than the rate and a tenth more steps would
//! still take less than a frame at the rate, and falls by a fifth when
//! frames come slower or a batch outlasted a frame at the rate, so it settles just
//! under the largest batch this machine, scene and window allow.

/// The frame rate's share below and above the target inside which the
/// count is left alone (frame times are noisy).
const DEAD_BAND: f64 = 0.05;
/// Growth and shrink factors per batch.
const GROW: f64 = 1.1;
const SHRINK: f64 = 0.8;
/// Weight of the newest frame in the smoothed frame time.
const SMOOTHING: f64 = 0.2;
/// The longest frame counted, in frames at the rate: one stall (a window
/// dragged, a machine woken) must not empty the batch for many frames.
const LONGEST_FRAME: f64 = 1.5;

/// The controller: the frame rate to keep, the smoothed frame time and the
/// simulated seconds a step took in the last batch.
#[derive(Debug, Clone, PartialEq)]
pub struct FramePace {
    rate: f64,
    /// Steps of the next batch, fractional so that small counts can grow.
    steps: f64,
    frame_seconds: Option<f64>,
    step_seconds: Option<f64>,
}

impl FramePace {
    /// Keeps `rate` frames a second, starting from `steps` steps a batch.
    pub fn new(rate: f64, steps: u32) -> Self {
        Self { rate, steps: steps.max(1) as f64, frame_seconds: None, step_seconds: None }
    }

    /// A frame came `dt` wall seconds after the last one.
    pub fn frame(&mut self, dt: f64) {
        if dt.is_finite() && dt > 0.0 {
            let dt = dt.min(LONGEST_FRAME / self.rate);
            self.frame_seconds = Some(match self.frame_seconds {
                Some(smoothed) => smoothed + SMOOTHING * (dt - smoothed),
                None => dt,
            });
        }
    }

    /// A batch came back: `steps` steps that simulated `seconds` in `wall` seconds.
    pub fn batch(&mut self, steps: u64, seconds: f64, wall: f64) {
        if steps > 0 && seconds > 0.0 {
            self.step_seconds = Some(seconds / steps as f64);
        }
        let Some(frame) = self.frame_seconds else { return };
        let rate = 1.0 / frame;
        match self.step_seconds {
            // ahead of real time (a faster device, or a longer step)
            Some(step) if self.steps * step > frame => self.steps = (frame / step).floor().max(1.0),
            _ if rate < (1.0 - DEAD_BAND) * self.rate || wall > 1.0 / self.rate => {
                self.steps = (self.steps * SHRINK).max(1.0)
            }
            step if rate > (1.0 + DEAD_BAND) * self.rate
                && GROW * wall <= 1.0 / self.rate
                && step.is_none_or(|step| GROW * self.steps * step <= frame) =>
            {
                self.steps *= GROW
            }
            _ => {}
        }
    }

    /// Steps for the next batch.
    pub fn steps(&self) -> u32 {
        self.steps.floor().clamp(1.0, u32::MAX as f64) as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `batches` batches of `step` wall seconds a step on a machine
    /// that draws a frame in `draw` seconds: in lockstep, a frame draws
    /// then waits for its batch; else the batch steps while the frame
    /// draws, and a frame lasts as long as the longer of the two. Each step
    /// simulates `simulated` seconds.
    fn settle(pace: &mut FramePace, lockstep: bool, draw: f64, step: f64, simulated: f64, batches: usize) -> f64 {
        let mut frame = 0.0;
        for _ in 0..batches {
            let steps = pace.steps() as f64;
            let wall = steps * step;
            frame = if lockstep { draw + wall } else { draw.max(wall) };
            pace.frame(frame);
            pace.batch(steps as u64, steps * simulated, wall);
        }
        frame
    }

    #[test]
    fn in_lockstep_the_count_settles_where_frames_come_at_the_rate() {
        // frames of 10 ms and steps of 1 ms: 30 fps allows about 23 steps a batch
        let mut pace = FramePace::new(30.0, 12);
        let frame = settle(&mut pace, true, 0.010, 0.001, 1e-6, 300);
        assert!((19..=25).contains(&pace.steps()), "{} steps a batch", pace.steps());
        assert!(1.0 / frame >= 0.95 * 30.0, "{} fps", 1.0 / frame);
    }

    #[test]
    fn stepping_beside_the_frames_a_batch_is_back_within_its_frame() {
        // frames of 10 ms, the batch stepping beside them: it grows until the
        // frames, which wait for it, come at the rate, and no further, so
        // the fluid moves on every frame drawn
        let mut pace = FramePace::new(30.0, 2);
        let frame = settle(&mut pace, false, 0.010, 0.001, 1e-6, 300);
        let wall = pace.steps() as f64 * 0.001;
        assert!((27..=34).contains(&pace.steps()), "{} steps a batch", pace.steps());
        assert!(wall <= frame && 1.0 / frame >= 0.95 * 30.0, "{wall} s batches in {frame} s frames");
    }

    #[test]
    fn a_slower_machine_gets_fewer_steps_never_none() {
        // the drawing alone misses the rate: one step a batch, the least
        let mut pace = FramePace::new(30.0, 12);
        settle(&mut pace, true, 0.050, 0.004, 1e-3, 100);
        assert_eq!(pace.steps(), 1);
    }

    #[test]
    fn the_fluid_never_runs_ahead_of_real_time() {
        // a fast device: 0.01 ms steps of 1 ms simulated; 60 frames a second
        // would allow 1,600 steps, real time only about 16
        let mut pace = FramePace::new(30.0, 4);
        let frame = settle(&mut pace, true, 1.0 / 60.0, 1e-5, 1e-3, 200);
        let simulated = pace.steps() as f64 * 1e-3;
        assert!(simulated <= frame && simulated > 0.8 * frame, "{simulated} s a frame of {frame} s");
    }

    #[test]
    fn a_stall_costs_a_few_batches_not_the_count() {
        let mut pace = FramePace::new(30.0, 12);
        settle(&mut pace, true, 0.010, 0.001, 1e-6, 300);
        let before = pace.steps();
        pace.frame(5.0); // the window was dragged for five seconds
        pace.batch(before as u64, 1e-6 * before as f64, 1e-3 * before as f64);
        settle(&mut pace, true, 0.010, 0.001, 1e-6, 20);
        assert!(pace.steps() * 2 >= before, "{} steps a batch, {before} before the stall", pace.steps());
    }

    #[test]
    fn frames_without_a_time_change_nothing() {
        let mut pace = FramePace::new(30.0, 12);
        pace.frame(0.0);
        pace.frame(f64::NAN);
        pace.batch(12, 0.01, 0.001);
        assert_eq!(pace.steps(), 12);
    }
}
