//! A stable sort of `(key, value)` pairs of `u32` on the device.
//!
//! A least-significant-digit radix sort, 4 bits per pass, after Satish,
//! Harris & Garland (2009), "Designing efficient sorting algorithms for
//! manycore GPUs": each pass counts the digits of every tile of pairs,
//! scans the digit-major histogram with [`PrefixScan`] to place every
//! (digit, tile) run, and scatters each tile after ranking it stably and
//! reordering it by digit in local memory, so that the writes of a run are
//! consecutive. Every pass is stable, so the sort is: equal keys keep their
//! input order. Pairs that fit one tile are sorted by one work-group in one
//! launch, every pass in local memory.

use ocl::enums::{DeviceInfo, DeviceInfoResult};
use ocl::{Buffer, Kernel, Queue};

use super::work_group::{self, WORK_GROUP_SCAN};
use super::{ComputeError, Defines, EventLog, KernelSource, OpenCLSystem, PrefixScan};

const RADIX_SORT: KernelSource =
    KernelSource { name: "kernels/radix_sort.cl", text: include_str!("../../../kernels/radix_sort.cl") };

/// Key bits sorted per pass (`RADIX_BITS` in radix_sort.cl).
const RADIX_BITS: u32 = 4;
/// Digit values per pass (`RADIX_BUCKETS` in radix_sort.cl).
const RADIX_BUCKETS: usize = 1 << RADIX_BITS;
/// The most pairs a work-item handles per pass (`SORT_ITEMS`), when the
/// device's local memory allows.
const MAX_SORT_ITEMS: usize = 8;

/// A stable radix sort of `(key, value)` pairs on the device, with its
/// kernels, its scan and its scratch buffers, which grow to the largest
/// length sorted so far and are reused.
pub struct RadixSort {
    queue: Queue,
    kernels: PassKernels,
    scan: PrefixScan,
    /// Pairs per work-group and pass.
    tile_len: usize,
    scratch: Option<Scratch>,
}

/// The two kernels of a pass, the one-tile sort, their work-group size and their events.
struct PassKernels {
    count_digits: Kernel,
    scatter_digits: Kernel,
    sort_tile: Kernel,
    local_size: usize,
    events: EventLog,
}

/// The other half of the ping-pong and the per-tile digit counts.
struct Scratch {
    capacity: usize,
    keys: Buffer<u32>,
    values: Buffer<u32>,
    histogram: Buffer<u32>,
}

impl RadixSort {
    /// Builds the sort (and scan) kernels for the device of `cl`; they run on
    /// its queue.
    pub fn new(cl: &OpenCLSystem) -> Result<Self, ComputeError> {
        let local_memory = local_memory_bytes(cl)?;
        let (program, local_size) = work_group::build_with_local_size(
            cl,
            &[WORK_GROUP_SCAN, RADIX_SORT],
            &["count_digits", "scatter_digits", "sort_tile"],
            |local_size| {
                let mut defines = Defines::new();
                defines.set("SORT_ITEMS", sort_items(local_size, local_memory));
                defines
            },
        )?;
        let queue = cl.queue().clone();
        let count_digits = Kernel::builder()
            .program(&program)
            .name("count_digits")
            .queue(queue.clone())
            .arg_named("keys_in", None::<&Buffer<u32>>)
            .arg_named("len", 0u32)
            .arg_named("shift", 0u32)
            .arg_named("histogram", None::<&Buffer<u32>>)
            .build()
            .map_err(|e| ComputeError::ocl("creating kernel count_digits", e))?;
        let scatter_digits = Kernel::builder()
            .program(&program)
            .name("scatter_digits")
            .queue(queue.clone())
            .arg_named("keys_in", None::<&Buffer<u32>>)
            .arg_named("values_in", None::<&Buffer<u32>>)
            .arg_named("len", 0u32)
            .arg_named("shift", 0u32)
            .arg_named("offsets", None::<&Buffer<u32>>)
            .arg_named("keys_out", None::<&Buffer<u32>>)
            .arg_named("values_out", None::<&Buffer<u32>>)
            .build()
            .map_err(|e| ComputeError::ocl("creating kernel scatter_digits", e))?;
        let sort_tile = Kernel::builder()
            .program(&program)
            .name("sort_tile")
            .queue(queue.clone())
            .arg_named("keys", None::<&Buffer<u32>>)
            .arg_named("values", None::<&Buffer<u32>>)
            .arg_named("len", 0u32)
            .arg_named("passes", 0u32)
            .build()
            .map_err(|e| ComputeError::ocl("creating kernel sort_tile", e))?;
        Ok(Self {
            queue,
            kernels: PassKernels { count_digits, scatter_digits, sort_tile, local_size, events: EventLog::default() },
            scan: PrefixScan::new(cl)?,
            tile_len: local_size * sort_items(local_size, local_memory),
            scratch: None,
        })
    }

    /// Starts (or stops) keeping an event of every command a sort enqueues.
    pub fn set_profiling(&self, on: bool) {
        self.kernels.events.set_profiling(on);
        self.scan.events.set_profiling(on);
    }

    /// The events of the commands enqueued since profiling was turned on or
    /// last taken (each a kernel or copy of the sort or its scan).
    pub fn take_events(&self) -> Vec<ocl::Event> {
        let mut events = self.kernels.events.take();
        events.extend(self.scan.events.take());
        events
    }

    /// Device bytes of the sort's scratch as it stands (it grows to the
    /// largest length sorted so far), the scan's included.
    pub fn device_bytes(&self) -> u64 {
        let scratch = self.scratch.as_ref().map_or(0, |s| s.keys.len() + s.values.len() + s.histogram.len());
        (scratch * size_of::<u32>()) as u64 + self.scan.device_bytes()
    }

    /// Enqueues a stable sort of the first `len` pairs `(keys[i], values[i])`
    /// by key, in place: afterwards both buffers hold the sorted pairs, and
    /// pairs with equal keys are in their input order. Keys must be below
    /// `2^key_bits` (keys are ordered by their low `key_bits` bits only);
    /// the sort takes `ceil(key_bits / 4)` passes. `keys` and `values` must be
    /// distinct buffers. Nothing is read back; the pairs are sorted when the
    /// queue reaches the end of the sort.
    ///
    /// # Panics
    /// If `key_bits > 32`, either buffer is shorter than `len`, or `len`
    /// exceeds `u32::MAX`.
    pub fn sort(
        &mut self,
        keys: &Buffer<u32>,
        values: &Buffer<u32>,
        len: usize,
        key_bits: u32,
    ) -> Result<(), ComputeError> {
        assert!(key_bits <= u32::BITS, "keys of {key_bits} bits: a u32 has 32");
        assert!(keys.len() >= len && values.len() >= len, "sort of {len} pairs over shorter buffers");
        assert!(u32::try_from(len).is_ok(), "sort of {len} pairs: lengths are u32 on the device");
        let passes = key_bits.div_ceil(RADIX_BITS);
        if len < 2 || passes == 0 {
            return Ok(());
        }
        if len <= self.tile_len {
            return self.kernels.enqueue_sort_tile(keys, values, len, passes);
        }
        let Self { queue, kernels, scan, tile_len, scratch } = self;
        let scratch = Scratch::reserve(scratch, queue, len, *tile_len)?;
        let tiles = len.div_ceil(*tile_len);
        let mut from = (keys, values);
        let mut to = (&scratch.keys, &scratch.values);
        for pass in 0..passes {
            let shift = pass * RADIX_BITS;
            kernels.enqueue_count_digits(from.0, len, shift, &scratch.histogram, tiles)?;
            scan.scan_exclusive(&scratch.histogram, &scratch.histogram, RADIX_BUCKETS * tiles)?;
            kernels.enqueue_scatter_digits(from, len, shift, &scratch.histogram, to, tiles)?;
            std::mem::swap(&mut from, &mut to);
        }
        if passes % 2 == 1 {
            // The last pass wrote the scratch buffers.
            let copy = |e| ComputeError::ocl("copying the sorted pairs back", e);
            for (from, to) in [(&scratch.keys, keys), (&scratch.values, values)] {
                let cmd = from.copy(to, None, Some(len));
                kernels.events.enqueue_buffer(cmd).map_err(copy)?;
            }
        }
        Ok(())
    }
}

impl PassKernels {
    fn enqueue_count_digits(
        &self,
        keys_in: &Buffer<u32>,
        len: usize,
        shift: u32,
        histogram: &Buffer<u32>,
        tiles: usize,
    ) -> Result<(), ComputeError> {
        let set = |e| ComputeError::ocl("setting the arguments of count_digits", e);
        self.count_digits.set_arg("keys_in", keys_in).map_err(set)?;
        self.count_digits.set_arg("len", len as u32).map_err(set)?;
        self.count_digits.set_arg("shift", shift).map_err(set)?;
        self.count_digits.set_arg("histogram", histogram).map_err(set)?;
        // SAFETY: all arguments are set; keys_in holds `len` keys and the
        // histogram RADIX_BUCKETS counts per tile, and the kernel touches no more.
        let cmd = self.count_digits.cmd().global_work_size(tiles * self.local_size).local_work_size(self.local_size);
        unsafe { self.events.enqueue_kernel(cmd) }.map_err(|e| ComputeError::ocl("enqueueing count_digits", e))
    }

    fn enqueue_sort_tile(
        &self,
        keys: &Buffer<u32>,
        values: &Buffer<u32>,
        len: usize,
        passes: u32,
    ) -> Result<(), ComputeError> {
        let set = |e| ComputeError::ocl("setting the arguments of sort_tile", e);
        self.sort_tile.set_arg("keys", keys).map_err(set)?;
        self.sort_tile.set_arg("values", values).map_err(set)?;
        self.sort_tile.set_arg("len", len as u32).map_err(set)?;
        self.sort_tile.set_arg("passes", passes).map_err(set)?;
        let cmd = self.sort_tile.cmd().global_work_size(self.local_size).local_work_size(self.local_size);
        // SAFETY: all arguments are set; both buffers hold `len` <= TILE_LEN
        // pairs, which one work-group reads and writes, no more.
        unsafe { self.events.enqueue_kernel(cmd) }.map_err(|e| ComputeError::ocl("enqueueing sort_tile", e))
    }

    fn enqueue_scatter_digits(
        &self,
        (keys_in, values_in): (&Buffer<u32>, &Buffer<u32>),
        len: usize,
        shift: u32,
        offsets: &Buffer<u32>,
        (keys_out, values_out): (&Buffer<u32>, &Buffer<u32>),
        tiles: usize,
    ) -> Result<(), ComputeError> {
        let set = |e| ComputeError::ocl("setting the arguments of scatter_digits", e);
        self.scatter_digits.set_arg("keys_in", keys_in).map_err(set)?;
        self.scatter_digits.set_arg("values_in", values_in).map_err(set)?;
        self.scatter_digits.set_arg("len", len as u32).map_err(set)?;
        self.scatter_digits.set_arg("shift", shift).map_err(set)?;
        self.scatter_digits.set_arg("offsets", offsets).map_err(set)?;
        self.scatter_digits.set_arg("keys_out", keys_out).map_err(set)?;
        self.scatter_digits.set_arg("values_out", values_out).map_err(set)?;
        // SAFETY: all arguments are set; the four pair buffers hold `len`
        // values each and are distinct, the offsets are the scanned counts of
        // these keys, so every pair goes to one position below `len`.
        let cmd = self.scatter_digits.cmd().global_work_size(tiles * self.local_size).local_work_size(self.local_size);
        unsafe { self.events.enqueue_kernel(cmd) }.map_err(|e| ComputeError::ocl("enqueueing scatter_digits", e))
    }
}

impl Scratch {
    /// The scratch in `slot`, first (re)allocated if it holds fewer than
    /// `len` pairs.
    fn reserve<'a>(
        slot: &'a mut Option<Scratch>,
        queue: &Queue,
        len: usize,
        tile_len: usize,
    ) -> Result<&'a Scratch, ComputeError> {
        if slot.as_ref().is_some_and(|scratch| scratch.capacity < len) {
            // Free the old scratch before allocating the new.
            *slot = None;
        }
        match slot {
            Some(scratch) => Ok(scratch),
            None => Ok(slot.insert(Scratch::new(queue, len, tile_len)?)),
        }
    }

    fn new(queue: &Queue, capacity: usize, tile_len: usize) -> Result<Self, ComputeError> {
        let allocate = |len| {
            Buffer::<u32>::builder()
                .queue(queue.clone())
                .len(len)
                .build()
                .map_err(|e| ComputeError::ocl("allocating radix sort scratch", e))
        };
        Ok(Self {
            capacity,
            keys: allocate(capacity)?,
            values: allocate(capacity)?,
            histogram: allocate(RADIX_BUCKETS * capacity.div_ceil(tile_len))?,
        })
    }
}

fn local_memory_bytes(cl: &OpenCLSystem) -> Result<u64, ComputeError> {
    match cl.device().device.info(DeviceInfo::LocalMemSize) {
        Ok(DeviceInfoResult::LocalMemSize(bytes)) => Ok(bytes),
        Ok(other) => Err(ComputeError::ocl("querying the local memory size", format!("unexpected answer {other:?}"))),
        Err(e) => Err(ComputeError::ocl("querying the local memory size", e)),
    }
}

/// The most pairs per work-item, a power of two up to `MAX_SORT_ITEMS`,
/// whose scatter_digits local arrays fit `local_memory` bytes (1 if none do).
fn sort_items(local_size: usize, local_memory: u64) -> usize {
    let scatter_bytes = |items: usize| {
        let words = 2 * local_size * items + RADIX_BUCKETS * local_size + local_size + RADIX_BUCKETS;
        (words * size_of::<u32>()) as u64
    };
    let mut items = MAX_SORT_ITEMS;
    while items > 1 && scatter_bytes(items) > local_memory {
        items /= 2;
    }
    items
}

#[cfg(test)]
mod tests {
    use rand::Rng;
    use rand::rngs::StdRng;

    use super::*;
    use crate::compute::test_rng::seeded_rng;

    /// A buffer holding `values` (at least one element, as OpenCL requires).
    fn upload(cl: &OpenCLSystem, values: &[u32]) -> Buffer<u32> {
        let buffer = Buffer::builder().queue(cl.queue().clone()).len(values.len().max(1)).build().unwrap();
        if !values.is_empty() {
            buffer.write(values).enq().unwrap();
        }
        buffer
    }

    fn read(buffer: &Buffer<u32>, len: usize) -> Vec<u32> {
        let mut values = vec![0; len];
        if len > 0 {
            buffer.read(&mut values).len(len).enq().unwrap();
        }
        values
    }

    /// Sorts on the device and compares keys and values exactly with Rust's
    /// stable sort; distinct random values expose any reordering of equal keys.
    fn check(
        cl: &OpenCLSystem,
        sort: &mut RadixSort,
        keys: &[u32],
        key_bits: u32,
        rng: &mut StdRng,
        what: &str,
        seed: u64,
    ) {
        let len = keys.len();
        let values: Vec<u32> = (0..len).map(|_| rng.random()).collect();
        let key_buffer = upload(cl, keys);
        let value_buffer = upload(cl, &values);
        sort.sort(&key_buffer, &value_buffer, len, key_bits).unwrap();
        let mut expected: Vec<(u32, u32)> = keys.iter().copied().zip(values).collect();
        expected.sort_by_key(|&(key, _)| key);
        let (expected_keys, expected_values): (Vec<u32>, Vec<u32>) = expected.into_iter().unzip();
        let sorted_keys = read(&key_buffer, len);
        let sorted_values = read(&value_buffer, len);
        let wrong_key = sorted_keys.iter().zip(&expected_keys).position(|(a, b)| a != b);
        assert_eq!(wrong_key, None, "{what}: len {len}, key_bits {key_bits}, seed {seed}");
        let wrong_value = sorted_values.iter().zip(&expected_values).position(|(a, b)| a != b);
        assert_eq!(wrong_value, None, "{what} (stability): len {len}, key_bits {key_bits}, seed {seed}");
    }

    /// Keys below `2^key_bits`, drawn from `distinct` random values of that
    /// range, always including the largest key.
    fn random_keys(rng: &mut StdRng, len: usize, key_bits: u32, distinct: u64) -> Vec<u32> {
        let max_key = ((1u64 << key_bits) - 1) as u32;
        let palette: Vec<u32> = (0..distinct).map(|_| rng.random_range(0..=max_key)).collect();
        let mut keys: Vec<u32> = (0..len).map(|_| palette[rng.random_range(0..palette.len())]).collect();
        if let Some(last) = keys.last_mut() {
            *last = max_key;
        }
        keys
    }

    #[test]
    fn sorts_like_a_stable_cpu_sort() {
        let (mut rng, seed) = seeded_rng();
        let cl = OpenCLSystem::new(None).unwrap();
        let mut sort = RadixSort::new(&cl).unwrap();
        let tile = sort.tile_len;
        let cases: [(usize, u32); 12] = [
            (2, 4),
            (255, 10),
            (257, 13),
            (tile - 1, 7),
            (tile, 20),
            (tile + 1, 1),
            (1000, 32),
            (65536 + 3, 24),
            (300_000, 20),
            (5, 16),
            (130_003, 18),
            (17, 3),
        ];
        for (len, key_bits) in cases {
            let spread = random_keys(&mut rng, len, key_bits, len as u64);
            check(&cl, &mut sort, &spread, key_bits, &mut rng, "many keys", seed);
            let duplicates = random_keys(&mut rng, len, key_bits, 1 + len as u64 / 50);
            check(&cl, &mut sort, &duplicates, key_bits, &mut rng, "few distinct keys", seed);
        }
    }

    #[test]
    fn equal_keys_keep_their_input_order() {
        let (mut rng, seed) = seeded_rng();
        let cl = OpenCLSystem::new(None).unwrap();
        let mut sort = RadixSort::new(&cl).unwrap();
        for (len, key_bits) in [(3 * sort.tile_len + 11, 13), (70_001, 32), (1, 5)] {
            let keys = vec![((1u64 << key_bits) - 1) as u32; len];
            check(&cl, &mut sort, &keys, key_bits, &mut rng, "all keys equal", seed);
        }
    }

    #[test]
    fn empty_and_zero_bit_sorts_change_nothing() {
        let cl = OpenCLSystem::new(None).unwrap();
        let mut sort = RadixSort::new(&cl).unwrap();
        let keys = upload(&cl, &[3, 1, 2]);
        let values = upload(&cl, &[30, 10, 20]);
        sort.sort(&keys, &values, 0, 8).unwrap();
        sort.sort(&keys, &values, 3, 0).unwrap();
        assert_eq!(read(&keys, 3), [3, 1, 2]);
        assert_eq!(read(&values, 3), [30, 10, 20]);
        sort.sort(&keys, &values, 2, 2).unwrap();
        assert_eq!(read(&keys, 3), [1, 3, 2]);
        assert_eq!(read(&values, 3), [10, 30, 20]);
    }

    #[test]
    fn items_per_work_item_fit_local_memory() {
        assert_eq!(sort_items(256, 2 << 20), MAX_SORT_ITEMS);
        assert_eq!(sort_items(256, 48 << 10), 8);
        assert_eq!(sort_items(256, 32 << 10), 4);
        assert_eq!(sort_items(256, 1 << 10), 1);
    }
}
