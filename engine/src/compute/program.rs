//! OpenCL C sources embedded in the binary and the `-D` options they are built with.

use std::collections::BTreeMap;
use std::fmt::Display;

/// An OpenCL C source file, embedded with `include_str!` so binaries run
/// anywhere (the H100 machine has no checkout of `kernels/`).
#[derive(Clone, Copy, Debug)]
pub struct KernelSource {
    /// The file name, shown in build errors (`kernels/sort.cl`).
    pub name: &'static str,
    pub text: &'static str,
}

/// Preprocessor definitions a program is built with: the model a scene
/// chooses is compiled in, so unused terms cost nothing at run time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Defines(BTreeMap<String, String>);

impl Defines {
    pub fn new() -> Self {
        Self::default()
    }

    /// Defines `name` as `value` (`-D name=value`).
    pub fn set(&mut self, name: &str, value: impl Display) -> &mut Self {
        self.0.insert(name.to_string(), value.to_string());
        self
    }

    /// Defines a float constant, always written with a decimal point and `f`
    /// suffix so OpenCL C reads it as a `float`.
    pub fn set_float(&mut self, name: &str, value: f64) -> &mut Self {
        self.set(name, format!("{value:e}f"))
    }

    /// Defines `name` as a flag (`-D name`).
    pub fn flag(&mut self, name: &str) -> &mut Self {
        self.set(name, 1)
    }

    /// The compiler options string.
    pub fn options(&self) -> String {
        self.0.iter().map(|(k, v)| format!("-D {k}={v}")).collect::<Vec<_>>().join(" ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_are_sorted_and_floats_are_float_literals() {
        let mut d = Defines::new();
        d.set("B", 3).set_float("A", 0.5).flag("C");
        assert_eq!(d.options(), "-D A=5e-1f -D B=3 -D C=1");
    }
}
