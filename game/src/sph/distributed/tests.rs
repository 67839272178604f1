//! Ranks on threads of one process, each with its own pipeline on PoCL,
//! against the same scene on one device.

use std::collections::HashSet;
use std::time::Duration;

use super::transport::Threads;
use super::*;
use crate::scene::{DensityMethod, Interaction, Scene, load_scene};
use crate::sph::{Frame, Simulation, Tuning};
use crate::test_device::opencl;

fn dam_break(spacing: f64) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dam_break_2d.ron");
    load_scene(&path).unwrap().at_spacing(spacing).unwrap()
}

/// What each rank saw of a distributed run of `steps` steps.
struct RankRun {
    frame: Option<Frame>,
    counts: (usize, usize),
    first_counts: (usize, usize),
    time: f64,
    steps: u64,
}

/// `f` of each of `ranks` ranks of `scene`, each on a thread of its own.
fn on_ranks<R: Send + 'static>(
    scene: &Scene,
    ranks: usize,
    f: impl Fn(Rank<Threads>) -> R + Send + Copy + 'static,
) -> Vec<R> {
    let handles: Vec<_> = Threads::ranks(ranks, Duration::from_secs(60))
        .into_iter()
        .map(|transport| {
            let scene = scene.clone();
            std::thread::spawn(move || {
                let cl = opencl();
                f(Rank::new(cl, &scene, Tuning::for_device(cl.device()), transport, None).unwrap())
            })
        })
        .collect();
    handles.into_iter().map(|h| h.join().expect("a rank panicked")).collect()
}

fn run_ranks(scene: &Scene, ranks: usize, steps: u64) -> Vec<RankRun> {
    on_ranks(scene, ranks, move |mut rank| {
        let first_counts = rank.counts();
        rank.advance(steps, f64::INFINITY).unwrap();
        let frame = rank.frame().unwrap();
        RankRun { frame, counts: rank.counts(), first_counts, time: rank.time(), steps: rank.steps() }
    })
}

/// Runs `scene` on one device and on 2 and 3 ranks, and compares.
/// `migrates`: whether particles cross a face within `steps` (asserted).
fn ranks_match_one_device(scene: &Scene, steps: u64, migrates: bool) {
    let mut single = Simulation::new(opencl(), scene).unwrap();
    single.advance(steps, f64::INFINITY).unwrap();
    let want = single.frame().unwrap();
    let dp = scene.spacing;
    for ranks in [1, 2, 3] {
        let runs = run_ranks(scene, ranks, steps);
        let label = format!("{ranks} ranks, {:?}", scene.physics.density);
        for run in &runs {
            assert_eq!(run.steps, steps, "{label}");
            // the time steps of the same rule over accelerations summed in another order
            let drift = (run.time - single.time()).abs() / single.time();
            assert!(drift <= 1e-6, "{label}: t = {} vs {}", run.time, single.time());
            assert!(
                run.counts.0 > 0 && (ranks == 1 || run.counts.1 > 0),
                "{label}: a rank without particles or ghosts {:?}",
                run.counts
            );
        }
        // every particle on exactly one rank
        let owned: usize = runs.iter().map(|r| r.counts.0).sum();
        assert_eq!(owned, single.fluid_count(), "{label}");
        let moved = runs.iter().any(|r| r.counts.0 != r.first_counts.0);
        assert!(moved || ranks == 1 || !migrates, "{label}: no particle changed rank, the test shows no migration");
        let got = runs[0].frame.as_ref().expect("rank 0 gathers");
        assert!(runs[1..].iter().all(|r| r.frame.is_none()), "{label}");
        let ids: HashSet<usize> = (0..got.mass.len()).filter(|&i| got.mass[i] > 0.0).collect();
        assert_eq!(ids.len(), single.fluid_count(), "{label}: ids lost or doubled");
        assert_eq!(got.mass, want.mass, "{label}: mass changed");
        // f32 sums in another order: positions within 1e-4 of the spacing
        let worst = (0..want.position.len())
            .map(|i| {
                (0..scene.dimensions as usize)
                    .map(|a| (got.position[i][a] - want.position[i][a]).abs())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        // one rank steps the particles in the one device's order: bit for bit
        assert!(ranks > 1 || worst == 0.0, "{label}: {worst:e}");
        assert!(worst <= 1e-4 * dp, "{label}: a position {worst:.3e} m off, {:.2e} of the spacing", worst / dp);
    }
}

#[test]
fn ranks_step_the_dam_break_as_one_device_does() {
    ranks_match_one_device(&dam_break(0.04), 500, true);
}

#[test]
fn ranks_step_the_dam_break_with_two_passes_as_one_device_does() {
    // the shipped scene is fused (a halo of one support radius); two passes need two
    let mut scene = dam_break(0.04);
    scene.physics.interaction = Interaction::Separate;
    ranks_match_one_device(&scene, 500, true);
}

#[test]
fn ranks_step_a_3d_slab_periodic_in_depth_as_one_device_does() {
    // cut along x; the periodic z stays whole on every rank
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dam_break_slab.ron");
    ranks_match_one_device(&load_scene(&path).unwrap(), 60, false);
}

#[test]
fn ranks_step_a_summation_density_scene_as_one_device_does() {
    // summation density: a halo of two support radii, ghosts' densities summed on the rank
    let mut scene = dam_break(0.05);
    scene.physics.density = DensityMethod::Summation;
    scene.physics.interaction = Interaction::Separate; // the fused pass needs the continuity equation
    ranks_match_one_device(&scene, 200, true);
}

#[test]
fn each_rank_holds_buffers_for_its_share_not_for_all_the_fluid() {
    // 5,000 particles: a slab of the column a third of them, its halos a support radius each side (the fused pass)
    let scene = dam_break(0.01);
    let ranks = on_ranks(&scene, 3, |mut rank| {
        rank.advance(5, f64::INFINITY).unwrap();
        (rank.capacity().0, rank.counts(), rank.fluid_count())
    });
    for (capacity, (own, ghosts), total) in ranks {
        assert!(own + ghosts <= capacity && capacity < total, "{capacity} for {own} + {ghosts} of {total}");
    }
}

#[test]
fn a_halo_narrower_than_the_model_needs_and_dfsph_are_refused() {
    let scene = dam_break(0.05);
    let cl = opencl();
    let transport = Threads::ranks(1, Duration::from_secs(1)).pop().unwrap();
    let support = crate::sph::Model::new(&scene).kernel.support_radius;
    let err = Rank::new(cl, &scene, Tuning::for_device(cl.device()), transport, Some(0.5 * support)).err().unwrap();
    assert!(err.to_string().contains("narrower than this model needs"), "{err}");
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dam_break_2d_dfsph.ron");
    let dfsph = load_scene(&path).unwrap();
    let transport = Threads::ranks(1, Duration::from_secs(1)).pop().unwrap();
    let err = Rank::new(cl, &dfsph, Tuning::for_device(cl.device()), transport, None).err().unwrap();
    assert!(matches!(err, DistributedError::Dfsph), "{err}");
}
