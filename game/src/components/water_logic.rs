//! WaterLogic: how many SPH steps each frame runs (a fixed count, or as
//! many as keep a frame rate, [`FramePace`]), and how long a frame waits
//! for them. It follows the app's [`AppPause`] and [`AppStep`]
//! events; the app asks it how many steps are due and runs them on the
//! model's stepping thread, while the window goes on drawing.

use std::time::Duration;

use engine::actor::{ActorId, Component, ComponentError, World};
use engine::app::{AppPause, AppStep};
use engine::event::{EventManager, EventReader};
use serde::Deserialize;

use super::frame_pace::FramePace;
use super::{BatchReport, WaterModel};
use crate::error::GameError;
use crate::events::{FluidStepped, SimulationUnstable};
use crate::sph::SimulationError;

/// `WaterLogic(substeps_per_frame: 4, paused: false, frame_wait: Some(0.02), frame_rate: Some(30.0))`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaterLogicDef {
    /// SPH steps per rendered frame, >= 1 (with `frame_rate`, the count
    /// the first batch takes).
    pub substeps_per_frame: u32,
    /// Start paused (default false).
    #[serde(default)]
    pub paused: bool,
    /// How long a frame waits for its steps, in seconds (default 0.02),
    /// before it draws the fluid as it last was: the steps go on on their
    /// own thread and land in a later frame, so the window stays responsive
    /// on a slow device. `None`: every frame waits for its steps (lockstep,
    /// `sph app --lockstep`).
    #[serde(default = "default_frame_wait")]
    pub frame_wait: Option<f64>,
    /// Frames a second to keep (default None: `substeps_per_frame` steps
    /// every frame). With a rate, each batch's steps are as many as keep
    /// the frames at that rate on this machine, at least one, and never so
    /// many that the fluid runs ahead of real time ([`FramePace`]).
    #[serde(default)]
    pub frame_rate: Option<f64>,
}

fn default_frame_wait() -> Option<f64> {
    Some(0.02)
}

/// The fluid's logic component.
pub struct WaterLogic {
    settings: WaterLogicDef,
    paused: bool,
    /// Single frames asked for while paused, not yet run.
    frames_to_step: u32,
    pauses: EventReader<AppPause>,
    steps: EventReader<AppStep>,
    pace: Option<FramePace>,
}

impl WaterLogicDef {
    /// Validates the data and makes the component.
    pub fn build(self) -> Result<WaterLogic, ComponentError> {
        if self.substeps_per_frame == 0 {
            return Err(ComponentError::new("substeps_per_frame", "must be at least 1 (got 0)"));
        }
        if let Some(wait) = self.frame_wait.filter(|wait| !(wait.is_finite() && *wait >= 0.0)) {
            return Err(ComponentError::new("frame_wait", format!("must be seconds >= 0, or None (got {wait})")));
        }
        if let Some(rate) = self.frame_rate.filter(|rate| !(rate.is_finite() && *rate > 0.0)) {
            return Err(ComponentError::new(
                "frame_rate",
                format!("must be frames a second > 0, or None (got {rate})"),
            ));
        }
        Ok(WaterLogic {
            paused: self.paused,
            pace: self.pace(),
            settings: self,
            frames_to_step: 0,
            pauses: EventReader::default(),
            steps: EventReader::default(),
        })
    }

    fn pace(&self) -> Option<FramePace> {
        self.frame_rate.map(|rate| FramePace::new(rate, self.substeps_per_frame))
    }
}

impl WaterLogic {
    /// The data from the actor file.
    pub fn settings(&self) -> &WaterLogicDef {
        &self.settings
    }

    /// Takes edited settings (live editing): the substeps and the frame
    /// rate apply from the next frame; `paused` is where a run starts, so
    /// the app's pause state stays.
    pub fn apply_settings(&mut self, settings: WaterLogicDef) {
        // an edit elsewhere in the actor files keeps the count learned so far
        if (settings.frame_rate, settings.substeps_per_frame)
            != (self.settings.frame_rate, self.settings.substeps_per_frame)
        {
            self.pace = settings.pace();
        }
        self.settings = settings;
    }

    /// How long a frame waits for its steps; `None`: until they are done.
    pub fn frame_wait(&self) -> Option<Duration> {
        self.settings.frame_wait.map(Duration::from_secs_f64)
    }

    /// Whether the simulation is paused, as of the last update.
    pub fn is_paused(&self) -> bool {
        self.paused
    }

    /// The SPH steps to run this frame: a batch's (`substeps_per_frame`,
    /// or the frame rate's count) while running; while paused, that many
    /// for each [`AppStep`] since the last call, else 0.
    pub fn take_due_steps(&mut self) -> u32 {
        let frames = if self.paused { std::mem::take(&mut self.frames_to_step) } else { 1 };
        frames * self.batch_steps()
    }

    /// The steps of a batch now.
    pub fn batch_steps(&self) -> u32 {
        self.pace.as_ref().map_or(self.settings.substeps_per_frame, FramePace::steps)
    }

    /// A batch came back: `taken` steps that simulated `seconds` in `wall` seconds.
    fn batch_back(&mut self, taken: u64, seconds: f64, wall: f64) {
        if let Some(pace) = &mut self.pace {
            pace.batch(taken, seconds, wall);
        }
    }
}

impl Component for WaterLogic {
    /// Follows the pause state and counts single-frame steps.
    fn update(&mut self, dt: f64, events: &mut EventManager) {
        if let Some(pace) = &mut self.pace {
            pace.frame(dt);
        }
        if let Some(change) = self.pauses.read(events).last() {
            self.paused = change.paused;
        }
        let steps = self.steps.read(events).count() as u32;
        if self.paused {
            self.frames_to_step += steps;
        }
    }
}

/// The logic's step of every actor with a `WaterLogic` and a `WaterModel`
/// (the book's logic update, after the components read their events): the
/// batch away on the model's stepping thread comes back, waited for at most
/// the logic's `frame_wait`; in lockstep (no `frame_wait`) this frame's
/// batch runs now and is waited for. Each batch back sends [`FluidStepped`];
/// a failed watch sends [`SimulationUnstable`] once, and the failed model
/// steps no more until a scene is loaded again.
pub fn step_fluid(world: &mut World, events: &mut EventManager) -> Result<(), GameError> {
    for actor in world.actors_with::<WaterLogic>() {
        let Some((logic, model)) = world.pair_mut::<WaterLogic, WaterModel>(actor) else { continue };
        let wait = logic.frame_wait();
        if wait.is_none() && !model.is_stepping() {
            model.start_steps(logic.take_due_steps() as u64)?;
        }
        let before = model.progress().time;
        if let Some(batch) = model.finish_steps(wait)? {
            logic.batch_back(batch.taken, model.progress().time - before, 1e-3 * batch.milliseconds);
            report(actor, model, batch, events)?;
        }
    }
    Ok(())
}

/// Once the frame's fluid is on the GPU (`WaterRender::prepare`): every
/// model whose logic does not wait for its steps, and whose simulation is
/// back, starts its next batch, which steps while the loop draws this frame,
/// reads input and begins the next.
pub fn start_fluid_steps(world: &mut World) -> Result<(), GameError> {
    for actor in world.actors_with::<WaterLogic>() {
        let Some((logic, model)) = world.pair_mut::<WaterLogic, WaterModel>(actor) else { continue };
        if logic.frame_wait().is_some() && !model.is_stepping() {
            model.start_steps(logic.take_due_steps() as u64)?;
        }
    }
    Ok(())
}

/// Sends what became of a batch that came back.
fn report(actor: ActorId, model: &WaterModel, batch: BatchReport, events: &mut EventManager) -> Result<(), GameError> {
    match batch.outcome {
        Ok(()) => {}
        Err(SimulationError::Unstable(instability)) => {
            events.queue(SimulationUnstable { actor, report: instability.to_string() });
        }
        Err(e) => return Err(e.into()),
    }
    let progress = model.progress();
    let (time, steps, taken, milliseconds) = (progress.time, progress.steps, batch.taken, batch.milliseconds);
    events.queue(FluidStepped { actor, time, steps, taken, milliseconds });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    fn frame(logic: &mut WaterLogic, events: &mut EventManager) -> u32 {
        events.update(Duration::MAX);
        logic.update(0.016, events);
        logic.take_due_steps()
    }

    #[test]
    fn runs_substeps_each_frame_until_paused_then_one_frame_per_step() {
        let mut logic = WaterLogicDef { substeps_per_frame: 3, paused: false, frame_wait: None, frame_rate: None }
            .build()
            .expect("valid logic");
        let mut events = EventManager::new();
        assert_eq!(frame(&mut logic, &mut events), 3);
        events.queue(AppPause { paused: true });
        assert_eq!(frame(&mut logic, &mut events), 0);
        events.queue(AppStep);
        events.queue(AppStep);
        assert_eq!(frame(&mut logic, &mut events), 6);
        assert_eq!(frame(&mut logic, &mut events), 0);
        events.queue(AppPause { paused: false });
        events.queue(AppStep);
        assert_eq!(frame(&mut logic, &mut events), 3, "steps while running add nothing");
    }

    /// A world with one water actor on `scene` (a file), stepped on PoCL
    /// in lockstep (`frame_wait: None`) or waited for `frame_wait`.
    fn water_waiting(scene: &std::path::Path, substeps: u32, frame_wait: &str) -> (World, engine::actor::ActorId) {
        water_logic(scene, &format!("substeps_per_frame: {substeps}, frame_wait: {frame_wait}"))
    }

    /// A world with one water actor on `scene`, its `WaterLogic` of `fields`.
    fn water_logic(scene: &std::path::Path, fields: &str) -> (World, engine::actor::ActorId) {
        let factory = super::super::GameActorFactory::with_context(super::super::GameContext {
            cl: Some(crate::test_device::opencl().clone()),
        });
        let text = format!(
            "Actor(name: \"water\", components: [WaterModel(scene: {:?}), WaterLogic({fields})])",
            scene.display().to_string()
        );
        let mut world = World::new();
        let id = factory.load_str(std::path::Path::new("water.ron"), &text, &mut world).expect("a water actor");
        (world, id)
    }

    fn water(scene: &std::path::Path, substeps: u32) -> (World, engine::actor::ActorId) {
        water_waiting(scene, substeps, "None")
    }

    /// One frame as the app runs it: deliver, update the components, step
    /// the fluid, deliver, (draw,) start the next batch.
    fn app_frame(world: &mut World, events: &mut EventManager) {
        app_frame_after(world, events, 0.016);
    }

    /// [`app_frame`] `dt` seconds after the last one.
    fn app_frame_after(world: &mut World, events: &mut EventManager, dt: f64) {
        events.update(Duration::MAX);
        world.update(dt, events);
        step_fluid(world, events).expect("the step runs");
        events.update(Duration::MAX);
        start_fluid_steps(world).expect("the batch starts");
    }

    #[test]
    fn frames_that_do_not_wait_go_on_while_the_batch_steps_and_it_lands_whole() {
        let (mut world, id) =
            water_waiting(std::path::Path::new("../data/scenes/hydrostatic_tank.ron"), 400, "Some(0.0)");
        let mut events = EventManager::new();
        let mut stepped = events.reader::<FluidStepped>();
        app_frame(&mut world, &mut events);
        let model = world.get::<WaterModel>(id).unwrap();
        assert!(model.is_stepping(), "the first frame drawn, its batch went to the thread");
        assert!(model.simulation().is_none(), "away");
        assert_eq!((model.progress().steps, model.progress().fluid > 0), (0, true), "where it stood");
        let mut frames = 1;
        let report = loop {
            app_frame(&mut world, &mut events);
            frames += 1;
            if let Some(report) = stepped.read(&events).copied().next() {
                break report;
            }
            std::thread::sleep(Duration::from_millis(5));
            assert!(frames < 100_000, "the batch never came back");
        };
        assert!(frames > 2, "frames went on while the 400 steps ran ({frames})");
        assert_eq!((report.steps, report.taken), (400, 400), "one whole batch, none started meanwhile");
        let model = world.get::<WaterModel>(id).unwrap();
        assert!(model.is_stepping(), "the next batch is away");
        assert_eq!(model.progress().time, report.time);
    }

    #[test]
    fn the_logic_steps_its_model_and_says_so() {
        let (mut world, id) = water(std::path::Path::new("../data/scenes/hydrostatic_tank.ron"), 3);
        let mut events = EventManager::new();
        let mut stepped = events.reader::<FluidStepped>();
        app_frame(&mut world, &mut events);
        let report: Vec<FluidStepped> = stepped.read(&events).copied().collect();
        assert_eq!(report.len(), 1);
        assert_eq!((report[0].actor, report[0].steps, report[0].taken), (id, 3, 3));
        let model = world.get::<WaterModel>(id).unwrap();
        assert_eq!(report[0].time, model.simulation().unwrap().time());
        // paused: nothing; one step asked: one frame's substeps
        events.queue(AppPause { paused: true });
        app_frame(&mut world, &mut events);
        app_frame(&mut world, &mut events);
        assert_eq!(stepped.read(&events).count(), 0);
        events.queue(AppStep);
        app_frame(&mut world, &mut events);
        assert_eq!(stepped.read(&events).map(|s| s.steps).collect::<Vec<_>>(), [6]);
    }

    #[test]
    fn an_unstable_fluid_is_reported_once_and_steps_no_more() {
        // two blocks meeting head-on at 5 m/s each with a fixed step too long
        // for it: the watch fails within a few steps (as in sph::step_tests)
        let dir = std::env::temp_dir().join(format!("sph-logic-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("collision.ron");
        std::fs::write(
            &path,
            r#"Scene(
                name: "collision", dimensions: 2,
                domain: (min: (0.0, 0.0, 0.0), max: (2.0, 1.5, 0.0)), spacing: 0.05,
                fluid: [(min: (0.2, 0.2, 0.0), max: (0.7, 0.7, 0.0), velocity: Uniform(5.0, 0.0, 0.0)),
                        (min: (0.8, 0.2, 0.0), max: (1.3, 0.7, 0.0), velocity: Uniform(-5.0, 0.0, 0.0))],
                physics: (gravity: (0.0, 0.0, 0.0), smoothing_length: Spacings(1.5), kernel: Wendland,
                          equation_of_state: Tait(speed_of_sound: 44.3, clamp_negative: true),
                          viscosity: Artificial(alpha: 0.02), walls: Reflect(restitution: 0.5),
                          time_step: Fixed(0.004), max_compression: 0.2),
            )"#,
        )
        .unwrap();
        let (mut world, id) = water(&path, 10);
        let mut events = EventManager::new();
        let (mut unstable, mut stepped) = (events.reader::<SimulationUnstable>(), events.reader::<FluidStepped>());
        let mut reports = Vec::new();
        for _ in 0..10 {
            app_frame(&mut world, &mut events);
            reports.extend(unstable.read(&events).cloned());
            stepped.read(&events).count();
        }
        assert_eq!(reports.len(), 1, "reported once: {reports:?}");
        assert_eq!(reports[0].actor, id);
        assert!(reports[0].report.starts_with("unstable at step"), "{}", reports[0].report);
        app_frame(&mut world, &mut events);
        assert_eq!(stepped.read(&events).count(), 0, "a failed model steps no more");
        // loading the scene again starts it over
        world.get_mut::<WaterModel>(id).unwrap().load(&path).unwrap();
        app_frame(&mut world, &mut events);
        assert_eq!(stepped.read(&events).count(), 1);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn with_a_frame_rate_batches_grow_while_frames_come_fast_and_shrink_to_one_step_when_slow() {
        // a rate of 2 fps, so that this machine's real batches fit the frames the test makes up
        let scene = std::path::Path::new("../data/scenes/hydrostatic_tank.ron");
        let (mut world, id) = water_logic(scene, "substeps_per_frame: 4, frame_wait: None, frame_rate: Some(2.0)");
        let mut events = EventManager::new();
        let mut stepped = events.reader::<FluidStepped>();
        let batch = |world: &World| world.get::<WaterLogic>(id).unwrap().batch_steps();
        // 10 frames a second: more steps a batch, each back within 0.1 s, and
        // no more than 0.1 s of fluid
        let mut taken = Vec::new();
        for _ in 0..30 {
            app_frame_after(&mut world, &mut events, 0.1);
            taken.extend(stepped.read(&events).map(|s| (s.taken, s.milliseconds)));
        }
        assert_eq!(taken.first().map(|t| t.0), Some(4), "the first batch takes substeps_per_frame: {taken:?}");
        assert!(taken.last().map(|t| t.0) > Some(4), "grew: {taken:?}");
        let model = world.get::<WaterModel>(id).unwrap();
        let step = model.progress().time / model.progress().steps as f64;
        assert!(batch(&world) as f64 * step <= 0.1 + 1e-12, "{} steps of {step} s", batch(&world));
        // half a frame a second: one step a batch, the least
        for _ in 0..40 {
            app_frame_after(&mut world, &mut events, 2.0);
        }
        assert_eq!(batch(&world), 1);
    }

    #[test]
    fn can_start_paused() {
        let mut logic = WaterLogicDef { substeps_per_frame: 2, paused: true, frame_wait: None, frame_rate: None }
            .build()
            .expect("valid logic");
        assert!(logic.is_paused());
        assert_eq!(frame(&mut logic, &mut EventManager::new()), 0);
    }
}
