//! Stiffness: the FDEM field against P1 on the same mesh as the springs
//! stiffen, `||u - u_P1|| / ||u_P1|| = C / beta`, and the automatic step
//! `dt ~ beta^(-1/2)`.
//!
//! Kirsch's plate (level 0, 106 elements; level 1 unless quick), springs `beta` = 1, 10, 100,
//! 1e3, 1e4, relaxed (alpha 0.2) to an unbalanced ratio `1e-2 / beta`.
//! Expected: the FDEM field differs from P1 on the same mesh by the spring
//! compliance, `||u - u_P1|| / ||u_P1|| = C / beta` with C of order one
//! (every interface opens by `sigma n L / (2 beta E)`; see
//! `verification/tests/reference/fdem_p1.rs`): asserted `C < 2`
//! ([`C_BETA`]), a fitted slope of -1 +- 0.15 for beta >= 10, and a
//! falling error. The automatic step: once the springs dominate the
//! Gershgorin row sum `k_i` (about 8 beta E t against a few E t from the
//! element), `dt = 2 sqrt(m / k_i) ~ beta^(-1/2)`: slope -1/2 +- 0.05 for
//! beta >= 100. The run-time cost of stiffness is the steps to converge
//! (reported, not asserted).

use std::time::Instant;

use super::{C_BETA, DT_SLOPE_TOL, SLOPE_TOL, StabilityRow, displacements, relax_to};
use crate::reference::data::{displacement_error, fitted_slope, per_vertex, read, stress_error};
use crate::reference::fdem_run::setup;
use crate::reference::mesh::{Fingerprint, mesh};
use crate::reference::problem::problem;

/// One stiffness setting on the Kirsch plate.
#[derive(Debug, Clone, serde::Serialize)]
pub struct StiffnessRun {
    pub beta: f64,
    pub elements: usize,
    pub steps: u64,
    pub seconds: f64,
    pub dt: f64,
    pub dt_limit: f64,
    /// FDEM against scikit-fem's P1 on the same mesh, relative L2.
    pub u_error: f64,
    pub stress_error: f64,
    /// Why the run stopped, if it did not converge.
    pub error: Option<String>,
}

/// The stiffness sweep and its fits.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Stiffness {
    pub runs: Vec<StiffnessRun>,
    /// Slope of log(u error) against log(beta), beta >= 10.
    pub error_slope: f64,
    /// Slope of log(dt limit) against log(beta), beta >= 100.
    pub dt_slope: f64,
}

/// Relaxation tolerance of a stiffness setting: a hundredth of the spring
/// error `C / beta` it is meant to show.
fn stiffness_tol(beta: f64) -> f64 {
    1e-2 / beta
}

/// The Kirsch plate (level 0, 106 elements; level 1 unless `quick`) relaxed
/// with springs of 1 to 10,000 times E, against the committed scikit-fem P1
/// solution on the same mesh.
pub fn stiffness(quick: bool) -> Stiffness {
    let p = problem("kirsch").expect("the kirsch problem");
    let level = if quick { 0 } else { 1 };
    let m = mesh(&p, p.levels[level]).expect("the kirsch mesh");
    let r = read("kirsch", "scikit-fem").expect("committed kirsch reference");
    let lv = &r.levels[level];
    assert!(Fingerprint::of(&m).matches(&lv.fingerprint), "kirsch level {level}: not the mesh of the references");
    let p1u = per_vertex(&m, &lv.u);
    let mut runs = Vec::new();
    for beta in [1.0, 1e1, 1e2, 1e3, 1e4] {
        let start = Instant::now();
        let mut sim = setup(&p, &m, beta, 0.2).expect("kirsch setup");
        let got = relax_to(&mut sim, stiffness_tol(beta), 4_000_000);
        let u = displacements(&sim);
        runs.push(StiffnessRun {
            beta,
            elements: m.triangles.len(),
            steps: sim.step,
            seconds: start.elapsed().as_secs_f64(),
            dt: sim.params().step.dt,
            dt_limit: sim.params().step.limit,
            u_error: displacement_error(&m, &u, &p1u).0,
            stress_error: stress_error(&m, &sim.model.elements.stress, &lv.stress).0,
            error: got.err(),
        });
    }
    let fit = |from: f64, y: fn(&StiffnessRun) -> f64| {
        let (b, v): (Vec<f64>, Vec<f64>) = runs.iter().filter(|r| r.beta >= from).map(|r| (r.beta, y(r))).unzip();
        fitted_slope(&b, &v)
    };
    let error_slope = fit(10.0, |r| r.u_error);
    let dt_slope = fit(100.0, |r| r.dt_limit);
    Stiffness { runs, error_slope, dt_slope }
}

impl Stiffness {
    pub fn rows(&self) -> Vec<StabilityRow> {
        let slopes_ok = (self.error_slope + 1.0).abs() < SLOPE_TOL && (self.dt_slope + 0.5).abs() < DT_SLOPE_TOL;
        let base = self.runs[0].steps.max(1) as f64;
        self.runs
            .iter()
            .map(|r| StabilityRow {
                case: "stiffness".into(),
                setting: format!("kirsch {} el, k = {:e} E t", r.elements, r.beta),
                dt_ratio: r.dt / r.dt_limit,
                energy_drift: None,
                outcome: match &r.error {
                    Some(e) => format!("stopped: {e}"),
                    None => format!(
                        "u vs P1 {:.2e} (C = {:.2}), stress {:.2e}; {} steps ({:.1}x beta 1), dt limit {:.3e} s; \
                         slopes: error {:.3}, dt {:.3}",
                        r.u_error,
                        r.u_error * r.beta,
                        r.stress_error,
                        r.steps,
                        r.steps as f64 / base,
                        r.dt_limit,
                        self.error_slope,
                        self.dt_slope
                    ),
                },
                passed: r.error.is_none() && r.u_error * r.beta < C_BETA && slopes_ok,
                wall_seconds: r.seconds,
            })
            .collect()
    }
}
