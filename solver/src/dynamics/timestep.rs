//! The stable time step (seed eqs. 12-14, after UDEC), by Gershgorin.
//!
//! Central differences on `M a = -K u` are stable while
//! `dt < 2 / omega_max`, `omega_max^2 = lambda_max(M^-1 K)`. With a
//! diagonal (lumped) mass, Gershgorin's theorem bounds
//!
//! ```text
//! lambda_max <= max over dofs r of  k_r / m_r,   k_r = sum_c |K_rc|
//! ```
//!
//! so each node i has its own limit `dt_i = 2 sqrt(m_i / k_i)` (seed eq. 12,
//! with `k_i` the largest absolute row sum of its two dofs) and
//! `dt = safety * min_i dt_i` is stable for the linear system whatever the
//! mesh. `k_i` sums the linear CST stiffness `A t B^T D B` of the node's
//! element and, for every end spring at the node, the bound
//! `2 (max(kn, ks) + |kn - ks| / 2)` of its row sum over all orientations
//! (twice that for a spring that is already broken: it acts through
//! semi-springs that interpolate between the nodes of both faces).
//! The block criterion of eq. 13 (`2 f sqrt(M_min/K_max)`, f about 0.1) is
//! meant for rigid blocks; for deformable elements this nodal bound is the
//! sharper one and is what is used. The bound is an upper bound on the
//! frequency, so the true limit (measured by bisection in the tests) lies
//! above the computed step.

use crate::element::cst::linear_stiffness;
use crate::error::SolverError;
use crate::model::Model;
use crate::scene::{TimeControl, UnstableDt};

/// The time step in use and its limit, s, and the node whose limit is the
/// smallest.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TimeStep {
    pub dt: f64,
    /// The computed stability limit: the Gershgorin bound divided by
    /// `sqrt(1 + alpha)` for local damping ([`damped_limit`]), before any
    /// safety factor.
    pub limit: f64,
    pub node: u32,
}

/// The limit `free` (s) of an undamped step lowered for local damping of
/// coefficient `alpha`: the damping adds up to `alpha |F|` to a
/// decelerating node's force, which acts as a stiffness up to
/// `(1 + alpha)` times the elastic one.
pub fn damped_limit(free: f64, alpha: f64) -> f64 {
    free / (1.0 + alpha).sqrt()
}

/// Per-node Gershgorin limits `2 sqrt(m_i / k_i)`, s.
pub fn nodal_limits(model: &Model, lame: (f64, f64), t: f64, kn: f64, ks: f64) -> Vec<f64> {
    let n = model.nodes.len();
    let mut row = vec![[0.0f64; 2]; n];
    for e in 0..model.elements.len() {
        let k = linear_stiffness(&model.elements.grad[e], model.elements.area[e], lame, t);
        for (r, krow) in k.iter().enumerate() {
            let s: f64 = krow.iter().map(|v| v.abs()).sum();
            row[3 * e + r / 2][r % 2] += s;
        }
    }
    let spring = 2.0 * (kn.max(ks) + 0.5 * (kn - ks).abs());
    let ifs = &model.interfaces;
    for i in 0..ifs.len() {
        for k in 0..2 {
            // A broken spring is a contact whose semi-springs interpolate
            // between two nodes on each side: its row sums reach up to twice
            // the bonded spring's.
            let bound = if ifs.state[i][k].is_intact() { spring } else { 2.0 * spring };
            for node in [ifs.a[i][k], ifs.b[i][k]] {
                row[node as usize][0] += bound;
                row[node as usize][1] += bound;
            }
        }
    }
    (0..n)
        .map(|i| {
            let k = row[i][0].max(row[i][1]);
            2.0 * (model.nodes.mass[i] / k).sqrt()
        })
        .collect()
}

/// The smallest nodal limit when each node also carries the stiffness
/// `extra[i]` (N/m, added to its Gershgorin row sum `k_i = 4 m_i / dt_i^2`),
/// s: the contact of free faces.
pub fn limit_with_extra(model: &Model, lame: (f64, f64), t: f64, kn: f64, ks: f64, extra: &[f64]) -> f64 {
    let lim = nodal_limits(model, lame, t, kn, ks);
    let mut best = f64::INFINITY;
    for (i, &d) in lim.iter().enumerate() {
        let k = 4.0 * model.nodes.mass[i] / (d * d) + extra[i];
        best = best.min(2.0 * (model.nodes.mass[i] / k).sqrt());
    }
    best
}

/// A scene's step (s) for the limit `limit`: its `time.dt` where it gives
/// one (above the limit an error, or `safety` times the limit with a
/// warning when `time.unstable_dt = "clamp"`), else `safety` times the
/// limit.
pub fn scene_dt(time: &TimeControl, limit: f64) -> Result<f64, SolverError> {
    match time.dt {
        Some(dt) if dt > limit => match time.unstable_dt {
            UnstableDt::Error => Err(SolverError::UnstableTimeStep { dt, limit }),
            UnstableDt::Clamp => {
                eprintln!(
                    "warning: time.dt = {dt:e} s is above the stability limit {limit:e} s; using {:e} s",
                    time.safety * limit
                );
                Ok(time.safety * limit)
            }
        },
        Some(dt) => Ok(dt),
        None => Ok(time.safety * limit),
    }
}

/// The smallest nodal limit and the node it belongs to.
pub fn stable_step(model: &Model, lame: (f64, f64), t: f64, kn: f64, ks: f64) -> (f64, u32) {
    let lim = nodal_limits(model, lame, t, kn, ks);
    let mut best = (f64::INFINITY, 0u32);
    for (i, &d) in lim.iter().enumerate() {
        if d < best.0 {
            best = (d, i as u32);
        }
    }
    best
}
