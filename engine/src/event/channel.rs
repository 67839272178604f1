//! One channel per event type (delivered queue plus listeners), and the
//! `TypeId`-keyed map that holds them; the only place that downcasts.

use std::any::{Any, TypeId};
use std::collections::HashMap;

use super::Event;
use super::listener::{ListenerId, Listeners};
use super::queue::DeliveredQueue;

/// Everything the manager keeps for one event type.
pub(crate) struct Channel<T> {
    pub(crate) delivered: DeliveredQueue<T>,
    pub(crate) listeners: Listeners<T>,
}

impl<T> Default for Channel<T> {
    fn default() -> Self {
        Self { delivered: DeliveredQueue::default(), listeners: Listeners::default() }
    }
}

impl<T> Channel<T> {
    /// Calls the listeners, then makes the event visible to readers.
    pub(crate) fn deliver(&mut self, event: T) {
        self.listeners.notify(&event);
        self.delivered.push(event);
    }
}

/// The type-independent face of a [`Channel`].
trait AnyChannel: Any + Send {
    fn swap_buffers(&mut self);
    fn remove_listener(&mut self, id: ListenerId) -> bool;
}

impl<T: Event> AnyChannel for Channel<T> {
    fn swap_buffers(&mut self) {
        self.delivered.swap();
    }

    fn remove_listener(&mut self, id: ListenerId) -> bool {
        self.listeners.remove(id)
    }
}

/// The channels of every event type seen so far, keyed by `TypeId`.
#[derive(Default)]
pub(crate) struct Channels {
    by_type: HashMap<TypeId, Box<dyn AnyChannel>>,
}

impl Channels {
    pub(crate) fn get<T: Event>(&self) -> Option<&Channel<T>> {
        let channel: &dyn Any = self.by_type.get(&TypeId::of::<T>())?.as_ref();
        channel.downcast_ref()
    }

    pub(crate) fn get_or_insert<T: Event>(&mut self) -> &mut Channel<T> {
        let channel: &mut dyn Any =
            self.by_type.entry(TypeId::of::<T>()).or_insert_with(|| Box::new(Channel::<T>::default())).as_mut();
        channel.downcast_mut().expect("channels are keyed by the TypeId of their event type")
    }

    pub(crate) fn swap_buffers(&mut self) {
        for channel in self.by_type.values_mut() {
            channel.swap_buffers();
        }
    }

    pub(crate) fn remove_listener(&mut self, event_type: TypeId, id: ListenerId) -> bool {
        self.by_type.get_mut(&event_type).is_some_and(|channel| channel.remove_listener(id))
    }
}
