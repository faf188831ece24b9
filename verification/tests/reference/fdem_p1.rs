//! FDEM against P1 on the same triangles, springs intact.
//!
//! With the springs rigid the exploded FDEM mesh is the conforming P1 mesh,
//! and its relaxed state is the P1 solution (the corotational CST is the
//! linear CST at these strains, 1e-4 and below). With springs of stiffness
//! `k = beta E t` every interface opens by `[u] = sigma n t L / (2 k)`
//! (see `tests/elastic/patch.rs`), which adds a compliance of relative size
//! `O(E / k * t) = O(1 / beta)`: so the FDEM field differs from P1 by
//! `C / beta` with C of order one, set by the mesh. The tests fit the slope
//! of log(error) against log(beta) and assert it is -1 within 0.15, and the
//! error at the stiffest setting, beta = 1e4, below 1e-3.
//!
//! Tolerance of the relaxation: an unbalanced-force ratio (checked every 50
//! steps) of `1e-2 / beta` in the sweeps, so that what the relaxation
//! leaves stays about 1% of the spring error `C / beta` it is meant to
//! show; 1e-5 elsewhere. (On the coarse Kirsch plate at beta = 100,
//! relaxing to 1e-7 instead of 1e-5 changes the relative displacement
//! error by 3e-5, 8.511e-3 against 8.537e-3; at beta = 1e4 a tolerance of
//! 1e-5 left the error 20% below C / beta and the stress error twice it.)
//!
//! Relaxation: nodal masses and kinetic damping
//! (`fdem_run::solve_nodal`). The relaxed state is the static equilibrium
//! whatever the masses and the damping; only the number of steps to reach
//! it changes, and on these meshes it changes by up to 30 times. Measured
//! before nodal masses, with the physical masses, steps to the ratio 1e-5
//! at beta = 1e3 (1e-4 at beta = 100) under local damping:
//!
//! | mesh | alpha 0.8 | 0.3 | 0.2 | 0.1 |
//! | --- | --- | --- | --- | --- |
//! | Kirsch level 0 (106 el) | 444,100 | 27,050 | 44,400 | |
//! | Kirsch level 1 (379 el) | 1,469,650 | 108,050 | 66,000 | 155,500 |
//! | block, plane strain (42 el) | stalls near 1e-4 | 369,750 | | 43,750 |
//! | Griffith level 0 (365 el), beta 100 | | 338,200 | | 15,700 |
//!
//! The errors against P1 agree to a few percent across alpha (what the
//! tolerance leaves). With nodal masses and kinetic damping, Kirsch level 0
//! takes 6,700 steps to 1e-5 at beta = 1e3, level 1 11,350, and Griffith
//! level 0, its corner pin and roller released first, 7,200
//! (`docs/results.md`, "Static relaxation").

use fdem_verification::reference::data::{displacement_error, fitted_slope, per_vertex, stress_error};
use fdem_verification::reference::sweep::{Damping, Sweep, Tol};

use crate::common::{Row, case, record};

/// `betas` on the coarsest level of a problem, with nodal masses and
/// kinetic damping, each to `1e-2 / beta`.
fn beta_sweep(betas: &[f64]) -> Sweep {
    Sweep::grid(&[0], betas, Damping::Nodal, Tol::OfBeta, 4_000_000)
}

/// Kirsch's plate, coarsest mesh: the FDEM field tends to P1 as 1 / beta.
#[test]
fn kirsch_fdem_tends_to_p1_as_one_over_beta() {
    let c = case("kirsch");
    let level = 0;
    let meshes = c.all_meshes().unwrap_or_else(|e| panic!("{e}"));
    let m = &meshes[level].1;
    let betas = [1e1, 1e2, 1e3, 1e4];
    let mut du = Vec::new();
    let mut ds = Vec::new();
    let mut rows = Vec::new();
    for p in beta_sweep(&betas).points(&c, &meshes) {
        let p = p.unwrap_or_else(|e| panic!("{e}"));
        let (f, eu, es) = (&p.field, p.u_p1, p.stress_p1);
        println!(
            "kirsch level {level} ({} el) beta {:e}: {} steps, {:.2} s; u vs P1 L2 {:.3e} max {:.3e}; stress L2 {:.3e} max {:.3e}",
            p.elements(),
            p.beta,
            f.steps,
            f.seconds,
            eu.0,
            eu.1,
            es.0,
            es.1
        );
        du.push(eu.0);
        ds.push(es.0);
        for (against, u, s) in [("P1 same mesh", eu.0, es.0), ("fine P2", p.u_p2.0, p.stress_p2.0)] {
            rows.push(Row {
                problem: "kirsch".into(),
                code: "fdem".into(),
                level,
                h: p.h,
                elements: p.elements(),
                beta: Some(p.beta),
                tol: Some(p.tol),
                steps: Some(f.steps),
                against: against.into(),
                displacement_l2: u,
                stress_l2: s,
                seconds: f.seconds,
            });
        }
    }
    for r in [&c.skfem, &c.dolfinx] {
        let l = &r.levels[level];
        let e = displacement_error(m, &per_vertex(m, &l.u), &per_vertex(m, &l.fine_u));
        let s = stress_error(m, &l.stress, &l.fine_stress);
        rows.push(Row {
            problem: "kirsch".into(),
            code: format!("{} {} P1", r.library, r.version),
            level,
            h: l.h,
            elements: m.triangles.len(),
            beta: None,
            tol: None,
            steps: None,
            against: "fine P2".into(),
            displacement_l2: e.0,
            stress_l2: s.0,
            seconds: l.seconds,
        });
    }
    record("fdem-p1-kirsch", &rows);
    let su = fitted_slope(&betas, &du);
    let ss = fitted_slope(&betas, &ds);
    println!("fitted slope in beta: displacement {su:.3}, stress {ss:.3}; C = error x beta: {:.3?}", {
        betas.iter().zip(&du).map(|(b, e)| b * e).collect::<Vec<_>>()
    });
    assert!((su + 1.0).abs() < 0.15, "displacement error falls as beta^{su}, expected beta^-1");
    assert!((ss + 1.0).abs() < 0.15, "stress error falls as beta^{ss}, expected beta^-1");
    for (b, e) in betas.iter().zip(&du) {
        assert!(e * b < 2.0, "beta {b}: error {e:e} is {:.2} / beta, expected O(1) / beta", e * b);
    }
    assert!(du[3] < 1e-3, "at beta 1e4 the displacement differs from P1 by {:e}", du[3]);
}

/// The uniform block, plane strain and plane stress, coarsest mesh: here
/// P1 is exact, and FDEM differs from it by `C / beta`.
#[test]
fn uniaxial_fdem_differs_from_p1_by_the_spring_compliance() {
    for name in ["uniaxial-strain", "uniaxial-stress"] {
        let c = case(name);
        let meshes = c.all_meshes().unwrap_or_else(|e| panic!("{e}"));
        let mut errs = Vec::new();
        let betas = [1e1, 1e2, 1e3];
        for p in beta_sweep(&betas).points(&c, &meshes) {
            let p = p.unwrap_or_else(|e| panic!("{e}"));
            let (f, eu, es, beta) = (&p.field, p.u_p1, p.stress_p1, p.beta);
            println!(
                "{name} ({} el) beta {beta:e}: {} steps {:.2} s; u vs P1 L2 {:.3e} max {:.3e}; stress L2 {:.3e}",
                p.elements(),
                f.steps,
                f.seconds,
                eu.0,
                eu.1,
                es.0
            );
            assert!(eu.0 * beta < 2.0, "{name} beta {beta}: error {:e} is {:.2} / beta", eu.0, eu.0 * beta);
            errs.push(eu.0);
        }
        let s = fitted_slope(&betas, &errs);
        println!("{name}: fitted slope in beta {s:.3}");
        assert!((s + 1.0).abs() < 0.15, "{name}: error falls as beta^{s}, expected beta^-1");
    }
}

/// Griffith's inclined crack, coarsest mesh: the slit is a flaw (its faces
/// start broken and touch only through contact, which the opening keeps
/// idle), so the rigid-spring limit of FDEM is P1 on the mesh whose inner
/// crack nodes are duplicated, which is the mesh the references solved on.
/// The FDEM field tends to it as `C / beta`.
#[test]
fn griffith_fdem_tends_to_p1_with_an_open_crack() {
    let c = case("griffith");
    let meshes = c.all_meshes().unwrap_or_else(|e| panic!("{e}"));
    let betas = [1e1, 1e2, 1e3];
    let mut du = Vec::new();
    let mut rows = Vec::new();
    for p in beta_sweep(&betas).points(&c, &meshes) {
        let p = p.unwrap_or_else(|e| panic!("{e}"));
        let (f, eu, es) = (&p.field, p.u_p1, p.stress_p1);
        println!(
            "griffith level 0 ({} el) beta {:e}: {} steps {:.2} s; u vs P1 L2 {:.3e} max {:.3e}; stress L2 {:.3e}",
            p.elements(),
            p.beta,
            f.steps,
            f.seconds,
            eu.0,
            eu.1,
            es.0
        );
        du.push(eu.0);
        rows.push(Row {
            problem: "griffith".into(),
            code: "fdem".into(),
            level: 0,
            h: p.h,
            elements: p.elements(),
            beta: Some(p.beta),
            tol: Some(p.tol),
            steps: Some(f.steps),
            against: "P1 same mesh".into(),
            displacement_l2: eu.0,
            stress_l2: es.0,
            seconds: f.seconds,
        });
    }
    record("fdem-p1-griffith", &rows);
    let s = fitted_slope(&betas, &du);
    println!("griffith: fitted slope in beta {s:.3}");
    assert!((s + 1.0).abs() < 0.15, "griffith: error falls as beta^{s}, expected beta^-1");
    assert!(du[2] * 1e3 < 2.0, "griffith beta 1e3: error {:e}", du[2]);
}
