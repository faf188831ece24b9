//! Bonded interface springs (seed eq. 6, fig. 1).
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
use crate::model::{Interfaces, SpringState};

/// Strengths for breaking: tensile strength and cohesion in Pa, friction
/// coefficient, thickness in m.
#[derive(Debug, Clone, Copy)]
pub struct Fracture {
    pub tensile_strength: f64,
    pub cohesion: f64,
    pub friction: f64,
    pub thickness: f64,
}

/// Add the forces of all intact springs to `force`, and store each end
/// spring's normal and shear force in `ifs.normal`, `ifs.shear`. With
/// `fracture`, break the springs outside their envelope and append a
/// [`Break`] for each (step, time and platen load left for the caller).
/// Interfaces are visited in order, so the sum is deterministic.
pub fn add_spring_forces(
    ifs: &mut Interfaces,
    pos: &[[f64; 2]],
    kn: f64,
    ks: f64,
    fracture: Option<&Fracture>,
    force: &mut [[f64; 2]],
    breaks: &mut Vec<Break>,
) {
    let n = ifs.len();
    for i in 0..n {
        let st = ifs.state[i];
        if !st[0].is_intact() && !st[1].is_intact() {
            ifs.normal[i] = [0.0; 2];
            ifs.shear[i] = [0.0; 2];
            continue;
        }
        let [a0, a1] = ifs.a[i];
        let [b0, b1] = ifs.b[i];
        let (xa0, xa1, xb0, xb1) = (pos[a0 as usize], pos[a1 as usize], pos[b0 as usize], pos[b1 as usize]);
        let tx = (xa1[0] - xa0[0]) + (xb1[0] - xb0[0]);
        let ty = (xa1[1] - xa0[1]) + (xb1[1] - xb0[1]);
        let inv = 1.0 / (tx * tx + ty * ty).sqrt();
        let (tx, ty) = (tx * inv, ty * inv);
        let (nx, ny) = (ty, -tx);
        for (k, (xa, xb, na, nb)) in [(xa0, xb0, a0, b0), (xa1, xb1, a1, b1)].into_iter().enumerate() {
            if st[k] != SpringState::Intact {
                ifs.normal[i][k] = 0.0;
                ifs.shear[i][k] = 0.0;
                continue;
            }
            let (dx, dy) = (xb[0] - xa[0], xb[1] - xa[1]);
            let mut fnor = kn * (dx * nx + dy * ny);
            let mut fsh = ks * (dx * tx + dy * ty);
            if let Some(fr) = fracture {
                let env =
                    Envelope::new(fr.tensile_strength, fr.cohesion, fr.friction, 0.5 * fr.thickness * ifs.length[i]);
                if let Outcome::Breaks { mode, normal, shear } = check(&env, fnor, fsh) {
                    ifs.state[i][k] = mode;
                    breaks.push(Break {
                        step: 0,
                        time: 0.0,
                        interface: i as u32,
                        end: k as u8,
                        mode,
                        pos: [0.0; 2],
                        normal: fnor,
                        shear: fsh,
                        platen_load: f64::NAN,
                    });
                    fnor = normal;
                    fsh = shear;
                }
            }
            let (fx, fy) = (fnor * nx + fsh * tx, fnor * ny + fsh * ty);
            force[na as usize][0] += fx;
            force[na as usize][1] += fy;
            force[nb as usize][0] -= fx;
            force[nb as usize][1] -= fy;
            ifs.normal[i][k] = fnor;
            ifs.shear[i][k] = fsh;
        }
    }
}

/// Elastic energy `(Fn^2/kn + Fs^2/ks) / 2` stored in the intact springs, J.
pub fn spring_energy(ifs: &Interfaces, kn: f64, ks: f64) -> f64 {
    let mut e = 0.0;
    for i in 0..ifs.len() {
        for k in 0..2 {
            if ifs.state[i][k].is_intact() {
                e += 0.5 * (ifs.normal[i][k].powi(2) / kn + ifs.shear[i][k].powi(2) / ks);
            }
        }
    }
    e
}
