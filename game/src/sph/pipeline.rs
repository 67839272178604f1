//! The kernel pipeline on the device, one kernel per stage, run in order on
//! one in-order queue. With the octant map it is the thesis's pipeline
//! (find_voxel_neighbours, hash_particles, the sort, sort_post_pass,
//! find_index, index_post_pass, neighbour_map, compute_density_pressure,
//! compute_acceleration, integrate); the cell list needs no neighbour map
//! and builds the cell table in one pass.
//! Nothing is read back during a step: the clock and the watch live in the
//! step record (kernels/step_control.cl), which the host reads once per
//! batch of steps.

use ocl::builders::BufferCmd;
use ocl::enums::{ProfilingInfo, ProfilingInfoResult};
use ocl::prm::Float4;
use ocl::{Buffer, Event, Program};

use engine::compute::{ComputeError, KernelSource, OpenCLSystem, RadixSort, fitting_work_group_size};

use super::bodies::Bodies;
use super::buffers::{BufferPlan, Counts, STATE_ARGUMENTS, buffer};
use super::dfsph::{Budgets, DfsphSolver, Solve};
use super::kernel_args::{Binding, NamedKernel};
use super::model::HEALTH_GROUP;
use super::snapshot::{Placement, Snapshot, SnapshotParts};
use super::{Buffers, Health, Model, STEP_RECORD_SOURCE, Stage, StageTimings, StepRecord, Tuning};
use crate::scene::{DensityMethod, NeighbourSearch};

macro_rules! source {
    ($file:literal) => {
        KernelSource { name: concat!("kernels/", $file), text: include_str!(concat!("../../../kernels/", $file)) }
    };
}

/// The OpenCL C sources of the step, in build order.
pub const SOURCES: [KernelSource; 18] = [
    STEP_RECORD_SOURCE,
    source!("common.cl"),
    source!("smoothing.cl"),
    source!("equation_of_state.cl"),
    source!("search.cl"),
    source!("health.cl"),
    source!("step_control.cl"),
    source!("grid.cl"),
    source!("motion.cl"),
    source!("neighbours.cl"),
    source!("pressure_term.cl"),
    source!("viscosity_term.cl"),
    source!("density.cl"),
    source!("forces.cl"),
    source!("dfsph.cl"),
    source!("integrate.cl"),
    source!("shifting.cl"),
    source!("view.cl"),
];

/// Work-group size of `finish_step` (FINISH_GROUP in kernels/step_control.cl).
const FINISH_GROUP: usize = 256;

/// The quantity a packed view carries beside each position (kernels/view.cl).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewField {
    Speed = 0,
    Density = 1,
    Pressure = 2,
}

impl ViewField {
    const ALL: [(ViewField, &'static str); 3] = [
        (ViewField::Speed, "VIEW_SPEED"),
        (ViewField::Density, "VIEW_DENSITY"),
        (ViewField::Pressure, "VIEW_PRESSURE"),
    ];
}

/// A position as the kernels store it: xyz in metres and, in w, the
/// particle's mass as its neighbours see it (`mass_of` in kernels/common.cl).
pub fn packed_position(p: [f64; 3], mass: f64) -> Float4 {
    Float4::new(p[0] as f32, p[1] as f32, p[2] as f32, mass as f32)
}

/// The mass a stored position carries (`mass_of` in kernels/common.cl).
pub fn mass_of(position: [f32; 4]) -> f32 {
    position[3]
}

/// The particle state read back, fluid only, in sorted order.
#[derive(Clone, Debug, Default)]
pub struct DeviceParticles {
    pub position: Vec<[f32; 4]>,
    pub velocity: Vec<[f32; 4]>,
    pub particle_id: Vec<u32>,
}

/// The kernels of the step, each bound to the buffers by argument name.
struct Kernels {
    hash_particles: NamedKernel,
    sort_post_pass: NamedKernel,
    cell_table: CellTable,
    /// The octant map only.
    neighbour_map: Option<NamedKernel>,
    /// compute_density_pressure (summation), compute_dfsph_factor (DFSPH),
    /// compute_density_rate (continuity) or compute_interaction
    /// (continuity, fused).
    density: NamedKernel,
    /// None with the fused interaction, which finds the forces with the density rate.
    compute_acceleration: Option<NamedKernel>,
    integrate: NamedKernel,
    reduce_health: NamedKernel,
    finish_step: NamedKernel,
    begin_batch: NamedKernel,
    /// Particle shifting only.
    compute_shift: Option<NamedKernel>,
    apply_shift: Option<NamedKernel>,
    /// DFSPH only.
    dfsph: Option<DfsphSolver>,
}

impl Kernels {
    fn all(&self) -> impl Iterator<Item = &NamedKernel> {
        [
            Some(&self.hash_particles),
            Some(&self.sort_post_pass),
            self.cell_table.kernels()[0],
            self.cell_table.kernels()[1],
            self.neighbour_map.as_ref(),
            Some(&self.density),
            self.compute_acceleration.as_ref(),
            Some(&self.integrate),
            Some(&self.reduce_health),
            Some(&self.finish_step),
            Some(&self.begin_batch),
            self.compute_shift.as_ref(),
            self.apply_shift.as_ref(),
        ]
        .into_iter()
        .flatten()
        .chain(self.dfsph.iter().flat_map(|solver| solver.kernels()))
    }
}

/// How the cell table of sorted keys is built: with the octant map the
/// thesis's stages, a fill, find_index (the starts of the keys present) and
/// index_post_pass (the empty keys); with the cell list one pass,
/// find_cell_starts (a binary search per key).
pub(super) struct CellTable {
    /// find_index or find_cell_starts.
    starts: NamedKernel,
    /// index_post_pass (the thesis's).
    empty: Option<NamedKernel>,
}

impl CellTable {
    pub(super) fn new(
        search: NeighbourSearch,
        kernel: &dyn Fn(&'static str) -> Result<NamedKernel, ComputeError>,
    ) -> Result<Self, ComputeError> {
        Ok(match search {
            NeighbourSearch::OctantMap => {
                CellTable { starts: kernel("find_index")?, empty: Some(kernel("index_post_pass")?) }
            }
            NeighbourSearch::CellList => CellTable { starts: kernel("find_cell_starts")?, empty: None },
        })
    }

    pub(super) fn kernels(&self) -> [Option<&NamedKernel>; 2] {
        [Some(&self.starts), self.empty.as_ref()]
    }

    /// Enqueues the table `table` (as the kernels are bound) of `particles`
    /// sorted keys, `entries` long.
    pub(super) fn build(
        &self,
        launcher: &mut Launcher,
        table: &Buffer<u32>,
        particles: usize,
        entries: usize,
    ) -> Result<(), ComputeError> {
        match &self.empty {
            Some(empty) => {
                launcher.buffer(Stage::FindIndex, table.cmd().fill(u32::MAX, None), "clearing cell starts")?;
                launcher.launch(Stage::FindIndex, &self.starts, particles)?;
                launcher.launch(Stage::IndexPostPass, empty, entries)
            }
            None => launcher.launch(Stage::FindIndex, &self.starts, entries),
        }
    }
}

/// Enqueues one of ocl's buffer commands (a copy, fill, read or write:
/// builders of their own types, each with `enew` and `enq`) through
/// `Launcher::timed`.
macro_rules! timed_buffer_command {
    ($launcher:expr, $stage:expr, $cmd:expr, $doing:expr) => {{
        let cmd = $cmd;
        $launcher
            .timed($stage, |event| match event {
                Some(event) => cmd.enew(event).enq(),
                None => cmd.enq(),
            })
            .map_err(ocl_err($doing))
    }};
}

/// Enqueues kernels with the tuned work-group size, and buffer commands,
/// recording an event per command and its stage while timings are on.
pub(super) struct Launcher {
    work_group: usize,
    pending: Option<Vec<(Stage, Event)>>,
}

impl Launcher {
    pub(super) fn launch(&mut self, stage: Stage, kernel: &NamedKernel, items: usize) -> Result<(), ComputeError> {
        let global = items.max(1).next_multiple_of(self.work_group);
        self.launch_sized(stage, kernel, global, self.work_group)
    }

    pub(super) fn launch_sized(
        &mut self,
        stage: Stage,
        kernel: &NamedKernel,
        global: usize,
        local: usize,
    ) -> Result<(), ComputeError> {
        let cmd = kernel.kernel().cmd().global_work_size(global).local_work_size(local);
        // SAFETY: every argument is bound (NamedKernel::new) to a buffer sized
        // for the work-items launched, which check their index.
        self.timed(stage, |event| match event {
            Some(event) => unsafe { cmd.enew(event).enq() },
            None => unsafe { cmd.enq() },
        })
        .map_err(|e| ComputeError::ocl(format!("running {}", kernel.name()), e))
    }

    /// Runs `enqueue`, handing it an event to fill, kept under `stage`,
    /// while timings are on.
    fn timed(&mut self, stage: Stage, enqueue: impl FnOnce(Option<&mut Event>) -> ocl::Result<()>) -> ocl::Result<()> {
        match &mut self.pending {
            Some(pending) => {
                let mut event = Event::empty();
                enqueue(Some(&mut event))?;
                pending.push((stage, event));
                Ok(())
            }
            None => enqueue(None),
        }
    }

    /// A blocking read of the start of `buffer` into `into` (nothing when it is empty).
    pub(super) fn read<T: ocl::OclPrm>(
        &mut self,
        stage: Stage,
        buffer: &Buffer<T>,
        into: &mut [T],
        doing: &'static str,
    ) -> Result<(), ComputeError> {
        if into.is_empty() {
            return Ok(());
        }
        timed_buffer_command!(self, stage, buffer.read(into), doing)
    }

    /// A blocking write of `data` to the start of `buffer` (nothing when it is empty).
    pub(super) fn write<T: ocl::OclPrm>(
        &mut self,
        stage: Stage,
        buffer: &Buffer<T>,
        data: &[T],
        doing: &'static str,
    ) -> Result<(), ComputeError> {
        if data.is_empty() {
            return Ok(());
        }
        timed_buffer_command!(self, stage, buffer.write(data), doing)
    }

    /// A copy or fill.
    pub(super) fn buffer<T: ocl::OclPrm>(
        &mut self,
        stage: Stage,
        cmd: BufferCmd<T>,
        doing: &'static str,
    ) -> Result<(), ComputeError> {
        timed_buffer_command!(self, stage, cmd, doing)
    }
}

/// The device side of the step.
pub struct Pipeline {
    cl: OpenCLSystem,
    model: Model,
    buffers: Buffers,
    sort: RadixSort,
    kernels: Kernels,
    launcher: Launcher,
    timings: Option<StageTimings>,
    interleaved: bool,
    /// The scene index (among the boundary particles given) of each boundary
    /// particle, in the order they are stored (sorted by cell once).
    boundary_order: Vec<u32>,
    program: Program,
    /// The packed view and its kernel, made when a view is first asked for.
    view: Option<(Buffer<Float4>, NamedKernel)>,
    /// Moving obstacles only.
    bodies: Option<Bodies>,
}

fn ocl_err<E: std::fmt::Display>(doing: &'static str) -> impl Fn(E) -> ComputeError {
    move |e| ComputeError::ocl(doing, e)
}

/// What one step leaves on the device for the next: the fluid state, the
/// accelerations `integrate` applies, the pressures, the fused pass's
/// density rate and predicted pressure, the shift and the step record
/// (`Pipeline::carried`; a checkpoint holds it).
#[derive(Clone, Debug, PartialEq)]
pub struct Carried {
    pub position: Vec<Float4>,
    pub velocity: Vec<Float4>,
    pub particle_id: Vec<u32>,
    pub density: Vec<f32>,
    pub acceleration: Vec<Float4>,
    pub pressure: Vec<f32>,
    pub density_rate: Vec<f32>,
    pub predicted_pressure: Vec<f32>,
    pub shift: Vec<Float4>,
    /// DFSPH's stiffness of the last solves, by particle id (warm starts).
    pub carried_stiffness: Vec<f32>,
    pub record: StepRecord,
}

/// What the fluid carries from one step's `integrate` into the next
/// step's `examine`: the state and, with the fused interaction, the density
/// rate its pressure prediction extrapolates with. The rest (forces,
/// pressures, the shift) `examine` makes anew; the record stays on the
/// device. A rank of a distributed run reads this back, trades particles
/// and halos, and puts it back ([`Pipeline::restore_moved`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Moved {
    pub position: Vec<Float4>,
    pub velocity: Vec<Float4>,
    pub particle_id: Vec<u32>,
    pub density: Vec<f32>,
    /// One entry without the fused interaction.
    pub density_rate: Vec<f32>,
}

/// The boundary particles given to [`Pipeline::new`]: each one's position
/// and weight (xyz, w), its wall site (the wall's normal into the fluid,
/// xyz, and the particle's depth below the wall's surface, w; `WallSite`)
/// and its moving body (`Layout::bodies`; empty when nothing moves); and
/// the obstacles' boxes (min, max pairs) with the obstacles' and the tank's
/// motions (`Model::motion_records`, empty when nothing moves).
#[derive(Clone, Copy, Debug, Default)]
pub struct BoundarySet<'a> {
    pub position: &'a [Float4],
    pub wall: &'a [Float4],
    pub body: &'a [u32],
    pub obstacles: &'a [Float4],
    pub motion: &'a [Float4],
    /// The motion tables' rows (time, x, y, z), all tables one after the other.
    pub motion_table: &'a [Float4],
    /// And beside the boundary, the damping zones (`Model::damping_records`).
    pub damping: &'a [Float4],
}

impl Pipeline {
    /// Builds the program for `model`, allocates the buffers for
    /// `fluid_count` fluid particles and stores the boundary particles
    /// (sorted by cell, with summation density given Akinci's weights).
    /// The fluid state is uploaded by [`Pipeline::upload`].
    pub fn new(
        cl: &OpenCLSystem,
        model: &Model,
        fluid_count: usize,
        boundary: BoundarySet,
        tuning: Tuning,
    ) -> Result<Self, ComputeError> {
        let obstacles = boundary.obstacles;
        let mut defines = model.defines();
        defines.set("NEIGHBOURS_INTERLEAVED", tuning.interleaved_neighbours as u32);
        defines.set("BOUNDARY_PARTICLES", (!boundary.position.is_empty()) as u32);
        for (field, name) in ViewField::ALL {
            defines.set(name, field as u32);
        }
        let program = cl.build_program(&SOURCES, &defines)?;
        let counts = Counts {
            fluid: fluid_count,
            boundary: boundary.position.len(),
            obstacles: obstacles.len() / 2,
            motion_records: boundary.motion.len(),
            motion_rows: boundary.motion_table.len(),
            damping_zones: boundary.damping.len() / 2,
        };
        let (motion, table, damping) = (boundary.motion, boundary.motion_table, boundary.damping);
        let buffers = Buffers::new(cl.queue(), BufferPlan::new(model, counts), obstacles, motion, table, damping)?;
        let kernels = Kernels::new(&program, cl, &buffers, model)?;
        let names: Vec<&str> = kernels.all().filter(|k| k.has("particle_count")).map(|k| k.name()).collect();
        let work_group = fitting_work_group_size(cl, &program, &names, tuning.work_group)?;
        let mut pipeline = Self {
            cl: cl.clone(),
            model: model.clone(),
            sort: RadixSort::new(cl)?,
            buffers,
            kernels,
            launcher: Launcher { work_group, pending: None },
            timings: None,
            interleaved: tuning.interleaved_neighbours,
            boundary_order: Vec::new(),
            program: program.clone(),
            view: None,
            bodies: None,
        };
        if model.search == NeighbourSearch::OctantMap {
            let voxel =
                NamedKernel::new(&program, cl.queue(), "find_voxel_neighbours", |n| pipeline.buffers.binding(n))?;
            pipeline.launcher.launch(Stage::HashParticles, &voxel, model.grid.cell_count())?;
        }
        pipeline.store_boundary(&program, boundary)?;
        pipeline.write_record(&StepRecord::start())?;
        Ok(pipeline)
    }

    /// Sorts the boundary particles by cell key on the device (the same
    /// `cell_of` in f32 as the fluid's search), stores them and their wall
    /// sites in that order with their cell table and, with summation
    /// density, their weights.
    fn store_boundary(&mut self, program: &Program, boundary: BoundarySet) -> Result<(), ComputeError> {
        let count = boundary.position.len();
        if count == 0 {
            // no boundary particles: every start is 0 (index_post_pass of nothing)
            return self
                .buffers
                .boundary_cell_start
                .cmd()
                .fill(0, None)
                .enq()
                .map_err(ocl_err("clearing the boundary cells"));
        }
        let queue = self.cl.queue();
        let given: Buffer<Float4> = buffer(queue, count)?;
        given.write(boundary.position).enq().map_err(ocl_err("uploading the boundary particles"))?;
        let keys: Buffer<u32> = buffer(queue, count)?;
        let index: Buffer<u32> = buffer(queue, count)?;
        let b = &self.buffers;
        // the grid kernels, bound to the boundary set's buffers instead of the fluid's
        let bind = |name: &str| match name {
            "position" => Some(Binding::Float4s(&given)),
            "particle_cell" => Some(Binding::Uints(&keys)),
            "particle_index" => Some(Binding::Uints(&index)),
            "cell_start" => Some(Binding::Uints(&b.boundary_cell_start)),
            "particle_count" => Some(Binding::Uint(count as u32)),
            other => b.binding(other),
        };
        let kernel = |name| NamedKernel::new(program, queue, name, bind);
        let hash = kernel("hash_particles")?;
        let cell_table = CellTable::new(self.model.search, &kernel)?;
        self.launcher.launch(Stage::HashParticles, &hash, count)?;
        self.sort.sort(&keys, &index, count, self.model.grid.key_bits())?;
        let mut order = vec![0u32; count];
        index.read(&mut order).enq().map_err(ocl_err("reading the boundary order"))?;
        let sorted = |given: &[Float4]| -> Vec<Float4> { order.iter().map(|&i| given[i as usize]).collect() };
        let b = &self.buffers;
        b.boundary_position
            .write(&sorted(boundary.position))
            .enq()
            .map_err(ocl_err("uploading the boundary particles"))?;
        b.boundary_wall.write(&sorted(boundary.wall)).enq().map_err(ocl_err("uploading the boundary's wall sites"))?;
        let b = &self.buffers;
        cell_table.build(&mut self.launcher, &b.boundary_cell_start, count, b.plan.cell_table)?;
        // Akinci's weights with summation density; DFSPH's walls are as deep
        // as the support, and their lattice volumes sum to rest density as the bulk does
        if self.model.density == DensityMethod::Summation && !self.model.dfsph() {
            let volume = NamedKernel::new(program, queue, "compute_boundary_volume", |n| self.buffers.binding(n))?;
            self.launcher.launch(Stage::DensityPressure, &volume, count)?;
        }
        if self.model.moving_bodies {
            self.store_bodies(program, boundary, &order)?;
        }
        self.boundary_order = order;
        self.cl.finish()
    }

    /// Moving obstacles: the boundary set as stored (position and weight,
    /// wall site) becomes its rest state, with each particle's body in that
    /// order, and the obstacles' motions and boxes at rest go up beside it.
    fn store_bodies(&mut self, program: &Program, boundary: BoundarySet, order: &[u32]) -> Result<(), ComputeError> {
        let b = &self.buffers;
        let doing = "storing the moving bodies";
        b.boundary_position.copy(&b.boundary_rest, None, None).enq().map_err(ocl_err(doing))?;
        b.boundary_wall.copy(&b.boundary_rest_wall, None, None).enq().map_err(ocl_err(doing))?;
        let body: Vec<u32> = order.iter().map(|&i| boundary.body.get(i as usize).copied().unwrap_or(0)).collect();
        b.boundary_body.write(&body).enq().map_err(ocl_err(doing))?;
        b.obstacles.copy(&b.obstacles_rest, None, None).enq().map_err(ocl_err(doing))?;
        self.bodies = Bodies::new(program, self.cl.queue(), &self.model, &self.buffers)?;
        Ok(())
    }

    /// The fluid particles the step runs over ([`Pipeline::set_particle_count`]).
    pub fn particle_count(&self) -> usize {
        self.buffers.active
    }

    /// The fluid particles the buffers hold at most.
    pub fn capacity(&self) -> usize {
        self.buffers.plan.counts.fluid
    }

    /// Runs the step over the first `count` fluid particles of the buffers
    /// (a rank of a distributed run: its own particles and its ghosts),
    /// at most [`Pipeline::capacity`]. Their state is put there by
    /// [`Pipeline::restore_carried`].
    pub fn set_particle_count(&mut self, count: usize) -> Result<(), ComputeError> {
        if count > self.capacity() {
            let why = format!("{count} fluid particles for buffers of {}", self.capacity());
            return Err(ComputeError::ocl("setting the particle count", why));
        }
        self.buffers.active = count;
        const COUNTED: [&str; 2] = ["particle_count", "groups"];
        for kernel in self.kernels.all().chain(self.view.as_ref().map(|(_, kernel)| kernel)) {
            kernel.rebind(&COUNTED, |name| self.buffers.binding(name))?;
        }
        Ok(())
    }

    pub fn boundary_count(&self) -> usize {
        self.buffers.plan.counts.boundary
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Device bytes of all buffers and the sort's scratch.
    pub fn device_bytes(&self) -> u64 {
        self.buffers.device_bytes() + self.sort.device_bytes()
    }

    /// Device bytes of the sort's scratch (it grows to the largest sort so far).
    pub fn sort_bytes(&self) -> u64 {
        self.sort.device_bytes()
    }

    /// Starts (or restarts) timing every stage with device events.
    pub fn enable_timings(&mut self) {
        self.timings = Some(StageTimings::default());
        self.launcher.pending = Some(Vec::new());
        self.sort.set_profiling(true);
    }

    pub fn timings(&self) -> Option<&StageTimings> {
        self.timings.as_ref()
    }

    /// Writes the fluid state (unsorted is fine: the next step sorts it).
    pub fn upload(
        &mut self,
        position: &[Float4],
        velocity: &[Float4],
        particle_id: &[u32],
        density: &[f32],
    ) -> Result<(), ComputeError> {
        let state = &self.buffers.state;
        state.density.write(density).enq().map_err(ocl_err("uploading densities"))?;
        state.position.write(position).enq().map_err(ocl_err("uploading positions"))?;
        state.velocity.write(velocity).enq().map_err(ocl_err("uploading velocities"))?;
        state.particle_id.write(particle_id).enq().map_err(ocl_err("uploading particle ids"))?;
        // no rate yet to predict the first pressures with
        self.buffers.density_rate.cmd().fill(0.0, None).enq().map_err(ocl_err("clearing the density rate"))
    }

    /// Stages 2-7: hash, sort, reorder, cell table and (octant map) the
    /// neighbour map. `advance`: the state was just moved by a step (the
    /// fused interaction predicts its pressures over that step).
    pub fn find_neighbours(&mut self, advance: bool) -> Result<(), ComputeError> {
        if let Some(bodies) = &self.bodies {
            bodies.update(&mut self.launcher, &mut self.sort, &self.buffers, advance)?;
        }
        let n = self.particle_count();
        self.launcher.launch(Stage::HashParticles, &self.kernels.hash_particles, n)?;
        self.sort_by_cell()?;
        let reorder = &self.kernels.sort_post_pass;
        reorder.set_arg("advance", Binding::Uint(advance as u32))?;
        self.launcher.launch(Stage::SortPostPass, reorder, n)?;
        std::mem::swap(&mut self.buffers.state, &mut self.buffers.sorted);
        self.bind_state()?;
        let b = &self.buffers;
        self.kernels.cell_table.build(&mut self.launcher, &b.cell_start, n, b.plan.cell_table)?;
        if let Some(map) = &self.kernels.neighbour_map {
            let clear = self.buffers.overflow.cmd().fill(0, None);
            self.launcher.buffer(Stage::NeighbourMap, clear, "clearing the overflow count")?;
            self.launcher.launch(Stage::NeighbourMap, map, n)?;
        }
        Ok(())
    }

    /// Stages 8-9: density, pressure and acceleration (and, with particle
    /// shifting, the concentration gradient the shift after `integrate`
    /// uses). With the continuity equation the density is advanced, when
    /// `advance` is set, over the step the record says moved the particles
    /// here, by its rate at the current positions and velocities
    /// (kernels/density.cl); without, it is only copied (the state a run
    /// starts from, or one put back from a snapshot).
    pub fn compute_forces(&mut self, advance: bool) -> Result<(), ComputeError> {
        let n = self.particle_count();
        let k = &self.kernels;
        match self.model.density {
            DensityMethod::Summation => match &k.dfsph {
                None => self.launcher.launch(Stage::DensityPressure, &k.density, n)?,
                Some(solver) => {
                    self.launcher.launch(Stage::DfsphFactor, &k.density, n)?;
                    if advance {
                        solver.solve(&mut self.launcher, Solve::Divergence, n, self.buffers.active_groups())?;
                    }
                }
            },
            DensityMethod::Continuity { .. } => {
                k.density.set_arg("advance", Binding::Uint(advance as u32))?;
                let stage = if self.model.fused() { Stage::Interaction } else { Stage::DensityRate };
                self.launcher.launch(stage, &k.density, n)?;
                let b = &mut self.buffers;
                std::mem::swap(&mut b.state.density, &mut b.sorted.density);
                self.bind_state()?;
            }
        }
        let k = &self.kernels;
        if let Some(acceleration) = &k.compute_acceleration {
            self.launcher.launch(Stage::Acceleration, acceleration, n)?;
        }
        if let Some(shift) = &k.compute_shift {
            self.launcher.launch(Stage::Shift, shift, n)?;
        }
        Ok(())
    }

    /// Stage 10: moves the fluid by the record's time step (and, with
    /// particle shifting, shifts it), unless the batch has stopped.
    pub fn integrate(&mut self) -> Result<(), ComputeError> {
        let n = self.particle_count();
        if let Some(solver) = &self.kernels.dfsph {
            solver.predict(&mut self.launcher, n)?;
            solver.solve(&mut self.launcher, Solve::Density, n, self.buffers.active_groups())?;
        }
        self.launcher.launch(Stage::Integrate, &self.kernels.integrate, n)?;
        if let Some(shift) = &self.kernels.apply_shift {
            self.launcher.launch(Stage::Shift, shift, n)?;
        }
        Ok(())
    }

    /// DFSPH's iterations enqueued per solve (see [`super::dfsph::budget`]):
    /// `Some` budgets, or `None` for all `max_iterations`. Nothing without
    /// DFSPH.
    pub fn set_solver_budget(&mut self, budgets: Option<Budgets>) {
        if let Some(solver) = &mut self.kernels.dfsph {
            solver.set_budgets(budgets.unwrap_or(Budgets::both(u32::MAX)));
        }
    }

    /// DFSPH's iterations enqueued per solve now; `None` without DFSPH.
    pub fn solver_budget(&self) -> Option<Budgets> {
        self.kernels.dfsph.as_ref().map(DfsphSolver::budgets)
    }

    /// Reduces the health of the current state into the record, advances
    /// its clock (with `advance`), runs the watch and chooses the next time step.
    pub fn finish_step(&mut self, advance: bool) -> Result<(), ComputeError> {
        let n = self.particle_count();
        let groups = self.buffers.active_groups();
        let k = &self.kernels;
        self.launcher.launch_sized(Stage::Health, &k.reduce_health, groups * HEALTH_GROUP, HEALTH_GROUP)?;
        debug_assert!(n <= groups * HEALTH_GROUP);
        k.finish_step.set_arg("advance", Binding::Uint(advance as u32))?;
        self.launcher.launch_sized(Stage::Health, &k.finish_step, FINISH_GROUP, FINISH_GROUP)?;
        if let (true, Some(timings)) = (advance, self.timings.as_mut()) {
            timings.finish_step();
        }
        Ok(())
    }

    /// The bounds of the watch finish_step runs (see [`super::Watch`]).
    pub fn set_watch(&self, max_compression: f64, initial_energy: f64, allowed_gain: f64) -> Result<(), ComputeError> {
        let k = &self.kernels.finish_step;
        k.set_arg("max_compression", Binding::Float(max_compression as f32))?;
        k.set_arg("initial_energy", Binding::Float(initial_energy as f32))?;
        k.set_arg("allowed_gain", Binding::Float(allowed_gain as f32))
    }

    /// Starts a batch of steps that stops at the first step reaching
    /// `target` seconds, with the time step scaled by `backoff`.
    pub fn begin_batch(&mut self, target: f64, backoff: f64) -> Result<(), ComputeError> {
        let (hi, lo) = StepRecord::split_time(target);
        let k = &self.kernels.begin_batch;
        k.set_arg("target_hi", Binding::Float(hi))?;
        k.set_arg("target_lo", Binding::Float(lo))?;
        k.set_arg("backoff", Binding::Float(backoff as f32))?;
        self.launcher.launch_sized(Stage::Health, k, 1, 1)
    }

    /// Waits for the queue and reads the record; ends the step (or batch)
    /// for the stage timings.
    pub fn read_record(&mut self) -> Result<StepRecord, ComputeError> {
        let mut record = [StepRecord::default()];
        self.buffers.record.read(&mut record[..]).enq().map_err(ocl_err("reading the step record"))?;
        self.resolve_timings()?;
        Ok(record[0])
    }

    /// Overwrites the record (a new run; tests set the time step with it).
    pub fn write_record(&self, record: &StepRecord) -> Result<(), ComputeError> {
        self.buffers.record.write(&[*record][..]).enq().map_err(ocl_err("writing the step record"))
    }

    /// The health of the current state (whose forces are computed), without
    /// advancing the clock.
    pub fn health(&mut self) -> Result<Health, ComputeError> {
        self.begin_batch(f64::INFINITY, 1.0)?;
        self.finish_step(false)?;
        Ok(self.read_record()?.health())
    }

    /// A snapshot of this pipeline's state, kept at `placement`, for
    /// [`Pipeline::save_state`].
    pub fn new_snapshot(&self, placement: Placement) -> Result<Snapshot, ComputeError> {
        Snapshot::new(self.cl.queue(), &self.buffers, SnapshotParts::of(&self.model), placement)
    }

    /// Saves into `snapshot` what `integrate` changes and the next sort
    /// permutes: positions, velocities, particle ids and, with the
    /// continuity equation, the carried density (summation recomputes it),
    /// with the fused interaction its density rate; DFSPH's carried
    /// stiffness; and the record.
    pub fn save_state(&mut self, snapshot: &mut Snapshot) -> Result<(), ComputeError> {
        snapshot.save(&self.buffers, &mut self.launcher)
    }

    /// Puts a saved state and record back. The neighbours, forces and health
    /// are then stale until [`Pipeline::find_neighbours`],
    /// [`Pipeline::compute_forces`] and [`Pipeline::finish_step`] run on it
    /// (without advancing).
    pub fn restore_state(&mut self, snapshot: &Snapshot) -> Result<(), ComputeError> {
        snapshot.restore(&self.buffers, &mut self.launcher)
    }

    /// Everything of the device's state that a step carries into the next,
    /// of the active particles.
    pub fn carried(&self) -> Result<Carried, ComputeError> {
        let Moved { position, velocity, particle_id, density, density_rate } = self.moved()?;
        Ok(Carried {
            position,
            velocity,
            particle_id,
            density,
            acceleration: self.read_fluid(|b| b.acceleration())?,
            pressure: self.read_fluid(|b| &b.pressure)?,
            density_rate,
            predicted_pressure: self.read_fluid(|b| &b.predicted_pressure)?,
            shift: self.read_fluid(|b| &b.shift)?,
            carried_stiffness: self.read(|b| &b.carried_stiffness)?,
            record: self.read(|b| &b.record)?.first().copied().unwrap_or_else(StepRecord::start),
        })
    }

    /// The active particles' [`Moved`] state.
    pub fn moved(&self) -> Result<Moved, ComputeError> {
        Ok(Moved {
            position: self.read_fluid(|b| &b.state.position)?,
            velocity: self.read_fluid(|b| &b.state.velocity)?,
            particle_id: self.read_fluid(|b| &b.state.particle_id)?,
            density: self.read_fluid(|b| &b.state.density)?,
            density_rate: self.read_fluid(|b| &b.density_rate)?,
        })
    }

    /// Puts a [`Moved`] state of the active count in place, between an
    /// `integrate` and the `examine` after it.
    pub fn restore_moved(&mut self, m: &Moved) -> Result<(), ComputeError> {
        self.put_state(&m.position, &m.velocity, &m.particle_id, &m.density, &m.density_rate)?;
        self.cl.finish()
    }

    /// Writes the [`Moved`] part of the state (not waiting for it).
    fn put_state(
        &self,
        position: &[Float4],
        velocity: &[Float4],
        particle_id: &[u32],
        density: &[f32],
        density_rate: &[f32],
    ) -> Result<(), ComputeError> {
        let b = &self.buffers;
        let fluid = (self.capacity(), self.particle_count());
        put_fluid(&b.state.position, position, fluid, "restoring positions")?;
        put_fluid(&b.state.velocity, velocity, fluid, "restoring velocities")?;
        put_fluid(&b.state.particle_id, particle_id, fluid, "restoring particle ids")?;
        put_fluid(&b.state.density, density, fluid, "restoring densities")?;
        put_fluid(&b.density_rate, density_rate, fluid, "restoring the density rate")
    }

    /// Puts a [`Pipeline::carried`] state back: the next step goes on as
    /// the one after it would have. Every array must have the length
    /// [`Pipeline::read_fluid`] reads of its buffer (a checkpoint of this
    /// scene, or a rank's particles after [`Pipeline::set_particle_count`]).
    pub fn restore_carried(&mut self, c: &Carried) -> Result<(), ComputeError> {
        self.put_state(&c.position, &c.velocity, &c.particle_id, &c.density, &c.density_rate)?;
        let b = &self.buffers;
        let fluid = (self.capacity(), self.particle_count());
        put_fluid(b.acceleration(), &c.acceleration, fluid, "restoring accelerations")?;
        put_fluid(&b.pressure, &c.pressure, fluid, "restoring pressures")?;
        put_fluid(&b.predicted_pressure, &c.predicted_pressure, fluid, "restoring the predicted pressure")?;
        put_fluid(&b.shift, &c.shift, fluid, "restoring the shift")?;
        let whole = (b.carried_stiffness.len(), b.carried_stiffness.len());
        put_fluid(&b.carried_stiffness, &c.carried_stiffness, whole, "restoring the stiffness")?;
        put_fluid(&b.record, &[c.record], (1, 1), "restoring the step record")?;
        self.cl.finish()
    }

    /// Overwrites the accelerations (tests drive `integrate` alone with it).
    #[cfg(test)]
    pub(crate) fn write_acceleration(&self, acceleration: &[Float4]) -> Result<(), ComputeError> {
        self.buffers.acceleration().write(acceleration).enq().map_err(ocl_err("writing accelerations"))
    }

    /// Particles that had more neighbours than the map holds, in the last
    /// search (always 0 with the cell list).
    pub fn overflow(&self) -> Result<u32, ComputeError> {
        if self.kernels.neighbour_map.is_none() {
            return Ok(0);
        }
        let mut out = [0u32];
        self.buffers.overflow.read(&mut out[..]).enq().map_err(ocl_err("reading the overflow count"))?;
        Ok(out[0])
    }

    /// Reads the fluid state (in the current sorted order).
    pub fn read_state(&self) -> Result<DeviceParticles, ComputeError> {
        let n = self.particle_count();
        let mut position = vec![Float4::new(0.0, 0.0, 0.0, 0.0); n];
        let mut velocity = position.clone();
        let mut particle_id = vec![0u32; n];
        let state = &self.buffers.state;
        if n > 0 {
            state.position.read(&mut position).enq().map_err(ocl_err("reading positions"))?;
            state.velocity.read(&mut velocity).enq().map_err(ocl_err("reading velocities"))?;
            state.particle_id.read(&mut particle_id).enq().map_err(ocl_err("reading particle ids"))?;
        }
        let plain = |v: &Vec<Float4>| v.iter().map(|f| [f[0], f[1], f[2], f[3]]).collect();
        Ok(DeviceParticles { position: plain(&position), velocity: plain(&velocity), particle_id })
    }

    /// Each fluid particle's position and `field` (in the current sorted
    /// order), packed on the device and read in one copy into `points`,
    /// which is resized to the fluid count.
    pub fn read_view(&mut self, field: ViewField, points: &mut Vec<[f32; 4]>) -> Result<(), ComputeError> {
        let n = self.particle_count();
        if self.view.is_none() {
            let view: Buffer<Float4> = buffer(self.cl.queue(), self.capacity())?;
            let b = &self.buffers;
            let kernel = NamedKernel::new(&self.program, self.cl.queue(), "pack_view", |name| match name {
                "view" => Some(Binding::Float4s(&view)),
                "field" => Some(Binding::Uint(0)),
                other => b.binding(other),
            })?;
            self.view = Some((view, kernel));
        }
        let (view, kernel) = self.view.as_ref().expect("made above");
        kernel.rebind(&STATE_ARGUMENTS, |name| self.buffers.binding(name))?;
        kernel.set_arg("field", Binding::Uint(field as u32))?;
        let global = n.max(1).next_multiple_of(self.launcher.work_group);
        let cmd = kernel.kernel().cmd().global_work_size(global).local_work_size(self.launcher.work_group);
        // SAFETY: every argument is bound, the view holds a point per fluid particle.
        unsafe { cmd.enq() }.map_err(ocl_err("running pack_view"))?;
        points.resize(n, [0.0; 4]);
        if n > 0 {
            // SAFETY: [f32; 4] and Float4 are four f32 with the same layout.
            let out: &mut [Float4] = unsafe { std::slice::from_raw_parts_mut(points.as_mut_ptr().cast(), n) };
            view.read(out).enq().map_err(ocl_err("reading the view"))?;
        }
        Ok(())
    }

    /// The index, among the boundary particles given to [`Pipeline::new`],
    /// of each boundary particle as stored.
    pub fn boundary_order(&self) -> &[u32] {
        &self.boundary_order
    }

    /// The octant map's lists (fluid indices j, boundary indices b as
    /// `particle_count + b`), fluid particles in sorted order.
    pub fn neighbour_lists(&self) -> Result<Vec<Vec<u32>>, ComputeError> {
        let map = self.read(|b| &b.neighbours)?;
        let counts = self.read(|b| &b.neighbour_count)?;
        let (n, k) = (self.particle_count(), self.model.neighbours_to_find as usize);
        let slot = |i: usize, j: usize| if self.interleaved { j * n + i } else { i * k + j };
        let offset = |j: usize, fluid: u32| if j < fluid as usize { 0 } else { n as u32 };
        Ok((0..n)
            .map(|i| (0..counts[i][1] as usize).map(|j| map[slot(i, j)] + offset(j, counts[i][0])).collect())
            .collect())
    }

    /// Reads one device buffer of the pipeline (for diagnostics and tests).
    pub fn read<T: ocl::OclPrm>(&self, pick: impl Fn(&Buffers) -> &Buffer<T>) -> Result<Vec<T>, ComputeError> {
        let buffer = pick(&self.buffers);
        read_prefix(buffer, buffer.len())
    }

    /// Reads a buffer of one entry per fluid particle: the active
    /// particles' entries ([`Pipeline::set_particle_count`]), or the whole
    /// of a placeholder shorter than the capacity (a buffer the model does
    /// not use).
    pub fn read_fluid<T: ocl::OclPrm>(&self, pick: impl Fn(&Buffers) -> &Buffer<T>) -> Result<Vec<T>, ComputeError> {
        let buffer = pick(&self.buffers);
        read_prefix(buffer, fluid_len(buffer.len(), self.capacity(), self.particle_count()))
    }

    fn sort_by_cell(&mut self) -> Result<(), ComputeError> {
        let b = &self.buffers;
        self.sort.sort(&b.particle_cell, &b.particle_index, self.particle_count(), self.model.grid.key_bits())
    }

    /// Points every kernel argument bound to the fluid state at the current buffers.
    fn bind_state(&self) -> Result<(), ComputeError> {
        for kernel in self.kernels.all() {
            kernel.rebind(&STATE_ARGUMENTS, |name| self.buffers.binding(name))?;
        }
        Ok(())
    }

    fn resolve_timings(&mut self) -> Result<(), ComputeError> {
        let (Some(timings), Some(pending)) = (self.timings.as_mut(), self.launcher.pending.as_mut()) else {
            return Ok(());
        };
        let sort = self.sort.take_events().into_iter().map(|event| (Stage::Sort, event));
        for (stage, event) in pending.drain(..).chain(sort) {
            event.wait_for().map_err(ocl_err("waiting for a kernel"))?;
            let time = |what| match event.profiling_info(what) {
                Ok(ProfilingInfoResult::Start(t) | ProfilingInfoResult::End(t)) => t,
                _ => 0,
            };
            let ns = time(ProfilingInfo::End).saturating_sub(time(ProfilingInfo::Start));
            timings.add(stage, ns as f64 * 1e-6);
        }
        Ok(())
    }
}

/// The entries of a buffer of `len` that hold fluid particles: the active
/// ones of a buffer with one per allocated particle, else all of it.
fn fluid_len(len: usize, capacity: usize, active: usize) -> usize {
    if len == capacity { active } else { len }
}

fn read_prefix<T: ocl::OclPrm>(buffer: &Buffer<T>, len: usize) -> Result<Vec<T>, ComputeError> {
    let mut out = vec![T::default(); len];
    if len > 0 {
        buffer.read(&mut out).enq().map_err(ocl_err("reading a buffer"))?;
    }
    Ok(out)
}

/// Writes `data` to the start of a buffer whose fluid entries (`fluid`:
/// capacity and active count, see [`fluid_len`]) it must fill exactly.
fn put_fluid<T: ocl::OclPrm>(
    buffer: &Buffer<T>,
    data: &[T],
    (capacity, active): (usize, usize),
    what: &'static str,
) -> Result<(), ComputeError> {
    let expected = fluid_len(buffer.len(), capacity, active);
    if data.len() != expected {
        return Err(ComputeError::ocl(what, format!("{} values where {expected} are held", data.len())));
    }
    if data.is_empty() {
        return Ok(());
    }
    buffer.write(data).enq().map_err(ocl_err(what))
}

impl Kernels {
    fn new(program: &Program, cl: &OpenCLSystem, buffers: &Buffers, model: &Model) -> Result<Self, ComputeError> {
        let kernel = |name| NamedKernel::new(program, cl.queue(), name, |n| buffers.binding(n));
        let octant = model.search == NeighbourSearch::OctantMap;
        let shifting = model.shifting.is_on();
        Ok(Self {
            hash_particles: kernel("hash_particles")?,
            sort_post_pass: kernel("sort_post_pass")?,
            cell_table: CellTable::new(model.search, &kernel)?,
            neighbour_map: octant.then(|| kernel("neighbour_map")).transpose()?,
            density: match (model.density, model.fused()) {
                (DensityMethod::Summation, _) if model.dfsph() => kernel("compute_dfsph_factor")?,
                (DensityMethod::Summation, _) => kernel("compute_density_pressure")?,
                (DensityMethod::Continuity { .. }, false) => kernel("compute_density_rate")?,
                (DensityMethod::Continuity { .. }, true) => kernel("compute_interaction")?,
            },
            compute_acceleration: (!model.fused()).then(|| kernel("compute_acceleration")).transpose()?,
            integrate: kernel("integrate")?,
            reduce_health: kernel("reduce_health")?,
            finish_step: kernel("finish_step")?,
            begin_batch: kernel("begin_batch")?,
            compute_shift: shifting.then(|| kernel("compute_shift")).transpose()?,
            apply_shift: shifting.then(|| kernel("apply_shift")).transpose()?,
            dfsph: DfsphSolver::new(model, &kernel)?,
        })
    }
}
