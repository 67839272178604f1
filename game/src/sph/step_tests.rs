//! Whole-step properties of the simulation on PoCL: rest, free fall,
//! momentum in a periodic box, containment and mass, and the instability
//! watch with its retries.

use ocl::prm::Float4;

use super::pipeline_tests::opencl;
use super::{
    BufferPlan, Cause, Counts, FluidView, Instability, MAX_HALVINGS, Placement, Quantity, Simulation, SimulationError,
    SnapshotParts, ViewField, surge_front,
};
use crate::probe::shepard_pressure;
use crate::scene::*;

fn base_scene() -> Scene {
    parse_scene(
        std::path::Path::new("inline"),
        r#"Scene(
            name: "step test",
            domain: (min: (0.0, 0.0, 0.0), max: (0.4, 0.4, 0.4)),
            spacing: 0.02,
            fluid: [(min: (0.1, 0.1, 0.1), max: (0.3, 0.3, 0.3))],
            physics: (
                gravity: (0.0, 0.0, 0.0),
                smoothing_length: Spacings(1.3),
                kernel: Wendland,
                equation_of_state: Tait(speed_of_sound: 20.0),
                viscosity: Artificial(alpha: 0.1),
                walls: Reflect(restitution: 0.5),
                time_step: Fixed(0.0002),
            ),
        )"#,
    )
    .unwrap()
}

#[test]
fn a_lone_particle_at_rest_stays_at_rest_without_gravity() {
    let mut scene = base_scene();
    scene.fluid = vec![FluidBlock { min: [0.19; 3], max: [0.21; 3], velocity: InitialVelocity::Rest }];
    let mut sim = Simulation::new(opencl(), &scene).unwrap();
    assert_eq!(sim.fluid_count(), 1);
    for _ in 0..50 {
        sim.step().unwrap();
    }
    let frame = sim.frame().unwrap();
    assert_eq!(frame.position[0], [0.2f32 as f64; 3]);
    assert_eq!(frame.velocity[0], [0.0; 3]);
}

#[test]
fn a_free_particle_falls_as_g_t_squared_over_two() {
    let mut scene = base_scene();
    scene.physics.gravity = [0.0, -9.81, 0.0];
    scene.domain.max[1] = 2.0;
    scene.fluid =
        vec![FluidBlock { min: [0.19, 1.89, 0.19], max: [0.21, 1.91, 0.21], velocity: InitialVelocity::Rest }];
    let dt = 1e-3;
    scene.physics.time_step = TimeStep::Fixed(dt);
    let mut sim = Simulation::new(opencl(), &scene).unwrap();
    let steps = 300;
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let t = steps as f64 * dt;
    let y = sim.frame().unwrap().position[0][1];
    // semi-implicit Euler: y0 - g dt^2 n(n+1)/2, within f32 rounding (1e-5 m); within dt g t of g t^2/2
    let exact = 1.9 - 9.81 * dt * dt * (steps * (steps + 1)) as f64 / 2.0;
    assert!((y - exact).abs() < 1e-4, "y {y}, semi-implicit Euler {exact}");
    assert!((y - (1.9 - 0.5 * 9.81 * t * t)).abs() <= 9.81 * dt * t, "y {y} vs g t^2/2");
}

/// The centre of mass of a frame's particles (equal masses).
fn centre(frame: &super::Frame) -> [f64; 3] {
    let n = frame.position.len() as f64;
    std::array::from_fn(|a| frame.position.iter().map(|p| p[a]).sum::<f64>() / n)
}

#[test]
fn a_moving_tank_leaves_its_fluid_behind_by_its_own_displacement() {
    // a block far from the walls (continuity density: at rest it stays so,
    // a uniform motion changes no density), in a tank set moving and
    // stopped (Linear: two impulses) or shaken (Sinusoidal): in the tank's
    // frame it is the block of a tank at rest moved by -V at every step, so
    // its velocities differ by exactly -V(t) and its centre by the sum of -V dt
    let dt = 0.0002;
    let motions = [
        Motion::Linear { velocity: [0.3, -0.1, 0.2], start: 0.0, stop: 0.001 },
        Motion::Sinusoidal {
            axis: [1.0, 1.0, 0.0],
            amplitude: 0.01,
            period: 0.02,
            phase: 0.3,
            start: 0.002,
            stop: None,
        },
    ];
    for motion in motions {
        let mut scene = base_scene();
        scene.physics.density = DensityMethod::Continuity { diffusion: 0.0 };
        let mut still = Simulation::new(opencl(), &scene).unwrap();
        scene.tank_motion = Some(motion.clone());
        let mut moving = Simulation::new(opencl(), &scene).unwrap();
        let mut shift = [0.0f64; 3];
        for k in 1..=30 {
            still.step().unwrap();
            moving.step().unwrap();
            let v = motion.velocity(k as f64 * dt);
            shift = std::array::from_fn(|a| shift[a] - v[a] * dt);
            let (a, b) = (still.frame().unwrap(), moving.frame().unwrap());
            if k % 10 != 0 {
                continue;
            }
            for (va, vb) in a.velocity.iter().zip(&b.velocity) {
                for axis in 0..3 {
                    let d = vb[axis] - va[axis] + v[axis];
                    assert!(d.abs() < 2e-5, "{motion:?} step {k}: velocity off by {d} on axis {axis}");
                }
            }
            let (ca, cb) = (centre(&a), centre(&b));
            for axis in 0..3 {
                let d = cb[axis] - ca[axis] - shift[axis];
                assert!(d.abs() < 1e-6, "{motion:?} step {k}: centre off by {d} m on axis {axis}");
            }
        }
    }
}

#[test]
fn a_damping_zone_relaxes_velocities_along_its_quadratic_ramp() {
    // a block sliding along y, periodic there (a shear layer: continuity
    // density, no viscosity, no gravity, so nothing else changes its
    // velocity), across a zone that ramps in along x: each particle keeps
    // its s, so after n steps its speed is u (1 - rate s^2 dt)^n (0.72 u at
    // full strength)
    let mut scene = base_scene();
    scene.physics.density = DensityMethod::Continuity { diffusion: 0.0 };
    scene.physics.viscosity = Viscosity::None;
    scene.periodic.y = true;
    let u = 0.2;
    scene.fluid[0].min[1] = 0.0;
    scene.fluid[0].max[1] = 0.4;
    scene.fluid[0].velocity = InitialVelocity::Uniform([0.0, u, 0.0]);
    let (from, to, rate) = (0.15, 0.25, 40.0);
    scene.damping = vec![DampingZone { from: [from, 0.0, 0.0], to: [to, 0.0, 0.0], rate }];
    let mut sim = Simulation::new(opencl(), &scene).unwrap();
    let start = sim.frame().unwrap();
    let steps = 40;
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let dt = 0.0002;
    let frame = sim.frame().unwrap();
    let mut damped = 0;
    for (p, v) in start.position.iter().zip(&frame.velocity) {
        let s = ((p[0] - from) / (to - from)).clamp(0.0, 1.0);
        let expected = u * (1.0 - rate * s * s * dt).powi(steps);
        assert!((v[1] - expected).abs() < 1e-5, "at x = {}: {} against {expected}", p[0], v[1]);
        assert!(v[0].abs() < 1e-5 && v[2].abs() < 1e-5, "{v:?}");
        damped += (expected < 0.9 * u) as usize;
    }
    assert!(damped > 50, "only {damped} particles well inside the zone");
}

#[test]
fn momentum_is_conserved_in_a_periodic_box() {
    let mut scene = base_scene();
    scene.periodic = Periodic { x: true, y: true, z: true };
    scene.fluid = vec![FluidBlock {
        min: [0.0; 3],
        max: [0.4; 3],
        velocity: InitialVelocity::TaylorGreen { speed: 0.5, length: 0.4 },
    }];
    let mut sim = Simulation::new(opencl(), &scene).unwrap();
    let momentum = |sim: &Simulation| {
        let f = sim.frame().unwrap();
        (0..3).map(|a| f.velocity.iter().map(|v| v[a]).sum::<f64>()).collect::<Vec<_>>()
    };
    let speed_sum: f64 = sim.frame().unwrap().velocity.iter().map(|v| v[0].abs() + v[1].abs()).sum();
    let before = momentum(&sim);
    for _ in 0..40 {
        sim.step().unwrap();
    }
    let after = momentum(&sim);
    for a in 0..3 {
        // the symmetric pressure and viscosity terms cancel pairwise; f32 sums leave ~1e-6 of the total speed
        assert!((after[a] - before[a]).abs() < 1e-4 * speed_sum, "axis {a}: {} -> {}", before[a], after[a]);
    }
}

#[test]
fn no_particle_leaves_the_box_and_mass_is_constant() {
    for walls in [Walls::Reflect { restitution: 0.5 }, Walls::BoundaryParticles { layers: 2, slip: Slip::Free }] {
        let mut scene = base_scene();
        scene.physics.gravity = [0.0, -9.81, 0.0];
        scene.physics.walls = walls;
        scene.fluid[0].velocity = InitialVelocity::Uniform([2.0, -1.0, 1.5]);
        let mut sim = Simulation::new(opencl(), &scene).unwrap();
        let mass_before: f64 =
            sim.pipeline().read_state().unwrap().position.iter().map(|&p| super::mass_of(p) as f64).sum();
        for _ in 0..150 {
            sim.step().unwrap();
        }
        let frame = sim.frame().unwrap();
        let inside = |p: &[f64; 3]| (0..3).all(|a| p[a] >= sim.model().wall_min[a] && p[a] <= sim.model().wall_max[a]);
        assert!(frame.position.iter().all(inside), "{walls:?}: a particle left the box");
        let mass_after: f64 =
            sim.pipeline().read_state().unwrap().position.iter().map(|&p| super::mass_of(p) as f64).sum();
        assert_eq!(mass_before, mass_after, "{walls:?}");
        assert_eq!(frame.position.len(), sim.fluid_count());
    }
}

/// A lattice filling a fully periodic box (no free surface) at `spacing`.
fn periodic_lattice(dimensions: u32, kernel: KernelChoice, smoothing: f64) -> Scene {
    let mut scene = base_scene();
    scene.dimensions = dimensions;
    scene.periodic = Periodic { x: true, y: true, z: dimensions == 3 };
    scene.fluid = vec![FluidBlock { min: [0.0; 3], max: [0.4; 3], velocity: InitialVelocity::Rest }];
    scene.physics.kernel = kernel;
    scene.physics.smoothing_length = SmoothingLength::Spacings(smoothing);
    scene
}

#[test]
fn a_lattice_at_rest_density_sums_to_rest_density_in_2d_and_3d() {
    // Mueller's support is h itself, so it needs a longer h for as many
    // neighbours; Wendland C2 over-counts its own weight at short h (a lattice
    // at h = 1.3 dp sums to +1.05% in 2D, +0.95% in 3D), hence 1.5 dp in 2D.
    for (kernel, smoothing, dimensions) in [
        (KernelChoice::Mueller, 2.6, 2),
        (KernelChoice::Mueller, 2.6, 3),
        (KernelChoice::Wendland, 1.5, 2),
        (KernelChoice::Wendland, 1.3, 3),
        (KernelChoice::CubicSpline, 1.3, 2),
        (KernelChoice::CubicSpline, 1.3, 3),
    ] {
        let scene = periodic_lattice(dimensions, kernel, smoothing);
        let mut sim = Simulation::new(opencl(), &scene).unwrap();
        sim.step().unwrap();
        let frame = sim.frame().unwrap();
        let worst = frame.density.iter().map(|rho| (rho / 1000.0 - 1.0).abs()).fold(0.0, f64::max);
        assert!(worst < 0.01, "{kernel:?} {dimensions}D h = {smoothing} dp: density off rest by {:.2}%", 100.0 * worst);
    }
}

#[test]
fn a_taylor_green_vortex_with_continuity_density_starts_on_its_own_pressure_field() {
    let mut scene = periodic_lattice(2, KernelChoice::Wendland, 1.5);
    scene.fluid[0].velocity = InitialVelocity::TaylorGreen { speed: 1.0, length: 0.4 };
    scene.physics.density = DensityMethod::Continuity { diffusion: 0.1 };
    let background = 300.0;
    scene.physics.equation_of_state = Some(EquationOfState::Tait {
        speed_of_sound: 10.0,
        gamma: 7.0,
        clamp_negative: false,
        background_pressure: background,
    });
    let sim = Simulation::new(opencl(), &scene).unwrap();
    let frame = sim.frame().unwrap();
    for (x, p) in frame.position.iter().zip(&frame.pressure) {
        // p = p_b - rho0 U^2 / 4 (cos 4 pi x / L + cos 4 pi y / L), +-500 Pa here
        let want = background + initial_pressure(scene.fluid[0].velocity, 1000.0, *x);
        // Tait inverted and applied again in f32: 1e-6 of B = 14 kPa per unit density ratio
        assert!((p - want).abs() < 0.5, "at {x:?}: {p} Pa, want {want} Pa");
    }
    let spread = frame.pressure.iter().fold(0.0f64, |m, p| m.max((p - background).abs()));
    assert!(spread > 450.0, "the vortex's pressure field is missing: {spread}");
}

#[test]
fn the_2d_dam_break_and_the_slab_agree_on_the_surge_front() {
    let load = |name: &str| {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes").join(name);
        let mut scene = load_scene(&path).unwrap();
        // coarse: a / dp = 10 (a = 0.5 m), and a shorter tank
        scene.spacing = 0.05;
        scene.domain.max[0] = 2.0;
        if scene.dimensions == 3 {
            scene.domain.max[2] = 0.3;
            scene.fluid[0].max[2] = 0.3;
        }
        scene
    };
    let a = 0.5;
    let t_end = 1.5 * (a / (2.0 * 9.81f64)).sqrt(); // T = t sqrt(2g/a) = 1.5
    let mut fronts = Vec::new();
    for name in ["dam_break_2d.ron", "dam_break_slab.ron"] {
        let scene = load(name);
        let mut sim = Simulation::new(opencl(), &scene).unwrap();
        while sim.time() < t_end {
            sim.step().unwrap();
        }
        fronts.push(surge_front(&sim.frame().unwrap(), scene.spacing, scene.dimensions as usize) / a);
        eprintln!("{name}: Z = {}", fronts.last().unwrap());
    }
    // Z = front / a at T = 1.5 (Martin & Moyce: about 1.8). The models differ
    // by the kernel's dimension only; at this coarse a / dp = 10 the slab ran
    // 3.7% ahead (Z 2.56 vs 2.66; at a / dp = 25 they agree within 2.7% up to
    // T = 6, BENCHMARKS.md), so the stated tolerance is 10% of Z.
    assert!(fronts[0] > 1.3 && fronts[0] < 2.8, "2D front Z = {}", fronts[0]);
    assert!((fronts[0] - fronts[1]).abs() < 0.10 * fronts[0], "2D Z = {} vs slab Z = {}", fronts[0], fronts[1]);
}

#[test]
fn the_fluid_view_holds_the_frames_particles_in_device_order() {
    let mut scene = base_scene();
    scene.physics.walls = Walls::BoundaryParticles { layers: 2, slip: Slip::Free };
    scene.fluid[0].velocity = InitialVelocity::Uniform([1.0, -0.5, 0.25]);
    let mut sim = Simulation::new(opencl(), &scene).unwrap();
    for _ in 0..5 {
        sim.step().unwrap();
    }
    let (frame, view) = (sim.frame().unwrap(), sim.fluid_view().unwrap());
    assert_eq!(view.len(), sim.fluid_count(), "boundary particles are left out");
    let key = |p: [f32; 3]| p.map(f32::to_bits);
    let mut from_frame: Vec<_> = FluidView::from(&frame).positions.into_iter().map(key).collect();
    let mut from_view: Vec<_> = view.positions.iter().copied().map(key).collect();
    from_frame.sort();
    from_view.sort();
    assert_eq!(from_frame, from_view);
    let total = |v: &[f32]| v.iter().map(|&x| x as f64).sum::<f64>();
    let frame_view = FluidView::from(&frame);
    assert!((total(&view.speeds) - total(&frame_view.speeds)).abs() < 1e-3 * total(&view.speeds));
    assert!((total(&view.densities) - total(&frame_view.densities)).abs() < 1e-6 * total(&view.densities));
    // the packed view the renderer copies: the same particles in the same
    // order, each with the field it asks for (the speed in f32 on the device)
    let mut points = Vec::new();
    for (field, values) in [
        (ViewField::Speed, &view.speeds),
        (ViewField::Density, &view.densities),
        (ViewField::Pressure, &view.pressures),
    ] {
        sim.packed_view(field, &mut points).unwrap();
        assert_eq!(points.len(), view.len());
        for (k, point) in points.iter().enumerate() {
            assert_eq!([point[0], point[1], point[2]], view.positions[k], "{field:?} {k}");
            assert!((point[3] - values[k]).abs() <= 1e-6 * values[k].abs().max(1.0), "{field:?} {k}");
        }
    }
}

#[test]
fn the_buffers_allocated_are_the_bytes_planned() {
    // what a scene is refused by before allocation is what it then allocates
    let planned_is_allocated = |scene: &Scene, label: &str| {
        let sim = Simulation::new(opencl(), scene).unwrap();
        let (records, rows) = super::Model::motion_records(scene);
        let counts = Counts {
            fluid: sim.fluid_count(),
            boundary: sim.particle_count() - sim.fluid_count(),
            obstacles: scene.obstacles.len(),
            motion_records: records.len(),
            motion_rows: rows.len(),
            damping_zones: scene.damping.len(),
        };
        // the retry snapshot: on the device, where it fits (PoCL's memory holds these)
        let snapshot = sim.model().keeps_snapshot().then(|| SnapshotParts::of(sim.model()).bytes(counts.fluid));
        assert_eq!(sim.snapshot(), snapshot.map(|bytes| (Placement::Device, bytes)), "{label}: the snapshot");
        let planned = BufferPlan::new(sim.model(), counts).device_bytes() + snapshot.unwrap_or(0);
        let allocated = sim.device_bytes() - sim.pipeline().sort_bytes();
        assert_eq!(planned, allocated, "{label}");
        sim
    };
    for (search, interaction, time_step) in [
        (NeighbourSearch::CellList, Interaction::Separate, TimeStep::Fixed(0.0002)),
        (NeighbourSearch::CellList, Interaction::Fused, TimeStep::Adaptive { cfl: 0.2, max: 0.001 }),
        (NeighbourSearch::OctantMap, Interaction::Separate, TimeStep::Adaptive { cfl: 0.2, max: 0.001 }),
        // the obstacle moves (its rest state, bodies, keys, velocities, motions)
        (NeighbourSearch::CellList, Interaction::Separate, TimeStep::Fixed(0.0001)),
    ] {
        let mut scene = base_scene();
        scene.physics.walls = Walls::BoundaryParticles { layers: 2, slip: Slip::Free };
        scene.physics.density = DensityMethod::Continuity { diffusion: 0.1 };
        scene.physics.neighbour_search = search;
        scene.physics.interaction = interaction;
        scene.physics.time_step = time_step;
        scene.physics.neighbours_to_find = (search == NeighbourSearch::OctantMap).then_some(96);
        let motion = (time_step == TimeStep::Fixed(0.0001)).then_some(Motion::Linear {
            velocity: [0.1, 0.0, 0.0],
            start: 0.0,
            stop: 0.5,
        });
        let moves = motion.is_some();
        scene.obstacles = vec![Obstacle { min: [0.05, 0.0, 0.05], max: [0.1, 0.05, 0.1], motion }];
        if moves {
            // and the tank, with a damping zone
            let rows = vec![[0.0; 4], [0.5, 0.01, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]];
            scene.tank_motion = Some(Motion::Table { file: "shake.csv".into(), rows });
            scene.damping = vec![DampingZone { from: [0.3, 0.0, 0.0], to: [0.4, 0.0, 0.0], rate: 5.0 }];
        }
        let sim = planned_is_allocated(&scene, &format!("{search:?} {interaction:?} {time_step:?}"));
        assert_eq!(sim.model().moving_bodies, moves);
    }
    // DFSPH's buffers, and their retry snapshot (the carried stiffness)
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dam_break_2d_dfsph.ron");
    let dfsph = load_scene(&path).unwrap().at_spacing(0.04).unwrap();
    assert!(planned_is_allocated(&dfsph, "DFSPH").model().keeps_snapshot());
}

/// Two 2D blocks of 10 x 10 particles meeting head-on at 5 m/s each, without
/// gravity, in a box with reflecting walls (the dam break's model), with a
/// 20% bound on compression: the collision itself compresses the fluid by
/// about 17%.
fn colliding_blocks(time_step: TimeStep) -> Scene {
    let mut scene = parse_scene(
        std::path::Path::new("inline"),
        r#"Scene(
            name: "colliding blocks",
            dimensions: 2,
            domain: (min: (0.0, 0.0, 0.0), max: (2.0, 1.5, 0.0)),
            spacing: 0.05,
            fluid: [
                (min: (0.2, 0.2, 0.0), max: (0.7, 0.7, 0.0), velocity: Uniform(5.0, 0.0, 0.0)),
                (min: (0.8, 0.2, 0.0), max: (1.3, 0.7, 0.0), velocity: Uniform(-5.0, 0.0, 0.0)),
            ],
            physics: (
                gravity: (0.0, 0.0, 0.0),
                smoothing_length: Spacings(1.5),
                kernel: Wendland,
                equation_of_state: Tait(speed_of_sound: 44.3, gamma: 7.0, clamp_negative: true),
                viscosity: Artificial(alpha: 0.02),
                walls: Reflect(restitution: 0.5),
                time_step: Fixed(0.004),
                max_compression: 0.2,
            ),
        )"#,
    )
    .unwrap();
    scene.physics.time_step = time_step;
    scene
}

/// Steps until the watch trips (at most `limit` steps).
fn run_until_unstable(sim: &mut Simulation, limit: u64) -> Instability {
    loop {
        match sim.step() {
            Ok(()) => assert!(sim.steps() < limit, "no instability in {limit} steps"),
            Err(SimulationError::Unstable(instability)) => return *instability,
            Err(e) => panic!("{e}"),
        }
    }
}

#[test]
fn a_too_long_adaptive_step_is_retried_with_dt_halved_and_the_run_recovers() {
    // cfl 5 (a scene file may ask for at most 1): until the blocks meet nothing
    // accelerates, so dt is the max of 4 ms, and in that step they overlap
    let scene = colliding_blocks(TimeStep::Adaptive { cfl: 5.0, max: 0.004 });
    let mut sim = Simulation::new(opencl(), &scene).unwrap();
    while sim.time() < 0.1 {
        sim.step().unwrap();
    }
    eprintln!("{} steps to t = {:.3} s, {} retries", sim.steps(), sim.time(), sim.retries());
    assert!(sim.retries() > 0, "the collision never tripped the watch");
    assert_eq!(sim.health().escaped, 0);
    assert!(sim.health().max_compression <= 0.2);
    let frame = sim.frame().unwrap();
    assert!(frame.position.iter().flatten().chain(frame.velocity.iter().flatten()).all(|x| x.is_finite()));
}

#[test]
fn the_same_step_fixed_is_reported_unstable_with_the_step_time_and_worst_particle() {
    let mut sim = Simulation::new(opencl(), &colliding_blocks(TimeStep::Fixed(0.004))).unwrap();
    let failure = run_until_unstable(&mut sim, 100);
    assert_eq!(failure.retries, 0, "a fixed step is never retried");
    // the clock sums the f32 steps the device integrated
    let step = 0.004f32 as f64;
    assert!(failure.step >= 1 && (failure.time - failure.step as f64 * step).abs() < 1e-12, "{failure}");
    let Cause::DensityRunaway { compression, bound } = failure.cause else { panic!("{failure}") };
    assert!(compression > bound);
    let worst = failure.worst.clone().unwrap();
    assert_eq!(worst.quantity, Quantity::Compression);
    // the host's f64 of the f32 density against the device's f32 ratio
    assert!((worst.value.unwrap() - compression).abs() < 1e-6, "{failure}");
    // where the blocks meet, x = 0.75 m
    let [x, _, _] = worst.position.unwrap();
    assert!((x - 0.75).abs() < 0.2 && (worst.id as usize) < sim.fluid_count(), "{failure}");
    assert!(failure.to_string().starts_with(&format!("unstable at step {} (t = ", failure.step)));
    // a failed simulation stays failed
    assert_eq!(run_until_unstable(&mut sim, 100), failure);
    // and in one batch of steps the device stops at the same step
    let mut batched = Simulation::new(opencl(), &colliding_blocks(TimeStep::Fixed(0.004))).unwrap();
    match batched.advance(100, f64::INFINITY) {
        Err(SimulationError::Unstable(instability)) => assert_eq!(*instability, failure),
        other => panic!("the batch ended with {other:?}"),
    }
}

#[test]
fn a_batch_of_steps_is_the_same_steps_one_at_a_time() {
    // the dam break (continuity density, boundary particles, adaptive dt),
    // coarse, stepped one at a time and in batches: the device computes the
    // same sums in the same order, so the states are equal bit for bit
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dam_break_2d.ron");
    let scene = load_scene(&path).unwrap().at_spacing(0.05).unwrap();
    let mut single = Simulation::new(opencl(), &scene).unwrap();
    for _ in 0..60 {
        single.step().unwrap();
    }
    let mut batched = Simulation::new(opencl(), &scene).unwrap();
    while batched.steps() < 60 {
        batched.advance(60 - batched.steps(), f64::INFINITY).unwrap();
    }
    assert_eq!((batched.steps(), batched.time()), (single.steps(), single.time()));
    let (a, b) = (single.frame().unwrap(), batched.frame().unwrap());
    assert_eq!(a.position, b.position);
    assert_eq!(a.velocity, b.velocity);
    assert_eq!(a.density, b.density);
    // stopping at a time: the first step that reaches it, as one at a time
    let target = 0.8 * single.time();
    let mut stopped = Simulation::new(opencl(), &scene).unwrap();
    stopped.advance(u64::MAX, target).unwrap();
    assert!(stopped.time() >= target && stopped.time() - stopped.last_dt() < target, "{}", stopped.time());
    let mut counted = Simulation::new(opencl(), &scene).unwrap();
    while counted.time() < target {
        counted.step().unwrap();
    }
    assert_eq!((stopped.steps(), stopped.time()), (counted.steps(), counted.time()));
}

#[test]
fn the_device_chooses_the_reference_time_step() {
    // the adaptive step of a moving state (Courant and force limits) and of a
    // viscous one (the viscous limit), and a fixed step
    for (viscosity, time_step) in [
        (Viscosity::Artificial { alpha: 0.02 }, TimeStep::Adaptive { cfl: 0.3, max: 0.01 }),
        (Viscosity::Morris { dynamic_viscosity: 20.0 }, TimeStep::Adaptive { cfl: 0.3, max: 0.01 }),
        (Viscosity::Artificial { alpha: 0.02 }, TimeStep::Fixed(0.0015)),
    ] {
        let mut scene = colliding_blocks(time_step);
        scene.physics.viscosity = viscosity;
        let mut sim = Simulation::new(opencl(), &scene).unwrap();
        for _ in 0..3 {
            sim.advance(4, f64::INFINITY).unwrap();
            let record = sim.pipeline_mut().read_record().unwrap();
            let want = match time_step {
                TimeStep::Adaptive { cfl, max } => super::adaptive_dt(sim.model(), &record.health(), cfl, max),
                TimeStep::Fixed(dt) => dt,
            };
            let got = record.next_dt as f64;
            assert!((got - want).abs() <= 1e-6 * want, "{viscosity:?} {time_step:?}: {got} vs {want}");
        }
    }
}

#[test]
fn a_settling_tank_never_trips_the_energy_watch_but_a_kicked_one_does() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/hydrostatic_tank.ron");
    let mut scene = load_scene(&path).unwrap();
    scene.spacing = 0.05;
    let mut sim = Simulation::new(opencl(), &scene).unwrap();
    for _ in 0..300 {
        sim.step().unwrap();
    }
    // 220 m/s upwards on all the fluid (230 on its highest particle): 5 times
    // the energy the watch allows (ENERGY_TOLERANCE times the scale), and
    // within one step nothing reaches a wall or is compressed
    let state = sim.pipeline().read_state().unwrap();
    let density = sim.pipeline().read(|b| &b.state.density).unwrap();
    let fluid = (0..state.position.len()).filter(|&i| state.velocity[i][3] < 0.5);
    let top = fluid.max_by(|&i, &j| state.position[i][1].total_cmp(&state.position[j][1])).unwrap();
    let f4 = |v: [f32; 4]| Float4::new(v[0], v[1], v[2], v[3]);
    let mut velocity: Vec<Float4> = state.velocity.iter().copied().map(f4).collect();
    for (i, v) in velocity.iter_mut().enumerate() {
        if state.velocity[i][3] < 0.5 {
            *v = Float4::new(0.0, if i == top { 230.0 } else { 220.0 }, 0.0, v[3]);
        }
    }
    let position: Vec<Float4> = state.position.iter().copied().map(f4).collect();
    sim.pipeline_mut().upload(&position, &velocity, &state.particle_id, &density).unwrap();
    let failure = run_until_unstable(&mut sim, 310);
    assert!(matches!(failure.cause, Cause::EnergyGrowth { .. }), "{failure}");
    assert_eq!(failure.retries, MAX_HALVINGS, "halving dt cannot take a kick back: {failure}");
    let worst = failure.worst.unwrap();
    assert_eq!((worst.id, worst.quantity), (state.particle_id[top], Quantity::Speed));
    assert!(worst.value.unwrap() > 225.0, "{worst}");
}

/// The shipped hydrostatic tank (0.5 m of water, three layers of boundary
/// particles) with continuity density and diffusion, at a coarse spacing.
fn coarse_tank() -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/hydrostatic_tank.ron");
    let mut scene = load_scene(&path).unwrap();
    scene.spacing = 0.025;
    scene.physics.density = DensityMethod::Continuity { diffusion: 0.1 };
    scene
}

#[test]
fn a_tank_at_rest_starts_in_balance_at_its_floor_walls_and_corners() {
    let scene = coarse_tank();
    let mut sim = Simulation::new(opencl(), &scene).unwrap();
    let pipeline = sim.pipeline_mut();
    pipeline.find_neighbours(false).unwrap();
    pipeline.compute_forces(false).unwrap();
    let state = pipeline.read_state().unwrap();
    let acceleration = pipeline.read(|b| b.acceleration()).unwrap();
    let support = sim.model().kernel.support_radius;
    let g = 9.81;
    let mut checked = 0;
    for (p, a) in state.position.iter().zip(&acceleration) {
        // the free surface's own truncated kernel is not at issue here
        if 0.5 - p[1] as f64 > support {
            let a = ((a[0] * a[0] + a[1] * a[1]) as f64).sqrt();
            // the lattice's gradient moment leaves 0.26% of g; Akinci's single
            // wall term left 12 g on the floor's first row (at 0.0125 m)
            assert!(a < 0.01 * g, "fluid particle at ({}, {}): |a| = {a} m/s^2", p[0], p[1]);
            checked += 1;
        }
    }
    assert!(checked > 300, "{checked} particles checked");
}

#[test]
fn the_hydrostatic_tank_settles_without_leaking() {
    let scene = coarse_tank();
    let mut sim = Simulation::new(opencl(), &scene).unwrap();
    let depth = 0.5;
    while sim.time() < 1.0 {
        // an escape (a fluid particle half a spacing through a wall) stops the run
        sim.step().unwrap_or_else(|e| panic!("t = {:.3} s: {e}", sim.time()));
    }
    let frame = sim.frame().unwrap();
    let model = sim.model();
    let inside = |p: &[f64; 3]| p[0] >= 0.0 && p[0] <= 0.5 && p[1] >= 0.0;
    assert!(frame.position.iter().all(inside), "a particle went through the floor or a wall");
    let g = 9.81;
    for (p, &rho) in frame.position.iter().zip(&frame.density) {
        // the hydrostatic density, 0.97% over rho0 at the deepest row; each
        // particle stays within 0.01% of it at this spacing (bound: 5 times that)
        let hydrostatic = model.hydrostatic_density(g, (depth - p[1]).max(0.0));
        assert!((rho - hydrostatic).abs() < 5e-4 * model.rest_density, "rho {rho} at y = {}: {hydrostatic}", p[1]);
        assert!((rho / model.rest_density - 1.0).abs() <= 0.01, "rho {rho} at y = {}", p[1]);
    }
    for d in [0.25, 0.45] {
        let p = shepard_pressure(&frame, &model.kernel, [0.25, depth - d, 0.0]);
        // the weakly compressible column's pressure, rho0 g d (1 + ~g d / 2 c0^2):
        // measured +0.54% and +0.57% here (+0.35% and +0.50% at 0.00625 m)
        let exact = model.pressure(model.hydrostatic_density(g, d));
        assert!((p / exact - 1.0).abs() < 0.01, "depth {d} m: p = {p} Pa, hydrostatic {exact} Pa");
    }
    let speed = frame.velocity.iter().map(|v| (v[0] * v[0] + v[1] * v[1]).sqrt()).fold(0.0, f64::max);
    assert!(speed < 0.01 * (g * depth).sqrt(), "still moving at {speed} m/s");
}

#[test]
fn a_resumed_checkpoint_steps_on_bit_for_bit() {
    // the fused interaction carries its density rate and predicted pressure, the
    // adaptive step its back-off, DFSPH its stiffness and a neighbour search
    // of the saved order: all must come back exactly
    let dfsph = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dam_break_2d_dfsph.ron");
    let scenes = [Interaction::Separate, Interaction::Fused].map(|interaction| {
        let mut scene = coarse_tank();
        scene.physics.interaction = interaction;
        (format!("{interaction:?}"), scene)
    });
    let dfsph = ("DFSPH".to_string(), load_scene(&dfsph).unwrap().at_spacing(0.04).unwrap());
    for (interaction, scene) in scenes.into_iter().chain([dfsph]) {
        let mut sim = Simulation::new(opencl(), &scene).unwrap();
        sim.advance(40, f64::INFINITY).unwrap();
        let saved = sim.checkpoint(b"samplers".to_vec()).unwrap();
        let bytes = saved.encode();
        sim.advance(60, f64::INFINITY).unwrap();
        let decoded = super::Checkpoint::decode(&bytes, &scene).unwrap();
        assert_eq!(decoded.samplers, b"samplers");
        let mut resumed = Simulation::resume(opencl(), &scene, &decoded).unwrap();
        assert_eq!((resumed.steps(), resumed.time()), (40, saved.host.time));
        resumed.advance(60, f64::INFINITY).unwrap();
        assert_eq!(resumed.steps(), sim.steps(), "{interaction:?}");
        assert_eq!(resumed.time().to_bits(), sim.time().to_bits(), "{interaction:?}");
        let (a, b) = (sim.pipeline().carried().unwrap(), resumed.pipeline().carried().unwrap());
        let bits = |v: &[Float4]| {
            v.iter().flat_map(|f| (0..4).map(|k| f[k].to_bits()).collect::<Vec<_>>()).collect::<Vec<_>>()
        };
        assert_eq!(bits(&a.position), bits(&b.position), "{interaction:?}: positions");
        assert_eq!(bits(&a.velocity), bits(&b.velocity), "{interaction:?}: velocities");
        assert_eq!(a.particle_id, b.particle_id, "{interaction:?}");
        let f32_bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(f32_bits(&a.density), f32_bits(&b.density), "{interaction:?}: densities");
    }
}

#[test]
fn a_resumed_run_places_its_moving_bodies_where_the_saved_step_left_them() {
    // The search of a resumed (or put back, or kept) state places the moving
    // bodies by the record's clock; the step that made the state placed them
    // by the clock after it. Both must be one float, or a resumed DFSPH run,
    // whose first solve sees the bodies, would not step on to the bit. The
    // clock is set to 10 s, where one float step of time (1e-6 s) moves a
    // box at 5 m/s by more than one of position (2.4e-7 m at x = 2 m).
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dam_break_2d.ron");
    let mut scene = load_scene(&path).unwrap().at_spacing(0.04).unwrap();
    scene.obstacles.push(Obstacle {
        min: [2.0, 0.0, 0.0],
        max: [2.2, 0.3, 0.0],
        motion: Some(Motion::Linear { velocity: [5.0, 0.0, 0.0], start: 9.99, stop: 10.2 }),
    });
    let mut late = Simulation::new(opencl(), &scene).unwrap().checkpoint(Vec::new()).unwrap();
    late.device.record.time_hi = 10.0;
    late.host.time = 10.0;
    let mut sim = Simulation::resume(opencl(), &scene, &late).unwrap();
    let the_box = |sim: &Simulation| -> Vec<u32> {
        let moving = sim.moving_boundary_positions().unwrap().unwrap();
        moving.iter().filter(|p| p[0] > 1.5 && p[0] < 3.5).flat_map(|p| p.map(f32::to_bits)).collect()
    };
    for _ in 0..6 {
        sim.advance(7, f64::INFINITY).unwrap();
        let resumed = Simulation::resume(opencl(), &scene, &sim.checkpoint(Vec::new()).unwrap()).unwrap();
        let placed = the_box(&sim);
        assert!(!placed.is_empty());
        assert_eq!(placed, the_box(&resumed), "after {} steps (t = {} s)", sim.steps(), sim.time());
    }
}

#[test]
fn the_retry_snapshot_goes_to_host_memory_only_where_the_device_has_no_room() {
    use super::simulation::snapshot_placement;
    let gib = 1u64 << 30;
    assert_eq!(snapshot_placement(50 * gib, 20 * gib, 80 * gib), Placement::Device);
    assert_eq!(snapshot_placement(60 * gib, 20 * gib, 80 * gib), Placement::Host);
    assert_eq!(snapshot_placement(72 * gib, 0, 80 * gib), Placement::Device);
}

#[test]
fn a_run_does_not_depend_on_how_its_steps_are_batched() {
    // a batch that reaches its target (or fails) runs its remaining steps
    // as no-ops on the device, and the host's timing chooses how many: the
    // state after them must be the one the batch stopped at, to the bit
    // (with the fused pass the recomputed rate and forces would not be)
    let scenes = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes");
    let load = |name: &str, spacing: f64| load_scene(&scenes.join(name)).unwrap().at_spacing(spacing).unwrap();
    let mut separate = load("dam_break_2d.ron", 0.04);
    separate.physics.interaction = Interaction::Separate;
    let mut fused_3d = load("dam_break_3d.ron", 0.08);
    fused_3d.physics.interaction = Interaction::Fused;
    fused_3d.physics.cell_width = CellWidth::HalfSupportRadius;
    let cases = [
        ("dam_break_2d (fused)", load("dam_break_2d.ron", 0.04)),
        ("dam_break_2d, two passes", separate),
        ("dam_break_2d_dfsph", load("dam_break_2d_dfsph.ron", 0.04)),
        ("dam_break_3d, fused over half-width cells", fused_3d),
    ];
    for (label, scene) in cases {
        let run = |batch: u64| {
            let mut sim = Simulation::new(opencl(), &scene).unwrap();
            for k in 1..=4 {
                let until = 0.01 * k as f64;
                while sim.time() < until - 1e-12 {
                    sim.advance(batch, until).unwrap();
                }
            }
            (sim.steps(), sim.pipeline().read_state().unwrap())
        };
        let (steps, one_by_one) = run(1);
        for batch in [7, 1000] {
            let (s, state) = run(batch);
            assert_eq!(s, steps, "{label}: batches of {batch}");
            assert!(state.position == one_by_one.position, "{label}: positions, batches of {batch}");
            assert!(state.velocity == one_by_one.velocity, "{label}: velocities, batches of {batch}");
        }
    }
}
