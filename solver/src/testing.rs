//! Helpers of the unit tests.

/// A reproducible stream of uniform numbers in [-0.5, 0.5) from `seed`
/// (xorshift64, the top 53 bits).
pub fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}
