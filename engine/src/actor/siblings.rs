//! The view of an actor's other components during post-init.

use std::any::Any;

use super::Component;

/// The other components of the actor being assembled.
pub struct Siblings<'a> {
    before: &'a [Box<dyn Component>],
    after: &'a [Box<dyn Component>],
}

impl<'a> Siblings<'a> {
    pub(crate) fn new(before: &'a [Box<dyn Component>], after: &'a [Box<dyn Component>]) -> Self {
        Self { before, after }
    }

    /// The sibling component of type `C`, if the actor has one.
    pub fn get<C: Component>(&self) -> Option<&'a C> {
        self.before.iter().chain(self.after).find_map(|component| {
            let component: &dyn Any = &**component;
            component.downcast_ref()
        })
    }
}
