//! Numerical stability on stiff and extreme cases (the stability suite): one test per
//! case group of [`fdem_verification::stability`], which documents each
//! case, its expected value, the source of that value and the tolerance.
//! The tests run the groups in their quick form and assert the physics;
//! the same figures are the rows of the report's stability table
//! ([`cases`]).

use fdem_verification::p1;
use fdem_verification::reference::data::{per_vertex, read};
use fdem_verification::reference::fdem_run::setup;
use fdem_verification::reference::mesh::mesh;
use fdem_verification::reference::problem::problem;
use fdem_verification::stability::*;

/// The P1 reference solver reproduces scikit-fem's committed P1 solution
/// of the Kirsch plate (nu = 0.25) on the same mesh to solver precision
/// (the tolerance of `verification/tests/reference/references.rs` between
/// scikit-fem and dolfinx), which checks it before it is the reference of
/// the cases below.
#[test]
fn p1_reference_solver_matches_scikit_fem() {
    let p = problem("kirsch").unwrap();
    let r = read("kirsch", "scikit-fem").unwrap();
    for level in 0..2 {
        let m = mesh(&p, p.levels[level]).unwrap();
        let sim = setup(&p, &m, 1e3, 0.2).unwrap();
        let got = p1::solve_like(&m, &p.material.material(), &sim);
        let want = &r.levels[level];
        let scale = want.u.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
        let du = got.u.iter().flatten().zip(want.u.iter().flatten()).fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
        let sscale = want.stress.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
        let ds = got
            .stress
            .iter()
            .flatten()
            .zip(want.stress.iter().flatten())
            .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
        println!("kirsch level {level}: P1 here vs scikit-fem: u {:.1e}, stress {:.1e}", du / scale, ds / sscale);
        assert!(du / scale < 1e-8 && ds / sscale < 1e-8, "level {level}: {:e} {:e}", du / scale, ds / sscale);
        assert_eq!(per_vertex(&m, &got.u).len(), 3 * m.triangles.len());
    }
}

/// Springs of 1 to 10,000 times E on the Kirsch plate: every run stable at
/// the automatic step, the FDEM-vs-P1 error `C / beta` with C below 2 and a
/// fitted slope of -1 (beta >= 10), the step limit falling as
/// `beta^(-1/2)` once the springs dominate the Gershgorin row sums.
#[test]
fn stiffness_keeps_the_run_stable_and_the_error_falls_as_one_over_beta() {
    let s = stiffness(true);
    for r in &s.runs {
        println!(
            "beta {:>7}: {:>7} steps {:>6.2} s, dt {:.3e} (limit {:.3e}), u vs P1 {:.3e} (C = {:.3}), stress {:.3e}",
            r.beta,
            r.steps,
            r.seconds,
            r.dt,
            r.dt_limit,
            r.u_error,
            r.u_error * r.beta,
            r.stress_error
        );
        assert!(r.error.is_none(), "beta {}: {:?}", r.beta, r.error);
        assert!((r.dt / r.dt_limit - 0.9).abs() < 1e-12, "beta {}: not the automatic step", r.beta);
        assert!(
            r.u_error * r.beta < C_BETA,
            "beta {}: error {:e} is {:.2} / beta",
            r.beta,
            r.u_error,
            r.u_error * r.beta
        );
    }
    assert!(s.runs.windows(2).all(|w| w[1].u_error < w[0].u_error), "the error does not fall with stiffness");
    println!("fitted slopes: error {:.3}, dt limit {:.3}", s.error_slope, s.dt_slope);
    assert!((s.error_slope + 1.0).abs() < SLOPE_TOL, "error falls as beta^{}", s.error_slope);
    assert!((s.dt_slope + 0.5).abs() < DT_SLOPE_TOL, "dt limit falls as beta^{}", s.dt_slope);
    assert!(s.rows().iter().all(|r| r.passed));
}

/// Poisson's ratio 0 to 0.49 in plane strain: FDEM stays within
/// `C / beta` of P1 on the same mesh and as close to Kirsch as P1 is; on
/// the cantilever, P1 (and so FDEM) locks as nu nears 1/2.
#[test]
fn poisson_ratio_up_to_049_is_stable_and_matches_p1() {
    for r in poisson(true) {
        println!(
            "kirsch nu {:>4}: {} steps {:.2} s, dt limit {:.3e}; u: FDEM vs P1 {:.3e}, P1 vs Kirsch {:.3e}, FDEM vs Kirsch {:.3e}",
            r.nu, r.steps, r.seconds, r.dt_limit, r.fdem_vs_p1, r.p1_vs_exact, r.fdem_vs_exact
        );
        assert!(r.error.is_none(), "nu {}: {:?}", r.nu, r.error);
        assert!(r.fdem_vs_p1 < C_BETA / r.beta, "nu {}: FDEM vs P1 {:e}", r.nu, r.fdem_vs_p1);
        assert!(
            r.fdem_vs_exact <= r.p1_vs_exact + C_BETA / r.beta,
            "nu {}: FDEM {:e} further from Kirsch than P1 {:e} allows",
            r.nu,
            r.fdem_vs_exact,
            r.p1_vs_exact
        );
        assert!(r.passed());
    }
    let lock = cantilever_locking();
    println!("cantilever, plane strain, P1 vs Timoshenko: {lock:?}");
    let at = |nu: f64| lock.iter().find(|l| l.0 == nu).unwrap().1;
    assert!(at(0.49) > 1.5 * at(0.3), "no locking seen: {lock:?}");
}

/// Slivers of 15 and 5 degrees, sizes varying 100 times, densities 1000 times
/// apart: each stable at the automatic step and within its bound of P1.
#[test]
fn slivers_graded_sizes_and_density_contrast() {
    let runs = mesh_quality(true);
    let slivers: Vec<&MeshRun> = runs.iter().filter(|r| r.name.starts_with("slivers")).collect();
    assert_eq!(slivers.len(), SLIVER_ANGLES.len());
    for (r, theta) in slivers.iter().zip(SLIVER_ANGLES) {
        assert!((r.min_angle - theta).abs() < 1e-6, "sliver angle {} for {theta}", r.min_angle);
    }
    // Thinner slivers, larger jumps over smaller heights: the stress
    // deviation grows as the angle falls.
    assert!(slivers[1].stress_vs_p1 > slivers[0].stress_vs_p1, "no growth of the sliver error with the aspect");
    for r in runs {
        println!(
            "{}: {} el, min angle {:.2}, aspect {:.2}, sizes {:.1}x; {} steps {:.2} s, dt limit {:.3e}; \
             u vs P1 {:.3e}, stress vs P1 {:.3e} (bound {:.3e}), P1 vs exact {:.1e}, energy {:?}, light dt {:?}",
            r.name,
            r.elements,
            r.min_angle,
            r.aspect,
            r.size_ratio,
            r.steps,
            r.seconds,
            r.dt_limit,
            r.fdem_vs_p1,
            r.stress_vs_p1,
            r.stress_bound(),
            r.p1_vs_exact,
            r.energy_drift,
            r.light_dt_limit
        );
        assert!(r.error.is_none(), "{}: {:?}", r.name, r.error);
        assert!(r.fdem_vs_p1 < C_BETA / r.beta, "{}: u vs P1 {:e}", r.name, r.fdem_vs_p1);
        assert!(r.stress_vs_p1 < r.stress_bound(), "{}: stress vs P1 {:e}", r.name, r.stress_vs_p1);
        if r.name.starts_with("slivers") {
            assert!(r.p1_vs_exact < 1e-10, "P1 fails the patch test: {:e}", r.p1_vs_exact);
        }
        if r.name.starts_with("graded") {
            assert!(r.size_ratio >= 100.0, "sizes vary only {}x", r.size_ratio);
        }
        if let (Some(d), Some(l)) = (r.energy_drift, r.light_dt_limit) {
            assert!(d < DRIFT_TOL, "density contrast: undamped energy drift {d:e}");
            assert!((l / r.dt_limit - 1.0).abs() < 1e-12, "the heavy half changed the step limit");
        }
        assert!(r.passed());
    }
}

/// The specimen in m and in mm: the same first break; undamped, the
/// dimensionless fields agree to round-off (`units_tol`) up to it; damped,
/// only the first break is asserted (module docs: why not further).
#[test]
fn unit_scaling_gives_the_same_dimensionless_results() {
    for alpha in [0.0, 0.8] {
        let u = units(true, alpha);
        println!("{u:?}");
        assert!(u.error.is_none(), "alpha {alpha}: {:?}", u.error);
        assert!(u.same_topology && u.mesh_difference < 1e-15, "the scaled meshes differ");
        assert!(u.dt_difference < 1e-12, "dt differs by {:e}", u.dt_difference);
        assert!(u.first_break.is_some(), "alpha {alpha}: nothing broke in {} steps", u.steps);
        assert!(
            u.first_mismatch.is_none_or(|m| m.0 > 0),
            "alpha {alpha}: the first break differs: {:?}",
            u.first_mismatch
        );
        if alpha == 0.0 {
            let tol = units_tol(u.steps);
            for (what, d) in
                [("u / H", u.u_difference), ("load / E t W", u.load_difference), ("stress / E", u.stress_difference)]
            {
                assert!(d < tol, "undamped: {what} differs by {d:e} (tolerance {tol:e}) before the first break");
            }
        }
        assert!(u.passed());
    }
}

/// Loads from 1e-9 to 1e3 times the tensile strength: never a non-finite
/// value; no break below the strength (even with the dynamic overshoot of
/// a sudden load) and the static displacement of P1 there, within what
/// the positions can resolve; tensile breaks above it.
#[test]
fn loads_from_tiny_to_far_beyond_failure_stay_finite() {
    for r in loads(true) {
        println!("{r:?}");
        assert!(r.finite, "load {}: {}", r.factor, r.outcome);
        assert!(!r.outcome.starts_with("stopped"), "load {}: {}", r.factor, r.outcome);
        if r.factor.abs() < 1.0 {
            assert_eq!(r.breaks, 0, "load {}: broke below the strength", r.factor);
            assert!(
                (r.top_over_p1 - 1.0).abs() <= r.bound(),
                "load {}: top displacement {} x P1, bound {}",
                r.factor,
                r.top_over_p1,
                r.bound()
            );
        } else {
            assert!(r.breaks > 0, "load {}: nothing broke", r.factor);
            if r.factor > 0.0 {
                assert_eq!(r.tensile_breaks, r.breaks, "load {}: breaks in shear under pure tension", r.factor);
            }
        }
        assert!(r.passed());
    }
}

/// Platen speeds up to the bar wave speed: finite; below it the near
/// platen carries the impedance force `rho c A v` and the far platen
/// nothing until the wave arrives at `H / c`; at the wave speed the first
/// row is crushed (strain 1) and the run stops with a typed error.
#[test]
fn fast_platens_show_the_stress_wave_not_a_crash() {
    for r in platen(true) {
        println!("{r:?}");
        assert!(r.finite, "speed {}: {}", r.speed, r.outcome);
        if r.speed < 1.0 {
            assert!(!r.outcome.starts_with("stopped"), "speed {}: {}", r.speed, r.outcome);
            assert!(
                (r.near_over_impedance - 1.0).abs() < IMPEDANCE_TOL,
                "speed {}: near force {} x rho c A v",
                r.speed,
                r.near_over_impedance
            );
            assert!(r.far_early < FAR_EARLY_TOL, "speed {}: far platen loaded early ({:e})", r.speed, r.far_early);
            let a = r.arrival.expect("the wave reached the far platen");
            assert!(a >= ARRIVAL.0 && a <= ARRIVAL.1, "speed {}: arrival at {a} H/c", r.speed);
        } else {
            assert!(
                r.outcome.starts_with("ran") || r.outcome.contains("inverted") || r.outcome.contains("diverged"),
                "speed {}: {}",
                r.speed,
                r.outcome
            );
        }
        assert!(r.passed());
    }
}

/// Undamped and unbroken: the energy does not drift over 100,000 steps.
#[test]
fn undamped_energy_does_not_drift() {
    let d = drift(100_000);
    println!("{d:?}");
    assert!(d.error.is_none(), "{:?}", d.error);
    assert!(d.drift < DRIFT_TOL, "mean total energy drifted by {:e}", d.drift);
    assert!(d.shadow_drift < DRIFT_TOL, "the leapfrog invariant drifted by {:e}", d.shadow_drift);
}

/// Damped, with and without fracture: the dissipated energies never
/// negative or decreasing, and the balance closes within 1%.
#[test]
fn damped_energy_balance_closes() {
    for b in balances(true) {
        println!("{b:?}");
        assert!(b.error.is_none(), "{}: {:?}", b.name, b.error);
        assert!(b.dissipation_ok, "{}: a dissipated energy fell or went negative", b.name);
        assert!(b.worst < BALANCE_TOL, "{}: balance residual {:e} of the work in", b.name, b.worst);
    }
}

/// A step above the limit is refused with the limit in the message, or
/// clamped to `safety` times the limit.
#[test]
fn a_given_step_above_the_limit_is_refused_or_clamped() {
    let g = given_dt();
    println!("{g:?}");
    let msg = g.refused.as_deref().expect("refused");
    assert!(msg.contains(&format!("{:.4e}", g.limit)), "the message does not state the limit: {msg}");
    let d = g.clamped.expect("clamped");
    assert!((d / (g.safety * g.limit) - 1.0).abs() < 1e-12, "clamped to {d:e}");
    assert!(g.passed());
}

/// The stability table as the report draws it (every group again, so
/// ignored by default): `cargo test -p fdem-verification --test stability
/// -- --ignored --nocapture`.
#[test]
#[ignore]
fn stability_table() {
    let rows = cases(true);
    println!("{}", serde_json::to_string_pretty(&rows).unwrap());
    for r in &rows {
        assert!(r.passed, "{} / {}: {}", r.case, r.setting, r.outcome);
    }
}

/// The energy balance on the builtin single flaw at 4 mm, 12,000 steps
/// (wing onset near step 8,700): about half a minute, so ignored by
/// default; `balances(false)` is what the full table uses.
#[test]
#[ignore]
fn damped_energy_balance_closes_on_the_builtin_single_flaw() {
    for b in balances(false) {
        println!("{b:?}");
        assert!(b.error.is_none(), "{}: {:?}", b.name, b.error);
        assert!(b.dissipation_ok, "{}: a dissipated energy fell or went negative", b.name);
        assert!(b.worst < BALANCE_TOL, "{}: balance residual {:e} of the work in", b.name, b.worst);
    }
}
