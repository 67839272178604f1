//! The event manager: queue, trigger, abort, and budgeted delivery.

use std::any::TypeId;
use std::collections::VecDeque;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender};
use slotmap::SlotMap;

use super::channel::Channels;
use super::listener::ListenerId;
use super::pending::Pending;
use super::queue::DeliveredQueue;
use super::{Event, EventReader, EventSender};

/// Owns every event queue of an app; see the [module docs](super) for the
/// ordering guarantees.
pub struct EventManager {
    channels: Channels,
    /// Queued, not yet delivered events of every type, in queue order.
    pending: VecDeque<Pending>,
    /// The event type of each listener, to find it again on removal.
    listeners: SlotMap<ListenerId, TypeId>,
    from_threads: Receiver<Pending>,
    to_self: Sender<Pending>,
}

/// What one [`EventManager::update`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UpdateReport {
    /// Events delivered by this update.
    pub delivered: usize,
    /// Events still pending, to be delivered by later updates.
    pub remaining: usize,
}

impl Default for EventManager {
    fn default() -> Self {
        Self::new()
    }
}

impl EventManager {
    /// An empty manager.
    pub fn new() -> Self {
        let (to_self, from_threads) = crossbeam_channel::unbounded();
        Self {
            channels: Channels::default(),
            pending: VecDeque::new(),
            listeners: SlotMap::with_key(),
            from_threads,
            to_self,
        }
    }

    /// Queues the event; the next [`update`](Self::update) delivers it, after
    /// everything queued before it.
    pub fn queue<T: Event>(&mut self, event: T) {
        self.pending.push_back(Pending::new(event));
    }

    /// Delivers the event now: its listeners are called before this returns
    /// and readers see it at once, ahead of anything still pending.
    pub fn trigger<T: Event>(&mut self, event: T) {
        self.channels.get_or_insert::<T>().deliver(event);
    }

    /// Drops every pending (queued, not yet delivered) event of type `T` and
    /// returns how many. Events already delivered stay readable; events sent
    /// from other threads since the last update are not pending yet and are
    /// kept.
    pub fn abort<T: Event>(&mut self) -> usize {
        let before = self.pending.len();
        self.pending.retain(|event| !event.is::<T>());
        before - self.pending.len()
    }

    /// Once per frame: drops the events delivered two updates ago, drains the
    /// events sent from other threads into the pending FIFO, then delivers
    /// pending events in order until `budget` is spent. At least one event is
    /// delivered when any is pending, so `Duration::ZERO` delivers exactly one.
    /// Events sent by listeners during delivery wait for the next update.
    pub fn update(&mut self, budget: Duration) -> UpdateReport {
        let start = Instant::now();
        self.channels.swap_buffers();
        self.pending.extend(self.from_threads.try_iter());
        let mut delivered = 0;
        while let Some(event) = self.pending.pop_front() {
            event.deliver(&mut self.channels);
            delivered += 1;
            if start.elapsed() >= budget {
                break;
            }
        }
        UpdateReport { delivered, remaining: self.pending.len() }
    }

    /// A handle that queues events from any thread.
    pub fn sender(&self) -> EventSender {
        EventSender::new(self.to_self.clone())
    }

    /// A fresh reader of `T`: it sees only events delivered from now on.
    pub fn reader<T: Event>(&self) -> EventReader<T> {
        EventReader::starting_at(self.delivered::<T>().map_or(0, DeliveredQueue::end))
    }

    /// Calls `listener` with every event of type `T` as it is delivered.
    pub fn add_listener<T: Event>(&mut self, listener: impl FnMut(&T) + Send + 'static) -> ListenerId {
        let id = self.listeners.insert(TypeId::of::<T>());
        self.channels.get_or_insert::<T>().listeners.add(id, Box::new(listener));
        id
    }

    /// Removes a listener; false when it was already removed.
    pub fn remove_listener(&mut self, id: ListenerId) -> bool {
        self.listeners.remove(id).is_some_and(|event_type| self.channels.remove_listener(event_type, id))
    }

    pub(crate) fn delivered<T: Event>(&self) -> Option<&DeliveredQueue<T>> {
        self.channels.get::<T>().map(|channel| &channel.delivered)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};

    #[derive(Debug, Clone, Copy, PartialEq)]
    struct Ping(u32);
    #[derive(Debug, Clone, Copy, PartialEq)]
    struct Pong(u32);

    /// A listener that records what it sees, in order.
    fn recorder<T: Event + Copy>(events: &mut EventManager) -> Arc<Mutex<Vec<T>>> {
        let seen = Arc::new(Mutex::new(Vec::new()));
        let sink = Arc::clone(&seen);
        events.add_listener(move |event: &T| sink.lock().expect("recorder lock").push(*event));
        seen
    }

    fn taken<T: Clone>(seen: &Arc<Mutex<Vec<T>>>) -> Vec<T> {
        std::mem::take(&mut *seen.lock().expect("recorder lock"))
    }

    fn pings(reader: &mut EventReader<Ping>, events: &EventManager) -> Vec<u32> {
        reader.read(events).map(|ping| ping.0).collect()
    }

    #[test]
    fn several_listeners_each_see_every_event() {
        let mut events = EventManager::new();
        let recorders: Vec<_> = (0..3).map(|_| recorder::<Ping>(&mut events)).collect();
        events.queue(Ping(1));
        events.trigger(Ping(2));
        events.update(Duration::MAX);
        for seen in &recorders {
            assert_eq!(taken(seen), [Ping(2), Ping(1)]);
        }
    }

    #[test]
    fn removed_listener_is_not_called() {
        let mut events = EventManager::new();
        let seen = Arc::new(Mutex::new(0));
        let count = Arc::clone(&seen);
        let id = events.add_listener(move |_: &Ping| *count.lock().expect("count lock") += 1);
        events.trigger(Ping(1));
        assert!(events.remove_listener(id));
        assert!(!events.remove_listener(id));
        events.trigger(Ping(2));
        assert_eq!(*seen.lock().expect("count lock"), 1);
    }

    #[test]
    fn trigger_delivers_now_queue_waits_for_update() {
        let mut events = EventManager::new();
        let mut reader = events.reader::<Ping>();
        events.queue(Ping(1));
        events.trigger(Ping(2));
        assert_eq!(pings(&mut reader, &events), [2]);
        events.update(Duration::MAX);
        assert_eq!(pings(&mut reader, &events), [1]);
    }

    #[test]
    fn queued_events_are_delivered_in_fifo_order_across_types() {
        let mut events = EventManager::new();
        let order = Arc::new(Mutex::new(Vec::new()));
        let (ping_order, pong_order) = (Arc::clone(&order), Arc::clone(&order));
        events.add_listener(move |p: &Ping| ping_order.lock().expect("lock").push(format!("ping{}", p.0)));
        events.add_listener(move |p: &Pong| pong_order.lock().expect("lock").push(format!("pong{}", p.0)));
        events.queue(Ping(1));
        events.queue(Pong(2));
        events.queue(Ping(3));
        events.update(Duration::MAX);
        assert_eq!(taken(&order), ["ping1", "pong2", "ping3"]);
    }

    #[test]
    fn abort_drops_pending_events_of_one_type_only() {
        let mut events = EventManager::new();
        let (ping_seen, pong_seen) = (recorder::<Ping>(&mut events), recorder::<Pong>(&mut events));
        events.trigger(Ping(0));
        events.queue(Ping(1));
        events.queue(Pong(2));
        events.queue(Ping(3));
        assert_eq!(events.abort::<Ping>(), 2);
        assert_eq!(events.abort::<Ping>(), 0);
        assert_eq!(events.update(Duration::MAX), UpdateReport { delivered: 1, remaining: 0 });
        assert_eq!(taken(&ping_seen), [Ping(0)], "already delivered events stay delivered");
        assert_eq!(taken(&pong_seen), [Pong(2)]);
    }

    #[test]
    fn delivered_events_are_dropped_after_two_updates() {
        let mut events = EventManager::new();
        events.queue(Ping(1));
        events.update(Duration::MAX);
        assert_eq!(pings(&mut EventReader::default(), &events), [1]);
        events.update(Duration::MAX);
        assert_eq!(pings(&mut EventReader::default(), &events), [1]);
        events.update(Duration::MAX);
        assert_eq!(pings(&mut EventReader::default(), &events), [] as [u32; 0]);
    }

    #[test]
    fn zero_budget_delivers_exactly_one_and_keeps_the_rest_in_order() {
        let mut events = EventManager::new();
        let mut reader = events.reader::<Ping>();
        for i in 0..5 {
            events.queue(Ping(i));
        }
        for i in 0..5 {
            assert_eq!(events.update(Duration::ZERO), UpdateReport { delivered: 1, remaining: 4 - i as usize });
            assert_eq!(pings(&mut reader, &events), [i]);
        }
        assert_eq!(events.update(Duration::ZERO), UpdateReport { delivered: 0, remaining: 0 });
    }

    #[test]
    fn budget_stops_delivery_and_keeps_the_rest_in_order() {
        let mut events = EventManager::new();
        let seen = recorder::<Ping>(&mut events);
        events.add_listener(|_: &Ping| std::thread::sleep(Duration::from_millis(1)));
        const COUNT: u32 = 50;
        for i in 0..COUNT {
            events.queue(Ping(i));
        }
        let first = events.update(Duration::from_millis(5));
        assert!(first.delivered >= 1 && first.delivered < COUNT as usize, "{first:?}");
        assert_eq!(first.delivered + first.remaining, COUNT as usize);
        let rest = events.update(Duration::MAX);
        assert_eq!(rest, UpdateReport { delivered: first.remaining, remaining: 0 });
        assert_eq!(taken(&seen), (0..COUNT).map(Ping).collect::<Vec<_>>());
    }
}
