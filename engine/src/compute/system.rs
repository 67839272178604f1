//! The OpenCL system: one device, its context and an in-order queue.

use ocl::enums::{ProgramBuildInfo, ProgramBuildInfoResult};
use ocl::flags::CommandQueueProperties;
use ocl::{Context, Program, Queue};

use super::device::{self, DeviceEntry};
use super::{ComputeError, Defines, KernelSource};

/// Owns the context and queue of the chosen device. Everything built from
/// it (programs, buffers) frees itself on drop.
#[derive(Clone)]
pub struct OpenCLSystem {
    entry: DeviceEntry,
    context: Context,
    queue: Queue,
    notice: Option<String>,
}

impl OpenCLSystem {
    /// Opens the device whose `platform / device` label contains `wanted`, or
    /// the preferred default (a GPU, else the first device) when `None`.
    pub fn new(wanted: Option<&str>) -> Result<Self, ComputeError> {
        Self::nth(wanted, 0)
    }

    /// As [`OpenCLSystem::new`], on the `nth` of the devices that fit the
    /// wish ([`device::choose`]): a rank's own device on a host of several.
    pub fn nth(wanted: Option<&str>, nth: usize) -> Result<Self, ComputeError> {
        let devices = device::list_devices()?;
        let (entry, notice) = device::choose(devices, wanted, nth)?;
        let context = Context::builder()
            .platform(entry.platform)
            .devices(entry.device)
            .build()
            .map_err(|e| ComputeError::ocl(format!("creating a context on {}", entry.label()), e))?;
        let queue = Queue::new(&context, entry.device, Some(CommandQueueProperties::PROFILING_ENABLE))
            .map_err(|e| ComputeError::ocl("creating a command queue", e))?;
        Ok(Self { entry: entry.clone(), context, queue, notice })
    }

    pub fn device(&self) -> &DeviceEntry {
        &self.entry
    }

    /// A message for the user when the choice fell back (e.g. no GPU).
    pub fn notice(&self) -> Option<&str> {
        self.notice.as_deref()
    }

    pub fn context(&self) -> &Context {
        &self.context
    }

    pub fn queue(&self) -> &Queue {
        &self.queue
    }

    /// Builds a program from one or more sources (concatenated in order)
    /// with the given definitions, keeping the kernels' argument names
    /// (`-cl-kernel-arg-info`). A failed build returns the compiler's log
    /// and the names of the sources. Options in the environment variable
    /// `SPH_CL_OPTIONS` are added to every build (e.g. `-cl-opt-disable`, to
    /// tell a device's compiler from its numerics).
    pub fn build_program(&self, sources: &[KernelSource], defines: &Defines) -> Result<Program, ComputeError> {
        let name = sources.iter().map(|s| s.name).collect::<Vec<_>>().join(" + ");
        let mut builder = Program::builder();
        for source in sources {
            // A #line directive keeps the compiler's line numbers those of the file.
            builder.src(format!("#line 1 \"{}\"\n{}\n", source.name, source.text));
        }
        let extra = std::env::var("SPH_CL_OPTIONS").unwrap_or_default();
        builder.devices(self.entry.device).cmplr_opt(format!("-cl-kernel-arg-info {} {extra}", defines.options()));
        builder.build(&self.context).map_err(|e| ComputeError::Build {
            program: name,
            device: self.entry.label(),
            log: build_log(&e.to_string()),
        })
    }

    /// The build log of a built program (warnings), empty when there are none.
    pub fn build_warnings(&self, program: &Program) -> String {
        match program.build_info(self.entry.device, ProgramBuildInfo::BuildLog) {
            Ok(ProgramBuildInfoResult::BuildLog(log)) => log.trim().to_string(),
            _ => String::new(),
        }
    }

    /// Blocks until every command queued so far has finished.
    pub fn finish(&self) -> Result<(), ComputeError> {
        self.queue.finish().map_err(|e| ComputeError::ocl("waiting for the queue", e))
    }
}

/// `ocl` wraps the compiler log in its own framing; keep the log itself.
fn build_log(error: &str) -> String {
    error.trim().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: KernelSource = KernelSource {
        name: "test/scale.cl",
        text: "__kernel void scale(__global float* x) { x[get_global_id(0)] *= FACTOR; }",
    };
    const BAD: KernelSource = KernelSource {
        name: "test/broken.cl",
        text: "__kernel void broken(__global float* x) {\n  x[0] = undefined_name;\n}",
    };

    #[test]
    fn builds_with_defines_and_runs() {
        let cl = OpenCLSystem::new(None).expect("an OpenCL device (PoCL in CI)");
        let mut defines = Defines::new();
        defines.set_float("FACTOR", 2.5);
        let program = cl.build_program(&[GOOD], &defines).unwrap();
        let data = [1.0f32, -2.0, 4.0];
        let buffer = ocl::Buffer::builder().queue(cl.queue().clone()).len(3).copy_host_slice(&data).build().unwrap();
        let kernel = ocl::Kernel::builder()
            .program(&program)
            .name("scale")
            .queue(cl.queue().clone())
            .global_work_size(3)
            .arg(&buffer)
            .build()
            .unwrap();
        unsafe { kernel.enq().unwrap() };
        let mut out = vec![0.0f32; 3];
        buffer.read(&mut out).enq().unwrap();
        assert_eq!(out, vec![2.5, -5.0, 10.0]);
    }

    #[test]
    fn build_failure_shows_the_log_and_the_file() {
        let cl = OpenCLSystem::new(None).unwrap();
        let err = cl.build_program(&[BAD], &Defines::new()).unwrap_err().to_string();
        assert!(err.contains("test/broken.cl"), "{err}");
        assert!(err.contains("undefined_name"), "{err}");
    }

    #[test]
    fn unknown_device_lists_the_available_ones() {
        let err = OpenCLSystem::new(Some("no-such-device-xyz")).err().unwrap().to_string();
        assert!(err.contains("no-such-device-xyz") && err.contains(" / "), "{err}");
    }
}
