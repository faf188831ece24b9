//! The softening interface law ([`fdem::interface::softening`]) on one end
//! spring driven through separations.
//!
//! The expected values come from the law's definition, not from the code:
//! in a pure mode the force-separation curve is a triangle (rising with the
//! stiffness to the strength, falling linearly to zero at `2 G / strength`),
//! so the work done on the spring up to any separation is the triangle's
//! area up to there, and the whole triangle is `G A_s`. The law's own
//! account (stored plus dissipated energy) must equal that area at every
//! step, whatever the steps; the envelope is that of the brittle law.

use proptest::prelude::*;

use fdem::interface::mohr_coulomb::Envelope;
use fdem::interface::softening::{EndLaw, Event, History, Softening, step, stored};
use fdem::model::SpringState;

use super::{config, log_uniform};

/// A spring: strengths T, C (Pa), friction, stiffnesses (N/m), area (m^2),
/// and fracture energies as multiples (> 1) of the smallest the law takes.
#[derive(Debug, Clone, Copy)]
struct Spring {
    t: f64,
    c: f64,
    mu: f64,
    kn: f64,
    ks: f64,
    area: f64,
    g: [f64; 2],
}

impl Spring {
    fn law(&self) -> EndLaw {
        let soft = Softening { fracture_energy: self.g[0], fracture_energy_shear: self.g[1] };
        EndLaw::new(&soft, self.t, self.c, self.mu, self.kn, self.ks, self.area)
    }
}

fn spring() -> impl Strategy<Value = Spring> {
    (
        log_uniform(1e3, 1e7),
        log_uniform(1e3, 1e7),
        0.0..1.0f64,
        log_uniform(1e6, 1e12),
        log_uniform(1e6, 1e12),
        log_uniform(1e-6, 1e-1),
        log_uniform(1.01, 100.0),
        log_uniform(1.01, 100.0),
    )
        .prop_map(|(t, c, mu, kn, ks, area, m1, m2)| {
            let (g1, g2) = Softening::smallest(t, c, kn, ks, area);
            Spring { t, c, mu, kn, ks, area, g: [m1 * g1, m2 * g2] }
        })
}

/// Increasing fractions of 1 (sorted, distinct, ending past 1): the
/// separations of a monotone path as fractions of its final separation.
fn monotone_steps() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(0.0..1.0f64, 1..60).prop_map(|mut v| {
        v.sort_by(f64::total_cmp);
        v.dedup();
        v.retain(|&x| x > 0.0);
        v.push(1.0 + 1e-9);
        v
    })
}

/// The area under a triangle law (rising with `k` to `strength`, falling to
/// zero at `final_sep`) from zero separation to `d`, J.
fn triangle_work(k: f64, strength: f64, final_sep: f64, d: f64) -> f64 {
    let d0 = strength / k;
    if d <= d0 {
        0.5 * k * d * d
    } else if d < final_sep {
        let f = strength * (final_sep - d) / (final_sep - d0);
        0.5 * strength * d0 + 0.5 * (strength + f) * (d - d0)
    } else {
        0.5 * strength * final_sep
    }
}

/// Drive one pure mode (`shear`: slip without normal force; else opening)
/// through `steps` (fractions of the final separation) and check the
/// law's energy against the triangle at every step and at the break.
fn pure_mode(s: &Spring, steps: &[f64], shear: bool) -> Result<(), TestCaseError> {
    let law = s.law();
    let (k, strength, g) = if shear { (s.ks, s.c * s.area, s.g[1]) } else { (s.kn, s.t * s.area, s.g[0]) };
    let final_sep = 2.0 * g * s.area / strength;
    let mut h = History::default();
    let mut broke = false;
    for &x in steps {
        let d = x * final_sep;
        let trial = if shear { [0.0, k * d] } else { [k * d, 0.0] };
        let (f, event) = step(&law, trial, &mut h);
        let want = triangle_work(k, strength, final_sep, d);
        if let Event::Broke(mode) = event {
            prop_assert_eq!(mode, if shear { SpringState::Shear } else { SpringState::Tension });
            prop_assert!(x >= 1.0 - 1e-9, "broke at {x} of the final separation");
            broke = true;
        }
        let here = if broke || h.damage() >= 1.0 {
            h.dissipated
        } else {
            h.dissipated + stored(f[0], f[1], h.damage(), s.kn, s.ks)
        };
        let scale = g * s.area;
        prop_assert!(
            (here - want).abs() <= 1e-9 * scale,
            "at {x} of the final separation: stored + dissipated {here:e} J, the triangle's area {want:e} J (G A_s {scale:e})"
        );
        if broke {
            break;
        }
    }
    prop_assert!(broke, "never broke");
    let total = if shear { s.g[1] } else { s.g[0] } * s.area;
    prop_assert!((h.dissipated / total - 1.0).abs() <= 1e-9, "dissipated {:e} J, G A_s = {total:e} J", h.dissipated);
    Ok(())
}

/// A random path in separation space (opening and slip in units of their
/// final separations, with compression), as trial forces.
fn path() -> impl Strategy<Value = Vec<(f64, f64)>> {
    prop::collection::vec((-1.5..1.5f64, -1.5..1.5f64), 1..80)
}

proptest! {
    #![proptest_config(config(512))]

    /// Pure opening: stored + dissipated energy equals the work of the
    /// triangle law at every step to 1e-9 of `G_I A_s`, and the spring has
    /// absorbed `G_I A_s` when it breaks, whatever the monotone steps.
    #[test]
    fn pure_opening_absorbs_g_i(s in spring(), steps in monotone_steps()) {
        pure_mode(&s, &steps, false)?;
    }

    /// Pure slip without normal force: the same with `G_II`.
    #[test]
    fn pure_slip_absorbs_g_ii(s in spring(), steps in monotone_steps()) {
        pure_mode(&s, &steps, true)?;
    }

    /// On any path, damage and dissipated energy never decrease, and the
    /// forces never leave the brittle law's envelope; compression is never
    /// softened.
    #[test]
    fn damage_grows_and_forces_stay_in_the_envelope(s in spring(), walk in path()) {
        let law = s.law();
        let env = Envelope::new(s.t, s.c, s.mu, s.area);
        let [nf, sf] = law.final_separation();
        let mut h = History::default();
        let (mut d_before, mut w_before) = (0.0, 0.0);
        for (a, b) in walk {
            let trial = [s.kn * a * nf, s.ks * b * sf];
            let (f, event) = step(&law, trial, &mut h);
            let d = if matches!(event, Event::Broke(_) | Event::Snapped(_)) { 1.0 } else { h.damage() };
            prop_assert!(d >= d_before && (0.0..=1.0).contains(&d), "D went from {d_before} to {d}");
            prop_assert!(h.dissipated >= w_before, "dissipated went from {w_before} to {}", h.dissipated);
            let tol = 1e-12 * (env.tension + env.cohesion + trial[0].abs() * s.mu);
            prop_assert!(f[0] <= env.tension + tol, "Fn {} above T A_s {}", f[0], env.tension);
            prop_assert!(f[1].abs() <= env.shear_limit(f[0]) + tol, "|Fs| {} above the limit {}", f[1], env.shear_limit(f[0]));
            if trial[0] <= 0.0 {
                prop_assert_eq!(f[0], trial[0], "a compression was softened");
            }
            if d >= 1.0 {
                break;
            }
            (d_before, w_before) = (d, h.dissipated);
        }
    }

    /// Unloading and reloading below the largest separation follow the
    /// damaged secant: the force over the separation is `(1 - D) k`, the
    /// same at every point, and D does not change until the separation
    /// passes its largest value again.
    #[test]
    fn unloading_follows_the_damaged_stiffness(
        s in spring(),
        peak in 0.0..1.0f64,
        back in prop::collection::vec(0.01..1.0f64, 1..20),
    ) {
        let law = s.law();
        let [nf, _] = law.final_separation();
        let d0 = s.t * s.area / s.kn;
        // A peak between the onset and the final separation.
        let top = d0 + peak * (nf - d0) * 0.999;
        let mut h = History::default();
        let (f, _) = step(&law, [s.kn * top, 0.0], &mut h);
        let damage = h.damage();
        let secant = f[0] / top;
        prop_assert!((secant / ((1.0 - damage) * s.kn) - 1.0).abs() < 1e-12);
        for r in back {
            let d = r * top;
            let (f, event) = step(&law, [s.kn * d, 0.0], &mut h);
            prop_assert_eq!(event, Event::None);
            prop_assert_eq!(h.damage(), damage, "D changed below the largest separation");
            prop_assert!((f[0] / d / secant - 1.0).abs() < 1e-12, "off the secant at {r} of the peak");
        }
    }

    /// With the smallest fracture energy the law accepts, a spring breaks
    /// on the same step, in the same mode and with the same residual
    /// forces as the brittle law's.
    #[test]
    fn the_smallest_energy_is_brittle(s in spring(), walk in path()) {
        let (g1, g2) = Softening::smallest(s.t, s.c, s.kn, s.ks, s.area);
        let s = Spring { g: [g1, g2], ..s };
        let law = s.law();
        let env = Envelope::new(s.t, s.c, s.mu, s.area);
        // Paths in force space around the envelope.
        let mut h = History::default();
        for (a, b) in walk {
            let trial = [a * 2.0 * env.tension, b * 2.0 * env.cohesion];
            let (f, event) = step(&law, trial, &mut h);
            match fdem::interface::mohr_coulomb::check(&env, trial[0], trial[1]) {
                fdem::interface::mohr_coulomb::Outcome::Holds => {
                    prop_assert_eq!(event, Event::None);
                    prop_assert_eq!(f, trial);
                }
                fdem::interface::mohr_coulomb::Outcome::Breaks { mode, normal, shear } => {
                    prop_assert_eq!(event, Event::Snapped(mode), "onset {}", h.onset);
                    prop_assert_eq!(f, [normal, shear]);
                    break;
                }
            }
        }
    }
}
