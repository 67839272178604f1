use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use super::*;
use crate::scene::KernelChoice;

/// A jittered lattice of `columns` x `rows` particles of spacing `dp` from
/// the origin (centres at (i + 1/2) dp), in 2D, with density scattered by 2%
/// and the hydrostatic pressure rho g (H - y) of a layer H = rows dp deep.
fn tank(rng: &mut StdRng, columns: usize, rows: usize, dp: f64) -> Frame {
    let mut frame = Frame::default();
    let depth = rows as f64 * dp;
    for i in 0..columns {
        for j in 0..rows {
            let jitter = |rng: &mut StdRng| rng.random_range(-0.1..0.1) * dp;
            let x = (i as f64 + 0.5) * dp + jitter(rng);
            let y = (j as f64 + 0.5) * dp + jitter(rng);
            frame.position.push([x, y, 0.0]);
            frame.velocity.push([rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), 0.0]);
            frame.density.push(1000.0 * rng.random_range(0.98..1.02));
            frame.pressure.push(1000.0 * 9.81 * (depth - y));
            frame.mass.push(1000.0 * dp * dp * rng.random_range(0.99..1.01));
        }
    }
    frame
}

fn seeded() -> (StdRng, u64) {
    let seed = rand::rng().random();
    (StdRng::seed_from_u64(seed), seed)
}

const DP: f64 = 0.01;

fn wendland() -> SmoothingKernel {
    SmoothingKernel::new(KernelChoice::Wendland, 1.5 * DP, 2)
}

#[test]
fn shepard_pressure_reproduces_a_constant_exactly_and_a_hydrostatic_field_closely() {
    let (mut rng, seed) = seeded();
    let mut frame = tank(&mut rng, 40, 40, DP);
    let (k, depth) = (wendland(), 40.0 * DP);
    let exact = |y: f64| 1000.0 * 9.81 * (depth - y);
    for _ in 0..20 {
        let point = [rng.random_range(0.1..0.3), rng.random_range(0.1..0.3), 0.0];
        let p = shepard_pressure(&frame, &k, point);
        assert!(
            (p / exact(point[1]) - 1.0).abs() < 0.01,
            "seed {seed}: {p} at {point:?}, expected {}",
            exact(point[1])
        );
    }
    // on the floor half the support is empty: Shepard still reads the fluid beside it
    let floor = shepard_pressure(&frame, &k, [0.2, 0.0, 0.0]);
    assert!((floor / exact(0.0) - 1.0).abs() < 0.02, "seed {seed}: floor {floor} vs {}", exact(0.0));
    frame.pressure.iter_mut().for_each(|p| *p = 1234.5);
    let constant = shepard_pressure(&frame, &k, [0.17, 0.21, 0.0]);
    assert!((constant - 1234.5).abs() < 1e-9, "seed {seed}: {constant}");
}

#[test]
fn a_dry_point_reads_zero_not_nan() {
    let (mut rng, _) = seeded();
    let mut frame = tank(&mut rng, 10, 10, DP);
    assert_eq!(shepard_pressure(&frame, &wendland(), [0.5, 0.5, 0.0]), 0.0);
    // a non-finite particle is skipped, not spread
    frame.pressure[0] = f64::NAN;
    let p = shepard_pressure(&frame, &wendland(), [0.005, 0.005, 0.0]);
    assert!(p.is_finite());
    assert_eq!(water_height(&frame, &wendland(), [0.5, 0.0], (0.0, 1.0), DP), 0.0);
}

#[test]
fn water_height_finds_the_surface_of_a_jittered_layer_within_a_quarter_spacing() {
    let (mut rng, seed) = seeded();
    for rows in [12, 25, 37] {
        let frame = tank(&mut rng, 40, rows, DP);
        let depth = rows as f64 * DP;
        let x = rng.random_range(0.1..0.3);
        let h = water_height(&frame, &wendland(), [x, 0.0], (0.0, 1.0), DP);
        assert!((h - depth).abs() < 0.25 * DP, "seed {seed}: height {h} of a layer {depth} deep at x = {x}");
    }
}

#[test]
fn water_height_in_three_dimensions_uses_the_vertical_through_x_and_z() {
    let (mut rng, seed) = seeded();
    let mut frame = Frame::default();
    // a block 20 x (10 or 16) x 20, deeper where x > 0.1
    for i in 0..20 {
        for k in 0..20 {
            let rows = if i >= 10 { 16 } else { 10 };
            for j in 0..rows {
                let jitter = rng.random_range(-0.05..0.05) * DP;
                frame.position.push([(i as f64 + 0.5) * DP, (j as f64 + 0.5) * DP + jitter, (k as f64 + 0.5) * DP]);
                frame.velocity.push([0.0; 3]);
                frame.density.push(1000.0);
                frame.pressure.push(0.0);
                frame.mass.push(1000.0 * DP.powi(3));
            }
        }
    }
    let k = SmoothingKernel::new(KernelChoice::Wendland, 1.3 * DP, 3);
    let shallow = water_height(&frame, &k, [0.05, 0.1], (0.0, 1.0), DP);
    let deep = water_height(&frame, &k, [0.15, 0.1], (0.0, 1.0), DP);
    assert!((shallow - 0.10).abs() < 0.25 * DP, "seed {seed}: {shallow}");
    assert!((deep - 0.16).abs() < 0.25 * DP, "seed {seed}: {deep}");
}

#[test]
fn kinetic_energy_is_half_m_v_squared_summed() {
    let (mut rng, seed) = seeded();
    let frame = tank(&mut rng, 7, 9, DP);
    let expected: f64 =
        frame.velocity.iter().zip(&frame.mass).map(|(v, m)| 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])).sum();
    assert!((kinetic_energy(&frame) - expected).abs() < 1e-12 * expected, "seed {seed}");
}

#[test]
fn a_series_writes_one_column_per_probe() {
    let mut series = ProbeSeries::new(vec!["p1".into(), "front".into()]);
    series.push(0.0, vec![1.5, 2.0]);
    series.push(0.01, vec![-3.25e4, 2.5]);
    let path = std::env::temp_dir().join(format!("probes-{}.csv", std::process::id()));
    series.write_csv(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_file(&path).ok();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "time,p1,front");
    let last: Vec<f64> = lines[2].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(last, vec![0.01, -3.25e4, 2.5]);
    assert_eq!(series.column("front").unwrap(), vec![(0.0, 2.0), (0.01, 2.5)]);
    assert!(series.column("nope").is_none());
}

#[test]
fn a_large_frame_is_sampled_on_several_threads_to_the_same_values() {
    let (mut rng, seed) = seeded();
    // 400 x 150 particles, 24 probes: over PARALLEL_WORK, so the probes share threads
    let frame = tank(&mut rng, 400, 150, DP);
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dam_break_2d.ron");
    let scene = crate::scene::load_scene(&path).unwrap();
    let probes: Vec<Probe> = (0..24)
        .map(|k| {
            let x = (k as f64 + 0.5) * 400.0 * DP / 24.0;
            match k % 3 {
                0 => Probe::Pressure { name: format!("p{k}"), point: [x, rng.random_range(0.0..150.0 * DP), 0.0] },
                1 => Probe::WaterHeight { name: format!("h{k}"), x, z: 0.0 },
                _ => Probe::KineticEnergy { name: format!("e{k}") },
            }
        })
        .collect();
    let set = ProbeSet::with_probes(&scene, probes.clone());
    assert!(frame.position.len() * probes.len() >= PARALLEL_WORK);
    let serial: Vec<f64> = probes.iter().map(|probe| set.value(probe, &frame)).collect();
    assert_eq!(set.sample(&frame), serial, "seed {seed}");
    assert!(serial.iter().filter(|v| **v > 0.0).count() >= 20, "seed {seed}: {serial:?}");
}
