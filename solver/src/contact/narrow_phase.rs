//! The narrow phase of semi-spring contact, reduced to 2D (Feng, Li and Liu
//! 2011; Feng, Li, Liu and Zhang 2014; seed section 2.2, fig. 3; `docs/method.md`
//! section 5): which semi-springs are in contact.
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
//! The forces that the semi-springs in contact carry are the force law's
//! ([`super::force_law`]).

use super::pair::{Contact, Frame, dot, edge_nodes, semi_spring_point, sub};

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
pub(super) fn test_both(pos: &[[f64; 2]], e1: u32, e2: u32, out: &mut Vec<Contact>) -> Option<(usize, [Frame; 2])> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::pair::INDENT;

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
}
