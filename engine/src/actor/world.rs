//! Where live actors and their components are stored.

use std::any::{Any, TypeId};
use std::collections::HashMap;

use slotmap::{SecondaryMap, SlotMap};

use super::{Actor, ActorId, Component};
use crate::event::EventManager;
use crate::input::Key;

/// The live actors and, per component type, a map from actor to component.
///
/// Component types are stored, and updated, in the order in which the world
/// first received a component of that type; within a type, in slot order.
#[derive(Default)]
pub struct World {
    actors: SlotMap<ActorId, Actor>,
    storages: Vec<Storage>,
    /// The name each storage's components are written as.
    names: Vec<&'static str>,
    storage_of: HashMap<TypeId, usize>,
    /// Every key a live component binds.
    keys: Vec<BoundKey>,
}

/// A key bound by a component of a live actor.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundKey {
    pub key: Key,
    pub actor: ActorId,
    /// The component's name as written, and the field that binds the key.
    pub component: &'static str,
    pub field: String,
}

/// The keys `component` (written as `name`) of `actor` binds.
fn bound_keys(actor: ActorId, name: &'static str, component: &dyn Component) -> Vec<BoundKey> {
    let bindings = component.key_bindings().into_iter();
    bindings
        .map(|binding| BoundKey { key: binding.key, actor, component: name, field: binding.field.join(".") })
        .collect()
}

/// The components of one type, by actor.
type Storage = SecondaryMap<ActorId, Box<dyn Component>>;

impl World {
    pub fn new() -> Self {
        Self::default()
    }

    /// Inserts an actor with its components, at most one of each type (the
    /// factory checks that before building), named as written; their key
    /// bindings are registered (the factory checks they are free).
    pub(crate) fn spawn(&mut self, actor: Actor, components: Vec<(&'static str, Box<dyn Component>)>) -> ActorId {
        let id = self.actors.insert(actor);
        for (name, component) in components {
            self.keys.extend(bound_keys(id, name, &*component));
            let type_id = (&*component as &dyn Any).type_id();
            let (storages, names) = (&mut self.storages, &mut self.names);
            let index = *self.storage_of.entry(type_id).or_insert_with(|| {
                storages.push(Storage::new());
                names.push(name);
                storages.len() - 1
            });
            self.storages[index].insert(id, component);
        }
        id
    }

    /// Changes the actor's component of type `C` in place (live editing
    /// applies an edited file so) and registers its key bindings again; the
    /// caller checked them against the others. `None` if there is no such component.
    pub fn edit<C: Component, R>(&mut self, id: ActorId, change: impl FnOnce(&mut C) -> R) -> Option<R> {
        let index = *self.storage_of.get(&TypeId::of::<C>())?;
        let component: &mut dyn Any = &mut **self.storages[index].get_mut(id)?;
        let result = change(component.downcast_mut()?);
        let name = self.names[index];
        self.keys.retain(|bound| !(bound.actor == id && bound.component == name));
        self.keys.extend(bound_keys(id, name, &*self.storages[index][id]));
        Some(result)
    }

    /// Removes the actor and all its components; `None` if it was not live.
    pub fn remove_actor(&mut self, id: ActorId) -> Option<Actor> {
        let actor = self.actors.remove(id)?;
        self.keys.retain(|bound| bound.actor != id);
        for storage in &mut self.storages {
            storage.remove(id);
        }
        Some(actor)
    }

    /// The actor, if it is live.
    pub fn actor(&self, id: ActorId) -> Option<&Actor> {
        self.actors.get(id)
    }

    /// The live binding of `key`, if a component binds it.
    pub fn key_binding(&self, key: Key) -> Option<&BoundKey> {
        self.keys.iter().find(|bound| bound.key == key)
    }

    /// How many actors are live.
    pub fn len(&self) -> usize {
        self.actors.len()
    }

    /// Whether no actor is live.
    pub fn is_empty(&self) -> bool {
        self.actors.is_empty()
    }

    /// The actor's component of type `C`.
    pub fn get<C: Component>(&self, id: ActorId) -> Option<&C> {
        let component: &dyn Any = &**self.storage::<C>()?.get(id)?;
        component.downcast_ref()
    }

    /// The actor's component of type `C`, mutably.
    pub fn get_mut<C: Component>(&mut self, id: ActorId) -> Option<&mut C> {
        let index = *self.storage_of.get(&TypeId::of::<C>())?;
        let component: &mut dyn Any = &mut **self.storages[index].get_mut(id)?;
        component.downcast_mut()
    }

    /// The actor's components of types `A` and `B` (two different types),
    /// both mutably: what a system working on two siblings needs.
    ///
    /// # Panics
    /// If `A` and `B` are the same type.
    pub fn pair_mut<A: Component, B: Component>(&mut self, id: ActorId) -> Option<(&mut A, &mut B)> {
        let (a, b) = (*self.storage_of.get(&TypeId::of::<A>())?, *self.storage_of.get(&TypeId::of::<B>())?);
        assert_ne!(a, b, "pair_mut of one component type");
        let (first, second) = if a < b { (a, b) } else { (b, a) };
        let (low, high) = self.storages.split_at_mut(second);
        let (at_first, at_second) = (low[first].get_mut(id)?, high[0].get_mut(id)?);
        let (component_a, component_b) = if a < b { (at_first, at_second) } else { (at_second, at_first) };
        let component_a: &mut dyn Any = &mut **component_a;
        let component_b: &mut dyn Any = &mut **component_b;
        Some((component_a.downcast_mut()?, component_b.downcast_mut()?))
    }

    /// The actors that have a component of type `C`.
    pub fn actors_with<C: Component>(&self) -> Vec<ActorId> {
        self.storage::<C>().map_or(Vec::new(), |storage| storage.keys().collect())
    }

    /// Every component of type `C`, with its actor.
    pub fn components<C: Component>(&self) -> impl Iterator<Item = (ActorId, &C)> {
        self.storage::<C>().into_iter().flat_map(|storage| {
            storage.iter().filter_map(|(id, component)| {
                let component: &dyn Any = &**component;
                Some((id, component.downcast_ref()?))
            })
        })
    }

    /// Updates every component of every actor once.
    pub fn update(&mut self, dt: f64, events: &mut EventManager) {
        for storage in &mut self.storages {
            for component in storage.values_mut() {
                component.update(dt, events);
            }
        }
    }

    fn storage<C: Component>(&self) -> Option<&Storage> {
        self.storage_of.get(&TypeId::of::<C>()).map(|&index| &self.storages[index])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actor::test_support::{Health, Shield};
    use std::path::PathBuf;

    fn spawn_health(world: &mut World, name: &str, points: i32) -> ActorId {
        let actor = Actor::new(name.into(), PathBuf::from("t.ron"));
        world.spawn(actor, vec![("Health", Box::new(Health { points, ticks: 0 }))])
    }

    #[test]
    fn components_are_reached_by_type() {
        let mut world = World::new();
        let id = spawn_health(&mut world, "a", 5);
        assert_eq!(world.get::<Health>(id).map(|h| h.points), Some(5));
        assert!(world.get::<Shield>(id).is_none());
        world.get_mut::<Health>(id).expect("health").points = 7;
        assert_eq!(world.get::<Health>(id).map(|h| h.points), Some(7));
    }

    #[test]
    fn two_siblings_are_borrowed_mutably_together() {
        let mut world = World::new();
        let actor = Actor::new("knight".into(), PathBuf::from("t.ron"));
        let shield = crate::actor::test_support::shield(2);
        let id = world.spawn(actor, vec![("Health", Box::new(Health { points: 5, ticks: 0 })), ("Shield", shield)]);
        let (health, shield) = world.pair_mut::<Health, Shield>(id).expect("both");
        health.points += shield.protects + 1;
        let (shield, health) = world.pair_mut::<Shield, Health>(id).expect("either order");
        shield.protects = health.points;
        assert_eq!(world.get::<Shield>(id).map(|s| s.protects), Some(6));
        assert_eq!(world.actors_with::<Shield>(), [id]);
        let lone = spawn_health(&mut world, "squire", 1);
        assert!(world.pair_mut::<Health, Shield>(lone).is_none());
    }

    #[test]
    fn an_edited_component_binds_its_new_keys() {
        use crate::actor::test_support::Trigger;
        use crate::input::Key;
        let mut world = World::new();
        let trigger = Trigger { fire: Key::Space, reload: Key::R };
        let id = world.spawn(Actor::new("gun".into(), PathBuf::from("t.ron")), vec![("Trigger", Box::new(trigger))]);
        assert_eq!(world.key_binding(Key::Space).map(|b| b.field.as_str()), Some("fire"));
        assert_eq!(world.edit::<Trigger, _>(id, |t| t.fire = Key::F), Some(()));
        assert!(world.key_binding(Key::Space).is_none(), "the old key is free");
        let bound = world.key_binding(Key::F).expect("the new key is bound");
        assert_eq!((bound.actor, bound.component, bound.field.as_str()), (id, "Trigger", "fire"));
        assert!(world.key_binding(Key::R).is_some(), "the unchanged key stays");
        assert!(world.edit::<Health, _>(id, |_| ()).is_none(), "no such component");
    }

    #[test]
    fn update_reaches_every_component_and_removal_takes_them_away() {
        let mut world = World::new();
        let (a, b) = (spawn_health(&mut world, "a", 1), spawn_health(&mut world, "b", 2));
        world.update(0.1, &mut EventManager::new());
        let ticks: Vec<_> = world.components::<Health>().map(|(id, h)| (id, h.ticks)).collect();
        assert_eq!(ticks, [(a, 1), (b, 1)]);

        assert_eq!(world.remove_actor(a).map(|actor| actor.name().to_owned()), Some("a".into()));
        assert!(world.remove_actor(a).is_none());
        assert!(world.get::<Health>(a).is_none() && world.actor(a).is_none());
        assert_eq!(world.components::<Health>().map(|(id, _)| id).collect::<Vec<_>>(), [b]);
        assert_eq!(world.len(), 1);
    }
}
