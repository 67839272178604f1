//! The physics a scene file chooses (its `physics: (...)`): the model the
//! kernels are built with (`-D` options). Documented with one example per
//! option in `data/README.md`.

use serde::Deserialize;

use super::schema::Vec3;

/// The physical model, compiled into the kernels (`-D` options).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Physics {
    #[serde(default = "default_gravity")]
    pub gravity: Vec3,
    /// Rest density rho0 in kg/m^3.
    #[serde(default = "default_rest_density")]
    pub rest_density: f64,
    /// Smoothing length h; the support radius is `kernel.support_factor() * h`.
    pub smoothing_length: SmoothingLength,
    #[serde(default)]
    pub kernel: KernelChoice,
    /// How density is found: by summation (the thesis) or by the continuity equation.
    #[serde(default)]
    pub density: DensityMethod,
    /// How pressure is found: from density by `equation_of_state` (weakly
    /// compressible, the default) or by DFSPH's incompressible solver.
    #[serde(default)]
    pub pressure: PressureSolver,
    /// Pressure from density; weakly compressible scenes only (DFSPH has none).
    #[serde(default)]
    pub equation_of_state: Option<EquationOfState>,
    #[serde(default)]
    pub viscosity: Viscosity,
    #[serde(default)]
    pub walls: Walls,
    pub time_step: TimeStep,
    /// How each particle finds its neighbours.
    #[serde(default)]
    pub neighbour_search: NeighbourSearch,
    /// How the cells of the search are numbered, which is the order particles are sorted in.
    #[serde(default)]
    pub cell_order: CellOrder,
    /// How wide the cell list's cells are: the support radius, or half of it.
    #[serde(default)]
    pub cell_width: CellWidth,
    /// How many neighbour passes a step makes with the continuity density.
    #[serde(default)]
    pub interaction: Interaction,
    /// The most neighbours a particle stores (`neighbours_to_find` of the
    /// thesis; `OctantMap` only, default 64).
    #[serde(default)]
    pub neighbours_to_find: Option<u32>,
    /// The instability watch stops a run when a fluid particle is compressed
    /// more than this over rest density (rho/rho0 - 1; 1.0 = 100%).
    #[serde(default = "default_max_compression")]
    pub max_compression: f64,
    /// Particle shifting, which keeps the particle distribution regular (off by default).
    #[serde(default)]
    pub shifting: Shifting,
}

fn default_gravity() -> Vec3 {
    [0.0, -9.81, 0.0]
}
fn default_rest_density() -> f64 {
    1000.0
}
fn default_max_compression() -> f64 {
    1.0
}

/// The neighbours a particle stores with the octant map when the scene does not say.
pub const DEFAULT_NEIGHBOURS_TO_FIND: u32 = 64;

impl Physics {
    /// The speed of sound c0 of the equation of state; 0 with DFSPH, whose
    /// fluid is incompressible (its time step then follows the flow alone).
    pub fn speed_of_sound(&self) -> f64 {
        self.equation_of_state.map_or(0.0, |eos| eos.speed_of_sound())
    }

    /// The octant map's list length, or `None` with the cell list (no lists).
    pub fn neighbour_list_length(&self) -> Option<u32> {
        match self.neighbour_search {
            NeighbourSearch::OctantMap => Some(self.neighbours_to_find.unwrap_or(DEFAULT_NEIGHBOURS_TO_FIND)),
            NeighbourSearch::CellList => None,
        }
    }
}

/// How each particle finds its neighbours (kernels/search.cl).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub enum NeighbourSearch {
    /// The thesis's search: cells twice the support radius wide, each
    /// particle searching the 2^D cells towards its octant and storing up to
    /// `neighbours_to_find` neighbours, which the density and force passes
    /// then read.
    OctantMap,
    /// No stored lists: cells one support radius wide, and every pass scans
    /// the 3^D cells around the particle, the cells of an x-row as one range
    /// of sorted particles (3^(D-1) ranges a particle).
    #[default]
    CellList,
}

/// The neighbour passes of a step with the continuity density.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub enum Interaction {
    /// A pass for the density rate, which advances the density, and one for
    /// the forces, whose pressure is that of the advanced density (a
    /// symplectic Euler step in velocity and density).
    #[default]
    Separate,
    /// One pass for both, as DualSPHysics's interaction kernel: the forces
    /// take the pressure of the density extrapolated over the step by the
    /// last step's rate, and the rate found in the same pass advances the
    /// density. Continuity density only.
    Fused,
}

/// How the grid's cells are numbered: the order particles are sorted in.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub enum CellOrder {
    /// x fastest, then y, then z.
    #[default]
    Index,
    /// The Z-order (Morton) code of the cell: neighbouring cells are near in
    /// memory in all directions, at the price of one range per cell in the
    /// cell-list search.
    Morton,
}

/// How wide the cells of the cell-list search are. Narrower cells cover the
/// support sphere more tightly: in 3D a particle scans 27 cells of width s
/// (27 s^3) with `SupportRadius` and 125 of width s/2 (15.6 s^3) with
/// `HalfSupportRadius`, for a sphere of 4.2 s^3, at the price of 25 ranges
/// (5 in 2D) instead of 9 (3) and 8 times the cells (4 in 2D) in the table.
/// DualSPHysics offers both (its `CellMode` 2h and h).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub enum CellWidth {
    /// Half the support radius in 3D, the support radius in 2D: in 3D half
    /// cells took 9 to 34% off the step on an H100 from 130k particles up
    /// and 17% on PoCL at 16k; in 2D they gained nothing (BENCHMARKS.md). Whole cells in
    /// 3D too where half ones would make a grid too large to build
    /// (`Grid::new`).
    #[default]
    Auto,
    /// Cells at least the support radius wide; the 3^D around a particle are scanned.
    SupportRadius,
    /// Cells at least half the support radius wide; the 5^D around a particle are scanned.
    HalfSupportRadius,
}

impl CellWidth {
    /// Cells on each side of a particle's own that the cell list scans in
    /// a scene of `dimensions`, if the grid allows (`Grid::reach` says
    /// what a scene's grid has).
    pub fn reach(self, dimensions: u32) -> usize {
        match self {
            CellWidth::Auto if dimensions == 3 => 2,
            CellWidth::Auto | CellWidth::SupportRadius => 1,
            CellWidth::HalfSupportRadius => 2,
        }
    }
}

/// The smoothing length, absolute or as a multiple of the spacing.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum SmoothingLength {
    Metres(f64),
    Spacings(f64),
}

impl SmoothingLength {
    /// h in metres at particle spacing `spacing` (the one place it is resolved).
    pub fn metres(self, spacing: f64) -> f64 {
        match self {
            SmoothingLength::Metres(h) => h,
            SmoothingLength::Spacings(k) => k * spacing,
        }
    }
}

/// The smoothing kernel family.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub enum KernelChoice {
    /// Mueller, Charypar & Gross 2003: poly6 for density, spiky gradient for
    /// pressure, viscosity-kernel Laplacian; support radius = h (the thesis).
    #[default]
    Mueller,
    /// Wendland C2 (Wendland 1995; Dehnen & Aly 2012), support 2h.
    Wendland,
    /// The M4 cubic spline (Monaghan & Lattanzio 1985), support 2h.
    CubicSpline,
}

impl KernelChoice {
    /// Support radius over smoothing length.
    pub fn support_factor(self) -> f64 {
        match self {
            KernelChoice::Mueller => 1.0,
            KernelChoice::Wendland | KernelChoice::CubicSpline => 2.0,
        }
    }
}

/// How particle densities are obtained.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum DensityMethod {
    /// rho_i = sum_j m_j W_ij each step (the thesis).
    #[default]
    Summation,
    /// d rho_i / dt = sum_j m_j v_ij . grad W_ij, integrated in time (Monaghan
    /// 1992), with the density diffusion term of Molteni & Colagrossi (2009)
    /// scaled by `diffusion` (delta, typically 0.1; 0 turns it off).
    Continuity {
        #[serde(default)]
        diffusion: f64,
    },
}

/// How the pressure that keeps the fluid's density is found.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum PressureSolver {
    /// Weakly compressible: the pressure follows the density by the scene's
    /// `equation_of_state`, and the time step by the speed of sound.
    #[default]
    EquationOfState,
    /// Divergence-free SPH (Bender & Koschier 2015, 2017, IEEE TVCG 23(3)):
    /// each step a solver makes the velocity field divergence-free and the
    /// predicted density the rest density, to the tolerances given (each the
    /// mean over the fluid of the density error relative to rest density:
    /// of the predicted density, and of the change the velocity divergence
    /// makes over one step), in at most `max_iterations` iterations each.
    /// The time step is limited by the flow's speed, not by sound's.
    /// Summation density and boundary-particle walls only (kernels/dfsph.cl).
    Dfsph {
        #[serde(default = "default_density_tolerance")]
        density_tolerance: f64,
        #[serde(default = "default_divergence_tolerance")]
        divergence_tolerance: f64,
        #[serde(default = "default_max_iterations")]
        max_iterations: u32,
    },
}

fn default_density_tolerance() -> f64 {
    0.001
}
fn default_divergence_tolerance() -> f64 {
    0.01
}
fn default_max_iterations() -> u32 {
    100
}

impl PressureSolver {
    pub fn is_dfsph(self) -> bool {
        matches!(self, PressureSolver::Dfsph { .. })
    }
}

/// Pressure from density.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum EquationOfState {
    /// p = k (rho - rho0) (Desbrun & Gascuel 1996; the thesis).
    Linear { stiffness: f64 },
    /// Tait: p = B ((rho/rho0)^gamma - 1), B = c0^2 rho0 / gamma (Monaghan 1994;
    /// Becker & Teschner 2007). `clamp_negative` sets p = max(p, 0), which keeps
    /// free surfaces of summation-density SPH from clumping.
    Tait {
        speed_of_sound: f64,
        #[serde(default = "default_gamma")]
        gamma: f64,
        #[serde(default)]
        clamp_negative: bool,
        /// Added to p (Taylor-Green needs it to keep p > 0 in the vortex cores).
        #[serde(default)]
        background_pressure: f64,
    },
}

impl EquationOfState {
    /// The speed of sound c0 at rest density: sqrt(stiffness) for the linear law.
    pub fn speed_of_sound(&self) -> f64 {
        match *self {
            EquationOfState::Linear { stiffness } => stiffness.sqrt(),
            EquationOfState::Tait { speed_of_sound, .. } => speed_of_sound,
        }
    }
}

fn default_gamma() -> f64 {
    7.0
}

/// Viscous forces.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum Viscosity {
    #[default]
    None,
    /// The Laplacian of Mueller's viscosity kernel with dynamic viscosity mu (the thesis).
    Laplacian { dynamic_viscosity: f64 },
    /// Monaghan's (1992) artificial viscosity with coefficient alpha.
    Artificial { alpha: f64 },
    /// Morris, Fox & Zhu's (1997) physical viscosity with dynamic viscosity
    /// mu: a finite-difference Laplacian built from the kernel gradient, so it
    /// fits every kernel (the Mueller Laplacian assumes Mueller's kernels).
    Morris { dynamic_viscosity: f64 },
}

impl Viscosity {
    /// The dynamic viscosity mu of a physical (Laplacian or Morris) viscosity.
    pub fn dynamic_viscosity(self) -> Option<f64> {
        match self {
            Viscosity::Laplacian { dynamic_viscosity } | Viscosity::Morris { dynamic_viscosity } => {
                Some(dynamic_viscosity)
            }
            Viscosity::None | Viscosity::Artificial { .. } => None,
        }
    }
}

/// Particle shifting: each step moves particles a little down the gradient
/// of the particle concentration, against the clumping and pairing that
/// strained flows build up.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum Shifting {
    #[default]
    None,
    /// Fickian shifting (Xu, Stansby & Laurence 2009; Lind et al. 2012),
    /// delta r_i = -D grad C_i, with D = `coefficient` h |v|max dt (Skillen
    /// et al. 2013; Sun et al. 2017). Only for scenes without walls or free
    /// surfaces (every axis periodic, the domain full of fluid).
    Fickian { coefficient: f64 },
}

impl Shifting {
    pub fn is_on(self) -> bool {
        self != Shifting::None
    }
}

/// What keeps the fluid in the box.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum Walls {
    /// Particles that would leave the box are reflected (the thesis): the
    /// position is mirrored and the normal velocity reversed and scaled by
    /// `restitution`.
    Reflect { restitution: f64 },
    /// Static boundary particles in `layers` layers behind each wall and in
    /// each obstacle: with summation density Akinci et al.'s (2012) weights
    /// and pressure mirroring; with the continuity equation lattice volumes,
    /// Adami et al.'s (2012) extrapolated wall pressure and Zhang, Hu &
    /// Adams's (2017) Riemann impact term (kernels/forces.cl), both taken
    /// along the wall's normal. The walls' surfaces stop a particle the
    /// pressure did not (kernels/integrate.cl).
    BoundaryParticles {
        layers: u32,
        #[serde(default)]
        slip: Slip,
    },
}

/// What a boundary-particle wall does to the fluid sliding along it.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub enum Slip {
    /// Sliding costs nothing: the wall pushes only along its normal.
    #[default]
    Free,
    /// The fluid's physical viscosity (`Laplacian` or `Morris`) holds it at
    /// the wall, through Morris, Fox & Zhu's (1997) wall term.
    NoSlip,
}

impl Default for Walls {
    fn default() -> Self {
        Walls::Reflect { restitution: 0.5 }
    }
}

/// How the time step is chosen.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum TimeStep {
    Fixed(f64),
    /// dt = min(cfl h / (c0 + |v|max), 0.25 sqrt(h / |a|max), 0.125 h^2 / nu)
    /// (Monaghan 1992; Morris et al. 1997), capped at `max`.
    Adaptive {
        cfl: f64,
        max: f64,
    },
}
