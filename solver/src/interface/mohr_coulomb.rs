//! Breaking of a bonded end spring: Mohr-Coulomb with a tension cut-off
//! (seed eq. 7, as restated in `docs/method.md` section 4).
//!
//! An end spring stands for half its edge, the area `A_s = t L / 2` (m^2).
//! With its normal force `Fn` (N, tension positive) and shear force `Fs`:
//!
//! ```text
//! tension:  Fn > T A_s                            -> breaks, Fn = Fs = 0
//! shear:    |Fs| > C A_s + max(-Fn, 0) tan(phi)   -> breaks, |Fs| = max(-Fn, 0) tan(phi)
//! ```
//!
//! with T the tensile strength, C the cohesion (Pa) and `tan(phi) = mu` the
//! friction coefficient. The tension test comes first: a spring beyond its
//! tensile strength breaks in tension whatever its shear. Both limits are
//! strict inequalities: a spring exactly on the envelope holds. A broken
//! spring never heals; from then on it is a frictional contact.

use crate::model::SpringState;

/// Strengths of one end spring, in force units (N).
#[derive(Debug, Clone, Copy)]
pub struct Envelope {
    /// `T A_s`, N.
    pub tension: f64,
    /// `C A_s`, N.
    pub cohesion: f64,
    /// `tan(phi)`.
    pub friction: f64,
}

impl Envelope {
    /// The envelope of a spring of area `area` (m^2) for strengths in Pa.
    pub fn new(tensile_strength: f64, cohesion: f64, friction: f64, area: f64) -> Envelope {
        Envelope { tension: tensile_strength * area, cohesion: cohesion * area, friction }
    }

    /// The largest shear force the spring holds at normal force `fnor`.
    #[inline]
    pub fn shear_limit(&self, fnor: f64) -> f64 {
        self.cohesion + (-fnor).max(0.0) * self.friction
    }
}

/// The outcome of checking one spring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// Inside the envelope: the forces stand.
    Holds,
    /// Broken; the forces it still carries this step (normal, shear).
    Breaks { mode: SpringState, normal: f64, shear: f64 },
}

/// Check a bonded spring carrying `fnor` (tension positive) and `fsh`.
#[inline]
pub fn check(env: &Envelope, fnor: f64, fsh: f64) -> Outcome {
    if fnor > env.tension {
        return Outcome::Breaks { mode: SpringState::Tension, normal: 0.0, shear: 0.0 };
    }
    if fsh.abs() > env.shear_limit(fnor) {
        let residual = (-fnor).max(0.0) * env.friction;
        return Outcome::Breaks { mode: SpringState::Shear, normal: fnor.min(0.0), shear: residual.copysign(fsh) };
    }
    Outcome::Holds
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's strengths: T = 20 kPa, C = 100 kPa, mu = 0.2; a unit
    /// area, so forces read as stresses. Finds the stress at which a spring
    /// under `sigma_n` (compression negative) breaks in shear, by scanning.
    fn shear_strength(sigma_n: f64) -> f64 {
        let env = Envelope::new(20e3, 100e3, 0.2, 1.0);
        let mut lo = 0.0;
        let mut hi = 1e7;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            match check(&env, sigma_n, mid) {
                Outcome::Holds => lo = mid,
                Outcome::Breaks { mode, .. } => {
                    assert_eq!(mode, SpringState::Shear);
                    hi = mid;
                }
            }
        }
        hi
    }

    #[test]
    fn the_papers_strengths() {
        let env = Envelope::new(20e3, 100e3, 0.2, 1.0);
        // Pure tension breaks at 20 kPa.
        assert_eq!(check(&env, 20e3, 0.0), Outcome::Holds);
        assert!(matches!(check(&env, 20e3 * (1.0 + 1e-12), 0.0), Outcome::Breaks { mode: SpringState::Tension, .. }));
        // Shear at 0, 0.5 and 1 MPa compression: 100, 200, 300 kPa.
        for (sn, tau) in [(0.0, 100e3), (-0.5e6, 200e3), (-1e6, 300e3)] {
            let got = shear_strength(sn);
            assert!((got / tau - 1.0).abs() < 1e-9, "at {sn} Pa: {got} Pa, expected {tau}");
        }
    }

    #[test]
    fn residual_shear_is_friction() {
        let env = Envelope::new(20e3, 100e3, 0.2, 1.0);
        match check(&env, -1e6, -4e5) {
            Outcome::Breaks { mode: SpringState::Shear, normal, shear } => {
                assert_eq!(normal, -1e6);
                assert!((shear + 2e5).abs() < 1e-6);
            }
            other => panic!("{other:?}"),
        }
    }
}
