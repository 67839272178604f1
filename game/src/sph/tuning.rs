//! Launch choices that depend on the device and never change the results.

use engine::compute::{DeviceEntry, DeviceKind};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tuning {
    /// Work-group size of the particle kernels: a power of two, lowered to
    /// what the device and each kernel allow.
    pub work_group: usize,
    /// The neighbour map stored k-major (entry k of particle i at
    /// `k * N + i`), so a GPU's work-items read consecutive entries; else
    /// particle-major (`i * neighbours_to_find + k`), better for CPUs.
    pub interleaved_neighbours: bool,
}

impl Tuning {
    /// The measured best choice for the kind of device (BENCHMARKS.md).
    pub fn for_device(device: &DeviceEntry) -> Self {
        let gpu = device.kind == DeviceKind::Gpu;
        Self { work_group: if gpu { 256 } else { 128 }, interleaved_neighbours: gpu }
    }
}
