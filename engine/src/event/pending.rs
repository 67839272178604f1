//! A queued event waiting for delivery, with its type erased so that events
//! of every type share one FIFO (and one cross-thread channel).

use std::any::TypeId;

use super::Event;
use super::channel::Channels;

/// A pending event, tagged with the `TypeId` of its type.
pub(crate) struct Pending {
    event_type: TypeId,
    event: Box<dyn Deliver>,
}

impl Pending {
    pub(crate) fn new<T: Event>(event: T) -> Self {
        Self { event_type: TypeId::of::<T>(), event: Box::new(Envelope(event)) }
    }

    pub(crate) fn is<T: Event>(&self) -> bool {
        self.event_type == TypeId::of::<T>()
    }

    /// Hands the event to the channel of its type.
    pub(crate) fn deliver(self, channels: &mut Channels) {
        self.event.deliver(channels);
    }
}

/// Delivery of a boxed event that still knows its type.
trait Deliver: Send {
    fn deliver(self: Box<Self>, channels: &mut Channels);
}

struct Envelope<T>(T);

impl<T: Event> Deliver for Envelope<T> {
    fn deliver(self: Box<Self>, channels: &mut Channels) {
        channels.get_or_insert::<T>().deliver(self.0);
    }
}
