//! `OpenCLSystem`: device choice, context, queue and program builds with
//! readable build logs, over the `ocl` crate; and the generic device
//! primitives built on it: an exclusive prefix scan and a stable radix sort.

mod device;
mod error;
mod event_log;
mod program;
mod radix_sort;
mod scan;
mod system;
#[cfg(test)]
mod test_rng;
mod work_group;

pub use work_group::fitting_work_group_size;

pub use device::{DeviceEntry, DeviceKind, list_devices};
pub use error::ComputeError;
pub use event_log::EventLog;
pub use program::{Defines, KernelSource};
pub use radix_sort::RadixSort;
pub use scan::PrefixScan;
pub use system::OpenCLSystem;
