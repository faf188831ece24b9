//! Skipping the candidate pairs that cannot touch yet: per pair, a budget
//! of drift within which the narrow phase need not test it ([`Budgets`]).

use super::pair::{PairInputs, dot, edge_nodes, semi_spring_point, sub};
use crate::geometry::signed_area;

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
/// = max_n |x_n(t) - X_n|` (the reference positions X; `PairInputs::drift`),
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

#[cfg(test)]
mod tests {
    use super::*;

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
