//! FDEM against the fine P2 solution under mesh refinement, and against
//! Kirsch's analytical stress.
//!
//! The FDEM error against the converged solution is the P1 discretisation
//! error plus the spring compliance: `||u_fdem - u|| <= ||u_p1 - u|| +
//! C / beta` (`fdem_p1.rs` measures C of about 0.8 on these meshes). At
//! beta = 1e3 the second term is below 1e-3, a tenth of the P1 error on the
//! finest Kirsch level (7e-3), so the FDEM error must fall at P1's rate:
//! the test fits both rates on the same meshes and asserts they agree
//! within 0.3.
//!
//! P1's own rate on these Kirsch meshes is about 1.35, not yet the
//! asymptotic 2: the Kirsch field varies on the scale a/4 near the hole
//! (the a^4/r^4 terms) and the finest level has h = a/4 (hole segments
//! a/16). `cantilever.rs` checks FDEM's rate 2 on the cantilever, whose
//! solution is smooth on the scale of the beam (relaxed there by kinetic
//! damping: local damping does not relax that slender beam in a test's
//! time).
//!
//! Relaxed with nodal masses and kinetic damping
//! (`fdem_run::solve_nodal`). Measured before them, with the physical
//! masses and local damping (alpha = 0.2, beta = 1e3, to 1e-5, on this
//! shared machine):
//! 44,300 steps on level 0 (106 elements), 66,000 on level 1 (379),
//! 128,850 on level 2 (1447), 70 s in all: about 2.2e8 element-steps
//! (with alpha = 0.3, level 2 took 870,250 steps). Ignored by default to
//! keep `cargo test` quick; `.ci/run` runs it. FDEM against P2: 2.476e-2,
//! 1.057e-2, 3.442e-3 (rate 1.42); P1: 2.521e-2, 1.104e-2, 3.865e-3 (rate
//! 1.35); hoop stress next to the side 2.821 S against Kirsch's 2.735 S at
//! the same centroids (+3.1%). With nodal masses and kinetic damping
//! (2026-12-21, same machine, 4.4 s in all): 6,700, 11,350 and 25,100
//! steps; FDEM against P2 2.478e-2, 1.062e-2, 3.362e-3.

use fdem_verification::reference::data::{displacement_error, fitted_slope, per_vertex, stress_error};
use fdem_verification::reference::fdem_run::TOL;
use fdem_verification::reference::problem::Shape;
use fdem_verification::reference::sweep::{Damping, Sweep, Tol};

use crate::common::{Row, case, record};

#[test]
#[ignore = "heavy: about 4e7 element-steps (5 s); run by .ci/run"]
fn kirsch_fdem_converges_to_p2_at_the_p1_rate() {
    let c = case("kirsch");
    let beta = 1e3;
    let Shape::Kirsch { radius, stress, .. } = c.problem.shape else { panic!("kirsch") };
    let (mut hs, mut fdem, mut p1) = (Vec::new(), Vec::new(), Vec::new());
    let mut rows = Vec::new();
    let meshes = c.all_meshes().unwrap_or_else(|e| panic!("{e}"));
    let levels: Vec<usize> = (0..c.skfem.levels.len()).collect();
    let sweep = Sweep::grid(&levels, &[beta], Damping::Nodal, Tol::Fixed(TOL), 20_000_000);
    for p in sweep.points(&c, &meshes) {
        let p = p.unwrap_or_else(|e| panic!("{e}"));
        let (level, lv, m, f) = (p.level, &c.skfem.levels[p.level], p.cracked, &p.field);
        let fine = per_vertex(m, &lv.fine_u);
        let (ef, sf) = (p.u_p2, p.stress_p2);
        let ep = displacement_error(m, &per_vertex(m, &lv.u), &fine);
        let sp = stress_error(m, &lv.stress, &lv.fine_stress);
        println!(
            "kirsch level {level} (h {}, {} el): FDEM {} steps {:.1} s, u vs P2 {:.3e}, stress {:.3e}; P1 u {:.3e}, stress {:.3e}",
            lv.h,
            m.triangles.len(),
            f.steps,
            f.seconds,
            ef.0,
            sf.0,
            ep.0,
            sp.0
        );
        hs.push(lv.h);
        fdem.push(ef.0);
        p1.push(ep.0);
        rows.push(Row {
            problem: "kirsch".into(),
            code: "fdem".into(),
            level,
            h: lv.h,
            elements: m.triangles.len(),
            beta: Some(beta),
            tol: Some(TOL),
            steps: Some(f.steps),
            against: "fine P2".into(),
            displacement_l2: ef.0,
            stress_l2: sf.0,
            seconds: f.seconds,
        });
        // Hoop stress next to the hole's side: the elements at the node
        // (0, a) against Kirsch's sigma_xx at their centroids (a CST
        // element's stress is its mean, sampled best at the centroid).
        if level + 1 == c.skfem.levels.len() {
            let (mut got, mut want) = (0.0, 0.0);
            for (e, t) in m.triangles.iter().enumerate() {
                if t.iter().any(|&v| {
                    let p = m.points[v as usize];
                    p[0].abs() < 1e-12 && (p[1] - radius).abs() < 1e-12
                }) {
                    let x = t.map(|v| m.points[v as usize]);
                    let cen = [(x[0][0] + x[1][0] + x[2][0]) / 3.0, (x[0][1] + x[1][1] + x[2][1]) / 3.0];
                    got += f.stress[e][0];
                    want += c.problem.exact(cen).1[0];
                }
            }
            let err = (got / want - 1.0).abs();
            println!(
                "FDEM hoop stress at the side: {:.4} S against Kirsch {:.4} S at the same centroids",
                got / stress,
                want / stress
            );
            assert!(err < 0.05, "FDEM hoop stress next to the side differs by {err:.3e} from Kirsch at its centroids");
        }
    }
    record("fdem-p2-kirsch", &rows);
    let rf = fitted_slope(&hs, &fdem);
    let rp = fitted_slope(&hs, &p1);
    println!("fitted rates in h: FDEM {rf:.3}, P1 {rp:.3}");
    assert!((rf - rp).abs() < 0.3, "FDEM converges at rate {rf}, P1 at {rp}");
    assert!(rf > 1.0, "FDEM converges at rate {rf}");
}
