//! Property tests (proptest) of the solver's kernels, over generated
//! inputs: one test binary, one module per topic.
//!
//! Inputs are valid by construction (a triangle from a centre, a size and
//! two angles; a spring state from a strength set and a point of force
//! space), never by filtering. Expected values come from the physics (the
//! Mohr-Coulomb envelope, Newton's third law, energy, the eigenvalues of
//! the linear system), not from the code under test. Tolerances are
//! relative and sized by the round-off of the quantities compared; each
//! says why.
//!
//! * [`failure`]: Mohr-Coulomb with a tension cut-off, on the kernel and
//!   through the spring forces;
//! * [`softening`]: the softening interface law's energy, damage,
//!   envelope and unloading;
//! * [`contact`]: semi-spring contact, and whole steps of a free assembly;
//! * [`element`]: the corotational triangle;
//! * [`timestep`]: the stable step against the model's eigenvalues;
//! * [`meshing`]: scene validation and the built-in mesher.
//!
//! A failing case is written next to its module, as
//! `<module>.proptest-regressions`, and replayed first on every later run:
//! commit those files. `PROPTEST_CASES` overrides every property's case
//! count. The cases are drawn from a fixed seed unless `PROPTEST_RNG_SEED`
//! says otherwise (`random` for new cases each run: [`seed`]).

// Numerical checks index several arrays with one loop variable (as the
// library does).
#![allow(clippy::needless_range_loop)]

#[path = "../common/seed.rs"]
mod seed;

mod contact;
mod element;
mod failure;
mod meshing;
mod softening;
mod timestep;

use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence};

/// The configuration of a property: `cases` cases unless `PROPTEST_CASES`
/// says otherwise; failures persisted next to the test source.
pub fn config(cases: u32) -> Config {
    let base = Config::default();
    let cases = if std::env::var_os("PROPTEST_CASES").is_some() { base.cases } else { cases };
    Config {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("proptest-regressions"))),
        rng_seed: seed::rng_seed(),
        ..base
    }
}

/// A log-uniform value in `[lo, hi]` (`0 < lo < hi`): every decade as likely.
pub fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.log10()..=hi.log10()).prop_map(|e| 10f64.powf(e))
}

/// Round-off unit.
pub const EPS: f64 = f64::EPSILON;

/// Rotate `p` by the angle whose sine and cosine are `(s, c)`.
pub fn rotate(p: [f64; 2], (s, c): (f64, f64)) -> [f64; 2] {
    [c * p[0] - s * p[1], s * p[0] + c * p[1]]
}

pub fn norm(p: [f64; 2]) -> f64 {
    p[0].hypot(p[1])
}

/// A triangle, counter-clockwise by construction: inner angles `alpha` at
/// the first vertex and `beta` at the second (radians, `alpha + beta < pi`),
/// first edge of length `size` turned `theta` from +x, the centroid at
/// `centre`.
pub fn triangle(centre: [f64; 2], size: f64, theta: f64, alpha: f64, beta: f64) -> [[f64; 2]; 3] {
    // Law of sines: the apex at distance size sin(beta) / sin(alpha + beta)
    // from the first vertex, at angle alpha.
    let r = size * beta.sin() / (alpha + beta).sin();
    let local = [[0.0, 0.0], [size, 0.0], [r * alpha.cos(), r * alpha.sin()]];
    let g = [(local[0][0] + local[1][0] + local[2][0]) / 3.0, (local[0][1] + local[1][1] + local[2][1]) / 3.0];
    let sc = theta.sin_cos();
    local.map(|p| {
        let q = rotate([p[0] - g[0], p[1] - g[1]], sc);
        [q[0] + centre[0], q[1] + centre[1]]
    })
}

/// Triangle shape: inner angles `(alpha, beta)`, each of the three at least
/// `min_deg` degrees.
pub fn angles(min_deg: f64) -> impl Strategy<Value = (f64, f64)> {
    let m = min_deg.to_radians();
    // alpha in [m, pi - 2m], then beta in [m, pi - alpha - m]: the third
    // angle pi - alpha - beta is then at least m.
    (m..=std::f64::consts::PI - 2.0 * m, 0.0..=1.0f64).prop_map(move |(a, u)| {
        let b = m + u * (std::f64::consts::PI - a - 2.0 * m);
        (a, b)
    })
}
