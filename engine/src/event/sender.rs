//! Queueing events from other threads (a loader, a file watcher).

use crossbeam_channel::Sender;

use super::Event;
use super::pending::Pending;

/// A cloneable, `Send + Sync` handle that queues events from any thread.
/// They reach the manager's pending FIFO at its next
/// [`update`](super::EventManager::update), which drains them first,
/// after the events queued on the main thread, in send order.
#[derive(Clone)]
pub struct EventSender {
    channel: Sender<Pending>,
}

/// The event manager was dropped; the event was not sent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the event manager is gone")]
pub struct ManagerGone;

impl EventSender {
    pub(crate) fn new(channel: Sender<Pending>) -> Self {
        Self { channel }
    }

    /// Queues the event for the manager's next update.
    pub fn send<T: Event>(&self, event: T) -> Result<(), ManagerGone> {
        self.channel.send(Pending::new(event)).map_err(|_| ManagerGone)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::event::{EventManager, EventReader, UpdateReport};
    use std::time::Duration;

    #[derive(Debug)]
    struct Loaded(u32);

    #[test]
    fn sent_events_are_drained_first_and_follow_main_thread_events_in_send_order() {
        let mut events = EventManager::new();
        let sender = events.sender();
        events.queue(Loaded(0));
        std::thread::spawn(move || {
            for i in 1..=3 {
                sender.send(Loaded(i)).expect("manager alive");
            }
        })
        .join()
        .expect("sender thread");
        events.queue(Loaded(4));

        // The drained events count as pending at once: one delivered, four left.
        assert_eq!(events.update(Duration::ZERO), UpdateReport { delivered: 1, remaining: 4 });
        events.update(Duration::MAX);
        let seen: Vec<u32> = EventReader::<Loaded>::default().read(&events).map(|e| e.0).collect();
        assert_eq!(seen, [0, 4, 1, 2, 3]);
    }

    #[test]
    fn sender_and_manager_cross_threads() {
        fn send_sync<T: Send + Sync>() {}
        fn send<T: Send>() {}
        send_sync::<EventSender>();
        send::<EventManager>();
    }

    #[test]
    fn sending_to_a_dropped_manager_fails() {
        let sender = EventManager::new().sender();
        assert_eq!(sender.send(Loaded(1)), Err(ManagerGone));
    }
}
