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
use crate::components::{GameActorFactory, ViewerCommand, ViewerKeys, WaterLogic, WaterModel, WaterRender};
use crate::error::GameError;
use crate::render::{BACKGROUND, WaterParticles, framing};
use crate::scene::{Scene, load_scene};
use crate::sph::{Simulation, SimulationError};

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

/// The live state, made once the window exists.
struct Live {
    // GL objects first: they drop before the window's context.
    renderer: BillboardRenderer,
    /// The boundary particles, uploaded once per scene when first shown.
    walls: BillboardRenderer,
    walls_uploaded: bool,
    sim: Simulation,
    cl: OpenCLSystem,
    /// The packed view read each frame (its allocation reused).
    points: Vec<[f32; 4]>,
}

/// The fluid app: implements the engine's [`AppLogic`].
pub struct WaterApp {
    setup: AppSetup,
    world: World,
    camera: ActorId,
    water: ActorId,
    controls: ActorId,
    scene_path: PathBuf,
    scene: Scene,
    scenes: SceneList,
    live: Option<Live>,
    key_input: EventReader<KeyInput>,
    stats: FrameStats,
    frames_done: u64,
    show_info: bool,
    unstable: Option<String>,
    last_title: Option<Instant>,
    /// Whether the camera's home pose frames the current scene yet.
    framed: bool,
}

impl WaterApp {
    /// Loads the camera and water actors and the scene (cheap checks, before any window or device).
    pub fn new(setup: AppSetup) -> Result<Self, GameError> {
        let factory = GameActorFactory::new();
        let mut world = World::new();
        let load = |name: &str, world: &mut World| factory.load_file(&setup.actors_dir.join(name), world);
        let camera = load("camera.ron", &mut world).map_err(engine::data::DataError::from)?;
        let water = load("water.ron", &mut world).map_err(engine::data::DataError::from)?;
        // after the camera: a key bound in both is refused here, in controls.ron
        let controls = load("controls.ron", &mut world).map_err(engine::data::DataError::from)?;
        let scene_path = match &setup.scene {
            Some(path) => path.clone(),
            None => world.get::<WaterModel>(water).map(|model| model.scene().to_path_buf()).unwrap_or_default(),
        };
        let scene = load_scene(&scene_path)?;
        let scenes = SceneList::in_dir(&setup.scenes_dir);
        Ok(Self {
            setup,
            world,
            camera,
            water,
            controls,
            scene_path,
            scene,
            scenes,
            live: None,
            key_input: EventReader::default(),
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

    /// Restarts the simulation on the scene at `path` (or reports why not and keeps the current one).
    fn switch_to(&mut self, path: &Path) -> Result<(), GameError> {
        let scene = match load_scene(path) {
            Ok(scene) => scene,
            Err(e) => {
                eprintln!("error: {e}");
                return Ok(());
            }
        };
        if let Some(live) = &mut self.live {
            live.sim = Simulation::new(&live.cl, &scene)?;
            live.walls_uploaded = false;
            eprintln!("{}: {} fluid particles", scene.name, live.sim.fluid_count());
        }
        self.scene = scene;
        self.scene_path = path.to_path_buf();
        self.unstable = None;
        self.framed = false;
        Ok(())
    }

    fn apply_viewer_keys(&mut self, events: &EventManager) -> Result<(), GameError> {
        let commands: Vec<ViewerCommand> = self
            .key_input
            .read(events)
            .filter(|input| input.state == ButtonState::Pressed)
            .filter_map(|input| self.world.get::<ViewerKeys>(self.controls)?.command(input.key))
            .collect();
        for command in commands {
            match command {
                ViewerCommand::ResetScene => self.switch_to(&self.scene_path.clone())?,
                ViewerCommand::SwitchScene(index) => match self.scenes.get(index).map(Path::to_path_buf) {
                    Some(path) => self.switch_to(&path)?,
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
        Ok(())
    }

    /// Runs the steps due this frame; returns the milliseconds spent.
    fn simulate(&mut self) -> Result<f64, GameError> {
        let due = self.world.get_mut::<WaterLogic>(self.water).map_or(0, WaterLogic::take_due_steps);
        let Some(live) = &mut self.live else { return Ok(0.0) };
        let started = Instant::now();
        if self.unstable.is_none() {
            // the frame's steps as one batch on the device
            match live.sim.advance(due as u64, f64::INFINITY) {
                Ok(()) => {}
                Err(SimulationError::Unstable(instability)) => {
                    eprintln!("{instability}; Backspace restarts");
                    self.unstable = Some(format!("unstable: {}", instability.cause));
                }
                Err(e) => return Err(e.into()),
            }
        }
        Ok(started.elapsed().as_secs_f64() * 1e3)
    }

    /// Copies the particles device -> host -> GL vertex buffer and draws them into the window
    /// (and the capture target when this frame is saved).
    fn draw(&mut self, window: &AppWindow) -> Result<(), GameError> {
        let Some(live) = &mut self.live else { return Ok(()) };
        let display = window.display();
        let settings = self.world.get::<WaterRender>(self.water).map(|r| r.settings().clone()).unwrap_or_default();
        // one device copy of positions and the coloured field, uploaded as it is
        let mut points = std::mem::take(&mut live.points);
        live.sim.packed_view(WaterParticles::view_field(settings.color_field), &mut points)?;
        let fluid = WaterParticles::packed(points, &self.scene, &settings);
        live.renderer.upload(display, &fluid.particles())?;
        let radius = fluid.radius;
        live.points = fluid.points;
        let show_walls = settings.show_boundary && !live.sim.boundary_positions().is_empty();
        if show_walls && !live.walls_uploaded {
            let points: Vec<[f32; 4]> = live.sim.boundary_positions().iter().map(|p| [p[0], p[1], p[2], 0.5]).collect();
            let walls = Particles { points: &points, value_range: [0.0, 1.0], radius };
            live.walls.upload(display, &walls)?;
            live.walls_uploaded = true;
        }
        let size = window.size();
        if !self.framed {
            frame_scene(&mut self.world, self.camera, &self.scene, size);
            self.framed = true;
        }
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
        let Some(live) = &self.live else { return };
        if !due {
            return;
        }
        self.last_title = Some(Instant::now());
        let device = live.cl.device().label();
        let state = match (&self.unstable, paused) {
            (Some(unstable), _) => unstable.as_str(),
            (None, true) => "paused",
            (None, false) => "",
        };
        let info = SceneInfo {
            scene: &self.scene.name,
            particles: live.sim.fluid_count(),
            simulated_seconds: live.sim.time(),
            device: &device,
            state,
        };
        window.window().set_title(&self.stats.title(&info, self.show_info));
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

    /// Chooses the device, builds the simulation and the renderer on the window's context.
    fn start(&mut self, window: &AppWindow, events: &mut EventManager) -> Result<(), GameError> {
        let cl = OpenCLSystem::new(self.setup.device.as_deref())?;
        if let Some(notice) = cl.notice() {
            eprintln!("note: {notice}");
        }
        let sim = Simulation::new(&cl, &self.scene)?;
        let renderer = BillboardRenderer::new(window.display(), Lighting::default())?;
        let mut walls = BillboardRenderer::new(window.display(), Lighting::default())?;
        walls.set_tint(WALL_TINT);
        eprintln!(
            "{}: {} fluid particles on {}; drawn by {}",
            self.scene.name,
            sim.fluid_count(),
            cl.device().label(),
            window.display().get_opengl_renderer_string()
        );
        let sharing = if cl.device().has_extension("cl_khr_gl_sharing") { "available but not used" } else { "absent" };
        eprintln!("positions: device -> host -> GL vertex buffer once per frame (cl_khr_gl_sharing {sharing})");
        if let Some(capture) = &self.setup.capture {
            std::fs::create_dir_all(capture.dir()).map_err(crate::output::OutputError::at(capture.dir()))?;
        }
        if self.world.get::<WaterLogic>(self.water).is_some_and(WaterLogic::is_paused) {
            events.trigger(AppPause { paused: true });
        }
        self.live = Some(Live { renderer, walls, walls_uploaded: false, sim, cl, points: Vec::new() });
        Ok(())
    }

    fn frame(&mut self, window: &AppWindow, events: &mut EventManager, dt: f64) -> Result<Flow, GameError> {
        self.world.update(dt, events);
        self.apply_viewer_keys(events)?;
        let simulation_ms = self.simulate()?;
        self.draw(window)?;
        self.stats.record(dt, simulation_ms);
        let paused = self.world.get::<WaterLogic>(self.water).is_some_and(WaterLogic::is_paused);
        self.update_title(window, paused);
        self.frames_done += 1;
        let done = self.setup.frames.is_some_and(|frames| self.frames_done >= frames);
        Ok(if done { Flow::Quit } else { Flow::Continue })
    }
}
