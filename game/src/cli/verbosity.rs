//! How much `sph` says on stderr, set once by `-q` / `-v` (as cargo's and
//! ripgrep's): quiet prints only errors and the reason a run failed;
//! normal adds progress, notes and results; verbose adds what the step was
//! built with.

use std::sync::atomic::{AtomicU8, Ordering};

/// The levels, lowest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Verbosity {
    Quiet = 0,
    Normal = 1,
    Verbose = 2,
}

static LEVEL: AtomicU8 = AtomicU8::new(Verbosity::Normal as u8);

impl Verbosity {
    /// From the flags: `-q` wins, each `-v` adds one (two or more are verbose).
    pub fn from_flags(quiet: bool, verbose: u8) -> Self {
        match (quiet, verbose) {
            (true, _) => Verbosity::Quiet,
            (false, 0) => Verbosity::Normal,
            (false, _) => Verbosity::Verbose,
        }
    }

    pub fn set(self) {
        LEVEL.store(self as u8, Ordering::Relaxed);
    }

    pub fn current() -> Self {
        match LEVEL.load(Ordering::Relaxed) {
            0 => Verbosity::Quiet,
            1 => Verbosity::Normal,
            _ => Verbosity::Verbose,
        }
    }
}

/// Whether messages of `level` are printed.
pub fn shows(level: Verbosity) -> bool {
    Verbosity::current() >= level
}

/// A progress line, note or result (not printed with `-q`).
macro_rules! say {
    ($($arg:tt)*) => {
        if $crate::cli::verbosity::shows($crate::cli::verbosity::Verbosity::Normal) {
            eprintln!($($arg)*);
        }
    };
}

/// A detail only `-v` asks for.
macro_rules! detail {
    ($($arg:tt)*) => {
        if $crate::cli::verbosity::shows($crate::cli::verbosity::Verbosity::Verbose) {
            eprintln!($($arg)*);
        }
    };
}

pub(crate) use {detail, say};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quiet_wins_and_one_v_is_verbose() {
        assert_eq!(Verbosity::from_flags(true, 2), Verbosity::Quiet);
        assert_eq!(Verbosity::from_flags(false, 0), Verbosity::Normal);
        assert_eq!(Verbosity::from_flags(false, 1), Verbosity::Verbose);
        assert!(Verbosity::Verbose > Verbosity::Normal && Verbosity::Normal > Verbosity::Quiet);
    }
}
