//! Listener callbacks of one event type (the book's delegates).

use slotmap::new_key_type;

new_key_type! {
    /// Names a listener added with [`EventManager::add_listener`](super::EventManager::add_listener),
    /// so it can be removed again.
    pub struct ListenerId;
}

type Callback<T> = Box<dyn FnMut(&T) + Send>;

/// The listeners of one event type, in the order they were added.
pub(crate) struct Listeners<T> {
    callbacks: Vec<(ListenerId, Callback<T>)>,
}

impl<T> Default for Listeners<T> {
    fn default() -> Self {
        Self { callbacks: Vec::new() }
    }
}

impl<T> Listeners<T> {
    pub(crate) fn add(&mut self, id: ListenerId, callback: Callback<T>) {
        self.callbacks.push((id, callback));
    }

    /// Removes the listener; false when it is not one of these.
    pub(crate) fn remove(&mut self, id: ListenerId) -> bool {
        let before = self.callbacks.len();
        self.callbacks.retain(|(listener, _)| *listener != id);
        self.callbacks.len() < before
    }

    /// Calls every listener with the event, in the order they were added.
    pub(crate) fn notify(&mut self, event: &T) {
        for (_, callback) in &mut self.callbacks {
            callback(event);
        }
    }
}
