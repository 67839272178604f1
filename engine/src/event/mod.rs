//! The event manager: typed events, queued or triggered, delivered inside a
//! per-frame time budget (after *Game Coding Complete*, chapter 11).
//!
//! An event is any `'static + Send` Rust type ([`Event`]); there are no
//! integer ids and no downcasting at call sites. This module is the
//! mechanism only: the events themselves live with their senders (input
//! events in `input`, the app's in `app`, the game's in the game). Each event type gets its own
//! double-buffered queue of delivered events (like bevy's `Events<T>`), read
//! through [`EventReader`]s that each keep their own cursor, and its own list
//! of listener callbacks (the book's delegates).
//!
//! "Global" means one manager per app, not a static: the app owns one
//! [`EventManager`] and passes `&mut` to its systems, so every test builds
//! its own isolated manager.
//!
//! # Ordering guarantees
//!
//! - [`EventManager::queue`] appends to a single pending FIFO shared by all
//!   event types; [`EventManager::update`] delivers from its front, so queued
//!   events are delivered in the order they were queued, across types.
//! - [`EventSender::send`] (any thread) goes through a channel that
//!   `update` drains first, appending to the pending FIFO after the events
//!   queued on the main thread, in send order.
//! - [`EventManager::trigger`] delivers at once, ahead of anything pending.
//! - `update` stops when its time budget is spent but always delivers at
//!   least one pending event; the rest stay pending, in order, for the next
//!   update. [`EventManager::abort`] drops the pending events of one type.
//! - Delivering an event calls the type's listeners in the order they were
//!   added, then makes the event visible to readers. Readers see the events
//!   of their type in delivery order.
//! - A delivered event stays readable until the second `update` after its
//!   delivery drops it (each update first drops what the update before the
//!   previous one delivered): a reader that reads once per frame sees every
//!   event, one that skips two updates misses events.

mod channel;
mod listener;
mod manager;
mod pending;
mod queue;
mod reader;
mod sender;

pub use listener::ListenerId;
pub use manager::{EventManager, UpdateReport};
pub use reader::EventReader;
pub use sender::{EventSender, ManagerGone};

/// What can be an event: any owned type that may cross threads.
/// Implemented for every such type; there is nothing to register.
pub trait Event: Send + 'static {}

impl<T: Send + 'static> Event for T {}
