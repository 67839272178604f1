//! Exclusive prefix sums of `u32` arrays on the device.
//!
//! The work-efficient scan of Blelloch (1990), "Prefix sums and their
//! applications", applied in blocks: each work-group scans one block in local
//! memory and writes the block's total; the block totals are scanned the same
//! way, recursively, until one block remains; then each block's scanned total
//! is added to its values.

use ocl::{Buffer, Kernel, Queue};

use super::work_group::{self, WORK_GROUP_SCAN};
use super::{ComputeError, Defines, EventLog, KernelSource, OpenCLSystem};

const SCAN: KernelSource = KernelSource { name: "kernels/scan.cl", text: include_str!("../../../kernels/scan.cl") };

/// Values each work-item scans serially (`SCAN_ITEMS` in scan.cl).
const SCAN_ITEMS: usize = 8;

/// An exclusive prefix sum on the device, with its kernels and the scratch
/// buffers of the block totals. The scratch grows to the largest length
/// scanned so far and is reused.
pub struct PrefixScan {
    queue: Queue,
    scan_blocks: Kernel,
    add_block_offsets: Kernel,
    local_size: usize,
    /// Values per block, one block per work-group.
    block_len: usize,
    /// The block totals of each level that has more than one block, for
    /// `capacity` values.
    level_sums: Vec<Buffer<u32>>,
    capacity: usize,
    /// The total of the last scan, one value.
    total: Buffer<u32>,
    /// Each kernel's event, while profiling is on.
    pub(crate) events: EventLog,
}

impl PrefixScan {
    /// Builds the scan kernels for the device of `cl`; they run on its queue.
    pub fn new(cl: &OpenCLSystem) -> Result<Self, ComputeError> {
        let (program, local_size) = work_group::build_with_local_size(
            cl,
            &[WORK_GROUP_SCAN, SCAN],
            &["scan_blocks", "add_block_offsets"],
            |_| {
                let mut defines = Defines::new();
                defines.set("SCAN_ITEMS", SCAN_ITEMS);
                defines
            },
        )?;
        let queue = cl.queue().clone();
        let scan_blocks = Kernel::builder()
            .program(&program)
            .name("scan_blocks")
            .queue(queue.clone())
            .arg_named("input", None::<&Buffer<u32>>)
            .arg_named("output", None::<&Buffer<u32>>)
            .arg_named("len", 0u32)
            .arg_named("block_sums", None::<&Buffer<u32>>)
            .build()
            .map_err(|e| ComputeError::ocl("creating kernel scan_blocks", e))?;
        let add_block_offsets = Kernel::builder()
            .program(&program)
            .name("add_block_offsets")
            .queue(queue.clone())
            .arg_named("output", None::<&Buffer<u32>>)
            .arg_named("len", 0u32)
            .arg_named("block_offsets", None::<&Buffer<u32>>)
            .build()
            .map_err(|e| ComputeError::ocl("creating kernel add_block_offsets", e))?;
        let total = Buffer::builder()
            .queue(queue.clone())
            .len(1)
            .fill_val(0)
            .build()
            .map_err(|e| ComputeError::ocl("allocating the scan total", e))?;
        Ok(Self {
            queue,
            scan_blocks,
            add_block_offsets,
            local_size,
            block_len: local_size * SCAN_ITEMS,
            level_sums: Vec::new(),
            capacity: 0,
            total,
            events: EventLog::default(),
        })
    }

    /// Enqueues `output[i] = input[0] + ... + input[i - 1]` (wrapping) for
    /// `i < len`, and the sum of all `len` values into [`Self::total`].
    /// `input` and `output` may be the same buffer. Nothing is read back; the
    /// results are ready when the queue reaches them.
    ///
    /// # Panics
    /// If either buffer is shorter than `len` or `len` exceeds `u32::MAX`.
    pub fn scan_exclusive(
        &mut self,
        input: &Buffer<u32>,
        output: &Buffer<u32>,
        len: usize,
    ) -> Result<(), ComputeError> {
        assert!(input.len() >= len && output.len() >= len, "scan of {len} values over shorter buffers");
        assert!(u32::try_from(len).is_ok(), "scan of {len} values: lengths are u32 on the device");
        if len == 0 {
            return self.total.cmd().fill(0, None).enq().map_err(|e| ComputeError::ocl("clearing the scan total", e));
        }
        self.reserve(len)?;
        self.enqueue_level(input, output, len, 0)
    }

    /// Device bytes of the scan's scratch (the block sums of every level) and total.
    pub fn device_bytes(&self) -> u64 {
        let words: usize = self.level_sums.iter().map(Buffer::len).sum::<usize>() + self.total.len();
        (words * size_of::<u32>()) as u64
    }

    /// A one-value device buffer holding the sum of the values of the last
    /// scan (0 after an empty one), for kernels that need it.
    pub fn total(&self) -> &Buffer<u32> {
        &self.total
    }

    /// Scans one level: its blocks, then (if more than one) the block totals
    /// one level down, then adds the scanned totals back.
    fn enqueue_level(
        &self,
        input: &Buffer<u32>,
        output: &Buffer<u32>,
        len: usize,
        level: usize,
    ) -> Result<(), ComputeError> {
        let blocks = len.div_ceil(self.block_len);
        let block_sums = if blocks == 1 { &self.total } else { &self.level_sums[level] };
        let len = len as u32;
        let set = |e| ComputeError::ocl("setting the arguments of scan_blocks", e);
        self.scan_blocks.set_arg("input", input).map_err(set)?;
        self.scan_blocks.set_arg("output", output).map_err(set)?;
        self.scan_blocks.set_arg("len", len).map_err(set)?;
        self.scan_blocks.set_arg("block_sums", block_sums).map_err(set)?;
        // SAFETY: all arguments are set; buffers hold `len` values and one
        // block total per work-group, and the kernel reads and writes no more.
        let cmd = self.scan_blocks.cmd().global_work_size(blocks * self.local_size).local_work_size(self.local_size);
        unsafe { self.events.enqueue_kernel(cmd) }.map_err(|e| ComputeError::ocl("enqueueing scan_blocks", e))?;
        if blocks == 1 {
            return Ok(());
        }
        self.enqueue_level(block_sums, block_sums, blocks, level + 1)?;
        let set = |e| ComputeError::ocl("setting the arguments of add_block_offsets", e);
        self.add_block_offsets.set_arg("output", output).map_err(set)?;
        self.add_block_offsets.set_arg("len", len).map_err(set)?;
        self.add_block_offsets.set_arg("block_offsets", block_sums).map_err(set)?;
        // SAFETY: as for scan_blocks, one block offset per work-group.
        let cmd =
            self.add_block_offsets.cmd().global_work_size(blocks * self.local_size).local_work_size(self.local_size);
        unsafe { self.events.enqueue_kernel(cmd) }.map_err(|e| ComputeError::ocl("enqueueing add_block_offsets", e))
    }

    /// Makes the block-total buffers large enough for `len` values. A shorter
    /// scan needs a prefix of the same levels, each no longer.
    fn reserve(&mut self, len: usize) -> Result<(), ComputeError> {
        if len <= self.capacity {
            return Ok(());
        }
        self.level_sums = level_lens(len, self.block_len)
            .into_iter()
            .map(|level_len| Buffer::builder().queue(self.queue.clone()).len(level_len).build())
            .collect::<Result<_, _>>()
            .map_err(|e| ComputeError::ocl("allocating scan block totals", e))?;
        self.capacity = len;
        Ok(())
    }
}

/// The numbers of block totals of the levels of a scan of `len` values that
/// have more than one block.
fn level_lens(len: usize, block_len: usize) -> Vec<usize> {
    let mut lens = Vec::new();
    let mut blocks = len.div_ceil(block_len);
    while blocks > 1 {
        lens.push(blocks);
        blocks = blocks.div_ceil(block_len);
    }
    lens
}

#[cfg(test)]
mod tests {
    use rand::Rng;

    use super::*;
    use crate::compute::test_rng::seeded_rng;

    fn exclusive_scan_on_cpu(input: &[u32]) -> (Vec<u32>, u32) {
        let mut sum = 0u32;
        let scanned = input
            .iter()
            .map(|&value| {
                let before = sum;
                sum = sum.wrapping_add(value);
                before
            })
            .collect();
        (scanned, sum)
    }

    fn read(buffer: &Buffer<u32>, len: usize) -> Vec<u32> {
        let mut values = vec![0; len];
        if len > 0 {
            buffer.read(&mut values).len(len).enq().unwrap();
        }
        values
    }

    /// A buffer of `len` values (at least one, as OpenCL requires).
    fn upload(cl: &OpenCLSystem, values: &[u32]) -> Buffer<u32> {
        let buffer = Buffer::builder().queue(cl.queue().clone()).len(values.len().max(1)).build().unwrap();
        if !values.is_empty() {
            buffer.write(values).enq().unwrap();
        }
        buffer
    }

    #[test]
    fn level_lengths_shrink_by_the_block_length() {
        assert_eq!(level_lens(1, 4), Vec::<usize>::new());
        assert_eq!(level_lens(4, 4), Vec::<usize>::new());
        assert_eq!(level_lens(5, 4), vec![2]);
        assert_eq!(level_lens(17, 4), vec![5, 2]);
        assert_eq!(level_lens(64, 4), vec![16, 4]);
    }

    /// Exact comparison with the CPU at lengths around one, two and three
    /// levels, in an order that grows and shrinks the scratch, with small
    /// values and with full-range values (sums wrap modulo 2^32).
    #[test]
    fn matches_the_cpu_across_level_boundaries() {
        let (mut rng, seed) = seeded_rng();
        let cl = OpenCLSystem::new(None).unwrap();
        let mut scan = PrefixScan::new(&cl).unwrap();
        let block = scan.block_len;
        let lens =
            [1, 255, 256, 257, block - 1, block, block + 1, 65536 + 3, 3, 1_000_000, block * block + 1, block * 2 + 5];
        for (case, len) in lens.into_iter().enumerate() {
            let bound = if case % 2 == 0 { 1000 } else { u32::MAX };
            let input: Vec<u32> = (0..len).map(|_| rng.random_range(0..=bound)).collect();
            let input_buffer = upload(&cl, &input);
            let output_buffer = upload(&cl, &vec![0xDEAD_BEEF; len + 1]);
            scan.scan_exclusive(&input_buffer, &output_buffer, len).unwrap();
            let (expected, expected_total) = exclusive_scan_on_cpu(&input);
            let output = read(&output_buffer, len + 1);
            let first_wrong = output[..len].iter().zip(&expected).position(|(a, b)| a != b);
            assert_eq!(first_wrong, None, "len {len}, values <= {bound}, seed {seed}");
            assert_eq!(output[len], 0xDEAD_BEEF, "wrote past len {len}, seed {seed}");
            assert_eq!(read(scan.total(), 1)[0], expected_total, "total of len {len}, seed {seed}");
            assert_eq!(read(&input_buffer, len), input, "input changed, len {len}, seed {seed}");
        }
    }

    #[test]
    fn scans_in_place() {
        let (mut rng, seed) = seeded_rng();
        let cl = OpenCLSystem::new(None).unwrap();
        let mut scan = PrefixScan::new(&cl).unwrap();
        let len = 3 * scan.block_len * scan.block_len / 2 + 7;
        let input: Vec<u32> = (0..len).map(|_| rng.random_range(0..16)).collect();
        let buffer = upload(&cl, &input);
        scan.scan_exclusive(&buffer, &buffer, len).unwrap();
        let (expected, expected_total) = exclusive_scan_on_cpu(&input);
        assert!(read(&buffer, len) == expected, "len {len}, seed {seed}");
        assert_eq!(read(scan.total(), 1)[0], expected_total, "seed {seed}");
    }

    #[test]
    fn empty_scan_has_zero_total() {
        let cl = OpenCLSystem::new(None).unwrap();
        let mut scan = PrefixScan::new(&cl).unwrap();
        let buffer = upload(&cl, &[5, 6, 7]);
        scan.scan_exclusive(&buffer, &buffer, 3).unwrap();
        assert_eq!(read(scan.total(), 1), [18]);
        scan.scan_exclusive(&buffer, &buffer, 0).unwrap();
        assert_eq!(read(scan.total(), 1), [0]);
        assert_eq!(read(&buffer, 3), [0, 5, 11]);
    }
}
