//! The paper's single-flaw specimen under its platens, before any spring
//! breaks and before the flaw faces touch (the last reference problem): the
//! embedded scene's 0.1 m x 0.2 m specimen, E = 20 GPa, nu = 0.25, plane
//! strain, 0.1 m thick, with its 3 cm flaw at 45 degrees cut as an open
//! slot 1 mm wide (lab flaws are cut about that wide), the bottom held in
//! y, the top held in y at `-d`, x free on both but at the corner (0, 0).
//! `d = 3e-8` m gives the uncracked mean stress `E' d / H = 3.2` kPa,
//! a third of the ~10 kPa at which the scene's wings start.
//!
//! What is checked:
//!
//! * the problem is the scene's (geometry, material, strengths);
//! * below breaking: every interface of every level, by the traction of
//!   the P1 element stresses on it (`sigma n` of each of its two elements,
//!   against the scene's Mohr-Coulomb envelope per unit area) and, for the
//!   FDEM runs, every intact end spring by the solver's own criterion
//!   ([`fdem::interface::mohr_coulomb::check`]) applied to its force, with
//!   the area `t L / 2` the solver gives it. The spring forces hardly
//!   depend on the stiffness (they carry the traction whatever beta is),
//!   so the check at beta = 1e3 stands for the scene's beta = 50;
//! * no contact: the slot's largest closure (the relative displacement of
//!   its two long faces along its normal) is far below the aperture;
//! * FDEM against P1 on the same triangles: the relative L2 displacement
//!   difference below 1e-3 at beta = 1e3 (the spring compliance `C / beta`,
//!   C about 0.8 on the other problems' meshes, plus what the relaxation
//!   leaves), and the platen force within 2e-3 of P1's;
//! * FDEM against the fine P2 solution on all three levels: its error
//!   within 5% of P1's on each, and the fitted rates within 0.3 of each
//!   other.
//!
//! Relaxed at a thousand times the platen displacement
//! (`fdem_run::FLAW_LOAD_SCALE` says why; the field and forces are scaled
//! back), with nodal masses and kinetic damping, the corner pin released
//! for a first stage (`fdem_run::solve_nodal`), to the other problems'
//! tolerance 1e-5. Until nodal masses it was
//! relaxed with local damping at half the stable step (`fdem_run::FLAW_STEP`),
//! the corner pin released first, which the table below measured. Until 2026-12-17 it was relaxed at its own load and the full step
//! to 2e-4 only, and level 2 did not relax at all (its ratio stayed at 5e-4
//! to 2e-3 for millions of steps, the field 5e-3 to 4e-2 from P1), so
//! FDEM's rate rested on two levels.
//!
//! Measured (beta = 1e3, relaxed to [`FLAW_TOL`]; 2026-12-17, a 2 vCPU AMD
//! EPYC VM (Zen 3, AVX2), shared host):
//!
//! | level | h (m) | elements | FDEM steps, s | FDEM vs P1 | platen FDEM / P1 - 1 | springs | closure max |
//! | --- | --- | --- | --- | --- | --- | --- | --- |
//! | 0 | 0.04 | 230 | 48,300, 2.0 s | 2.1e-4 | -9.4e-4 | 0.185 | 3.9e-9 m |
//! | 1 | 0.02 | 349 | 49,850, 2.3 s | 1.3e-4 | -9.5e-4 | 0.183 | 4.1e-9 m |
//! | 2 | 0.01 | 856 | 68,700, 5.7 s | 1.3e-4 | -1.0e-3 | 0.196 | 4.3e-9 m |
//!
//! (springs: the largest utilisation of the envelope by an intact end
//! spring; closure against the 1e-3 m aperture). FDEM against the fine P2
//! solution 1.733e-2, 1.442e-2, 9.772e-3 (rate 0.413), P1 1.725e-2,
//! 1.442e-2, 9.762e-3 (rate 0.411: the slot's corners are singular). P1's
//! own figures on the three levels: interface utilisation by the element
//! tractions 0.173, 0.182, 0.190 (it grows with refinement); platen force
//! -30.98, -30.96, -30.91 N against the fine P2 solution's -30.70 N and
//! the uncracked -32.00 N.

use fdem::interface::mohr_coulomb::{Envelope, Outcome, check};
use fdem::mesh::ConformingMesh;
use fdem::scene::{MeshSource, builtin};
use fdem_verification::reference::data::{displacement_error, fitted_slope, per_vertex, stress_error};
use fdem_verification::reference::fdem_run::{FdemField, solve_nodal_keeping};
use fdem_verification::reference::problem::{Problem, Shape};

use crate::common::{Row, case, record};

/// Spring stiffness factor of the comparisons.
const BETA: f64 = 1e3;
/// Relaxation tolerance (unbalanced-force ratio) of this problem: the
/// other problems' 1e-5. Relaxed at its own 3.2 kPa it had a floor of 5e-5
/// to 3.5e-4 (the round-off of positions near 0.2 m in springs of 2e12
/// N/m) and needed 2e-4; it is now relaxed at a thousand times the load
/// (`fdem_run::FLAW_LOAD_SCALE`).
pub const FLAW_TOL: f64 = fdem_verification::reference::fdem_run::TOL;
/// Steps allowed per relaxation.
const MAX_STEPS: u64 = 1_000_000;

/// The scene's strengths: tensile strength T, cohesion C (Pa), friction.
fn strengths() -> (f64, f64, f64) {
    let s = builtin::load("single-flaw").unwrap_or_else(|e| panic!("{e}"));
    (s.springs.tensile_strength, s.springs.cohesion, s.springs.friction)
}

fn flaw_of(p: &Problem) -> (f64, f64, [f64; 2], f64, f64) {
    let Shape::Flaw { height, length, center, angle, aperture, .. } = p.shape else { panic!("{}: not a flaw", p.name) };
    (height, 0.5 * length, center, angle.to_radians(), aperture)
}

/// The platen force of a conforming P1 field: `t / H` times the integral
/// of `sigma_yy` (the virtual work on `w = (0, y / H)`, which sums the top
/// nodes' reactions exactly), N; compression negative.
pub fn p1_platen_force(p: &Problem, mesh: &ConformingMesh, stress: &[[f64; 3]]) -> f64 {
    let (height, ..) = flaw_of(p);
    let t = p.material.thickness;
    (0..mesh.triangles.len()).map(|e| mesh.area(e) * stress[e][1]).sum::<f64>() * t / height
}

/// The slot's closure along its long faces, from a per-vertex field
/// (`3 e + k`): `u_n(lower) - u_n(upper)` (positive closing), n the
/// flaw's direction turned counter-clockwise, at each node of the upper
/// face against the lower face interpolated there. Returns the largest
/// magnitude and the value at the centre (both faces interpolated), m.
pub fn closure(p: &Problem, mesh: &ConformingMesh, u: &[[f64; 2]]) -> (f64, f64) {
    let (_, a, c, ang, w) = flaw_of(p);
    let (t, n) = ([ang.cos(), ang.sin()], [-ang.sin(), ang.cos()]);
    let face = mesh.group("flaw0").expect("the slot's faces");
    let on: std::collections::BTreeSet<u32> = face.edges.iter().flatten().copied().collect();
    let mut sum = std::collections::BTreeMap::<u32, ([f64; 2], f64)>::new();
    for (e, tri) in mesh.triangles.iter().enumerate() {
        for (k, v) in tri.iter().enumerate() {
            if on.contains(v) {
                let s = sum.entry(*v).or_insert(([0.0; 2], 0.0));
                s.0[0] += u[3 * e + k][0];
                s.0[1] += u[3 * e + k][1];
                s.1 += 1.0;
            }
        }
    }
    let (mut upper, mut lower) = (Vec::new(), Vec::new());
    for (v, (s, k)) in sum {
        let x = mesh.points[v as usize];
        let d = [x[0] - c[0], x[1] - c[1]];
        let (along, across) = (d[0] * t[0] + d[1] * t[1], d[0] * n[0] + d[1] * n[1]);
        let un = (s[0] * n[0] + s[1] * n[1]) / k;
        if (across.abs() - 0.5 * w).abs() < 1e-6 * w {
            if across > 0.0 { upper.push((along, un)) } else { lower.push((along, un)) }
        }
    }
    upper.sort_by(|x, y| x.0.total_cmp(&y.0));
    lower.sort_by(|x, y| x.0.total_cmp(&y.0));
    let at = |f: &[(f64, f64)], s: f64| {
        let j = f.partition_point(|q| q.0 < s).clamp(1, f.len() - 1);
        let (q0, q1) = (f[j - 1], f[j]);
        q0.1 + (s - q0.0) / (q1.0 - q0.0) * (q1.1 - q0.1)
    };
    let worst = upper.iter().filter(|q| q.0.abs() <= a).fold(0.0f64, |m, q| m.max((at(&lower, q.0) - q.1).abs()));
    (worst, at(&lower, 0.0) - at(&upper, 0.0))
}

/// The largest utilisation of the envelope over the interior edges of
/// `mesh` by the traction `sigma n` of each of the edge's two elements:
/// `max(sigma_n / T, |tau| / (C + max(-sigma_n, 0) mu))`.
pub fn traction_utilisation(mesh: &ConformingMesh, stress: &[[f64; 3]]) -> f64 {
    let (ts, coh, mu) = strengths();
    let mut worst = 0.0f64;
    for (key, ends) in mesh.edge_map() {
        if ends.len() != 2 {
            continue;
        }
        let (a, b) = (mesh.points[key[0] as usize], mesh.points[key[1] as usize]);
        let l = (b[0] - a[0]).hypot(b[1] - a[1]);
        let (t, n) = ([(b[0] - a[0]) / l, (b[1] - a[1]) / l], [(b[1] - a[1]) / l, -(b[0] - a[0]) / l]);
        for (e, _) in ends {
            let s = stress[e as usize];
            let tr = [s[0] * n[0] + s[2] * n[1], s[2] * n[0] + s[1] * n[1]];
            let (sn, tau) = (tr[0] * n[0] + tr[1] * n[1], tr[0] * t[0] + tr[1] * t[1]);
            worst = worst.max(sn / ts).max(tau.abs() / (coh + (-sn).max(0.0) * mu));
        }
    }
    worst
}

/// What one FDEM relaxation gave, beside its field.
struct Run {
    field: FdemField,
    platen: f64,
    /// Largest utilisation of an intact end spring, and whether every one
    /// holds by the solver's criterion.
    utilisation: f64,
    all_hold: bool,
}

fn run(p: &Problem, mesh: &ConformingMesh) -> Run {
    let (field, sim) = solve_nodal_keeping(p, mesh, BETA, FLAW_TOL, MAX_STEPS).unwrap_or_else(|e| panic!("{e}"));
    let top = sim.model.groups.iter().position(|g| g.name == "top").expect("group top");
    // The simulation's forces are at the relaxation's load scale.
    let s = field.load_scale;
    let platen = sim.group_load(top).0[1] / s;
    let (ts, coh, mu) = strengths();
    let ifs = &sim.model.interfaces;
    let (mut utilisation, mut all_hold) = (0.0f64, true);
    for i in 0..ifs.len() {
        let env = Envelope::new(ts, coh, mu, 0.5 * p.material.thickness * ifs.length[i]);
        for k in 0..2 {
            if !ifs.state[i][k].is_intact() {
                continue;
            }
            let (fnor, fsh) = (ifs.normal[i][k] / s, ifs.shear[i][k] / s);
            all_hold &= check(&env, fnor, fsh) == Outcome::Holds;
            utilisation = utilisation.max(fnor / env.tension).max(fsh.abs() / env.shear_limit(fnor));
        }
    }
    Run { field, platen, utilisation, all_hold }
}

/// problems.json states the embedded scene's specimen.
#[test]
fn single_flaw_problem_is_the_embedded_scene() {
    let c = case("single-flaw");
    let p = &c.problem;
    let s = builtin::load("single-flaw").unwrap_or_else(|e| panic!("{e}"));
    let MeshSource::Generated(spec) = &s.mesh else { panic!("the scene is meshed from its geometry") };
    let Shape::Flaw { width, height, center, length, angle, aperture, displacement } = p.shape else { panic!("flaw") };
    assert_eq!((width, height), (spec.width, spec.height));
    assert_eq!(spec.flaws.len(), 1);
    let f = &spec.flaws[0];
    assert_eq!((center, length), (f.center, f.length));
    assert!((angle.to_radians() - f.angle).abs() < 1e-12, "angle {angle} vs {}", f.angle.to_degrees());
    let (m, sm) = (p.material.material(), s.material);
    assert_eq!(
        (m.youngs_modulus, m.poisson_ratio, m.density, m.thickness, m.plane),
        (sm.youngs_modulus, sm.poisson_ratio, sm.density, sm.thickness, sm.plane)
    );
    assert!(aperture > 0.0 && aperture < 0.1 * length, "aperture {aperture}");
    let ep = m.youngs_modulus / (1.0 - m.poisson_ratio.powi(2));
    let mean = ep * displacement / height;
    println!("single-flaw: d = {displacement:e} m, uncracked mean stress {mean:.1} Pa");
    assert!(mean > 1e3 && mean < 5e3, "mean stress {mean} Pa is not a few kPa");
    for level in 0..p.levels.len() {
        let (mesh, _) = c.meshes(level).unwrap_or_else(|e| panic!("{e}"));
        assert!(mesh.flaw_edges.is_empty() && mesh.group("flaw0").is_some(), "level {level}: the slot's faces");
    }
}

/// P1 (both libraries) on every level: below breaking by the traction on
/// every interior edge, far from contact, and the platen force.
#[test]
fn single_flaw_p1_is_below_breaking_and_the_slot_stays_open() {
    let c = case("single-flaw");
    let p = &c.problem;
    let (_, _, _, _, aperture) = flaw_of(p);
    for level in 0..p.levels.len() {
        let m = c.mesh(level).unwrap_or_else(|e| panic!("{e}"));
        for r in [&c.skfem, &c.dolfinx] {
            let lv = &r.levels[level];
            let util = traction_utilisation(&m, &lv.stress);
            let (worst, centre) = closure(p, &m, &per_vertex(&m, &lv.u));
            let force = p1_platen_force(p, &m, &lv.stress);
            println!(
                "single-flaw level {level} ({} el) {}: utilisation {util:.3}, closure max {worst:.3e} m, centre \
                 {centre:.3e} m (aperture {aperture}), platen force {force:.4} N",
                m.triangles.len(),
                r.library
            );
            assert!(util < 0.5, "level {level}: an interface is at {util:.2} of its strength");
            assert!(worst < 1e-4 * aperture, "level {level}: the slot closes by {worst:e} m");
        }
    }
}

/// FDEM against P1 on every level, and against the fine P2 solution:
/// FDEM's error tracks P1's on each level (within 5%: measured 0.5%, 0.0%
/// and 0.1%), and the fitted rates agree within 0.3 (P1's is low, 0.41:
/// the slot's corners are singular).
#[test]
fn single_flaw_fdem_tracks_p1_against_p2() {
    let (hs, fdem, p1) = compare_levels(&[0, 1, 2], "fdem-p2-single-flaw");
    for (k, (f, q)) in fdem.iter().zip(&p1).enumerate() {
        assert!((f / q - 1.0).abs() < 0.05, "level {k}: FDEM {f:.3e} from P2, P1 {q:.3e}");
    }
    let rf = fitted_slope(&hs, &fdem);
    let rp = fitted_slope(&hs, &p1);
    println!("single-flaw: rates in h over levels 0-2: FDEM {rf:.3}, P1 {rp:.3}");
    assert!((rf - rp).abs() < 0.3, "FDEM converges at rate {rf}, P1 at {rp}");
}

/// FDEM on the listed levels against P1 on the same triangles (field,
/// platen force, springs, closure); returns h and the FDEM and P1
/// displacement errors against the fine P2 solution.
fn compare_levels(levels: &[usize], name: &str) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let c = case("single-flaw");
    let p = &c.problem;
    let (_, _, _, _, aperture) = flaw_of(p);
    let (mut hs, mut fdem, mut p1) = (Vec::new(), Vec::new(), Vec::new());
    let mut rows = Vec::new();
    for &level in levels {
        let m = c.mesh(level).unwrap_or_else(|e| panic!("{e}"));
        let lv = &c.skfem.levels[level];
        let r = run(p, &m);
        let f = &r.field;
        let same = displacement_error(&m, &f.u, &per_vertex(&m, &lv.u));
        let same_s = stress_error(&m, &f.stress, &lv.stress);
        let fine = per_vertex(&m, &lv.fine_u);
        let ef = displacement_error(&m, &f.u, &fine);
        let sf = stress_error(&m, &f.stress, &lv.fine_stress);
        let ep = displacement_error(&m, &per_vertex(&m, &lv.u), &fine);
        let sp = stress_error(&m, &lv.stress, &lv.fine_stress);
        let force = p1_platen_force(p, &m, &lv.stress);
        let (worst, centre) = closure(p, &m, &f.u);
        println!(
            "single-flaw level {level} (h {}, {} el): FDEM {} steps {:.1} s; vs P1 u {:.3e} stress {:.3e}; vs P2 u \
             {:.3e} stress {:.3e}; P1 vs P2 u {:.3e} stress {:.3e}; platen {:.5} N vs P1 {:.5} N; spring \
             utilisation {:.3}; closure max {worst:.3e} m, centre {centre:.3e} m",
            lv.h,
            m.triangles.len(),
            f.steps,
            f.seconds,
            same.0,
            same_s.0,
            ef.0,
            sf.0,
            ep.0,
            sp.0,
            r.platen,
            force,
            r.utilisation
        );
        for (against, u, s) in [("P1 same mesh", same.0, same_s.0), ("fine P2", ef.0, sf.0)] {
            rows.push(Row {
                problem: p.name.clone(),
                code: "fdem".into(),
                level,
                h: lv.h,
                elements: m.triangles.len(),
                beta: Some(BETA),
                tol: Some(FLAW_TOL),
                steps: Some(f.steps),
                against: against.into(),
                displacement_l2: u,
                stress_l2: s,
                seconds: f.seconds,
            });
        }
        for lib in [&c.skfem, &c.dolfinx] {
            let l = &lib.levels[level];
            rows.push(Row {
                problem: p.name.clone(),
                code: format!("{} {} P1", lib.library, lib.version),
                level,
                h: l.h,
                elements: m.triangles.len(),
                beta: None,
                tol: None,
                steps: None,
                against: "fine P2".into(),
                displacement_l2: displacement_error(&m, &per_vertex(&m, &l.u), &fine).0,
                stress_l2: stress_error(&m, &l.stress, &l.fine_stress).0,
                seconds: l.seconds,
            });
        }
        hs.push(lv.h);
        fdem.push(ef.0);
        p1.push(ep.0);
        assert!(same.0 < 1e-3, "level {level}: FDEM differs from P1 on the same mesh by {:.3e}", same.0);
        let df = (r.platen / force - 1.0).abs();
        assert!(df < 2e-3, "level {level}: platen force {} N vs P1's {force} N ({df:.2e})", r.platen);
        assert!(
            r.all_hold && r.utilisation < 0.5,
            "level {level}: a spring is at {:.2} of its strength",
            r.utilisation
        );
        assert!(worst < 1e-4 * aperture, "level {level}: the slot closes by {worst:e} m");
    }
    record(name, &rows);
    (hs, fdem, p1)
}
