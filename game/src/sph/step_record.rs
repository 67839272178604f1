//! The record the device keeps of the step (kernels/step_control.cl): the
//! clock, the time step, the health of the current state and the status of
//! the batch of steps in flight. Declared here once; the OpenCL C
//! declaration and the codes the kernels compare with are generated from it.

use engine::compute::{Defines, KernelSource};

use super::Health;

/// Declares a `#[repr(C)]` struct of 4-byte fields and its OpenCL C twin.
macro_rules! device_record {
    ($(#[$meta:meta])* pub struct $name:ident { $($(#[$field_meta:meta])* pub $field:ident: $ty:tt,)* }) => {
        $(#[$meta])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        pub struct $name {
            $($(#[$field_meta])* pub $field: $ty,)*
        }

        impl $name {
            /// The OpenCL C declaration, field for field.
            pub const DECLARATION: &'static str =
                concat!("typedef struct {\n", $("    ", c_type!($ty), " ", stringify!($field), ";\n",)* "} ", stringify!($name), ";\n");

            /// The fields' bits, in order (a checkpoint stores them).
            pub fn to_words(&self) -> Vec<u32> {
                vec![$(to_word!($ty, self.$field),)*]
            }

            /// The record of `to_words`, or `None` for a wrong word count.
            pub fn from_words(words: &[u32]) -> Option<Self> {
                let mut words = words.iter().copied();
                let record = Self { $($field: from_word!($ty, words.next()?),)* };
                words.next().is_none().then_some(record)
            }
        }
    };
}

macro_rules! to_word {
    (f32, $value:expr) => {
        $value.to_bits()
    };
    (u32, $value:expr) => {
        $value
    };
}

macro_rules! from_word {
    (f32, $word:expr) => {
        f32::from_bits($word)
    };
    (u32, $word:expr) => {
        $word
    };
}

macro_rules! c_type {
    (f32) => {
        "float"
    };
    (u32) => {
        "uint"
    };
}

device_record! {
    /// One record per simulation, read by the host once per batch.
    pub struct StepRecord {
        /// Simulated time = `time_hi + time_lo` s, a double-single sum of the steps taken.
        pub time_hi: f32,
        pub time_lo: f32,
        /// The time step the next integrate takes, before the back-off.
        pub next_dt: f32,
        /// The time step the last step took.
        pub last_dt: f32,
        /// The factor on `next_dt`: 1, or 2^-k while a failed step is retried.
        pub backoff: f32,
        /// Steps taken in the current batch.
        pub steps: u32,
        /// A [`StepStatus`] code.
        pub status: u32,
        /// A [`WatchCode`] when the status is failed.
        pub cause: u32,
        /// The batch stops at the first step reaching `target_hi + target_lo` s.
        pub target_hi: f32,
        pub target_lo: f32,
        pub max_speed: f32,
        pub max_acceleration: f32,
        pub max_compression: f32,
        pub kinetic_energy: f32,
        pub potential_energy: f32,
        pub non_finite: u32,
        pub escaped: u32,
        /// DFSPH (kernels/dfsph.cl): the solve in flight's iterations so
        /// far, whether it is done (1), its last mean error, and whether
        /// this step's density solve ended unconverged (1; the watch fails
        /// the step).
        pub solve_iterations: u32,
        pub solve_done: u32,
        pub solve_error: f32,
        pub solve_failed: u32,
        /// Whether a solve of this step ran out of the iterations the host
        /// enqueued before it was done (1; the host runs the step again with all).
        pub solve_short: u32,
        /// Over the batch's steps: the density solves' iterations (sum and
        /// most in one step), the divergence solves' likewise, the
        /// divergence solves that ended unconverged, and the last density
        /// solve's final mean error (rho/rho0 - 1 averaged over the fluid).
        pub density_iterations: u32,
        pub density_iterations_max: u32,
        pub divergence_iterations: u32,
        pub divergence_iterations_max: u32,
        pub divergence_unconverged: u32,
        pub density_error: f32,
    }
}

// SAFETY: a plain `#[repr(C)]` struct of f32 and u32 fields, no padding,
// valid for every bit pattern; `Default` is all zeros.
unsafe impl ocl::OclPrm for StepRecord {}

/// The state of a batch of steps on the device.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepStatus {
    Running = 0,
    /// A step reached the batch's target time; the rest changed nothing.
    Reached = 1,
    /// A step failed the watch; the state is the failed one.
    Failed = 2,
}

/// The watch's verdict on the device: none, or the cause it found first, in
/// the order it checks them (`Watch::cause_of` reads it back).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WatchCode {
    None = 0,
    NonFinite = 1,
    DensityRunaway = 2,
    Escaped = 3,
    EnergyGrowth = 4,
    /// DFSPH's density solve ended unconverged after its most iterations.
    Unconverged = 5,
    /// A DFSPH solve needed more iterations than the host enqueued: not an
    /// instability, the step is run again with all of them.
    SolverBudget = 6,
}

impl WatchCode {
    /// Every code with the name the kernels know it by.
    const ALL: [(WatchCode, &'static str); 7] = [
        (WatchCode::None, "WATCH_NONE"),
        (WatchCode::NonFinite, "WATCH_NON_FINITE"),
        (WatchCode::DensityRunaway, "WATCH_DENSITY_RUNAWAY"),
        (WatchCode::Escaped, "WATCH_ESCAPED"),
        (WatchCode::EnergyGrowth, "WATCH_ENERGY_GROWTH"),
        (WatchCode::Unconverged, "WATCH_UNCONVERGED"),
        (WatchCode::SolverBudget, "WATCH_SOLVER_BUDGET"),
    ];
}

/// The record's declaration as a source the kernels are built after.
pub const STEP_RECORD_SOURCE: KernelSource =
    KernelSource { name: "StepRecord (game/src/sph/step_record.rs)", text: StepRecord::DECLARATION };

impl StepRecord {
    /// The record of a simulation at time 0, running, with no target.
    pub fn start() -> Self {
        Self { backoff: 1.0, target_hi: f32::INFINITY, ..Self::default() }
    }

    /// Simulated seconds.
    pub fn time(&self) -> f64 {
        self.time_hi as f64 + self.time_lo as f64
    }

    /// `time` as the (hi, lo) pair the device compares with.
    pub fn split_time(time: f64) -> (f32, f32) {
        if !time.is_finite() {
            return (f32::INFINITY, 0.0);
        }
        let hi = time as f32;
        (hi, (time - hi as f64) as f32)
    }

    pub fn status(&self) -> StepStatus {
        match self.status {
            0 => StepStatus::Running,
            1 => StepStatus::Reached,
            _ => StepStatus::Failed,
        }
    }

    /// The health the record holds (of the current state).
    pub fn health(&self) -> Health {
        Health {
            max_speed: self.max_speed as f64,
            max_acceleration: self.max_acceleration as f64,
            max_compression: self.max_compression as f64,
            non_finite: self.non_finite as u64,
            escaped: self.escaped as u64,
            kinetic_energy: self.kinetic_energy as f64,
            potential_energy: self.potential_energy as f64,
        }
    }

    /// The defines of the status and watch codes.
    pub fn defines(defines: &mut Defines) {
        for (status, name) in [
            (StepStatus::Running, "STEP_RUNNING"),
            (StepStatus::Reached, "STEP_REACHED"),
            (StepStatus::Failed, "STEP_FAILED"),
        ] {
            defines.set(name, status as u32);
        }
        for (code, name) in WatchCode::ALL {
            defines.set(name, code as u32);
        }
    }

    /// The watch's verdict the record holds.
    pub fn watch_code(&self) -> WatchCode {
        WatchCode::ALL.iter().map(|&(code, _)| code).find(|&code| code as u32 == self.cause).unwrap_or(WatchCode::None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_declaration_lists_every_field_in_order() {
        let declaration = StepRecord::DECLARATION;
        assert!(declaration.starts_with("typedef struct {\n    float time_hi;\n    float time_lo;\n"));
        assert!(declaration.contains("    uint status;\n"));
        assert!(declaration.ends_with("    float density_error;\n} StepRecord;\n"));
        // four-byte fields and nothing else: the C struct has no padding either
        assert_eq!(declaration.matches(";\n").count() - 1, size_of::<StepRecord>() / 4);
    }

    #[test]
    fn time_splits_into_a_pair_that_adds_back() {
        for t in [0.0, 1e-5, 0.1, 1.0 / 3.0, 6.0 - 1e-9, 123.456789] {
            let (hi, lo) = StepRecord::split_time(t);
            let record = StepRecord { time_hi: hi, time_lo: lo, ..StepRecord::start() };
            assert!((record.time() - t).abs() < 1e-13 * t.max(1.0), "{t}");
        }
        assert_eq!(StepRecord::split_time(f64::INFINITY), (f32::INFINITY, 0.0));
    }
}
