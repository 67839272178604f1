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
use crate::sph::simulation::{LaidOut, boundary_frame, examine};
use crate::sph::{Driven, Frame, Health, Instability, Model, Pipeline, SimulationError, Tuning, Watch, elastic_energy};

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
    cl: OpenCLSystem,
    tuning: Tuning,
    /// The scene's model and boundary set, to build larger buffers with.
    laid: LaidOut,
    pipeline: Pipeline,
    /// The scene's bound on compression, which the device watches.
    max_compression: f64,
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
    /// How many times the buffers were made larger.
    rebuilds: u32,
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
        // too many ranks for the domain: refused before the layout
        Slabs::even(axis, axis_range(&model, axis), transport.size(), halo)?;
        let mut laid = LaidOut::new(scene);
        let fluid = laid.fluid_count();
        let all = initial_particles(&mut laid);
        let elastic = elastic_energy(&model, all.iter().map(|p| p.density as f64));
        let (slabs, ranks) = (histogram(&model, axis, &all), transport.size());
        let slabs = Slabs::balanced(axis, axis_range(&model, axis), &slabs, ranks, halo)?;
        let me = transport.rank();
        let mine: Vec<Particle> = all.into_iter().filter(|p| slabs.owner(xyz(p)) == me).collect();
        let (own, with_ghosts) = with_ghosts(&transport, &slabs, halo, mine)?;
        let max_compression = scene.physics.max_compression;
        let capacity = capacity_for(with_ghosts.len(), fluid);
        let pipeline = rank_pipeline(&laid, cl, capacity, tuning, max_compression)?;
        // replaced below, once the health of all ranks' particles is known
        let placeholder = Watch::new(scene, &model, fluid, &Health::default(), elastic);
        let mut rank = Self {
            transport,
            cl: cl.clone(),
            tuning,
            fields: CarriedFields::of(&model),
            laid,
            pipeline,
            max_compression,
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
            rebuilds: 0,
        };
        rank.put(own, with_ghosts)?;
        examine(&mut rank.pipeline, false)?;
        rank.gather_health()?;
        rank.watch = Watch::new(scene, &rank.laid.model, fluid, &rank.health, elastic);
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

    /// The fluid particles this rank's buffers hold at most (its own and
    /// ghosts, with room to grow), and the device bytes of its buffers.
    pub fn capacity(&self) -> (usize, u64) {
        (self.pipeline.capacity(), self.pipeline.device_bytes())
    }

    /// The boundary particles as a frame (every rank holds them all; see
    /// `Simulation::boundary_frame`).
    pub fn boundary_frame(&self) -> Result<Frame, SimulationError> {
        boundary_frame(&self.pipeline, self.time)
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
        let pressure = self.pipeline.read_fluid(|b| &b.pressure)?;
        let all = self.fields.split(&self.pipeline.moved()?, Some(&pressure));
        let own: Vec<Particle> = all.into_iter().filter(|p| !p.is_ghost()).collect();
        let Some(parts) = self.transport.gather(encode(&own))? else {
            return Ok(None);
        };
        let mut frame = Frame::zeroed(self.time, self.fluid_total);
        for p in parts.iter().flat_map(|words| decode(words)) {
            frame.set(p.id as usize, p.position, p.velocity, p.density, p.pressure);
        }
        Ok(Some(frame))
    }

    /// The moved particles to their owners, the slab faces moved every
    /// [`REBALANCE_STEPS`], and the halos swapped anew.
    fn exchange(&mut self) -> Result<(), DistributedError> {
        let started = Instant::now();
        let mine: Vec<Particle> =
            self.fields.split(&self.pipeline.moved()?, None).into_iter().filter(|p| !p.is_ghost()).collect();
        if (self.steps + 1).is_multiple_of(REBALANCE_STEPS) {
            let axis = self.slabs.axis();
            let local: Vec<f64> = histogram(&self.laid.model, axis, &mine).iter().map(|&c| c as f64).collect();
            let counts = self.transport.all_reduce(&local, Reduce::Sum)?;
            let counts: Vec<u64> = counts.iter().map(|&c| c as u64).collect();
            self.slabs =
                Slabs::balanced(axis, axis_range(&self.laid.model, axis), &counts, self.transport.size(), self.halo)?;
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
        let (own, with_ghosts) = with_ghosts(&self.transport, &self.slabs, self.halo, stay)?;
        self.put(own, with_ghosts)?;
        self.exchange_seconds += started.elapsed().as_secs_f64();
        Ok(())
    }

    /// Puts the rank's particles on the device: its `own` first ones and
    /// the ghosts after them, in buffers made larger first (the record
    /// moved over) when they do not fit ([`capacity_for`]).
    fn put(&mut self, own: usize, particles: Vec<Particle>) -> Result<(), DistributedError> {
        if particles.len() > self.pipeline.capacity() {
            let record = self.pipeline.read_record()?;
            let capacity = capacity_for(particles.len(), self.fluid_total);
            self.pipeline = rank_pipeline(&self.laid, &self.cl, capacity, self.tuning, self.max_compression)?;
            self.pipeline.write_record(&record)?;
            self.rebuilds += 1;
        }
        self.own = own;
        self.pipeline.set_particle_count(particles.len())?;
        self.pipeline.restore_moved(&self.fields.join(&particles))?;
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
                let instability = Instability {
                    step: self.steps,
                    time: self.time,
                    cause,
                    worst: None,
                    retries: 0,
                    halvings_began_with: None,
                };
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

/// A rank's pipeline for `capacity` fluid particles: its device watches
/// all but the energy, which the host watches over all ranks together.
fn rank_pipeline(
    laid: &LaidOut,
    cl: &OpenCLSystem,
    capacity: usize,
    tuning: Tuning,
    max_compression: f64,
) -> Result<Pipeline, DistributedError> {
    let pipeline = laid.pipeline(cl, capacity, tuning)?;
    pipeline.set_watch(max_compression, 0.0, f64::INFINITY)?;
    Ok(pipeline)
}

/// A rank's particles `mine` and, after them as ghosts, those its
/// neighbours send for them: (how many are its own, all of them).
fn with_ghosts(
    transport: &impl Transport,
    slabs: &Slabs,
    halo: f64,
    mut mine: Vec<Particle>,
) -> Result<(usize, Vec<Particle>), DistributedError> {
    let (me, axis) = (transport.rank(), slabs.axis());
    let near = |face: Option<f64>, inside: &dyn Fn(f64, f64) -> bool| -> Vec<Particle> {
        face.map(|f| mine.iter().filter(|p| inside(p.coordinate(axis), f)).copied().collect()).unwrap_or_default()
    };
    let to_lower = near(slabs.lower_face(me), &|x, face| x < face + halo);
    let to_upper = near(slabs.upper_face(me), &|x, face| x >= face - halo);
    let (from_lower, from_upper) = transport.swap(encode(&to_lower), encode(&to_upper))?;
    let own = mine.len();
    mine.extend(decode(&from_lower).into_iter().chain(decode(&from_upper)).map(Particle::as_ghost));
    Ok((own, mine))
}

/// The fluid particles a rank's buffers hold for `count` of them now: a
/// quarter more (at least 256 more), so that a slab that fills up a little
/// seldom needs new buffers, and never more than all the fluid.
fn capacity_for(count: usize, total: usize) -> usize {
    (count + (count / 4).max(256)).min(total).max(count)
}

/// The fluid of a laid-out scene as particles (ids in layout order), at
/// rest density's start: what `Pipeline::upload` puts on the device. The
/// host copy is handed over, not kept.
fn initial_particles(laid: &mut LaidOut) -> Vec<Particle> {
    let f4 = |v: &ocl::prm::Float4| [v[0], v[1], v[2], v[3]];
    let (position, velocity, density) =
        (std::mem::take(&mut laid.position), std::mem::take(&mut laid.velocity), std::mem::take(&mut laid.density));
    (0..position.len())
        .map(|i| Particle {
            position: f4(&position[i]),
            velocity: f4(&velocity[i]),
            id: i as u32,
            density: density[i],
            density_rate: 0.0,
            pressure: 0.0,
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use super::super::transport::Threads;
    use super::*;
    use crate::scene::load_scene;
    use crate::test_device::opencl;

    #[test]
    fn a_rank_holds_buffers_for_its_share_and_makes_them_larger_when_it_outgrows_them() {
        assert_eq!(capacity_for(100, 10_000), 356);
        assert_eq!(capacity_for(4000, 10_000), 5000);
        assert_eq!(capacity_for(9000, 10_000), 10_000);
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dam_break_2d.ron");
        let scene = load_scene(&path).unwrap().at_spacing(0.04).unwrap();
        let cl = opencl();
        let transport = Threads::ranks(1, Duration::from_secs(5)).pop().unwrap();
        let mut rank = Rank::new(cl, &scene, Tuning::for_device(cl.device()), transport, None).unwrap();
        let own = rank.fields.split(&rank.pipeline.moved().unwrap(), None);
        assert_eq!(rank.pipeline.capacity(), capacity_for(own.len(), own.len()));
        // the rank's own particles and as many ghosts again (copies moved up by a metre)
        let mut more = own.clone();
        more.extend(
            own.iter().map(|p| {
                Particle { position: [p.position[0], p.position[1] + 1.0, 0.0, p.position[3]], ..*p }.as_ghost()
            }),
        );
        let record = rank.pipeline.read_record().unwrap();
        rank.fluid_total = more.len();
        rank.put(own.len(), more.clone()).unwrap();
        assert_eq!(rank.pipeline.read_record().unwrap(), record, "the record moves to the larger buffers");
        assert_eq!((rank.rebuilds, rank.counts()), (1, (own.len(), own.len())));
        assert!(rank.pipeline.capacity() >= more.len());
        assert_eq!(rank.fields.split(&rank.pipeline.moved().unwrap(), None), more);
    }
}
