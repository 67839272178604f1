//! The double-buffered queue of delivered events of one type.

use std::mem;

/// Delivered events of one type, kept for two updates.
///
/// Every event pushed gets the next sequence number (its id); readers
/// remember the id after the last event they read. [`swap`](Self::swap),
/// called once per update, drops the older buffer and makes the newer one
/// older, so an event survives exactly two swaps minus one.
pub(crate) struct DeliveredQueue<T> {
    older: Vec<T>,
    newer: Vec<T>,
    /// Id of `older[0]`; the ids of `newer` follow those of `older`.
    older_start: u64,
}

impl<T> Default for DeliveredQueue<T> {
    fn default() -> Self {
        Self { older: Vec::new(), newer: Vec::new(), older_start: 0 }
    }
}

impl<T> DeliveredQueue<T> {
    pub(crate) fn push(&mut self, event: T) {
        self.newer.push(event);
    }

    /// Drops the older events; the newer ones become older.
    pub(crate) fn swap(&mut self) {
        self.older_start += self.older.len() as u64;
        mem::swap(&mut self.older, &mut self.newer);
        self.newer.clear();
    }

    /// The id of the oldest retained event (of the next one, if none is).
    pub(crate) fn oldest(&self) -> u64 {
        self.older_start
    }

    /// The id the next pushed event will get.
    pub(crate) fn end(&self) -> u64 {
        self.older_start + (self.older.len() + self.newer.len()) as u64
    }

    /// The retained events with id `>= cursor`, oldest first. A cursor older
    /// than the oldest retained event yields every retained event.
    pub(crate) fn since(&self, cursor: u64) -> impl Iterator<Item = &T> {
        let skip = usize::try_from(cursor.saturating_sub(self.older_start)).unwrap_or(usize::MAX);
        let (older, newer) = if skip <= self.older.len() {
            (&self.older[skip..], &self.newer[..])
        } else {
            let skip_newer = (skip - self.older.len()).min(self.newer.len());
            (&self.older[..0], &self.newer[skip_newer..])
        };
        older.iter().chain(newer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(queue: &DeliveredQueue<u32>, cursor: u64) -> Vec<u32> {
        queue.since(cursor).copied().collect()
    }

    #[test]
    fn events_survive_one_swap_and_drop_at_the_second() {
        let mut queue = DeliveredQueue::default();
        queue.push(1);
        queue.swap();
        queue.push(2);
        assert_eq!(all(&queue, 0), [1, 2]);
        queue.swap();
        assert_eq!(all(&queue, 0), [2]);
        queue.swap();
        assert_eq!(all(&queue, 0), [] as [u32; 0]);
        assert_eq!(queue.end(), 2);
    }

    #[test]
    fn cursor_skips_what_was_read_in_either_buffer() {
        let mut queue = DeliveredQueue::default();
        queue.push(1);
        queue.push(2);
        queue.swap();
        queue.push(3);
        assert_eq!(all(&queue, 1), [2, 3]);
        assert_eq!(all(&queue, 2), [3]);
        assert_eq!(all(&queue, 3), [] as [u32; 0]);
        assert_eq!(all(&queue, 99), [] as [u32; 0]);
    }
}
