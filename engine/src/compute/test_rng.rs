//! Random inputs for kernel tests: a fresh seed each run, or the seed in
//! `ENGINE_TEST_SEED` to repeat a failure. Tests print the seed when they fail.

use rand::SeedableRng;
use rand::rngs::StdRng;

/// A generator and its seed.
pub(crate) fn seeded_rng() -> (StdRng, u64) {
    let seed = match std::env::var("ENGINE_TEST_SEED") {
        Ok(text) => text.parse().expect("ENGINE_TEST_SEED must be a u64"),
        Err(_) => rand::random(),
    };
    (StdRng::seed_from_u64(seed), seed)
}
