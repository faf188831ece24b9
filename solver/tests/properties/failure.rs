//! The failure criterion of the bonded springs: Mohr-Coulomb with a
//! tension cut-off (seed eq. 7, `docs/method.md` section 4), on the kernel
//! [`check`] and through [`add_spring_forces`].
//!
//! The envelope of an end spring, in force units (N, tension positive):
//! it holds while `Fn <= T` and `|Fs| <= C + mu max(-Fn, 0)`; beyond
//! `T` it breaks in tension and carries nothing; beyond the shear limit it
//! breaks in shear and is left with the friction `mu max(-Fn, 0)` of its
//! compressive normal force. Breaking never heals.
//!
//! Points of force space are made in a chosen region of the envelope by
//! construction: a normal force a fraction of the way from the cut-off to a
//! compression span, a shear force a fraction of the shear limit there (or
//! beyond it by a gap).

use fdem::interface::mohr_coulomb::{Envelope, Outcome, check};
use fdem::interface::spring::{Fracture, add_spring_forces};
use fdem::model::{Interfaces, SpringState};
use proptest::prelude::*;

use crate::{EPS, config, log_uniform, rotate};

/// A strength in N: zero (allowed by the scene rules) or 1 mN to 1 MN.
fn strength() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 7 => log_uniform(1e-3, 1e6)]
}

fn envelope() -> impl Strategy<Value = Envelope> {
    (strength(), strength(), prop_oneof![1 => Just(0.0), 7 => 0.0..=1.5f64])
        .prop_map(|(tension, cohesion, friction)| Envelope { tension, cohesion, friction })
}

/// A fraction in [0, 1], the ends included on purpose.
fn unit() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 1 => Just(1.0), 8 => 0.0..=1.0f64]
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Region {
    /// Inside or on the envelope.
    Inside,
    /// Beyond the tension cut-off.
    Tension,
    /// Inside the cut-off, beyond the shear limit.
    Shear,
}

fn region() -> impl Strategy<Value = Region> {
    prop_oneof![Just(Region::Inside), Just(Region::Tension), Just(Region::Shear)]
}

/// The shear strength at normal force `fnor` by the Mohr-Coulomb law.
fn shear_strength(env: &Envelope, fnor: f64) -> f64 {
    env.cohesion + env.friction * (-fnor).max(0.0)
}

/// The compression span of normal forces drawn: ten times the strengths,
/// and at least 1 mN.
fn span(env: &Envelope) -> f64 {
    10.0 * (env.tension + env.cohesion) + 1e-3
}

/// A point `(Fn, Fs)` in `region`, at least `gap` N from the envelope's
/// boundary (inside: as far as the envelope allows; `gap = 0` puts points
/// on it). `r`, `q` in [0, 1] place it; `neg` flips the shear's sign.
fn point(env: &Envelope, region: Region, gap: f64, r: f64, q: f64, neg: bool) -> (f64, f64) {
    let sp = span(env);
    let sign = if neg { -1.0 } else { 1.0 };
    // Normal forces inside the cut-off: from T - gap down to -span.
    let inner = (env.tension - gap) - r * (env.tension - gap + sp);
    match region {
        Region::Inside => (inner, sign * q * (shear_strength(env, inner) - gap).max(0.0)),
        Region::Tension => {
            let fnor = env.tension + gap + r * sp;
            (fnor, sign * (2.0 * q - 1.0) * 10.0 * sp)
        }
        Region::Shear => (inner, sign * (shear_strength(env, inner) + gap + q * sp)),
    }
}

/// The least gap that still puts a point strictly outside: a part in 1e12
/// of the force scale, far above the round-off of a double (1e-16) and far
/// below any force of interest.
fn outside_gap(env: &Envelope) -> f64 {
    1e-12 * (env.tension + env.cohesion + span(env))
}

/// The shear load at which a spring under `fnor` breaks, found with
/// nothing but [`check`]: bisection down to adjacent doubles.
fn breaking_shear(env: &Envelope, fnor: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1e12);
    assert!(matches!(check(env, fnor, hi), Outcome::Breaks { mode: SpringState::Shear, .. }));
    if matches!(check(env, fnor, 0.0), Outcome::Breaks { .. }) {
        return 0.0;
    }
    loop {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            return hi;
        }
        match check(env, fnor, mid) {
            Outcome::Holds => lo = mid,
            Outcome::Breaks { mode, .. } => {
                assert_eq!(mode, SpringState::Shear, "Fn = {fnor} inside the cut-off broke in {mode:?}");
                hi = mid;
            }
        }
    }
}

proptest! {
    #![proptest_config(config(1024))]

    /// Inside the envelope, or on it, a spring holds.
    #[test]
    fn inside_the_envelope_holds(env in envelope(), r in unit(), q in unit(), neg in any::<bool>()) {
        let (fnor, fsh) = point(&env, Region::Inside, 0.0, r, q, neg);
        prop_assert_eq!(check(&env, fnor, fsh), Outcome::Holds, "Fn = {}, Fs = {}", fnor, fsh);
    }

    /// Beyond the tension cut-off it breaks in tension, whatever its shear,
    /// and carries no force.
    #[test]
    fn beyond_the_cut_off_breaks_in_tension_and_carries_nothing(
        env in envelope(), r in unit(), q in unit(), neg in any::<bool>()
    ) {
        let (fnor, fsh) = point(&env, Region::Tension, outside_gap(&env), r, q, neg);
        prop_assert_eq!(
            check(&env, fnor, fsh),
            Outcome::Breaks { mode: SpringState::Tension, normal: 0.0, shear: 0.0 },
            "Fn = {}, Fs = {}", fnor, fsh
        );
    }

    /// Beyond the shear limit, inside the cut-off, it breaks in shear; what
    /// it keeps is a contact's: its normal force if compressive (none if
    /// tensile), and a shear force in the same direction as before, of the
    /// friction `mu |Fn|` of that compression, never more.
    #[test]
    fn beyond_the_shear_limit_breaks_in_shear_to_friction(
        env in envelope(), r in unit(), q in unit(), neg in any::<bool>()
    ) {
        let (fnor, fsh) = point(&env, Region::Shear, outside_gap(&env), r, q, neg);
        let Outcome::Breaks { mode, normal, shear } = check(&env, fnor, fsh) else {
            return Err(TestCaseError::fail(format!("Fn = {fnor}, Fs = {fsh} held")));
        };
        prop_assert_eq!(mode, SpringState::Shear);
        prop_assert_eq!(normal, fnor.min(0.0), "normal force after the break");
        // Friction of the compression kept: mu |Fn| up to its one rounding.
        let friction = env.friction * (-normal);
        prop_assert!(shear.abs() <= friction * (1.0 + 2.0 * EPS), "|Fs| = {} > mu |Fn| = {}", shear.abs(), friction);
        prop_assert!(
            (shear.abs() - friction).abs() <= 2.0 * EPS * friction,
            "residual {} != mu |Fn| = {}", shear, friction
        );
        prop_assert!(shear == 0.0 || shear.signum() == fsh.signum(), "residual {} against the load {}", shear, fsh);
        prop_assert!(shear.abs() < fsh.abs(), "breaking raised the shear force");
    }

    /// The envelope is continuous: the breaking shear load, found with the
    /// criterion alone, is the Mohr-Coulomb strength `C + mu max(-Fn, 0)`,
    /// and between any two normal forces it changes by at most
    /// `mu |dFn|` (Lipschitz, so no jump anywhere, across Fn = 0 neither).
    #[test]
    fn the_envelope_is_continuous(
        env in envelope(),
        r1 in unit(),
        dr in prop_oneof![Just(0.0), -1e-9..1e-9f64, -1.0..1.0f64],
    ) {
        let sp = span(&env);
        let f1 = env.tension - r1 * (env.tension + sp);
        let f2 = (f1 + dr * (env.tension + sp)).min(env.tension);
        let (t1, t2) = (breaking_shear(&env, f1), breaking_shear(&env, f2));
        // Bisection ends on adjacent doubles; the strength is one rounded
        // multiply-add: a few units in the last place.
        for (f, t) in [(f1, t1), (f2, t2)] {
            let expected = shear_strength(&env, f);
            prop_assert!((t - expected).abs() <= 4.0 * EPS * expected + f64::MIN_POSITIVE,
                "at Fn = {}: breaks at {}, Mohr-Coulomb says {}", f, t, expected);
        }
        let bound = env.friction * (f1 - f2).abs() + 4.0 * EPS * (t1 + t2) + f64::MIN_POSITIVE;
        prop_assert!((t1 - t2).abs() <= bound, "strength jumps by {} between Fn = {} and {}", t1 - t2, f1, f2);
    }

    /// Scaling strengths and forces by a power of two (exact in binary)
    /// changes nothing: the same outcome, forces scaled exactly.
    #[test]
    fn scaling_by_a_power_of_two_changes_nothing(
        env in envelope(), reg in region(), r in unit(), q in unit(), neg in any::<bool>(), k in -40i32..=40
    ) {
        let gap = if reg == Region::Inside { 0.0 } else { outside_gap(&env) };
        let (fnor, fsh) = point(&env, reg, gap, r, q, neg);
        let s = 2f64.powi(k);
        let scaled = Envelope { tension: s * env.tension, cohesion: s * env.cohesion, friction: env.friction };
        let expected = match check(&env, fnor, fsh) {
            Outcome::Holds => Outcome::Holds,
            Outcome::Breaks { mode, normal, shear } => Outcome::Breaks { mode, normal: s * normal, shear: s * shear },
        };
        prop_assert_eq!(check(&scaled, s * fnor, s * fsh), expected);
    }

    /// Scaling by any factor changes nothing either, for points a part in
    /// 1e9 of the force scale from the envelope (scaling rounds each value
    /// by half a unit in the last place, 1e-16, so none can cross it): the
    /// same outcome, forces scaled to round-off.
    #[test]
    fn scaling_by_any_factor_changes_nothing(
        env in envelope(), reg in region(), r in unit(), q in unit(), neg in any::<bool>(), s in log_uniform(1e-6, 1e6)
    ) {
        let gap = 1e-9 * (env.tension + env.cohesion + span(&env));
        let (fnor, fsh) = point(&env, reg, gap, r, q, neg);
        let scaled = Envelope { tension: s * env.tension, cohesion: s * env.cohesion, friction: env.friction };
        match (check(&env, fnor, fsh), check(&scaled, s * fnor, s * fsh)) {
            (Outcome::Holds, Outcome::Holds) => {}
            (
                Outcome::Breaks { mode: m1, normal: n1, shear: s1 },
                Outcome::Breaks { mode: m2, normal: n2, shear: s2 },
            ) => {
                prop_assert_eq!(m1, m2);
                prop_assert!((n2 - s * n1).abs() <= 4.0 * EPS * (s * n1).abs(), "normal {} vs {}", n2, s * n1);
                prop_assert!((s2 - s * s1).abs() <= 4.0 * EPS * (s * s1).abs(), "shear {} vs {}", s2, s * s1);
            }
            (a, b) => return Err(TestCaseError::fail(format!("{a:?} became {b:?} when scaled by {s}"))),
        }
    }
}

// ---------------------------------------------------------------------------
// Through the spring kernel: one interface, its two end springs.

/// One interface between node pairs (0, 2) and (1, 3): side a is nodes
/// 0 -> 1, side b nodes 2 -> 3.
fn one_interface(length: f64) -> Interfaces {
    Interfaces {
        a: vec![[0, 1]],
        b: vec![[2, 3]],
        length: vec![length],
        state: vec![[SpringState::Intact; 2]],
        flaw: vec![u32::MAX],
        normal: vec![[0.0; 2]],
        shear: vec![[0.0; 2]],
        softening: Vec::new(),
        soft: Vec::new(),
        unbreakable: Vec::new(),
    }
}

/// A strength set in Pa and the spring constants and geometry of an
/// interface, with the displacement at the tensile strength a ratio
/// `d_ratio` of the edge length (so the springs are stiff, but their
/// stretch is not lost in the round-off of the coordinates).
#[derive(Debug, Clone, Copy)]
struct SpringCase {
    fracture: Fracture,
    length: f64,
    kn: f64,
    ks: f64,
    /// Tangent angle of the interface, and an offset of its middle, m.
    theta: f64,
    offset: [f64; 2],
}

impl SpringCase {
    fn area(&self) -> f64 {
        0.5 * self.fracture.thickness * self.length
    }

    fn envelope(&self) -> Envelope {
        let (a, f) = (self.area(), self.fracture);
        Envelope { tension: f.tensile_strength * a, cohesion: f.cohesion * a, friction: f.friction }
    }

    /// Positions of the four nodes when end k's springs carry `forces[k]`
    /// = (Fn, Fs): the pair at reference point c_k split as `c_k -+ d_k/2`
    /// with `d_k = (Fn/kn) n + (Fs/ks) tau`, so the summed edge directions,
    /// and with them the interface frame, are exactly those of the
    /// reference.
    fn positions(&self, forces: [(f64, f64); 2]) -> Vec<[f64; 2]> {
        let sc = self.theta.sin_cos();
        let tau = rotate([1.0, 0.0], sc);
        let n = [tau[1], -tau[0]];
        let mut pos = vec![[0.0; 2]; 4];
        for (k, (fnor, fsh)) in forces.into_iter().enumerate() {
            let along = (k as f64 - 0.5) * self.length;
            let c = [self.offset[0] + along * tau[0], self.offset[1] + along * tau[1]];
            let (dn, ds) = (fnor / self.kn, fsh / self.ks);
            let d = [dn * n[0] + ds * tau[0], dn * n[1] + ds * tau[1]];
            pos[k] = [c[0] - 0.5 * d[0], c[1] - 0.5 * d[1]];
            pos[k + 2] = [c[0] + 0.5 * d[0], c[1] + 0.5 * d[1]];
        }
        pos
    }

    /// The frame (tau, n) of the interface.
    fn frame(&self) -> ([f64; 2], [f64; 2]) {
        let tau = rotate([1.0, 0.0], self.theta.sin_cos());
        (tau, [tau[1], -tau[0]])
    }

    /// The round-off of a spring force computed from positions made for
    /// forces up to `fmax`: the relative displacement of two nodes a
    /// distance X from the origin is known to a few units of `eps X`, so
    /// the force to `k eps X` times a small factor (64 covers the
    /// subtraction, the frame's normalisation and the projections with room
    /// to spare). X is bounded by the offset, the edge and the largest
    /// displacement `fmax / min(kn, ks)`.
    fn force_roundoff(&self, fmax: f64) -> f64 {
        let x = self.offset[0].hypot(self.offset[1]) + self.length + fmax / self.kn.min(self.ks);
        64.0 * EPS * self.kn.max(self.ks) * x
    }
}

fn spring_case() -> impl Strategy<Value = SpringCase> {
    (
        log_uniform(1e3, 1e7),   // tensile strength, Pa
        log_uniform(0.1, 100.0), // cohesion / tensile strength
        0.0..=1.5f64,            // friction
        log_uniform(1e-3, 1.0),  // thickness, m
        log_uniform(1e-3, 1.0),  // edge length, m
        log_uniform(1e-9, 1e-3), // displacement at the tensile strength / length
        log_uniform(0.1, 10.0),  // ks / kn
        -std::f64::consts::PI..std::f64::consts::PI,
        (-1.0..=1.0f64, -1.0..=1.0f64),
    )
        .prop_map(|(t, c_ratio, mu, thickness, length, d_ratio, ks_ratio, theta, (ox, oy))| {
            // T t L / 2 = kn d  with  d = d_ratio L.
            let kn = t * thickness / (2.0 * d_ratio);
            SpringCase {
                fracture: Fracture {
                    tensile_strength: t,
                    cohesion: c_ratio * t,
                    friction: mu,
                    thickness,
                    softening: None,
                },
                length,
                kn,
                ks: ks_ratio * kn,
                theta,
                offset: [ox * length, oy * length],
            }
        })
}

/// What one end spring does to its two nodes: `+(Fn n + Fs tau)` on the
/// side-a node (a spring in tension pulls it towards its partner), the
/// opposite on the side-b node.
fn end_forces(force: &[[f64; 2]], k: usize) -> ([f64; 2], [f64; 2]) {
    (force[k], force[k + 2])
}

proptest! {
    #![proptest_config(config(1024))]

    /// A spring state made from a strength set and a relative displacement:
    /// each end, displaced so that its springs would carry a force in a
    /// chosen region of its envelope (by more than the force round-off),
    /// ends in that region's state and applies what the criterion says:
    /// its spring force while it holds, nothing after a tension break, the
    /// compressive normal force and its friction after a shear break.
    #[test]
    fn a_displaced_spring_ends_in_its_envelope_region(
        case in spring_case(),
        ends in [(region(), unit(), unit(), any::<bool>()), (region(), unit(), unit(), any::<bool>())],
    ) {
        let env = case.envelope();
        // Every point drawn has |Fn|, |Fs| below 11 spans.
        let m = case.force_roundoff(11.0 * span(&env));
        let targets = ends.map(|(reg, r, q, neg)| point(&env, reg, 2.0 * m, r, q, neg));
        let pos = case.positions(targets);
        let mut ifs = one_interface(case.length);
        let mut force = vec![[0.0; 2]; 4];
        let mut breaks = Vec::new();
        add_spring_forces(&mut ifs, &pos, case.kn, case.ks, Some(&case.fracture), &mut force, &mut breaks);
        let (tau, n) = case.frame();
        for k in 0..2 {
            let (reg, ..) = ends[k];
            let (fnor, fsh) = targets[k];
            let (on_a, on_b) = end_forces(&force, k);
            // Equal and opposite, whatever the state.
            prop_assert!(on_a[0] + on_b[0] == 0.0 && on_a[1] + on_b[1] == 0.0, "end {}: {:?} vs {:?}", k, on_a, on_b);
            let (state, en, es) = match reg {
                Region::Inside => (SpringState::Intact, fnor, fsh),
                Region::Tension => (SpringState::Tension, 0.0, 0.0),
                Region::Shear => {
                    let kept = fnor.min(0.0);
                    (SpringState::Shear, kept, (env.friction * -kept).copysign(fsh))
                }
            };
            prop_assert_eq!(ifs.state[0][k], state, "end {} with Fn = {}, Fs = {}", k, fnor, fsh);
            let expected = [en * n[0] + es * tau[0], en * n[1] + es * tau[1]];
            // The forces are known to the round-off m of the spring forces
            // (times 1 + mu for the friction that follows the normal force).
            let tol = (2.0 + env.friction) * m;
            prop_assert!(
                (on_a[0] - expected[0]).abs() <= tol && (on_a[1] - expected[1]).abs() <= tol,
                "end {} ({:?}): force {:?}, expected {:?} (tolerance {:e})", k, reg, on_a, expected, tol
            );
            prop_assert!((ifs.normal[0][k] - en).abs() <= tol && (ifs.shear[0][k] - es).abs() <= tol,
                "end {}: stored ({}, {}), expected ({}, {})", k, ifs.normal[0][k], ifs.shear[0][k], en, es);
            let recorded: Vec<_> = breaks.iter().filter(|b| b.end as usize == k).collect();
            match reg {
                Region::Inside => prop_assert!(recorded.is_empty()),
                _ => {
                    prop_assert_eq!(recorded.len(), 1);
                    prop_assert_eq!(recorded[0].mode, state);
                    prop_assert_eq!(recorded[0].interface, 0);
                }
            }
        }
    }

    /// A broken spring never heals, whatever comes after: through a
    /// sequence of loads of up to four times its strength either way, an
    /// end that broke keeps its state, is reported once, and from the next
    /// step on applies no spring force (contact takes over).
    #[test]
    fn a_broken_spring_never_heals(
        case in spring_case(),
        loads in prop::collection::vec([(-4.0..=4.0f64, -4.0..=4.0f64), (-4.0..=4.0f64, -4.0..=4.0f64)], 1..16),
    ) {
        let env = case.envelope();
        let scale = env.tension.max(env.cohesion);
        let mut ifs = one_interface(case.length);
        let mut breaks = Vec::new();
        let mut broken: [Option<(SpringState, usize)>; 2] = [None; 2];
        for (step, load) in loads.iter().enumerate() {
            let pos = case.positions(load.map(|(u, v)| (u * scale, v * scale)));
            let mut force = vec![[0.0; 2]; 4];
            let before = breaks.len();
            add_spring_forces(&mut ifs, &pos, case.kn, case.ks, Some(&case.fracture), &mut force, &mut breaks);
            for k in 0..2 {
                let state = ifs.state[0][k];
                match broken[k] {
                    Some((mode, at)) => {
                        prop_assert_eq!(
                            state, mode, "end {} broke in {:?} at step {}, is {:?} at {}", k, mode, at, state, step
                        );
                        prop_assert!(breaks[before..].iter().all(|b| b.end as usize != k), "end {} broke again", k);
                        let (on_a, on_b) = end_forces(&force, k);
                        prop_assert!(on_a == [0.0; 2] && on_b == [0.0; 2], "broken end {} applies {:?}", k, on_a);
                        prop_assert!(ifs.normal[0][k] == 0.0 && ifs.shear[0][k] == 0.0);
                    }
                    None if state != SpringState::Intact => {
                        prop_assert!(matches!(state, SpringState::Tension | SpringState::Shear));
                        broken[k] = Some((state, step));
                    }
                    None => {}
                }
            }
        }
        let reported: Vec<_> = breaks.iter().map(|b| (b.end as usize, b.mode)).collect();
        let expected: Vec<_> = {
            let mut v: Vec<_> = (0..2).filter_map(|k| broken[k].map(|(m, at)| (at, k, m))).collect();
            v.sort_by_key(|&(at, k, _)| (at, k));
            v.into_iter().map(|(_, k, m)| (k, m)).collect()
        };
        prop_assert_eq!(reported, expected);
    }
}

/// The load sequences of [`a_broken_spring_never_heals`] do break
/// springs, in both modes, and leave some intact.
#[test]
fn load_sequences_break_springs_in_both_modes() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let (mut tension, mut shear, mut intact, n) = (0, 0, 0, 1000);
    for _ in 0..n {
        let case = spring_case().new_tree(&mut runner).unwrap().current();
        let env = case.envelope();
        let scale = env.tension.max(env.cohesion);
        let loads = prop::collection::vec([(-4.0..=4.0f64, -4.0..=4.0f64), (-4.0..=4.0f64, -4.0..=4.0f64)], 1..16)
            .new_tree(&mut runner)
            .unwrap()
            .current();
        let mut ifs = one_interface(case.length);
        let (mut breaks, mut force) = (Vec::new(), vec![[0.0; 2]; 4]);
        for load in loads {
            let pos = case.positions(load.map(|(u, v)| (u * scale, v * scale)));
            add_spring_forces(&mut ifs, &pos, case.kn, case.ks, Some(&case.fracture), &mut force, &mut breaks);
        }
        for s in ifs.state[0] {
            match s {
                SpringState::Tension => tension += 1,
                SpringState::Shear => shear += 1,
                _ => intact += 1,
            }
        }
    }
    println!("end springs after the sequences: {tension} broken in tension, {shear} in shear, {intact} intact");
    assert!(tension > n / 10 && shear > n / 10 && intact > n / 20, "{tension} tension, {shear} shear, {intact} intact");
}
