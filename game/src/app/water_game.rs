//! The sample app as a game of the engine's loop: its world holds the
//! camera, the water (whose `WaterModel` owns the simulation, stepped by
//! [`step_fluid`] as its `WaterLogic` says) and the controls; its logic
//! turns the viewer keys into commands and events, its view
//! ([`WaterView`]) draws.

use std::path::{Path, PathBuf};
use std::time::Duration;

use engine::actor::{ActorCreated, ActorId, World};
use engine::app::{App, AppPause, ControlKeys, Flow, Game};
use engine::compute::OpenCLSystem;
use engine::data::DataError;
use engine::event::{EventManager, EventReader};
use engine::input::{ButtonState, KeyInput};
use engine::render::OpenGLSystem;

use super::live_edit::{ACTOR_FILES, LiveEdit};
use super::{Capture, Recording, SceneList, WaterView};
use crate::components::{
    GameActorFactory, GameContext, ViewerCommand, ViewerKeys, WaterLogic, WaterLogicDef, WaterModel, WaterRender,
    start_fluid_steps, step_fluid,
};
use crate::error::GameError;
use crate::events::{ColorFieldChanged, DataRejected, SceneLoaded, SimulationUnstable, WallsShown};

/// What the app needs before it runs.
pub struct AppSetup {
    /// `data/actors/`: camera.ron, water.ron and controls.ron.
    pub actors_dir: PathBuf,
    /// The scene to start with; `None`: the water actor's.
    pub scene: Option<PathBuf>,
    /// The folder whose sorted scenes keys 1-9 pick.
    pub scenes_dir: PathBuf,
    /// OpenCL device substring.
    pub device: Option<String>,
    /// Quit after this many frames.
    pub frames: Option<u64>,
    pub capture: Option<Capture>,
    /// `sph app --record`: the drawn frames into a movie.
    pub record: Option<Recording>,
    /// Live editing: apply edited actor and scene files once they were
    /// quiet this long (`sph app --watch`: [`QUIET`]); `None`: off.
    pub watch: Option<Duration>,
    /// A particle spacing every scene shown is set to (`sph app --spacing`).
    pub spacing: Option<f64>,
    /// SPH steps per drawn frame in place of the water actor's
    /// `substeps_per_frame` (`sph app --substeps`; a live edit of the actor
    /// file takes over again).
    pub substeps: Option<u32>,
    /// Every frame waits for its steps (`sph app --lockstep`) in place of
    /// the water actor's `frame_wait`.
    pub lockstep: bool,
}

/// The actors the app is made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AppActors {
    pub camera: ActorId,
    pub water: ActorId,
    pub controls: ActorId,
}

/// The fluid app's logic and view.
pub struct WaterGame {
    actors: AppActors,
    scenes: SceneList,
    scenes_dir: PathBuf,
    frames: Option<u64>,
    frames_done: u64,
    key_input: EventReader<KeyInput>,
    live_edit: Option<LiveEdit>,
    view: WaterView,
}

impl WaterGame {
    /// Opens the OpenCL device, loads the camera, water and controls actors
    /// (the water's model builds its simulation) and makes the app, before
    /// any window: the returned app runs in a window or headless.
    pub fn load(setup: AppSetup) -> Result<App<WaterGame>, GameError> {
        let cl = OpenCLSystem::new(setup.device.as_deref())?;
        if let Some(notice) = cl.notice() {
            eprintln!("note: {notice}");
        }
        let device = cl.device().label();
        let factory = GameActorFactory::with_context(GameContext { cl: Some(cl) });
        let mut world = World::new();
        let mut events = EventManager::new();
        log_to_console(&mut events);
        let mut load = |name: &str| {
            let file = setup.actors_dir.join(name);
            let actor = factory.load_file(&file, &mut world).map_err(DataError::from)?;
            let name = world.actor(actor).map(|a| a.name().to_owned()).unwrap_or_default();
            events.queue(ActorCreated { actor, name, file });
            Ok::<_, GameError>(actor)
        };
        // in order: a key bound in two files is refused in the later one
        let [camera, water, controls] = [load(ACTOR_FILES[0])?, load(ACTOR_FILES[1])?, load(ACTOR_FILES[2])?];
        if let Some(model) = world.get_mut::<WaterModel>(water) {
            if let Some(path) = &setup.scene {
                model.load(path)?;
            }
            if setup.spacing.is_some() {
                model.set_spacing(setup.spacing)?;
            }
        }
        if let Some(logic) = world.get_mut::<WaterLogic>(water) {
            let settings = logic.settings().clone();
            // a count from the command line is kept, whatever the frame rate
            let (substeps_per_frame, frame_rate) = match setup.substeps {
                Some(substeps) => (substeps, None),
                None => (settings.substeps_per_frame, settings.frame_rate),
            };
            let frame_wait = if setup.lockstep { None } else { settings.frame_wait };
            logic.apply_settings(WaterLogicDef { substeps_per_frame, frame_wait, frame_rate, ..settings });
        }
        let keys = world.get::<ControlKeys>(controls).copied().unwrap_or_default();
        let live_edit = match setup.watch {
            Some(quiet) => {
                let scene = world.get::<WaterModel>(water).map(|m| m.scene_path().to_path_buf()).unwrap_or_default();
                let scene_dir = scene.parent().unwrap_or(Path::new("."));
                let watcher = LiveEdit::watcher(&events, &setup.actors_dir, &[&setup.scenes_dir, scene_dir])?;
                eprintln!(
                    "watching {} for edits",
                    watcher.folders().iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", ")
                );
                Some(LiveEdit::new(&setup.actors_dir, Some(watcher), quiet))
            }
            None => None,
        };
        let scenes = SceneList::in_dir(&setup.scenes_dir);
        let game = WaterGame {
            actors: AppActors { camera, water, controls },
            scenes: scenes.clone(),
            scenes_dir: setup.scenes_dir,
            frames: setup.frames,
            frames_done: 0,
            key_input: EventReader::default(),
            live_edit,
            view: WaterView::new(camera, water, device, setup.capture, setup.record).with_scenes(scenes),
        };
        Ok(App::new(world, events, keys, game))
    }

    pub fn actors(&self) -> AppActors {
        self.actors
    }

    /// The view, to read what the overlay says.
    pub fn view(&self) -> &WaterView {
        &self.view
    }

    /// Turns this frame's viewer key presses into commands (triggered, for
    /// the view too) and carries out the logic's.
    fn apply_viewer_keys(&mut self, world: &mut World, events: &mut EventManager) {
        let commands: Vec<ViewerCommand> = self
            .key_input
            .read(events)
            .filter(|input| input.state == ButtonState::Pressed)
            .filter_map(|input| world.get::<ViewerKeys>(self.actors.controls)?.command(input.key))
            .collect();
        let water = self.actors.water;
        for command in commands {
            events.trigger(command);
            let render = world.get::<WaterRender>(water).map(|render| render.settings().clone());
            match command {
                ViewerCommand::ResetScene => {
                    if let Some(path) = world.get::<WaterModel>(water).map(|m| m.scene_path().to_path_buf()) {
                        switch_to(world, water, &path, events);
                    }
                }
                ViewerCommand::SwitchScene(index) => match self.scenes.get(index).map(Path::to_path_buf) {
                    Some(path) => switch_to(world, water, &path, events),
                    None => events.trigger(DataRejected {
                        message: format!("no scene {} in {}", index + 1, self.scenes_dir.display()),
                    }),
                },
                ViewerCommand::CycleColorField => {
                    if let Some(render) = render {
                        events.trigger(ColorFieldChanged { actor: water, field: render.color_field.next() });
                    }
                }
                ViewerCommand::ToggleBoundary => {
                    if let Some(render) = render {
                        events.trigger(WallsShown { actor: water, shown: !render.show_boundary });
                    }
                }
                ViewerCommand::ToggleInfo | ViewerCommand::ToggleSceneList => {}
            }
        }
    }
}

/// Restarts the `water` actor's fluid on the scene at `path`, or reports
/// why not and keeps the current one.
fn switch_to(world: &mut World, water: ActorId, path: &Path, events: &mut EventManager) {
    let Some(model) = world.get_mut::<WaterModel>(water) else { return };
    match model.load(path) {
        Ok(()) => events.trigger(loaded(water, model)),
        Err(e) => events.trigger(DataRejected { message: e.to_string() }),
    }
}

pub(super) fn loaded(actor: ActorId, model: &WaterModel) -> SceneLoaded {
    SceneLoaded {
        actor,
        name: model.scene().name.clone(),
        path: model.scene_path().to_path_buf(),
        fluid: model.progress().fluid,
        warning: model.scene().warning.clone(),
    }
}

/// The console's share of the events: what a person running the app from
/// a terminal reads (listeners, called as each event is delivered).
fn log_to_console(events: &mut EventManager) {
    events.add_listener(|created: &ActorCreated| eprintln!("actor {} from {}", created.name, created.file.display()));
    events.add_listener(|loaded: &SceneLoaded| match &loaded.warning {
        Some(warning) => eprintln!("{}: {} fluid particles; warning: {warning}", loaded.name, loaded.fluid),
        None => eprintln!("{}: {} fluid particles", loaded.name, loaded.fluid),
    });
    events.add_listener(|unstable: &SimulationUnstable| eprintln!("{}; the reset key restarts", unstable.report));
    events.add_listener(|rejected: &DataRejected| eprintln!("error: {}", rejected.message));
}

impl Game for WaterGame {
    type Error = GameError;

    fn start(&mut self, world: &mut World, events: &mut EventManager, gl: &OpenGLSystem) -> Result<(), GameError> {
        self.view.start(gl)?;
        if let Some(model) = world.get::<WaterModel>(self.actors.water) {
            events.queue(loaded(self.actors.water, model));
        }
        eprintln!("drawn by {}", gl.renderer());
        eprintln!("positions: device -> host -> GL vertex buffer once per frame (no cl_khr_gl_sharing is used)");
        if world.get::<WaterLogic>(self.actors.water).is_some_and(WaterLogic::is_paused) {
            events.trigger(AppPause { paused: true });
        }
        Ok(())
    }

    fn update(&mut self, world: &mut World, events: &mut EventManager, _dt: f64) -> Result<Flow, GameError> {
        if let Some(live_edit) = &mut self.live_edit {
            live_edit.update(world, self.actors, events);
        }
        self.apply_viewer_keys(world, events);
        step_fluid(world, events)?;
        self.frames_done += 1;
        let done = self.frames.is_some_and(|frames| self.frames_done >= frames);
        Ok(if done { Flow::Quit } else { Flow::Continue })
    }

    fn draw(&mut self, world: &mut World, events: &mut EventManager, gl: &mut OpenGLSystem) -> Result<(), GameError> {
        self.view.apply_events(world, events);
        self.view.prepare(world, events, gl)?;
        // the fluid is on the GPU: the next batch steps while the frame is drawn
        start_fluid_steps(world)?;
        self.view.draw(world, gl)
    }

    fn stop(&mut self) -> Result<(), GameError> {
        self.view.stop()
    }
}
