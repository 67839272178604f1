//! Kernels bound by the names of their arguments. A kernel's signature in
//! kernels/*.cl is its only declaration: the host asks the compiled program
//! for each argument's name and binds it through one map from names to
//! buffers and values (`Buffers::binding`), so a host argument list cannot
//! drift from the source, and an argument no map entry knows fails the
//! build of the pipeline with its kernel and name.

use ocl::core::{self, KernelArgInfo, KernelArgInfoResult, KernelInfo, KernelInfoResult};
use ocl::prm::{Float4, Uint2};
use ocl::{Buffer, Kernel, Program, Queue};

use engine::compute::ComputeError;

use super::StepRecord;

/// What an argument is bound to.
pub enum Binding<'a> {
    Float4s(&'a Buffer<Float4>),
    Floats(&'a Buffer<f32>),
    Uints(&'a Buffer<u32>),
    Ints(&'a Buffer<i32>),
    Uint2s(&'a Buffer<Uint2>),
    Records(&'a Buffer<StepRecord>),
    Uint(u32),
    Float(f32),
}

/// A kernel with its argument names, in order.
pub struct NamedKernel {
    name: &'static str,
    kernel: Kernel,
    args: Vec<String>,
}

/// The argument names of kernel `name` of `program`, from the compiler
/// (the program is built with `-cl-kernel-arg-info`).
pub fn argument_names(program: &Program, name: &str) -> Result<Vec<String>, ComputeError> {
    let doing = || format!("reading the arguments of kernel `{name}`");
    let core = core::create_kernel(program, name).map_err(|e| ComputeError::ocl(doing(), e))?;
    let count = match core::get_kernel_info(&core, KernelInfo::NumArgs) {
        Ok(KernelInfoResult::NumArgs(count)) => count,
        Ok(other) => return Err(ComputeError::ocl(doing(), format!("unexpected answer {other:?}"))),
        Err(e) => return Err(ComputeError::ocl(doing(), e)),
    };
    (0..count)
        .map(|index| match core::get_kernel_arg_info(&core, index, KernelArgInfo::Name, None) {
            Ok(KernelArgInfoResult::Name(name)) => Ok(name),
            Ok(other) => Err(ComputeError::ocl(doing(), format!("unexpected answer {other:?}"))),
            Err(e) => Err(ComputeError::ocl(doing(), e)),
        })
        .collect()
}

impl NamedKernel {
    /// Kernel `name` of `program` on `queue`, every argument bound by `bind`.
    pub fn new<'a>(
        program: &Program,
        queue: &Queue,
        name: &'static str,
        bind: impl Fn(&str) -> Option<Binding<'a>>,
    ) -> Result<Self, ComputeError> {
        let args = argument_names(program, name)?;
        let mut builder = Kernel::builder();
        builder.program(program).name(name).queue(queue.clone());
        for arg in &args {
            match bind(arg).ok_or_else(|| unknown(name, arg))? {
                Binding::Float4s(b) => builder.arg(b),
                Binding::Floats(b) => builder.arg(b),
                Binding::Uints(b) => builder.arg(b),
                Binding::Ints(b) => builder.arg(b),
                Binding::Uint2s(b) => builder.arg(b),
                Binding::Records(b) => builder.arg(b),
                Binding::Uint(v) => builder.arg(v),
                Binding::Float(v) => builder.arg(v),
            };
        }
        let kernel = builder.build().map_err(|e| ComputeError::ocl(format!("creating kernel {name}"), e))?;
        Ok(Self { name, kernel, args })
    }

    pub fn name(&self) -> &'static str {
        self.name
    }

    pub fn kernel(&self) -> &Kernel {
        &self.kernel
    }

    /// Whether the kernel has an argument of this name.
    pub fn has(&self, arg: &str) -> bool {
        self.args.iter().any(|a| a == arg)
    }

    /// Binds the arguments named in `names` anew through `bind` (after the
    /// buffers behind those names were swapped).
    pub fn rebind<'a>(&self, names: &[&str], bind: impl Fn(&str) -> Option<Binding<'a>>) -> Result<(), ComputeError> {
        for (index, arg) in self.args.iter().enumerate().filter(|(_, a)| names.contains(&a.as_str())) {
            let binding = bind(arg).ok_or_else(|| unknown(self.name, arg))?;
            self.set(index as u32, binding)?;
        }
        Ok(())
    }

    /// Sets the argument `arg` (which the kernel must have).
    pub fn set_arg(&self, arg: &str, value: Binding) -> Result<(), ComputeError> {
        let index = self.args.iter().position(|a| a == arg).ok_or_else(|| unknown(self.name, arg))?;
        self.set(index as u32, value)
    }

    fn set(&self, index: u32, value: Binding) -> Result<(), ComputeError> {
        let k = &self.kernel;
        match value {
            Binding::Float4s(b) => k.set_arg(index, b),
            Binding::Floats(b) => k.set_arg(index, b),
            Binding::Uints(b) => k.set_arg(index, b),
            Binding::Ints(b) => k.set_arg(index, b),
            Binding::Uint2s(b) => k.set_arg(index, b),
            Binding::Records(b) => k.set_arg(index, b),
            Binding::Uint(v) => k.set_arg(index, v),
            Binding::Float(v) => k.set_arg(index, v),
        }
        .map_err(|e| ComputeError::ocl(format!("setting argument {} of {}", self.args[index as usize], self.name), e))
    }
}

fn unknown(kernel: &str, arg: &str) -> ComputeError {
    ComputeError::ocl(format!("binding kernel {kernel}"), format!("no buffer or value is known by the name `{arg}`"))
}
