//! Actor files -> actors: deserialize, build (init), post-init, insert.

use std::marker::PhantomData;
use std::path::Path;

use serde::Deserialize;

use super::{Actor, ActorError, ActorErrorKind, ActorId, ComponentDefinition, ComponentError, Siblings, World};
use crate::data::{self, DataError};

/// An actor file, as written:
///
/// ```ron
/// Actor(
///     name: "camera",
///     components: [
///         Camera(position: (0.0, 1.0, 3.0), target: (0.0, 0.5, 0.0), fov_degrees: 60.0),
///     ],
/// )
/// ```
#[derive(Deserialize)]
#[serde(rename = "Actor", deny_unknown_fields)]
struct ActorFile<D> {
    name: String,
    components: Vec<D>,
}

/// Makes actors from RON files whose components are `D`s, the game's enum
/// of component definitions, built with the systems in `D::Context`.
pub struct ActorFactory<D: ComponentDefinition> {
    context: D::Context,
    _definitions: PhantomData<fn() -> D>,
}

impl<D: ComponentDefinition> Default for ActorFactory<D>
where
    D::Context: Default,
{
    fn default() -> Self {
        Self::new()
    }
}

impl<D: ComponentDefinition> ActorFactory<D>
where
    D::Context: Default,
{
    /// A factory with the default context (no systems: what checking files needs).
    pub fn new() -> Self {
        Self::with_context(D::Context::default())
    }
}

impl<D: ComponentDefinition> ActorFactory<D> {
    /// A factory whose components are built with `context`.
    pub fn with_context(context: D::Context) -> Self {
        Self { context, _definitions: PhantomData }
    }

    pub fn context(&self) -> &D::Context {
        &self.context
    }

    /// Reads the actor file and inserts its actor into `world`.
    pub fn load_file(&self, path: &Path, world: &mut World) -> Result<ActorId, ActorError> {
        let text = data::read_text(path).map_err(|e| from_data(e, ActorErrorKind::Read))?;
        self.load_str(path, &text, world)
    }

    /// Makes an actor from RON text (`file` names it in errors and becomes
    /// the actor's source) and inserts it into `world`. Every component is
    /// built, then post-initialised with a view of its siblings; on any
    /// failure nothing is inserted.
    pub fn load_str(&self, file: &Path, text: &str, world: &mut World) -> Result<ActorId, ActorError> {
        let error = |location, kind| ActorError::new(file, Some(location), kind);
        let ActorFile { name, components: definitions } =
            data::parse_ron::<ActorFile<D>>(file, text).map_err(|e| from_data(e, ActorErrorKind::Parse))?;
        if name.trim().is_empty() {
            return Err(error(data::locate_field(text, "Actor", "name"), ActorErrorKind::EmptyName));
        }
        if definitions.is_empty() {
            let kind = ActorErrorKind::NoComponents { actor: name };
            return Err(error(data::locate_field(text, "Actor", "components"), kind));
        }

        let names: Vec<&'static str> = definitions.iter().map(D::name).collect();
        if let Some(component) = names.iter().enumerate().find_map(|(i, n)| names[..i].contains(n).then_some(*n)) {
            let location = data::locate_struct(text, component, 1)
                .unwrap_or_else(|| data::locate_field(text, "Actor", "components"));
            return Err(error(location, ActorErrorKind::DuplicateComponent { actor: name, component }));
        }

        let invalid = |component: &'static str, e: ComponentError| {
            let kind =
                ActorErrorKind::InvalidComponent { actor: name.clone(), component, field: e.field, message: e.message };
            error(data::locate_field(text, component, e.field), kind)
        };
        let mut components = Vec::with_capacity(definitions.len());
        for (definition, &component) in definitions.into_iter().zip(&names) {
            components.push(definition.build(&self.context, file).map_err(|e| invalid(component, e))?);
        }
        for (i, &component) in names.iter().enumerate() {
            let (before, rest) = components.split_at_mut(i);
            if let [this, after @ ..] = rest {
                this.post_init(&Siblings::new(before, after)).map_err(|e| invalid(component, e))?;
            }
        }

        check_keys(file, text, &name, &names, &components, world)?;
        let named = names.into_iter().zip(components).collect();
        Ok(world.spawn(Actor::new(name, file.to_path_buf()), named))
    }
}

/// Every key has one meaning: none of the new actor's components binds a key
/// another of them, or a component of a live actor, already binds.
fn check_keys(
    file: &Path,
    text: &str,
    actor: &str,
    names: &[&'static str],
    components: &[Box<dyn super::Component>],
    world: &World,
) -> Result<(), ActorError> {
    let mut claimed: Vec<(crate::input::Key, String)> = Vec::new();
    for (component, &name) in components.iter().zip(names) {
        for binding in component.key_bindings() {
            let field = binding.field.join(".");
            let live = world.key_binding(binding.key).map(|bound| {
                let owner = world.actor(bound.actor).expect("bindings are of live actors");
                format!(
                    "{} {} of actor `{}` ({})",
                    bound.component,
                    bound.field,
                    owner.name(),
                    owner.source().display()
                )
            });
            let here = || claimed.iter().find(|(key, _)| *key == binding.key).map(|(_, other)| other.clone());
            if let Some(other) = live.or_else(here) {
                let kind = ActorErrorKind::KeyBoundTwice {
                    actor: actor.to_string(),
                    component: name,
                    field,
                    key: binding.key,
                    other,
                };
                return Err(ActorError::new(file, Some(data::locate_in(text, name, binding.field)), kind));
            }
            claimed.push((binding.key, format!("{name} {field} of this actor")));
        }
    }
    Ok(())
}

fn from_data(error: DataError, kind: fn(String) -> ActorErrorKind) -> ActorError {
    ActorError::new(error.file, error.location, kind(error.message))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actor::test_support::{Health, Shield, TestComponent};
    use crate::data::Location;

    fn load(text: &str, world: &mut World) -> Result<ActorId, ActorError> {
        ActorFactory::<TestComponent>::new().load_str(Path::new("t.ron"), text, world)
    }

    fn error(text: &str) -> ActorError {
        let mut world = World::new();
        let error = load(text, &mut world).expect_err("the actor should fail to load");
        assert!(world.is_empty(), "a failed actor inserts nothing");
        error
    }

    #[test]
    fn builds_components_and_lets_them_see_their_siblings() {
        let mut world = World::new();
        let text = "Actor(name: \"knight\", components: [Shield(strength: 3), Health(points: 10)])";
        let id = load(text, &mut world).expect("valid actor");
        let actor = world.actor(id).expect("live actor");
        assert_eq!((actor.name(), actor.source()), ("knight", Path::new("t.ron")));
        assert_eq!(world.get::<Health>(id).map(|h| h.points), Some(10));
        assert_eq!(world.get::<Shield>(id).map(|s| s.protects), Some(10));
    }

    #[test]
    fn build_failure_names_actor_component_and_field_with_its_position() {
        let e = error("Actor(\n  name: \"knight\",\n  components: [\n    Health(\n      points: -1)])");
        assert_eq!(e.location(), Some(Location { line: 5, col: 7 }));
        assert_eq!(e.to_string(), "t.ron:5:7: actor `knight`: component Health: points: must be > 0 (got -1)");
    }

    #[test]
    fn a_key_bound_twice_fails_the_actor_that_binds_it_second() {
        // twice in one component
        let e = error("Actor(name: \"gun\",\n components: [Trigger(fire: Space,\n  reload: Space)])");
        assert_eq!(e.location(), Some(Location { line: 3, col: 3 }));
        assert!(
            e.to_string().ends_with("component Trigger: reload: Space is already bound by Trigger fire of this actor"),
            "{e}"
        );
        // by a live actor: the second file is refused, naming the first
        let mut world = World::new();
        let factory = ActorFactory::<TestComponent>::new();
        let first = factory
            .load_str(
                Path::new("a.ron"),
                "Actor(name: \"a\", components: [Trigger(fire: Space, reload: R)])",
                &mut world,
            )
            .expect("free keys");
        let text = "Actor(name: \"b\", components: [\n  Trigger(reload: F,\n    fire: R)])";
        let e = factory.load_str(Path::new("b.ron"), text, &mut world).expect_err("R is bound");
        assert_eq!(e.location(), Some(Location { line: 3, col: 5 }));
        assert!(e.to_string().starts_with("b.ron:3:5: actor `b`: component Trigger: fire: R is already bound"), "{e}");
        assert!(e.to_string().contains("Trigger reload of actor `a` (a.ron)"), "{e}");
        assert_eq!(world.len(), 1);
        // once the first actor is gone its keys are free
        world.remove_actor(first);
        factory.load_str(Path::new("b.ron"), text, &mut world).expect("R is free again");
    }

    #[test]
    fn post_init_failure_fails_the_actor() {
        let e = error("Actor(name: \"knight\",\n components: [Shield(strength: 3)])");
        assert!(matches!(e.kind(), ActorErrorKind::InvalidComponent { component: "Shield", field: "strength", .. }));
        assert_eq!(e.location(), Some(Location { line: 2, col: 22 }));
    }

    #[test]
    fn duplicate_component_points_at_the_second_one() {
        let e = error("Actor(name: \"knight\", components: [\n Health(points: 1),\n Health(points: 2),\n])");
        assert_eq!(e.kind(), &ActorErrorKind::DuplicateComponent { actor: "knight".into(), component: "Health" });
        assert_eq!(e.location(), Some(Location { line: 3, col: 2 }));
    }

    #[test]
    fn empty_name_and_empty_component_list_are_rejected() {
        let e = error("Actor(\n  name: \" \",\n  components: [Health(points: 1)])");
        assert_eq!((e.kind(), e.location()), (&ActorErrorKind::EmptyName, Some(Location { line: 2, col: 3 })));
        let e = error("Actor(name: \"ghost\", components: [])");
        assert_eq!(e.kind(), &ActorErrorKind::NoComponents { actor: "ghost".into() });
        assert_eq!(e.location(), Some(Location { line: 1, col: 22 }));
    }

    #[test]
    fn ron_errors_keep_rons_message_and_position() {
        let e = error("Actor(name: \"knight\", components: [\n  Helth(points: 1)])");
        assert_eq!(e.location(), Some(Location { line: 2, col: 3 }));
        let ActorErrorKind::Parse(message) = e.kind() else { panic!("expected a parse error, got {e:?}") };
        assert!(message.contains("Helth") && message.contains("Health") && message.contains("Shield"), "{message}");
    }

    #[test]
    fn converts_to_a_data_error_with_the_same_text() {
        let e = error("Actor(name: \"\", components: [Health(points: 1)])");
        let text = e.to_string();
        assert_eq!(DataError::from(e).to_string(), text);
    }

    #[test]
    fn unreadable_file_is_a_read_error_without_position() {
        let factory = ActorFactory::<TestComponent>::new();
        let e = factory.load_file(Path::new("/nonexistent/a.ron"), &mut World::new()).expect_err("no such file");
        assert!(matches!(e.kind(), ActorErrorKind::Read(_)) && e.location().is_none(), "{e:?}");
        assert!(e.to_string().starts_with("/nonexistent/a.ron: cannot read"), "{e}");
    }
}
