//! Events per second through the event manager: queued in batches, delivered
//! by `update`, and seen by 1, 4 or 16 readers (each reading every event) or
//! listeners (each called with every event). Run with
//! `cargo bench -p engine --bench event_throughput`; takes a few seconds.

use std::hint::black_box;
use std::time::{Duration, Instant};

use engine::event::{EventManager, EventReader};

/// A small event, as input events are.
struct Ping(u64);

const BATCH: u64 = 10_000;
const MEASURE_FOR: Duration = Duration::from_millis(500);
const SUBSCRIBERS: [usize; 3] = [1, 4, 16];

/// Repeats `frame` (one batch of events per call) for [`MEASURE_FOR`];
/// returns events per second.
fn events_per_second(mut frame: impl FnMut()) -> f64 {
    frame(); // warm up the queues' allocations
    let start = Instant::now();
    let mut events = 0;
    while start.elapsed() < MEASURE_FOR {
        frame();
        events += BATCH;
    }
    events as f64 / start.elapsed().as_secs_f64()
}

fn queue_batch(events: &mut EventManager) {
    for i in 0..BATCH {
        events.queue(Ping(i));
    }
    events.update(Duration::MAX);
}

fn with_readers(count: usize) -> f64 {
    let mut events = EventManager::new();
    let mut readers: Vec<EventReader<Ping>> = (0..count).map(|_| events.reader()).collect();
    events_per_second(|| {
        queue_batch(&mut events);
        for reader in &mut readers {
            black_box(reader.read(&events).map(|ping| ping.0).sum::<u64>());
        }
    })
}

fn with_listeners(count: usize) -> f64 {
    let mut events = EventManager::new();
    for _ in 0..count {
        let mut sum = 0u64;
        events.add_listener(move |ping: &Ping| sum = black_box(sum.wrapping_add(ping.0)));
    }
    events_per_second(|| queue_batch(&mut events))
}

fn main() {
    println!("event throughput: queue {BATCH} events, update, every subscriber sees each (events/s)");
    println!("{:>11} | {:>14} | {:>14}", "subscribers", "readers", "listeners");
    println!("{:->11}-+-{:->14}-+-{:->14}", "", "", "");
    for count in SUBSCRIBERS {
        let (readers, listeners) = (with_readers(count), with_listeners(count));
        println!("{count:>11} | {:>12.2} M | {:>12.2} M", readers / 1e6, listeners / 1e6);
    }
}
