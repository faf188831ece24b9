//! Semi-spring contact, reduced to 2D (Feng, Li and Liu 2011; Feng, Li,
//! Liu and Zhang 2014; seed section 2.2, fig. 3; `docs/method.md` section 5).
//!
//! Every active edge `i -> j` carries two semi-springs, at the points
//!
//! ```text
//! p = x_i + xi (x_j - x_i),   xi in {0.05, 0.95}
//! ```
//!
//! indented 5% from each end, each standing for half the edge: its normal
//! and shear stiffness are those of an end spring, `kn`, `ks` (N/m). Against
//! a target edge `a -> b` of another element, with unit tangent `t` and
//! outward normal `n` (outward from the target's element), the semi-spring
//! is in contact when it has entered the target's element through that
//! edge:
//!
//! ```text
//! p inside the target triangle (a, b, c)
//! g = (p - x_a) . n < 0,  and -g no larger than p's distance to the
//!                         target's other two edges (it came in through ab)
//! s = (p - x_a) . t / L in [0, 1]
//! n_source . n < 0        (the two faces face each other)
//! ```
//!
//! Requiring `p` to be inside the target element, not merely behind the
//! target edge's line, keeps a semi-spring near a mesh vertex from
//! "contacting" the edges of the other elements round that vertex, which
//! it never entered (a false contact there starts with a penetration of
//! several per cent of an edge and injects energy).
//!
//! and then carries (seed eq. 8, the sign convention of the crate: the
//! normal force is reported tension positive, so never above zero)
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

use crate::geometry::signed_area;

/// The indentation of a semi-spring from its edge's end, as a fraction of
/// the edge length.
pub const INDENT: f64 = 0.05;

/// One semi-spring in contact with a target edge.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Contact {
    /// `2 * edge + end`: end 0 at `xi = INDENT`, end 1 at `1 - INDENT`.
    pub spring: u32,
    /// The target element edge.
    pub target: u32,
    /// Gap, m (negative: penetration).
    pub gap: f64,
    /// Position of the foot point along the target edge, in [0, 1].
    pub s: f64,
    /// The share of the force this semi-spring carries (1/2).
    pub weight: f64,
    /// Normal force, N, tension positive (so `<= 0`), before the weight.
    pub normal: f64,
    /// Shear force along the target edge, N, before the weight.
    pub shear: f64,
}

impl Contact {
    #[inline]
    fn key(&self) -> (u32, u32) {
        (self.spring, self.target)
    }
}

/// The two nodes of element edge `edge`.
#[inline]
pub fn edge_nodes(edge: u32) -> (u32, u32) {
    let (e, k) = (edge / 3, edge % 3);
    (3 * e + k, 3 * e + (k + 1) % 3)
}

/// Contact constants.
#[derive(Debug, Clone, Copy)]
pub struct ContactParams {
    pub kn: f64,
    pub ks: f64,
    pub friction: f64,
    /// Friction where either face belongs to a pre-existing flaw.
    pub flaw_friction: f64,
    pub dt: f64,
}

/// What the narrow phase and the contact forces of a step read: positions
/// and velocities of the nodes, the active edges (candidate pairs index
/// them), which edges are flaw faces, the contact constants, and a bound
/// on how far any node is from its reference position ([`Budgets`]).
#[derive(Clone, Copy)]
pub(crate) struct PairInputs<'a> {
    pub pos: &'a [[f64; 2]],
    pub vel: &'a [[f64; 2]],
    pub active: &'a [u32],
    pub flaw_edge: &'a [bool],
    pub p: &'a ContactParams,
    /// `max_n |x_n - X_n|` for the positions `pos`, m; infinite when
    /// unknown (nothing is then skipped).
    pub drift: f64,
}

/// Per candidate pair, how far every node may drift from its reference
/// position before the pair can have a contact, so that the narrow phase
/// may skip it until then.
///
/// A semi-spring is in contact only inside its target's triangle. Let
/// `D` be a lower bound, at the step `t0` the pair was last tested, on the
/// distance from each of the pair's four semi-springs to its target's
/// triangle: for a counter-clockwise triangle, the largest of the point's
/// three signed distances outside the lines of its edges (the triangle
/// lies inside each of them). A semi-spring point is a convex combination
/// of two nodes, and a triangle whose corners move at most `r` moves at
/// most `r` (in Hausdorff distance), so while every node has moved less
/// than `D / 2` since `t0` no semi-spring can have entered. With `delta(t)
/// = max_n |x_n(t) - X_n|` (the reference positions X; `drift` above),
/// `|x_n(t) - x_n(t0)| <= delta(t) + delta(t0)`, and the pair cannot touch
/// while
///
/// ```text
/// delta(t) < budget = D / 2 - delta(t0)        (m)
/// ```
///
/// `D` is shrunk by `1e-9` of the coordinates' size first, far beyond the
/// roundings of the exact test. A skipped pair has no contact, carries no
/// shear and adds no force, as if tested: skipping changes no bit. The
/// values: [`Budgets::FRESH`] (tested next step, then its budget worked
/// out if it has no contact), [`Budgets::NEAR`] (tested every step, its
/// budget not worked out again until the list is remade: it had a contact,
/// or could not be skipped), or a budget in metres.
pub(crate) struct Budgets;

impl Budgets {
    pub const FRESH: f64 = f64::NEG_INFINITY;
    pub const NEAR: f64 = f64::MIN;
}

/// The budget of the pair of edges `e1`, `e2` ([`Budgets`]), for drift
/// `drift` (finite) at the positions it was tested at, and no contact
/// found: `NEAR` when it could not be skipped at once.
pub(crate) fn budget(pos: &[[f64; 2]], e1: u32, e2: u32, drift: f64) -> f64 {
    if e1 / 3 == e2 / 3 {
        // Two edges of one element are never a contact.
        return f64::INFINITY;
    }
    let mut d = f64::INFINITY;
    let mut size = 0.0f64;
    for (src, tgt) in [(e1, e2), (e2, e1)] {
        let (i, j) = edge_nodes(src);
        let (xi, xj) = (pos[i as usize], pos[j as usize]);
        let t0 = 3 * (tgt / 3) as usize;
        let tri = [pos[t0], pos[t0 + 1], pos[t0 + 2]];
        for x in xi.iter().chain(&xj).chain(tri.iter().flatten()) {
            size = size.max(x.abs());
        }
        let area = signed_area(tri[0], tri[1], tri[2]);
        if area.is_nan() || area <= 0.0 {
            // Not counter-clockwise (or degenerate): no bound.
            return Budgets::NEAR;
        }
        let ds = sub(xj, xi);
        for end in 0..2 {
            let q = semi_spring_point(xi, ds, end);
            let mut outside = f64::NEG_INFINITY;
            for k in 0..3 {
                let (u, v) = (tri[k], tri[(k + 1) % 3]);
                let e = sub(v, u);
                // The signed area of (u, v, q) is half q's distance to the
                // line uv times |uv|, positive on the triangle's side.
                outside = outside.max(-2.0 * signed_area(u, v, q) / dot(e, e).sqrt());
            }
            d = d.min(outside);
        }
    }
    let b = 0.5 * (d - 1e-9 * size) - drift;
    // Not a number (a degenerate edge) fails the test: NEAR.
    if b > drift { b } else { Budgets::NEAR }
}

#[inline]
pub(super) fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

#[inline]
fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// An edge's length, unit tangent and outward normal (outward from its
/// element: the tangent turned clockwise), from its direction `d`.
#[derive(Debug, Clone, Copy, Default)]
struct Frame {
    l: f64,
    t: [f64; 2],
    n: [f64; 2],
}

impl Frame {
    #[inline(always)]
    fn of(d: [f64; 2], l: f64) -> Frame {
        let t = [d[0] / l, d[1] / l];
        Frame { l, t, n: [t[1], -t[0]] }
    }
}

/// The semi-springs of both edges of a candidate pair in contact: those of
/// `e1` on target `e2`, then those of `e2` on `e1`, appended to `out`.
/// Returns how many of them are `e1`'s and the two edges' frames
/// (`[e1, e2]`), for the forces.
///
/// Whether the faces face each other, `n_1 . n_2 < 0`, is the same test
/// both ways round (its products commute), so it is made once; it is
/// first read off the sign of `d_1 . d_2` (the facing test is that sign,
/// scaled by `1 / (L_1 L_2)` with a few roundings), and decided that way
/// wherever the sign is beyond any rounding, so most pairs that do not face
/// each other cost no square root. The normals of a target's other two
/// edges are computed only when a semi-spring is behind the target edge
/// and within its span. Each value is computed by the same operations as
/// in testing each direction on its own (`test_pair_reference` in the
/// tests), so the contacts are the same bits.
#[inline(always)]
fn test_both(pos: &[[f64; 2]], e1: u32, e2: u32, out: &mut Vec<Contact>) -> Option<(usize, [Frame; 2])> {
    let (a1, b1) = edge_nodes(e1);
    let (a2, b2) = edge_nodes(e2);
    let (x1, x2) = (pos[a1 as usize], pos[a2 as usize]);
    let d1 = sub(pos[b1 as usize], x1);
    let d2 = sub(pos[b2 as usize], x2);
    // n_1 . n_2 = (d_1 . d_2) / (L_1 L_2) up to a relative error of a few
    // units in the last place in each of its two terms; with |d_1 . d_2|
    // above 1e-12 of the terms' magnitudes no rounding can change its sign.
    let (p0, p1) = (d1[0] * d2[0], d1[1] * d2[1]);
    let q = p0 + p1;
    let margin = 1e-12 * (p0.abs() + p1.abs());
    if q > margin {
        // Facing away, or the same way (n_1 . n_2 >= 0): no contact.
        return None;
    }
    let l2 = dot(d2, d2).sqrt();
    let l1 = dot(d1, d1).sqrt();
    if !(l2 > 0.0 && l1 > 0.0) {
        return None;
    }
    let (f1, f2) = (Frame::of(d1, l1), Frame::of(d2, l2));
    if q >= -margin && dot(f1.n, f2.n) >= 0.0 {
        // Too close to call by the shortcut, and the exact test says no.
        return None;
    }
    let start = out.len();
    semi_springs_into(pos, e1, x1, d1, e2, x2, pos[b2 as usize], &f2, out);
    let first = out.len() - start;
    semi_springs_into(pos, e2, x2, d2, e1, x1, pos[b1 as usize], &f1, out);
    Some((first, [f1, f2]))
}

/// The semi-springs of edge `src` (first node at `xi`, direction `ds`) that
/// have entered target edge `tgt` (nodes at `xa`, `xb`, frame `f`),
/// appended to `out`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn semi_springs_into(
    pos: &[[f64; 2]],
    src: u32,
    xi: [f64; 2],
    ds: [f64; 2],
    tgt: u32,
    xa: [f64; 2],
    xb: [f64; 2],
    f: &Frame,
    out: &mut Vec<Contact>,
) {
    let mut others = None;
    for end in 0..2u32 {
        let p = semi_spring_point(xi, ds, end);
        let r = sub(p, xa);
        let g = dot(r, f.n);
        let s = dot(r, f.t) / f.l;
        if g < 0.0 && (0.0..=1.0).contains(&s) {
            enters(pos, 2 * src + end, p, tgt, xa, xb, g, s, &mut others, out);
        }
    }
}

/// Semi-spring `end` of an edge from `xi` along `ds`.
#[inline(always)]
fn semi_spring_point(xi: [f64; 2], ds: [f64; 2], end: u32) -> [f64; 2] {
    let x = if end == 0 { INDENT } else { 1.0 - INDENT };
    [xi[0] + x * ds[0], xi[1] + x * ds[1]]
}

/// The target's third node and its other two edges' outward normals.
type Others = Option<([f64; 2], [f64; 2], [f64; 2])>;

/// Semi-spring `spring` at `p`, behind target edge `tgt` (nodes at `xa`,
/// `xb`) by `-g` and within its span at `s`: a contact, appended to `out`,
/// if it is inside the target element and came in through that edge
/// (nearer to it than to the other two). `others` holds the target's other
/// edges once computed, for the edge's other semi-spring.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn enters(
    pos: &[[f64; 2]],
    spring: u32,
    p: [f64; 2],
    tgt: u32,
    xa: [f64; 2],
    xb: [f64; 2],
    g: f64,
    s: f64,
    others: &mut Others,
    out: &mut Vec<Contact>,
) {
    let out_normal = |p0: [f64; 2], p1: [f64; 2]| {
        let e = sub(p1, p0);
        let le = dot(e, e).sqrt();
        [e[1] / le, -e[0] / le]
    };
    let (xc, n_bc, n_ca) = *others.get_or_insert_with(|| {
        let xc = pos[(3 * (tgt / 3) + (tgt % 3 + 2) % 3) as usize];
        (xc, out_normal(xb, xc), out_normal(xc, xa))
    });
    // Signed distances to the other edges (negative inside).
    let g_bc = dot(sub(p, xb), n_bc);
    let g_ca = dot(sub(p, xc), n_ca);
    if g_bc < 0.0 && g_ca < 0.0 && -g <= -g_bc && -g <= -g_ca {
        out.push(Contact { spring, target: tgt, gap: g, s, weight: 0.5, normal: 0.0, shear: 0.0 });
    }
}

/// Narrow phase: every semi-spring of the candidate edge pairs that is in
/// contact, sorted by (semi-spring, target).
pub fn detect(pos: &[[f64; 2]], active: &[u32], pairs: &[[u32; 2]], out: &mut Vec<Contact>) {
    out.clear();
    for &[i, j] in pairs {
        let (e1, e2) = (active[i as usize], active[j as usize]);
        if e1 / 3 == e2 / 3 {
            continue;
        }
        test_both(pos, e1, e2, out);
    }
    out.sort_unstable_by_key(|c| c.key());
}

/// Where contact forces go: node `n` takes `f`.
pub(crate) trait ForceSink {
    fn add(&mut self, n: usize, f: [f64; 2]);
}

/// Straight into the force array.
impl ForceSink for [[f64; 2]] {
    #[inline(always)]
    fn add(&mut self, n: usize, f: [f64; 2]) {
        let x = &mut self[n];
        x[0] += f[0];
        x[1] += f[1];
    }
}

/// What the force of a contact reads of its two edges besides the
/// contact itself: the nodes of the semi-spring's edge (`i`, `j`) and of the
/// target edge (`a`, `b`), their velocities, and the friction coefficient
/// (the same for the four contacts of a pair: it depends on whether either
/// edge is a flaw face). Gathered once per pair.
#[derive(Clone, Copy)]
struct Sides {
    src: [u32; 2],
    tgt: [u32; 2],
    v_src: [[f64; 2]; 2],
    v_tgt: [[f64; 2]; 2],
    mu: f64,
}

impl Sides {
    /// Semi-springs of edge `src` on target edge `tgt`.
    #[inline(always)]
    fn of(inp: &PairInputs, src: u32, tgt: u32) -> Sides {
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

/// The force of one contact `c` (gap and foot point from [`detect`], `f`
/// its target edge's frame, `sides` its two edges) for the elastic shear
/// `before` it carried last step, added through `sink`; fills `c.normal`
/// and `c.shear` and returns the energy dissipated by sliding this step, J.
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
        // Sliding: the work of friction on the slip this step.
        dissipated = c.weight * cap * slip.abs();
        cap.copysign(trial)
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

/// Contact forces of `list` (from [`detect`]), added to `force`; the
/// elastic shear carries over from `prev` (the last step's sorted list).
/// Returns the energy dissipated by sliding this step, J.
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

/// [`detect`] and [`apply`] in one pass, as a step runs them: the elastic
/// shear of each candidate pair's four possible contacts (the two
/// semi-springs of the first edge on the second, then those of the second
/// on the first) lives in `shear`, beside the pair, so nothing is sorted or
/// searched. The same contacts and forces as `detect` then `apply`, found
/// in the pairs' order; `list` receives them. Returns the friction work, J,
/// summed range by range of [`super::parallel::RANGE`] pairs.
#[allow(clippy::too_many_arguments)]
pub fn detect_and_apply(
    pos: &[[f64; 2]],
    vel: &[[f64; 2]],
    active: &[u32],
    pairs: &[[u32; 2]],
    shear: &mut [[f64; 4]],
    p: &ContactParams,
    flaw_edge: &[bool],
    force: &mut [[f64; 2]],
    list: &mut Vec<Contact>,
) -> f64 {
    let inp = PairInputs { pos, vel, active, flaw_edge, p, drift: f64::INFINITY };
    detect_and_apply_skipping(&inp, pairs, shear, &mut [], force, list)
}

/// [`detect_and_apply`] with a budget per pair (or none: `budget` empty),
/// skipping the pairs within theirs at `inp.drift` ([`Budgets`]): the same
/// bits.
pub(crate) fn detect_and_apply_skipping(
    inp: &PairInputs,
    pairs: &[[u32; 2]],
    shear: &mut [[f64; 4]],
    budget: &mut [f64],
    force: &mut [[f64; 2]],
    list: &mut Vec<Contact>,
) -> f64 {
    list.clear();
    let mut work = 0.0;
    // Summed per run of the parallel stage's ranges of pairs, then the runs
    // in order: the parallel stage's sum, bit for bit.
    let range = super::parallel::RANGE;
    let budgets = !budget.is_empty();
    for (r, (pairs, shear)) in pairs.chunks(range).zip(shear.chunks_mut(range)).enumerate() {
        let mut part = 0.0;
        let b = if budgets { &mut budget[r * range..r * range + pairs.len()] } else { &mut [] };
        pair_forces(inp, pairs, shear, b, force, list, |d| part += d);
        work += part;
    }
    work
}

/// The body of [`detect_and_apply`] for a run of consecutive pairs (with
/// their carried shear): contacts appended to `list`, forces through
/// `sink`, and the energy each contact dissipates handed to `dissipated`,
/// in order. Four pairs at a time with AVX2 where the processor has it
/// (the same bits). With a budget per pair (`budget` as long as `pairs`;
/// empty for none), the pairs within theirs are skipped and the budgets
/// of the pairs tested are brought up to date ([`Budgets`]); the same
/// bits again.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn pair_forces<S: ForceSink + ?Sized>(
    inp: &PairInputs,
    pairs: &[[u32; 2]],
    shear: &mut [[f64; 4]],
    budget: &mut [f64],
    sink: &mut S,
    list: &mut Vec<Contact>,
    mut dissipated: impl FnMut(f64),
) {
    #[cfg(target_arch = "x86_64")]
    if crate::simd::avx2() {
        // SAFETY: the processor has AVX2.
        unsafe { super::semi_spring_avx2::pair_forces(inp, pairs, shear, budget, sink, list, &mut dissipated) };
        return;
    }
    pair_forces_scalar(inp, pairs, shear, budget, sink, list, &mut dissipated);
}

/// Whether the pair with budget `b` may be skipped at drift `drift`.
#[inline(always)]
pub(crate) fn skips(b: f64, drift: f64) -> bool {
    b > drift
}

/// The pair of edges `e1`, `e2`, with budget `b`, was tested and `found`
/// contacts or not: its budget from now on ([`Budgets`]).
#[inline(always)]
pub(super) fn update_budget(inp: &PairInputs, b: &mut f64, e1: u32, e2: u32, found: bool) {
    if found {
        *b = Budgets::NEAR;
    } else if *b != Budgets::NEAR && inp.drift.is_finite() {
        *b = budget(inp.pos, e1, e2, inp.drift);
    }
}

/// [`pair_forces`] one pair at a time (the reference loop).
#[inline(always)]
pub(super) fn pair_forces_scalar<S: ForceSink + ?Sized>(
    inp: &PairInputs,
    pairs: &[[u32; 2]],
    shear: &mut [[f64; 4]],
    budget: &mut [f64],
    sink: &mut S,
    list: &mut Vec<Contact>,
    dissipated: &mut impl FnMut(f64),
) {
    let budgets = !budget.is_empty();
    assert!(!budgets || budget.len() == pairs.len(), "a budget per pair, or none");
    for (k, &[i, j]) in pairs.iter().enumerate() {
        if budgets && skips(budget[k], inp.drift) {
            continue;
        }
        let (e1, e2) = (inp.active[i as usize], inp.active[j as usize]);
        let start = list.len();
        shear[k] = one_pair(inp, e1, e2, shear[k], sink, list, dissipated);
        if budgets {
            update_budget(inp, &mut budget[k], e1, e2, list.len() > start);
        }
    }
}

/// One candidate pair of edges `e1`, `e2` (whose four slots carried the
/// elastic shear `before`): its contacts appended to `list`, their forces
/// through `sink`; returns the shear the slots carry into the next step.
#[inline(always)]
pub(super) fn one_pair<S: ForceSink + ?Sized>(
    inp: &PairInputs,
    e1: u32,
    e2: u32,
    before: [f64; 4],
    sink: &mut S,
    list: &mut Vec<Contact>,
    dissipated: &mut impl FnMut(f64),
) -> [f64; 4] {
    let start = list.len();
    let frames = if e1 / 3 != e2 / 3 { test_both(inp.pos, e1, e2, list) } else { None };
    match frames {
        Some((first, frames)) if list.len() > start => {
            let sides = Sides::of(inp, e1, e2);
            pair_contact_forces(inp.p, &mut list[start..], first, &frames, &sides, before, sink, dissipated)
        }
        _ => [0.0; 4],
    }
}

/// The forces of one pair's contacts `found` (the first `first` of them the
/// first edge's semi-springs on the second, then the second's on the
/// first; `frames` the two edges', `sides` the first edge's on the second),
/// for the elastic shear `before` of its four slots; returns the shear the
/// slots carry into the next step.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_contact_forces<S: ForceSink + ?Sized>(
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The narrow phase as first written: every square root up front, the
    /// facing test on the unit normals.
    fn test_pair_reference(pos: &[[f64; 2]], src: u32, tgt: u32, out: &mut Vec<Contact>) {
        let (a, b) = edge_nodes(tgt);
        let (xa, xb) = (pos[a as usize], pos[b as usize]);
        let d = sub(xb, xa);
        let l = dot(d, d).sqrt();
        let (i, j) = edge_nodes(src);
        let (xi, xj) = (pos[i as usize], pos[j as usize]);
        let ds = sub(xj, xi);
        let ls = dot(ds, ds).sqrt();
        if !(l > 0.0 && ls > 0.0) {
            return;
        }
        let t = [d[0] / l, d[1] / l];
        let n = [t[1], -t[0]];
        let ns = [ds[1] / ls, -ds[0] / ls];
        if dot(ns, n) >= 0.0 {
            return;
        }
        let c = 3 * (tgt / 3) + (tgt % 3 + 2) % 3;
        let xc = pos[c as usize];
        let out_normal = |p0: [f64; 2], p1: [f64; 2]| {
            let e = sub(p1, p0);
            let le = dot(e, e).sqrt();
            [e[1] / le, -e[0] / le]
        };
        let (n_bc, n_ca) = (out_normal(xb, xc), out_normal(xc, xa));
        for end in 0..2u32 {
            let x = if end == 0 { INDENT } else { 1.0 - INDENT };
            let p = [xi[0] + x * ds[0], xi[1] + x * ds[1]];
            let r = sub(p, xa);
            let g = dot(r, n);
            let s = dot(r, t) / l;
            let g_bc = dot(sub(p, xb), n_bc);
            let g_ca = dot(sub(p, xc), n_ca);
            if g < 0.0 && g_bc < 0.0 && g_ca < 0.0 && -g <= -g_bc && -g <= -g_ca && (0.0..=1.0).contains(&s) {
                out.push(Contact {
                    spring: 2 * src + end,
                    target: tgt,
                    gap: g,
                    s,
                    weight: 0.5,
                    normal: 0.0,
                    shear: 0.0,
                });
            }
        }
    }

    /// The shortcuts of [`test_both`] change nothing: the same contacts,
    /// bit for bit, over a million random pairs of triangles, a share of
    /// them with faces at right angles to within a few units in the last
    /// place (where the sign shortcut must give way to the exact test), and
    /// degenerate edges.
    #[test]
    fn shortcuts_find_the_same_contacts() {
        let mut rnd = crate::testing::uniform(0x2545_f491_4f6c_dd1du64);
        let (mut found, mut close_calls) = (0usize, 0usize);
        for case in 0..1_000_000u32 {
            // Element 0 near the origin, element 1 overlapping it.
            let mut pos: Vec<[f64; 2]> = (0..6).map(|_| [0.01 * rnd(), 0.01 * rnd()]).collect();
            match case % 4 {
                // Edge 3 (nodes 3 -> 4) at right angles to edge 0, up to
                // round-off.
                1 => {
                    let d = sub(pos[1], pos[0]);
                    let k = 1.0 + 1e-15 * rnd();
                    pos[4] = [pos[3][0] - d[1] * k, pos[3][1] + d[0]];
                    close_calls += 1;
                }
                // A degenerate edge.
                2 if case % 64 == 2 => pos[4] = pos[3],
                _ => {}
            }
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for (e1, e2) in [(3, 0), (0, 3), (4, 1), (5, 2), (3, 2)] {
                let start = a.len();
                let first = test_both(&pos, e1, e2, &mut a).map(|f| f.0);
                assert!(
                    first.is_some() || a.len() == start,
                    "case {case}: contacts of pair ({e1}, {e2}) without frames"
                );
                test_pair_reference(&pos, e1, e2, &mut b);
                assert_eq!(first.unwrap_or(0), b.len() - start, "case {case}: pair ({e1}, {e2}): first half");
                test_pair_reference(&pos, e2, e1, &mut b);
            }
            let key = |c: &Contact| (c.spring, c.target, c.gap.to_bits(), c.s.to_bits());
            assert!(a.iter().map(key).eq(b.iter().map(key)), "case {case}: {a:?} against {b:?}");
            found += a.len();
        }
        assert!(found > 10_000 && close_calls > 0, "{found} contacts");
    }

    /// The Euclidean distance from `q` to the counter-clockwise triangle
    /// `t` (zero inside).
    fn distance_to_triangle(q: [f64; 2], t: [[f64; 2]; 3]) -> f64 {
        use crate::geometry::point_segment_distance;
        if (0..3).all(|k| signed_area(t[k], t[(k + 1) % 3], q) >= 0.0) {
            return 0.0;
        }
        (0..3).map(|k| point_segment_distance(q, t[k], t[(k + 1) % 3])).fold(f64::INFINITY, f64::min)
    }

    /// A pair's budget never promises more than the geometry allows: over
    /// 200,000 random pairs of triangles (counter-clockwise or not, near
    /// or far, some degenerate), `2 (budget + drift)` is at most the true
    /// distance from every one of the four semi-springs to its target's
    /// triangle, and the bound is not empty (most far pairs get a budget
    /// within a factor of 4 of the distance).
    #[test]
    fn budgets_are_lower_bounds_on_the_distance() {
        let mut rnd = crate::testing::uniform(0x5851_f42d_4c95_7f2du64);
        let (mut bounded, mut tight) = (0, 0);
        for case in 0..200_000 {
            let spread = [1e-3, 1e-2, 0.1][case % 3];
            let mut pos: Vec<[f64; 2]> = (0..6).map(|_| [0.05 + spread * rnd(), 0.1 + spread * rnd()]).collect();
            if case % 97 == 0 {
                pos[4] = pos[3];
            }
            let drift = [0.0, 1e-7, 1e-4][case % 5 % 3];
            let (e1, e2) = (case as u32 % 3, 3 + (case as u32 / 3) % 3);
            let b = budget(&pos, e1, e2, drift);
            if b == Budgets::NEAR {
                continue;
            }
            assert!(b > drift && b.is_finite(), "case {case}: budget {b}");
            let mut true_d = f64::INFINITY;
            for (src, tgt) in [(e1, e2), (e2, e1)] {
                let (i, j) = edge_nodes(src);
                let (xi, xj) = (pos[i as usize], pos[j as usize]);
                let t0 = 3 * (tgt / 3) as usize;
                for end in 0..2 {
                    let q = semi_spring_point(xi, sub(xj, xi), end);
                    true_d = true_d.min(distance_to_triangle(q, [pos[t0], pos[t0 + 1], pos[t0 + 2]]));
                }
            }
            assert!(2.0 * (b + drift) <= true_d, "case {case}: budget {b}, drift {drift}, distance {true_d}");
            bounded += 1;
            tight += usize::from(8.0 * (b + drift) > true_d);
        }
        assert!(bounded > 10_000 && tight > bounded / 2, "{bounded} budgets, {tight} within a factor of 4");
    }
}
