//! The reference solutions themselves, before any FDEM run: scikit-fem and
//! dolfinx must agree to solver precision on the same meshes (which checks
//! both, and the problem statement each script builds), P1 must pass the
//! patch test exactly, P1 must converge to the fine P2 solution at its
//! rate (`||u_h - u|| = O(h^2)` in L2), and the fine P2 solution must
//! match the analytical values: Timoshenko's tip deflection 0.008900 and
//! Kirsch's hoop stress `3 S` at the hole's side.

use fdem_verification::reference::data::{displacement_error, fitted_slope, per_vertex, stress_error};
use fdem_verification::reference::problem::{Shape, load_problems};

use crate::common::{Row, case, record};

/// Two direct solves of the same linear system in double precision differ
/// by about the condition number times 1e-16: the cantilever's stiffness
/// (E = 3e7 on a 48 m beam) has a condition number near 1e6, so 1e-8 leaves
/// a margin of 100 over the largest difference seen (7.5e-11).
const LIBRARIES: f64 = 1e-8;

fn max_rel<const N: usize>(a: &[[f64; N]], b: &[[f64; N]]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let d = a.iter().flatten().zip(b.iter().flatten()).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    d / scale
}

#[test]
fn scikit_fem_and_dolfinx_agree_to_solver_precision() {
    for p in load_problems().unwrap() {
        let c = case(&p.name);
        println!("{}: scikit-fem {} vs dolfinx {}", p.name, c.skfem.version, c.dolfinx.version);
        assert_eq!(c.skfem.library, "scikit-fem");
        assert_eq!(c.dolfinx.library, "dolfinx");
        for (i, (a, b)) in c.skfem.levels.iter().zip(&c.dolfinx.levels).enumerate() {
            let m = c.meshes(i).unwrap_or_else(|e| panic!("{e}")).1;
            let du = displacement_error(&m, &per_vertex(&m, &a.u), &per_vertex(&m, &b.u));
            let ds = stress_error(&m, &a.stress, &b.stress);
            let fu = max_rel(&a.fine_u, &b.fine_u);
            let fs = max_rel(&a.fine_stress, &b.fine_stress);
            println!(
                "  level {i}: P1 u L2 {:.1e} max {:.1e}, P1 stress L2 {:.1e} max {:.1e}; P2 sampled u {fu:.1e}, stress {fs:.1e}",
                du.0, du.1, ds.0, ds.1
            );
            for (what, d) in [("P1 u", du.0.max(du.1)), ("P1 stress", ds.0.max(ds.1)), ("P2 u", fu), ("P2 stress", fs)]
            {
                assert!(d < LIBRARIES, "{} level {i}: {what} differs by {d:e} between the libraries", p.name);
            }
        }
        for (k, v) in &c.skfem.fine.scalars {
            let w = c.dolfinx.fine.scalars[k];
            assert!((v - w).abs() <= LIBRARIES * w.abs(), "{}: {k} = {v} (scikit-fem) vs {w} (dolfinx)", p.name);
        }
    }
}

/// The uniform stress of the block is in the P1 space: both libraries
/// reproduce it to round-off (the patch test), which also checks that the
/// exact solution the Rust side states is the one the scripts solved for.
#[test]
fn p1_reproduces_the_uniform_block_exactly() {
    for name in ["uniaxial-strain", "uniaxial-stress"] {
        let c = case(name);
        for i in 0..c.skfem.levels.len() {
            let m = c.mesh(i).unwrap_or_else(|e| panic!("{e}"));
            let exact_u: Vec<[f64; 2]> = m.points.iter().map(|&x| c.problem.exact(x).0).collect();
            let exact_s: Vec<[f64; 3]> = (0..m.triangles.len()).map(|_| c.problem.exact([0.0, 0.0]).1).collect();
            for r in [&c.skfem, &c.dolfinx] {
                let du = displacement_error(&m, &per_vertex(&m, &r.levels[i].u), &per_vertex(&m, &exact_u));
                let ds = stress_error(&m, &r.levels[i].stress, &exact_s);
                println!("{name} level {i} {}: u {:.1e}, stress {:.1e} from exact", r.library, du.1, ds.1);
                assert!(du.1 < 1e-10 && ds.1 < 1e-10, "{name} level {i} {}: {du:?} {ds:?}", r.library);
            }
        }
    }
}

/// P1 against the fine P2 solution on each level: the relative L2
/// displacement errors, the fitted rate, and the local rates between
/// successive levels. Records the errors and the libraries' wall times.
fn p1_rates(name: &str) -> Vec<(f64, Vec<f64>)> {
    let c = case(name);
    let mut rows = Vec::new();
    let mut out = Vec::new();
    for r in [&c.skfem, &c.dolfinx] {
        let (mut hs, mut errs) = (Vec::new(), Vec::new());
        for (i, lv) in r.levels.iter().enumerate() {
            let m = c.mesh(i).unwrap_or_else(|e| panic!("{e}"));
            let e = displacement_error(&m, &per_vertex(&m, &lv.u), &per_vertex(&m, &lv.fine_u));
            let s = stress_error(&m, &lv.stress, &lv.fine_stress);
            hs.push(lv.h);
            errs.push(e.0);
            rows.push(Row {
                problem: name.into(),
                code: format!("{} {} P1", r.library, r.version),
                level: i,
                h: lv.h,
                elements: m.triangles.len(),
                beta: None,
                tol: None,
                steps: None,
                against: "fine P2".into(),
                displacement_l2: e.0,
                stress_l2: s.0,
                seconds: lv.seconds,
            });
        }
        let rate = fitted_slope(&hs, &errs);
        let local: Vec<f64> = (1..hs.len()).map(|i| (errs[i - 1] / errs[i]).ln() / (hs[i - 1] / hs[i]).ln()).collect();
        let shown: Vec<String> = errs.iter().map(|e| format!("{e:.3e}")).collect();
        println!(
            "{name} {}: P1 vs P2 errors {shown:?} at h {hs:?}: fitted rate {rate:.3}, local {local:.3?}",
            r.library
        );
        out.push((rate, local));
    }
    record(&format!("p1-{name}"), &rows);
    out
}

/// The cantilever, whose solution (a cubic) is smooth on the scale of the
/// beam: P1's L2 displacement error falls as h^2 (Ciarlet, The Finite
/// Element Method for Elliptic Problems, thm 3.2.5 with the Aubin-Nitsche
/// argument); the fitted rate must be 2 within 0.3. The P2 mesh is 4 times
/// finer than the finest level and its error is O(h^3): it does not limit
/// the rate.
#[test]
fn p1_converges_to_the_fine_p2_solution_at_rate_two() {
    for (rate, _) in p1_rates("cantilever") {
        assert!((rate - 2.0).abs() < 0.3, "cantilever: P1 converges at rate {rate}, expected 2");
    }
}

/// The Kirsch plate's levels are not yet asymptotic: its field varies on
/// the scale a/4 next to the hole (the a^4/r^4 terms) and the finest level
/// has h = a/4. Measured with one more level (h = a/8, against a P2 mesh
/// twice as fine again, off-line): local rates 1.19, 1.51, 1.66, rising to
/// 2. The test asserts the fitted rate is above 1.2 and the local rate
/// rises with refinement.
#[test]
fn p1_on_the_kirsch_plate_converges_towards_rate_two() {
    for (rate, local) in p1_rates("kirsch") {
        assert!(rate > 1.2 && rate < 2.3, "kirsch: P1 converges at rate {rate}");
        assert!(local.windows(2).all(|w| w[1] > w[0]), "kirsch: local rates {local:?} do not rise");
    }
}

/// Timoshenko's tip deflection, `u_y(L, 0) = -0.008900` m: the fine P2
/// solution within 1e-6 (it converges as h^3, and is 4 times finer than
/// the finest P1 mesh), the finest P1 mesh within 2% (P1 in bending is
/// stiff: its error is O(h^2) with a large constant).
#[test]
fn cantilever_tip_deflection_is_timoshenkos() {
    let c = case("cantilever");
    let Shape::Cantilever { length, depth, .. } = c.problem.shape else { panic!("cantilever") };
    let probe = c.problem.probes["tip_deflection"];
    let exact = probe.exact(&c.problem);
    let formula = c.problem.exact([length, 0.5 * depth]).0[1];
    assert!((formula + 0.008900).abs() < 5e-7, "the stated solution gives {formula}, not -0.008900");
    for r in [&c.skfem, &c.dolfinx] {
        let got = r.fine.scalars["tip_deflection"];
        println!("{} P2 ({} dofs): tip deflection {got:.6e}, exact {exact:.6e}", r.library, r.fine.dofs);
        assert!((got / exact - 1.0).abs() < 1e-6, "{}: P2 tip deflection {got} vs {exact}", r.library);
        // P1 on the finest level: linear along the loaded edge at y = D/2.
        let last = c.problem.levels.len() - 1;
        let m = c.mesh(last).unwrap_or_else(|e| panic!("{e}"));
        let u = &r.levels[last].u;
        let tip = tip_value(&m, u, length, 0.5 * depth);
        let err = (tip / formula - 1.0).abs();
        println!("{} P1 finest (h = {}): tip deflection {tip:.6e}, error {err:.2e}", r.library, c.problem.levels[last]);
        assert!(err < 0.02, "{}: P1 tip deflection {tip} is {err:.2e} from {formula}", r.library);
    }
}

/// The y displacement at `(x, y)` on the edge `x = length` of `mesh`, by
/// linear interpolation along the boundary edge that contains it.
pub fn tip_value(mesh: &fdem::mesh::ConformingMesh, u: &[[f64; 2]], x: f64, y: f64) -> f64 {
    let g = mesh.group("right").expect("group right");
    for &[a, b] in &g.edges {
        let (pa, pb) = (mesh.points[a as usize], mesh.points[b as usize]);
        let (lo, hi) = (pa[1].min(pb[1]), pa[1].max(pb[1]));
        if (pa[0] - x).abs() < 1e-9 && lo <= y && y <= hi {
            let t = (y - pa[1]) / (pb[1] - pa[1]);
            return (1.0 - t) * u[a as usize][1] + t * u[b as usize][1];
        }
    }
    panic!("no edge of the right boundary contains y = {y}");
}

/// Kirsch's hoop stress, `3 S` at the hole's side and `-S` at its pole:
/// the fine P2 solution at the probe points (1e-3 a out of the hole,
/// inside one cell) within 1% of the exact stress there (the hole is a
/// polygon of 101 sides a quarter: its corners perturb the stress next to
/// the boundary), and the exact stress at the probe within 1% of the
/// values at the hole itself. So the P2 hoop stress at the side is within
/// 2% of `3 S`, inside the required 5% (asserted).
#[test]
fn kirsch_hoop_stress_is_three_times_the_remote_stress() {
    let c = case("kirsch");
    let Shape::Kirsch { stress, .. } = c.problem.shape else { panic!("kirsch") };
    for (name, at_hole) in [("hoop_side", 3.0 * stress), ("hoop_pole", -stress)] {
        let probe = c.problem.probes[name];
        let exact = probe.exact(&c.problem);
        assert!((exact / at_hole - 1.0).abs() < 0.01, "{name}: exact {exact} at the probe vs {at_hole} at the hole");
        for r in [&c.skfem, &c.dolfinx] {
            let got = r.fine.scalars[name];
            let err = (got / exact - 1.0).abs();
            println!(
                "{} P2: {name} {got:.5e} Pa, exact there {exact:.5e} ({err:.2e}), {:.4} x S (hole: {})",
                r.library,
                got / stress,
                at_hole / stress
            );
            assert!(err < 0.01, "{}: {name} {got} vs {exact}", r.library);
            assert!((got / at_hole - 1.0).abs() < 0.05, "{}: {name} {got} not within 5% of {at_hole}", r.library);
        }
    }
}

/// Griffith's inclined crack (beta = 60 degrees from the load): the fine
/// P2 solution's opening at the centre, `4 S sin^2 beta a / E'`, and its
/// stress intensity factors by displacement correlation (fitted over
/// r = 0.2 a .. 0.6 a, see `references/fdem_problems.py`), within 5% of
/// Westergaard's infinite-plate values. The plate's finite width (a / W =
/// 0.075) raises them by about 1% (Feddersen's sqrt(sec(pi a / W))).
#[test]
fn griffith_crack_opening_and_stress_intensity() {
    let c = case("griffith");
    let Shape::Griffith { half_length: a, inclination, stress, .. } = c.problem.shape else { panic!("griffith") };
    let m = c.problem.material;
    let ep = m.youngs_modulus / (1.0 - m.poisson_ratio.powi(2));
    let b = inclination.to_radians();
    let root = stress * (std::f64::consts::PI * a).sqrt();
    let want = [
        ("opening_centre", 4.0 * stress * b.sin().powi(2) * a / ep),
        ("K_I", root * b.sin().powi(2)),
        ("K_II", root * b.sin() * b.cos()),
    ];
    for r in [&c.skfem, &c.dolfinx] {
        for (name, w) in want {
            let got = r.fine.scalars[name].abs();
            let err = got / w - 1.0;
            println!(
                "{} P2 ({} dofs): {name} {got:.5e}, Westergaard {w:.5e}, {:+.2}%",
                r.library,
                r.fine.dofs,
                100.0 * err
            );
            assert!(err.abs() < 0.05, "{}: {name} {got:e} vs {w:e} ({err:+.3})", r.library);
        }
    }
}

/// The single-flaw specimen: the fine P2 platen force against Griffith's
/// energy estimate for an open slit of the same length (see
/// `problem.rs`): the flaw lowers the force below the uncracked
/// `E' d W t / H` by the factor `1 / (1 + 2 pi a^2 sin^2(beta) / (W H))`
/// (3.4% here). The specimen is finite (a / W = 0.15: the width raises K,
/// by Feddersen's `sec(pi a / W)` in K^2, 12% at the tips) and the slot is
/// 1 mm wide, so the drop is asserted within 35% of the estimate, and
/// every level's P1 force above the fine P2 one (P1 is stiffer), by less
/// than the drop. The slot's closure at its centre is positive (the
/// compression closes it) and far below the aperture.
#[test]
fn single_flaw_platen_force_is_griffiths_estimate() {
    let c = case("single-flaw");
    let Shape::Flaw { width, height, length, angle, aperture, displacement, .. } = c.problem.shape else {
        panic!("single-flaw")
    };
    let m = c.problem.material;
    let ep = m.youngs_modulus / (1.0 - m.poisson_ratio.powi(2));
    let uncracked = -ep * displacement / height * width * m.thickness;
    let a = 0.5 * length;
    // Angle between the flaw and the load axis y.
    let beta = (90.0 - angle).to_radians();
    let drop = 1.0 - 1.0 / (1.0 + 2.0 * std::f64::consts::PI * a * a * beta.sin().powi(2) / (width * height));
    for r in [&c.skfem, &c.dolfinx] {
        let force = r.fine.scalars["platen_force"];
        let got = 1.0 - force / uncracked;
        let closure = r.fine.scalars["closure_centre"];
        println!(
            "{} P2: platen force {force:.5} N, uncracked {uncracked:.5} N: drop {:.3}% (Griffith's estimate {:.3}%); \
             closure at the centre {closure:.3e} m (aperture {aperture} m)",
            r.library,
            100.0 * got,
            100.0 * drop
        );
        assert!(
            (got / drop - 1.0).abs() < 0.35,
            "{}: the flaw lowers the platen force by {got:.4}, not ~{drop:.4}",
            r.library
        );
        assert!(closure > 0.0 && closure < 1e-4 * aperture, "{}: closure {closure:e} m", r.library);
        let mesh = |i| c.mesh(i).unwrap_or_else(|e| panic!("{e}"));
        for (i, lv) in r.levels.iter().enumerate() {
            let p1 = crate::single_flaw::p1_platen_force(&c.problem, &mesh(i), &lv.stress);
            let excess = p1 / force - 1.0;
            println!("  level {i}: P1 platen force {p1:.5} N, {:+.3}% from P2", 100.0 * excess);
            assert!(excess > 0.0 && excess < got, "{} level {i}: P1 force {p1} vs P2 {force}", r.library);
        }
    }
}

/// P1 on the single-flaw specimen converges to the fine P2 solution far
/// more slowly than h^2 on these levels: the slot's four re-entrant
/// corners (270 degrees) make the displacement singular as `r^0.5445`
/// there (so `h^1.09` at best in L2 on uniform meshes), and the mesher
/// puts the slot's 1 mm ends in one segment on every level and grades
/// from there, so the elements next to the slot, where the error lives,
/// shrink much less than h. Measured: 1.725e-2, 1.442e-2, 9.762e-3 at
/// h = 0.04, 0.02, 0.01 (fitted rate 0.41, local 0.26 then 0.56). The test
/// asserts the fitted rate between 0.3 and 2.3 and the local rate rising.
#[test]
fn p1_on_the_single_flaw_specimen_converges() {
    for (rate, local) in p1_rates("single-flaw") {
        assert!(rate > 0.3 && rate < 2.3, "single-flaw: P1 converges at rate {rate}");
        assert!(local.windows(2).all(|w| w[1] > w[0]), "single-flaw: local rates {local:?} do not rise");
    }
}
