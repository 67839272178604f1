//! One rank of a distributed run: the particles of its slab and, as
//! ghosts, those of its neighbours' within a halo of its faces, stepped by
//! the same pipeline as a run on one device.
//!
//! A step: the time step is the least any rank chose; every rank moves its
//! particles (`integrate`); the particles that left a slab go to the rank
//! whose slab they entered, with their ids and all their state; each rank
//! sends the particles within a halo of a face to the rank beyond it, as
//! ghosts; then the neighbours, forces and health of the moved state
//! (`examine`), with the ghosts as neighbours. The health of all ranks
//! together runs the watch. A ghost carries its owner's whole state (its
//! density rate and predicted pressure too), so a rank computes what its
//! own particles see of it as the owner would; what the ghosts themselves
//! get is dropped at the next exchange.
//!
//! This is the correct-first form: the state goes through the host every
//! step, and every rank holds buffers for all the fluid. The time step has
//! no retries: a failed step stops every rank.

use std::time::Instant;

use thiserror::Error;

use engine::compute::{ComputeError, OpenCLSystem};

use super::particles::{CarriedFields, Particle, decode, encode};
use super::slabs::{SlabError, Slabs, split_axis};
use super::transport::{Reduce, Transport, TransportError};
use crate::scene::Scene;
use crate::sph::interrupt::stop_requested;
use crate::sph::simulation::{Start, examine};
use crate::sph::{
    Carried, Driven, Frame, Health, Instability, Model, Pipeline, SimulationError, Tuning, Watch, elastic_energy,
    mass_of,
};

#[derive(Debug, Error)]
pub enum DistributedError {
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    #[error(transparent)]
    Compute(#[from] ComputeError),
    #[error(transparent)]
    Transport(#[from] TransportError),
    #[error(transparent)]
    Slabs(#[from] SlabError),
    #[error(
        "DFSPH cannot run distributed yet: its pressure solve iterates over the neighbours within a step, \
         which would need a halo exchange per iteration; use a weakly compressible model (an equation of state)"
    )]
    Dfsph,
    #[error(
        "the halo of {halo:.5} m is narrower than this model needs, {needed:.5} m ({radii} support radius{plural} of {support:.5} m)"
    )]
    HaloTooNarrow { halo: f64, needed: f64, radii: u32, plural: &'static str, support: f64 },
}

/// Steps between two moves of the slab faces (to even out the particle counts).
pub const REBALANCE_STEPS: u64 = 100;

/// The halo a model needs, and in support radii: one with the fused
/// interaction, whose forces take the neighbours' pressures predicted from
/// the state a ghost brings with it; two when the forces take the
/// densities of this step's first pass (summation, or the continuity
/// density's separate rate pass), which a ghost gets here from neighbours
/// of its own.
pub fn halo_needed(model: &Model) -> (f64, u32) {
    let radii = if model.fused() { 1 } else { 2 };
    (radii as f64 * model.kernel.support_radius, radii)
}

/// One rank of a distributed run (see the module's documentation).
pub struct Rank<T: Transport> {
    transport: T,
    model: Model,
    pipeline: Pipeline,
    fields: CarriedFields,
    slabs: Slabs,
    halo: f64,
    watch: Watch,
    fluid_total: usize,
    /// This rank's own particles (the ghosts follow them in the buffers).
    own: usize,
    time: f64,
    steps: u64,
    /// The time step of the next step, the least of all ranks', and of the last one.
    next_dt: f32,
    last_dt: f64,
    /// Of all ranks' own particles together.
    health: Health,
    /// Wall seconds spent in exchanges (host copies and transport).
    exchange_seconds: f64,
}

impl<T: Transport> Rank<T> {
    /// Lays the scene out (every rank the whole of it), cuts it into
    /// balanced slabs along its longest non-periodic axis, keeps this
    /// rank's slab and its ghosts, and checks the initial state of all.
    /// `halo`: its width in metres, at least [`halo_needed`] (which it is
    /// when not given).
    pub fn new(
        cl: &OpenCLSystem,
        scene: &Scene,
        tuning: Tuning,
        transport: T,
        halo: Option<f64>,
    ) -> Result<Self, DistributedError> {
        let model = Model::new(scene);
        if model.dfsph() {
            return Err(DistributedError::Dfsph);
        }
        let (needed, radii) = halo_needed(&model);
        let halo = halo.unwrap_or(needed);
        if halo < needed * (1.0 - 1e-9) {
            let plural = if radii == 1 { "" } else { "es" };
            let support = model.kernel.support_radius;
            return Err(DistributedError::HaloTooNarrow { halo, needed, radii, plural, support });
        }
        let grid = &model.grid;
        let axis = split_axis(grid.size, grid.periodic, grid.dimensions)?;
        Slabs::even(axis, (grid.min[axis], grid.min[axis] + grid.size[axis]), transport.size(), halo)?;
        let Start { model, pipeline, fluid, .. } = Start::new(cl, scene, tuning)?;
        let fields = CarriedFields::of(&model);
        let start = pipeline.carried()?;
        let all = fields.split(&start);
        let elastic = elastic_energy(&model, start.density.iter().map(|&rho| rho as f64));
        // replaced below, once the health of all ranks' particles is known
        let placeholder = Watch::new(scene, &model, fluid, &Health::default(), elastic);
        let slabs =
            Slabs::balanced(axis, axis_range(&model, axis), &histogram(&model, axis, &all), transport.size(), halo)?;
        let mut rank = Self {
            transport,
            model,
            pipeline,
            fields,
            slabs,
            halo,
            watch: placeholder,
            fluid_total: fluid,
            own: 0,
            time: 0.0,
            steps: 0,
            next_dt: 0.0,
            last_dt: 0.0,
            health: Health::default(),
            exchange_seconds: 0.0,
        };
        let me = rank.transport.rank();
        let mine: Vec<Particle> = all.into_iter().filter(|p| rank.slabs.owner(xyz(p)) == me).collect();
        rank.install(mine, &start)?;
        // the energy is watched on the host, over all ranks; the device watches the rest
        rank.pipeline.set_watch(scene.physics.max_compression, 0.0, f64::INFINITY)?;
        examine(&mut rank.pipeline, false)?;
        rank.gather_health()?;
        rank.watch = Watch::new(scene, &rank.model, fluid, &rank.health, elastic);
        rank.check()?;
        Ok(rank)
    }

    /// One step on every rank.
    pub fn step(&mut self) -> Result<(), DistributedError> {
        let mut record = self.pipeline.read_record()?;
        record.next_dt = self.next_dt;
        self.pipeline.write_record(&record)?;
        self.pipeline.begin_batch(f64::INFINITY, 1.0)?;
        self.pipeline.integrate()?;
        self.exchange()?;
        examine(&mut self.pipeline, true)?;
        self.gather_health()?;
        self.check()
    }

    /// Steps until `max_steps` more are taken or the clock reaches `until` seconds.
    pub fn advance(&mut self, max_steps: u64, until: f64) -> Result<(), DistributedError> {
        let first = self.steps;
        while self.steps - first < max_steps && self.time < until - 1e-12 {
            self.step()?;
        }
        Ok(())
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The health of all ranks' particles together.
    pub fn health(&self) -> &Health {
        &self.health
    }

    pub fn rank(&self) -> usize {
        self.transport.rank()
    }

    pub fn transport(&self) -> &T {
        &self.transport
    }

    /// The time step the last step took (s).
    pub fn last_dt(&self) -> f64 {
        self.last_dt
    }

    /// Fluid particles over all ranks.
    pub fn fluid_count(&self) -> usize {
        self.fluid_total
    }

    /// Boundary particles (every rank holds them all).
    pub fn boundary_count(&self) -> usize {
        self.pipeline.boundary_count()
    }

    /// This rank's own particles, and its ghosts.
    pub fn counts(&self) -> (usize, usize) {
        (self.own, self.pipeline.particle_count() - self.own)
    }

    pub fn slabs(&self) -> &Slabs {
        &self.slabs
    }

    /// Wall seconds this rank spent exchanging particles so far.
    pub fn exchange_seconds(&self) -> f64 {
        self.exchange_seconds
    }

    /// All ranks' particles, ordered by particle id, on rank 0 (`None` on the others).
    pub fn frame(&self) -> Result<Option<Frame>, DistributedError> {
        let own: Vec<Particle> =
            self.fields.split(&self.pipeline.carried()?).into_iter().filter(|p| !p.is_ghost()).collect();
        let Some(parts) = self.transport.gather(encode(&own))? else {
            return Ok(None);
        };
        let n = self.fluid_total;
        let mut frame = Frame {
            time: self.time,
            position: vec![[0.0; 3]; n],
            velocity: vec![[0.0; 3]; n],
            density: vec![0.0; n],
            pressure: vec![0.0; n],
            mass: vec![0.0; n],
        };
        for p in parts.iter().flat_map(|words| decode(words)) {
            let id = p.id as usize;
            frame.position[id] = xyz(&p).map(f64::from);
            frame.velocity[id] = [p.velocity[0], p.velocity[1], p.velocity[2]].map(f64::from);
            frame.density[id] = p.density as f64;
            frame.pressure[id] = p.pressure as f64;
            frame.mass[id] = mass_of(p.position) as f64;
        }
        Ok(Some(frame))
    }

    /// The moved particles to their owners, the slab faces moved every
    /// [`REBALANCE_STEPS`], and the halos swapped anew.
    fn exchange(&mut self) -> Result<(), DistributedError> {
        let started = Instant::now();
        let state = self.pipeline.carried()?;
        let mine: Vec<Particle> = self.fields.split(&state).into_iter().filter(|p| !p.is_ghost()).collect();
        if (self.steps + 1).is_multiple_of(REBALANCE_STEPS) {
            let axis = self.slabs.axis();
            let local: Vec<f64> = histogram(&self.model, axis, &mine).iter().map(|&c| c as f64).collect();
            let counts = self.transport.all_reduce(&local, Reduce::Sum)?;
            let counts: Vec<u64> = counts.iter().map(|&c| c as u64).collect();
            self.slabs =
                Slabs::balanced(axis, axis_range(&self.model, axis), &counts, self.transport.size(), self.halo)?;
        }
        let me = self.transport.rank();
        // a particle moves less than a halo in a step: its owner is a neighbour
        let owner = |p: &Particle| self.slabs.owner(xyz(p)).clamp(me.saturating_sub(1), me + 1);
        let (mut stay, mut lower, mut upper) = (Vec::new(), Vec::new(), Vec::new());
        for p in mine {
            match owner(&p) {
                r if r < me => lower.push(p),
                r if r > me => upper.push(p),
                _ => stay.push(p),
            }
        }
        let (from_lower, from_upper) = self.transport.swap(encode(&lower), encode(&upper))?;
        stay.extend(decode(&from_lower));
        stay.extend(decode(&from_upper));
        self.install(stay, &state)?;
        self.exchange_seconds += started.elapsed().as_secs_f64();
        Ok(())
    }

    /// Puts this rank's own particles `mine` and the ghosts its neighbours
    /// send for them on the device (with the placeholders and record of `like`).
    fn install(&mut self, mut mine: Vec<Particle>, like: &Carried) -> Result<(), DistributedError> {
        let me = self.transport.rank();
        let axis = self.slabs.axis();
        let near = |face: Option<f64>, inside: &dyn Fn(f64, f64) -> bool| -> Vec<Particle> {
            face.map(|f| mine.iter().filter(|p| inside(p.coordinate(axis), f)).copied().collect()).unwrap_or_default()
        };
        let halo = self.halo;
        let to_lower = near(self.slabs.lower_face(me), &|x, face| x < face + halo);
        let to_upper = near(self.slabs.upper_face(me), &|x, face| x >= face - halo);
        let (from_lower, from_upper) = self.transport.swap(encode(&to_lower), encode(&to_upper))?;
        self.own = mine.len();
        mine.extend(decode(&from_lower).into_iter().chain(decode(&from_upper)).map(Particle::as_ghost));
        self.pipeline.set_particle_count(mine.len())?;
        self.pipeline.restore_carried(&self.fields.join(&mine, like))?;
        Ok(())
    }

    /// Reads this rank's record and combines its health and time step with
    /// the other ranks'.
    fn gather_health(&mut self) -> Result<(), DistributedError> {
        let record = self.pipeline.read_record()?;
        let h = record.health();
        let maxima = [h.max_speed, h.max_acceleration, h.max_compression, -(record.next_dt as f64)];
        let maxima = self.transport.all_reduce(&maxima, Reduce::Max)?;
        let sums = [h.non_finite as f64, h.escaped as f64, h.kinetic_energy, h.potential_energy];
        let sums = self.transport.all_reduce(&sums, Reduce::Sum)?;
        self.health = Health {
            max_speed: maxima[0],
            max_acceleration: maxima[1],
            max_compression: maxima[2],
            non_finite: sums[0] as u64,
            escaped: sums[1] as u64,
            kinetic_energy: sums[2],
            potential_energy: sums[3],
        };
        // the least of f32 time steps, exactly
        self.next_dt = (-maxima[3]) as f32;
        self.time = record.time();
        self.steps += record.steps as u64;
        self.last_dt = record.last_dt as f64;
        Ok(())
    }

    fn check(&self) -> Result<(), DistributedError> {
        match self.watch.check(&self.health) {
            None => Ok(()),
            Some(cause) => {
                let instability = Instability { step: self.steps, time: self.time, cause, worst: None, retries: 0 };
                Err(SimulationError::Unstable(Box::new(instability)).into())
            }
        }
    }
}

impl From<DistributedError> for SimulationError {
    fn from(e: DistributedError) -> Self {
        match e {
            DistributedError::Simulation(e) => e,
            other => SimulationError::Distributed(Box::new(other)),
        }
    }
}

/// Steps a batch holds at most between two looks of [`drive`]: its progress and its stop.
const BATCH_STEPS: u64 = 16;

impl<T: Transport> Driven for Rank<T> {
    fn steps(&self) -> u64 {
        self.steps
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn batch_steps(&self) -> u64 {
        BATCH_STEPS
    }

    fn advance(&mut self, max_steps: u64, until: f64) -> Result<(), SimulationError> {
        Ok(Rank::advance(self, max_steps, until)?)
    }

    fn frame(&self) -> Result<Option<Frame>, SimulationError> {
        Ok(Rank::frame(self)?)
    }

    /// Asked for on any rank: all ranks stop at the same step.
    fn stop_requested(&self) -> Result<bool, SimulationError> {
        let asked = if stop_requested() { 1.0 } else { 0.0 };
        let any = self.transport.all_reduce(&[asked], Reduce::Max).map_err(DistributedError::from)?;
        Ok(any[0] > 0.0)
    }
}

fn xyz(p: &Particle) -> [f32; 3] {
    [p.position[0], p.position[1], p.position[2]]
}

/// The grid's extent along `axis`.
fn axis_range(model: &Model, axis: usize) -> (f64, f64) {
    (model.grid.min[axis], model.grid.min[axis] + model.grid.size[axis])
}

/// How many of `particles` lie in each grid cell along `axis`.
fn histogram(model: &Model, axis: usize, particles: &[Particle]) -> Vec<u64> {
    let (min, max) = axis_range(model, axis);
    let bins = model.grid.cells[axis].max(1);
    let mut counts = vec![0u64; bins];
    for p in particles {
        let t = (p.coordinate(axis) - min) / (max - min) * bins as f64;
        counts[(t.max(0.0) as usize).min(bins - 1)] += 1;
    }
    counts
}
