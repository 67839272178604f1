//! DFSPH's whole steps on PoCL (kernels/dfsph.cl): a tank at rest at ten
//! times the weakly compressible model's time step, a 3D tank at rest, a
//! falling block's volume, a 3D dam break's mean density, and an
//! unconverged solve reported by the watch.

use super::pipeline_tests::opencl;
use super::{Cause, Simulation, SimulationError};
use crate::scene::*;

/// The DFSPH tank of data/scenes at twice its spacing (400 particles), its
/// time step capped at ten times the weakly compressible tank's CFL step
/// (0.2 h / c0 with c0 = 22 m/s), with the density tolerance given.
fn coarse_tank(density_tolerance: f64) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/hydrostatic_tank_dfsph.ron");
    let mut scene = load_scene(&path).unwrap().at_spacing(0.025).unwrap();
    let weakly_compressible = 0.2 * scene.smoothing_length() / 22.0;
    scene.physics.time_step = TimeStep::Adaptive { cfl: 0.2, max: 10.0 * weakly_compressible };
    scene.physics.pressure =
        PressureSolver::Dfsph { density_tolerance, divergence_tolerance: 1e-3, max_iterations: 100 };
    scene
}

#[test]
fn a_tank_at_rest_holds_its_density_at_ten_times_the_weakly_compressible_step() {
    let scene = coarse_tank(2e-4);
    let mut sim = Simulation::new(opencl(), &scene).unwrap();
    let mut worst: f64 = 0.0;
    while sim.time() < 1.0 {
        sim.advance(u64::MAX, sim.time() + 0.05).unwrap_or_else(|e| panic!("t = {:.3} s: {e}", sim.time()));
        worst = worst.max(sim.health().max_compression);
    }
    // measured 0.33%, at the contact lines (the issue's aim is 0.2%; with
    // Akinci's single wall term it was 0.18%, but that term let the column
    // fall and stir, docs/VALIDATION.md section 8)
    assert!(worst <= 4e-3, "compressed {:.3}% over rest density", 100.0 * worst);
    let mean_dt = sim.time() / sim.steps() as f64;
    let TimeStep::Adaptive { max, .. } = scene.physics.time_step else { unreachable!() };
    assert!(mean_dt > 0.9 * max, "the step fell to {mean_dt} s of {max} s");
    let frame = sim.frame().unwrap();
    let speed = frame.velocity.iter().map(|v| (v[0] * v[0] + v[1] * v[1]).sqrt()).fold(0.0, f64::max);
    // measured 0.10 m/s, at the contact lines; the weakly compressible
    // tank holds 0.01 sqrt(g H)
    assert!(speed < 0.1 * (9.81f64 * 0.5).sqrt(), "still moving at {speed} m/s");
    let stats = sim.solver_stats().expect("a DFSPH run counts its iterations");
    assert_eq!(stats.steps, sim.steps());
    assert!(stats.density_iterations_mean >= 2.0 && stats.density_iterations_max <= 100, "{stats:?}");
}

#[test]
fn a_deep_tank_at_rest_takes_the_step_its_weight_allows_and_holds() {
    // the DFSPH tank of data/scenes (40 particles deep), its step capped at
    // 20 ms only: at rest the CFL condition allows all of it, and at fixed
    // steps of 12 ms and over this tank sank and blew up, its bottom rows
    // pairing (at 20 ms by step 7; adaptive, it retried steps and was
    // compressed by 1.5%); the bound from its weight
    // (Model::pressure_time_step) takes 4.2 ms, and it holds
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/hydrostatic_tank_dfsph.ron");
    let mut scene = load_scene(&path).unwrap();
    let (cfl, max) = (0.2, 0.02);
    scene.physics.time_step = TimeStep::Adaptive { cfl, max };
    let mut sim = Simulation::new(opencl(), &scene).unwrap();
    let bound = sim.model().pressure_time_step().expect("a DFSPH scene with gravity has the bound");
    let h = scene.smoothing_length();
    assert!((bound - 0.5 * h / (9.81f64 * 0.5).sqrt()).abs() < 1e-12 && bound < max, "{bound}");
    let mut worst: f64 = 0.0;
    while sim.time() < 0.5 {
        sim.advance(u64::MAX, sim.time() + 0.1).unwrap_or_else(|e| panic!("t = {:.3} s: {e}", sim.time()));
        worst = worst.max(sim.health().max_compression);
        let record = sim.pipeline_mut().read_record().unwrap();
        let want = super::adaptive_dt(sim.model(), &record.health(), cfl, max);
        let got = record.next_dt as f64;
        assert!((got - want).abs() <= 1e-6 * want && got <= bound * (1.0 + 1e-6), "{got} vs {want} (bound {bound})");
    }
    // measured 1.32% (at the contact lines)
    assert!(worst < 0.02, "compressed {:.2}% over rest density", 100.0 * worst);
    assert_eq!(sim.retries(), 0, "it retried failed steps");
}

#[test]
fn a_3d_tank_at_rest_stays_at_rest() {
    // 0.1 x 0.29 x 0.1 m of water at dp = 1 cm (2,900 fluid particles),
    // walls on every side, the DFSPH scenes' solver, for 0.1 s. Measured
    // 0.088 m/s at most; with Akinci's single wall term (before
    // 2026-12-22) the column fell at half of g in its first step of 5 ms
    // and stirred at 0.66 m/s by t = 0.04 s (docs/VALIDATION.md section 8)
    let text = r#"Scene(
        name: "tank_3d_dfsph", description: "3D tank at rest, DFSPH",
        domain: (min: (0.0, 0.0, 0.0), max: (0.1, 0.3, 0.1)),
        spacing: 0.01,
        fluid: [(min: (0.0, 0.0, 0.0), max: (0.1, 0.29, 0.1))],
        physics: (
            rest_density: 1000.0, smoothing_length: Spacings(1.3), kernel: Wendland,
            pressure: Dfsph(density_tolerance: 0.001, divergence_tolerance: 0.01, max_iterations: 100),
            viscosity: Morris(dynamic_viscosity: 0.5), walls: BoundaryParticles(layers: 3),
            time_step: Adaptive(cfl: 0.2, max: 0.005),
        ),
    )"#;
    let scene = parse_scene(std::path::Path::new("tank_3d_dfsph.ron"), text).unwrap();
    let mut sim = Simulation::new(opencl(), &scene).unwrap();
    let mut fastest: f64 = 0.0;
    while sim.time() < 0.1 {
        sim.advance(u64::MAX, sim.time() + 0.02).unwrap_or_else(|e| panic!("t = {:.3} s: {e}", sim.time()));
        let frame = sim.frame().unwrap();
        fastest =
            frame.velocity.iter().map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()).fold(fastest, f64::max);
    }
    assert!(fastest < 0.15, "stirred at {fastest:.3} m/s");
}

/// A block 0.2 m square, 0.1 m above the floor of a tank as wide as it, at
/// dp = 1 cm: it falls, strikes the floor at 1.4 m/s and settles.
fn falling_block() -> Scene {
    let mut scene = coarse_tank(1e-3);
    scene.domain = Aabb { min: [0.0, 0.0, 0.0], max: [0.2, 0.5, 0.0] };
    scene.fluid = vec![FluidBlock { min: [0.0, 0.1, 0.0], max: [0.2, 0.3, 0.0], velocity: InitialVelocity::Rest }];
    scene.probes = Probes::default();
    scene.spacing = 0.01;
    scene.physics.time_step = TimeStep::Adaptive { cfl: 0.2, max: 0.005 };
    scene.validate().unwrap();
    scene
}

#[test]
fn a_falling_block_keeps_its_volume() {
    // once settled the block's centroid sits at half its height, which an
    // incompressible block keeps at 0.2 m
    let scene = falling_block();
    let mut sim = Simulation::new(opencl(), &scene).unwrap();
    // twice the centroid's height over the block's bottom (the floor's surface once it lies there)
    let height = |sim: &Simulation, bottom: f64| {
        let frame = sim.frame().unwrap();
        2.0 * (frame.position.iter().map(|p| p[1]).sum::<f64>() / frame.position.len() as f64 - bottom)
    };
    let initial = height(&sim, 0.1);
    assert!((initial / 0.2 - 1.0).abs() < 1e-6, "{initial}");
    sim.advance(u64::MAX, 1.5).unwrap();
    let settled = height(&sim, 0.0);
    // measured -1.29% at 20 spacings a side: summation leaves the free
    // surface's particles short of neighbours, so they pack closer than
    // the bulk before they carry pressure (about one row's share; the aim
    // of 1% is not met at this resolution)
    assert!(
        (settled / 0.2 - 1.0).abs() < 0.02,
        "the block settled {:+.2}% off its height",
        100.0 * (settled / 0.2 - 1.0)
    );
}

#[test]
fn a_batch_whose_solve_runs_out_of_iterations_is_run_again_with_more() {
    // one iteration enqueued a solve, where the density solve takes two at
    // least and the block's impact a dozen: each batch that runs out is run
    // again with twice as many, and the run steps as one that never ran
    // out, to the bit
    let scene = falling_block();
    let mut starved = Simulation::new(opencl(), &scene).unwrap();
    starved.pipeline_mut().set_solver_budget(Some(super::dfsph::Budgets::both(1)));
    let mut plain = Simulation::new(opencl(), &scene).unwrap();
    for sim in [&mut starved, &mut plain] {
        sim.advance(u64::MAX, 0.3).unwrap();
    }
    assert_eq!((starved.steps(), starved.retries()), (plain.steps(), 0));
    let positions = |sim: &Simulation| sim.frame().unwrap().position;
    assert_eq!(positions(&starved), positions(&plain));
}

#[test]
fn a_3d_dam_break_does_not_spread_apart() {
    // the 3D DFSPH dam break of data/scenes at 0.03 m (4,600 fluid
    // particles) for 0.3 s: the fluid's mean density stays where it
    // started. Measured +0.7% (+0.5% at the scene's earlier tolerance of
    // 0.1%); with the divergence solve's warm start applied where the flow
    // no longer compressed (before 2026-12-22) it fell 7.3%, and at finer
    // spacings the run blew up
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dam_break_3d_dfsph.ron");
    let scene = load_scene(&path).unwrap().at_spacing(0.03).unwrap();
    let mut sim = Simulation::new(opencl(), &scene).unwrap();
    let mean_density = |sim: &Simulation| {
        let frame = sim.frame().unwrap();
        frame.density.iter().sum::<f64>() / frame.density.len() as f64
    };
    let start = mean_density(&sim);
    sim.advance(u64::MAX, 0.3).unwrap();
    let change = mean_density(&sim) / start - 1.0;
    assert!(change.abs() < 0.01, "the mean density changed {:+.2}% by t = 0.3 s", 100.0 * change);
}

#[test]
fn an_unconverged_solve_is_reported_by_the_watch() {
    // one iteration a solve, a fixed step: the block's impact on the floor
    // needs many more, and the run stops there with the solve's error
    let mut scene = coarse_tank(1e-3);
    scene.fluid = vec![FluidBlock { min: [0.1, 0.2, 0.0], max: [0.4, 0.5, 0.0], velocity: InitialVelocity::Rest }];
    scene.physics.time_step = TimeStep::Fixed(0.004);
    scene.physics.pressure =
        PressureSolver::Dfsph { density_tolerance: 1e-3, divergence_tolerance: 0.01, max_iterations: 1 };
    let mut sim = Simulation::new(opencl(), &scene).unwrap();
    let Err(SimulationError::Unstable(failure)) = sim.advance(u64::MAX, 1.0) else { panic!("the run went on") };
    let Cause::Unconverged { error, tolerance, iterations } = failure.cause else { panic!("{failure}") };
    assert!(error > tolerance && iterations == 1, "{failure}");
    assert!(failure.time > 0.1, "it failed before the impact: {failure}");
    assert!(failure.to_string().contains("did not converge"), "{failure}");
}
