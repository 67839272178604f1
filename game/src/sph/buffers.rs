//! The device buffers of the fluid state, the boundary set, the neighbour
//! search and the step record, and the one map from kernel argument names
//! to them ([`Buffers::binding`]). Each buffer frees itself on drop (RAII).

use ocl::prm::{Float4, Uint2};
use ocl::{Buffer, OclPrm, Queue};

use engine::compute::ComputeError;

use super::kernel_args::Binding;
use super::model::HEALTH_GROUP;
use super::{Model, StepRecord};

/// The fluid particles' state: one entry per fluid particle, in the sorted
/// order of the last step (see kernels/common.cl for what each holds).
pub struct ParticleState {
    pub position: Buffer<Float4>,
    pub velocity: Buffer<Float4>,
    pub particle_id: Buffer<u32>,
    /// Recomputed each step by summation; carried (and sorted) with the
    /// continuity equation.
    pub density: Buffer<f32>,
}

impl ParticleState {
    pub(super) fn new(queue: &Queue, len: usize) -> Result<Self, ComputeError> {
        Ok(Self {
            position: buffer(queue, len)?,
            velocity: buffer(queue, len)?,
            particle_id: buffer(queue, len)?,
            density: buffer(queue, len)?,
        })
    }

    /// Device bytes per particle of one state.
    pub const BYTES_PER_PARTICLE: u64 = 16 + 16 + 4 + 4;
}

/// The names of the arguments bound to the fluid state or its twin, which
/// follow them when the sort's gather (or the continuity density's update)
/// swaps the two.
pub const STATE_ARGUMENTS: [&str; 10] = [
    "position",
    "velocity",
    "particle_id",
    "density",
    "sorted_position",
    "sorted_velocity",
    "sorted_particle_id",
    "sorted_density",
    "new_density",
    "acceleration",
];

/// How many of each thing the buffers hold.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    pub fluid: usize,
    pub boundary: usize,
    /// Box obstacles (for reflecting walls and the walls' backstop).
    pub obstacles: usize,
    /// Float4 entries of the motions (`Model::motion_records`) and of their tables.
    pub motion_records: usize,
    pub motion_rows: usize,
    /// Damping zones (two float4 each, `Model::damping_records`).
    pub damping_zones: usize,
}

/// The length of every buffer of a pipeline: the one place that sizes them,
/// for the allocation and for the memory a scene needs before it is made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BufferPlan {
    pub counts: Counts,
    /// Entries of each cell table (the key space and one).
    pub cell_table: usize,
    pub voxel_table: usize,
    /// Neighbour slots per fluid particle (0 with the cell list).
    pub list_slots: usize,
    /// Work-groups of reduce_health.
    pub health_groups: usize,
    pub shifting: bool,
    /// The fused interaction's density rate and predicted pressure.
    pub fused: bool,
    /// DFSPH's factor, stiffness and carried stiffness.
    pub dfsph: bool,
    /// Moving obstacles: the boundary set's rest state, bodies, sort and velocities.
    pub moving: bool,
}

impl BufferPlan {
    pub fn new(model: &Model, counts: Counts) -> Self {
        let search = model.search_sizes();
        Self {
            counts,
            cell_table: model.grid.key_count().saturating_add(1),
            voxel_table: search.voxel_table,
            list_slots: search.list_slots,
            health_groups: counts.fluid.div_ceil(HEALTH_GROUP).max(1),
            shifting: model.shifting.is_on(),
            fused: model.fused(),
            dfsph: model.dfsph(),
            moving: model.moving_bodies,
        }
    }

    /// Device bytes of all the buffers (the sort's scratch aside: the sort
    /// owns it; the retry snapshot aside: `Snapshot` sizes it, wherever it is kept).
    pub fn device_bytes(&self) -> u64 {
        let n = self.counts.fluid.max(1) as u64;
        let f4 = 16;
        // the state and its twin (which holds the acceleration); pressure, key, index
        let per_fluid = 2 * ParticleState::BYTES_PER_PARTICLE + 4 + 4 + 4;
        let list =
            (self.counts.fluid * self.list_slots).max(1) as u64 * 4 + if self.list_slots > 0 { n } else { 1 } * 8;
        let shift = if self.shifting { n } else { 1 } * f4;
        // the density rate and the predicted pressure
        let fused = if self.fused { n } else { 1 } * 2 * 4;
        // the factor, the stiffness and its total, two carried per particle id, the groups' errors
        let dfsph = if self.dfsph { 5 * n + self.health_groups as u64 } else { 5 } * 4;
        // rest positions, rest wall sites, velocities; bodies, keys, indices; the rest boxes
        let nb = if self.moving { self.counts.boundary.max(1) as u64 } else { 1 };
        let no = if self.moving { (2 * self.counts.obstacles).max(1) as u64 } else { 1 };
        let moving = nb * (3 * f4 + 3 * 4) + no * f4;
        // the motions, their tables and the damping zones
        let c = &self.counts;
        let motions =
            f4 * [c.motion_records, c.motion_rows, 2 * c.damping_zones].map(|n| n.max(1) as u64).iter().sum::<u64>();
        n * per_fluid
            + 2 * self.counts.boundary.max(1) as u64 * f4
            + 2 * 4 * self.cell_table as u64
            + 4 * self.voxel_table.max(1) as u64
            + list
            + 4 // overflow
            + f4 * (2 * self.counts.obstacles).max(2) as u64
            + f4 * 2 * self.health_groups as u64
            + size_of::<StepRecord>() as u64
            + shift
            + fused
            + dfsph
            + moving
            + motions
    }
}

/// Everything the step allocates on the device.
pub struct Buffers {
    pub plan: BufferPlan,
    /// The fluid particles the step runs over, at most the `plan`'s count
    /// allocated: all of them, but for a rank of a distributed run, whose
    /// own particles and ghosts change from step to step.
    pub active: usize,
    /// The state the step reads, and its twin the sort gathers into (and
    /// the continuity density's update writes its new density into).
    pub state: ParticleState,
    pub sorted: ParticleState,
    pub pressure: Buffer<f32>,
    /// The sort's (key, value) pairs: each fluid particle's cell key and index.
    pub particle_cell: Buffer<u32>,
    pub particle_index: Buffer<u32>,
    /// `KEY_COUNT + 1` entries: the fluid particles of key k are
    /// `[cell_start[k], cell_start[k + 1])`.
    pub cell_start: Buffer<u32>,
    /// The boundary particles (xyz, weight), sorted by cell key once, their
    /// wall sites (normal, depth; `WallSite`) in that order, and their cell table.
    pub boundary_position: Buffer<Float4>,
    pub boundary_wall: Buffer<Float4>,
    pub boundary_cell_start: Buffer<u32>,
    /// The octant search's table and map (one entry each with the cell list).
    pub voxel_neighbours: Buffer<i32>,
    pub neighbours: Buffer<u32>,
    /// (fluid neighbours, all neighbours) kept per particle.
    pub neighbour_count: Buffer<Uint2>,
    /// Particles that found more neighbours than `neighbours_to_find` (last step).
    pub overflow: Buffer<u32>,
    /// Box obstacles as (min, max) pairs, for integrate.
    pub obstacles: Buffer<Float4>,
    /// reduce_health's partials, two per group.
    pub health: Buffer<Float4>,
    pub record: Buffer<StepRecord>,
    /// grad C of particle shifting (one entry without shifting).
    pub shift: Buffer<Float4>,
    /// The fused interaction's last density rate and the pressure it
    /// predicts for the forces (one entry each otherwise).
    pub density_rate: Buffer<f32>,
    pub predicted_pressure: Buffer<f32>,
    /// DFSPH (kernels/dfsph.cl; one entry each otherwise): each particle's
    /// factor alpha, the solve's stiffness kappa of this iteration and its
    /// total, the totals of the last density and divergence solves by
    /// particle id (2 id and 2 id + 1), and the solver's group sums.
    pub factor: Buffer<f32>,
    pub stiffness: Buffer<f32>,
    pub stiffness_total: Buffer<f32>,
    pub carried_stiffness: Buffer<f32>,
    pub solver_partial: Buffer<f32>,
    /// Moving obstacles (kernels/motion.cl; one entry each otherwise): the
    /// boundary set at rest in its first sorted order (position and weight,
    /// wall site, body), its current velocities in the current order, the
    /// per-step sort's keys and indices, and the obstacles' boxes at rest.
    pub boundary_rest: Buffer<Float4>,
    pub boundary_rest_wall: Buffer<Float4>,
    pub boundary_body: Buffer<u32>,
    pub boundary_velocity: Buffer<Float4>,
    pub boundary_cell: Buffer<u32>,
    pub boundary_index: Buffer<u32>,
    pub obstacles_rest: Buffer<Float4>,
    /// Moving obstacles or tank (kernels/motion.cl; one entry each
    /// otherwise): two float4 of motion per obstacle and then the tank's
    /// (`Model::motion_records`), and the motion tables' rows (time, x, y, z).
    pub motion: Buffer<Float4>,
    pub motion_table: Buffer<Float4>,
    /// The damping zones, two float4 each (`Model::damping_records`; one entry without).
    pub damping: Buffer<Float4>,
}

impl Buffers {
    /// Allocates everything `plan` sizes (the snapshot separately,
    /// `Pipeline::new_snapshot`) and uploads the obstacles' boxes with the
    /// motions and their tables (`BoundarySet`).
    pub fn new(
        queue: &Queue,
        plan: BufferPlan,
        obstacles: &[Float4],
        motion: &[Float4],
        motion_table: &[Float4],
        damping: &[Float4],
    ) -> Result<Self, ComputeError> {
        let n = plan.counts.fluid;
        let moving_boundary = if plan.moving { plan.counts.boundary } else { 1 };
        let uploaded = |values: &[Float4], least: usize, what: &str| -> Result<Buffer<Float4>, ComputeError> {
            let b = buffer(queue, values.len().max(least))?;
            if !values.is_empty() {
                b.write(values).enq().map_err(|e| ComputeError::ocl(format!("uploading {what}"), e))?;
            }
            Ok(b)
        };
        Ok(Self {
            plan,
            active: n,
            state: ParticleState::new(queue, n)?,
            sorted: ParticleState::new(queue, n)?,
            pressure: buffer(queue, n)?,
            particle_cell: buffer(queue, n)?,
            particle_index: buffer(queue, n)?,
            cell_start: buffer(queue, plan.cell_table)?,
            boundary_position: buffer(queue, plan.counts.boundary)?,
            boundary_wall: buffer(queue, plan.counts.boundary)?,
            boundary_cell_start: buffer(queue, plan.cell_table)?,
            voxel_neighbours: buffer(queue, plan.voxel_table)?,
            neighbours: buffer(queue, n * plan.list_slots)?,
            neighbour_count: buffer(queue, if plan.list_slots > 0 { n } else { 1 })?,
            overflow: buffer(queue, 1)?,
            obstacles: uploaded(obstacles, 2, "obstacles")?,
            health: buffer(queue, 2 * plan.health_groups)?,
            record: buffer(queue, 1)?,
            shift: buffer(queue, if plan.shifting { n } else { 1 })?,
            density_rate: buffer(queue, if plan.fused { n } else { 1 })?,
            predicted_pressure: buffer(queue, if plan.fused { n } else { 1 })?,
            factor: buffer(queue, if plan.dfsph { n } else { 1 })?,
            stiffness: buffer(queue, if plan.dfsph { n } else { 1 })?,
            stiffness_total: buffer(queue, if plan.dfsph { n } else { 1 })?,
            carried_stiffness: filled(queue, if plan.dfsph { 2 * n } else { 1 })?,
            solver_partial: buffer(queue, if plan.dfsph { plan.health_groups } else { 1 })?,
            boundary_rest: buffer(queue, moving_boundary)?,
            boundary_rest_wall: buffer(queue, moving_boundary)?,
            boundary_body: buffer(queue, moving_boundary)?,
            boundary_velocity: zero_vectors(queue, moving_boundary)?,
            boundary_cell: buffer(queue, moving_boundary)?,
            boundary_index: buffer(queue, moving_boundary)?,
            obstacles_rest: buffer(queue, if plan.moving { 2 * plan.counts.obstacles } else { 1 })?,
            motion: uploaded(motion, 1, "the motions")?,
            motion_table: uploaded(motion_table, 1, "the motion tables")?,
            damping: uploaded(damping, 1, "the damping zones")?,
        })
    }

    /// Each fluid particle's acceleration, from the forces to the next
    /// step's `integrate`, which reads it. It lives in the twin's
    /// positions: the sort's gather swaps the twin out of the state, and
    /// it stays free until the next step's gather, which comes after that
    /// `integrate` (see `STATE_ARGUMENTS`, which rebinds it at each swap).
    pub fn acceleration(&self) -> &Buffer<Float4> {
        &self.sorted.position
    }

    /// Work-groups of reduce_health over the active particles.
    pub fn active_groups(&self) -> usize {
        self.active.div_ceil(HEALTH_GROUP).max(1)
    }

    /// The buffer or value a kernel argument of this name is bound to.
    pub fn binding(&self, name: &str) -> Option<Binding<'_>> {
        let (s, t) = (&self.state, &self.sorted);
        Some(match name {
            "position" => Binding::Float4s(&s.position),
            "velocity" => Binding::Float4s(&s.velocity),
            "particle_id" => Binding::Uints(&s.particle_id),
            "density" => Binding::Floats(&s.density),
            "sorted_position" => Binding::Float4s(&t.position),
            "sorted_velocity" => Binding::Float4s(&t.velocity),
            "sorted_particle_id" => Binding::Uints(&t.particle_id),
            "sorted_density" | "new_density" => Binding::Floats(&t.density),
            "acceleration" => Binding::Float4s(self.acceleration()),
            "pressure" => Binding::Floats(&self.pressure),
            "particle_cell" => Binding::Uints(&self.particle_cell),
            "particle_index" => Binding::Uints(&self.particle_index),
            "cell_start" => Binding::Uints(&self.cell_start),
            "boundary_position" => Binding::Float4s(&self.boundary_position),
            "boundary_wall" => Binding::Float4s(&self.boundary_wall),
            "boundary_cell_start" => Binding::Uints(&self.boundary_cell_start),
            "voxel_neighbours" => Binding::Ints(&self.voxel_neighbours),
            "neighbours" => Binding::Uints(&self.neighbours),
            "neighbour_count" => Binding::Uint2s(&self.neighbour_count),
            "overflow" => Binding::Uints(&self.overflow),
            "obstacles" => Binding::Float4s(&self.obstacles),
            "partial" => Binding::Float4s(&self.health),
            "record" => Binding::Records(&self.record),
            "shift" => Binding::Float4s(&self.shift),
            "density_rate" => Binding::Floats(&self.density_rate),
            "predicted_pressure" => Binding::Floats(&self.predicted_pressure),
            "factor" => Binding::Floats(&self.factor),
            "stiffness" => Binding::Floats(&self.stiffness),
            "stiffness_total" => Binding::Floats(&self.stiffness_total),
            "carried_stiffness" => Binding::Floats(&self.carried_stiffness),
            "solver_partial" => Binding::Floats(&self.solver_partial),
            "boundary_rest" => Binding::Float4s(&self.boundary_rest),
            "boundary_rest_wall" => Binding::Float4s(&self.boundary_rest_wall),
            "boundary_body" => Binding::Uints(&self.boundary_body),
            "boundary_velocity" => Binding::Float4s(&self.boundary_velocity),
            "boundary_cell" => Binding::Uints(&self.boundary_cell),
            "boundary_index" => Binding::Uints(&self.boundary_index),
            "obstacles_rest" => Binding::Float4s(&self.obstacles_rest),
            "motion" => Binding::Float4s(&self.motion),
            "motion_table" => Binding::Float4s(&self.motion_table),
            "damping" => Binding::Float4s(&self.damping),
            "particle_count" => Binding::Uint(self.active as u32),
            "boundary_count" => Binding::Uint(self.plan.counts.boundary as u32),
            "obstacle_count" => Binding::Uint(self.plan.counts.obstacles as u32),
            "groups" => Binding::Uint(self.active_groups() as u32),
            // set by the pipeline before each launch that needs them
            "advance" | "divergence" => Binding::Uint(0),
            "target_hi" | "target_lo" | "backoff" | "max_compression" | "initial_energy" | "allowed_gain" => {
                Binding::Float(0.0)
            }
            _ => return None,
        })
    }

    /// Device bytes of every buffer.
    pub fn device_bytes(&self) -> u64 {
        let state =
            |s: &ParticleState| bytes(&s.position) + bytes(&s.velocity) + bytes(&s.particle_id) + bytes(&s.density);
        state(&self.state)
            + state(&self.sorted)
            + bytes(&self.pressure)
            + bytes(&self.particle_cell)
            + bytes(&self.particle_index)
            + bytes(&self.cell_start)
            + bytes(&self.boundary_position)
            + bytes(&self.boundary_wall)
            + bytes(&self.boundary_cell_start)
            + bytes(&self.voxel_neighbours)
            + bytes(&self.neighbours)
            + bytes(&self.neighbour_count)
            + bytes(&self.overflow)
            + bytes(&self.obstacles)
            + bytes(&self.health)
            + bytes(&self.record)
            + bytes(&self.shift)
            + bytes(&self.density_rate)
            + bytes(&self.predicted_pressure)
            + bytes(&self.factor)
            + bytes(&self.stiffness)
            + bytes(&self.stiffness_total)
            + bytes(&self.carried_stiffness)
            + bytes(&self.solver_partial)
            + bytes(&self.boundary_rest)
            + bytes(&self.boundary_rest_wall)
            + bytes(&self.boundary_body)
            + bytes(&self.boundary_velocity)
            + bytes(&self.boundary_cell)
            + bytes(&self.boundary_index)
            + bytes(&self.obstacles_rest)
            + bytes(&self.motion)
            + bytes(&self.motion_table)
            + bytes(&self.damping)
    }
}

fn bytes<T: OclPrm>(buffer: &Buffer<T>) -> u64 {
    (buffer.len() * size_of::<T>()) as u64
}

/// A buffer of zero vectors (walls at rest).
fn zero_vectors(queue: &Queue, len: usize) -> Result<Buffer<Float4>, ComputeError> {
    let b = buffer(queue, len)?;
    b.cmd()
        .fill(Float4::new(0.0, 0.0, 0.0, 0.0), None)
        .enq()
        .map_err(|e| ComputeError::ocl("clearing a device buffer", e))?;
    Ok(b)
}

/// A buffer of zeros (a warm start's first step starts from nothing).
fn filled(queue: &Queue, len: usize) -> Result<Buffer<f32>, ComputeError> {
    let b = buffer(queue, len)?;
    b.cmd().fill(0.0, None).enq().map_err(|e| ComputeError::ocl("clearing a device buffer", e))?;
    Ok(b)
}

pub(super) fn buffer<T: OclPrm>(queue: &Queue, len: usize) -> Result<Buffer<T>, ComputeError> {
    Buffer::builder()
        .queue(queue.clone())
        .len(len.max(1))
        .build()
        .map_err(|e| ComputeError::ocl(format!("allocating a device buffer of {len} elements"), e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::parse_scene;
    use crate::sph::SOURCES;
    use crate::test_device::opencl;

    /// Every `__kernel` of the step's sources as (name, [(type, argument)]),
    /// with NEIGHBOUR_SEARCH_ARGS expanded and the arguments of every `#if`
    /// branch kept.
    fn kernel_signatures() -> Vec<(String, Vec<(String, String)>)> {
        let text: String = SOURCES.iter().map(|s| s.text).collect::<Vec<_>>().join("\n");
        let macro_start = text.find("#define NEIGHBOUR_SEARCH_ARGS").expect("search.cl defines the arguments");
        let mut search_args = String::new();
        for line in text[macro_start..].lines() {
            search_args.push_str(line.trim_end_matches('\\'));
            if !line.ends_with('\\') {
                break;
            }
        }
        let search_args = search_args.trim_start_matches("#define NEIGHBOUR_SEARCH_ARGS").to_string();
        let mut kernels = Vec::new();
        for piece in text.split("__kernel").skip(1) {
            let piece = piece.replace("__attribute__", "");
            let void = piece.find("void ").expect("a kernel returns void");
            let open = void + piece[void..].find('(').unwrap();
            let name = piece[void + 5..open].trim().to_string();
            let close = open + piece[open..].find(") {").or_else(|| piece[open..].find(")\n{")).unwrap();
            let params: String = piece[open + 1..close]
                .lines()
                .filter(|line| !line.trim_start().starts_with('#'))
                .collect::<Vec<_>>()
                .join(" ")
                .replace("NEIGHBOUR_SEARCH_ARGS", &search_args);
            let args = params
                .split(',')
                .map(|param| {
                    let words: Vec<&str> =
                        param.split_whitespace().filter(|w| !["__global", "const"].contains(w)).collect();
                    let (ty, name) = words.split_at(words.len() - 1);
                    let pointer = name[0].starts_with('*') || ty.iter().any(|t| t.ends_with('*'));
                    let ty = ty.join(" ").trim_end_matches('*').to_string() + if pointer { "*" } else { "" };
                    (ty, name[0].trim_start_matches('*').to_string())
                })
                .collect();
            kernels.push((name, args));
        }
        kernels
    }

    #[test]
    fn every_kernel_argument_is_bound_by_its_name_to_its_type() {
        let scene = parse_scene(
            std::path::Path::new("inline"),
            r#"Scene(
                name: "bindings",
                domain: (min: (0.0, 0.0, 0.0), max: (1.0, 1.0, 1.0)),
                spacing: 0.1,
                fluid: [(min: (0.0, 0.0, 0.0), max: (0.5, 0.5, 0.5))],
                physics: (smoothing_length: Spacings(1.3), kernel: Wendland, equation_of_state: Tait(speed_of_sound: 20.0),
                          time_step: Fixed(0.001)),
            )"#,
        )
        .unwrap();
        let model = Model::new(&scene);
        let counts = Counts { fluid: 10, boundary: 5, ..Counts::default() };
        let buffers = Buffers::new(opencl().queue(), BufferPlan::new(&model, counts), &[], &[], &[], &[]).unwrap();
        let kernels = kernel_signatures();
        assert!(kernels.len() >= 19, "only {} kernels parsed", kernels.len());
        // pack_view's own two, bound by Pipeline::read_view
        let local = ["view", "field"];
        for (kernel, args) in &kernels {
            for (ty, name) in args {
                let Some(binding) = buffers.binding(name) else {
                    assert!(local.contains(&name.as_str()), "{kernel}: no binding for argument `{ty} {name}`");
                    continue;
                };
                let bound = match binding {
                    Binding::Float4s(_) => "float4*",
                    Binding::Floats(_) => "float*",
                    Binding::Uints(_) => "uint*",
                    Binding::Ints(_) => "int*",
                    Binding::Uint2s(_) => "uint2*",
                    Binding::Records(_) => "StepRecord*",
                    Binding::Uint(_) => "uint",
                    Binding::Float(_) => "float",
                };
                assert_eq!(ty, bound, "{kernel}: argument `{name}`");
            }
        }
    }
}
