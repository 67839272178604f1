//! What the overlay and the window title say about the run: frame rate,
//! simulation time per frame, particle count, simulated time and the device.

/// Weight of the newest frame in the running averages.
const SMOOTHING: f64 = 0.1;

/// Running averages of the frame time and the simulation's share of it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FrameStats {
    frame_seconds: Option<f64>,
    simulation_ms: Option<f64>,
}

/// What is being simulated, where, and how far.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneInfo<'a> {
    pub scene: &'a str,
    pub particles: usize,
    pub simulated_seconds: f64,
    pub device: &'a str,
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

    /// The overlay's statistics, one string per line.
    pub fn lines(&self, info: &SceneInfo) -> [String; 3] {
        [
            format!("{}  |  {} particles  |  t = {:.3} s", info.scene, info.particles, info.simulated_seconds),
            format!("{:.1} fps  |  sim {:.1} ms/frame", self.fps(), self.simulation_ms.unwrap_or(0.0)),
            info.device.to_string(),
        ]
    }

    /// The window title: the scene, then `state` ("paused", ...) when not empty.
    pub fn title(info: &SceneInfo, state: &str) -> String {
        match state {
            "" => format!("sph: {}", info.scene),
            state => format!("sph: {} | {state}", info.scene),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lines_show_the_averages_and_the_scene() {
        let mut stats = FrameStats::default();
        stats.record(0.02, 5.0);
        stats.record(0.02, 15.0);
        let info = SceneInfo { scene: "dam", particles: 1250, simulated_seconds: 0.0125, device: "PoCL / cpu" };
        assert_eq!(
            stats.lines(&info),
            [
                "dam  |  1250 particles  |  t = 0.013 s".to_string(),
                "50.0 fps  |  sim 6.0 ms/frame".into(),
                "PoCL / cpu".into()
            ]
        );
        assert_eq!(FrameStats::title(&info, "paused"), "sph: dam | paused");
        assert_eq!(FrameStats::title(&info, ""), "sph: dam");
    }
}
