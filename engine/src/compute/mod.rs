//! `OpenCLSystem`: device choice, context, queue and program builds with
//! readable build logs, over the `ocl` crate.

mod device;
mod error;
mod program;
mod system;

pub use device::{DeviceEntry, DeviceKind, list_devices};
pub use error::ComputeError;
pub use program::{Defines, KernelSource};
pub use system::OpenCLSystem;
