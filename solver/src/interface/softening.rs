//! The softening interface law: end springs that lose their strength
//! gradually, absorbing a fracture energy, instead of breaking at once.
//!
//! # The law
//!
//! An end spring of area `A_s = t L / 2` (m^2) with stiffnesses `kn`,
//! `ks` (N/m) has the undamaged ("trial") forces `Fn = kn dn`,
//! `Fs = ks ds` of its opening `dn` and slip `ds` (m; tension positive).
//! It is elastic until the strength envelope of the brittle law
//! ([`super::mohr_coulomb`]: `Fn > T A_s`, or
//! `|Fs| > C A_s + mu max(-Fn, 0)`) is first reached. From then on a
//! damage `D` in `[0, 1]` scales the spring's opening and shear forces:
//!
//! ```text
//! Fn = (1 - D) kn dn   for dn > 0;   Fn = kn dn for dn <= 0 (never softened)
//! Fs = (1 - D) ks ds
//! ```
//!
//! `D` is a function of the largest effective separation reached, so it
//! never decreases (no healing), and unloading and reloading below that
//! largest separation follow the damaged (secant) stiffness towards zero
//! separation. The effective separation is the opening and slip each
//! measured against the separation at which its pure mode breaks:
//!
//! ```text
//! xi   = sqrt((max(dn, 0) / d_nf)^2 + (ds / d_sf)^2)      (dimensionless)
//! d_nf = 2 G_I / T,   d_sf = 2 G_II / C                 (m)
//! ```
//!
//! with `G_I`, `G_II` the fracture energies (J/m^2) and `T`, `C` the
//! tensile strength and cohesion (Pa). The envelope is first reached at
//! `xi_0`, found exactly along the straight path from zero separation to
//! the current one (the trial forces are linear in the separation, so the
//! scale `s` that puts them on the envelope is a ratio; `xi_0 = s xi`).
//! With `kappa` the largest `xi` since then, the softening is linear
//! (bilinear law):
//!
//! ```text
//! 1 - D = xi_0 (1 - kappa) / (kappa (1 - xi_0))      xi_0 <= kappa < 1
//! D = 1                                              kappa >= 1
//! ```
//!
//! so that on a straight path the force falls linearly from its value on
//! the envelope at `xi_0` to zero at `xi = 1`.
//!
//! # Energy
//!
//! In pure opening the force-separation curve is a triangle of height
//! `T A_s` and base `d_nf`: the work from intact to `D = 1` is
//! `T A_s d_nf / 2 = G_I A_s`, and in pure slip without normal force
//! `G_II A_s`, whatever the spring's stiffness (which sets only where the
//! triangle peaks). Under compression the Mohr-Coulomb friction raises the
//! shear force at onset and so adds to the work, as it should; after
//! `D = 1` the interface is a frictional contact, as a broken brittle one.
//!
//! The energy dissipated is `dW = psi_0 dD`, with
//! `psi_0 = (kn max(dn, 0)^2 + ks ds^2) / 2` (J) the undamaged energy of
//! the softened parts. On a straight path `psi_0 = psi_1 xi^2`, with `psi_1`
//! fixed by the direction, and `dD = xi_0 / (1 - xi_0) dkappa / kappa^2`,
//! so that
//!
//! ```text
//! dW = psi_1 xi_0 / (1 - xi_0) dkappa
//! ```
//!
//! is linear in `kappa`: a step of any size adds it exactly, and the total
//! is `G_I A_s` or `G_II A_s` in the pure modes to rounding. The stored
//! energy of a softening spring is `(1 - D) psi_0` plus the undamaged
//! compression `kn min(dn, 0)^2 / 2`.
//!
//! # Mixed mode
//!
//! The interaction is the quadratic (elliptic) rule on the separations
//! above: a spring is broken when `(dn / d_nf)^2 + (ds / d_sf)^2 >= 1`.
//! It is the coupling of opening and slip used by Munjiza's combined
//! finite-discrete element method for its bonded joints (A. Munjiza, *The
//! Combined Finite-Discrete Element Method*, Wiley 2004, ch. 8) and by the
//! FDEM codes built on it (Lisjak, Grasselli & Vietor, Int. J. Rock Mech.
//! Min. Sci. 65, 2014, eq. 5), here applied to separations measured from
//! zero rather than from the elastic limit, so that each pure mode's
//! energy is exact. It is chosen because it needs no parameter beyond the
//! two energies, reduces to both pure modes, and keeps the rule symmetric
//! in the sign of the slip.
//!
//! On a path that turns, the damaged forces can reach the original
//! envelope again below the largest separation (a spring damaged in
//! opening and then sheared): there the damage grows to the value that
//! keeps the forces on the envelope, with `dW = psi_0 dD`. The forces never
//! leave the envelope.
//!
//! # The smallest fracture energy
//!
//! The law can soften only if a pure mode breaks beyond its elastic limit,
//! `d_nf >= T A_s / kn` and `d_sf >= C A_s / ks`, that is
//! `G_I >= T^2 A_s / (2 kn)` and `G_II >= C^2 A_s / (2 ks)` for the largest
//! `A_s` of the mesh: the elastic energy per unit area a spring stores at
//! its strength ([`Softening::smallest`]). At those values the spring
//! breaks as soon as it reaches the envelope, as a brittle one does.

use crate::model::SpringState;

use super::mohr_coulomb::{Envelope, Outcome, check};

/// Fracture energies of the softening law, J/m^2.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Softening {
    /// `G_I`, pure opening.
    pub fracture_energy: f64,
    /// `G_II`, pure slip.
    pub fracture_energy_shear: f64,
}

impl Softening {
    /// The smallest `(G_I, G_II)` (J/m^2) with which a spring of area
    /// `area` (m^2) softens, for strengths `T`, `C` (Pa) and stiffnesses
    /// `kn`, `ks` (N/m): `T^2 A_s / (2 kn)`, `C^2 A_s / (2 ks)`.
    pub fn smallest(tensile_strength: f64, cohesion: f64, kn: f64, ks: f64, area: f64) -> (f64, f64) {
        (tensile_strength * tensile_strength * area / (2.0 * kn), cohesion * cohesion * area / (2.0 * ks))
    }
}

/// What a softening end spring remembers.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct History {
    /// The largest effective separation since the envelope was first
    /// reached; 0 before that.
    pub kappa: f64,
    /// `xi_0`, the effective separation at which the envelope was first
    /// reached; 0 before that.
    pub onset: f64,
    /// Energy dissipated so far, J.
    pub dissipated: f64,
}

impl History {
    /// The damage `D` in `[0, 1]`.
    #[inline]
    pub fn damage(&self) -> f64 {
        damage(self.kappa, self.onset)
    }
}

/// `D(kappa)` of the bilinear law with onset `xi_0` (0 before onset).
#[inline]
fn damage(kappa: f64, onset: f64) -> f64 {
    if kappa <= 0.0 {
        0.0
    } else if kappa >= 1.0 || onset >= 1.0 {
        1.0
    } else {
        1.0 - onset * (1.0 - kappa) / (kappa * (1.0 - onset))
    }
}

/// `kappa` at which `D(kappa) = d`, for `d < 1` (the inverse of
/// [`damage`]).
#[inline]
fn kappa_of(d: f64, onset: f64) -> f64 {
    onset / ((1.0 - d) * (1.0 - onset) + onset)
}

/// One end spring's constants, in force and length units.
#[derive(Debug, Clone, Copy)]
pub struct EndLaw {
    pub kn: f64,
    pub ks: f64,
    /// Strengths `T A_s`, `C A_s` (N) and friction.
    pub envelope: Envelope,
    /// `2 G_I`, `2 G_II` (J/m^2) and `T`, `C` (Pa), whose ratios are the
    /// final separations ([`EndLaw::final_separation`]; worked out only for
    /// a spring past its elastic range).
    twice_energy: [f64; 2],
    strength: [f64; 2],
}

impl EndLaw {
    /// The constants of a spring of area `area` (m^2); the strengths are
    /// positive (the scene's validation sees to it).
    #[inline]
    pub fn new(
        law: &Softening,
        tensile_strength: f64,
        cohesion: f64,
        friction: f64,
        kn: f64,
        ks: f64,
        area: f64,
    ) -> Self {
        EndLaw {
            kn,
            ks,
            envelope: Envelope::new(tensile_strength, cohesion, friction, area),
            twice_energy: [2.0 * law.fracture_energy, 2.0 * law.fracture_energy_shear],
            strength: [tensile_strength, cohesion],
        }
    }

    /// `[d_nf, d_sf] = [2 G_I / T, 2 G_II / C]`, m.
    #[inline]
    pub fn final_separation(&self) -> [f64; 2] {
        [self.twice_energy[0] / self.strength[0], self.twice_energy[1] / self.strength[1]]
    }
}

/// An onset `xi_0` from which a spring snaps rather than softens: a
/// softening branch shorter than a part in 1e12 of the separation is the
/// rounding of a fracture energy at its smallest value.
const SNAP: f64 = 1.0 - 1e-12;

/// What the law did to one end spring in one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Event {
    /// Elastic or softening as before.
    None,
    /// The envelope was reached for the first time (in tension or shear);
    /// the spring softens from now on.
    Onset(SpringState),
    /// Broken through (`D = 1`) in the mode named, softened before
    /// (its energy is in [`History::dissipated`]).
    Broke(SpringState),
    /// Broken at once on reaching the envelope (`xi_0 >= 1`, to a part
    /// in 1e12: the
    /// fracture energy is at its smallest, or friction under compression
    /// raised the onset past the final separation), as a brittle spring
    /// breaks and with its residual forces; nothing is dissipated by the
    /// law (the energy it held is released as a brittle break's).
    Snapped(SpringState),
}

/// The mode a spring at separation `(dn, ds)` breaks in: the larger of
/// its two normalised separations (tension on a tie).
#[inline]
fn mode(law: &EndLaw, dn: f64, ds: f64) -> SpringState {
    let [nf, sf] = law.final_separation();
    if dn.max(0.0) * sf >= ds.abs() * nf { SpringState::Tension } else { SpringState::Shear }
}

/// The largest scale `r <= 1` of the softened parts of `(fnor, fsh)` that
/// keeps them on the envelope (`fnor` softened only when positive), 1 if
/// they are inside.
#[inline]
fn envelope_scale(env: &Envelope, fnor: f64, fsh: f64) -> f64 {
    let mut r: f64 = 1.0;
    if fnor > env.tension {
        r = r.min(env.tension / fnor);
    }
    // In tension the friction term is zero and both parts scale.
    let limit = env.shear_limit(fnor);
    if fsh.abs() > limit {
        r = r.min(limit / fsh.abs());
    }
    r
}

/// One step of the law for an end spring whose trial (undamaged) forces
/// are `trial = [kn dn, ks ds]` (N): the forces it carries `[Fn, Fs]`, and
/// what happened. `h` is updated.
#[inline]
pub fn step(law: &EndLaw, trial: [f64; 2], h: &mut History) -> ([f64; 2], Event) {
    let [tn, ts] = trial;
    let env = &law.envelope;
    // Elastic so far, and inside the envelope: the brittle law's test on
    // the trial forces (most springs, most steps).
    if h.kappa == 0.0 && tn <= env.tension && ts.abs() <= env.shear_limit(tn) {
        return (trial, Event::None);
    }
    let (dn, ds) = (tn / law.kn, ts / law.ks);
    let [nf, sf] = law.final_separation();
    let (xn, xs) = (dn.max(0.0) / nf, ds / sf);
    let xi = (xn * xn + xs * xs).sqrt();
    let mut event = Event::None;
    if h.kappa == 0.0 {
        // The scale s of the separation that puts it on the envelope along
        // the straight path from zero: tension s tn = T A_s; shear
        // s |ts| = C A_s + mu max(-s tn, 0).
        let st = if tn > env.tension { env.tension / tn } else { f64::INFINITY };
        let friction = (-tn).max(0.0) * env.friction;
        let ss = if ts.abs() > friction { env.cohesion / (ts.abs() - friction) } else { f64::INFINITY };
        let first = if st <= ss { SpringState::Tension } else { SpringState::Shear };
        let onset = st.min(ss).min(1.0) * xi;
        if onset >= SNAP {
            // As the brittle law breaks (and with its residual forces).
            return match check(env, tn, ts) {
                Outcome::Breaks { mode, normal, shear } => ([normal, shear], Event::Snapped(mode)),
                Outcome::Holds => unreachable!("the trial forces are outside the envelope"),
            };
        }
        h.onset = onset;
        h.kappa = onset;
        event = Event::Onset(first);
    }
    let psi0 = 0.5 * (tn.max(0.0) * dn.max(0.0) + ts * ds);
    let x0 = h.onset;
    if xi > h.kappa {
        // Loading: dW = psi_1 xi_0 / (1 - xi_0) dkappa, psi_1 = psi_0 / xi^2.
        let next = xi.min(1.0);
        h.dissipated += psi0 / (xi * xi) * x0 / (1.0 - x0) * (next - h.kappa);
        h.kappa = next;
    }
    let mut d = h.damage();
    if d < 1.0 {
        // A turning path: keep the damaged forces on the envelope.
        let soft_n = if tn > 0.0 { (1.0 - d) * tn } else { tn };
        let r = envelope_scale(env, soft_n, (1.0 - d) * ts);
        if r < 1.0 {
            let grown = 1.0 - r * (1.0 - d);
            h.dissipated += psi0 * (grown - d);
            h.kappa = if grown < 1.0 { kappa_of(grown, x0) } else { 1.0 };
            d = h.damage();
        }
    }
    if d >= 1.0 {
        // What remained of psi_0 was dissipated on the way to D = 1 above.
        h.kappa = 1.0;
        return ([tn.min(0.0), 0.0], Event::Broke(mode(law, dn, ds)));
    }
    let fnor = if tn > 0.0 { (1.0 - d) * tn } else { tn };
    (([fnor, (1.0 - d) * ts]), event)
}

/// Energy stored in an end spring carrying `[fnor, fsh]` (N) with damage
/// `d < 1`: `(1 - D) psi_0` for the softened parts, `Fn^2 / (2 kn)` for a
/// compression, J.
#[inline]
pub fn stored(fnor: f64, fsh: f64, d: f64, kn: f64, ks: f64) -> f64 {
    let soft = 1.0 - d;
    let en = if fnor > 0.0 { fnor * fnor / (kn * soft) } else { fnor * fnor / kn };
    0.5 * (en + fsh * fsh / (ks * soft))
}
