//! Refusing impossible scenes before anything is allocated.

use super::layout;
use super::motion::Motion;
use super::physics::*;
use super::schema::*;

/// What is wrong with a scene, and which field (a path such as
/// `physics.smoothing_length`) says so.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneIssue {
    pub path: Vec<&'static str>,
    pub message: String,
}

pub(super) fn issue(path: &[&'static str], message: impl Into<String>) -> SceneIssue {
    SceneIssue { path: path.to_vec(), message: message.into() }
}

fn positive(path: &[&'static str], value: f64) -> Result<(), SceneIssue> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(issue(path, format!("must be a positive number, found {value}")))
    }
}

fn non_negative(path: &[&'static str], value: f64) -> Result<(), SceneIssue> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(issue(path, format!("must be zero or positive, found {value}")))
    }
}

/// A point for a message, to the millimetre.
fn point(p: Vec3) -> String {
    format!("({:.3}, {:.3}, {:.3})", p[0], p[1], p[2])
}

/// Checks min < max on the scene's axes (x and y in 2D, where z is ignored).
fn check_box(path: &[&'static str], min: Vec3, max: Vec3, dimensions: usize) -> Result<(), SceneIssue> {
    for a in 0..dimensions {
        if !(min[a].is_finite() && max[a].is_finite() && min[a] < max[a]) {
            return Err(issue(path, format!("min must be below max on every axis, found min {min:?} max {max:?}")));
        }
    }
    Ok(())
}

/// The largest grid the neighbour search accepts (cells), so a tiny
/// smoothing length in a big box is refused instead of exhausting memory.
pub const MAX_GRID_CELLS: u64 = 1 << 27;

/// The most particles a scene may have: indices are u32 on the device, and
/// the neighbour map holds `neighbours_to_find` of them per particle.
pub const MAX_PARTICLES: u64 = 1 << 28;

impl Scene {
    /// A motion's own numbers; `field` is the path of the field that holds it.
    fn validate_motion_numbers(field: &[&'static str], motion: &Motion) -> Result<(), SceneIssue> {
        // a number's path: the list or field holding the motion, then the number's name
        let root = field[0];
        let finite = |path: &'static str, v: Vec3| {
            if v.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(issue(&[root, path], format!("must be finite, found {v:?}")))
            }
        };
        let direction = |axis: Vec3| {
            finite("axis", axis)?;
            if axis.iter().all(|&a| a == 0.0) {
                return Err(issue(&[root, "axis"], "must not be the zero vector"));
            }
            Ok(())
        };
        let after_start = |start: f64, stop: f64| {
            if stop.is_finite() && stop > start {
                Ok(())
            } else {
                Err(issue(&[root, "stop"], format!("must be a time after start ({start} s), found {stop}")))
            }
        };
        match *motion {
            Motion::Linear { velocity, start, stop } => {
                finite("velocity", velocity)?;
                non_negative(&[root, "start"], start)?;
                after_start(start, stop)?;
            }
            Motion::Sinusoidal { axis, amplitude, period, phase, start, stop } => {
                direction(axis)?;
                non_negative(&[root, "amplitude"], amplitude)?;
                positive(&[root, "period"], period)?;
                if !phase.is_finite() {
                    return Err(issue(&[root, "phase"], format!("must be finite, found {phase}")));
                }
                non_negative(&[root, "start"], start)?;
                if let Some(stop) = stop {
                    after_start(start, stop)?;
                }
            }
            Motion::Table { ref rows, .. } => {
                // the rows were checked as they were read (scene::motion_table)
                if rows.len() < 2 {
                    return Err(issue(&[root, "file"], "the motion table holds fewer than two rows"));
                }
            }
            Motion::Sequence(ref parts) => {
                if parts.is_empty() {
                    return Err(issue(field, "a sequence needs at least one motion"));
                }
                for part in parts {
                    if let Motion::Rotation { .. } | Motion::Swing { .. } | Motion::Sequence(_) = part {
                        return Err(issue(field, "a sequence adds translations: no rotation or sequence in it"));
                    }
                    Self::validate_motion_numbers(field, part)?;
                }
            }
            Motion::Swing { axis, centre, amplitude, period, phase, start, stop } => {
                direction(axis)?;
                finite("centre", centre)?;
                for (name, value) in [("amplitude", amplitude), ("phase", phase)] {
                    if !value.is_finite() {
                        return Err(issue(&[root, name], format!("must be finite, found {value}")));
                    }
                }
                positive(&[root, "period"], period)?;
                non_negative(&[root, "start"], start)?;
                if let Some(stop) = stop {
                    after_start(start, stop)?;
                }
            }
            Motion::Rotation { axis, centre, angular_velocity, start, stop } => {
                direction(axis)?;
                finite("centre", centre)?;
                if !angular_velocity.is_finite() {
                    return Err(issue(
                        &[root, "angular_velocity"],
                        format!("must be finite, found {angular_velocity}"),
                    ));
                }
                non_negative(&[root, "start"], start)?;
                after_start(start, stop)?;
            }
        }
        Ok(())
    }

    /// A damping zone: finite ends apart on the scene's axes, a positive rate.
    fn validate_damping_zone(zone: &DampingZone, dims: usize) -> Result<(), SceneIssue> {
        for (name, p) in [("from", zone.from), ("to", zone.to)] {
            if !p.iter().all(|x| x.is_finite()) {
                return Err(issue(&["damping", name], format!("must be finite, found {p:?}")));
            }
        }
        if (0..dims).all(|a| zone.from[a] == zone.to[a]) {
            return Err(issue(&["damping", "to"], "must differ from `from`: the zone ramps in from one to the other"));
        }
        positive(&["damping", "rate"], zone.rate)
    }

    /// The whole tank's motion: its numbers, and in 2D none out of the plane.
    fn validate_tank_motion(&self, motion: &Motion, dims: usize) -> Result<(), SceneIssue> {
        Self::validate_motion_numbers(&["tank_motion"], motion)?;
        if motion.hinge().is_some() {
            return Err(issue(
                &["tank_motion"],
                "the tank may only translate: a turning tank's frame adds centrifugal and Coriolis forces, \
                 which are not modelled",
            ));
        }
        let (low, high) = motion.reach();
        if dims == 2 && (low[2] != 0.0 || high[2] != 0.0) {
            return Err(issue(&["tank_motion"], "a two-dimensional tank moves in the x-y plane (no z motion)"));
        }
        Ok(())
    }

    /// A moving obstacle's motion: its numbers, its reach inside the domain
    /// over the whole motion, no fluid in its box at t = 0, and walls of
    /// boundary particles (the box is made of them).
    fn validate_motion(&self, obstacle: &Obstacle, motion: &Motion, dims: usize) -> Result<(), SceneIssue> {
        Self::validate_motion_numbers(&["obstacles", "motion"], motion)?;
        let periodic = self.periodic.axes();
        if let Some((axis, _)) = motion.hinge() {
            if periodic.iter().any(|&p| p) {
                return Err(issue(&["obstacles", "motion"], "an obstacle in a periodic domain may only translate"));
            }
            if dims == 2 && (axis[0] != 0.0 || axis[1] != 0.0) {
                return Err(issue(&["obstacles", "axis"], "a two-dimensional obstacle turns about z: (0, 0, 1)"));
            }
        }
        let (low, high) = motion.reach();
        // along a periodic axis the body comes round again; it must span that axis
        for (a, axis) in ["x", "y", "z"].into_iter().enumerate().take(dims) {
            let spans = obstacle.min[a] <= self.domain.min[a] && obstacle.max[a] >= self.domain.max[a];
            if periodic[a] && (low[a] != 0.0 || high[a] != 0.0) && !spans {
                return Err(issue(
                    &["obstacles", "motion"],
                    format!("an obstacle moving along the periodic {axis} axis must span it (a plate)"),
                ));
            }
        }
        let swept = motion.swept(&obstacle.aabb(), dims);
        let reached = Aabb {
            min: std::array::from_fn(|a| if periodic[a] { obstacle.min[a] } else { swept.min[a] }),
            max: std::array::from_fn(|a| if periodic[a] { obstacle.max[a] } else { swept.max[a] }),
        };
        if !self.domain.contains_box_in(&reached, dims) {
            return Err(issue(
                &["obstacles", "motion"],
                format!(
                    "the moving obstacle sweeps {}..{}, which leaves the domain {}..{}",
                    point(reached.min),
                    point(reached.max),
                    point(self.domain.min),
                    point(self.domain.max)
                ),
            ));
        }
        let overlaps = |b: &FluidBlock| (0..dims).all(|a| b.min[a] < obstacle.max[a] && b.max[a] > obstacle.min[a]);
        if self.fluid.iter().any(overlaps) {
            return Err(issue(
                &["obstacles", "motion"],
                "a moving obstacle must not overlap a fluid block at t = 0 (a still one carves it; a moving one \
                 would sweep the carved hole along)",
            ));
        }
        if let Walls::Reflect { .. } = self.physics.walls {
            return Err(issue(
                &["obstacles", "motion"],
                "a moving obstacle needs walls: BoundaryParticles(...): its boundary particles carry its velocity",
            ));
        }
        Ok(())
    }

    /// Checks everything that can be checked without a device.
    pub fn validate(&self) -> Result<(), SceneIssue> {
        if self.name.trim().is_empty() {
            return Err(issue(&["name"], "must not be empty"));
        }
        if !(self.dimensions == 2 || self.dimensions == 3) {
            return Err(issue(&["dimensions"], format!("must be 2 or 3, found {}", self.dimensions)));
        }
        if self.dimensions == 2 {
            if self.periodic.z {
                return Err(issue(&["periodic", "z"], "a two-dimensional scene has no z axis to wrap"));
            }
            if self.physics.gravity[2] != 0.0 {
                return Err(issue(
                    &["physics", "gravity"],
                    "a two-dimensional scene needs gravity in the x-y plane (z = 0)",
                ));
            }
        }
        let dims = self.dimensions as usize;
        positive(&["spacing"], self.spacing)?;
        check_box(&["domain"], self.domain.min, self.domain.max, dims)?;
        for block in &self.fluid {
            check_box(&["fluid"], block.min, block.max, dims)?;
            if !self.domain.contains_box_in(&Aabb { min: block.min, max: block.max }, dims) {
                return Err(issue(
                    &["fluid"],
                    format!(
                        "fluid block {:?}..{:?} lies (partly) outside the domain {:?}..{:?}",
                        block.min, block.max, self.domain.min, self.domain.max
                    ),
                ));
            }
            if let InitialVelocity::TaylorGreen { speed, length } = block.velocity {
                non_negative(&["fluid", "speed"], speed)?;
                positive(&["fluid", "length"], length)?;
            }
        }
        for obstacle in &self.obstacles {
            check_box(&["obstacles"], obstacle.min, obstacle.max, dims)?;
            if !self.domain.contains_box_in(&obstacle.aabb(), dims) {
                return Err(issue(&["obstacles"], "obstacle lies (partly) outside the domain"));
            }
            if let Some(motion) = &obstacle.motion {
                self.validate_motion(obstacle, motion, dims)?;
            }
        }
        if let Some(motion) = &self.tank_motion {
            self.validate_tank_motion(motion, dims)?;
        }
        for zone in &self.damping {
            Self::validate_damping_zone(zone, dims)?;
        }
        self.physics.validate(self.spacing, dims)?;
        self.validate_probes()?;
        self.validate_limits()?;
        let support = self.support_radius();
        for (a, axis) in ["x", "y", "z"].into_iter().enumerate().take(dims) {
            let length = self.domain.size()[a];
            if self.periodic.axes()[a] && length < 2.0 * support {
                return Err(issue(
                    &["periodic", axis],
                    format!(
                        "a periodic axis must be at least twice the support radius long ({:.4} m), found {length:.4} m",
                        2.0 * support
                    ),
                ));
            }
        }
        let bound = layout::fluid_upper_bound(self);
        if bound > MAX_PARTICLES as f64 {
            return Err(issue(
                &["spacing"],
                format!(
                    "the fluid blocks would hold about {bound:.3e} particles at this spacing (at most {MAX_PARTICLES})"
                ),
            ));
        }
        let grid = super::Grid::new(self);
        let cells = grid.cell_count() as u64;
        if cells > MAX_GRID_CELLS {
            return Err(issue(
                &["physics", "smoothing_length"],
                format!(
                    "the neighbour grid would have {cells} cells (at most {MAX_GRID_CELLS}): smoothing length too small for the domain{}",
                    if grid.reach == 2 {
                        " (its cells are half the support radius wide: cell_width: SupportRadius makes them twice as wide)"
                    } else {
                        ""
                    }
                ),
            ));
        }
        let keys = grid.key_count() as u64;
        if keys > MAX_GRID_CELLS {
            return Err(issue(
                &["physics", "cell_order"],
                format!(
                    "the Morton numbering of the grid's {cells} cells spans {keys} keys (at most {MAX_GRID_CELLS}): \
                     use cell_order: Index"
                ),
            ));
        }
        // counting is only needed when obstacles may take the whole lattice
        if bound == 0.0 || (!self.obstacles.is_empty() && layout::count_fluid(self) == 0) {
            return Err(issue(&["fluid"], "the fluid blocks hold no particle at this spacing"));
        }
        self.validate_shifting()
    }

    /// Shifting has no treatment of free surfaces or walls, where the
    /// concentration gradient would push particles out of the fluid: it
    /// needs every axis periodic and the domain's lattice full of fluid.
    fn validate_shifting(&self) -> Result<(), SceneIssue> {
        let Shifting::Fickian { coefficient } = self.physics.shifting else {
            return Ok(());
        };
        positive(&["physics", "coefficient"], coefficient)?;
        let dims = self.dimensions as usize;
        if !self.periodic.axes()[..dims].iter().all(|&p| p) {
            return Err(issue(
                &["physics", "shifting"],
                "shifting pushes particles out of the fluid at walls and free surfaces: it needs every axis periodic",
            ));
        }
        let lattice: f64 = (0..dims).map(|a| (self.domain.size()[a] / self.spacing + 1e-9).floor()).product();
        let fluid = layout::count_fluid(self);
        if (fluid as f64) < lattice {
            return Err(issue(
                &["physics", "shifting"],
                format!(
                    "shifting needs the domain full of fluid (no free surface): {fluid} of its {lattice} lattice points hold fluid"
                ),
            ));
        }
        Ok(())
    }

    /// Probe names are unique CSV column names; points lie in the domain.
    /// Errors point at the probe list and name the probe.
    fn validate_probes(&self) -> Result<(), SceneIssue> {
        positive(&["probes", "every"], self.probes.every)?;
        if let Some(filter) = self.probes.filter {
            positive(&["probes", "filter"], filter)?;
        }
        let dims = self.dimensions as usize;
        let inside = |p: Vec3, axes: &[usize]| {
            axes.iter().filter(|&&a| a < dims).all(|&a| p[a] >= self.domain.min[a] && p[a] <= self.domain.max[a])
        };
        let mut names = std::collections::HashSet::new();
        for probe in &self.probes.at {
            let name = probe.name();
            if name.is_empty() || name == "time" || name.contains([',', '"', '\n', '\r']) {
                return Err(issue(
                    &["probes", "at"],
                    format!(
                        "probe name {name:?} must be non-empty, not \"time\", without commas, quotes or line breaks"
                    ),
                ));
            }
            if !names.insert(name) {
                return Err(issue(&["probes", "at"], format!("two probes are named {name:?}")));
            }
            let outside = match probe {
                Probe::Pressure { point, .. } => !inside(*point, &[0, 1, 2]),
                Probe::WaterHeight { x, z, .. } => !inside([*x, 0.0, *z], &[0, 2]),
                Probe::SurgeFront { .. } | Probe::KineticEnergy { .. } => false,
            };
            if outside {
                return Err(issue(&["probes", "at"], format!("probe {name:?} lies outside the domain")));
            }
        }
        Ok(())
    }

    /// Smoothing length h in metres.
    pub fn smoothing_length(&self) -> f64 {
        self.physics.smoothing_length.metres(self.spacing)
    }

    /// Radius beyond which the kernel vanishes.
    pub fn support_radius(&self) -> f64 {
        self.physics.kernel.support_factor() * self.smoothing_length()
    }

    /// A scale for colouring speeds: the free-fall speed over the domain
    /// height, sqrt(2 |g| H), but at least 1 m/s (so scenes without gravity
    /// get a usable scale).
    pub fn reference_speed(&self) -> f64 {
        (2.0 * self.gravity_magnitude() * self.domain.size()[1]).sqrt().max(1.0)
    }

    /// A scale for colouring pressures: the hydrostatic pressure at the
    /// bottom of a full domain, rest density * |g| * H, but at least 1 Pa.
    pub fn reference_pressure(&self) -> f64 {
        (self.physics.rest_density * self.gravity_magnitude() * self.domain.size()[1]).max(1.0)
    }

    /// |g| in m/s^2.
    pub fn gravity_magnitude(&self) -> f64 {
        self.physics.gravity.iter().map(|g| g * g).sum::<f64>().sqrt()
    }

    /// The deepest water the scene starts with: how far its highest fluid
    /// lies above the domain's lowest point, along gravity (0 without
    /// gravity or fluid). rho0 |g| H is the largest hydrostatic pressure
    /// the scene can hold.
    pub fn fluid_head(&self) -> f64 {
        let g = self.gravity_magnitude();
        if g == 0.0 {
            return 0.0;
        }
        let up = self.physics.gravity.map(|c| -c / g);
        // the height of a box's highest (`top`) or lowest corner
        let height = |min: Vec3, max: Vec3, top: bool| -> f64 {
            (0..3).map(|a| up[a] * if (up[a] > 0.0) == top { max[a] } else { min[a] }).sum()
        };
        let bottom = height(self.domain.min, self.domain.max, false);
        let top = self.fluid.iter().map(|b| height(b.min, b.max, true)).fold(f64::NEG_INFINITY, f64::max);
        (top - bottom).max(0.0)
    }
}

/// Neighbours within `support` spacings of a lattice point (itself excluded),
/// on the square (2D) or cubic (3D) lattice: 80 at 2.6 spacings in 3D, 24 at
/// 3 spacings in 2D.
pub fn lattice_neighbours(dimensions: usize, support: f64) -> usize {
    let n = support.ceil() as i64;
    let range = || -n..=n;
    let mut count = 0;
    for i in range() {
        for j in range() {
            for k in if dimensions == 3 { range() } else { 0..=0 } {
                let r2 = (i * i + j * j + k * k) as f64;
                if r2 > 0.0 && r2 < support * support {
                    count += 1;
                }
            }
        }
    }
    count
}

impl Physics {
    /// The octant map's list length, between 1 and 1024 and with room for
    /// the neighbours of the initial lattice; the cell list stores none.
    fn validate_neighbour_list(&self, spacing: f64, dimensions: usize, h: f64) -> Result<(), SceneIssue> {
        if self.neighbour_search == NeighbourSearch::OctantMap && self.cell_width == CellWidth::HalfSupportRadius {
            return Err(issue(
                &["physics", "cell_width"],
                "the octant search's cells are twice the support radius wide: cell_width is for the cell list \
                 (neighbour_search: CellList)",
            ));
        }
        let Some(length) = self.neighbour_list_length() else {
            if self.neighbours_to_find.is_some() {
                return Err(issue(
                    &["physics", "neighbours_to_find"],
                    "the cell-list search (neighbour_search: CellList, the default) stores no neighbour lists: \
                     remove neighbours_to_find, or choose neighbour_search: OctantMap",
                ));
            }
            return Ok(());
        };
        if !(1..=1024).contains(&length) {
            return Err(issue(&["physics", "neighbours_to_find"], "must be between 1 and 1024"));
        }
        // a support too wide for any list is refused before counting (the count's loop is then bounded)
        let support = self.kernel.support_factor() * h / spacing;
        let estimate = super::limits::lattice_neighbour_estimate(dimensions, support);
        if estimate.is_nan() || estimate > 2048.0 {
            return Err(issue(
                &["physics", "neighbours_to_find"],
                format!(
                    "no list is long enough: a particle has about {estimate:.3e} neighbours on the initial lattice at \
                     this smoothing length (a list holds at most 1024)"
                ),
            ));
        }
        // compression and disorder add neighbours: ask for 20% over the lattice
        let lattice = lattice_neighbours(dimensions, support);
        let needed = (lattice as f64 * 1.2).ceil() as usize;
        if (length as usize) < needed {
            return Err(issue(
                &["physics", "neighbours_to_find"],
                format!(
                    "{length} leaves too little room: a particle has {lattice} neighbours on the initial lattice at this \
                     smoothing length, and a truncated list biases density and forces (use at least {needed})"
                ),
            ));
        }
        Ok(())
    }

    /// The equation of state of a weakly compressible scene, or DFSPH's
    /// settings and the parts of the model its solver is built on.
    fn validate_pressure(&self, spacing: f64) -> Result<(), SceneIssue> {
        match (self.pressure, self.equation_of_state) {
            (PressureSolver::EquationOfState, None) => {
                return Err(issue(
                    &["physics"],
                    "equation_of_state is missing: a weakly compressible scene (the default pressure model) needs \
                     one, e.g. equation_of_state: Tait(speed_of_sound: 40.0), or choose pressure: Dfsph(...)",
                ));
            }
            (PressureSolver::EquationOfState, Some(EquationOfState::Linear { stiffness })) => {
                positive(&["physics", "stiffness"], stiffness)?
            }
            (
                PressureSolver::EquationOfState,
                Some(EquationOfState::Tait { speed_of_sound, gamma, background_pressure, .. }),
            ) => {
                positive(&["physics", "speed_of_sound"], speed_of_sound)?;
                if !(gamma.is_finite() && gamma >= 1.0) {
                    return Err(issue(&["physics", "gamma"], format!("must be at least 1, found {gamma}")));
                }
                non_negative(&["physics", "background_pressure"], background_pressure)?;
            }
            (PressureSolver::Dfsph { .. }, Some(_)) => {
                return Err(issue(
                    &["physics", "equation_of_state"],
                    "DFSPH finds the pressure with its solver, not from the density: remove the equation of state",
                ));
            }
            (PressureSolver::Dfsph { density_tolerance, divergence_tolerance, max_iterations }, None) => {
                positive(&["physics", "density_tolerance"], density_tolerance)?;
                positive(&["physics", "divergence_tolerance"], divergence_tolerance)?;
                if !(1..=10_000).contains(&max_iterations) {
                    return Err(issue(
                        &["physics", "max_iterations"],
                        format!("must be between 1 and 10000, found {max_iterations}"),
                    ));
                }
                let refuse = |path: &'static str, why: &str| Err(issue(&["physics", path], why.to_string()));
                match self.walls {
                    Walls::Reflect { .. } => {
                        return refuse(
                            "walls",
                            "DFSPH needs walls of boundary particles (walls: BoundaryParticles(layers: 3)): its \
                             solver holds the fluid off a wall by the wall's share of the density (Akinci et al. \
                             2012), which a reflecting wall does not have",
                        );
                    }
                    Walls::BoundaryParticles { layers, .. } => {
                        let support = self.kernel.support_factor() * self.smoothing_length.metres(spacing);
                        let needed = (support / spacing - 1e-9).ceil();
                        if (layers as f64) < needed {
                            return Err(issue(
                                &["physics", "layers"],
                                format!(
                                    "DFSPH needs walls as deep as the support radius ({needed} layers at this \
                                     smoothing length, found {layers}): the fluid by a thinner wall misses part \
                                     of its density and is drawn into it"
                                ),
                            ));
                        }
                    }
                }
                if self.density != DensityMethod::Summation {
                    return refuse("density", "DFSPH sums the density each step: use density: Summation");
                }
                if self.kernel == KernelChoice::Mueller {
                    return refuse(
                        "kernel",
                        "DFSPH predicts the density with the gradient of the kernel it sums with, and Mueller's \
                         pair (poly6 and the spiky gradient) is not one kernel: use Wendland or CubicSpline",
                    );
                }
                if let Viscosity::Artificial { .. } = self.viscosity {
                    return refuse(
                        "viscosity",
                        "Monaghan's artificial viscosity scales with a speed of sound, which DFSPH's \
                         incompressible fluid has not: use Morris(dynamic_viscosity: ...) or None",
                    );
                }
            }
        }
        Ok(())
    }

    fn validate(&self, spacing: f64, dimensions: usize) -> Result<(), SceneIssue> {
        for (a, g) in self.gravity.iter().enumerate() {
            if !g.is_finite() {
                return Err(issue(&["physics", "gravity"], format!("component {a} is not a finite number")));
            }
        }
        positive(&["physics", "rest_density"], self.rest_density)?;
        positive(&["physics", "max_compression"], self.max_compression)?;
        let h = self.smoothing_length.metres(spacing);
        positive(&["physics", "smoothing_length"], h)?;
        if h < spacing {
            return Err(issue(
                &["physics", "smoothing_length"],
                format!("must not be smaller than the spacing ({spacing} m), found {h} m"),
            ));
        }
        self.validate_neighbour_list(spacing, dimensions, h)?;
        self.validate_pressure(spacing)?;
        if let DensityMethod::Continuity { diffusion } = self.density
            && !(diffusion.is_finite() && (0.0..=1.0).contains(&diffusion))
        {
            return Err(issue(&["physics", "diffusion"], format!("must be in [0, 1], found {diffusion}")));
        }
        if self.interaction == Interaction::Fused && self.density == DensityMethod::Summation {
            return Err(issue(
                &["physics", "interaction"],
                "Fused computes the density rate of the continuity equation with the forces: it needs \
                 density: Continuity(...) (summation needs its density before the forces)",
            ));
        }
        match self.viscosity {
            Viscosity::None => {}
            Viscosity::Laplacian { dynamic_viscosity } | Viscosity::Morris { dynamic_viscosity } => {
                non_negative(&["physics", "dynamic_viscosity"], dynamic_viscosity)?
            }
            Viscosity::Artificial { alpha } => non_negative(&["physics", "alpha"], alpha)?,
        }
        match self.walls {
            Walls::Reflect { restitution } => {
                if !(0.0..=1.0).contains(&restitution) {
                    return Err(issue(&["physics", "restitution"], format!("must be in [0, 1], found {restitution}")));
                }
            }
            Walls::BoundaryParticles { layers, slip } => {
                if !(1..=8).contains(&layers) {
                    return Err(issue(&["physics", "layers"], format!("must be between 1 and 8, found {layers}")));
                }
                if slip == Slip::NoSlip && self.viscosity.dynamic_viscosity().is_none() {
                    return Err(issue(
                        &["physics", "slip"],
                        "NoSlip needs a physical viscosity (Morris or Laplacian) to hold the fluid at the wall",
                    ));
                }
            }
        }
        match self.time_step {
            TimeStep::Fixed(dt) => positive(&["physics", "time_step"], dt)?,
            TimeStep::Adaptive { cfl, max } => {
                positive(&["physics", "cfl"], cfl)?;
                if cfl > 1.0 {
                    return Err(issue(&["physics", "cfl"], format!("must not exceed 1, found {cfl}")));
                }
                positive(&["physics", "max"], max)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::lattice_neighbours;
    use crate::scene::*;
    use std::path::Path;

    #[test]
    fn the_fluid_head_is_the_deepest_water_along_gravity() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/hydrostatic_tank.ron");
        let mut scene = load_scene(&path).unwrap();
        scene.domain = Aabb { min: [0.0, -0.1, 0.0], max: [1.0, 0.7, 0.0] };
        let block = |min, max| FluidBlock { min, max, velocity: InitialVelocity::Rest };
        scene.fluid = vec![block([0.0, -0.1, 0.0], [0.4, 0.2, 0.0]), block([0.5, 0.3, 0.0], [0.6, 0.4, 0.0])];
        let mut head = |gravity| {
            scene.physics.gravity = gravity;
            scene.fluid_head()
        };
        // the floor at -0.1, the highest fluid at 0.4; sideways from x = 0 to the wall at 1
        assert!((head([0.0, -9.81, 0.0]) - 0.5).abs() < 1e-12);
        assert!((head([4.0, 0.0, 0.0]) - 1.0).abs() < 1e-12);
        assert_eq!(head([0.0, 0.0, 0.0]), 0.0);
    }

    #[test]
    fn lattice_neighbour_counts() {
        assert_eq!(lattice_neighbours(3, 2.6), 80);
        assert_eq!(lattice_neighbours(3, 3.0), 92);
        assert_eq!(lattice_neighbours(2, 3.0), 24);
        assert_eq!(lattice_neighbours(2, 1.5), 8);
    }
}
