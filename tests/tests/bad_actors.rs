//! Every file in `tests/fixtures/bad_actors` fails to load with the expected
//! kind of error at the expected line and column, inserts nothing, and no
//! input makes the loader panic.

use std::fs;
use std::panic;
use std::path::{Path, PathBuf};

use engine::actor::{ActorError, ActorErrorKind, World};
use engine::data::Location;
use engine::input::Key;
use game::components::GameActorFactory;

/// Each fixture has exactly one test below.
const FIXTURES: [&str; 22] = [
    "camera_at_target.ron",
    "camera_binds_the_pause_key.ron",
    "duplicate_binding.ron",
    "duplicate_component.ron",
    "empty_file.ron",
    "empty_name.ron",
    "empty_scene_path.ron",
    "far_before_near.ron",
    "missing_field.ron",
    "missing_name.ron",
    "negative_particle_scale.ron",
    "negative_speed.ron",
    "no_components.ron",
    "not_an_actor.ron",
    "trailing_garbage.ron",
    "unclosed_paren.ron",
    "unknown_component.ron",
    "unknown_field.ron",
    "unknown_key.ron",
    "wrong_type.ron",
    "zero_fov.ron",
    "zero_substeps.ron",
];

fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/bad_actors")
}

/// Loads the fixture after the shipped controls (as the app loads its actor
/// files together); it must fail without inserting anything.
fn load(path: &Path) -> ActorError {
    let mut world = World::new();
    let controls = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/actors/controls.ron");
    GameActorFactory::new().load_file(&controls, &mut world).expect("the shipped controls load");
    let error = GameActorFactory::new().load_file(path, &mut world).expect_err("a bad actor must not load");
    assert_eq!(world.len(), 1, "{}: a failed actor inserts nothing", path.display());
    error
}

/// Loads the fixture and checks where the error points.
fn error_at(name: &str, line: usize, col: usize) -> ActorError {
    let error = load(&fixture_dir().join(name));
    assert_eq!(error.location(), Some(Location { line, col }), "{error}");
    error
}

/// A RON error at `line:col`; returns RON's message.
fn parse_error(name: &str, line: usize, col: usize) -> String {
    match error_at(name, line, col).kind() {
        ActorErrorKind::Parse(message) => message.clone(),
        other => panic!("{name}: expected a parse error, got {other:?}"),
    }
}

/// A validation error of `component`'s `field` at `line:col`.
fn invalid(name: &str, line: usize, col: usize, component: &str, field: &str) {
    match error_at(name, line, col).kind() {
        ActorErrorKind::InvalidComponent { component: c, field: f, .. } => assert_eq!((*c, *f), (component, field)),
        other => panic!("{name}: expected an invalid {component}, got {other:?}"),
    }
}

fn assert_mentions(message: &str, words: &[&str]) {
    for word in words {
        assert!(message.contains(word), "`{word}` missing from: {message}");
    }
}

#[test]
fn unknown_component_lists_the_known_ones() {
    let message = parse_error("unknown_component.ron", 5, 9);
    assert_mentions(&message, &["RigidBody", "Camera", "WaterModel", "WaterLogic", "WaterRender"]);
}

#[test]
fn unknown_field_lists_the_known_ones() {
    let message = parse_error("unknown_field.ron", 6, 13);
    assert_mentions(&message, &["particle_size", "particle_scale", "color_field", "show_boundary"]);
}

#[test]
fn wrong_type() {
    assert_mentions(&parse_error("wrong_type.ron", 4, 39), &["integer"]);
}

#[test]
fn missing_field_names_it() {
    assert_mentions(&parse_error("missing_field.ron", 4, 32), &["substeps_per_frame", "WaterLogic"]);
}

#[test]
fn missing_actor_name() {
    assert_mentions(&parse_error("missing_name.ron", 3, 1), &["name", "Actor"]);
}

#[test]
fn unclosed_paren_is_a_syntax_error() {
    assert_mentions(&parse_error("unclosed_paren.ron", 5, 5), &["Expected"]);
}

#[test]
fn trailing_garbage_after_the_actor() {
    assert_mentions(&parse_error("trailing_garbage.ron", 4, 2), &["trailing"]);
}

#[test]
fn empty_file() {
    assert_mentions(&parse_error("empty_file.ron", 1, 1), &["Actor"]);
}

#[test]
fn not_an_actor_at_all() {
    assert_mentions(&parse_error("not_an_actor.ron", 1, 1), &["Actor", "Scene"]);
}

#[test]
fn unknown_key_name_lists_the_keys() {
    assert_mentions(&parse_error("unknown_key.ron", 5, 33), &["`Up`", "ArrowUp", "Escape", "F12"]);
}

#[test]
fn negative_particle_scale() {
    invalid("negative_particle_scale.ron", 7, 13, "WaterRender", "particle_scale");
}

#[test]
fn zero_substeps() {
    invalid("zero_substeps.ron", 5, 20, "WaterLogic", "substeps_per_frame");
}

#[test]
fn empty_scene_path() {
    invalid("empty_scene_path.ron", 4, 20, "WaterModel", "scene");
}

#[test]
fn zero_fov() {
    invalid("zero_fov.ron", 6, 13, "Camera", "fov_degrees");
}

#[test]
fn far_before_near() {
    invalid("far_before_near.ron", 4, 27, "Camera", "far");
}

#[test]
fn negative_speed() {
    invalid("negative_speed.ron", 4, 32, "Camera", "orbit_speed");
}

#[test]
fn camera_at_its_target() {
    invalid("camera_at_target.ron", 6, 13, "Camera", "target");
}

/// The kind of a key bound twice: (component, field, key, the other binding).
fn bound_twice(error: &ActorError) -> (&'static str, String, Key, String) {
    match error.kind() {
        ActorErrorKind::KeyBoundTwice { component, field, key, other, .. } => {
            (*component, field.clone(), *key, other.clone())
        }
        other => panic!("expected a key bound twice, got {other:?}"),
    }
}

#[test]
fn one_key_bound_twice() {
    let error = error_at("duplicate_binding.ron", 5, 36);
    let (component, field, key, other) = bound_twice(&error);
    assert_eq!((component, field.as_str(), key), ("Camera", "bindings.back", Key::W));
    assert_eq!(other, "Camera bindings.forward of this actor");
}

#[test]
fn a_key_of_another_actor_file_bound_again() {
    // a camera that takes the pause key of the shipped controls
    let error = error_at("camera_binds_the_pause_key.ron", 6, 24);
    let (component, field, key, other) = bound_twice(&error);
    assert_eq!((component, field.as_str(), key), ("Camera", "bindings.reset", Key::Space));
    assert!(other.starts_with("AppControls pause of actor `controls`"), "{other}");
}

#[test]
fn duplicate_component_points_at_the_second() {
    let error = error_at("duplicate_component.ron", 6, 9);
    let expected = ActorErrorKind::DuplicateComponent { actor: "water".into(), component: "WaterRender" };
    assert_eq!(error.kind(), &expected);
}

#[test]
fn empty_name() {
    assert_eq!(error_at("empty_name.ron", 2, 5).kind(), &ActorErrorKind::EmptyName);
}

#[test]
fn no_components() {
    assert_eq!(error_at("no_components.ron", 3, 5).kind(), &ActorErrorKind::NoComponents { actor: "nothing".into() });
}

#[test]
fn every_fixture_fails_cleanly_with_file_line_col() {
    let mut names: Vec<String> = fs::read_dir(fixture_dir())
        .expect("fixture folder")
        .map(|entry| entry.expect("fixture entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, FIXTURES, "every fixture has its own test above");

    for name in names {
        let path = fixture_dir().join(&name);
        let error = panic::catch_unwind(|| load(&path)).unwrap_or_else(|_| panic!("{name}: the loader panicked"));
        let Location { line, col } = error.location().unwrap_or_else(|| panic!("{name}: no location in {error}"));
        let prefix = format!("{}:{line}:{col}: ", path.display());
        assert!(error.to_string().starts_with(&prefix), "{error}");
        assert_eq!(engine::data::DataError::from(error.clone()).to_string(), error.to_string());
    }
}
