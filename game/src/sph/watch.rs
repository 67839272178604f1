//! The instability watch: the result of every step is checked, from the
//! health reduction alone, for a NaN or an infinity, a density runaway,
//! fluid leaving the domain and mechanical energy growing without a source.
//! Only a tripped watch reads the particles back, to name the worst one.

use std::fmt;

use ocl::prm::Float4;
use serde::Serialize;

use super::step_record::WatchCode;
use super::{DeviceParticles, Health, Model, StepRecord, StepStatus};
use crate::scene::{Aabb, PressureSolver, Scene};

/// The energy watch trips when the fluid's mechanical energy
/// E = sum m (|v|^2 / 2 - g.x) gains, over its initial value, more than the
/// elastic energy the initial state holds plus this multiple of the energy
/// scale (`Watch::energy_scale`). Consistent SPH forms (the symmetric
/// pressure term with Wendland or cubic-spline kernels) conserve E plus the
/// elastic energy to within 0.1% of the scale in the scenes of data/scenes/
/// (measured; viscosity only takes energy away), so E never gains more than
/// the initial elastic energy; the thesis's Mueller model (spiky gradient
/// over a poly6 density, averaged pressures, tension at the free surface)
/// is not conservative and gains energy at any time step.
///
/// The value is set by what the check is for: stopping runs that are
/// failing. `sph study stability` runs a sample of the runs the check
/// stopped again without it (alarms.csv; docs/VALIDATION.md, "The
/// instability watch"). At 0.1 of the scale, 12 of 37 stopped runs (all of
/// the thesis model) then stayed bounded for 1.6 s, no NaN, escape or
/// runaway compression; at 5, still 6 of 10, with gains of up to 40 times
/// the scale. Runs that did go on to fail were caught by the compression
/// check later anyway, and an explosion gains without bound within a few
/// steps. So the allowance is that largest bounded gain with the margin of
/// 2.5 the first value had: the check is the backstop against energy
/// that grows without a source, and the thesis model's spurious energy is
/// charted (as its compression) rather than stopped. At 100 the H100's
/// stability study still stopped 2 thesis runs that stayed bounded, with
/// gains of 1.6 and 1.75 times that allowance (175 times the scale), so it
/// is 450: that gain with the same margin.
pub const ENERGY_TOLERANCE: f64 = 450.0;

/// The Mach number weakly compressible SPH keeps the flow below, which
/// keeps density within about 1% of rest (Monaghan 1994, J. Comput. Phys.
/// 110); the kinetic energy of the whole fluid at this Mach number is part
/// of the energy scale, so a scene without gravity or initial motion still
/// has one.
const MACH_BOUND: f64 = 0.1;

/// The elastic energy sum m e(rho) of fluid particles (all of mass
/// `model.particle_mass`) at these densities ([`Model::internal_energy`]).
pub fn elastic_energy(model: &Model, fluid_densities: impl IntoIterator<Item = f64>) -> f64 {
    fluid_densities.into_iter().map(|rho| model.particle_mass * model.internal_energy(rho)).sum()
}

/// Why the watch tripped.
#[derive(Clone, Debug, PartialEq)]
pub enum Cause {
    /// Fluid particles with a NaN or an infinity in their state or forces.
    NonFinite { particles: u64 },
    /// The largest compression rho/rho0 - 1, over the scene's bound.
    DensityRunaway { compression: f64, bound: f64 },
    /// Fluid particles more than half a spacing outside the domain.
    Escaped { particles: u64 },
    /// E rose to `energy` from `initial`, more than `allowed` above it.
    EnergyGrowth { energy: f64, initial: f64, allowed: f64 },
    /// DFSPH's density solve stopped after its `iterations` with the mean
    /// density error `error`, over its `tolerance` (kernels/dfsph.cl).
    Unconverged { error: f64, tolerance: f64, iterations: u32 },
}

impl Cause {
    /// Which of the watch's checks tripped, in one word: `nan`,
    /// `compression`, `escape`, `energy` or `solver`.
    pub fn check(&self) -> &'static str {
        match self {
            Cause::NonFinite { .. } => "nan",
            Cause::DensityRunaway { .. } => "compression",
            Cause::Escaped { .. } => "escape",
            Cause::EnergyGrowth { .. } => "energy",
            Cause::Unconverged { .. } => "solver",
        }
    }
}

impl fmt::Display for Cause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Cause::NonFinite { particles } => write!(f, "{particles} fluid particles hold NaN or infinite values"),
            Cause::DensityRunaway { compression, bound } => write!(
                f,
                "density runaway: a fluid particle is compressed {:.0}% over rest density (the scene's max_compression is {:.0}%)",
                100.0 * compression,
                100.0 * bound
            ),
            Cause::Escaped { particles } => write!(f, "{particles} fluid particles left the domain (through a wall)"),
            Cause::EnergyGrowth { energy, initial, allowed } => write!(
                f,
                "mechanical energy grew without a source: {energy:.4e} J, {initial:.4e} J at the start (at most {allowed:.3e} J more allowed)"
            ),
            Cause::Unconverged { error, tolerance, iterations } => write!(
                f,
                "the DFSPH density solve did not converge: a mean density error of {:.3}% after {iterations} \
                 iterations (the tolerance is {:.3}%; raise max_iterations or lower the CFL number)",
                100.0 * error,
                100.0 * tolerance
            ),
        }
    }
}

/// What makes the worst particle the worst.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// rho/rho0 - 1 (density runaway).
    Compression,
    /// Metres beyond the domain (escape).
    Outside,
    /// m/s (energy growth).
    Speed,
    /// The first non-finite field of the particle (NaN or infinity).
    Position,
    Velocity,
    Acceleration,
    Density,
    Pressure,
}

/// The particle that tripped the watch: for a NaN the non-finite fluid
/// particle of lowest id, for a runaway the most compressed, for an escape
/// the furthest out, for energy growth the fastest.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WorstParticle {
    /// The particle's id (its row in the frames).
    pub id: u32,
    /// Where it is, unless that is not finite.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position: Option<[f64; 3]>,
    pub quantity: Quantity,
    /// The offending value in the quantity's unit (none for a non-finite field).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
}

impl fmt::Display for WorstParticle {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "particle {}", self.id)?;
        if let Some([x, y, z]) = self.position {
            write!(f, " at ({x:.4}, {y:.4}, {z:.4}) m")?;
        }
        match (self.quantity, self.value) {
            (Quantity::Compression, Some(c)) => write!(f, ", compressed {:.0}% over rest density", 100.0 * c),
            (Quantity::Outside, Some(d)) => write!(f, ", {d:.4} m outside the domain"),
            (Quantity::Speed, Some(v)) => write!(f, ", speed {v:.3} m/s"),
            (quantity, _) => write!(f, ", {} not finite", format!("{quantity:?}").to_lowercase()),
        }
    }
}

/// A step that failed the watch.
#[derive(Clone, Debug, PartialEq)]
pub struct Instability {
    /// The step (counting from 1) whose result failed; 0 for the initial state.
    pub step: u64,
    /// The simulated time that step reached.
    pub time: f64,
    pub cause: Cause,
    pub worst: Option<WorstParticle>,
    /// Retries with a halved time step over the whole run, this step's included.
    pub retries: u32,
    /// What failed the batch whose retries led to this failure (the
    /// halvings since then add up, however many steps passed between),
    /// where its check is another than `cause`'s (an unconverged DFSPH
    /// solve, say, whose steps halved until the energy grew): the report
    /// names where the trouble began.
    pub halvings_began_with: Option<Cause>,
}

impl fmt::Display for Instability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unstable at step {} (t = {:.6} s): {}", self.step, self.time, self.cause)?;
        if let Some(worst) = &self.worst {
            write!(f, "; worst: {worst}")?;
        }
        if self.retries > 0 {
            write!(f, " (after {} retries with a halved time step", self.retries)?;
            if let Some(first) = &self.halvings_began_with {
                write!(f, ", which began with: {first}")?;
            }
            write!(f, ")")?;
        }
        Ok(())
    }
}

/// The bounds every step is held to.
#[derive(Clone, Debug, PartialEq)]
pub struct Watch {
    max_compression: f64,
    initial_energy: f64,
    /// The most E may rise over `initial_energy`.
    allowed_gain: f64,
    /// Whether energy growth stops a run (see [`Watch::ignore_energy`]).
    energy_checked: bool,
    rest_density: f64,
    domain: Aabb,
    periodic: [bool; 3],
    dimensions: usize,
    /// DFSPH's density tolerance and most iterations (0 without DFSPH), to
    /// report an unconverged solve by.
    density_tolerance: f64,
    max_iterations: u32,
}

impl Watch {
    /// The watch of a scene whose fluid (`fluid_count` particles) starts in
    /// the state `initial` describes, holding the elastic energy `elastic`
    /// ([`elastic_energy`] of its initial densities).
    pub fn new(scene: &Scene, model: &Model, fluid_count: usize, initial: &Health, elastic: f64) -> Self {
        let mass = fluid_count as f64 * model.particle_mass;
        let elastic = elastic.max(0.0);
        let scale = Self::energy_scale(model, &scene.domain, mass, initial.kinetic_energy, elastic);
        Self {
            max_compression: scene.physics.max_compression,
            initial_energy: initial.mechanical_energy(),
            allowed_gain: elastic + ENERGY_TOLERANCE * scale,
            energy_checked: true,
            rest_density: model.rest_density,
            domain: scene.domain,
            periodic: model.grid.periodic,
            dimensions: model.grid.dimensions,
            density_tolerance: match model.pressure_solver {
                PressureSolver::Dfsph { density_tolerance, .. } => density_tolerance,
                PressureSolver::EquationOfState => 0.0,
            },
            max_iterations: match model.pressure_solver {
                PressureSolver::Dfsph { max_iterations, .. } => max_iterations,
                PressureSolver::EquationOfState => 0,
            },
        }
    }

    /// The energy a fluid of mass `mass` may legitimately move around, given
    /// its kinetic energy `kinetic` and elastic energy `elastic` at the
    /// start: those two, the potential energy M |g| H it releases falling
    /// through the whole domain (H: the domain's extent along g) and the
    /// kinetic energy M (Ma c0)^2 / 2 of all of it moving at the Mach bound
    /// of weakly compressible SPH.
    ///
    /// E leaves out the elastic energy sum m e(rho): compression (and, with
    /// an equation of state that allows tension, the free surface's density
    /// deficit) stores it and gives it back as motion, so E may rise by what
    /// the initial state held. Growth is measured against the initial E
    /// rather than a running minimum for the same reason: a dam break's
    /// impact turns kinetic energy into elastic energy and back, and E rises
    /// again from its minimum without any source.
    fn energy_scale(model: &Model, domain: &Aabb, mass: f64, kinetic: f64, elastic: f64) -> f64 {
        let size = domain.size();
        let fall = mass * (0..3).map(|a| model.gravity[a].abs() * size[a]).sum::<f64>();
        let mach = 0.5 * mass * (MACH_BOUND * model.speed_of_sound()).powi(2);
        kinetic + elastic + fall + mach
    }

    /// The first bound the state `h` describes breaks, if any: non-finite
    /// values, compression over `max_compression`, escape, then energy
    /// growth (see [`ENERGY_TOLERANCE`]).
    pub fn check(&self, h: &Health) -> Option<Cause> {
        let allowed = self.checked_gain();
        if h.non_finite > 0 {
            Some(Cause::NonFinite { particles: h.non_finite })
        } else if h.max_compression > self.max_compression {
            Some(Cause::DensityRunaway { compression: h.max_compression, bound: self.max_compression })
        } else if h.escaped > 0 {
            Some(Cause::Escaped { particles: h.escaped })
        } else if h.mechanical_energy() - self.initial_energy > allowed {
            Some(Cause::EnergyGrowth { energy: h.mechanical_energy(), initial: self.initial_energy, allowed })
        } else {
            None
        }
    }

    /// Drops the energy check; the others stay. For reruns that test
    /// whether a run it stopped was failing (`sph study stability`).
    pub fn ignore_energy(&mut self) {
        self.energy_checked = false;
    }

    /// How far E rose over its start in `h`, in units of the allowed gain:
    /// over 1 the energy check trips (whether or not it is checked).
    pub fn energy_gain(&self, h: &Health) -> f64 {
        (h.mechanical_energy() - self.initial_energy) / self.allowed_gain
    }

    /// The bounds the device's watch is given: the largest compression, the
    /// initial mechanical energy and the gain allowed over it (infinite
    /// when energy is not checked).
    pub fn bounds(&self) -> (f64, f64, f64) {
        (self.max_compression, self.initial_energy, self.checked_gain())
    }

    fn checked_gain(&self) -> f64 {
        if self.energy_checked { self.allowed_gain } else { f64::INFINITY }
    }

    /// The cause of a step the device's watch failed (kernels/step_control.cl),
    /// with the values of the record's health; `None` for a record that did not fail.
    pub fn cause_of(&self, record: &StepRecord) -> Option<Cause> {
        let h = record.health();
        let allowed = self.checked_gain();
        if record.status() != StepStatus::Failed {
            return None;
        }
        match record.watch_code() {
            WatchCode::NonFinite => Some(Cause::NonFinite { particles: h.non_finite }),
            WatchCode::DensityRunaway => {
                Some(Cause::DensityRunaway { compression: h.max_compression, bound: self.max_compression })
            }
            WatchCode::Escaped => Some(Cause::Escaped { particles: h.escaped }),
            // the host reruns a short solve with every iteration; were one reported, it did not converge
            WatchCode::Unconverged | WatchCode::SolverBudget => Some(Cause::Unconverged {
                error: record.density_error as f64,
                tolerance: self.density_tolerance,
                iterations: self.max_iterations,
            }),
            WatchCode::EnergyGrowth => {
                Some(Cause::EnergyGrowth { energy: h.mechanical_energy(), initial: self.initial_energy, allowed })
            }
            // a failed record always carries a cause; should one not, the host's twin names it
            WatchCode::None => self.check(&h),
        }
    }

    /// The fluid particle that best shows `cause`, from the particle state
    /// (any order) with its accelerations, densities and pressures.
    pub fn worst_particle(
        &self,
        cause: &Cause,
        particles: &DeviceParticles,
        acceleration: &[Float4],
        density: &[f32],
        pressure: &[f32],
    ) -> Option<WorstParticle> {
        let fluid = (0..particles.position.len()).filter(|&i| particles.velocity[i][3] < 0.5);
        let xyz = |v: [f32; 4]| [v[0] as f64, v[1] as f64, v[2] as f64];
        let position = |i: usize| xyz(particles.position[i]);
        let speed = |i: usize| xyz(particles.velocity[i]).iter().map(|v| v * v).sum::<f64>().sqrt();
        let compression = |i: usize| density[i] as f64 / self.rest_density - 1.0;
        let outside = |i: usize| {
            let p = position(i);
            (0..self.dimensions)
                .filter(|&a| !self.periodic[a])
                .map(|a| (self.domain.min[a] - p[a]).max(p[a] - self.domain.max[a]))
                .fold(0.0, f64::max)
        };
        let non_finite = |i: usize| {
            let a = [acceleration[i][0], acceleration[i][1], acceleration[i][2], 0.0];
            let fields = [
                (Quantity::Position, xyz(particles.position[i]).to_vec()),
                (Quantity::Velocity, xyz(particles.velocity[i]).to_vec()),
                (Quantity::Acceleration, xyz(a).to_vec()),
                (Quantity::Density, vec![density[i] as f64]),
                (Quantity::Pressure, vec![pressure[i] as f64]),
            ];
            fields.into_iter().find(|(_, values)| values.iter().any(|v| !v.is_finite())).map(|(q, _)| q)
        };
        let (i, quantity, value) = match cause {
            Cause::NonFinite { .. } => fluid
                .filter_map(|i| non_finite(i).map(|q| (i, q, None)))
                .min_by_key(|&(i, _, _)| particles.particle_id[i])?,
            Cause::DensityRunaway { .. } => worst(fluid, compression, Quantity::Compression)?,
            Cause::Escaped { .. } => worst(fluid, outside, Quantity::Outside)?,
            Cause::EnergyGrowth { .. } => worst(fluid, speed, Quantity::Speed)?,
            Cause::Unconverged { .. } => worst(fluid, compression, Quantity::Compression)?,
        };
        let at = position(i);
        Some(WorstParticle {
            id: particles.particle_id[i],
            position: at.iter().all(|x| x.is_finite()).then_some(at),
            quantity,
            value: value.filter(|v: &f64| v.is_finite()),
        })
    }
}

/// The particle of `candidates` with the largest `score`, with its score.
fn worst(
    candidates: impl Iterator<Item = usize>,
    score: impl Fn(usize) -> f64,
    quantity: Quantity,
) -> Option<(usize, Quantity, Option<f64>)> {
    candidates.map(|i| (i, score(i))).max_by(|a, b| a.1.total_cmp(&b.1)).map(|(i, s)| (i, quantity, Some(s)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::*;

    fn scene() -> Scene {
        parse_scene(
            std::path::Path::new("inline"),
            r#"Scene(
                name: "watch test",
                dimensions: 2,
                domain: (min: (0.0, 0.0, 0.0), max: (1.0, 2.0, 0.0)),
                spacing: 0.1,
                fluid: [(min: (0.0, 0.0, 0.0), max: (0.5, 0.5, 0.0))],
                physics: (
                    smoothing_length: Spacings(1.5),
                    equation_of_state: Tait(speed_of_sound: 20.0),
                    time_step: Adaptive(cfl: 0.2, max: 0.001),
                ),
            )"#,
        )
        .unwrap()
    }

    fn watch(initial: &Health, elastic: f64) -> Watch {
        let scene = scene();
        Watch::new(&scene, &Model::new(&scene), 25, initial, elastic)
    }

    #[test]
    fn the_allowed_gain_is_the_initial_elastic_energy_and_a_multiple_of_the_energy_scale() {
        let initial = Health { kinetic_energy: 3.0, potential_energy: 100.0, ..Health::default() };
        // 2D: m = rho0 dp^2 = 10 kg/m, M = 250 kg/m; H = 2 m along g; c0 = 20 m/s
        let mass = 250.0;
        let scale = 3.0 + 7.0 + mass * 9.81 * 2.0 + 0.5 * mass * 2.0 * 2.0;
        let allowed = watch(&initial, 7.0).allowed_gain;
        let expected = 7.0 + ENERGY_TOLERANCE * scale;
        assert!((allowed - expected).abs() < 1e-9 * scale, "{allowed} vs {expected}");
        // a negative elastic energy (background pressure) counts as none
        let none = watch(&initial, 0.0).allowed_gain;
        assert_eq!(watch(&initial, -5.0).allowed_gain, none);
    }

    #[test]
    fn each_bound_trips_with_its_cause_in_order() {
        let initial = Health { kinetic_energy: 0.0, potential_energy: 1000.0, ..Health::default() };
        let watch = watch(&initial, 20.0);
        let allowed = watch.allowed_gain;
        assert_eq!(watch.check(&initial), None);
        // energy that only decays (a settling tank) never trips it
        let settled = Health { kinetic_energy: 10.0, potential_energy: 500.0, max_compression: 0.02, ..initial };
        assert_eq!(watch.check(&settled), None);
        let just_inside = Health { kinetic_energy: 0.99 * allowed, ..initial };
        assert_eq!(watch.check(&just_inside), None);
        let gaining = Health { kinetic_energy: 1.01 * allowed, ..initial };
        assert!(matches!(watch.check(&gaining), Some(Cause::EnergyGrowth { .. })));
        let escaped = Health { escaped: 2, ..gaining };
        assert_eq!(watch.check(&escaped), Some(Cause::Escaped { particles: 2 }));
        let runaway = Health { max_compression: 1.5, ..escaped };
        assert_eq!(watch.check(&runaway), Some(Cause::DensityRunaway { compression: 1.5, bound: 1.0 }));
        let nan = Health { non_finite: 1, ..runaway };
        assert_eq!(watch.check(&nan), Some(Cause::NonFinite { particles: 1 }));
    }

    #[test]
    fn the_worst_particle_is_the_lowest_non_finite_the_most_compressed_the_furthest_out_or_the_fastest() {
        let watch = watch(&Health::default(), 0.0);
        let f4 = |x: f32, y: f32| Float4::new(x, y, 0.0, 0.0);
        // sorted order: ids 3, 0, 2, 1; the last entry is a boundary particle
        let particles = DeviceParticles {
            position: vec![
                [0.2, 0.3, 0.0, 10.0],
                [1.05, 0.3, 0.0, 10.0],
                [0.5, f32::NAN, 0.0, 10.0],
                [1.5, -0.5, 0.0, 0.0],
            ],
            velocity: vec![[0.0, 9.0, 0.0, 0.0], [1.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [99.0, 0.0, 0.0, 1.0]],
            particle_id: vec![3, 0, 2, 1],
        };
        let acceleration = vec![f4(0.0, f32::INFINITY), f4(0.0, 0.0), f4(0.0, 0.0), f4(0.0, 0.0)];
        let density = [1000.0, 2500.0, 1100.0, 9000.0];
        let pressure = [0.0; 4];
        let worst = |cause| watch.worst_particle(&cause, &particles, &acceleration, &density, &pressure).unwrap();

        let nan = worst(Cause::NonFinite { particles: 2 });
        assert_eq!((nan.id, nan.quantity, nan.value, nan.position), (2, Quantity::Position, None, None));
        let runaway = worst(Cause::DensityRunaway { compression: 1.5, bound: 1.0 });
        assert_eq!((runaway.id, runaway.quantity), (0, Quantity::Compression));
        assert!((runaway.value.unwrap() - 1.5).abs() < 1e-9);
        assert_eq!(runaway.position, Some([1.05f32 as f64, 0.3f32 as f64, 0.0]));
        let escaped = worst(Cause::Escaped { particles: 1 });
        assert_eq!((escaped.id, escaped.quantity), (0, Quantity::Outside));
        assert!((escaped.value.unwrap() - 0.05).abs() < 1e-6);
        let energy = worst(Cause::EnergyGrowth { energy: 2.0, initial: 1.0, allowed: 0.5 });
        assert_eq!((energy.id, energy.quantity, energy.value), (3, Quantity::Speed, Some(9.0)));

        let json = serde_json::to_string(&nan).unwrap();
        assert_eq!(json, r#"{"id":2,"quantity":"position"}"#);
        assert_eq!(nan.to_string(), "particle 2, position not finite");
        assert_eq!(energy.to_string(), "particle 3 at (0.2000, 0.3000, 0.0000) m, speed 9.000 m/s");
    }
}
