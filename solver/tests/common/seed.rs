//! The random seed of the property tests: fixed, so that a test run is the
//! same run each time (the correctness gate in CI does not depend on luck),
//! unless `PROPTEST_RNG_SEED` names another (a number, or `random` for a
//! fresh one each run, which is how new cases are explored). Failures found
//! either way are written to the `*.proptest-regressions` files and
//! replayed first on every later run.

use proptest::test_runner::RngSeed;

/// The seed of a run with `PROPTEST_RNG_SEED` unset.
pub const GATE_SEED: u64 = 0x5eed_fde3;

/// The seed to run with.
pub fn rng_seed() -> RngSeed {
    match std::env::var("PROPTEST_RNG_SEED").as_deref() {
        Err(_) => RngSeed::Fixed(GATE_SEED),
        Ok("random") => RngSeed::Random,
        Ok(v) => RngSeed::Fixed(
            v.parse().unwrap_or_else(|_| panic!("PROPTEST_RNG_SEED must be a number or `random`, got `{v}`")),
        ),
    }
}
