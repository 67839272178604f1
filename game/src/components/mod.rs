//! The game's components, as written in actor files: a closed, externally
//! tagged enum ([`GameComponent`]) that the engine's actor factory reads.
//!
//! ```ron
//! Actor(
//!     name: "water",
//!     components: [
//!         WaterModel(scene: "data/scenes/dam_break.ron"),
//!         WaterLogic(substeps_per_frame: 4),
//!         WaterRender(color_field: Speed),
//!     ],
//! )
//! ```

mod frame_pace;
mod stepper;
mod viewer_keys;
mod water_logic;
mod water_model;
mod water_render;

pub use stepper::StepperError;
pub use viewer_keys::{ViewerCommand, ViewerKeys};
pub use water_logic::{WaterLogic, WaterLogicDef, start_fluid_steps, step_fluid};
pub use water_model::{BatchReport, Progress, WaterModel, WaterModelDef};
pub use water_render::{ColorField, WaterRender, WaterRenderDef};

use std::path::Path;

use engine::actor::{ActorFactory, Component, ComponentDefinition, ComponentError, World};
use engine::app::ControlKeys;
use engine::camera::CameraDef;
use engine::compute::OpenCLSystem;
use engine::data::DataError;
use serde::Deserialize;

/// Every component an actor file may name.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub enum GameComponent {
    /// The app's quit, pause and step keys.
    AppControls(ControlKeys),
    ViewerKeys(ViewerKeys),
    Camera(CameraDef),
    WaterModel(WaterModelDef),
    WaterLogic(WaterLogicDef),
    WaterRender(WaterRenderDef),
}

/// The actor factory for the game's actor files.
pub type GameActorFactory = ActorFactory<GameComponent>;

/// What the game's components are built with: the OpenCL device the
/// `WaterModel` simulates on (none when files are only checked).
#[derive(Clone, Default)]
pub struct GameContext {
    pub cl: Option<OpenCLSystem>,
}

/// Builds the actor of an actor file into `world`, as the app would, and
/// reports the first error (`sph check` loads the actor files it is given
/// into one world, so a key bound in two of them is found too).
pub fn check_actor(file: &Path, text: &str, world: &mut World) -> Result<(), DataError> {
    GameActorFactory::new().load_str(file, text, world).map(|_| ()).map_err(DataError::from)
}

impl ComponentDefinition for GameComponent {
    type Context = GameContext;

    fn name(&self) -> &'static str {
        match self {
            Self::AppControls(_) => "AppControls",
            Self::ViewerKeys(_) => "ViewerKeys",
            Self::Camera(_) => "Camera",
            Self::WaterModel(_) => "WaterModel",
            Self::WaterLogic(_) => "WaterLogic",
            Self::WaterRender(_) => "WaterRender",
        }
    }

    fn build(self, context: &GameContext, origin: &Path) -> Result<Box<dyn Component>, ComponentError> {
        Ok(match self {
            Self::AppControls(keys) => Box::new(keys),
            Self::ViewerKeys(keys) => Box::new(keys.build()?),
            Self::Camera(def) => Box::new(def.build()?),
            Self::WaterModel(def) => Box::new(def.build(context, origin)?),
            Self::WaterLogic(def) => Box::new(def.build()?),
            Self::WaterRender(def) => Box::new(def.build()?),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use engine::actor::World;
    use engine::camera::Camera;
    use std::path::Path;

    fn parse(text: &str) -> GameComponent {
        engine::data::parse_ron(Path::new("c.ron"), text).expect("valid component")
    }

    fn build_error(text: &str) -> ComponentError {
        parse(text).build(&GameContext::default(), Path::new("c.ron")).err().expect("invalid component")
    }

    #[test]
    fn definitions_fill_in_their_defaults() {
        assert_eq!(parse("Camera()"), GameComponent::Camera(CameraDef::default()));
        assert_eq!(parse("WaterRender()"), GameComponent::WaterRender(WaterRenderDef::default()));
        let logic = WaterLogicDef { substeps_per_frame: 2, paused: false, frame_wait: Some(0.02), frame_rate: None };
        assert_eq!(parse("WaterLogic(substeps_per_frame: 2)"), GameComponent::WaterLogic(logic));
    }

    #[test]
    fn names_match_the_variants_as_written() {
        for text in ["Camera()", "WaterModel(scene: \"s.ron\")", "WaterLogic(substeps_per_frame: 1)", "WaterRender()"] {
            assert!(text.starts_with(parse(text).name()), "{text}");
        }
    }

    #[test]
    fn validation_names_the_field() {
        assert_eq!(build_error("WaterModel(scene: \" \")").field, "scene");
        let missing = build_error("WaterModel(scene: \"no/such/scene.ron\")");
        assert_eq!(missing.field, "scene");
        assert!(missing.message.starts_with("no/such/scene.ron: cannot read"), "{}", missing.message);
        assert_eq!(build_error("WaterLogic(substeps_per_frame: 0)").field, "substeps_per_frame");
        assert_eq!(build_error("WaterLogic(substeps_per_frame: 1, frame_wait: Some(-0.1))").field, "frame_wait");
        assert_eq!(build_error("WaterLogic(substeps_per_frame: 1, frame_rate: Some(0.0))").field, "frame_rate");
        assert_eq!(build_error("WaterRender(particle_scale: 0.0)").field, "particle_scale");
        assert_eq!(build_error("Camera(near: 2.0, far: 1.0)").field, "far");
    }

    #[test]
    fn an_actor_file_builds_every_component() {
        let mut world = World::new();
        let text = "Actor(name: \"tank\", components: [Camera(), WaterModel(scene: \"data/scenes/hydrostatic_tank.ron\"), \
                    WaterLogic(substeps_per_frame: 3, paused: true, frame_wait: None), WaterRender(color_field: Density)])";
        // the scene is found next to the actor file, wherever the app runs
        let id = GameActorFactory::new().load_str(Path::new("../a.ron"), text, &mut world).expect("valid actor");
        assert!(world.get::<Camera>(id).is_some());
        let model = world.get::<WaterModel>(id).expect("a model");
        assert_eq!(model.scene().name, "hydrostatic_tank");
        assert!(model.simulation().is_none(), "no device in the context: the scene is checked, not simulated");
        assert_eq!(
            world.get::<WaterLogic>(id).map(|l| l.settings().clone()),
            Some(WaterLogicDef { substeps_per_frame: 3, paused: true, frame_wait: None, frame_rate: None })
        );
        assert_eq!(world.get::<WaterRender>(id).map(|r| r.settings().color_field), Some(ColorField::Density));
    }
}
