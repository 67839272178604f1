//! Throughput of the device radix sort of (key, value) pairs with 20-bit keys
//! (cell indices of a 2^20-cell grid) at SPH-like sizes.
//!
//! `cargo bench -p engine --bench sort_throughput [-- DEVICE]`, where DEVICE
//! is a substring of the `platform / device` label (default: the first GPU,
//! else the first device). Each time is one sort, from enqueueing to the
//! queue finishing, over fresh unsorted pairs; the median of the repeats is
//! reported.

use std::error::Error;
use std::time::{Duration, Instant};

use engine::compute::{OpenCLSystem, RadixSort};
use ocl::Buffer;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const KEY_BITS: u32 = 20;
const LENS: [usize; 3] = [16_384, 130_000, 1_000_000];
/// Repeats per length: at least this many, and for at least `MIN_TIME`.
const MIN_REPEATS: usize = 10;
const MIN_TIME: Duration = Duration::from_secs(2);

fn main() -> Result<(), Box<dyn Error>> {
    let wanted = std::env::args().skip(1).find(|arg| !arg.starts_with("--"));
    let cl = OpenCLSystem::new(wanted.as_deref())?;
    println!("device: {}", cl.device().label());
    let mut sort = RadixSort::new(&cl)?;
    let mut rng = StdRng::seed_from_u64(2009);
    println!("{:>10} {:>9} {:>12} {:>8}", "pairs", "key bits", "ms/sort", "Mkeys/s");
    for len in LENS {
        let keys: Vec<u32> = (0..len).map(|_| rng.random_range(0..1 << KEY_BITS)).collect();
        let values: Vec<u32> = (0..len as u32).collect();
        let buffer = |data: &[u32]| Buffer::builder().queue(cl.queue().clone()).len(len).copy_host_slice(data).build();
        let (unsorted_keys, unsorted_values) = (buffer(&keys)?, buffer(&values)?);
        let (work_keys, work_values) = (buffer(&keys)?, buffer(&values)?);

        sort.sort(&work_keys, &work_values, len, KEY_BITS)?;
        check_sorted(&keys, &work_keys, &work_values)?;

        let mut times = Vec::new();
        let started = Instant::now();
        while times.len() < MIN_REPEATS || started.elapsed() < MIN_TIME {
            unsorted_keys.copy(&work_keys, None, None).enq()?;
            unsorted_values.copy(&work_values, None, None).enq()?;
            cl.finish()?;
            let start = Instant::now();
            sort.sort(&work_keys, &work_values, len, KEY_BITS)?;
            cl.finish()?;
            times.push(start.elapsed());
        }
        times.sort();
        let median = times[times.len() / 2].as_secs_f64();
        println!("{len:>10} {KEY_BITS:>9} {:>12.3} {:>8.1}", median * 1e3, len as f64 / median / 1e6);
    }
    Ok(())
}

/// Keys in order, each still paired with its value (the values are the input
/// positions), and equal keys in input order.
fn check_sorted(input_keys: &[u32], keys: &Buffer<u32>, values: &Buffer<u32>) -> Result<(), Box<dyn Error>> {
    let len = input_keys.len();
    let (mut sorted_keys, mut sorted_values) = (vec![0; len], vec![0; len]);
    keys.read(&mut sorted_keys).enq()?;
    values.read(&mut sorted_values).enq()?;
    let paired = sorted_keys.iter().zip(&sorted_values).all(|(&key, &value)| input_keys[value as usize] == key);
    let in_order = (1..len).all(|i| (sorted_keys[i - 1], sorted_values[i - 1]) < (sorted_keys[i], sorted_values[i]));
    if !(paired && in_order) {
        return Err(format!("the sort of {len} pairs is wrong").into());
    }
    Ok(())
}
