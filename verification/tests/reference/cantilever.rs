//! FDEM on Timoshenko's cantilever, relaxed by kinetic damping: against
//! P1 on the same triangles, against the fine P2 solution under mesh
//! refinement, and against Timoshenko's tip deflection.
//!
//! The cantilever's solution is a cubic, smooth on the scale of the beam,
//! so P1's L2 displacement error falls as h^2 on its three levels
//! (`references.rs` asserts it). FDEM's error against the converged
//! solution is P1's plus the spring compliance, `C / beta` with C about 1
//! (measured on level 0), so at beta = 1e3 the second term is a tenth of
//! P1's error on the finest level or less, and FDEM must converge at P1's
//! rate: the fitted rate is asserted within 0.3 of 2 and of P1's.
//!
//! Local damping does not relax this beam in a test's time, so it is
//! relaxed with nodal masses and kinetic damping (`fdem_run::solve_nodal`)
//! to 1e-5, and the comparison with P1 on the same triangles (the spring
//! compliance `C / beta` plus what the relaxation left, asserted below
//! 2e-3) checks the result.
//!
//! Measured before nodal masses, with kinetic damping on the physical
//! masses (`fdem_run::solve_kinetic`), which stalled near 3e-5 on level 1
//! and 1.0e-4 on level 2 (beta = 1e3, this machine, 221 s in all): 43,000, 300,000 and
//! 600,000 steps on levels 0-2 (135, 542, 2098 elements); FDEM against P2
//! 1.047e-1, 2.611e-2, 6.466e-3 (rate 2.008), P1 1.056e-1, 2.697e-2,
//! 7.365e-3 (rate 1.921); FDEM against P1 on the same triangles 1.0e-3,
//! 8.9e-4, 9.1e-4; tip deflection on level 2 -8.842e-3 m against
//! Timoshenko's -8.900e-3 (0.65%). With nodal masses and kinetic damping
//! (2026-12-21, same machine, 42 s in all): 24,500, 65,850 and 165,150
//! steps, each to 1e-5; FDEM against P2 1.046e-1, 2.617e-2, 6.466e-3; FDEM
//! against P1 on the same triangles 1.03e-3, 8.3e-4, 9.1e-4.

use fdem_verification::reference::data::{displacement_error, fitted_slope, per_vertex};
use fdem_verification::reference::problem::Shape;
use fdem_verification::reference::sweep::{Damping, Sweep, Tol};

use crate::common::{Row, case, record};
use crate::references::tip_value;

/// Unbalanced-force ratio the relaxation aims at.
const KINETIC_TOL: f64 = 1e-5;
/// A cap far above the steps a level needs (165,150 on level 2).
const MAX_STEPS: u64 = 3_000_000;

#[test]
#[ignore = "heavy: about 3.9e8 element-steps (about 45 s); run by .ci/run"]
fn cantilever_fdem_converges_at_the_p1_rate_to_timoshenkos_tip_deflection() {
    let c = case("cantilever");
    let Shape::Cantilever { length, depth, .. } = c.problem.shape else { panic!("cantilever") };
    let beta = 1e3;
    let exact_tip = c.problem.exact([length, 0.5 * depth]).0[1];
    let (mut hs, mut fdem, mut p1) = (Vec::new(), Vec::new(), Vec::new());
    let mut rows = Vec::new();
    let levels = c.skfem.levels.len();
    let meshes = c.all_meshes().unwrap_or_else(|e| panic!("{e}"));
    let all: Vec<usize> = (0..levels).collect();
    let sweep = Sweep::grid(&all, &[beta], Damping::Nodal, Tol::Fixed(KINETIC_TOL), MAX_STEPS);
    for p in sweep.points(&c, &meshes) {
        let p = p.unwrap_or_else(|e| panic!("{e}"));
        let (level, lv, m, f) = (p.level, &c.skfem.levels[p.level], p.cracked, &p.field);
        let (u, seconds) = (&f.u, f.seconds);
        println!("  level {level}: ratio {:.2e} at step {}", f.ratio, f.steps);
        let fine = per_vertex(m, &lv.fine_u);
        let (ef, sf) = (p.u_p2, p.stress_p2);
        let ep = displacement_error(m, &per_vertex(m, &lv.u), &fine);
        let same = p.u_p1;
        println!(
            "cantilever level {level} (h {}, {} el): FDEM {} steps {seconds:.1} s, u vs P2 {:.3e}, stress {:.3e}; \
             P1 u vs P2 {:.3e}; FDEM vs P1 {:.3e}",
            lv.h,
            m.triangles.len(),
            f.steps,
            ef.0,
            sf.0,
            ep.0,
            same.0
        );
        // The spring compliance C / beta with C about 1: below 2e-3.
        assert!(same.0 < 2e-3, "level {level}: FDEM differs from P1 on the same mesh by {:.3e}", same.0);
        hs.push(lv.h);
        fdem.push(ef.0);
        p1.push(ep.0);
        rows.push(Row {
            problem: "cantilever".into(),
            code: "fdem".into(),
            level,
            h: lv.h,
            elements: m.triangles.len(),
            beta: Some(beta),
            tol: Some(KINETIC_TOL),
            steps: Some(f.steps),
            against: "fine P2".into(),
            displacement_l2: ef.0,
            stress_l2: sf.0,
            seconds,
        });
        if level + 1 == levels {
            // Tip deflection at the loaded edge's mid-depth, from the mean
            // of each vertex's copies.
            let mut sum = vec![[0.0; 2]; m.points.len()];
            let mut count = vec![0u32; m.points.len()];
            for (e, t) in m.triangles.iter().enumerate() {
                for (k, &v) in t.iter().enumerate() {
                    sum[v as usize][0] += u[3 * e + k][0];
                    sum[v as usize][1] += u[3 * e + k][1];
                    count[v as usize] += 1;
                }
            }
            let nodal: Vec<[f64; 2]> =
                sum.iter().zip(&count).map(|(s, &k)| [s[0] / k as f64, s[1] / k as f64]).collect();
            let tip = tip_value(m, &nodal, length, 0.5 * depth);
            let err = (tip / exact_tip - 1.0).abs();
            println!(
                "FDEM tip deflection on the finest level: {tip:.6e} against Timoshenko's {exact_tip:.6e} ({err:.2e})"
            );
            assert!(err < 0.02, "FDEM tip deflection {tip} is {err:.2e} from Timoshenko's {exact_tip}");
        }
    }
    record("fdem-p2-cantilever", &rows);
    let rf = fitted_slope(&hs, &fdem);
    let rp = fitted_slope(&hs, &p1);
    println!("fitted rates in h: FDEM {rf:.3}, P1 {rp:.3}");
    assert!((rf - 2.0).abs() < 0.3, "FDEM converges at rate {rf}, not 2");
    assert!((rf - rp).abs() < 0.3, "FDEM converges at rate {rf}, P1 at {rp}");
}
