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
//! # Stiffness ([`stiffness`])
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
//!
//! # Poisson's ratio ([`poisson`], [`cantilever_locking`])
//!
//! Kirsch's plate (level 0; level 1 unless quick) in plane strain with
//! nu = 0, 0.3, 0.45, 0.49 (beta 1e3, relaxed to 1e-5):
//! FDEM within `C_BETA / beta` of P1 on the same mesh, and no further from
//! Kirsch's solution than P1 is plus that (triangle inequality). Locking:
//! P1 on the coarsest cantilever (135 elements) in plane strain against
//! Timoshenko's solution (with `E' = E / (1 - nu^2)`, `nu' = nu / (1 - nu)`):
//! constant-strain triangles lock in bending as nu -> 1/2; asserted as an
//! error at 0.49 more than 1.5 times that at 0.3.
//!
//! # Mesh quality ([`mesh_quality`])
//!
//! * Slivers: [`sliver_mesh`] (smallest angle 15 and 5 degrees), every boundary
//!   node held on the affine field [`PATCH`] (plane stress, beta 1e3). P1
//!   passes the patch test on any mesh, so P1 is the exact field; FDEM's
//!   element stresses differ from it by the interface jumps over the
//!   element heights, `sigma L / (2 beta E h)` per edge: bounded by
//!   `aspect / beta` with `aspect` the largest longest-edge-to-altitude
//!   ratio (11.5 for these slivers). Displacements within `C_BETA / beta`.
//! * Graded sizes: [`graded_annulus`], `r` from 0.01 to 1 m, element sizes
//!   in proportion to r (100 times), every boundary held on Lame's
//!   cylinder ([`lame_displacement`], plane strain, internal pressure):
//!   FDEM within `C_BETA / beta` of P1 (beta 100: the smallest elements set
//!   the step, the largest relax slowest).
//! * Density contrast: a block on a fixed base under a top pressure, its
//!   upper half 1000 times denser (masses set by hand, the step recomputed
//!   by the solver's rule, [`retime`]). The static field does not depend on
//!   the density: FDEM within `C_BETA / beta` of P1. The step limit is the
//!   light half's (asserted equal to the light block's to 1e-12), and the
//!   same block suddenly loaded with damping off conserves
//!   `kinetic + strain + spring - f_ext . u` to [`DRIFT_TOL`] of the
//!   largest strain energy.
//!
//! # Unit scaling ([`units`])
//!
//! The small single-flaw specimen of [`units_scene`] in metres (SI) and in
//! millimetres (mm, N, s, tonne: stresses / 1e6, densities / 1e12,
//! stiffnesses / 1e3, speeds x 1e3), on the same structured mesh
//! ([`units_mesh`], scaled). Times and forces are the same numbers in both
//! systems, so dt and every dimensionless field (`u / H`,
//! `load / (E t W)`, `stress / E`) must agree. The scaled inputs differ by
//! a rounding (1000 and 1e-12 are not powers of two), so the runs agree to
//! round-off, and not bit for bit: each step adds about one rounding of
//! the positions, so after n steps the fields may differ by n eps; the
//! tolerance is `10 n eps` ([`units_tol`]), asserted without damping up to
//! the first break, and the first break must be the same (step,
//! interface, end, mode) with and without damping. Beyond that, equality
//! is not expected and not asserted: a freshly broken interface has
//! coincident faces, so whether its contact engages is decided by a gap of
//! round-off size, and local damping's `sign(v)` is decided by round-off
//! wherever the relative velocity is near zero (with the uniaxial start it
//! is exactly zero at step 0); both are discontinuous, and from there the
//! two runs are different runs. (Measured: 3e-15 in u / H before the first
//! break undamped, 1.5e-10 damped; the damped runs differ at the second
//! break, in the same step.) The scene's own mesher is not scale-exact
//! either: spade's refinement gives 1157 triangles in m and 1152 in mm
//! ([`Units::generated_same`]), so the comparison uses a structured mesh.
//!
//! # Loads ([`loads`])
//!
//! A 0.1 x 0.2 m block of 4 x 8 cells of the paper's material (beta 50,
//! fracture on, alpha 0.8), bottom roller, the top pulled suddenly by
//! [`LOAD_FACTORS`] (1e-9, 0.4, 3, 1e3 and -1e3) times the tensile strength
//! T = 20 kPa, 4000 steps (20,000 unless quick). Every value finite after
//! every step, and no error. Below the strength (1e-9, 0.4; a sudden load
//! overshoots to at most twice the static stress, 0.8 T): no break, and
//! after relaxing on (to 1e-4, at most 100,000 more steps) the mean top
//! displacement is P1's within `C_BETA / beta + 4 ulp(H) / |u|`. The
//! second term is the resolution of a displacement stored as a position
//! minus its reference: at 1e-9 T the top moves 1.9e-16 m, and
//! ulp(0.2 m) = 2.8e-17 m, so only about one digit survives (measured 0.49
//! of P1 against a bound of 1 +- 0.63), and the relaxation cannot converge
//! there: the spring forces of that rounding, `k ulp` = 2.8e-6 N, are a
//! hundred times the nodal load (unbalanced ratio about 200). Above the
//! strength (3 T, 1e3 T): breaks, all tensile. In compression at 1e3 T:
//! breaks, finite.
//!
//! # Platen speeds ([`platen`])
//!
//! A slender elastic bar, 2 x 20 cm (2 x 20 cells, beta 50, fracture and
//! damping off), bottom a roller, the top driven at [`PLATEN_SPEEDS`]
//! (1e-4 to 1) times the bar wave speed `c = sqrt(E_app / rho)`,
//! `E_app = E' / (1 + E' / (beta E))`, for 1.5 transit times `H / c`.
//! One-dimensional wave theory: the near platen carries `rho c A v` (within
//! [`IMPEDANCE_TOL`], 5%, for lateral inertia and lattice dispersion), the
//! far platen nothing before the wave arrives (below [`FAR_EARLY_TOL`] of
//! it before `H / 2c`), and `rho c A v` (half the doubled stress at a fixed
//! end) at `H / c` within [`ARRIVAL`]. At the wave speed the platen strain
//! `v / c` is 1: the first row of elements is crushed, and the run must
//! stop with a typed error (an inverted element) with every value finite
//! until then.
//!
//! # Energy ([`drift`], [`balances`])
//!
//! Drift: a free block (64 elements, beta 50, damping and fracture off)
//! released from its lowest longitudinal mode shape, 100,000 steps. The
//! mean of `energies().total()` over the last 1% of the steps must be
//! within 0.1% ([`DRIFT_TOL`]) of its mean over the first 1%, and the
//! quantity central differences conserve exactly for linear forces,
//! `sum m v(n-1/2) . v(n+1/2) / 2 + U(x_n)`, within 0.1% of its start at
//! every step. The total itself, with the central velocity, oscillates by
//! about 0.5% (modes near the stability limit, excited when the
//! continuous initial field meets the exploded mesh): reported, a bounded
//! oscillation, not a drift.
//!
//! Balance: with damping on, `work_in + initial = kinetic + strain +
//! spring + contact + damped + friction + broken` (the solver's
//! `Energies::balance_residual`) within 1% ([`BALANCE_TOL`]) of the
//! largest `work_in + initial` at every sample, and the dissipated terms
//! never negative nor decreasing: the tension block at 0.4 T (elastic), and
//! the small single flaw of [`units_scene`] past wing onset (breaks,
//! friction; the builtin single flaw at 4 mm, 12,000 steps, unless quick).
//!
//! # A given time step ([`given_dt`])
//!
//! `time.dt` = 1.5 times the limit: refused with an error that states the
//! limit (`{:.4e}`), or with `unstable_dt = "clamp"` run at `safety` times
//! the limit.

// Numerical kernels index several arrays with one loop variable.
#![allow(clippy::needless_range_loop)]

use std::time::Instant;

use fdem::drive::{Flow, Rules, Stop, drive};
use fdem::mesh::generate::structured;
use fdem::mesh::{ConformingMesh, EdgeGroup};
use fdem::scene::{Material, Plane};
use fdem::{Simulation, SolverError};

use crate::p1;
use crate::reference::data::{displacement_error, fitted_slope, per_vertex, read, stress_error};
use crate::reference::fdem_run::setup;
use crate::reference::mesh::{Fingerprint, mesh};
use crate::reference::problem::problem;
use crate::{material, prescribe, simulation};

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

// ---------------------------------------------------------------------------
// Stiffness.

/// FDEM-vs-P1 relative L2 displacement error times beta must stay below
/// this (the constant C of `C / beta`, of order one on a well-shaped mesh;
/// the same bound as `verification/tests/reference/fdem_p1.rs`).
pub const C_BETA: f64 = 2.0;
/// Allowed departure of the fitted slope of log(error) against log(beta)
/// from -1, and of log(dt limit) against log(beta) from -1/2.
pub const SLOPE_TOL: f64 = 0.15;
pub const DT_SLOPE_TOL: f64 = 0.05;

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

// ---------------------------------------------------------------------------
// Poisson's ratio.

/// One Poisson's ratio on the Kirsch plate in plane strain.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PoissonRun {
    pub problem: String,
    pub nu: f64,
    pub elements: usize,
    pub beta: f64,
    pub steps: u64,
    pub seconds: f64,
    pub dt: f64,
    pub dt_limit: f64,
    /// Relative L2 displacement errors: FDEM against P1 on the same mesh,
    /// P1 against Kirsch's exact field, FDEM against Kirsch.
    pub fdem_vs_p1: f64,
    pub p1_vs_exact: f64,
    pub fdem_vs_exact: f64,
    pub error: Option<String>,
}

/// Spring stiffness of the Poisson's-ratio runs, times E t.
pub const POISSON_BETA: f64 = 1e3;

/// The Kirsch plate in plane strain with nu = 0, 0.3, 0.45, 0.49 (level 0;
/// level 1 unless `quick`), against P1 ([`p1`]) and Kirsch's solution.
pub fn poisson(quick: bool) -> Vec<PoissonRun> {
    let base = problem("kirsch").expect("the kirsch problem");
    let level = if quick { 0 } else { 1 };
    let m = mesh(&base, base.levels[level]).expect("the kirsch mesh");
    let mut out = Vec::new();
    for nu in [0.0, 0.3, 0.45, 0.49] {
        let start = Instant::now();
        let mut p = base.clone();
        p.material.poisson_ratio = nu;
        let mut sim = setup(&p, &m, POISSON_BETA, 0.2).expect("kirsch setup");
        let reference = p1::solve_like(&m, &p.material.material(), &sim);
        let got = relax_to(&mut sim, 1e-2 / POISSON_BETA, 4_000_000);
        let u = displacements(&sim);
        let exact: Vec<[f64; 2]> = m.points.iter().map(|&x| p.exact(x).0).collect();
        let (p1u, exu) = (per_vertex(&m, &reference.u), per_vertex(&m, &exact));
        out.push(PoissonRun {
            problem: "kirsch".into(),
            nu,
            elements: m.triangles.len(),
            beta: POISSON_BETA,
            steps: sim.step,
            seconds: start.elapsed().as_secs_f64(),
            dt: sim.params().step.dt,
            dt_limit: sim.params().step.limit,
            fdem_vs_p1: displacement_error(&m, &u, &p1u).0,
            p1_vs_exact: displacement_error(&m, &p1u, &exu).0,
            fdem_vs_exact: displacement_error(&m, &u, &exu).0,
            error: got.err(),
        });
    }
    out
}

/// P1 on the coarsest cantilever mesh (135 elements) in plane strain
/// against Timoshenko's solution (the plane-stress solution with
/// `E' = E / (1 - nu^2)`, `nu' = nu / (1 - nu)`), for the Poisson's ratios
/// of [`poisson`]: `(nu, relative L2 displacement error)`. Bending on
/// constant-strain triangles is where they lock. P1 only: FDEM follows P1
/// within `C / beta` (shown on the Kirsch plate), and its relaxation of
/// this slender plane-strain beam did not converge to 1e-5 in 1,000,000
/// steps at beta = 1000 (unbalanced ratio 5e-5 to 2e-3, 45 s a run).
pub fn cantilever_locking() -> Vec<(f64, f64)> {
    let base = problem("cantilever").expect("the cantilever problem");
    let m = mesh(&base, base.levels[0]).expect("the cantilever mesh");
    [0.0, 0.3, 0.45, 0.49]
        .iter()
        .map(|&nu| {
            let mut strain = base.clone();
            strain.material.poisson_ratio = nu;
            strain.material.plane = crate::reference::problem::PlaneDef::Strain;
            let mut equiv = base.clone();
            equiv.material.youngs_modulus = base.material.youngs_modulus / (1.0 - nu * nu);
            equiv.material.poisson_ratio = nu / (1.0 - nu);
            let mut sim = setup(&strain, &m, POISSON_BETA, 0.1).expect("cantilever setup");
            let n = &mut sim.model.nodes;
            for i in 0..n.len() {
                let u = equiv.exact(n.pos0[i]).0;
                for c in 0..2 {
                    if n.fixed[i] & (1 << c) != 0 {
                        n.pos[i][c] = n.pos0[i][c] + u[c];
                    }
                }
            }
            let reference = p1::solve_like(&m, &strain.material.material(), &sim);
            let exact: Vec<[f64; 2]> = m.points.iter().map(|&x| equiv.exact(x).0).collect();
            (nu, displacement_error(&m, &per_vertex(&m, &reference.u), &per_vertex(&m, &exact)).0)
        })
        .collect()
}

// ---------------------------------------------------------------------------
// Mesh quality: slivers, graded sizes, density contrast.

/// A unit square of 5 x 5 cells (union-jack diagonals) with one column
/// and one row of cells only `d` wide, so that their triangles
/// have the smallest angle `theta` (degrees): the lines of the grid are
/// at 0, 0.25, 0.5, 0.5 + d, 0.75, 1 with `d = 0.25 tan(theta)`.
pub fn sliver_mesh(theta: f64) -> ConformingMesh {
    let mut m = structured(1.0, 1.0, 5, 5);
    let d = 0.25 * theta.to_radians().tan();
    let lines = [0.0, 0.25, 0.5, 0.5 + d, 0.75, 1.0];
    for p in &mut m.points {
        for c in 0..2 {
            p[c] = lines[(p[c] * 5.0).round() as usize];
        }
    }
    m
}

/// A quarter annulus `a <= r <= b`, `0 <= theta <= pi/2`, meshed on a
/// log-polar grid: `n` sectors and as many rings as make each cell nearly
/// square (`r_{i+1} / r_i = exp(pi / (2 n))`), each cell split by a
/// diagonal. Element sizes grow in proportion to r, so `b / a` is the
/// ratio of the largest to the smallest. Groups `inner`, `outer`,
/// `bottom` (theta = 0) and `left` (theta = pi/2).
pub fn graded_annulus(a: f64, b: f64, n: usize) -> ConformingMesh {
    let dt = 0.5 * std::f64::consts::PI / n as f64;
    let rings = ((b / a).ln() / dt).round() as usize;
    let id = |i: usize, j: usize| (j * (rings + 1) + i) as u32;
    let mut points = Vec::new();
    for j in 0..=n {
        for i in 0..=rings {
            let (r, t) = (a * (b / a).powf(i as f64 / rings as f64), dt * j as f64);
            points.push(if j == n { [0.0, r] } else { [r * t.cos(), r * t.sin()] });
        }
    }
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..rings {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    let groups = vec![
        EdgeGroup { name: "bottom".into(), edges: (0..rings).map(|i| [id(i, 0), id(i + 1, 0)]).collect() },
        EdgeGroup { name: "outer".into(), edges: (0..n).map(|j| [id(rings, j), id(rings, j + 1)]).collect() },
        EdgeGroup { name: "left".into(), edges: (0..rings).map(|i| [id(i + 1, n), id(i, n)]).collect() },
        EdgeGroup { name: "inner".into(), edges: (0..n).map(|j| [id(0, j + 1), id(0, j)]).collect() },
    ];
    let m = ConformingMesh { points, triangles, groups, flaw_edges: Vec::new() };
    m.check().expect("a valid annulus mesh");
    m
}

/// Lame's thick cylinder under internal pressure p, plane strain
/// (Timoshenko and Goodier, Theory of Elasticity, sec. 28): the radial
/// displacement `u_r = A r + B / r` with
/// `A = p a^2 (1 + nu)(1 - 2 nu) / (E (b^2 - a^2))`,
/// `B = p a^2 b^2 (1 + nu) / (E (b^2 - a^2))`.
pub fn lame_displacement(m: &Material, a: f64, b: f64, p: f64, x: [f64; 2]) -> [f64; 2] {
    let (e, nu) = (m.youngs_modulus, m.poisson_ratio);
    let c = p * a * a / (e * (b * b - a * a));
    let (ca, cb) = (c * (1.0 + nu) * (1.0 - 2.0 * nu), c * b * b * (1.0 + nu));
    let r = x[0].hypot(x[1]);
    let ur = ca * r + cb / r;
    [ur * x[0] / r, ur * x[1] / r]
}

/// One mesh-quality run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct MeshRun {
    pub name: String,
    pub elements: usize,
    pub beta: f64,
    /// Smallest angle (degrees), largest edge-to-altitude ratio, ratio of
    /// the longest edge to the shortest.
    pub min_angle: f64,
    pub aspect: f64,
    pub size_ratio: f64,
    pub steps: u64,
    pub seconds: f64,
    pub dt: f64,
    pub dt_limit: f64,
    /// FDEM against P1 on the same mesh, relative L2 displacement; the
    /// largest element-stress deviation from P1 relative to the largest
    /// P1 stress component; P1 against the exact field.
    pub fdem_vs_p1: f64,
    pub stress_vs_p1: f64,
    pub p1_vs_exact: f64,
    pub fdem_vs_exact: f64,
    /// For the density contrast: the undamped run's largest departure of
    /// `kinetic + strain + spring - f_ext . u` from zero, relative to the
    /// largest strain energy.
    pub energy_drift: Option<f64>,
    /// The step limit of the same mesh at the light density alone (density
    /// contrast only).
    pub light_dt_limit: Option<f64>,
    pub error: Option<String>,
}

fn max_stress_dev(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    let scale = b.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter().flatten().zip(b.iter().flatten()).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// Relax `sim` (boundary conditions set) and compare with P1 on `mesh`.
fn mesh_run(
    name: &str,
    mesh: &ConformingMesh,
    m: &Material,
    mut sim: Simulation,
    tol: f64,
    exact: impl Fn([f64; 2]) -> [f64; 2],
) -> MeshRun {
    let start = Instant::now();
    let reference = p1::solve_like(mesh, m, &sim);
    let got = relax_to(&mut sim, tol, 3_000_000);
    let u = displacements(&sim);
    let p1u = per_vertex(mesh, &reference.u);
    let ex: Vec<[f64; 2]> = mesh.points.iter().map(|&x| exact(x)).collect();
    let (min_angle, aspect, size_ratio) = mesh_shape(mesh);
    MeshRun {
        name: name.into(),
        elements: mesh.triangles.len(),
        beta: sim.params().springs.kn / (m.youngs_modulus * m.thickness),
        min_angle,
        aspect,
        size_ratio,
        steps: sim.step,
        seconds: start.elapsed().as_secs_f64(),
        dt: sim.params().step.dt,
        dt_limit: sim.params().step.limit,
        fdem_vs_p1: displacement_error(mesh, &u, &p1u).0,
        stress_vs_p1: max_stress_dev(&sim.model.elements.stress, &reference.stress),
        p1_vs_exact: displacement_error(mesh, &p1u, &per_vertex(mesh, &ex)).0,
        fdem_vs_exact: displacement_error(mesh, &u, &per_vertex(mesh, &ex)).0,
        energy_drift: None,
        light_dt_limit: None,
        error: got.err(),
    }
}

/// Spring stiffness of the mesh-quality runs, times E t.
pub const MESH_BETA: f64 = 1e3;

/// Spring stiffness of the graded mesh, times E t: its smallest elements
/// set the step and its largest relax slowest, so it runs at 100 (a
/// step limit sqrt(10) times longer than at 1000).
pub const GRADED_BETA: f64 = 1e2;

/// Relaxation tolerance of the density-contrast block: the heavy half
/// relaxes sqrt(1000) times slower than the light one, and local damping
/// stalls near 2e-5 on it (3,000,000 steps at 1e-5 did not converge);
/// 1e-4 leaves a residual well below the spring error `C / beta` = 1e-3
/// that the comparison with P1 resolves.
pub const DENSITY_TOL: f64 = 1e-4;

/// Smallest angles of the sliver meshes, degrees.
pub const SLIVER_ANGLES: [f64; 2] = [15.0, 5.0];

/// The affine field of the sliver patch test.
pub const PATCH: [[f64; 2]; 2] = [[1.0e-4, 0.4e-4], [-0.2e-4, -0.5e-4]];

/// Slivers (5 degrees), a mesh graded 100 times in size, and a density
/// contrast of 1000 times.
pub fn mesh_quality(quick: bool) -> Vec<MeshRun> {
    let mut out = Vec::new();
    let affine = |x: [f64; 2]| [PATCH[0][0] * x[0] + PATCH[0][1] * x[1], PATCH[1][0] * x[0] + PATCH[1][1] * x[1]];
    // Slivers: patch test, every boundary node held on the affine field.
    let m = material(0.3, Plane::Stress);
    for theta in SLIVER_ANGLES {
        let sl = sliver_mesh(theta);
        let mut sim = simulation(&sl, &m, MESH_BETA, 0.3);
        prescribe(&mut sim, &["bottom", "right", "top", "left"], affine);
        out.push(mesh_run(&format!("slivers ({theta} deg), patch test"), &sl, &m, sim, 1e-7, affine));
    }
    // Graded: Lame's cylinder, every boundary held on the exact field.
    let m = material(0.3, Plane::Strain);
    let (a, b, p) = (0.01, 1.0, 1e6);
    let gr = graded_annulus(a, b, if quick { 4 } else { 8 });
    let mut sim = simulation(&gr, &m, GRADED_BETA, 0.3);
    let exact = |x: [f64; 2]| lame_displacement(&m, a, b, p, x);
    prescribe(&mut sim, &["bottom", "outer", "left", "inner"], exact);
    out.push(mesh_run("graded 100x, Lame cylinder", &gr, &m, sim, 1e-2 / GRADED_BETA, exact));
    // Density contrast: a block on a fixed base under a top pressure, its
    // upper half 1000 times denser.
    let m = material(0.25, Plane::Strain);
    let (w, h, pressure) = (0.1, 0.2, 1e6);
    let bl = structured(w, h, 2, 4);
    let build = |contrast: f64| {
        let mut sim = simulation(&bl, &m, MESH_BETA, 0.3);
        prescribe(&mut sim, &["bottom"], |_| [0.0, 0.0]);
        for &[i, j] in &sim.model.group("top").expect("top").edges.clone() {
            for v in [i, j] {
                sim.model.nodes.ext[v as usize][1] -= 0.5 * pressure * (w / 2.0) * m.thickness;
            }
        }
        for e in 0..sim.model.elements.len() {
            let cy: f64 = (0..3).map(|k| sim.model.nodes.pos0[3 * e + k][1]).sum::<f64>() / 3.0;
            if cy > 0.5 * h {
                for k in 0..3 {
                    sim.model.nodes.mass[3 * e + k] *= contrast;
                }
            }
        }
        retime(&mut sim);
        sim.model.nodes.force.copy_from_slice(&sim.model.nodes.ext);
        sim
    };
    let light = build(1.0).params().step.limit;
    let sim = build(1000.0);
    let mut undamped = sim.clone();
    // The uniaxial-strain field is not exact here (the base is fixed):
    // P1 is the reference, the exact field column is left to P1 itself.
    let mut run = mesh_run("density 1000x, loaded block", &bl, &m, sim, DENSITY_TOL, |_| [f64::NAN; 2]);
    run.p1_vs_exact = f64::NAN;
    run.fdem_vs_exact = f64::NAN;
    run.light_dt_limit = Some(light);
    // The same block undamped, suddenly loaded: the conserved quantity of
    // central differences is kinetic + strain + spring - f_ext . u.
    undamped.set_damping(fdem::dynamics::damping::Damping::Off);
    let (mut worst, mut peak) = (0.0f64, 0.0f64);
    let steps = if quick { 20_000 } else { 100_000 };
    let mut conserved = |sim: &mut Simulation, _: &Rules| -> Result<Flow, SolverError> {
        let n = &sim.model.nodes;
        // energies() describes the state the last forces were computed
        // from (time - dt): the work term uses the positions before the
        // last update.
        let en = sim.energies();
        let work: f64 = (0..n.len())
            .map(|i| {
                let d = n.displacement(i);
                let v = n.vel[i];
                let before = [d[0] - v[0] * sim.params().step.dt, d[1] - v[1] * sim.params().step.dt];
                n.ext[i][0] * before[0] + n.ext[i][1] * before[1]
            })
            .sum();
        peak = peak.max(en.strain + en.spring);
        worst = worst.max((en.kinetic + en.strain + en.spring - work).abs());
        Ok(Flow::Continue)
    };
    let mut rules = Rules::steps_from(&undamped, steps);
    if let Some(e) = drive(&mut undamped, &mut rules, &mut [&mut conserved]).error {
        run.error = Some(format!("undamped: {e}"));
    }
    run.energy_drift = Some(worst / peak);
    out.push(run);
    out
}

// ---------------------------------------------------------------------------
// Unit scaling.

/// A small single-flaw specimen (5 cm x 10 cm, a 1.5 cm slit at 45 degrees,
/// 4 mm elements, the paper's material and strengths, a platen at
/// 1e-4 m/s with the density scaled by 2500, the uniaxial start) written in
/// units of `1 / s` metres: s = 1 is SI, s = 1000 is mm-N-s-tonne (MPa for
/// stress, t/mm^3 for density, N/mm for stiffness). In those units a
/// length scales by s, a stress by 1 / s^2, a density by 1 / s^4 (the mass
/// unit is 1000 kg), a speed by s; forces (N) and times (s) do not change.
pub fn units_scene(s: f64, extra: &str) -> String {
    let l = |v: f64| v * s;
    let p = |v: f64| v / (s * s);
    format!(
        r#"name = "units"
description = "stability: unit scaling"

[geometry]
width = {w}
height = {h}
element_size = {es}
min_angle = 25.0

[[geometry.flaw]]
center = [{cx}, {cy}]
length = {fl}
angle = 45.0

[material]
youngs_modulus = {e}
poisson_ratio = 0.25
density = {rho}
thickness = {t}
plane = "strain"

[interface]
normal_stiffness = {{ times_e = 50 }}
shear_stiffness = {{ times_e = 50 }}
tensile_strength = {ts}
cohesion = {co}
friction = 0.2

[[boundary]]
edge = "bottom"
kind = "roller"
fix = "y"

[[boundary]]
edge = "top"
kind = "velocity"
vy = {vy}

[damping]
alpha = 0.8

[time]
steps = 100000
density_scale = 2500
initial_velocity = "uniaxial"
{extra}
[output]
vtu = false
"#,
        w = l(0.05),
        h = l(0.1),
        es = l(0.004),
        cx = l(0.025),
        cy = l(0.05),
        fl = l(0.015),
        e = p(20e9),
        rho = 2700.0 / s.powi(4),
        t = l(0.1),
        ts = p(20e3),
        co = p(100e3),
        vy = l(-1e-4),
    )
}

/// The mesh of the unit-scaling runs, in units of `1 / s` metres: the
/// 5 cm x 10 cm specimen as 10 x 20 structured cells of 5 mm, with a slit
/// flaw along three cell diagonals at 45 degrees (from (15, 35) mm to
/// (30, 50) mm). Scaling a generated mesh instead is not exact: see
/// [`Units::generated_same`].
pub fn units_mesh(s: f64) -> ConformingMesh {
    let mut m = structured(0.05 * s, 0.1 * s, 10, 20);
    let id = |i: u32, j: u32| j * 11 + i;
    m.flaw_edges = (3..6).map(|i| ([id(i, i + 4), id(i + 1, i + 5)], 0)).collect();
    m.check().expect("a valid mesh");
    m
}

/// The specimen in metres and in millimetres, compared in dimensionless
/// form.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Units {
    pub alpha: f64,
    /// Whether the scene's mesher (spade CDT refinement) gave the same
    /// triangles in m and in mm, and how many each.
    pub generated_same: bool,
    pub generated: [usize; 2],
    /// Elements of the compared (structured) mesh.
    pub elements: usize,
    pub steps: u64,
    /// Whether the two meshes have the same triangles, and the largest
    /// node position difference relative to the specimen size.
    pub same_topology: bool,
    pub mesh_difference: f64,
    /// Relative difference of the time steps (s in both).
    pub dt_difference: f64,
    /// Breaks in each run, and whether the two break sequences (step,
    /// interface, end, mode) are the same.
    pub breaks: [usize; 2],
    pub same_breaks: bool,
    /// The first break that differs between the runs: its index and the
    /// steps at which each run made it (the runs stop there).
    pub first_mismatch: Option<(usize, u64, u64)>,
    /// The largest difference of `u / H` after the first break, while the
    /// two runs still had made the same breaks.
    pub u_difference_after: f64,
    pub first_break: Option<u64>,
    /// Largest differences before the first break (every step) of the
    /// dimensionless displacement `u / H`, of the platen load over `E t W`,
    /// and of `stress / E`.
    pub u_difference: f64,
    pub load_difference: f64,
    pub stress_difference: f64,
    pub dt_ratio: f64,
    pub seconds: f64,
    pub error: Option<String>,
}

/// Run the specimen in m and in mm for `steps` steps with local damping
/// `alpha` (0 or the scene's 0.8), comparing every `every` steps.
pub fn units(quick: bool, alpha: f64) -> Units {
    use fdem::run::build;
    use fdem::scene::Scene;
    let start = Instant::now();
    let steps = if quick { 3_000 } else { 20_000 };
    let every = 100;
    let scene = |s: f64| {
        let text = units_scene(s, "").replace("alpha = 0.8", &format!("alpha = {alpha:?}"));
        Scene::from_toml(&text, &format!("units (s = {s})"), std::path::Path::new("."))
            .expect("the units scene is valid")
    };
    let (s0, s1) = (scene(1.0), scene(1000.0));
    // The scene's own mesher, at both scales.
    let (g0, _) = build(&s0).expect("builds in m");
    let (g1, _) = build(&s1).expect("builds in mm");
    let generated_same = g0.triangles == g1.triangles;
    let generated = [g0.triangles.len(), g1.triangles.len()];
    let (m0, m1) = (units_mesh(1.0), units_mesh(1000.0));
    let mut a = Simulation::new(&s0, &m0).expect("builds in m");
    let mut b = Simulation::new(&s1, &m1).expect("builds in mm");
    let same_topology = m0.triangles == m1.triangles && m0.points.len() == m1.points.len();
    let mesh_difference = if same_topology {
        m0.points
            .iter()
            .zip(&m1.points)
            .fold(0.0f64, |d, (p, q)| d.max((p[0] - q[0] / 1000.0).abs().max((p[1] - q[1] / 1000.0).abs()) / 0.1))
    } else {
        f64::INFINITY
    };
    let mut out = Units {
        alpha,
        generated_same,
        generated,
        elements: m0.triangles.len(),
        steps: 0,
        same_topology,
        mesh_difference,
        dt_difference: (a.params().step.dt / b.params().step.dt - 1.0).abs(),
        breaks: [0, 0],
        same_breaks: false,
        first_mismatch: None,
        u_difference_after: 0.0,
        first_break: None,
        u_difference: 0.0,
        load_difference: 0.0,
        stress_difference: 0.0,
        dt_ratio: a.params().step.dt / a.params().step.limit,
        seconds: 0.0,
        error: None,
    };
    if !same_topology {
        out.error = Some("the mesher gave different meshes in m and mm".into());
        return out;
    }
    let top = a.model.groups.iter().position(|g| g.name == "top").expect("top group");
    let (mut du, mut dl, mut ds) = (0.0f64, 0.0f64, 0.0f64);
    // Scales of the dimensionless fields: the specimen height, E, and
    // E t W for a force.
    let (l, e, f) = ([0.1, 100.0], [20e9, 20e9 / 1e6], 20e9 * 0.1 * 0.05);
    let key = |s: &Simulation| s.breaks.iter().map(|k| (k.step, k.interface, k.end, k.mode)).collect::<Vec<_>>();
    let mut u_after = 0.0f64;
    // `b` steps with `a`, in lock-step.
    let mut lockstep = |a: &mut Simulation, _: &Rules| -> Result<Flow, SolverError> {
        b.step()?;
        if a.breaks.len() != b.breaks.len() || key(a) != key(&b) {
            // The runs have taken different breaks: from here on they are
            // different runs, and nothing more is compared.
            return Ok(Flow::Stop("different breaks".into()));
        }
        // Every step until the first break, then every `every` steps.
        if a.breaks.is_empty() || a.step.is_multiple_of(every) {
            let mut d = 0.0f64;
            for i in 0..a.model.nodes.len() {
                let (p, q) = (a.model.nodes.displacement(i), b.model.nodes.displacement(i));
                for c in 0..2 {
                    d = d.max((p[c] / l[0] - q[c] / l[1]).abs());
                }
            }
            if a.breaks.is_empty() {
                let (fa, fb) = (a.group_load(top).0[1], b.group_load(top).0[1]);
                du = du.max(d);
                dl = dl.max((fa - fb).abs() / f);
                for (sa, sb) in a.model.elements.stress.iter().zip(&b.model.elements.stress) {
                    for c in 0..3 {
                        ds = ds.max((sa[c] / e[0] - sb[c] / e[1]).abs());
                    }
                }
            } else {
                u_after = u_after.max(d);
            }
        }
        Ok(Flow::Continue)
    };
    if let Some(err) = drive(&mut a, &mut Rules::until(steps), &mut [&mut lockstep]).error {
        out.error = Some(err.to_string());
    }
    out.u_difference_after = u_after;
    out.steps = a.step;
    out.breaks = [a.breaks.len(), b.breaks.len()];
    let (ka, kb) = (key(&a), key(&b));
    out.same_breaks = ka == kb;
    out.first_mismatch = (0..ka.len().max(kb.len()))
        .find(|&i| ka.get(i) != kb.get(i))
        .map(|i| (i, ka.get(i).map(|k| k.0).unwrap_or(u64::MAX), kb.get(i).map(|k| k.0).unwrap_or(u64::MAX)));
    out.first_break = a.breaks.first().map(|k| k.step);
    out.u_difference = du;
    out.load_difference = dl;
    out.stress_difference = ds;
    out.seconds = start.elapsed().as_secs_f64();
    out
}

// ---------------------------------------------------------------------------
// Loads and platen speeds.

/// The paper's material (E = 20 GPa, nu = 0.25, rho = 2700, t = 0.1 m,
/// plane strain) with springs `beta E t` and its strengths.
pub fn paper_material() -> Material {
    Material { youngs_modulus: 20e9, poisson_ratio: 0.25, density: 2700.0, thickness: 0.1, plane: Plane::Strain }
}

/// One load level on the tension block.
#[derive(Debug, Clone, serde::Serialize)]
pub struct LoadRun {
    /// Top traction over the tensile strength (negative: compression).
    pub factor: f64,
    pub steps: u64,
    pub seconds: f64,
    pub dt_ratio: f64,
    /// Whether every position, velocity, force and stress was finite after
    /// every step taken.
    pub finite: bool,
    pub breaks: usize,
    pub tensile_breaks: usize,
    /// Mean top displacement over the P1 value (the relaxed runs below
    /// the strength; NaN otherwise).
    pub top_over_p1: f64,
    /// Predicted resolution limit of that ratio: 4 ulp(H) / |u_top|, the
    /// round-off of a displacement stored as position minus reference
    /// position.
    pub resolution: f64,
    /// How the run ended.
    pub outcome: String,
}

/// Spring stiffness of the load and platen runs, times E t (the paper's 50).
pub const PAPER_BETA: f64 = 50.0;

/// The 0.1 m x 0.2 m block of 4 x 8 cells, fracture on: bottom roller in y
/// (corner pinned in x), the top pulled by `factor` times the tensile
/// strength (20 kPa), local damping 0.8, `steps` steps.
pub fn load_run(factor: f64, steps: u64) -> LoadRun {
    let start = Instant::now();
    let m = paper_material();
    let mesh = structured(0.1, 0.2, 4, 8);
    let mut sim =
        Simulation::from_model(fdem::mesh::explode::explode(&mesh), &m, &crate::springs(&m, PAPER_BETA), 0.8, 1.0);
    let strength = sim.params().springs.tensile_strength;
    for &i in &sim.model.group("bottom").expect("bottom").nodes.clone() {
        sim.model.nodes.fixed[i as usize] |= 0b10;
    }
    for i in 0..sim.model.nodes.len() {
        if sim.model.nodes.pos0[i] == [0.0, 0.0] {
            sim.model.nodes.fixed[i] |= 0b01;
        }
    }
    let traction = factor * strength;
    for &[i, j] in &sim.model.group("top").expect("top").edges.clone() {
        for v in [i, j] {
            sim.model.nodes.ext[v as usize][1] += 0.5 * traction * 0.025 * m.thickness;
        }
    }
    sim.model.nodes.force.copy_from_slice(&sim.model.nodes.ext);
    let reference = p1::solve_like(&mesh, &m, &sim);
    let top_nodes: Vec<u32> = mesh.group("top").expect("top").edges.iter().flatten().copied().collect();
    let p1_top = top_nodes.iter().map(|&v| reference.u[v as usize][1]).sum::<f64>() / top_nodes.len() as f64;
    let (mut finite, mut outcome) = run_finite(&mut sim, steps, |_| {});
    if finite && factor.abs() < 1.0 && sim.breaks.is_empty() {
        // Below the strength: relax on to the static state, as far as the
        // positions can resolve it.
        if let Err(e) = relax_to(&mut sim, 1e-4, 100_000) {
            outcome = format!("ran {} steps; {e}", sim.step);
        } else {
            outcome = format!("relaxed to 1e-4 in {} steps", sim.step);
        }
        finite = all_finite(&sim);
    }
    let top = sim.model.groups.iter().position(|g| g.name == "top").expect("top");
    let g = &sim.model.groups[top];
    let mean_top =
        g.nodes.iter().map(|&i| sim.model.nodes.displacement(i as usize)[1]).sum::<f64>() / g.nodes.len() as f64;
    let ulp = 0.2f64.to_bits();
    let ulp = f64::from_bits(ulp + 1) - 0.2;
    LoadRun {
        factor,
        steps: sim.step,
        seconds: start.elapsed().as_secs_f64(),
        dt_ratio: sim.params().step.dt / sim.params().step.limit,
        finite,
        breaks: sim.breaks.len(),
        tensile_breaks: sim.breaks.iter().filter(|b| b.mode == fdem::model::SpringState::Tension).count(),
        top_over_p1: mean_top / p1_top,
        resolution: 4.0 * ulp / p1_top.abs(),
        outcome,
    }
}

/// Load factors of the load runs: tiny, below the strength (even with the
/// dynamic overshoot of a suddenly applied load, at most twice the static
/// stress), above it, far beyond it in tension and in compression.
pub const LOAD_FACTORS: [f64; 5] = [1e-9, 0.4, 3.0, 1e3, -1e3];

pub fn loads(quick: bool) -> Vec<LoadRun> {
    let steps = if quick { 4_000 } else { 20_000 };
    LOAD_FACTORS.iter().map(|&f| load_run(f, steps)).collect()
}

/// One platen speed on the elastic bar.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PlatenRun {
    /// Platen speed over the bar wave speed.
    pub speed: f64,
    /// Bar wave speed `sqrt(E_app / rho)`, m/s, and the transit time H / c.
    pub wave_speed: f64,
    pub transit: f64,
    pub steps: u64,
    pub seconds: f64,
    pub dt_ratio: f64,
    pub finite: bool,
    /// Mean near-platen (top) force over `[0.5, 1] H / c`, over the
    /// impedance force `rho c A v`.
    pub near_over_impedance: f64,
    /// Largest far-platen (bottom) force before `0.5 H / c`, over
    /// `rho c A v`.
    pub far_early: f64,
    /// First time the far-platen force reaches `rho c A v`, over `H / c`
    /// (the wave doubles on arriving at a fixed end, so this is its half
    /// height).
    pub arrival: Option<f64>,
    pub outcome: String,
}

/// A slender elastic bar, 2 cm x 20 cm (2 x 20 cells), fracture off,
/// damping off: the bottom a roller in y (the far platen), the top
/// driven down at `speed` times the bar wave speed, for 1.5 transit
/// times. The bar wave speed is that of the bar's apparent modulus with
/// the springs in series, `E_app = E' / (1 + E' / (beta E))`,
/// `E' = E / (1 - nu^2)`.
pub fn platen_run(speed: f64) -> PlatenRun {
    let start = Instant::now();
    let m = paper_material();
    let (w, h) = (0.02, 0.2);
    let mesh = structured(w, h, 2, 20);
    let mut sim = simulation(&mesh, &m, PAPER_BETA, 0.0);
    let ep = m.youngs_modulus / (1.0 - m.poisson_ratio.powi(2));
    let eapp = ep / (1.0 + ep / (PAPER_BETA * m.youngs_modulus));
    let c = (eapp / m.density).sqrt();
    let v = speed * c;
    let (bottom, top) = (
        sim.model.groups.iter().position(|g| g.name == "bottom").expect("bottom"),
        sim.model.groups.iter().position(|g| g.name == "top").expect("top"),
    );
    for &i in &sim.model.groups[bottom].nodes.clone() {
        sim.model.nodes.fixed[i as usize] |= 0b10;
    }
    for &i in &sim.model.groups[top].nodes.clone() {
        sim.model.nodes.fixed[i as usize] |= 0b10;
        sim.model.nodes.vel_bc[i as usize][1] = -v;
    }
    let transit = h / c;
    let z = m.density * c * w * m.thickness * v;
    let steps = (1.5 * transit / sim.params().step.dt).ceil() as u64;
    let (mut near, mut n_near, mut far_early, mut arrival) = (0.0, 0, 0.0f64, None);
    let (finite, outcome) = run_finite(&mut sim, steps, |sim| {
        // The loads of the positions at time - dt.
        let t = (sim.time - sim.params().step.dt) / transit;
        // Compression is a negative y force on the top, positive on the bottom.
        let (fnear, ffar) = (-sim.group_load(top).0[1], sim.group_load(bottom).0[1]);
        if (0.5..=1.0).contains(&t) {
            near += fnear;
            n_near += 1;
        }
        if t < 0.5 {
            far_early = far_early.max(ffar.abs());
        }
        if arrival.is_none() && ffar >= z {
            arrival = Some(t);
        }
    });
    PlatenRun {
        speed,
        wave_speed: c,
        transit,
        steps: sim.step,
        seconds: start.elapsed().as_secs_f64(),
        dt_ratio: sim.params().step.dt / sim.params().step.limit,
        finite,
        near_over_impedance: near / n_near.max(1) as f64 / z,
        far_early: far_early / z,
        arrival,
        outcome,
    }
}

/// Platen speeds over the wave speed.
pub const PLATEN_SPEEDS: [f64; 4] = [1e-4, 1e-2, 0.1, 1.0];

pub fn platen(_quick: bool) -> Vec<PlatenRun> {
    PLATEN_SPEEDS.iter().map(|&s| platen_run(s)).collect()
}

// ---------------------------------------------------------------------------
// Energy.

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

/// The energy balance of a damped run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Balance {
    pub name: String,
    pub elements: usize,
    pub steps: u64,
    pub breaks: usize,
    /// The accumulators at the end, J.
    pub energies: fdem::pipeline::Energies,
    /// Largest `|balance_residual| / max(work_in + initial)` over the
    /// samples, and the residual at the end over the same scale.
    pub worst: f64,
    pub end: f64,
    /// Whether the dissipated energies (damping, friction, breaking) were
    /// never negative and never decreased between samples.
    pub dissipation_ok: bool,
    pub dt_ratio: f64,
    pub seconds: f64,
    pub error: Option<String>,
}

/// Step `sim` for `steps` steps checking the balance every `every`.
pub fn balance_run(name: &str, mut sim: Simulation, steps: u64, every: u64) -> Balance {
    let start = Instant::now();
    let mut out = Balance {
        name: name.into(),
        elements: sim.model.elements.len(),
        steps: 0,
        breaks: 0,
        energies: sim.energies(),
        worst: 0.0,
        end: 0.0,
        dissipation_ok: true,
        dt_ratio: sim.params().step.dt / sim.params().step.limit,
        seconds: 0.0,
        error: None,
    };
    let (mut scale, mut last) = (0.0f64, [0.0f64; 3]);
    let mut residuals = Vec::new();
    let mut sample = |sim: &mut Simulation, _: &Rules| -> Result<Flow, SolverError> {
        if sim.step.is_multiple_of(every) || sim.step == steps {
            let e = sim.energies();
            let d = [e.damped, e.friction, e.broken];
            if d.iter().zip(&last).any(|(now, before)| *now < 0.0 || now < before) {
                out.dissipation_ok = false;
            }
            last = d;
            scale = scale.max((e.work_in + e.initial).abs()).max(e.total());
            residuals.push(e.balance_residual());
            out.energies = e;
        }
        Ok(Flow::Continue)
    };
    if let Some(e) = drive(&mut sim, &mut Rules::until(steps), &mut [&mut sample]).error {
        out.error = Some(e.to_string());
    }
    out.worst = residuals.iter().fold(0.0f64, |m, r| m.max(r.abs())) / scale;
    out.end = out.energies.balance_residual().abs() / scale;
    out.steps = sim.step;
    out.breaks = sim.breaks.len();
    out.seconds = start.elapsed().as_secs_f64();
    out
}

/// The energy balance of two damped runs: the elastic tension block
/// (suddenly loaded to 0.4 of the strength, alpha = 0.8, no break) and the
/// single-flaw specimen of [`units_scene`] loaded past wing onset (breaks,
/// friction on the flaw and the broken faces).
pub fn balances(quick: bool) -> Vec<Balance> {
    let m = paper_material();
    let mesh = structured(0.1, 0.2, 4, 8);
    let mut sim =
        Simulation::from_model(fdem::mesh::explode::explode(&mesh), &m, &crate::springs(&m, PAPER_BETA), 0.8, 1.0);
    for &i in &sim.model.group("bottom").expect("bottom").nodes.clone() {
        sim.model.nodes.fixed[i as usize] |= 0b10;
    }
    for i in 0..sim.model.nodes.len() {
        if sim.model.nodes.pos0[i] == [0.0, 0.0] {
            sim.model.nodes.fixed[i] |= 0b01;
        }
    }
    let traction = 0.4 * sim.params().springs.tensile_strength;
    for &[i, j] in &sim.model.group("top").expect("top").edges.clone() {
        for v in [i, j] {
            sim.model.nodes.ext[v as usize][1] += 0.5 * traction * 0.025 * m.thickness;
        }
    }
    sim.model.nodes.force.copy_from_slice(&sim.model.nodes.ext);
    let elastic = balance_run("elastic block, alpha 0.8", sim, 20_000, 10);
    let fracture = if quick {
        let scene = fdem::scene::Scene::from_toml(&units_scene(1.0, ""), "balance", std::path::Path::new("."))
            .expect("the units scene is valid");
        let (_, sim) = fdem::run::build(&scene).expect("builds");
        balance_run("small single flaw (5 x 10 cm, 4 mm), alpha 0.8", sim, 6_000, 50)
    } else {
        let text = fdem::scene::builtin::text("single-flaw").expect("the builtin scene").replacen(
            "element_size = 0.0026",
            "element_size = 0.004",
            1,
        );
        let scene = fdem::scene::Scene::from_toml(&text, "single-flaw (4 mm)", std::path::Path::new("."))
            .expect("the builtin scene is valid");
        let (_, sim) = fdem::run::build(&scene).expect("builds");
        balance_run("builtin single flaw at 4 mm, alpha 0.8", sim, 12_000, 50)
    };
    vec![elastic, fracture]
}

// ---------------------------------------------------------------------------
// A user-given time step.

/// What a scene with `time.dt` above the limit does.
#[derive(Debug, Clone, serde::Serialize)]
pub struct GivenDt {
    /// The computed limit of the scene (automatic step), s.
    pub limit: f64,
    /// The step asked for, s (1.5 times the limit).
    pub asked: f64,
    /// The error with `unstable_dt = "error"` (the default), if any.
    pub refused: Option<String>,
    /// The step in use with `unstable_dt = "clamp"`.
    pub clamped: Option<f64>,
    pub safety: f64,
    pub seconds: f64,
}

pub fn given_dt() -> GivenDt {
    use fdem::run::build;
    use fdem::scene::Scene;
    let start = Instant::now();
    let load = |extra: &str| Scene::from_toml(&units_scene(1.0, extra), "given-dt", std::path::Path::new("."));
    let (_, auto) = build(&load("").expect("valid")).expect("builds");
    let limit = auto.params().step.limit;
    let asked = 1.5 * limit;
    let refused = match load(&format!("dt = {asked:e}\n")).map(|s| build(&s)) {
        Ok(Ok(_)) => None,
        Ok(Err(e)) | Err(e) => Some(e.to_string()),
    };
    let clamped = load(&format!("dt = {asked:e}\nunstable_dt = \"clamp\"\n"))
        .ok()
        .and_then(|s| build(&s).ok())
        .map(|(_, sim)| sim.params().step.dt);
    GivenDt { limit, asked, refused, clamped, safety: 0.9, seconds: start.elapsed().as_secs_f64() }
}

// ---------------------------------------------------------------------------
// Pass criteria and the table.

/// Largest difference of a dimensionless field between the runs in m and
/// in mm while they agree on their breaks, for a run of `steps` steps: ten
/// times `steps` round-offs (module docs).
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

impl PoissonRun {
    pub fn passed(&self) -> bool {
        let tol = C_BETA / self.beta;
        self.error.is_none() && self.fdem_vs_p1 < tol && self.fdem_vs_exact <= self.p1_vs_exact + tol
    }
}

impl MeshRun {
    /// The stated bound of the FDEM-vs-P1 stress deviation: the element
    /// aspect ratio over beta on slivers, `C_BETA / beta` elsewhere.
    pub fn stress_bound(&self) -> f64 {
        self.aspect.max(C_BETA) / self.beta
    }

    pub fn passed(&self) -> bool {
        let base =
            self.error.is_none() && self.fdem_vs_p1 < C_BETA / self.beta && self.stress_vs_p1 < self.stress_bound();
        let density = match (self.energy_drift, self.light_dt_limit) {
            (Some(d), Some(l)) => d < DRIFT_TOL && (l / self.dt_limit - 1.0).abs() < 1e-12,
            _ => true,
        };
        base && density
    }
}

impl Units {
    pub fn passed(&self) -> bool {
        let tol = units_tol(self.steps);
        let fields = self.u_difference < tol && self.load_difference < tol && self.stress_difference < tol;
        let exact = self.same_topology && self.dt_difference < 1e-12;
        let first = self.first_break.is_some() && self.first_mismatch.is_none_or(|m| m.0 > 0);
        if self.alpha == 0.0 {
            self.error.is_none() && exact && first && fields
        } else {
            // Damped: only the first break must agree (module docs).
            self.error.is_none() && exact && first
        }
    }
}

impl LoadRun {
    /// The bound on `top_over_p1 - 1` below the strength.
    pub fn bound(&self) -> f64 {
        C_BETA / PAPER_BETA + self.resolution
    }

    pub fn passed(&self) -> bool {
        let ran = !self.outcome.starts_with("stopped") && self.finite;
        if self.factor.abs() < 1.0 {
            ran && self.breaks == 0 && (self.top_over_p1 - 1.0).abs() <= self.bound()
        } else if self.factor > 0.0 {
            ran && self.breaks > 0 && self.tensile_breaks > 0
        } else {
            ran && self.breaks > 0
        }
    }
}

impl PlatenRun {
    pub fn passed(&self) -> bool {
        if !self.finite {
            return false;
        }
        if self.speed >= 1.0 {
            // Strain v / c = 1 at the platen: crushing the first row is the
            // physical answer; a typed stop or a finite run both pass.
            return true;
        }
        !self.outcome.starts_with("stopped")
            && (self.near_over_impedance - 1.0).abs() < IMPEDANCE_TOL
            && self.far_early < FAR_EARLY_TOL
            && self.arrival.is_some_and(|a| a >= ARRIVAL.0 && a <= ARRIVAL.1)
    }
}

impl Drift {
    pub fn passed(&self) -> bool {
        self.error.is_none() && self.drift < DRIFT_TOL && self.shadow_drift < DRIFT_TOL
    }
}

impl Balance {
    pub fn passed(&self) -> bool {
        self.error.is_none() && self.worst < BALANCE_TOL && self.dissipation_ok
    }
}

impl GivenDt {
    pub fn passed(&self) -> bool {
        let limit = format!("{:.4e}", self.limit);
        self.refused.as_ref().is_some_and(|m| m.contains("stability limit") && m.contains(&limit))
            && self.clamped.is_some_and(|d| (d / (self.safety * self.limit) - 1.0).abs() < 1e-12)
    }
}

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
