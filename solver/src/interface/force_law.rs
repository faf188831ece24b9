//! Bonded interface springs (seed eq. 6, fig. 1): the force law of an
//! interface's two end springs, and their breaking.
//!
//! An interface joins edge `a0 a1` of one element with the coincident edge
//! `b0 b1` of its neighbour. In the current configuration its unit tangent
//! and normal are
//!
//! ```text
//! tau = normalise((x_a1 - x_a0) + (x_b1 - x_b0))
//! n   = (tau_y, -tau_x)          (outward from element a, towards b)
//! ```
//!
//! and at each end k the relative displacement `d = x_bk - x_ak` (m) of the
//! two coincident nodes splits into `dn = d.n` and `ds = d.tau`. The end
//! spring carries
//!
//! ```text
//! Fn = kn dn        (N, tension positive: dn > 0 opens the interface)
//! Fs = ks ds        (N)
//! ```
//!
//! and pulls the nodes together: `+(Fn n + Fs tau)` on `a_k`, the opposite
//! on `b_k` (the seed's `F = -K dd` as the restoring force on `b_k`): equal
//! and opposite, so momentum is conserved. A rigid motion keeps the node
//! pairs coincident and gives no force. Springs that are not intact carry
//! no spring force.
//!
//! With `fracture` given, each intact end spring is then checked against
//! its Mohr-Coulomb envelope ([`super::mohr_coulomb`], area `t L / 2`); one
//! that breaks carries only what the criterion leaves it this step, turns
//! into [`SpringState::Tension`] or [`SpringState::Shear`] for good, and is
//! reported in `breaks`.

use super::Break;
use super::mohr_coulomb::{Envelope, Outcome, check};
use super::softening::{self, EndLaw, Event, History, Softening};
use crate::model::{Interfaces, SpringState};

/// Strengths for breaking: tensile strength and cohesion in Pa, friction
/// coefficient, thickness in m; and the law: brittle (`softening: None`,
/// the seed's) or softening with the fracture energies given
/// ([`super::softening`]).
#[derive(Debug, Clone, Copy)]
pub struct Fracture {
    pub tensile_strength: f64,
    pub cohesion: f64,
    pub friction: f64,
    pub thickness: f64,
    pub softening: Option<Softening>,
}

/// What one interface's springs did this step.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Ends {
    /// Force on the side-a node of each end, N (its opposite acts on the
    /// side-b node).
    pub(super) force: [[f64; 2]; 2],
    /// Bit k set: end k broke this step.
    pub(super) broke: u8,
    /// Normal and shear force of each end just before it broke, N.
    pub(super) before: [[f64; 2]; 2],
    /// Bit k set: end k of a softening interface reached its envelope for
    /// the first time this step.
    pub(super) onset: u8,
}

/// The current unit normal and tangent of an interface, and the spring
/// forces `[Fn, Fs]` its two ends would carry if intact, N.
#[inline(always)]
fn trial_forces(a: [u32; 2], b: [u32; 2], pos: &[[f64; 2]], kn: f64, ks: f64) -> ([f64; 2], [f64; 2], [[f64; 2]; 2]) {
    let [a0, a1] = a;
    let [b0, b1] = b;
    let (xa0, xa1, xb0, xb1) = (pos[a0 as usize], pos[a1 as usize], pos[b0 as usize], pos[b1 as usize]);
    let tx = (xa1[0] - xa0[0]) + (xb1[0] - xb0[0]);
    let ty = (xa1[1] - xa0[1]) + (xb1[1] - xb0[1]);
    let inv = 1.0 / (tx * tx + ty * ty).sqrt();
    let (tx, ty) = (tx * inv, ty * inv);
    let (nx, ny) = (ty, -tx);
    let mut trial = [[0.0; 2]; 2];
    for (k, (xa, xb)) in [(xa0, xb0), (xa1, xb1)].into_iter().enumerate() {
        let (dx, dy) = (xb[0] - xa[0], xb[1] - xa[1]);
        trial[k] = [kn * (dx * nx + dy * ny), ks * (dx * tx + dy * ty)];
    }
    ([nx, ny], [tx, ty], trial)
}

/// Both end springs of interface `i`: their forces, breaking, and the
/// stored `normal`, `shear` and `state`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn interface_ends(
    a: [u32; 2],
    b: [u32; 2],
    length: f64,
    state: &mut [SpringState; 2],
    normal: &mut [f64; 2],
    shear: &mut [f64; 2],
    history: Option<&mut [History; 2]>,
    pos: &[[f64; 2]],
    kn: f64,
    ks: f64,
    fracture: Option<&Fracture>,
) -> Ends {
    let mut out = Ends::default();
    if !state[0].is_intact() && !state[1].is_intact() {
        *normal = [0.0; 2];
        *shear = [0.0; 2];
        return out;
    }
    let ([nx, ny], [tx, ty], trial) = trial_forces(a, b, pos, kn, ks);
    if let (Some(fr), Some(soft), Some(history)) = (fracture, fracture.and_then(|f| f.softening.as_ref()), history) {
        let law = EndLaw::new(soft, fr.tensile_strength, fr.cohesion, fr.friction, kn, ks, 0.5 * fr.thickness * length);
        for k in 0..2 {
            if state[k] != SpringState::Intact {
                normal[k] = 0.0;
                shear[k] = 0.0;
                continue;
            }
            let ([fnor, fsh], event) = softening::step(&law, trial[k], &mut history[k]);
            match event {
                Event::None => {}
                Event::Onset(_) => out.onset |= 1 << k,
                Event::Broke(mode) => {
                    state[k] = mode;
                    out.broke |= 1 << k;
                    out.before[k] = [normal[k], shear[k]];
                }
                Event::Snapped(mode) => {
                    state[k] = mode;
                    out.broke |= 1 << k;
                    out.before[k] = trial[k];
                }
            }
            out.force[k] = [fnor * nx + fsh * tx, fnor * ny + fsh * ty];
            normal[k] = fnor;
            shear[k] = fsh;
        }
        return out;
    }
    for k in 0..2 {
        if state[k] != SpringState::Intact {
            normal[k] = 0.0;
            shear[k] = 0.0;
            continue;
        }
        let [mut fnor, mut fsh] = trial[k];
        if let Some(fr) = fracture {
            let env = Envelope::new(fr.tensile_strength, fr.cohesion, fr.friction, 0.5 * fr.thickness * length);
            if let Outcome::Breaks { mode, normal, shear } = check(&env, fnor, fsh) {
                state[k] = mode;
                out.broke |= 1 << k;
                out.before[k] = [fnor, fsh];
                fnor = normal;
                fsh = shear;
            }
        }
        out.force[k] = [fnor * nx + fsh * tx, fnor * ny + fsh * ty];
        normal[k] = fnor;
        shear[k] = fsh;
    }
    out
}

/// The record of end `k` of interface `i` breaking (step, time, position
/// and platen load are the caller's).
pub(super) fn record(i: usize, k: usize, mode: SpringState, before: [f64; 2]) -> Break {
    Break {
        step: 0,
        time: 0.0,
        interface: i as u32,
        end: k as u8,
        mode,
        pos: [0.0; 2],
        normal: before[0],
        shear: before[1],
        platen_load: f64::NAN,
    }
}

/// Elastic energy `(Fn^2/kn + Fs^2/ks) / 2` stored in the intact springs,
/// J; a softening spring's is [`softening::stored`].
pub fn spring_energy(ifs: &Interfaces, kn: f64, ks: f64) -> f64 {
    let mut e = 0.0;
    for i in 0..ifs.len() {
        for k in 0..2 {
            if ifs.state[i][k].is_intact() {
                let (fnor, fsh) = (ifs.normal[i][k], ifs.shear[i][k]);
                match ifs.softening.get(i).map(|h| h[k].damage()) {
                    Some(d) if d > 0.0 => e += softening::stored(fnor, fsh, d, kn, ks),
                    _ => e += 0.5 * (fnor.powi(2) / kn + fsh.powi(2) / ks),
                }
            }
        }
    }
    e
}

/// Energy the softening springs have dissipated so far, J (zero for the
/// brittle law).
pub fn fracture_energy(ifs: &Interfaces) -> f64 {
    // (From +0.0: an empty sum of floats is -0.0.)
    ifs.softening.iter().flatten().fold(0.0, |w, h| w + h.dissipated)
}
