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

/// The coarse single flaw (8 mm elements), built and not yet stepped: a
/// loaded body of the paper's kind for tests that step a few hundred times.
pub fn loaded_block() -> crate::Simulation {
    let text = crate::scene::builtin::text("single-flaw").unwrap().replacen(
        "element_size = 0.0026",
        "element_size = 0.008",
        1,
    );
    let scene = crate::Scene::from_toml(&text, "single-flaw (coarse)", std::path::Path::new(".")).unwrap();
    crate::run::build(&scene).unwrap().1
}
