//! Building programs whose local arrays are sized at compile time by the
//! work-group size, `LOCAL_SIZE`.

use ocl::Program;
use ocl::core::{self, KernelWorkGroupInfo, KernelWorkGroupInfoResult};

use super::{ComputeError, Defines, KernelSource, OpenCLSystem};

/// Work-group scans and reductions in local memory, shared by the scan and
/// the sort programs.
pub(crate) const WORK_GROUP_SCAN: KernelSource =
    KernelSource { name: "kernels/work_group_scan.cl", text: include_str!("../../../kernels/work_group_scan.cl") };

/// The largest work-group size asked for. It keeps the sort's local arrays
/// within the 32 KiB of local memory every OpenCL 1.2 device offers.
const MAX_LOCAL_SIZE: usize = 256;

/// The largest power of two that is at most `limit` and `MAX_LOCAL_SIZE`
/// (1 when `limit` is 0).
fn local_size_within(limit: usize) -> usize {
    let limit = limit.clamp(1, MAX_LOCAL_SIZE);
    1 << limit.ilog2()
}

/// Builds `sources` with `LOCAL_SIZE` defined as the largest power of two,
/// at most 256, that the device and each of `kernel_names`
/// (`CL_KERNEL_WORK_GROUP_SIZE`) allow, plus `defines_for(local_size)`.
/// Returns the program and its `LOCAL_SIZE`.
pub(crate) fn build_with_local_size(
    cl: &OpenCLSystem,
    sources: &[KernelSource],
    kernel_names: &[&str],
    defines_for: impl Fn(usize) -> Defines,
) -> Result<(Program, usize), ComputeError> {
    let mut local_size = local_size_within(cl.device().max_work_group_size);
    loop {
        let mut defines = defines_for(local_size);
        defines.set("LOCAL_SIZE", local_size);
        let program = cl.build_program(sources, &defines)?;
        let mut allowed = local_size;
        for name in kernel_names {
            allowed = allowed.min(kernel_work_group_size(cl, &program, name)?);
        }
        if allowed >= local_size || local_size == 1 {
            return Ok((program, local_size));
        }
        local_size = local_size_within(allowed);
    }
}

/// The largest power of two, at most `at_most` (and 256), that the device and
/// each of `kernel_names` of a built program allow. Launching with an explicit
/// work-group size matters: left to choose, NVIDIA's driver picks a divisor of
/// the global size, which for sizes like 2 x prime is a handful of work-items.
pub fn fitting_work_group_size(
    cl: &OpenCLSystem,
    program: &Program,
    kernel_names: &[&str],
    at_most: usize,
) -> Result<usize, ComputeError> {
    let mut allowed = cl.device().max_work_group_size.min(at_most);
    for name in kernel_names {
        allowed = allowed.min(kernel_work_group_size(cl, program, name)?);
    }
    Ok(local_size_within(allowed))
}

fn kernel_work_group_size(cl: &OpenCLSystem, program: &Program, name: &str) -> Result<usize, ComputeError> {
    let doing = || format!("querying the work-group size of kernel `{name}`");
    let kernel = core::create_kernel(program, name).map_err(|e| ComputeError::ocl(doing(), e))?;
    match core::get_kernel_work_group_info(&kernel, cl.device().device, KernelWorkGroupInfo::WorkGroupSize) {
        Ok(KernelWorkGroupInfoResult::WorkGroupSize(size)) => Ok(size),
        Ok(other) => Err(ComputeError::ocl(doing(), format!("unexpected answer {other:?}"))),
        Err(e) => Err(ComputeError::ocl(doing(), e)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_sizes_are_powers_of_two_within_the_limits() {
        assert_eq!(local_size_within(0), 1);
        assert_eq!(local_size_within(1), 1);
        assert_eq!(local_size_within(3), 2);
        assert_eq!(local_size_within(192), 128);
        assert_eq!(local_size_within(256), 256);
        assert_eq!(local_size_within(4096), 256);
    }
}
