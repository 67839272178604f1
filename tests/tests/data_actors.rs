//! The actor files the project ships all load.

use std::fs;
use std::path::{Path, PathBuf};

use engine::actor::World;
use engine::camera::Camera;
use game::components::{GameActorFactory, WaterLogic, WaterModel, WaterRender};

fn actors_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/actors")
}

#[test]
fn every_shipped_actor_file_loads() {
    let factory = GameActorFactory::new();
    let mut world = World::new();
    let mut loaded = 0;
    for entry in fs::read_dir(actors_dir()).expect("data/actors") {
        let path = entry.expect("actor file entry").path();
        if let Err(error) = factory.load_file(&path, &mut world) {
            panic!("{error}");
        }
        loaded += 1;
    }
    assert_eq!(world.len(), loaded);
    assert!(loaded >= 2, "camera.ron and water.ron at least");
}

#[test]
fn camera_and_water_hold_their_components() {
    let factory = GameActorFactory::new();
    let mut world = World::new();
    let camera = factory.load_file(&actors_dir().join("camera.ron"), &mut world).expect("camera.ron");
    let water = factory.load_file(&actors_dir().join("water.ron"), &mut world).expect("water.ron");
    assert_eq!(world.actor(camera).map(|actor| actor.name()), Some("camera"));
    assert!(world.get::<Camera>(camera).is_some());
    assert!(world.get::<WaterModel>(water).is_some());
    assert!(world.get::<WaterLogic>(water).is_some_and(|logic| logic.settings().substeps_per_frame >= 1));
    assert!(world.get::<WaterRender>(water).is_some());
}
