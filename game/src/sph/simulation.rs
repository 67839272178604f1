//! `Simulation`: the front type of the SPH step (`advance()`), owning the
//! device pipeline, the clock, the instability watch and, with the adaptive
//! time step, the snapshot that lets a failed step be retried.
//!
//! Steps are enqueued in batches without a read between them: the time
//! step, the clock and the watch run on the device (kernels/step_control.cl)
//! and the host reads the step record once per batch. A batch stops on the
//! device at the first step that fails the watch or reaches the batch's
//! target time, so a run stops, samples and fails at the same step as if
//! every step were checked.

use std::time::Instant;

use ocl::prm::Float4;
use thiserror::Error;

use engine::compute::{ComputeError, OpenCLSystem};

use super::checkpoint::{self, Checkpoint, HostState};
use super::dfsph;
use super::step_record::WatchCode;
use super::{
    Backoff, BoundarySet, BufferPlan, Counts, FluidView, Health, Instability, Model, Pipeline, Placement, Snapshot,
    SnapshotParts, SolverStats, StepRecord, StepStatus, Tuning, ViewField, Watch, elastic_energy, mass_of,
    packed_position,
};
use crate::scene::{DensityMethod, Layout, PressureSolver, Scene, count_boundary, fluid_upper_bound, initial_pressure};

#[derive(Debug, Error)]
pub enum SimulationError {
    #[error(transparent)]
    Compute(#[from] ComputeError),
    #[error(
        "the scene needs {needed_mib:.0} MiB of device memory for {particles} particles, but {device} has {available_mib:.0} MiB{hint}"
    )]
    TooLarge { particles: usize, needed_mib: f64, available_mib: f64, device: String, hint: String },
    #[error("{0}")]
    Unstable(Box<Instability>),
    /// A rank of a distributed run could not go on (other than by an instability).
    #[error(transparent)]
    Distributed(Box<super::distributed::DistributedError>),
}

/// The fluid particles of one moment, indexed by particle id (0..fluid count).
#[derive(Clone, Debug, Default)]
pub struct Frame {
    pub time: f64,
    pub position: Vec<[f64; 3]>,
    pub velocity: Vec<[f64; 3]>,
    pub density: Vec<f64>,
    pub pressure: Vec<f64>,
    /// kg (kg/m in 2D); constant per particle, but not the same for all
    /// (a continuity scene starts each at its hydrostatic density).
    pub mass: Vec<f64>,
}

impl Frame {
    /// `n` particles at `time`, all zero, to be filled by id ([`Frame::set`]).
    pub(super) fn zeroed(time: f64, n: usize) -> Self {
        Frame {
            time,
            position: vec![[0.0; 3]; n],
            velocity: vec![[0.0; 3]; n],
            density: vec![0.0; n],
            pressure: vec![0.0; n],
            mass: vec![0.0; n],
        }
    }

    /// Particle `id` as the device holds it (the mass in the position's w).
    pub(super) fn set(&mut self, id: usize, position: [f32; 4], velocity: [f32; 4], density: f32, pressure: f32) {
        self.position[id] = [position[0], position[1], position[2]].map(f64::from);
        self.velocity[id] = [velocity[0], velocity[1], velocity[2]].map(f64::from);
        self.density[id] = density as f64;
        self.pressure[id] = pressure as f64;
        self.mass[id] = mass_of(position) as f64;
    }
}

/// Where a run stood at a check its state passed the watch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Passed {
    pub steps: u64,
    pub time: f64,
    pub health: Health,
}

/// The share of a batch's time its check (the host's read of the record and,
/// with retries, the snapshot) may take: the batch is made long enough.
const CHECK_SHARE: f64 = 0.05;

/// The most steps enqueued between two checks.
pub const MAX_BATCH_STEPS: u64 = 256;

/// How many steps a batch holds: enough that the check costs at most
/// `CHECK_SHARE` of the steps it covers.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Batching {
    /// Wall seconds of one check, measured at the start.
    check: f64,
    /// Wall seconds per step, from the last batch (0 before the first).
    step: f64,
}

impl Batching {
    fn steps(&self) -> u64 {
        if self.step <= 0.0 {
            return 1;
        }
        ((self.check / (CHECK_SHARE * self.step)).ceil() as u64).clamp(1, MAX_BATCH_STEPS)
    }

    /// A batch of `steps` steps took `wall` seconds, its check included.
    fn observe(&mut self, steps: u64, wall: f64) {
        if steps > 0 {
            self.step = ((wall - self.check) / steps as f64).max(wall / steps as f64 * 0.5).max(1e-9);
        }
    }
}

/// One SPH simulation of one scene on one device.
pub struct Simulation {
    scene: Scene,
    model: Model,
    pipeline: Pipeline,
    fluid_count: usize,
    /// The static boundary particles' positions (for drawing walls).
    boundary_positions: Vec<[f32; 3]>,
    time: f64,
    steps: u64,
    last_dt: f64,
    /// Of the current state.
    health: Health,
    /// The clock and health at the last check the state passed.
    passed: Passed,
    watch: Watch,
    /// The state and record at the start of the batch in flight (adaptive time step only).
    snapshot: Option<Snapshot>,
    backoff: Backoff,
    retries: u32,
    /// What failed the batch that began the current halvings (the report of
    /// a failure they end in names it).
    halvings_began_with: Option<super::Cause>,
    batching: Batching,
    /// The instability the simulation stopped at: its state is the failed one.
    failure: Option<Box<Instability>>,
    /// DFSPH's iterations so far (None without DFSPH).
    solver: Option<SolverStats>,
}

impl Simulation {
    /// Checks that the scene fits the device, lays out the particles,
    /// builds the kernels for the scene's model and uploads the state.
    pub fn new(cl: &OpenCLSystem, scene: &Scene) -> Result<Self, SimulationError> {
        Self::with_tuning(cl, scene, Tuning::for_device(cl.device()))
    }

    /// As [`Simulation::new`], with the device launch choices given.
    pub fn with_tuning(cl: &OpenCLSystem, scene: &Scene, tuning: Tuning) -> Result<Self, SimulationError> {
        let laid = LaidOut::new(scene);
        let placement = check_fits(cl, &laid.model, laid.counts)?;
        let fluid = laid.fluid_count();
        let mut pipeline = laid.pipeline(cl, fluid, tuning)?;
        let ids: Vec<u32> = (0..fluid as u32).collect();
        pipeline.upload(&laid.position, &laid.velocity, &ids, &laid.density)?;
        let LaidOut { model, boundary_positions, .. } = laid;
        let mut snapshot = model.keeps_snapshot().then(|| pipeline.new_snapshot(placement)).transpose()?;
        // the initial state's health (the energy bound follows from it)
        pipeline.set_watch(scene.physics.max_compression, 0.0, f64::INFINITY)?;
        examine(&mut pipeline, false)?;
        let record = pipeline.read_record()?;
        let health = record.health();
        let density = pipeline.read_fluid(|b| &b.state.density)?;
        let elastic = elastic_energy(&model, density.iter().map(|&rho| rho as f64));
        let watch = Watch::new(scene, &model, fluid, &health, elastic);
        let (max_compression, initial_energy, allowed_gain) = watch.bounds();
        pipeline.set_watch(max_compression, initial_energy, allowed_gain)?;
        let batching = Batching { check: measure_check(&mut pipeline, snapshot.as_mut())?, step: 0.0 };
        let model_dfsph = model.dfsph();
        let mut sim = Self {
            scene: scene.clone(),
            model,
            pipeline,
            fluid_count: fluid,
            boundary_positions,
            time: 0.0,
            steps: 0,
            last_dt: record.next_dt as f64,
            health,
            passed: Passed { steps: 0, time: 0.0, health },
            watch,
            snapshot,
            backoff: Backoff::default(),
            retries: 0,
            halvings_began_with: None,
            batching,
            failure: None,
            solver: model_dfsph.then(SolverStats::default),
        };
        if let Some(cause) = sim.watch.check(&health) {
            sim.failure = Some(sim.instability(cause)?);
        }
        Ok(sim)
    }

    /// Advances by one time step ([`Simulation::advance`]).
    pub fn step(&mut self) -> Result<(), SimulationError> {
        self.advance(1, f64::INFINITY)
    }

    /// Advances by up to `max_steps` time steps, stopping after the first
    /// step that reaches `until` seconds (or at once if the clock is there).
    /// Every step is checked: a NaN or infinity, a density runaway
    /// (compression over the scene's `max_compression`), fluid outside the
    /// domain or mechanical energy growing without a source ([`Watch`])
    /// fails it. With the adaptive time step a failed batch is put back from
    /// the snapshot of its start and stepped again one step at a time
    /// with dt halved, up to `MAX_HALVINGS` times, and dt grows back
    /// afterwards ([`Backoff`]); with a fixed one, or when the halvings run
    /// out, it returns [`SimulationError::Unstable`] with the step, the time,
    /// the cause and the worst particle, and the simulation holds the failed
    /// state (a further call fails again). The initial state is checked by
    /// the first call.
    pub fn advance(&mut self, max_steps: u64, until: f64) -> Result<(), SimulationError> {
        if let Some(failure) = &self.failure {
            return Err(SimulationError::Unstable(failure.clone()));
        }
        let first = self.steps;
        while self.steps - first < max_steps && self.time < until - 1e-12 {
            if self.backoff.factor() < 1.0 {
                self.careful_step(until)?;
            } else {
                let left = max_steps - (self.steps - first);
                let steps = left.min(self.batching.steps()).min(self.predicted_steps(until));
                self.batch(steps, until)?;
            }
        }
        Ok(())
    }

    /// Steps enough, at the last time step, to reach `until` (and one more,
    /// for the steps shrinking on the way; the device stops at the target).
    fn predicted_steps(&self, until: f64) -> u64 {
        if !until.is_finite() || self.last_dt <= 0.0 {
            return u64::MAX;
        }
        ((until - self.time) / self.last_dt).ceil().max(0.0) as u64 + 1
    }

    /// The steps the next batch holds, at most: as many as make its check cheap.
    pub fn batch_steps(&self) -> u64 {
        self.batching.steps()
    }

    /// `steps` steps without a read, then the check.
    fn batch(&mut self, steps: u64, until: f64) -> Result<(), SimulationError> {
        let started = Instant::now();
        self.pipeline.begin_batch(until, 1.0)?;
        if let Some(snapshot) = &mut self.snapshot {
            self.pipeline.save_state(snapshot)?;
        }
        for _ in 0..steps {
            one_step(&mut self.pipeline)?;
        }
        let record = self.pipeline.read_record()?;
        self.batching.observe(steps, started.elapsed().as_secs_f64());
        if record.status() != StepStatus::Failed {
            self.take(&record);
            self.adapt_solver_budget(&record);
            return Ok(());
        }
        if let (Some(snapshot), WatchCode::SolverBudget) = (&self.snapshot, record.watch_code()) {
            // a solve needed more iterations than were enqueued: the batch again, with twice as many
            self.pipeline.restore_state(snapshot)?;
            examine(&mut self.pipeline, false)?;
            let wider = self.pipeline.solver_budget().map(dfsph::Budgets::doubled);
            self.pipeline.set_solver_budget(wider);
            return Ok(());
        }
        let Some(snapshot) = &self.snapshot else {
            self.take(&record);
            return Err(self.fail(&record)?);
        };
        // back to the batch's start, to step on one step at a time with dt halved
        self.halvings_began_with = self.watch.cause_of(&record);
        self.pipeline.restore_state(snapshot)?;
        examine(&mut self.pipeline, false)?;
        self.retries += 1;
        self.backoff.halve();
        Ok(())
    }

    /// DFSPH with retries: after a batch that passed, as many iterations
    /// for each solve as that solve took and some more ([`dfsph::budget`]);
    /// a short one is run again with twice as many ([`Simulation::batch`]).
    /// Without a snapshot to run a batch again from, every solve gets all
    /// its iterations.
    fn adapt_solver_budget(&mut self, record: &StepRecord) {
        if let (Some(_), PressureSolver::Dfsph { max_iterations, .. }) = (&self.snapshot, self.model.pressure_solver) {
            self.pipeline.set_solver_budget(Some(dfsph::Budgets::after(record, max_iterations)));
        }
    }

    /// One checked step with the backed-off time step: retried from its
    /// snapshot with dt halved until it passes or the halvings run out.
    /// DFSPH's solves get all their iterations.
    fn careful_step(&mut self, until: f64) -> Result<(), SimulationError> {
        self.pipeline.set_solver_budget(None);
        let snapshot = self.snapshot.as_mut().expect("a backed-off time step is adaptive, with a snapshot");
        self.pipeline.begin_batch(until, self.backoff.factor())?;
        self.pipeline.save_state(snapshot)?;
        loop {
            one_step(&mut self.pipeline)?;
            let record = self.pipeline.read_record()?;
            if record.status() != StepStatus::Failed {
                self.backoff.grow();
                self.take(&record);
                return Ok(());
            }
            if !self.backoff.halve() {
                self.take(&record);
                return Err(self.fail(&record)?);
            }
            self.retries += 1;
            self.pipeline.restore_state(snapshot)?;
            examine(&mut self.pipeline, false)?;
            self.pipeline.begin_batch(until, self.backoff.factor())?;
        }
    }

    /// The clock and health of a record read at the end of a batch.
    fn take(&mut self, record: &StepRecord) {
        if let Some(solver) = &mut self.solver {
            solver.add(record);
        }
        self.time = record.time();
        self.steps += record.steps as u64;
        if record.steps > 0 {
            self.last_dt = record.last_dt as f64;
        }
        self.health = record.health();
        if record.status() != StepStatus::Failed {
            self.passed = Passed { steps: self.steps, time: self.time, health: self.health };
        }
    }

    /// The instability of a failed record, kept: the state stays the failed one.
    fn fail(&mut self, record: &StepRecord) -> Result<SimulationError, SimulationError> {
        let cause = self.watch.cause_of(record).expect("a failed record has a cause");
        let instability = self.instability(cause)?;
        self.failure = Some(instability.clone());
        Ok(SimulationError::Unstable(instability))
    }

    /// The instability of the current state, with its worst particle (read
    /// back from the device: only a failed step pays for it).
    fn instability(&self, cause: super::Cause) -> Result<Box<Instability>, SimulationError> {
        let particles = self.pipeline.read_state()?;
        let acceleration = self.pipeline.read_fluid(|b| b.acceleration())?;
        let density = self.pipeline.read_fluid(|b| &b.state.density)?;
        let pressure = self.pipeline.read_fluid(|b| &b.pressure)?;
        let worst = self.watch.worst_particle(&cause, &particles, &acceleration, &density, &pressure);
        let halvings_began_with = self.halvings_began_with.clone().filter(|first| first.check() != cause.check());
        Ok(Box::new(Instability {
            step: self.steps,
            time: self.time,
            cause,
            worst,
            retries: self.retries,
            halvings_began_with,
        }))
    }

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn pipeline(&self) -> &Pipeline {
        &self.pipeline
    }

    pub fn pipeline_mut(&mut self) -> &mut Pipeline {
        &mut self.pipeline
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }

    pub fn last_dt(&self) -> f64 {
        self.last_dt
    }

    /// Maxima, counts and energies over the fluid in the current state.
    pub fn health(&self) -> &Health {
        &self.health
    }

    /// The instability the simulation stopped at, if it did (its state is
    /// the failed one; every further step returns it again).
    pub fn failure(&self) -> Option<&Instability> {
        self.failure.as_deref()
    }

    /// Turns the watch's energy check off from the next step on (NaN,
    /// compression and escape are still watched): a run the energy check
    /// stopped is run on so, to see whether it was failing.
    pub fn ignore_energy_growth(&mut self) -> Result<(), SimulationError> {
        self.watch.ignore_energy();
        let (max_compression, initial_energy, allowed_gain) = self.watch.bounds();
        Ok(self.pipeline.set_watch(max_compression, initial_energy, allowed_gain)?)
    }

    /// How far the mechanical energy has risen over its start, in units of
    /// the gain the watch allows (over 1 the energy check trips).
    pub fn energy_gain(&self) -> f64 {
        self.watch.energy_gain(&self.health)
    }

    /// DFSPH's iterations per step so far (None without DFSPH).
    pub fn solver_stats(&self) -> Option<&SolverStats> {
        self.solver.as_ref()
    }

    /// Retries with a halved time step so far (a step retried twice counts 2).
    pub fn retries(&self) -> u32 {
        self.retries
    }

    /// The whole state of the run, to go on from later
    /// ([`Simulation::resume`]); `samplers` is the caller's own state.
    pub fn checkpoint(&self, samplers: Vec<u8>) -> Result<Checkpoint, SimulationError> {
        Ok(Checkpoint {
            fingerprint: checkpoint::fingerprint(&self.scene),
            host: HostState {
                time: self.time,
                steps: self.steps,
                last_dt: self.last_dt,
                retries: self.retries,
                halvings: self.backoff.halvings(),
                halvings_began_with: self.halvings_began_with.clone(),
                health: self.health,
                passed: self.passed,
            },
            device: self.pipeline.carried()?,
            samplers,
        })
    }

    /// The simulation of `scene` as `saved` left it: its next step is the
    /// one the saved run would have taken (bit for bit on the same device).
    pub fn resume(cl: &OpenCLSystem, scene: &Scene, saved: &Checkpoint) -> Result<Self, SimulationError> {
        let mut sim = Self::new(cl, scene)?;
        // the saved state, its neighbour search made for its order (the
        // saved order is sorted already, so the search's gather keeps it),
        // then the state again: the gather took the twin, where the
        // acceleration lives; DFSPH's factors are made anew for its solves
        sim.pipeline.restore_carried(&saved.device)?;
        sim.pipeline.find_neighbours(false)?;
        sim.pipeline.restore_carried(&saved.device)?;
        if sim.model.dfsph() {
            sim.pipeline.compute_forces(false)?;
        }
        let h = &saved.host;
        sim.time = h.time;
        sim.steps = h.steps;
        sim.last_dt = h.last_dt;
        sim.retries = h.retries;
        sim.backoff = Backoff::with_halvings(h.halvings);
        sim.halvings_began_with = h.halvings_began_with.clone();
        sim.health = h.health;
        sim.passed = h.passed;
        sim.failure = None;
        Ok(sim)
    }

    /// The clock and health at the last check the state passed (the current
    /// ones unless the run failed).
    pub fn last_passed(&self) -> &Passed {
        &self.passed
    }

    pub fn fluid_count(&self) -> usize {
        self.fluid_count
    }

    /// Device bytes of every buffer (sort scratch included), the retry
    /// snapshot's when it is kept on the device.
    pub fn device_bytes(&self) -> u64 {
        let on_device = self.snapshot.as_ref().filter(|s| s.placement() == Placement::Device);
        self.pipeline.device_bytes() + on_device.map_or(0, Snapshot::bytes)
    }

    /// The retry snapshot: where it is kept and its bytes (None with a fixed time step).
    pub fn snapshot(&self) -> Option<(Placement, u64)> {
        self.snapshot.as_ref().map(|s| (s.placement(), s.bytes()))
    }

    /// Where the moving obstacles' boundary particles are now, with the
    /// walls' (read from the device), or `None` when nothing moves and
    /// [`Simulation::boundary_positions`] holds.
    pub fn moving_boundary_positions(&self) -> Result<Option<Vec<[f32; 3]>>, SimulationError> {
        if !self.model.moving_bodies {
            return Ok(None);
        }
        Ok(Some(stored_boundary(&self.pipeline)?.iter().map(|p| [p[0], p[1], p[2]]).collect()))
    }

    /// Where the boundary particles (walls, obstacles) started; only moving
    /// obstacles' move ([`Simulation::moving_boundary_positions`]).
    pub fn boundary_positions(&self) -> &[[f32; 3]] {
        &self.boundary_positions
    }

    /// Fluid and boundary particles.
    pub fn particle_count(&self) -> usize {
        self.fluid_count + self.boundary_positions.len()
    }

    /// The fluid as a viewer draws it: four buffers read in device order
    /// (about 5x cheaper than [`Simulation::frame`] at 1M particles,
    /// BENCHMARKS.md).
    pub fn fluid_view(&self) -> Result<FluidView, SimulationError> {
        let position = self.pipeline.read_fluid(|b| &b.state.position)?;
        let velocity = self.pipeline.read_fluid(|b| &b.state.velocity)?;
        let density = self.pipeline.read_fluid(|b| &b.state.density)?;
        let pressure = self.pipeline.read_fluid(|b| &b.pressure)?;
        let n = self.fluid_count;
        let mut view = FluidView {
            positions: Vec::with_capacity(n),
            speeds: Vec::with_capacity(n),
            densities: Vec::with_capacity(n),
            pressures: Vec::with_capacity(n),
        };
        for i in 0..n {
            let (p, v) = (position[i], velocity[i]);
            view.positions.push([p[0], p[1], p[2]]);
            view.speeds.push((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
            view.densities.push(density[i]);
            view.pressures.push(pressure[i]);
        }
        Ok(view)
    }

    /// The fluid as the renderer draws it, packed on the device: each
    /// particle's position and `field` in one copy (into `points`, reused
    /// from frame to frame).
    pub fn packed_view(&mut self, field: ViewField, points: &mut Vec<[f32; 4]>) -> Result<(), SimulationError> {
        Ok(self.pipeline.read_view(field, points)?)
    }

    /// Reads the fluid back, ordered by particle id, with the density and
    /// pressure of the current state.
    pub fn frame(&self) -> Result<Frame, SimulationError> {
        let state = self.pipeline.read_state()?;
        let density = self.pipeline.read_fluid(|b| &b.state.density)?;
        let pressure = self.pipeline.read_fluid(|b| &b.pressure)?;
        let mut frame = Frame::zeroed(self.time, self.fluid_count);
        for (i, &id) in state.particle_id.iter().enumerate() {
            frame.set(id as usize, state.position[i], state.velocity[i], density[i], pressure[i]);
        }
        Ok(frame)
    }

    /// The boundary particles (walls and obstacles) as a frame, in the order
    /// the device stores them: at rest, at rest density and without
    /// pressure of their own, each with the mass its neighbours see
    /// (Akinci's weight with summation density).
    pub fn boundary_frame(&self) -> Result<Frame, SimulationError> {
        boundary_frame(&self.pipeline, self.time)
    }
}

/// The boundary particles of `pipeline` as a frame at `time` (see
/// [`Simulation::boundary_frame`]).
pub(super) fn boundary_frame(pipeline: &Pipeline, time: f64) -> Result<Frame, SimulationError> {
    let points = stored_boundary(pipeline)?;
    Ok(Frame {
        time,
        position: points.iter().map(|p| [p[0] as f64, p[1] as f64, p[2] as f64]).collect(),
        velocity: vec![[0.0; 3]; points.len()],
        density: vec![pipeline.model().rest_density; points.len()],
        pressure: vec![0.0; points.len()],
        mass: points.iter().map(|&p| mass_of(p.into()) as f64).collect(),
    })
}

/// The boundary particles as the device stores them now (position, weight).
fn stored_boundary(pipeline: &Pipeline) -> Result<Vec<Float4>, SimulationError> {
    let mut stored = pipeline.read(|b| &b.boundary_position)?;
    stored.truncate(pipeline.boundary_count());
    Ok(stored)
}

/// A scene laid out on the host, before any device work: its model, its
/// boundary set and its fluid at the start (ids in layout order).
pub(super) struct LaidOut {
    pub model: Model,
    /// The scene's counts, the fluid's at its upper bound (the memory check's).
    pub counts: Counts,
    boundary: Vec<Float4>,
    walls: Vec<Float4>,
    body: Vec<u32>,
    obstacles: Vec<Float4>,
    motion: Vec<Float4>,
    motion_table: Vec<Float4>,
    damping: Vec<Float4>,
    /// The fluid particles' positions (with their masses), velocities and densities.
    pub position: Vec<Float4>,
    pub velocity: Vec<Float4>,
    pub density: Vec<f32>,
    /// The static boundary particles' positions (for drawing walls).
    pub boundary_positions: Vec<[f32; 3]>,
}

impl LaidOut {
    pub fn new(scene: &Scene) -> Self {
        let model = Model::new(scene);
        let layout = Layout::new(scene);
        let obstacles: Vec<Float4> = scene
            .obstacles
            .iter()
            .flat_map(|o| match scene.dimensions {
                // a 2D obstacle spans the plane z = 0
                2 => [[o.min[0], o.min[1], -1.0], [o.max[0], o.max[1], 1.0]],
                _ => [o.min, o.max],
            })
            .map(|p| Float4::new(p[0] as f32, p[1] as f32, p[2] as f32, 0.0))
            .collect();
        let fluid = layout.fluid_count;
        let scale = model.volume_scale();
        let boundary: Vec<Float4> = (fluid..layout.len())
            .map(|i| packed_position(layout.positions[i], model.rest_density * layout.volumes[i] * scale))
            .collect();
        let walls: Vec<Float4> =
            layout.walls[fluid..].iter().map(|site| packed_position(site.normal, site.depth)).collect();
        let body = if model.moving_bodies { layout.bodies[fluid..].to_vec() } else { Vec::new() };
        let (records, rows) = Model::motion_records(scene);
        let float4s =
            |v: Vec<[f32; 4]>| -> Vec<Float4> { v.into_iter().map(|m| Float4::new(m[0], m[1], m[2], m[3])).collect() };
        let (motion, motion_table) = (float4s(records), float4s(rows));
        let damping = float4s(Model::damping_records(scene));
        let density = initial_density(scene, &model, &layout);
        let (position, velocity) = initial_state(&layout, &density, scale);
        let density: Vec<f32> = density[..fluid].iter().map(|&rho| rho as f32).collect();
        let boundary_positions = layout.positions[fluid..].iter().map(|p| p.map(|x| x as f32)).collect();
        let counts = scene_counts(scene);
        Self {
            model,
            counts,
            boundary,
            walls,
            body,
            obstacles,
            motion,
            motion_table,
            damping,
            position,
            velocity,
            density,
            boundary_positions,
        }
    }

    pub fn fluid_count(&self) -> usize {
        self.position.len()
    }

    /// Checks that buffers for `capacity` fluid particles fit the device,
    /// then builds the kernels for the model, allocates them and stores the
    /// boundary. The fluid is uploaded by the caller.
    pub fn pipeline(&self, cl: &OpenCLSystem, capacity: usize, tuning: Tuning) -> Result<Pipeline, SimulationError> {
        check_fits(cl, &self.model, Counts { fluid: capacity, ..self.counts })?;
        let boundary_set = BoundarySet {
            position: &self.boundary,
            wall: &self.walls,
            body: &self.body,
            obstacles: &self.obstacles,
            motion: &self.motion,
            motion_table: &self.motion_table,
            damping: &self.damping,
        };
        Ok(Pipeline::new(cl, &self.model, capacity, boundary_set, tuning)?)
    }
}

/// One step: move, find the neighbours of the moved state, its forces and
/// health, advance the clock and watch it.
pub(super) fn one_step(pipeline: &mut Pipeline) -> Result<(), ComputeError> {
    pipeline.integrate()?;
    examine(pipeline, true)
}

/// The neighbours, forces and health of the pipeline's current state (the
/// clock advanced by the step that led to it, with `advance`).
pub(super) fn examine(pipeline: &mut Pipeline, advance: bool) -> Result<(), ComputeError> {
    pipeline.find_neighbours(advance)?;
    pipeline.compute_forces(advance)?;
    pipeline.finish_step(advance)
}

/// Wall seconds a check costs: the read of the record once the queue is
/// idle and, with retries, the snapshot the batch starts with (the least
/// of a few tries).
fn measure_check(pipeline: &mut Pipeline, mut snapshot: Option<&mut Snapshot>) -> Result<f64, ComputeError> {
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        pipeline.read_record()?;
        let started = Instant::now();
        if let Some(snapshot) = snapshot.as_deref_mut() {
            pipeline.save_state(snapshot)?;
        }
        pipeline.read_record()?;
        best = best.min(started.elapsed().as_secs_f64());
    }
    Ok(best)
}

/// Each fluid particle starts at the hydrostatic density at its depth under
/// the top of its block along gravity ([`Model::hydrostatic_density`]), so a
/// column at rest starts in equilibrium; boundary particles start at rho0.
/// With the continuity equation the pressure an initial velocity field needs
/// is added ([`initial_pressure`]: a Taylor-Green vortex starts on its own
/// pressure field instead of sending out an acoustic wave).
/// The continuity equation carries it from there; a summation finds it
/// again from the masses (see [`initial_state`]).
fn initial_density(scene: &Scene, model: &Model, layout: &Layout) -> Vec<f64> {
    let g = model.gravity;
    let g_norm = g.iter().map(|x| x * x).sum::<f64>().sqrt();
    let down = if g_norm > 0.0 { g.map(|x| x / g_norm) } else { [0.0; 3] };
    let continuity = matches!(model.density, DensityMethod::Continuity { .. });
    let mut density = vec![model.rest_density; layout.len()];
    let mut index = 0;
    for block in &scene.fluid {
        // the block's highest point along -g
        let top = (0..3).map(|a| if down[a] < 0.0 { block.max[a] } else { block.min[a] } * -down[a]).sum::<f64>();
        for p in layout.positions[..layout.fluid_count].iter().skip(index) {
            let inside = (0..3).all(|a| p[a] >= block.min[a] && p[a] <= block.max[a]);
            if !inside {
                break;
            }
            let height = -(0..3).map(|a| p[a] * down[a]).sum::<f64>();
            let mut rho = model.hydrostatic_density(g_norm, (top - height).max(0.0));
            let flow = initial_pressure(block.velocity, model.rest_density, *p);
            if continuity && flow != 0.0 {
                rho = model.density_of_pressure(model.pressure(rho) + flow);
            }
            density[index] = rho;
            index += 1;
        }
    }
    density
}

/// Fluid positions carry the particle's weight in w: its mass, its initial
/// density times its lattice cell's volume (m = rho V), so the lattice sums
/// to the density it starts at; a uniform mass rho0 V on a uniform lattice
/// would leave the carried hydrostatic density and the particles'
/// arrangement out of step, and the pressure gradient of the symmetric form
/// 2-3% too weak at rest (the tank then settled with its pressure up to 3%
/// over its weight). A boundary particle's is rho0 V_b, the mass of the
/// fluid its lattice cell would hold at rest (summation density replaces it
/// by Akinci's Psi_b, kernels/density.cl).
/// `volume_scale` ([`Model::volume_scale`]) scales every volume.
fn initial_state(layout: &Layout, density: &[f64], volume_scale: f64) -> (Vec<Float4>, Vec<Float4>) {
    let fluid = 0..layout.fluid_count;
    let mass = |i: usize| density[i] * layout.volumes[i] * volume_scale;
    let position = fluid.clone().map(|i| packed_position(layout.positions[i], mass(i))).collect();
    let velocity =
        fluid.map(|i| layout.velocities[i]).map(|v| Float4::new(v[0] as f32, v[1] as f32, v[2] as f32, 0.0)).collect();
    (position, velocity)
}

/// Refuses, before any allocation, a scene that does not fit the device.
/// The device memory a scene needs, found without a device: every buffer
/// and the sort's scratch, and the largest single allocation (the octant
/// map's neighbour lists).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MemoryEstimate {
    pub counts: Counts,
    pub bytes: u64,
    pub largest_allocation: u64,
    /// The retry snapshot's (0 with a fixed time step): on the device
    /// where it fits besides `bytes`, else in host memory.
    pub snapshot_bytes: u64,
}

impl MemoryEstimate {
    /// For `scene`, counting its particles by arithmetic (the fluid's
    /// upper bound) as the refusal before allocation does.
    pub fn of(scene: &Scene) -> Self {
        Self::for_counts(&Model::new(scene), scene_counts(scene))
    }

    fn for_counts(model: &Model, counts: Counts) -> Self {
        let plan = BufferPlan::new(model, counts);
        // the sort's scratch: keys and values twins and its per-tile histogram
        let bytes = plan.device_bytes() + 9 * counts.fluid.max(counts.boundary) as u64;
        let largest_allocation = counts.fluid as u64 * 4 * plan.list_slots as u64;
        let snapshot_bytes = if model.keeps_snapshot() { SnapshotParts::of(model).bytes(counts.fluid) } else { 0 };
        Self { counts, bytes, largest_allocation, snapshot_bytes }
    }
}

/// What the buffers of `scene` hold, its particles counted by arithmetic
/// (the fluid's upper bound), as the refusal before allocation needs them.
fn scene_counts(scene: &Scene) -> Counts {
    let (records, rows) = Model::motion_records(scene);
    Counts {
        fluid: fluid_upper_bound(scene) as usize,
        boundary: count_boundary(scene),
        obstacles: scene.obstacles.len(),
        motion_records: records.len(),
        motion_rows: rows.len(),
        damping_zones: scene.damping.len(),
    }
}

/// The share of a device's memory a run may take (the rest is the
/// driver's, the display's and other programs').
pub const DEVICE_MEMORY_SHARE: f64 = 0.9;

/// Refuses a scene whose buffers do not fit the device; else says where
/// its retry snapshot goes: on the device where it fits besides them.
fn check_fits(cl: &OpenCLSystem, model: &Model, counts: Counts) -> Result<Placement, SimulationError> {
    let device = cl.device();
    let plan = BufferPlan::new(model, counts);
    let MemoryEstimate { bytes: needed, largest_allocation: largest, snapshot_bytes, .. } =
        MemoryEstimate::for_counts(model, counts);
    let room = DEVICE_MEMORY_SHARE * device.global_memory_bytes as f64;
    let too_big = needed as f64 > room || largest > device.max_allocation_bytes;
    if too_big {
        let mib = |b: u64| b as f64 / (1u64 << 20) as f64;
        let advice = if plan.list_slots > 0 {
            "; coarsen `spacing` or lower `physics.neighbours_to_find`"
        } else {
            "; coarsen `spacing`"
        };
        let hint = if largest > device.max_allocation_bytes {
            format!(
                " (the neighbour map alone is {:.0} MiB, over the device's largest allocation of {:.0} MiB){advice}",
                mib(largest),
                mib(device.max_allocation_bytes)
            )
        } else {
            advice.to_string()
        };
        return Err(SimulationError::TooLarge {
            particles: counts.fluid + counts.boundary,
            needed_mib: mib(needed),
            available_mib: mib(device.global_memory_bytes),
            device: device.label(),
            hint,
        });
    }
    // the packed view the renderer and the previews read, made when first drawn
    let view = (size_of::<Float4>() * counts.fluid) as u64;
    Ok(snapshot_placement(needed + view, snapshot_bytes, device.global_memory_bytes))
}

/// The retry snapshot goes on the device where it fits within 90% of the
/// device's memory besides the `needed` bytes, else to host memory (its
/// largest buffer, the positions, is no larger than the state's).
pub(super) fn snapshot_placement(needed: u64, snapshot: u64, global_memory: u64) -> Placement {
    let room = DEVICE_MEMORY_SHARE * global_memory as f64;
    if (needed + snapshot) as f64 <= room { Placement::Device } else { Placement::Host }
}
