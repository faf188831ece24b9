//! Numerical stability on stiff and extreme cases (the stability suite). Each case
//! group is a function that runs its cases and returns the measured
//! figures; [`cases`] turns them all into the rows of the report's
//! stability table ([`StabilityRow`]), and `verification/tests/stability`
//! asserts the same criteria (the `passed` methods here) with messages.
//! Everything is deterministic but the wall times. SI units; tension
//! positive. `beta = k / (E t)` is the spring stiffness factor.
//!
//! References are independent of the code under test: scikit-fem's
//! committed P1 solutions, analytic solutions, and [`crate::p1`], a P1
//! solver written from the textbook formulas (itself checked against
//! scikit-fem to 1e-8).
//!
//! One file per case group: [`mod@stiffness`], [`mod@poisson`],
//! [`mod@mesh_quality`], [`mod@units`], [`mod@loads`], [`mod@platen`],
//! [`energy_drift`], [`energy_balance`] and [`mod@given_dt`], each saying
//! what it checks and against what. Here: the row of the table, the
//! pieces the groups share, and the pass tolerances.

// Numerical kernels index several arrays with one loop variable.
#![allow(clippy::needless_range_loop)]

pub mod energy_balance;
pub mod energy_drift;
pub mod given_dt;
pub mod loads;
pub mod mesh_quality;
pub mod platen;
pub mod poisson;
pub mod stiffness;
pub mod units;

pub use energy_balance::*;
pub use energy_drift::*;
pub use given_dt::*;
pub use loads::*;
pub use mesh_quality::*;
pub use platen::*;
pub use poisson::*;
pub use stiffness::*;
pub use units::*;

use std::time::Instant;

use fdem::drive::{Flow, Rules, Stop, drive};
use fdem::mesh::ConformingMesh;
use fdem::scene::{Material, Plane};
use fdem::{Simulation, SolverError};

/// One row of the stability table.
#[derive(Debug, Clone, serde::Serialize)]
pub struct StabilityRow {
    /// The case group (`stiffness`, `poisson`, `mesh`, `units`, `loads`,
    /// `platen`, `energy`, `time step`).
    pub case: String,
    /// The setting of this run within the group.
    pub setting: String,
    /// Time step used / computed stable limit (NaN for the P1-only rows).
    pub dt_ratio: f64,
    /// Largest relative departure of the total energy from its start
    /// (undamped runs) or the relative energy-balance residual.
    pub energy_drift: Option<f64>,
    /// What was measured, in words and figures.
    pub outcome: String,
    /// Whether the run met its stated tolerance.
    pub passed: bool,
    pub wall_seconds: f64,
}

// ---------------------------------------------------------------------------
// Shared pieces.

/// Whether every position, velocity, force and element stress is finite.
pub fn all_finite(sim: &Simulation) -> bool {
    let n = &sim.model.nodes;
    n.pos.iter().chain(&n.vel).chain(&n.force).flatten().all(|v| v.is_finite())
        && sim.model.elements.stress.iter().flatten().all(|v| v.is_finite())
}

/// Displacement of every exploded node (`3 e + k`).
pub fn displacements(sim: &Simulation) -> Vec<[f64; 2]> {
    let n = &sim.model.nodes;
    (0..n.len()).map(|i| n.displacement(i)).collect()
}

/// Step until the unbalanced-force ratio is below `tol` (read every 50
/// steps from here); the steps taken, or why it stopped.
pub fn relax_to(sim: &mut Simulation, tol: f64, max_steps: u64) -> Result<u64, String> {
    let mut rules = Rules::steps_from(sim, max_steps).converged(tol, 50);
    // A non-finite state at a reading that has not converged stops it.
    let mut finite = |sim: &mut Simulation, rules: &Rules| -> Result<Flow, SolverError> {
        let r = rules.readings;
        Ok(if r.ratio_now && (!r.ratio.is_finite() || (r.ratio >= tol && !all_finite(sim))) {
            Flow::Stop(format!("a non-finite value at step {}", sim.step))
        } else {
            Flow::Continue
        })
    };
    let out = drive(sim, &mut rules, &mut [&mut finite]);
    match out.stop {
        Stop::Converged => Ok(out.steps),
        Stop::Observer(why) | Stop::Error(why) => Err(why),
        _ => Err(format!("no convergence to {tol:e} in {max_steps} steps (ratio {:e})", sim.unbalanced_ratio())),
    }
}

/// Step `sim` to step `steps`, calling `probe` after every step whose state
/// is finite: whether every state was finite, and what the run did ("ran N
/// steps", or why it stopped).
pub fn run_finite(sim: &mut Simulation, steps: u64, mut probe: impl FnMut(&Simulation) + Send) -> (bool, String) {
    let mut finite = true;
    let mut observe = |sim: &mut Simulation, _: &Rules| -> Result<Flow, SolverError> {
        if !all_finite(sim) {
            finite = false;
            return Ok(Flow::Stop(format!("non-finite state at step {}", sim.step)));
        }
        probe(sim);
        Ok(Flow::Continue)
    };
    let out = drive(sim, &mut Rules::until(steps), &mut [&mut observe]);
    let outcome = match out.stop {
        Stop::Error(e) => format!("stopped: {e}"),
        Stop::Observer(why) => why,
        _ => format!("ran {steps} steps"),
    };
    (finite, outcome)
}

/// Recompute the automatic step after the masses were changed by hand
/// (the solver's own rule: Gershgorin limit over `sqrt(1 + alpha)`, 0.9 of
/// it in use).
pub fn retime(sim: &mut Simulation) {
    sim.retime(0.9);
}

/// The smallest inner angle (degrees) and the largest ratio of the longest
/// edge to the smallest altitude over the triangles of `mesh`, and the
/// ratio of its longest edge to its shortest.
pub fn mesh_shape(mesh: &ConformingMesh) -> (f64, f64, f64) {
    let (mut min_angle, mut aspect, mut lmin, mut lmax) = (180.0f64, 0.0f64, f64::INFINITY, 0.0f64);
    for e in 0..mesh.triangles.len() {
        let p = mesh.triangles[e].map(|v| mesh.points[v as usize]);
        let len: [f64; 3] = std::array::from_fn(|k| {
            let (a, b) = (p[k], p[(k + 1) % 3]);
            (b[0] - a[0]).hypot(b[1] - a[1])
        });
        let area = mesh.area(e);
        let longest = len.iter().fold(0.0f64, |m, &l| m.max(l));
        aspect = aspect.max(longest / (2.0 * area / longest));
        for k in 0..3 {
            let (a, b, c) = (len[k], len[(k + 1) % 3], len[(k + 2) % 3]);
            // The angle opposite c.
            min_angle = min_angle.min(((a * a + b * b - c * c) / (2.0 * a * b)).clamp(-1.0, 1.0).acos().to_degrees());
            lmin = lmin.min(a);
            lmax = lmax.max(a);
        }
    }
    (min_angle, aspect, lmax / lmin)
}

/// The paper's material (E = 20 GPa, nu = 0.25, rho = 2700, t = 0.1 m,
/// plane strain) with springs `beta E t` and its strengths.
pub fn paper_material() -> Material {
    Material { youngs_modulus: 20e9, poisson_ratio: 0.25, density: 2700.0, thickness: 0.1, plane: Plane::Strain }
}

/// Spring stiffness of the load, platen and energy runs, times E t (the
/// paper's 50).
pub const PAPER_BETA: f64 = 50.0;

// ---------------------------------------------------------------------------
// Pass tolerances.

/// FDEM-vs-P1 relative L2 displacement error times beta must stay below
/// this (the constant C of `C / beta`, of order one on a well-shaped mesh;
/// the same bound as `verification/tests/reference/fdem_p1.rs`).
pub const C_BETA: f64 = 2.0;
/// Allowed departure of the fitted slope of log(error) against log(beta)
/// from -1, and of log(dt limit) against log(beta) from -1/2.
pub const SLOPE_TOL: f64 = 0.15;
pub const DT_SLOPE_TOL: f64 = 0.05;
/// in mm while they agree on their breaks, for a run of `steps` steps: ten
/// times `steps` round-offs ([`mod@units`]).
pub fn units_tol(steps: u64) -> f64 {
    10.0 * steps as f64 * f64::EPSILON
}
/// Largest departure of the near-platen force from `rho c A v`, relative.
pub const IMPEDANCE_TOL: f64 = 0.05;
/// The far platen's force before half the transit time, over `rho c A v`.
pub const FAR_EARLY_TOL: f64 = 1e-3;
/// Arrival of the far-platen force at `rho c A v`, in transit times.
pub const ARRIVAL: (f64, f64) = (0.9, 1.1);
/// The required energy drift (0.1%) and balance (1%) tolerances.
pub const DRIFT_TOL: f64 = 1e-3;
pub const BALANCE_TOL: f64 = 1e-2;

// ---------------------------------------------------------------------------
// The table.

fn row(
    case: &str,
    setting: String,
    dt_ratio: f64,
    drift: Option<f64>,
    outcome: String,
    passed: bool,
    s: f64,
) -> StabilityRow {
    StabilityRow { case: case.into(), setting, dt_ratio, energy_drift: drift, outcome, passed, wall_seconds: s }
}

/// Every case group as rows of the stability table. `quick` selects the
/// small meshes and short runs of the tests (about a minute in all on two
/// cores); otherwise larger meshes and longer runs (several minutes).
pub fn cases(quick: bool) -> Vec<StabilityRow> {
    let mut rows = stiffness(quick).rows();
    for r in poisson(quick) {
        rows.push(row(
            "poisson",
            format!("kirsch plane strain, nu = {}, {} el, k = {:e} E t", r.nu, r.elements, r.beta),
            r.dt / r.dt_limit,
            None,
            match &r.error {
                Some(e) => format!("stopped: {e}"),
                None => format!(
                    "u: FDEM vs P1 {:.2e}, P1 vs Kirsch {:.2e}, FDEM vs Kirsch {:.2e}; {} steps",
                    r.fdem_vs_p1, r.p1_vs_exact, r.fdem_vs_exact, r.steps
                ),
            },
            r.passed(),
            r.seconds,
        ));
    }
    let start = Instant::now();
    let locking = cantilever_locking();
    let at = |nu: f64| locking.iter().find(|l| l.0 == nu).map(|l| l.1).unwrap_or(f64::NAN);
    for &(nu, e) in &locking {
        rows.push(row(
            "poisson",
            format!("cantilever plane strain, nu = {nu}, P1 only (CST locking)"),
            f64::NAN,
            None,
            format!("P1 vs Timoshenko {e:.3e} ({:.2}x nu = 0.3)", e / at(0.3)),
            e.is_finite() && (nu < 0.49 || e > 1.5 * at(0.3)),
            start.elapsed().as_secs_f64() / locking.len() as f64,
        ));
    }
    for r in mesh_quality(quick) {
        rows.push(row(
            "mesh",
            format!(
                "{}: {} el, min angle {:.1} deg, sizes {:.0}x, k = {:e} E t",
                r.name, r.elements, r.min_angle, r.size_ratio, r.beta
            ),
            r.dt / r.dt_limit,
            r.energy_drift,
            match &r.error {
                Some(e) => format!("stopped: {e}"),
                None => format!(
                    "u vs P1 {:.2e}, stress vs P1 {:.2e} (bound {:.2e}); {} steps, dt limit {:.3e} s{}",
                    r.fdem_vs_p1,
                    r.stress_vs_p1,
                    r.stress_bound(),
                    r.steps,
                    r.dt_limit,
                    r.light_dt_limit.map(|l| format!(" (light material alone {l:.3e} s)")).unwrap_or_default()
                ),
            },
            r.passed(),
            r.seconds,
        ));
    }
    for alpha in [0.0, 0.8] {
        let u = units(quick, alpha);
        rows.push(row(
            "units",
            format!("m vs mm, alpha {alpha}, {} el, {} steps", u.elements, u.steps),
            u.dt_ratio,
            None,
            format!(
                "before the first break (step {:?}) u/H differs by {:.1e}, load/EtW {:.1e}, stress/E {:.1e}; \
                 after it u/H by {:.1e} until break number {:?} differs; generated meshes {:?} triangles, same: {}",
                u.first_break,
                u.u_difference,
                u.load_difference,
                u.stress_difference,
                u.u_difference_after,
                u.first_mismatch.map(|m| m.0 + 1),
                u.generated,
                u.generated_same
            ),
            u.passed(),
            u.seconds,
        ));
    }
    for r in loads(quick) {
        rows.push(row(
            "loads",
            format!("top traction {:e} x tensile strength", r.factor),
            r.dt_ratio,
            None,
            format!(
                "{}; finite: {}; {} breaks ({} tensile); top displacement / P1 {:.3} (bound 1 +- {:.3})",
                r.outcome,
                r.finite,
                r.breaks,
                r.tensile_breaks,
                r.top_over_p1,
                r.bound()
            ),
            r.passed(),
            r.seconds,
        ));
    }
    for r in platen(quick) {
        rows.push(row(
            "platen",
            format!("platen at {:e} x bar wave speed ({:.0} m/s)", r.speed, r.wave_speed),
            r.dt_ratio,
            None,
            format!(
                "{}; finite: {}; near force / rho c A v {:.3}; far force before H/2c {:.1e}; far arrival at {} H/c",
                r.outcome,
                r.finite,
                r.near_over_impedance,
                r.far_early,
                r.arrival.map(|a| format!("{a:.3}")).unwrap_or("-".into())
            ),
            r.passed(),
            r.seconds,
        ));
    }
    let d = drift(100_000);
    rows.push(row(
        "energy",
        format!("free block {} el, damping and fracture off, {} steps", d.elements, d.steps),
        d.dt_ratio,
        Some(d.drift),
        format!(
            "mean total energy drift {:.2e}; leapfrog invariant drift {:.2e}; largest oscillation of the total {:.2e}",
            d.drift, d.shadow_drift, d.oscillation
        ),
        d.passed(),
        d.seconds,
    ));
    for b in balances(quick) {
        let e = b.energies;
        rows.push(row(
            "energy",
            format!("balance: {}, {} el, {} steps", b.name, b.elements, b.steps),
            b.dt_ratio,
            Some(b.worst),
            format!(
                "worst residual {:.2e} (end {:.2e}) of work in {:.3e} J; damped {:.3e}, friction {:.3e}, broken {:.3e} J; \
                 {} breaks; dissipation never negative: {}{}",
                b.worst,
                b.end,
                e.work_in + e.initial,
                e.damped,
                e.friction,
                e.broken,
                b.breaks,
                b.dissipation_ok,
                b.error.as_ref().map(|e| format!("; stopped: {e}")).unwrap_or_default()
            ),
            b.passed(),
            b.seconds,
        ));
    }
    let g = given_dt();
    rows.push(row(
        "time step",
        format!("time.dt = 1.5 x limit ({:.4e} s)", g.limit),
        g.asked / g.limit,
        None,
        format!(
            "refused: {}; clamped to {}",
            g.refused.as_deref().unwrap_or("no"),
            g.clamped.map(|d| format!("{:.3} x limit", d / g.limit)).unwrap_or("no".into())
        ),
        g.passed(),
        g.seconds,
    ));
    rows
}
