//! Live editing (`sph app --watch`): the engine's file watcher sends
//! `FileChanged` from its thread; once a file has been quiet for a moment
//! (an editor's save is several writes) it is applied here. An actor file
//! is checked with the other actor files as the app would load them, then
//! applied in place: camera, render, logic and key settings change while
//! the fluid runs on, and a changed `WaterModel` scene restarts the fluid.
//! A changed scene file restarts the fluid on it. A bad edit sends
//! `DataRejected` (`FILE:LINE:COL: ...`) and the app keeps its last good state.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use engine::actor::{ActorId, Component, World};
use engine::app::ControlKeys;
use engine::camera::Camera;
use engine::data::DataError;
use engine::event::{EventManager, EventReader};
use engine::watch::{FileChanged, FileWatcher, WatchError};

use super::AppActors;
use crate::components::{GameActorFactory, ViewerKeys, WaterLogic, WaterModel, WaterRender};
use crate::events::{DataApplied, DataRejected, SceneLoaded};

/// How long a file must be quiet before its change is applied.
pub const QUIET: Duration = Duration::from_millis(150);

/// The app's actor files, in load order (a key bound twice is reported in
/// the later file).
pub const ACTOR_FILES: [&str; 3] = ["camera.ron", "water.ron", "controls.ron"];

/// The watcher and the changes not yet applied.
pub struct LiveEdit {
    watcher: Option<FileWatcher>,
    changes: EventReader<FileChanged>,
    loaded: EventReader<SceneLoaded>,
    /// Changed files and when they last changed.
    pending: Vec<(PathBuf, Instant)>,
    quiet: Duration,
    actors_dir: PathBuf,
}

impl LiveEdit {
    /// Applies the changes of files in `actors_dir` (the actor files) and of
    /// the scene being shown, `quiet` after their last change. With
    /// `watcher`, changes come from it (and the folders of scenes loaded
    /// later are watched too); without, only from `FileChanged` events sent otherwise.
    pub fn new(actors_dir: &Path, watcher: Option<FileWatcher>, quiet: Duration) -> Self {
        Self {
            watcher,
            changes: EventReader::default(),
            loaded: EventReader::default(),
            pending: Vec::new(),
            quiet,
            actors_dir: actors_dir.to_path_buf(),
        }
    }

    /// A watcher on the actor files' folder and each of `folders`.
    pub fn watcher(events: &EventManager, actors_dir: &Path, folders: &[&Path]) -> Result<FileWatcher, WatchError> {
        let mut watcher = FileWatcher::new(events.sender())?;
        watcher.watch(actors_dir)?;
        for folder in folders {
            watcher.watch(folder)?;
        }
        Ok(watcher)
    }

    /// Once a frame: notes new changes and applies those that settled.
    pub fn update(&mut self, world: &mut World, actors: AppActors, events: &mut EventManager) {
        let now = Instant::now();
        for change in self.changes.read(events) {
            match self.pending.iter_mut().find(|(path, _)| *path == change.path) {
                Some((_, at)) => *at = now,
                None => self.pending.push((change.path.clone(), now)),
            }
        }
        let loaded: Vec<PathBuf> = self.loaded.read(events).map(|loaded| loaded.path.clone()).collect();
        if let Some(watcher) = &mut self.watcher {
            for path in loaded {
                if let Err(e) = watcher.watch(path.parent().unwrap_or(Path::new("."))) {
                    eprintln!("note: {e}; edits of {} are not followed", path.display());
                }
            }
        }
        let quiet = self.quiet;
        let (settled, waiting) = std::mem::take(&mut self.pending).into_iter().partition(|(_, at)| now - *at >= quiet);
        self.pending = waiting;
        for (path, _) in settled {
            self.apply(&path, world, actors, events);
        }
    }

    fn apply(&self, changed: &Path, world: &mut World, actors: AppActors, events: &mut EventManager) {
        let files = ACTOR_FILES.map(|name| self.actors_dir.join(name));
        let result = if files.iter().any(|file| same_file(file, changed)) {
            reload_actors(&files, world, actors, events)
        } else if world.get::<WaterModel>(actors.water).is_some_and(|m| same_file(m.scene_path(), changed)) {
            restart_scene(world, actors.water, events)
        } else {
            return;
        };
        match result {
            Ok(()) => events.trigger(DataApplied { file: changed.to_path_buf() }),
            Err(message) => events.trigger(DataRejected { message }),
        }
    }
}

/// Whether two paths name one existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Loads the scene file the water shows again.
fn restart_scene(world: &mut World, water: ActorId, events: &mut EventManager) -> Result<(), String> {
    let Some(model) = world.get_mut::<WaterModel>(water) else { return Ok(()) };
    let path = model.scene_path().to_path_buf();
    model.load(&path).map_err(|e| e.to_string())?;
    events.trigger(super::water_game::loaded(water, model));
    Ok(())
}

/// Checks the actor files together in a world of their own (scenes are
/// loaded and validated there, not simulated), then applies them in place.
fn reload_actors(
    files: &[PathBuf; 3],
    world: &mut World,
    actors: AppActors,
    events: &mut EventManager,
) -> Result<(), String> {
    let factory = GameActorFactory::new();
    let mut checked = World::new();
    let mut ids = Vec::new();
    for file in files {
        ids.push(factory.load_file(file, &mut checked).map_err(|e| DataError::from(e).to_string())?);
    }
    let [camera, water, controls] = [ids[0], ids[1], ids[2]];
    let same_shape = same_components::<Camera>(world, actors.camera, &checked, camera)
        && same_components::<WaterModel>(world, actors.water, &checked, water)
        && same_components::<WaterLogic>(world, actors.water, &checked, water)
        && same_components::<WaterRender>(world, actors.water, &checked, water)
        && same_components::<ControlKeys>(world, actors.controls, &checked, controls)
        && same_components::<ViewerKeys>(world, actors.controls, &checked, controls);
    if !same_shape {
        return Err(format!(
            "{}: a component was added or removed; restart the app to use the new actors",
            files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", ")
        ));
    }
    if let Some(settings) = checked.get::<Camera>(camera).map(|c| c.settings().clone()) {
        world.edit::<Camera, _>(actors.camera, |c| c.apply_settings(settings));
    }
    if let Some(settings) = checked.get::<WaterRender>(water).map(|r| r.settings().clone()) {
        world.edit::<WaterRender, _>(actors.water, |r| r.apply_settings(settings));
    }
    if let Some(settings) = checked.get::<WaterLogic>(water).map(|l| l.settings().clone()) {
        world.edit::<WaterLogic, _>(actors.water, |l| l.apply_settings(settings));
    }
    if let Some(keys) = checked.get::<ControlKeys>(controls).copied() {
        world.edit::<ControlKeys, _>(actors.controls, |k| *k = keys);
        events.trigger(keys);
    }
    if let Some(keys) = checked.get::<ViewerKeys>(controls).cloned() {
        world.edit::<ViewerKeys, _>(actors.controls, |k| *k = keys);
    }
    if let Some(model) = checked.get::<WaterModel>(water) {
        let (settings, resolved) = (model.settings().clone(), model.scene_path().to_path_buf());
        let live = world.get_mut::<WaterModel>(actors.water).ok_or("the water actor has no WaterModel")?;
        if live.apply_settings(settings, &resolved).map_err(|e| e.to_string())? {
            events.trigger(super::water_game::loaded(actors.water, live));
        }
    }
    Ok(())
}

/// Whether both actors have a `C`, or neither.
fn same_components<C: Component>(world: &World, live: ActorId, checked: &World, new: ActorId) -> bool {
    world.get::<C>(live).is_some() == checked.get::<C>(new).is_some()
}
