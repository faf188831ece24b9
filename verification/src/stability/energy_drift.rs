//! Energy drift: an undamped free block, whose mean total energy keeps to
//! 1e-3 of its start over 100,000 steps, and the leapfrog invariant
//! `sum m v(n-1/2) . v(n+1/2) / 2 + U(x_n)` likewise at every step.
//!
//! A free block (64 elements, beta 50, damping and fracture off)
//! released from its lowest longitudinal mode shape, 100,000 steps. The
//! mean of `energies().total()` over the last 1% of the steps must be
//! within 0.1% ([`DRIFT_TOL`]) of its mean over the first 1%, and the
//! quantity central differences conserve exactly for linear forces,
//! `sum m v(n-1/2) . v(n+1/2) / 2 + U(x_n)`, within 0.1% of its start at
//! every step. The total itself, with the central velocity, oscillates by
//! about 0.5% (modes near the stability limit, excited when the
//! continuous initial field meets the exploded mesh): reported, a bounded
//! oscillation, not a drift.

use std::time::Instant;

use fdem::drive::{Flow, Rules, drive};
use fdem::mesh::generate::structured;
use fdem::{Simulation, SolverError};

use super::{DRIFT_TOL, PAPER_BETA, paper_material};
use crate::simulation;

/// The undamped drift run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Drift {
    pub elements: usize,
    pub steps: u64,
    /// Drift of the total energy (`energies().total()`): the change of its
    /// mean over the last 1% of the steps from its mean over the first 1%,
    /// relative.
    pub drift: f64,
    /// Largest `|E(n) / E(1) - 1|` of the same total at any step: its
    /// bounded oscillation (the central velocity's energy of modes near the
    /// stability limit), not a drift.
    pub oscillation: f64,
    /// Largest relative departure of the energy that central differences
    /// conserve exactly for linear forces,
    /// `sum m v(n - 1/2) . v(n + 1/2) / 2 + U(x_n)`, from its first value.
    pub shadow_drift: f64,
    pub shadow_first: f64,
    /// Energy at step 1 and at the end, J.
    pub first: f64,
    pub last: f64,
    pub dt_ratio: f64,
    pub seconds: f64,
    pub error: Option<String>,
}

/// A free block (4 x 8 cells of the paper's material, springs 50 E t, no
/// boundary conditions, damping and fracture off) released from rest in
/// the shape of its lowest longitudinal mode, `u_y = 1e-4 H cos(pi y / H)`
/// (every copy of a node displaced alike, so the springs start unstretched),
/// run `steps` steps.
pub fn drift(steps: u64) -> Drift {
    let start = Instant::now();
    let m = paper_material();
    let (w, h) = (0.1, 0.2);
    let mesh = structured(w, h, 4, 8);
    let mut sim = simulation(&mesh, &m, PAPER_BETA, 0.0);
    let n = &mut sim.model.nodes;
    for i in 0..n.len() {
        let y = n.pos0[i][1];
        n.pos[i][1] = y + 1e-4 * h * (std::f64::consts::PI * y / h).cos();
    }
    let mut out = Drift {
        elements: mesh.triangles.len(),
        steps: 0,
        drift: 0.0,
        oscillation: 0.0,
        shadow_drift: 0.0,
        shadow_first: 0.0,
        first: 0.0,
        last: 0.0,
        dt_ratio: 0.9,
        seconds: 0.0,
        error: None,
    };
    out.dt_ratio = sim.params().step.dt / sim.params().step.limit;
    let window = (steps / 100).max(1);
    let (mut head, mut tail, mut n_head, mut n_tail) = (0.0, 0.0, 0u64, 0u64);
    // The central velocity of the step before, for the shadow energy.
    let mut before = sim.model.nodes.vel.clone();
    let mut record = |sim: &mut Simulation, _: &Rules| -> Result<Flow, SolverError> {
        let en = sim.energies();
        let n = &sim.model.nodes;
        let cross: f64 =
            (0..n.len()).map(|i| n.mass[i] * (before[i][0] * n.vel[i][0] + before[i][1] * n.vel[i][1])).sum();
        let shadow = 0.5 * cross + en.strain + en.spring;
        let e = en.total();
        if sim.step == 1 {
            out.first = e;
            out.shadow_first = shadow;
        }
        out.oscillation = out.oscillation.max((e / out.first - 1.0).abs());
        out.shadow_drift = out.shadow_drift.max((shadow / out.shadow_first - 1.0).abs());
        if sim.step <= window {
            head += e;
            n_head += 1;
        }
        if sim.step > steps - window {
            tail += e;
            n_tail += 1;
        }
        out.last = e;
        before.copy_from_slice(&n.vel);
        Ok(Flow::Continue)
    };
    if let Some(e) = drive(&mut sim, &mut Rules::until(steps), &mut [&mut record]).error {
        out.error = Some(e.to_string());
    }
    out.drift = ((tail / n_tail.max(1) as f64) / (head / n_head.max(1) as f64) - 1.0).abs();
    out.steps = sim.step;
    out.seconds = start.elapsed().as_secs_f64();
    out
}

impl Drift {
    pub fn passed(&self) -> bool {
        self.error.is_none() && self.drift < DRIFT_TOL && self.shadow_drift < DRIFT_TOL
    }
}
