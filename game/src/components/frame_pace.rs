//! How many SPH steps a frame's batch holds when the water logic keeps a
//! frame rate (`WaterLogic(frame_rate: Some(30.0))`): as many as the
//! machine can take while the frames still come at that rate, and never so
//! many that the fluid runs ahead of real time. A multiplicative increase
//! and decrease on the measured frame rate, as a congestion controller
//! sizes its window (Chiu & Jain 1989): the count grows by a tenth after a
//! batch while frames come faster than the rate, and falls by a fifth when
//! they come slower, so it settles just under the largest batch the rate
//! allows on this machine, this scene and this window.

/// The frame rate's share below and above the target inside which the
/// count is left alone (frame times are noisy).
const DEAD_BAND: f64 = 0.05;
/// Growth and shrink factors per batch.
const GROW: f64 = 1.1;
const SHRINK: f64 = 0.8;
/// Weight of the newest frame in the smoothed frame time.
const SMOOTHING: f64 = 0.2;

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
            self.frame_seconds = Some(match self.frame_seconds {
                Some(smoothed) => smoothed + SMOOTHING * (dt - smoothed),
                None => dt,
            });
        }
    }

    /// A batch came back: `steps` steps that simulated `seconds`.
    pub fn batch(&mut self, steps: u64, seconds: f64) {
        if steps > 0 && seconds > 0.0 {
            self.step_seconds = Some(seconds / steps as f64);
        }
        let Some(frame) = self.frame_seconds else { return };
        let rate = 1.0 / frame;
        let simulated = |steps: f64| self.step_seconds.map_or(0.0, |step| steps * step);
        if simulated(self.steps) > frame {
            // ahead of real time (a faster device, or a longer step)
            self.steps = (frame / self.step_seconds.unwrap_or(frame)).floor().max(1.0);
        } else if rate < (1.0 - DEAD_BAND) * self.rate {
            self.steps = (self.steps * SHRINK).max(1.0);
        } else if rate > (1.0 + DEAD_BAND) * self.rate && simulated(GROW * self.steps) <= frame {
            self.steps *= GROW;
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

    /// A machine on which a frame takes `draw` seconds, plus the part of a
    /// batch of `steps` steps of `step` wall seconds each that outlasts it.
    fn frame_time(draw: f64, step: f64, steps: u32) -> f64 {
        draw.max(step * steps as f64)
    }

    #[test]
    fn the_count_settles_where_the_frames_come_at_the_rate() {
        // frames of 10 ms, steps of 1 ms: 30 fps allows about 33 steps a batch
        let mut pace = FramePace::new(30.0, 12);
        for _ in 0..200 {
            let steps = pace.steps();
            pace.frame(frame_time(0.010, 0.001, steps));
            pace.batch(steps as u64, 1e-6 * steps as f64);
        }
        let settled = pace.steps();
        assert!((28..=33).contains(&settled), "{settled} steps a batch");
        let rate = 1.0 / frame_time(0.010, 0.001, settled);
        assert!(rate >= 0.95 * 30.0, "{rate} fps");
    }

    #[test]
    fn a_slower_machine_gets_fewer_steps_never_none() {
        let mut pace = FramePace::new(30.0, 12);
        for _ in 0..100 {
            let steps = pace.steps();
            pace.frame(frame_time(0.050, 0.004, steps));
            pace.batch(steps as u64, 1e-3 * steps as f64);
        }
        // the drawing alone misses the rate: one step a batch, the least
        assert_eq!(pace.steps(), 1);
    }

    #[test]
    fn the_fluid_never_runs_ahead_of_real_time() {
        // a fast device: 0.01 ms steps of 1 ms simulated; 60 frames a second
        // would allow 1,600 steps, real time only about 16
        let mut pace = FramePace::new(30.0, 4);
        for _ in 0..200 {
            let steps = pace.steps();
            pace.frame(frame_time(1.0 / 60.0, 1e-5, steps));
            pace.batch(steps as u64, 1e-3 * steps as f64);
        }
        let simulated = pace.steps() as f64 * 1e-3;
        assert!(simulated <= 1.0 / 60.0 && simulated > 0.8 / 60.0, "{simulated} s a frame of 1/60 s");
    }

    #[test]
    fn frames_without_a_time_change_nothing() {
        let mut pace = FramePace::new(30.0, 12);
        pace.frame(0.0);
        pace.frame(f64::NAN);
        pace.batch(12, 0.01);
        assert_eq!(pace.steps(), 12);
    }
}
