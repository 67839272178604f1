//! The physical model of a scene, resolved into numbers, and the `-D`
//! options that compile exactly that model into the kernels.

use engine::compute::Defines;

use super::{Grid, SmoothingKernel, StepRecord};
use crate::scene::{
    CellOrder, DensityMethod, EquationOfState, Interaction, KernelChoice, Motion, NeighbourSearch, PressureSolver,
    Scene, Shifting, Slip, TimeStep, Viscosity, Walls, unit_vector,
};

/// Work-group size of `reduce_health` (HEALTH_GROUP in kernels/health.cl).
pub const HEALTH_GROUP: usize = 64;

/// The motion codes of kernels/motion.cl (`Model::motion_records`).
pub const MOTION_KINDS: [(u32, &str); 7] = [
    (0, "MOTION_NONE"),
    (1, "MOTION_LINEAR"),
    (2, "MOTION_SINUSOIDAL"),
    (3, "MOTION_TABLE"),
    (4, "MOTION_ROTATION"),
    (5, "MOTION_SEQUENCE"),
    (6, "MOTION_SWING"),
];

/// Float4 of each body's record in the `motion` buffer (MOTION_RECORD in kernels/motion.cl).
pub const MOTION_RECORD: usize = 3;

/// The share of a bulk lattice particle's neighbours below which DFSPH's
/// divergence solve leaves a particle alone (`Model::dfsph_min_neighbours`).
pub const DFSPH_NEIGHBOUR_SHARE: f64 = 0.55;

/// One motion's record (not a sequence's: `Model::motion_records` lays
/// those out), its table's rows appended to `table`.
fn motion_record(motion: Option<&Motion>, table: &mut Vec<[f32; 4]>) -> [[f32; 4]; MOTION_RECORD] {
    let none = [0.0; 4];
    match motion {
        None | Some(Motion::Sequence(_)) => [none; MOTION_RECORD],
        Some(Motion::Linear { velocity: v, start, stop }) => {
            [[1.0, *start as f32, *stop as f32, 0.0], [v[0] as f32, v[1] as f32, v[2] as f32, 0.0], none]
        }
        Some(Motion::Sinusoidal { axis, amplitude, period, phase, start, stop }) => {
            let a = unit_vector(*axis).map(|x| (x * amplitude) as f32);
            let stop = stop.map_or(f32::INFINITY, |s| s as f32);
            [[2.0, *start as f32, stop, *period as f32], [a[0], a[1], a[2], *phase as f32], none]
        }
        Some(Motion::Table { rows, .. }) => {
            let first = table.len() as f32;
            table.extend(rows.iter().map(|r| r.map(|x| x as f32)));
            [[3.0, first, rows.len() as f32, 0.0], none, none]
        }
        Some(Motion::Rotation { axis, centre, angular_velocity, start, stop }) => {
            let (k, c) = (unit_vector(*axis).map(|x| x as f32), centre.map(|x| x as f32));
            let w = *angular_velocity as f32;
            [[4.0, *start as f32, *stop as f32, w], [k[0], k[1], k[2], 0.0], [c[0], c[1], c[2], 0.0]]
        }
        Some(Motion::Swing { axis, centre, amplitude, period, phase, start, stop }) => {
            let (k, c) = (unit_vector(*axis).map(|x| x as f32), centre.map(|x| x as f32));
            let stop = stop.map_or(f32::INFINITY, |s| s as f32);
            [
                [6.0, *start as f32, stop, *period as f32],
                [k[0], k[1], k[2], *amplitude as f32],
                [c[0], c[1], c[2], *phase as f32],
            ]
        }
    }
}

/// The buffers a search needs besides the cell tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SearchSizes {
    /// Entries of the octant map's voxel-neighbour table.
    pub voxel_table: usize,
    /// Neighbour slots per particle.
    pub list_slots: usize,
}

/// Everything the step needs to know about the physics of a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub grid: Grid,
    pub kernel: SmoothingKernel,
    /// Mass of a fluid particle: rho0 dp^D, so the lattice starts at rest density.
    pub particle_mass: f64,
    pub rest_density: f64,
    /// The initial particle spacing dp (m).
    pub spacing: f64,
    pub gravity: [f64; 3],
    pub density: DensityMethod,
    /// The weakly compressible models' pressure from density (None with DFSPH).
    pub equation_of_state: Option<EquationOfState>,
    pub pressure_solver: PressureSolver,
    pub viscosity: Viscosity,
    pub walls: Walls,
    pub time_step: TimeStep,
    pub shifting: Shifting,
    pub search: NeighbourSearch,
    pub interaction: Interaction,
    /// The octant map's list length (0 with the cell list, which stores none).
    pub neighbours_to_find: u32,
    /// The box integrate keeps particles in: the domain, whose faces are the
    /// wall surfaces with either kind of wall.
    pub wall_min: [f64; 3],
    pub wall_max: [f64; 3],
    /// Whether an obstacle moves (kernels/motion.cl).
    pub moving_bodies: bool,
    /// Whether the whole tank moves (`Scene::tank_motion`): its motion is
    /// the last of `motion_records`, body `obstacles + 1`.
    pub tank_moves: bool,
    /// The obstacles, the bodies 1 ..= obstacles of motion.cl.
    pub obstacles: usize,
    /// The scene's damping zones (kernels/integrate.cl).
    pub damping_zones: usize,
    /// Beyond these a fluid particle has left the domain (half a spacing out).
    pub escape_min: [f64; 3],
    pub escape_max: [f64; 3],
    /// The scene's deepest water (`Scene::fluid_head`, m).
    pub fluid_head: f64,
}

impl Model {
    pub fn new(scene: &Scene) -> Self {
        let grid = Grid::new(scene);
        let physics = &scene.physics;
        Model {
            grid,
            kernel: SmoothingKernel::new(physics.kernel, scene.smoothing_length(), scene.dimensions as usize),
            particle_mass: physics.rest_density * scene.spacing.powi(scene.dimensions as i32),
            rest_density: physics.rest_density,
            spacing: scene.spacing,
            gravity: physics.gravity,
            density: physics.density,
            equation_of_state: physics.equation_of_state,
            pressure_solver: physics.pressure,
            viscosity: physics.viscosity,
            walls: physics.walls,
            time_step: physics.time_step,
            shifting: physics.shifting,
            search: physics.neighbour_search,
            interaction: physics.interaction,
            neighbours_to_find: physics.neighbour_list_length().unwrap_or(0),
            moving_bodies: scene.obstacles.iter().any(|o| o.moves()),
            tank_moves: scene.tank_motion.is_some(),
            obstacles: scene.obstacles.len(),
            damping_zones: scene.damping.len(),
            wall_min: scene.domain.min,
            wall_max: scene.domain.max,
            escape_min: scene.domain.min.map(|x| x - 0.5 * scene.spacing),
            escape_max: scene.domain.max.map(|x| x + 0.5 * scene.spacing),
            fluid_head: scene.fluid_head(),
        }
    }

    /// The speed of sound c0 = sqrt(dp/drho) at rest density; 0 for DFSPH's
    /// incompressible fluid.
    pub fn speed_of_sound(&self) -> f64 {
        self.equation_of_state.map_or(0.0, |eos| eos.speed_of_sound())
    }

    /// Whether the step runs DFSPH's pressure solver (kernels/dfsph.cl).
    pub fn dfsph(&self) -> bool {
        self.pressure_solver.is_dfsph()
    }

    /// The factor on every particle's volume (its lattice cell's) that makes
    /// the initial lattice sum to rest density: 1 / (dp^D sum_k W(|k| dp))
    /// over the lattice points k within the support, with DFSPH; 1 for the
    /// weakly compressible models, which absorb the lattice's few tenths of
    /// a percent of excess as a pressure. DFSPH's solver would have to
    /// remove it, and a uniform excess has no pressure gradient to remove
    /// it with but at the free surface: the solve then crawls.
    pub fn volume_scale(&self) -> f64 {
        if !self.dfsph() {
            return 1.0;
        }
        let sum: f64 = self.lattice_offsets().map(|d| self.kernel.w(super::reference::length(d))).sum();
        1.0 / (sum * self.spacing.powi(self.grid.dimensions as i32))
    }

    /// The displacements of the initial lattice's points within reach of
    /// the support from a point of it (itself included): a cube of them,
    /// which the kernel clips.
    fn lattice_offsets(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        let dp = self.spacing;
        let reach = (self.kernel.support_radius / dp).ceil() as i64;
        let z = if self.grid.dimensions == 3 { reach } else { 0 };
        (-reach..=reach).flat_map(move |i| {
            (-reach..=reach).flat_map(move |j| (-z..=z).map(move |k| [i as f64 * dp, j as f64 * dp, k as f64 * dp]))
        })
    }

    /// The least denominator of DFSPH's factor alpha (kernels/dfsph.cl):
    /// a hundredth of a bulk lattice particle's m^2 sum_j |grad W_ij|^2.
    /// Below it a particle has too few neighbours, or sits among boundary
    /// particles on all sides (their gradients cancel), for a stiffness to
    /// move it without flinging it: it gets alpha = 0, and the walls'
    /// faces (integrate) hold it.
    pub fn dfsph_denominator_floor(&self) -> f64 {
        let mass = self.rest_density * self.spacing.powi(self.grid.dimensions as i32) * self.volume_scale();
        let squares: f64 =
            self.lattice_offsets().map(|d| self.kernel.gradient(d)).map(|g| g.iter().map(|x| x * x).sum::<f64>()).sum();
        0.01 * mass * mass * squares
    }

    /// The fewest neighbours (fluid and boundary) a particle needs for
    /// DFSPH's divergence solve to correct it (kernels/dfsph.cl): 55% of a
    /// bulk lattice particle's. Fewer, at a free surface or in a splash,
    /// and the divergence its few neighbours make is no divergence of the
    /// flow, while its factor alpha (that of a nearly empty kernel) turns it
    /// into a stiffness that flings the pair apart: the 2D dam break's
    /// splash gained energy until it failed the watch at t = 2.15 s,
    /// 447 m/s (measured). SPlisHSPlasH skips such particles in the same
    /// way (about 60% of its bulk count); the density solve needs no such
    /// rule, its error being the excess density a deficient particle lacks.
    pub fn dfsph_min_neighbours(&self) -> u32 {
        let support = self.kernel.support_radius;
        let bulk = self
            .lattice_offsets()
            .map(|[x, y, z]| (x * x + y * y + z * z).sqrt())
            .filter(|&r| r > 0.0 && r < support)
            .count();
        (DFSPH_NEIGHBOUR_SHARE * bulk as f64).ceil() as u32
    }

    /// Tait's B = c0^2 rho0 / gamma.
    pub fn tait_b(&self) -> f64 {
        match self.equation_of_state {
            Some(EquationOfState::Tait { speed_of_sound, gamma, .. }) => {
                speed_of_sound.powi(2) * self.rest_density / gamma
            }
            Some(EquationOfState::Linear { .. }) | None => 0.0,
        }
    }

    /// Pressure from density (the CPU twin of `equation_of_state` in
    /// kernels/equation_of_state.cl); 0 with DFSPH, whose pressure is its
    /// solver's, not a function of density.
    pub fn pressure(&self, density: f64) -> f64 {
        match self.equation_of_state {
            None => 0.0,
            Some(EquationOfState::Linear { stiffness }) => stiffness * (density - self.rest_density),
            Some(EquationOfState::Tait { gamma, clamp_negative, background_pressure, .. }) => {
                let p = self.tait_b() * ((density / self.rest_density).powf(gamma) - 1.0) + background_pressure;
                if clamp_negative { p.max(0.0) } else { p }
            }
        }
    }

    /// The density whose (unclamped) pressure is `pressure`: the equation of
    /// state inverted (rest density for DFSPH's incompressible fluid).
    pub fn density_of_pressure(&self, pressure: f64) -> f64 {
        match self.equation_of_state {
            None => self.rest_density,
            Some(EquationOfState::Linear { stiffness }) => self.rest_density + pressure / stiffness,
            Some(EquationOfState::Tait { gamma, background_pressure, .. }) => {
                self.rest_density * ((pressure - background_pressure) / self.tait_b() + 1.0).powf(1.0 / gamma)
            }
        }
    }

    /// The specific internal (elastic) energy of the barotropic fluid,
    /// e(rho) = integral from rho0 to rho of p(r) / r^2 dr, in J/kg: the work
    /// compression (or, with tension, expansion) stores per kilogram, the
    /// integral of SPH's energy equation du/dt = (p / rho^2) d rho/dt
    /// (Monaghan 1992, Annu. Rev. Astron. Astrophys. 30) for a barotropic
    /// fluid. Zero at rest density; with the negative pressures clamped,
    /// nothing is stored below the density where p = 0. DFSPH's fluid is
    /// incompressible and stores none.
    pub fn internal_energy(&self, density: f64) -> f64 {
        let rho0 = self.rest_density;
        match self.equation_of_state {
            None => 0.0,
            Some(EquationOfState::Linear { stiffness }) => stiffness * ((density / rho0).ln() + rho0 / density - 1.0),
            Some(EquationOfState::Tait { gamma, clamp_negative, background_pressure, .. }) => {
                let b = self.tait_b();
                // an antiderivative of p(r) / r^2 for the unclamped p
                let compressed = |r: f64| match gamma - 1.0 {
                    0.0 => b / rho0 * (r / rho0).ln(),
                    g1 => b / (rho0 * g1) * (r / rho0).powf(g1),
                };
                let f = |r: f64| compressed(r) - (background_pressure - b) / r;
                let zero_pressure = rho0 * (1.0 - background_pressure / b).max(0.0).powf(1.0 / gamma);
                let rho = if clamp_negative { density.max(zero_pressure) } else { density };
                f(rho) - f(rho0)
            }
        }
    }

    /// The density at `depth` below the free surface of water at rest under
    /// gravity `g`: the solution of dp/dz = -rho g with this equation of
    /// state and p = 0 (or the background pressure) at the surface. With
    /// Tait's, c^2 = dp/drho = c0^2 (rho/rho0)^(gamma - 1) integrates to
    /// rho = rho0 (1 + (gamma - 1) g depth / c0^2)^(1 / (gamma - 1)); with a
    /// constant c^2 (linear, or gamma = 1) to rho = rho0 exp(g depth / c0^2).
    /// The column weighs what its pressure carries at every depth, so it
    /// starts in equilibrium (rho0 g depth would be light by ~g depth / c0^2).
    /// DFSPH's incompressible fluid is at rest density at every depth.
    pub fn hydrostatic_density(&self, g: f64, depth: f64) -> f64 {
        let c2 = self.speed_of_sound().powi(2);
        match self.equation_of_state {
            None => self.rest_density,
            Some(EquationOfState::Tait { gamma, .. }) if gamma > 1.0 => {
                self.rest_density * (1.0 + (gamma - 1.0) * g * depth / c2).powf(1.0 / (gamma - 1.0))
            }
            _ => self.rest_density * (g * depth / c2).exp(),
        }
    }

    /// The hydrostatic density gradient at density `rho` against its value at
    /// rest density, rho g / c(rho)^2 over rho0 g / c0^2 (the CPU twin of
    /// `hydrostatic_stiffening` in kernels/equation_of_state.cl): with
    /// Tait's c^2 = c0^2 (rho/rho0)^(gamma - 1) it is (rho/rho0)^(2 - gamma);
    /// a linear equation of state has one sound speed, and the factor is 1.
    /// The density diffusion leaves this part of a density difference
    /// alone, so that it keeps the column's own hydrostatic profile
    /// ([`Model::hydrostatic_density`]) rather than the linearised one.
    /// Below rest density, where no column at rest is, the factor is held
    /// at 1: Tait's grows without bound there and diffused a rarefied
    /// splash apart.
    pub fn hydrostatic_stiffening(&self, rho: f64) -> f64 {
        match self.equation_of_state {
            Some(EquationOfState::Tait { gamma, .. }) => (rho / self.rest_density).max(1.0).powf(2.0 - gamma),
            _ => 1.0,
        }
    }

    /// Fickian shifting's D = A h |v|max dt for a step of `dt` from a state
    /// whose largest fluid speed is `max_speed` (kernels/shifting.cl), or
    /// `None` without shifting.
    pub fn shift_coefficient(&self, dt: f64, max_speed: f64) -> Option<f64> {
        match self.shifting {
            Shifting::None => None,
            Shifting::Fickian { coefficient } => Some(coefficient * self.kernel.smoothing_length * max_speed * dt),
        }
    }

    /// The sizes of the search's own buffers: the octant map's voxel table
    /// (entries) and list slots per particle; one entry and none with the cell list.
    pub fn search_sizes(&self) -> SearchSizes {
        match self.search {
            NeighbourSearch::OctantMap => SearchSizes {
                voxel_table: self.grid.cell_count() * self.grid.search_table(),
                list_slots: self.neighbours_to_find as usize,
            },
            NeighbourSearch::CellList => SearchSizes { voxel_table: 1, list_slots: 0 },
        }
    }

    /// Whether the density rate and the forces share one neighbour pass.
    pub fn fused(&self) -> bool {
        self.interaction == Interaction::Fused
    }

    /// Whether a failed step can be retried: the adaptive time step keeps a
    /// snapshot of the state to go back to.
    pub fn keeps_snapshot(&self) -> bool {
        matches!(self.time_step, TimeStep::Adaptive { .. })
    }

    /// The build options for exactly this model.
    pub fn defines(&self) -> Defines {
        let mut d = Defines::new();
        let g = &self.grid;
        d.set("DIMENSIONS", g.dimensions);
        d.set("GHOST_ID", super::GHOST_ID);
        for (a, axis) in ["X", "Y", "Z"].iter().enumerate() {
            d.set(&format!("GRID_CELLS_{axis}"), g.cells[a]);
            d.set_float(&format!("GRID_MIN_{axis}"), g.min[a]);
            d.set_float(&format!("CELL_SIZE_{axis}"), g.cell_size[a]);
            d.set_float(&format!("DOMAIN_SIZE_{axis}"), g.size[a]);
            d.set(&format!("PERIODIC_{axis}"), g.periodic[a] as u32);
            d.set_float(&format!("WALL_MIN_{axis}"), self.wall_min[a]);
            d.set_float(&format!("WALL_MAX_{axis}"), self.wall_max[a]);
            d.set_float(&format!("ESCAPE_MIN_{axis}"), self.escape_min[a]);
            d.set_float(&format!("ESCAPE_MAX_{axis}"), self.escape_max[a]);
            d.set_float(&format!("GRAVITY_{axis}"), self.gravity[a]);
        }
        let k = &self.kernel;
        d.set_float("SMOOTHING_LENGTH", k.smoothing_length);
        d.set_float("SUPPORT_RADIUS", k.support_radius);
        d.set_float("KERNEL_NORM", k.norm);
        match k.choice {
            KernelChoice::Mueller => {
                d.flag("KERNEL_MUELLER").set_float("SPIKY_GRAD_NORM", k.spiky_gradient_norm());
            }
            KernelChoice::Wendland => {
                d.flag("KERNEL_WENDLAND");
            }
            KernelChoice::CubicSpline => {
                d.flag("KERNEL_CUBIC_SPLINE");
            }
        }
        d.set_float("REST_DENSITY", self.rest_density);
        match self.density {
            DensityMethod::Summation => {
                d.flag("DENSITY_SUMMATION");
            }
            DensityMethod::Continuity { diffusion } => {
                d.flag("DENSITY_CONTINUITY");
                if diffusion > 0.0 {
                    d.flag("DENSITY_DIFFUSION").set_float("DIFFUSION_DELTA", diffusion);
                }
            }
        }
        d.set_float("SPEED_OF_SOUND", self.speed_of_sound());
        match self.equation_of_state {
            None => {}
            Some(EquationOfState::Linear { stiffness }) => {
                d.flag("EOS_LINEAR").set_float("STIFFNESS", stiffness);
            }
            Some(EquationOfState::Tait { gamma, clamp_negative, background_pressure, .. }) => {
                d.flag("EOS_TAIT")
                    .set_float("TAIT_B", self.tait_b())
                    .set_float("TAIT_GAMMA", gamma)
                    .set("TAIT_GAMMA_INTEGER", if gamma.fract() == 0.0 && gamma <= 16.0 { gamma as u32 } else { 0 })
                    .set("CLAMP_NEGATIVE_PRESSURE", clamp_negative as u32)
                    .set_float("BACKGROUND_PRESSURE", background_pressure);
            }
        }
        d.set("MOVING_BODIES", self.moving_bodies as u32);
        d.set("TANK_MOTION", self.tank_moves as u32);
        d.set("TANK_BODY", self.obstacles as u32 + 1);
        d.set("MOTION_RECORD", MOTION_RECORD as u32);
        d.set("DAMPING_ZONES", self.damping_zones as u32);
        for (kind, name) in MOTION_KINDS {
            d.set(name, kind);
        }
        d.set("PRESSURE_DFSPH", self.dfsph() as u32);
        if let PressureSolver::Dfsph { density_tolerance, divergence_tolerance, max_iterations } = self.pressure_solver
        {
            d.set_float("DFSPH_DENOMINATOR_FLOOR", self.dfsph_denominator_floor())
                .set("DFSPH_MIN_NEIGHBOURS", self.dfsph_min_neighbours())
                .set_float("DENSITY_TOLERANCE", density_tolerance)
                .set_float("DIVERGENCE_TOLERANCE", divergence_tolerance)
                .set("MAX_ITERATIONS", max_iterations);
        }
        match self.viscosity {
            Viscosity::None => {}
            Viscosity::Laplacian { dynamic_viscosity } => {
                d.flag("VISCOSITY_LAPLACIAN")
                    .set_float("DYNAMIC_VISCOSITY", dynamic_viscosity)
                    .set_float("VISCOSITY_LAPLACIAN_NORM", k.viscosity_laplacian_norm());
            }
            Viscosity::Artificial { alpha } => {
                d.flag("VISCOSITY_ARTIFICIAL").set_float("ARTIFICIAL_ALPHA", alpha);
            }
            Viscosity::Morris { dynamic_viscosity } => {
                d.flag("VISCOSITY_MORRIS").set_float("DYNAMIC_VISCOSITY", dynamic_viscosity);
            }
        }
        let (restitution, slip) = match self.walls {
            Walls::Reflect { restitution } => (restitution, Slip::Free),
            Walls::BoundaryParticles { slip, .. } => (0.0, slip),
        };
        d.set_float("RESTITUTION", restitution);
        d.set("WALL_NO_SLIP", (slip == Slip::NoSlip) as u32);
        match self.search {
            NeighbourSearch::OctantMap => {
                d.flag("NEIGHBOUR_SEARCH_OCTANT_MAP").set("NEIGHBOURS_TO_FIND", self.neighbours_to_find);
            }
            NeighbourSearch::CellList => {
                d.flag("NEIGHBOUR_SEARCH_CELL_LIST");
            }
        }
        d.set("CELL_ORDER_MORTON", (g.order == CellOrder::Morton) as u32);
        d.set("CELL_REACH", g.reach);
        d.set("INTERACTION_FUSED", self.fused() as u32);
        let bits = g.axis_key_bits();
        d.set("KEY_BITS_X", bits[0]).set("KEY_BITS_Y", bits[1]).set("KEY_BITS_Z", bits[2]);
        d.set("KEY_LEVELS", bits.iter().max().copied().unwrap_or(0));
        d.set("KEY_COUNT", format!("{}u", g.key_count()));
        match self.time_step {
            TimeStep::Fixed(dt) => {
                d.set("TIME_STEP_FIXED", 1).set_float("FIXED_TIME_STEP", dt);
            }
            TimeStep::Adaptive { cfl, max } => {
                d.set("TIME_STEP_FIXED", 0).set_float("CFL", cfl).set_float("MAX_TIME_STEP", max);
                d.set("HAS_TIME_STEP_BOUND", self.time_step_bound().is_some() as u32);
                if let Some(dt) = self.time_step_bound() {
                    d.set_float("TIME_STEP_BOUND", dt);
                }
            }
        }
        d.set("SHIFTING", self.shifting.is_on() as u32);
        if let Shifting::Fickian { coefficient } = self.shifting {
            d.set_float("SHIFT_COEFFICIENT", coefficient);
        }
        StepRecord::defines(&mut d);
        d
    }

    /// Each obstacle's motion as kernels/motion.cl reads it, then the
    /// tank's if it moves, [`MOTION_RECORD`] float4 a body: (kind, start,
    /// stop, period or angular velocity), (the velocity, the unit axis times
    /// the amplitude, or a rotation's unit axis; phase) and (a rotation's
    /// centre); a table's are (kind, its first row, its row count, -), its
    /// rows (time, x, y, z) in the second list, all tables one after the
    /// other; a sequence's (kind, the record index of its first part, its
    /// part count, -), its parts' records after every body's. Both empty
    /// when nothing moves.
    pub fn motion_records(scene: &Scene) -> (Vec<[f32; 4]>, Vec<[f32; 4]>) {
        let mut table: Vec<[f32; 4]> = Vec::new();
        let mut records = Vec::new();
        if scene.tank_motion.is_none() && !scene.obstacles.iter().any(|o| o.moves()) {
            return (records, table);
        }
        let motions = scene.obstacles.iter().map(|o| o.motion.as_ref()).chain(scene.tank_motion.as_ref().map(Some));
        let bodies = motions.clone().count();
        // a sequence's parts, after every body's record
        let mut parts = Vec::new();
        for motion in motions {
            let record = match motion {
                Some(Motion::Sequence(sequence)) => {
                    let first = (bodies + parts.len() / MOTION_RECORD) as f32;
                    for part in sequence {
                        parts.extend(motion_record(Some(part), &mut table));
                    }
                    [[5.0, first, sequence.len() as f32, 0.0], [0.0; 4], [0.0; 4]]
                }
                other => motion_record(other, &mut table),
            };
            records.extend(record);
        }
        records.extend(parts);
        (records, table)
    }

    /// The damping zones as kernels/integrate.cl reads them, two float4 a
    /// zone: (from, rate) and ((to - from) / |to - from|^2, -), so that s =
    /// (x - from) . the second.
    pub fn damping_records(scene: &Scene) -> Vec<[f32; 4]> {
        let dims = scene.dimensions as usize;
        scene
            .damping
            .iter()
            .flat_map(|zone| {
                let d: [f64; 3] = std::array::from_fn(|a| if a < dims { zone.to[a] - zone.from[a] } else { 0.0 });
                let squared: f64 = d.iter().map(|x| x * x).sum();
                let (from, along) = (zone.from.map(|x| x as f32), d.map(|x| (x / squared) as f32));
                [[from[0], from[1], from[2], zone.rate as f32], [along[0], along[1], along[2], 0.0]]
            })
            .collect()
    }

    /// The viscous limit 0.125 h^2 rho0 / mu on the time step of a physical
    /// viscosity (Morris, Fox & Zhu 1997), if there is one.
    pub fn viscous_time_step(&self) -> Option<f64> {
        let h = self.kernel.smoothing_length;
        self.viscosity.dynamic_viscosity().filter(|&mu| mu > 0.0).map(|mu| 0.125 * h * h * self.rest_density / mu)
    }

    /// DFSPH's limit from the weight of its deepest water, 0.5 h / sqrt(|g|
    /// H) (H: `fluid_head`), if it has gravity. The solver makes the
    /// density it predicts to first order in dt; a displacement of
    /// alternate rows changes no first-order density (the pairs of rows
    /// either side cancel), so the solver never sees it, while the
    /// hydrostatic pressure's pair forces, of order p / (rho h) = |g| H /
    /// h, drive it at a rate sqrt(|g| H) / h. The CFL condition on the
    /// velocity, which is near 0 in water at rest, does not bound it.
    /// The 2D tank at rest (Wendland, h = 1.5 dp) held at fixed steps of
    /// 1.03 (H = 0.5 m, H/dp 100), 1.08 (H/dp 67) and 1.15 h / sqrt(|g| H)
    /// (H = 0.25 m, dp 5 mm), and sank and blew up at 1.18, 1.28 and 1.25,
    /// its bottom rows pairing; at 0.5 (a margin of two) it held for 0.5 s
    /// with 0.62% of compression at H/dp 100 (docs/VALIDATION.md section
    /// 8). In a flow the CFL condition takes over: pressures of rho |v|^2
    /// come with their speeds.
    pub fn pressure_time_step(&self) -> Option<f64> {
        let weight = super::reference::length(self.gravity) * self.fluid_head;
        (self.dfsph() && weight > 0.0).then(|| 0.5 * self.kernel.smoothing_length / weight.sqrt())
    }

    /// The bounds on the adaptive time step that the state does not change
    /// (`viscous_time_step`, `pressure_time_step`): the smaller, if any.
    pub fn time_step_bound(&self) -> Option<f64> {
        [self.viscous_time_step(), self.pressure_time_step()].into_iter().flatten().reduce(f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::parse_scene;

    fn model(equation_of_state: &str) -> Model {
        let text = format!(
            r#"Scene(
                name: "eos",
                domain: (min: (0.0, 0.0, 0.0), max: (1.0, 1.0, 1.0)),
                spacing: 0.1,
                fluid: [(min: (0.0, 0.0, 0.0), max: (0.5, 0.5, 0.5))],
                physics: (smoothing_length: Spacings(1.3), equation_of_state: {equation_of_state}, time_step: Fixed(0.001)),
            )"#
        );
        Model::new(&parse_scene(std::path::Path::new("inline"), &text).unwrap())
    }

    #[test]
    fn internal_energy_integrates_pressure_over_density_squared() {
        for eos in [
            "Linear(stiffness: 30.0)",
            "Tait(speed_of_sound: 20.0)",
            "Tait(speed_of_sound: 20.0, clamp_negative: true)",
            "Tait(speed_of_sound: 10.0, gamma: 7.0, background_pressure: 5000.0)",
            "Tait(speed_of_sound: 10.0, gamma: 7.0, clamp_negative: true, background_pressure: 5000.0)",
            "Tait(speed_of_sound: 15.0, gamma: 1.0)",
        ] {
            let model = model(eos);
            for rho in [400.0, 700.0, 990.0, 1000.0, 1003.0, 1100.0, 2500.0] {
                // the midpoint rule over 20000 steps from rho0
                let n = 20_000;
                let h = (rho - model.rest_density) / n as f64;
                let numeric: f64 = (0..n)
                    .map(|k| {
                        let r = model.rest_density + (k as f64 + 0.5) * h;
                        model.pressure(r) / (r * r) * h
                    })
                    .sum();
                let exact = model.internal_energy(rho);
                assert!(
                    (exact - numeric).abs() <= 1e-6 * numeric.abs().max(1e-3),
                    "{eos} at {rho}: {exact} vs {numeric}"
                );
            }
        }
    }
    #[test]
    fn the_hydrostatic_stiffening_is_one_below_rest_density() {
        // Tait's profile with the factor (rho/rho0)^(2 - gamma) below rho0 has
        // rho^(gamma - 1) falling linearly with height: from half the rest
        // density it reaches 0 within 0.3 m (c0 = 33, gamma = 7), so a tall
        // rarefied splash has no profile to keep and was diffused apart
        let tait = model("Tait(speed_of_sound: 33.0, gamma: 7.0, clamp_negative: true)");
        for rho in [300.0, 500.0, 870.0, 999.0, 1000.0] {
            assert_eq!(tait.hydrostatic_stiffening(rho), 1.0, "at {rho}");
        }
        for rho in [1000.5, 1010.0, 1080.0] {
            let factor = (rho / 1000.0_f64).powi(-5);
            assert!((tait.hydrostatic_stiffening(rho) - factor).abs() < 1e-12, "at {rho}");
        }
        assert_eq!(model("Linear(stiffness: 30.0)").hydrostatic_stiffening(500.0), 1.0);
    }
}
