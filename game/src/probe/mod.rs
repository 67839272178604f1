//! Probes: measurements a scene asks for while it runs (pressure at a
//! point, water height along a vertical, the surge front, kinetic energy),
//! taken on the host from a [`Frame`] and kept as a time series that
//! `sph run` writes to `probes.csv`.

mod pressure;
mod recorder;
mod series;
mod water_height;

pub use pressure::shepard_pressure;
pub use recorder::ProbeRecorder;
pub use series::ProbeSeries;
pub use water_height::water_height;

use crate::scene::{Probe, Scene};
use crate::sph::{Frame, SmoothingKernel, surge_front};

/// Particles times probes below which a sample is taken on one thread
/// (starting threads costs more than it saves on a small frame).
const PARALLEL_WORK: usize = 1 << 20;

/// What a frame needs to be probed: the scene's kernel and geometry.
#[derive(Clone, Debug)]
pub struct ProbeSet {
    probes: Vec<Probe>,
    kernel: SmoothingKernel,
    spacing: f64,
    dimensions: usize,
    /// The domain's floor and top along y (water heights are above the floor).
    vertical: (f64, f64),
}

impl ProbeSet {
    /// The scene's own probes.
    pub fn new(scene: &Scene) -> Self {
        Self::with_probes(scene, scene.probes.at.clone())
    }

    /// Probes chosen by the caller (a validation case), measured in `scene`.
    pub fn with_probes(scene: &Scene, probes: Vec<Probe>) -> Self {
        let dimensions = scene.dimensions as usize;
        Self {
            probes,
            kernel: SmoothingKernel::new(scene.physics.kernel, scene.smoothing_length(), dimensions),
            spacing: scene.spacing,
            dimensions,
            vertical: (scene.domain.min[1], scene.domain.max[1]),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.probes.is_empty()
    }

    /// The probes' names, in column order.
    pub fn names(&self) -> Vec<String> {
        self.probes.iter().map(|p| p.name().to_string()).collect()
    }

    /// An empty series with this set's columns.
    pub fn series(&self) -> ProbeSeries {
        ProbeSeries::new(self.names())
    }

    /// Every probe's value in `frame`, in column order. Never NaN: a dry
    /// point or line reads 0, and non-finite particles are left out. Each
    /// probe is a pass over every particle, so on a large frame the probes
    /// share the machine's cores (SPHERIC test 2 at 0.01 m samples 12
    /// probes over 671k particles every 5 ms of simulated time: 25 ms a
    /// sample on one core of the development machine); the values do not
    /// depend on how they are shared.
    pub fn sample(&self, frame: &Frame) -> Vec<f64> {
        let work = frame.position.len() * self.probes.len();
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(self.probes.len());
        if work < PARALLEL_WORK || threads < 2 {
            return self.probes.iter().map(|probe| self.value(probe, frame)).collect();
        }
        let mut values = vec![0.0; self.probes.len()];
        std::thread::scope(|scope| {
            let chunk = self.probes.len().div_ceil(threads);
            for (probes, out) in self.probes.chunks(chunk).zip(values.chunks_mut(chunk)) {
                scope.spawn(move || {
                    for (probe, value) in probes.iter().zip(out) {
                        *value = self.value(probe, frame);
                    }
                });
            }
        });
        values
    }

    fn value(&self, probe: &Probe, frame: &Frame) -> f64 {
        let value = match probe {
            Probe::Pressure { point, .. } => shepard_pressure(frame, &self.kernel, self.planar(*point)),
            Probe::WaterHeight { x, z, .. } => {
                let z = if self.dimensions == 2 { 0.0 } else { *z };
                water_height(frame, &self.kernel, [*x, z], self.vertical, self.spacing)
            }
            Probe::SurgeFront { .. } => surge_front(frame, self.spacing, self.dimensions),
            Probe::KineticEnergy { .. } => kinetic_energy(frame),
        };
        if value.is_finite() { value } else { 0.0 }
    }

    /// A 2D scene ignores z: its particles all lie at z = 0.
    fn planar(&self, mut point: [f64; 3]) -> [f64; 3] {
        if self.dimensions == 2 {
            point[2] = 0.0;
        }
        point
    }
}

/// sum m |v|^2 / 2 over the fluid particles with finite velocities.
pub fn kinetic_energy(frame: &Frame) -> f64 {
    let speeds2 = frame.velocity.iter().map(|v| v.iter().map(|c| c * c).sum::<f64>());
    0.5 * speeds2.zip(&frame.mass).filter(|(v2, _)| v2.is_finite()).map(|(v2, m)| m * v2).sum::<f64>()
}

#[cfg(test)]
mod tests;
