//! What the window title shows: frame rate, simulation time per frame,
//! particle count, simulated time and the device.

/// Weight of the newest frame in the running averages.
const SMOOTHING: f64 = 0.1;

/// Running averages of the frame time and the simulation's share of it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FrameStats {
    frame_seconds: Option<f64>,
    simulation_ms: Option<f64>,
}

/// The rest of the title: what is being simulated, where, and how far.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneInfo<'a> {
    pub scene: &'a str,
    pub particles: usize,
    pub simulated_seconds: f64,
    pub device: &'a str,
    /// "paused", "unstable: ...", or empty while running.
    pub state: &'a str,
}

impl FrameStats {
    /// Adds a frame that took `dt` seconds, `simulation_ms` of it stepping.
    pub fn record(&mut self, dt: f64, simulation_ms: f64) {
        let blend = |old: Option<f64>, new: f64| Some(old.map_or(new, |old| old + SMOOTHING * (new - old)));
        if dt > 0.0 {
            self.frame_seconds = blend(self.frame_seconds, dt);
        }
        self.simulation_ms = blend(self.simulation_ms, simulation_ms);
    }

    /// Frames per second (0 before the second frame).
    pub fn fps(&self) -> f64 {
        self.frame_seconds.map_or(0.0, |dt| 1.0 / dt)
    }

    /// The window title: just the scene, or with the statistics.
    pub fn title(&self, info: &SceneInfo, show_stats: bool) -> String {
        let mut title = format!("sph: {}", info.scene);
        if show_stats {
            title += &format!(
                " | {:.1} fps | sim {:.1} ms/frame | {} particles | t = {:.3} s | {}",
                self.fps(),
                self.simulation_ms.unwrap_or(0.0),
                info.particles,
                info.simulated_seconds,
                info.device
            );
        }
        if !info.state.is_empty() {
            title += &format!(" | {}", info.state);
        }
        title
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn title_shows_the_averages_and_the_scene() {
        let mut stats = FrameStats::default();
        stats.record(0.02, 5.0);
        stats.record(0.02, 15.0);
        let info =
            SceneInfo { scene: "dam", particles: 1250, simulated_seconds: 0.0125, device: "PoCL / cpu", state: "" };
        assert_eq!(
            stats.title(&info, true),
            "sph: dam | 50.0 fps | sim 6.0 ms/frame | 1250 particles | t = 0.013 s | PoCL / cpu"
        );
        assert_eq!(stats.title(&SceneInfo { state: "paused", ..info }, false), "sph: dam | paused");
    }
}
