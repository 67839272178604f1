//! The sample app's logic: the fluid simulated on the OpenCL device and
//! drawn in the window through the camera actor, driven by events only.

use std::path::{Path, PathBuf};
use std::time::Instant;

use engine::actor::{ActorId, World};
use engine::app::{AppLogic, AppPause, ControlKeys, Flow};
use engine::camera::Camera;
use engine::compute::OpenCLSystem;
use engine::event::{EventManager, EventReader};
use engine::input::{ButtonState, KeyInput};
use engine::render::{AppWindow, BillboardRenderer, Lighting, Particles, RenderError};
use glam::{Mat4, Vec3};
use glium::Surface;

use super::{Capture, FrameStats, SceneInfo, SceneList};
use crate::components::{
    GameActorFactory, GameContext, ViewerCommand, ViewerKeys, WaterLogic, WaterModel, WaterRender, step_fluid,
};
use crate::error::GameError;
use crate::events::{SceneLoaded, SimulationUnstable};
use crate::render::{BACKGROUND, WaterParticles, framing};
use crate::scene::Scene;
use crate::sph::Simulation;

/// Seconds between title updates.
const TITLE_PERIOD: f64 = 0.25;

/// What the app needs before the window opens.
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
}

/// The GL side, made once the window exists.
struct Live {
    // GL objects first: they drop before the window's context.
    renderer: BillboardRenderer,
    /// The boundary particles, uploaded once per scene when first shown.
    walls: BillboardRenderer,
    walls_uploaded: bool,
    /// The packed view read each frame (its allocation reused).
    points: Vec<[f32; 4]>,
}

/// The fluid app: implements the engine's [`AppLogic`]. Its world holds the
/// camera, the water (whose `WaterModel` owns the simulation, stepped by
/// [`step_fluid`] as its `WaterLogic` says) and the controls; it draws what
/// the model holds and follows the logic's events.
pub struct WaterApp {
    setup: AppSetup,
    world: World,
    camera: ActorId,
    water: ActorId,
    controls: ActorId,
    device: String,
    scenes: SceneList,
    live: Option<Live>,
    key_input: EventReader<KeyInput>,
    unstable_reports: EventReader<SimulationUnstable>,
    stats: FrameStats,
    frames_done: u64,
    show_info: bool,
    unstable: Option<String>,
    last_title: Option<Instant>,
    /// Whether the camera's home pose frames the current scene yet.
    framed: bool,
}

impl WaterApp {
    /// Opens the OpenCL device and loads the camera, water and controls
    /// actors (the water's model builds its simulation), before any window.
    pub fn new(setup: AppSetup) -> Result<Self, GameError> {
        let cl = OpenCLSystem::new(setup.device.as_deref())?;
        if let Some(notice) = cl.notice() {
            eprintln!("note: {notice}");
        }
        let device = cl.device().label();
        let factory = GameActorFactory::with_context(GameContext { cl: Some(cl) });
        let mut world = World::new();
        let load = |name: &str, world: &mut World| factory.load_file(&setup.actors_dir.join(name), world);
        let camera = load("camera.ron", &mut world).map_err(engine::data::DataError::from)?;
        let water = load("water.ron", &mut world).map_err(engine::data::DataError::from)?;
        // after the camera: a key bound in both is refused here, in controls.ron
        let controls = load("controls.ron", &mut world).map_err(engine::data::DataError::from)?;
        if let (Some(path), Some(model)) = (&setup.scene, world.get_mut::<WaterModel>(water)) {
            model.load(path)?;
        }
        let scenes = SceneList::in_dir(&setup.scenes_dir);
        Ok(Self {
            setup,
            world,
            camera,
            water,
            controls,
            device,
            scenes,
            live: None,
            key_input: EventReader::default(),
            unstable_reports: EventReader::default(),
            stats: FrameStats::default(),
            frames_done: 0,
            show_info: true,
            unstable: None,
            last_title: None,
            framed: false,
        })
    }

    /// The app's quit, pause and step keys, from controls.ron.
    pub fn control_keys(&self) -> ControlKeys {
        self.world.get::<ControlKeys>(self.controls).copied().unwrap_or_default()
    }

    fn model(&self) -> Option<&WaterModel> {
        self.world.get::<WaterModel>(self.water)
    }

    /// Restarts the fluid on the scene at `path` (or reports why not and keeps the current one).
    fn switch_to(&mut self, path: &Path, events: &mut EventManager) {
        let Some(model) = self.world.get_mut::<WaterModel>(self.water) else { return };
        if let Err(e) = model.load(path) {
            eprintln!("error: {e}");
            return;
        }
        let scene = model.scene();
        let fluid = model.simulation().map_or(0, Simulation::fluid_count);
        eprintln!("{}: {fluid} fluid particles", scene.name);
        events.queue(SceneLoaded { actor: self.water, name: scene.name.clone(), path: path.to_path_buf(), fluid });
        if let Some(live) = &mut self.live {
            live.walls_uploaded = false;
        }
        self.unstable = None;
        self.framed = false;
    }

    fn apply_viewer_keys(&mut self, events: &mut EventManager) {
        let commands: Vec<ViewerCommand> = self
            .key_input
            .read(events)
            .filter(|input| input.state == ButtonState::Pressed)
            .filter_map(|input| self.world.get::<ViewerKeys>(self.controls)?.command(input.key))
            .collect();
        for command in commands {
            match command {
                ViewerCommand::ResetScene => {
                    if let Some(path) = self.model().map(|m| m.scene_path().to_path_buf()) {
                        self.switch_to(&path, events);
                    }
                }
                ViewerCommand::SwitchScene(index) => match self.scenes.get(index).map(Path::to_path_buf) {
                    Some(path) => self.switch_to(&path, events),
                    None => eprintln!("no scene {} in {}", index + 1, self.setup.scenes_dir.display()),
                },
                ViewerCommand::CycleColorField => {
                    if let Some(render) = self.world.get_mut::<WaterRender>(self.water) {
                        render.cycle_color_field();
                    }
                }
                ViewerCommand::ToggleInfo => self.show_info = !self.show_info,
                ViewerCommand::ToggleBoundary => {
                    if let Some(render) = self.world.get_mut::<WaterRender>(self.water) {
                        render.toggle_boundary();
                    }
                }
            }
        }
    }

    /// Runs the steps due this frame (the logic's system); returns the milliseconds spent.
    fn simulate(&mut self, events: &mut EventManager) -> Result<f64, GameError> {
        let started = Instant::now();
        step_fluid(&mut self.world, events)?;
        for report in self.unstable_reports.read(events) {
            eprintln!("{}; Backspace restarts", report.report);
            let cause = report.report.split_once(": ").map_or(report.report.as_str(), |(_, cause)| cause);
            self.unstable = Some(format!("unstable: {cause}"));
        }
        Ok(started.elapsed().as_secs_f64() * 1e3)
    }

    /// Copies the particles device -> host -> GL vertex buffer and draws them into the window
    /// (and the capture target when this frame is saved).
    fn draw(&mut self, window: &AppWindow) -> Result<(), GameError> {
        let settings = self.world.get::<WaterRender>(self.water).map(|r| r.settings().clone()).unwrap_or_default();
        let (Some(live), Some(model)) = (&mut self.live, self.world.get_mut::<WaterModel>(self.water)) else {
            return Ok(());
        };
        let scene = model.scene().clone();
        let Some(sim) = model.simulation_mut() else { return Ok(()) };
        let display = window.display();
        // one device copy of positions and the coloured field, uploaded as it is
        let mut points = std::mem::take(&mut live.points);
        sim.packed_view(WaterParticles::view_field(settings.color_field), &mut points)?;
        let fluid = WaterParticles::packed(points, &scene, &settings);
        live.renderer.upload(display, &fluid.particles())?;
        let radius = fluid.radius;
        live.points = fluid.points;
        let show_walls = settings.show_boundary && !sim.boundary_positions().is_empty();
        if show_walls && !live.walls_uploaded {
            let points: Vec<[f32; 4]> = sim.boundary_positions().iter().map(|p| [p[0], p[1], p[2], 0.5]).collect();
            let walls = Particles { points: &points, value_range: [0.0, 1.0], radius };
            live.walls.upload(display, &walls)?;
            live.walls_uploaded = true;
        }
        let size = window.size();
        if !self.framed {
            frame_scene(&mut self.world, self.camera, &scene, size);
            self.framed = true;
        }
        let Some(live) = &self.live else { return Ok(()) };
        let (view, projection) = camera_matrices(&self.world, self.camera, size);
        let [r, g, b, a] = BACKGROUND;
        let mut target = display.draw();
        target.clear_color_and_depth((r, g, b, a), 1.0);
        let drawn = draw_scene(live, &mut target, view, projection, show_walls);
        target.finish().map_err(RenderError::from)?;
        drawn?;
        if let Some(capture) = &mut self.setup.capture
            && capture.wants(self.frames_done)
        {
            let offscreen = capture.target(display, size)?;
            let mut framebuffer = offscreen.frame(display)?;
            framebuffer.clear_color_and_depth((r, g, b, a), 1.0);
            draw_scene(live, &mut framebuffer, view, projection, show_walls)?;
            capture.save(self.frames_done)?;
        }
        Ok(())
    }

    fn update_title(&mut self, window: &AppWindow, paused: bool) {
        let due = self.last_title.is_none_or(|last| last.elapsed().as_secs_f64() >= TITLE_PERIOD);
        let Some(model) = self.model() else { return };
        if !due {
            return;
        }
        let state = match (&self.unstable, paused) {
            (Some(unstable), _) => unstable.as_str(),
            (None, true) => "paused",
            (None, false) => "",
        };
        let sim = model.simulation();
        let info = SceneInfo {
            scene: &model.scene().name,
            particles: sim.map_or(0, Simulation::fluid_count),
            simulated_seconds: sim.map_or(0.0, Simulation::time),
            device: &self.device,
            state,
        };
        let title = self.stats.title(&info, self.show_info);
        self.last_title = Some(Instant::now());
        window.window().set_title(&title);
    }
}

/// Walls are drawn white-on-the-map under this grey tint.
const WALL_TINT: Vec3 = Vec3::new(0.45, 0.45, 0.5);

/// The fluid, and the walls when they are shown.
fn draw_scene(
    live: &Live,
    surface: &mut impl Surface,
    view: Mat4,
    projection: Mat4,
    show_walls: bool,
) -> Result<(), RenderError> {
    live.renderer.draw(surface, view, projection)?;
    if show_walls {
        live.walls.draw(surface, view, projection)?;
    }
    Ok(())
}

/// Gives the camera a home pose that frames `scene`, unless its actor file
/// keeps its own (`frame_scene: false`).
fn frame_scene(world: &mut World, camera: ActorId, scene: &Scene, (width, height): (u32, u32)) {
    if let Some(camera) = world.get_mut::<Camera>(camera)
        && camera.settings().frame_scene
    {
        let (eye, target) = framing(scene, camera.settings().fov_degrees, width as f32 / height.max(1) as f32);
        camera.set_home(eye, target);
    }
}

/// The camera actor's matrices for a viewport of `size`.
fn camera_matrices(world: &World, camera: ActorId, (width, height): (u32, u32)) -> (Mat4, Mat4) {
    match world.get::<Camera>(camera) {
        Some(camera) => (camera.view_matrix(), camera.projection_matrix(width as f32 / height as f32)),
        None => (Mat4::IDENTITY, Mat4::IDENTITY),
    }
}

impl AppLogic for WaterApp {
    type Error = GameError;

    /// Builds the renderers on the window's context.
    fn start(&mut self, window: &AppWindow, events: &mut EventManager) -> Result<(), GameError> {
        let renderer = BillboardRenderer::new(window.display(), Lighting::default())?;
        let mut walls = BillboardRenderer::new(window.display(), Lighting::default())?;
        walls.set_tint(WALL_TINT);
        if let Some(model) = self.model() {
            let fluid = model.simulation().map_or(0, Simulation::fluid_count);
            let name = &model.scene().name;
            let renderer = window.display().get_opengl_renderer_string();
            eprintln!("{name}: {fluid} fluid particles on {}; drawn by {renderer}", self.device);
            let path = model.scene_path().to_path_buf();
            events.queue(SceneLoaded { actor: self.water, name: name.clone(), path, fluid });
        }
        eprintln!("positions: device -> host -> GL vertex buffer once per frame (no cl_khr_gl_sharing is used)");
        if let Some(capture) = &self.setup.capture {
            std::fs::create_dir_all(capture.dir()).map_err(crate::output::OutputError::at(capture.dir()))?;
        }
        if self.world.get::<WaterLogic>(self.water).is_some_and(WaterLogic::is_paused) {
            events.trigger(AppPause { paused: true });
        }
        self.live = Some(Live { renderer, walls, walls_uploaded: false, points: Vec::new() });
        Ok(())
    }

    fn frame(&mut self, window: &AppWindow, events: &mut EventManager, dt: f64) -> Result<Flow, GameError> {
        self.world.update(dt, events);
        self.apply_viewer_keys(events);
        let simulation_ms = self.simulate(events)?;
        self.draw(window)?;
        self.stats.record(dt, simulation_ms);
        let paused = self.world.get::<WaterLogic>(self.water).is_some_and(WaterLogic::is_paused);
        self.update_title(window, paused);
        self.frames_done += 1;
        let done = self.setup.frames.is_some_and(|frames| self.frames_done >= frames);
        Ok(if done { Flow::Quit } else { Flow::Continue })
    }
}
