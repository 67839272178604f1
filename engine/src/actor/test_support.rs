//! Component definitions for the actor module's tests: a `Health` that must
//! be positive, a `Shield` that needs a `Health` sibling at least as
//! strong (post-init) and a `Trigger` that binds two keys.

use serde::Deserialize;

use super::{Component, ComponentDefinition, ComponentError, KeyBinding, Siblings};
use crate::event::EventManager;
use crate::input::Key;

#[derive(Deserialize)]
pub(crate) enum TestComponent {
    Health(HealthDef),
    Shield(ShieldDef),
    Trigger(Trigger),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Trigger {
    pub(crate) fire: Key,
    pub(crate) reload: Key,
}

impl Component for Trigger {
    fn key_bindings(&self) -> Vec<KeyBinding> {
        vec![KeyBinding { field: &["fire"], key: self.fire }, KeyBinding { field: &["reload"], key: self.reload }]
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct HealthDef {
    points: i32,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ShieldDef {
    strength: i32,
}

pub(crate) struct Health {
    pub(crate) points: i32,
    pub(crate) ticks: u32,
}

pub(crate) struct Shield {
    strength: i32,
    pub(crate) protects: i32,
}

impl Component for Health {
    fn update(&mut self, _dt: f64, _events: &mut EventManager) {
        self.ticks += 1;
    }
}

/// A shield of `strength` that protects nothing yet (tests that spawn directly).
pub(crate) fn shield(strength: i32) -> Box<dyn Component> {
    Box::new(Shield { strength, protects: 0 })
}

impl Component for Shield {
    fn post_init(&mut self, siblings: &Siblings) -> Result<(), ComponentError> {
        let health = siblings.get::<Health>().ok_or(ComponentError::new("strength", "a Shield needs a Health"))?;
        if self.strength > health.points {
            return Err(ComponentError::new("strength", format!("exceeds the {} points of the Health", health.points)));
        }
        self.protects = health.points;
        Ok(())
    }
}

impl ComponentDefinition for TestComponent {
    type Context = ();

    fn name(&self) -> &'static str {
        match self {
            Self::Health(_) => "Health",
            Self::Shield(_) => "Shield",
            Self::Trigger(_) => "Trigger",
        }
    }

    fn build(self, _context: &(), _origin: &std::path::Path) -> Result<Box<dyn Component>, ComponentError> {
        Ok(match self {
            Self::Health(HealthDef { points }) if points <= 0 => {
                return Err(ComponentError::new("points", format!("must be > 0 (got {points})")));
            }
            Self::Health(HealthDef { points }) => Box::new(Health { points, ticks: 0 }),
            Self::Shield(ShieldDef { strength }) => Box::new(Shield { strength, protects: 0 }),
            Self::Trigger(trigger) => Box::new(trigger),
        })
    }
}
