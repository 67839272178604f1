//! A cursor over the delivered events of one type.

use std::marker::PhantomData;

use super::{Event, EventManager};

/// Reads the delivered events of type `T`, remembering how far it got, so
/// every reader sees every event once, whatever other readers do.
///
/// - [`EventManager::reader`] makes a *fresh* reader: it sees only events
///   delivered after its creation.
/// - [`EventReader::default`] starts at the oldest event the manager still
///   retains (up to two updates back), which suits components built before
///   they meet a manager, and tests.
///
/// A reader belongs to one manager; reading another manager's events with it
/// skips or repeats events.
///
/// A reader that falls behind (reads less often than every other update)
/// loses the events the manager dropped meanwhile; it counts them
/// ([`EventReader::missed`], as bevy's `missed_messages`) instead of losing
/// them silently.
pub struct EventReader<T> {
    /// Id of the next event to read; `None`: the oldest the manager retains.
    cursor: Option<u64>,
    /// Events dropped before this reader read them.
    missed: u64,
    _event: PhantomData<fn() -> T>,
}

impl<T> Default for EventReader<T> {
    fn default() -> Self {
        Self { cursor: None, missed: 0, _event: PhantomData }
    }
}

impl<T> EventReader<T> {
    pub(crate) fn starting_at(cursor: u64) -> Self {
        Self { cursor: Some(cursor), missed: 0, _event: PhantomData }
    }

    /// How many events of its type this reader has missed in all: dropped by
    /// the manager (two updates after delivery) before it read them.
    pub fn missed(&self) -> u64 {
        self.missed
    }
}

impl<T: Event> EventReader<T> {
    /// The events delivered since this reader last read, oldest first.
    /// Marks them all as read at once, whether or not the iterator is used up.
    pub fn read<'a>(&mut self, events: &'a EventManager) -> impl Iterator<Item = &'a T> + use<'a, T> {
        let delivered = events.delivered::<T>();
        let from = match (self.cursor, delivered) {
            (Some(cursor), Some(queue)) => {
                self.missed += queue.oldest().saturating_sub(cursor);
                cursor.max(queue.oldest())
            }
            (Some(cursor), None) => cursor,
            (None, queue) => queue.map_or(0, |queue| queue.oldest()),
        };
        if let Some(queue) = delivered {
            self.cursor = Some(queue.end());
        }
        delivered.into_iter().flat_map(move |queue| queue.since(from))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[derive(Debug, PartialEq)]
    struct Ping(u32);

    fn values(reader: &mut EventReader<Ping>, events: &EventManager) -> Vec<u32> {
        reader.read(events).map(|ping| ping.0).collect()
    }

    #[test]
    fn several_readers_each_see_every_event_once() {
        let mut events = EventManager::new();
        let mut readers: Vec<_> = (0..3).map(|_| events.reader::<Ping>()).collect();
        events.queue(Ping(1));
        events.queue(Ping(2));
        events.update(Duration::MAX);
        for reader in &mut readers {
            assert_eq!(values(reader, &events), [1, 2]);
            assert_eq!(values(reader, &events), [] as [u32; 0]);
        }
    }

    #[test]
    fn fresh_reader_sees_only_later_events_default_reader_sees_retained_ones() {
        let mut events = EventManager::new();
        events.trigger(Ping(1));
        let mut fresh = events.reader::<Ping>();
        let mut from_oldest = EventReader::<Ping>::default();
        events.trigger(Ping(2));
        assert_eq!(values(&mut fresh, &events), [2]);
        assert_eq!(values(&mut from_oldest, &events), [1, 2]);
    }

    #[test]
    fn a_reader_that_falls_behind_counts_what_it_missed() {
        let mut events = EventManager::new();
        let mut slow = events.reader::<Ping>();
        let mut keeping_up = events.reader::<Ping>();
        for round in 0..4 {
            events.queue(Ping(round));
            events.update(Duration::MAX);
            assert_eq!(values(&mut keeping_up, &events), [round]);
        }
        // events live two updates: pings 0 and 1 were dropped unread
        assert_eq!(values(&mut slow, &events), [2, 3]);
        assert_eq!((slow.missed(), keeping_up.missed()), (2, 0));
        // a reader from the oldest retained event misses nothing it never saw
        assert_eq!(EventReader::<Ping>::default().missed(), 0);
        let mut late = EventReader::<Ping>::default();
        assert_eq!(values(&mut late, &events), [2, 3]);
        assert_eq!(late.missed(), 0);
    }

    #[test]
    fn reader_created_before_its_type_exists_sees_the_first_event() {
        let mut events = EventManager::new();
        let mut reader = events.reader::<Ping>();
        events.trigger(Ping(7));
        assert_eq!(values(&mut reader, &events), [7]);
    }
}
