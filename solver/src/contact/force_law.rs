//! The force of a semi-spring in contact (Feng, Li and Liu 2011; seed
//! section 2.2; `docs/method.md` section 5). A semi-spring at `p`, at `xi` along
//! its edge `i -> j`, that has entered its target edge `a -> b` of length
//! `L` ([`super::narrow_phase`]: the gap `g < 0` along the target's outward
//! normal `n`, the foot point at `s` along its unit tangent `t`) carries
//! (seed eq. 8, the sign convention of the crate: the normal force is
//! reported tension positive, so never above zero)
//!
//! ```text
//! Fn = kn (-g) >= 0                                   (push p out along n)
//! Fs <- Fs_prev - ks ((v_p - v_q) . t) dt,  |Fs| <= mu Fn   (Coulomb)
//! ```
//!
//! where `q = x_a + s (x_b - x_a)` is the point of the target under `p`.
//! Friction is incremental: the elastic shear of a contact carries over
//! from step to step while the contact persists, and is capped at
//! `mu Fn`, where sliding dissipates. The force `w (Fn n + Fs t)` acts on
//! `p` (shared by `i`, `j` with weights `1 - xi`, `xi`) and its opposite on
//! the target edge where the force's line through `p` meets it,
//! `s* = s - g Fs / (Fn L)` (`a`, `b` with `1 - s*`, `s*`): equal, opposite
//! and on one line, so linear and angular momentum are conserved (the
//! reaction at `q` itself would leave a couple `w g Fs`).
//!
//! Both faces of a contact carry semi-springs, and where they see each
//! other (a closed crack, two flat faces) each semi-spring carries half the
//! force. Here every semi-spring carries half, `w = 1/2`, always: weighing
//! a semi-spring 1 until its partner's semi-springs engage and 1/2 after
//! makes the force jump in mid-contact, which is not conservative (two
//! elastic blocks bouncing ten times gained 4.8% of their energy that way,
//! against 0.17% with the constant weight at the same step). A corner
//! pressing on a face is then half as stiff as the face pressing back;
//! both are penalties, and the constant weight keeps them continuous.

use super::pair::{Contact, ContactParams, ForceSink, Frame, INDENT, PairInputs, dot, edge_nodes, sub};

/// What the force of a contact reads of its two edges besides the
/// contact itself: the nodes of the semi-spring's edge (`i`, `j`) and of the
/// target edge (`a`, `b`), their velocities, and the friction coefficient
/// (the same for the four contacts of a pair: it depends on whether either
/// edge is a flaw face). Gathered once per pair.
#[derive(Clone, Copy)]
pub(super) struct Sides {
    src: [u32; 2],
    tgt: [u32; 2],
    v_src: [[f64; 2]; 2],
    v_tgt: [[f64; 2]; 2],
    mu: f64,
}

impl Sides {
    /// Semi-springs of edge `src` on target edge `tgt`.
    #[inline(always)]
    pub(super) fn of(inp: &PairInputs, src: u32, tgt: u32) -> Sides {
        let (i, j) = edge_nodes(src);
        let (a, b) = edge_nodes(tgt);
        let (vel, p, flaw_edge) = (inp.vel, inp.p, inp.flaw_edge);
        let mu = if flaw_edge[src as usize] || flaw_edge[tgt as usize] { p.flaw_friction } else { p.friction };
        Sides {
            src: [i, j],
            tgt: [a, b],
            v_src: [vel[i as usize], vel[j as usize]],
            v_tgt: [vel[a as usize], vel[b as usize]],
            mu,
        }
    }

    /// The other direction: semi-springs of the target edge on the source.
    #[inline(always)]
    fn swapped(&self) -> Sides {
        Sides { src: self.tgt, tgt: self.src, v_src: self.v_tgt, v_tgt: self.v_src, mu: self.mu }
    }
}

/// The force of one contact `c` (gap and foot point from
/// [`detect`](super::narrow_phase::detect), `f` its target edge's frame,
/// `sides` its two edges) for the elastic shear `before` it carried last
/// step, added through `sink`; fills `c.normal` and `c.shear` and returns the
/// energy dissipated by sliding this step, J.
#[inline(always)]
fn contact_force<S: ForceSink + ?Sized>(
    p: &ContactParams,
    c: &mut Contact,
    before: f64,
    f: &Frame,
    sides: &Sides,
    sink: &mut S,
) -> f64 {
    let ([i, j], [a, b]) = (sides.src, sides.tgt);
    let ([vi, vj], [va, vb]) = (sides.v_src, sides.v_tgt);
    let x = if c.spring.is_multiple_of(2) { INDENT } else { 1.0 - INDENT };
    let (l, t, n) = (f.l, f.t, f.n);
    let fnor = p.kn * (-c.gap);
    let vp = [(1.0 - x) * vi[0] + x * vj[0], (1.0 - x) * vi[1] + x * vj[1]];
    let vq = [(1.0 - c.s) * va[0] + c.s * vb[0], (1.0 - c.s) * va[1] + c.s * vb[1]];
    let slip = dot(sub(vp, vq), t) * p.dt;
    let trial = before - p.ks * slip;
    let cap = sides.mu * fnor;
    let mut dissipated = 0.0;
    let fs = if trial.abs() > cap {
        // Sliding: the work the shear force takes out of the motion this
        // step, less what the elastic shear stores (see `sliding_loss`).
        let fs = cap.copysign(trial);
        dissipated = c.weight * sliding_loss(before, fs, trial, p.ks);
        fs
    } else {
        trial
    };
    c.normal = -fnor;
    c.shear = fs;
    let w = c.weight;
    let f = [w * (fnor * n[0] + fs * t[0]), w * (fnor * n[1] + fs * t[1])];
    // The reaction acts where the force's line through p meets the target
    // edge, `s - g Fs / (Fn L)` along it: then the pair has no moment, and
    // friction conserves angular momentum (at the foot point q itself the
    // pair would be a couple `w g Fs`). Near an end of the edge s* may
    // lie a hair outside [0, 1] (by at most mu |g| / L); the shares still
    // sum to one and are not clamped, which would bring the couple back.
    let s_act = if fnor > 0.0 { c.s - c.gap * fs / (fnor * l) } else { c.s };
    for (node, share) in [(i, 1.0 - x), (j, x), (a, -(1.0 - s_act)), (b, -s_act)] {
        sink.add(node as usize, [share * f[0], share * f[1]]);
    }
    dissipated
}

/// The energy a sliding contact dissipates in one step, J per unit weight:
/// the work its shear force takes out of the motion less the change of its
/// elastic shear energy `Fs^2 / (2 ks)`,
///
/// ```text
/// d = -(Fs_prev + Fs) slip / 2 - (Fs^2 - Fs_prev^2) / (2 ks)
///   = (Fs_prev + Fs) (trial - Fs) / (2 ks),     slip = (Fs_prev - trial) / ks
/// ```
///
/// The work is the trapezoid of the force over the slip, because central
/// differences move a node by `v(t + dt/2) dt` under the force of `t` and
/// the kinetic energy they conserve sees that force against the mean
/// `(v(t - dt/2) + v(t + dt/2)) / 2`: summed over the steps of a contact
/// that lasts, the trapezoids of its half-step slips are exactly its force
/// against the mean velocity (a contact of a step or two is booked on its
/// first half-step's slip alone). It is `mu Fn |slip|` in steady sliding (`Fs_prev = Fs`),
/// never negative while `|Fs_prev| <= mu Fn`, and `0` in a step that only
/// reverses the force (`Fs_prev = -Fs`). `mu Fn |slip|` in every sliding
/// step would book the slip of a contact that chatters (its slip changing
/// sign from one step to the next, its force with it) as dissipated when the
/// force took out almost nothing: on a fragmented beam that booked
/// 4.2e-4 J where the shear forces took out under 1e-5 J.
///
/// Where the normal force has fallen below what the carried shear needs
/// (`|Fs_prev| > mu Fn`) and the slip drives the force past the opposite
/// cap in the same step, the trapezoid can come out negative; such a step
/// books nothing rather than energy made by friction.
#[inline(always)]
pub fn sliding_loss(before: f64, fs: f64, trial: f64, ks: f64) -> f64 {
    (0.5 * (before + fs) * (trial - fs) / ks).max(0.0)
}

/// Contact forces of `list` (from [`detect`](super::narrow_phase::detect)),
/// added to `force`; the elastic shear carries over from `prev` (the last
/// step's sorted list). Returns the energy dissipated by sliding this step,
/// J.
pub fn apply(
    pos: &[[f64; 2]],
    vel: &[[f64; 2]],
    list: &mut [Contact],
    prev: &[Contact],
    p: &ContactParams,
    flaw_edge: &[bool],
    force: &mut [[f64; 2]],
) -> f64 {
    let mut dissipated = 0.0;
    for c in list.iter_mut() {
        let before = match prev.binary_search_by_key(&c.key(), |q| q.key()) {
            Ok(k) => prev[k].shear,
            Err(_) => 0.0,
        };
        let (a, b) = edge_nodes(c.target);
        let d = sub(pos[b as usize], pos[a as usize]);
        let f = Frame::of(d, dot(d, d).sqrt());
        let inp = PairInputs { pos, vel, active: &[], flaw_edge, p, drift: f64::INFINITY };
        let sides = Sides::of(&inp, c.spring / 2, c.target);
        dissipated += contact_force(p, c, before, &f, &sides, force);
    }
    dissipated
}

/// The forces of one pair's contacts `found` (the first `first` of them the
/// first edge's semi-springs on the second, then the second's on the
/// first; `frames` the two edges', `sides` the first edge's on the second),
/// for the elastic shear `before` of its four slots; returns the shear the
/// slots carry into the next step.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn pair_contact_forces<S: ForceSink + ?Sized>(
    p: &ContactParams,
    found: &mut [Contact],
    first: usize,
    frames: &[Frame; 2],
    sides: &Sides,
    before: [f64; 4],
    sink: &mut S,
    dissipated: &mut impl FnMut(f64),
) -> [f64; 4] {
    let mut carried = [0.0; 4];
    let both = [*sides, sides.swapped()];
    for (m, c) in found.iter_mut().enumerate() {
        let half = usize::from(m >= first);
        let slot = 2 * half + (c.spring % 2) as usize;
        dissipated(contact_force(p, c, before[slot], &frames[1 - half], &both[half], sink));
        carried[slot] = c.shear;
    }
    carried
}
