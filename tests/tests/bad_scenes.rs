//! Impossible scenes are refused before anything is allocated, with the
//! file, line and column of the field at fault.

use std::path::{Path, PathBuf};

use engine::compute::OpenCLSystem;
use game::scene::{load_scene, parse_scene};
use game::sph::{Simulation, SimulationError};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/bad_scenes").join(format!("{name}.ron"))
}

/// Loads a fixture and returns (line, col, message).
fn refused(name: &str) -> (usize, usize, String) {
    let err = load_scene(&fixture(name)).expect_err(name);
    let location = err.location.unwrap_or_else(|| panic!("{name}: no location in {err}"));
    assert!(err.to_string().starts_with(&format!("{}:{}:{}: ", fixture(name).display(), location.line, location.col)));
    (location.line, location.col, err.message)
}

#[test]
fn zero_and_negative_spacing_name_the_field() {
    for name in ["zero_spacing", "negative_spacing"] {
        let (line, col, message) = refused(name);
        assert_eq!((line, col), (7, 5), "{name}");
        assert!(message.starts_with("spacing: must be a positive number"), "{name}: {message}");
    }
}

#[test]
fn fluid_outside_the_box() {
    let (line, col, message) = refused("fluid_outside_box");
    assert_eq!((line, col), (8, 5));
    assert!(message.contains("outside the domain"), "{message}");
}

#[test]
fn smoothing_length_below_the_spacing() {
    let (line, col, message) = refused("smoothing_below_spacing");
    assert_eq!((line, col), (13, 9));
    assert!(message.starts_with("physics.smoothing_length: must not be smaller than the spacing"), "{message}");
}

#[test]
fn typos_in_names_and_fields_list_what_was_expected() {
    let (line, col, message) = refused("unknown_kernel");
    assert_eq!((line, col), (14, 17));
    assert!(message.contains("`Gaussian`") && message.contains("`Wendland`"), "{message}");
    let (line, col, message) = refused("misspelt_eos_field");
    assert_eq!((line, col), (15, 55));
    assert!(message.contains("`gama`") && message.contains("`gamma`"), "{message}");
}

#[test]
fn choices_that_do_not_go_together() {
    let (line, col, message) = refused("cap_without_lists");
    assert_eq!((line, col), (19, 9));
    assert!(message.starts_with("physics.neighbours_to_find: the cell-list search"), "{message}");
    assert!(message.contains("neighbour_search: OctantMap"), "{message}");
    let (line, col, message) = refused("octant_half_cells");
    assert_eq!((line, col), (19, 38));
    assert!(message.starts_with("physics.cell_width: the octant search's cells"), "{message}");
    let (line, col, message) = refused("fused_summation");
    assert_eq!((line, col), (19, 9));
    assert!(message.starts_with("physics.interaction: Fused") && message.contains("Continuity"), "{message}");
    let (line, _, message) = refused("no_slip_without_viscosity");
    assert_eq!(line, 18);
    assert!(message.starts_with("physics.slip: NoSlip needs a physical viscosity"), "{message}");
}

#[test]
fn out_of_range_model_parameters() {
    assert_eq!(refused("bad_cfl").2, "physics.cfl: must not exceed 1, found 1.5");
    assert_eq!(refused("zero_layers").2, "physics.layers: must be between 1 and 8, found 0");
    assert!(refused("inverted_domain").2.starts_with("domain: min must be below max"));
}

#[test]
fn absurd_particle_counts_are_refused_by_arithmetic() {
    let (line, col, message) = refused("too_many_particles");
    assert_eq!((line, col), (7, 5));
    assert!(message.starts_with("spacing: the fluid blocks would hold about"), "{message}");
}

#[test]
fn a_scene_too_big_for_the_device_is_refused_before_allocation() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dam_break_3d.ron");
    let text = std::fs::read_to_string(&path).unwrap();
    let step = "time_step: Adaptive(cfl: 0.2, max: 0.001),";
    assert!(text.contains("spacing: 0.02,") && text.contains(step));
    // the octant map's lists of 1024 neighbours for 1e8 particles
    let text = text
        .replace("spacing: 0.02,", "spacing: 0.00135,")
        .replace(step, &format!("{step} neighbour_search: OctantMap, neighbours_to_find: 1024,"));
    let scene = parse_scene(&path, &text).unwrap();
    let cl = OpenCLSystem::new(None).unwrap();
    match Simulation::new(&cl, &scene) {
        Err(err @ SimulationError::TooLarge { .. }) => {
            let text = err.to_string();
            assert!(text.contains("MiB of device memory") && text.contains("neighbours_to_find"), "{text}");
        }
        Err(other) => panic!("expected TooLarge, got {other}"),
        Ok(_) => panic!("a 1e8-particle scene with 1024 neighbours each was accepted"),
    }
}

#[test]
fn every_fixture_is_refused_without_panicking() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/bad_scenes");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let result = std::panic::catch_unwind(|| load_scene(&path));
        assert!(matches!(result, Ok(Err(_))), "{} was not refused cleanly", path.display());
    }
}

#[test]
fn every_shipped_scene_loads() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        load_scene(&path).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn probes_with_one_name_outside_the_domain_or_misspelt() {
    let (line, col, message) = refused("duplicate_probe");
    assert_eq!((line, col), (16, 9), "points at the probe list");
    assert_eq!(message, "probes.at: two probes are named \"p\"");
    let (_, _, message) = refused("probe_outside");
    assert_eq!(message, "probes.at: probe \"high\" lies outside the domain");
    let (line, col, message) = refused("misspelt_probe");
    assert_eq!(line, 18);
    assert!(message.contains("`WaterHieght`") && message.contains("`WaterHeight`"), "{col}: {message}");
}

#[test]
fn shifting_is_refused_at_walls_and_free_surfaces() {
    let (line, col, message) = refused("shifting_with_walls");
    assert_eq!((line, col), (16, 9), "points at physics.shifting");
    assert!(message.starts_with("physics.shifting: ") && message.contains("every axis periodic"), "{message}");
    let (line, col, message) = refused("shifting_free_surface");
    assert_eq!((line, col), (18, 9), "points at physics.shifting");
    assert!(message.contains("200 of its 400 lattice points hold fluid"), "{message}");
}

#[test]
fn dfsph_settings_and_the_model_it_needs() {
    for (name, at, start) in [
        ("dfsph_zero_tolerance", (13, 25), "physics.density_tolerance: must be a positive number"),
        ("dfsph_negative_divergence_tolerance", (13, 51), "physics.divergence_tolerance: must be a positive number"),
        ("dfsph_no_iterations", (13, 79), "physics.max_iterations: must be between 1 and 10000, found 0"),
        ("dfsph_reflecting_walls", (15, 9), "physics.walls: DFSPH needs walls of boundary particles"),
        ("dfsph_thin_walls", (15, 34), "physics.layers: DFSPH needs walls as deep as the support radius (3 layers"),
        (
            "dfsph_with_equation_of_state",
            (17, 9),
            "physics.equation_of_state: DFSPH finds the pressure with its solver",
        ),
        ("missing_equation_of_state", (10, 5), "physics: equation_of_state is missing"),
    ] {
        let (line, col, message) = refused(name);
        assert_eq!((line, col), at, "{name}: {message}");
        assert!(message.starts_with(start), "{name}: {message}");
    }
}

#[test]
fn motions_that_cannot_be_run() {
    for (name, at, start) in [
        ("motion_negative_period", (12, 69), "obstacles.period: must be a positive number"),
        ("motion_leaves_domain", (12, 10), "obstacles.motion: the moving obstacle sweeps"),
        ("motion_stop_before_start", (12, 64), "obstacles.stop: must be a time after start"),
        ("motion_reflecting_walls", (12, 10), "obstacles.motion: a moving obstacle needs walls: BoundaryParticles"),
        ("motion_intersects_fluid", (12, 10), "obstacles.motion: a moving obstacle must not overlap a fluid block"),
        ("motion_misspelt", (12, 18), "Unexpected variant named `Sinusodial`"),
        ("tank_motion_out_of_plane", (10, 5), "tank_motion: a two-dimensional tank moves in the x-y plane"),
        ("tank_motion_stop_before_start", (10, 94), "tank_motion.stop: must be a time after start (1 s)"),
        ("damping_negative_rate", (10, 60), "damping.rate: must be a positive number, found -5"),
        ("motion_rotation_out_of_plane", (12, 27), "obstacles.axis: a two-dimensional obstacle turns about z"),
        ("motion_sequence_with_rotation", (12, 10), "obstacles.motion: a sequence adds translations"),
        ("tank_motion_rotation", (10, 5), "tank_motion: the tank may only translate"),
        ("motion_swing_through_the_floor", (13, 10), "obstacles.motion: the moving obstacle sweeps (0.200, -0.012"),
        ("damping_no_length", (10, 39), "damping.to: must differ from `from`"),
    ] {
        let (line, col, message) = refused(name);
        assert_eq!((line, col), at, "{name}: {message}");
        assert!(message.starts_with(start), "{name}: {message}");
    }
}

#[test]
fn a_motion_table_that_goes_back_in_time_is_refused_at_its_row() {
    let err = load_scene(&fixture("motion_table_backwards")).expect_err("a table whose times go back");
    let table = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/bad_scenes/motion_table_backwards.csv");
    assert_eq!(err.file, table, "{err}");
    assert_eq!(err.location.map(|l| l.line), Some(4), "{err}");
    assert_eq!(err.message, "the times must increase: 0.1 s after 0.2 s");
}
