//! The exit codes of `sph`, the one place that owns them (the README's
//! table lists them):
//!
//! | code | meaning |
//! |---|---|
//! | 0 | done |
//! | 1 | an error in the input or the environment (a file, an output, the device) |
//! | 2 | a usage error (the arguments; clap's own code) |
//! | 3 | a run went unstable (the outputs say where) |
//! | 4 | interrupted (SIGINT or SIGTERM; the outputs hold what was done) |
//! | 5 | no OpenCL platform (nothing to run on; the message says what to install) |

use std::process::ExitCode;

use engine::compute::ComputeError;

use crate::error::GameError;
use crate::sph::End;

pub const DONE: u8 = 0;
pub const ERROR: u8 = 1;
pub const USAGE: u8 = 2;
pub const UNSTABLE: u8 = 3;
pub const INTERRUPTED: u8 = 4;
pub const NO_PLATFORM: u8 = 5;

/// The code a driven run ends with: done, unstable or interrupted.
pub fn ended(end: &End) -> ExitCode {
    ExitCode::from(match end {
        End::Finished => DONE,
        End::Unstable(_) => UNSTABLE,
        End::Interrupted => INTERRUPTED,
    })
}

/// The code a run that finished ends with: `UNSTABLE` unless every run was stable.
pub fn finished(stable: bool) -> ExitCode {
    ExitCode::from(if stable { DONE } else { UNSTABLE })
}

/// The code an error ends `sph` with.
pub fn for_error(error: &GameError) -> ExitCode {
    ExitCode::from(match error {
        GameError::Compute(ComputeError::NoPlatform) => NO_PLATFORM,
        GameError::Usage(_) => USAGE,
        _ => ERROR,
    })
}
