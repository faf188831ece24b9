//! The narrow phase of [`super::semi_spring`] four candidate pairs at a
//! time with AVX2: lane l holds pair `k + l`.
//!
//! The vector part is a filter that every pair pays and that changes no
//! decision: it rejects only semi-springs that the exact test certainly
//! rejects, by signs that need no square root and no division. The pairs
//! with a semi-spring left (a small share of them in a crushed specimen) then
//! go through the scalar loop's own code,
//! [`super::semi_spring_scalar::one_pair`], lane by lane in pair order; the
//! rest have no contact and carry no shear.
//! So the contacts, forces and carried shear are the scalar loop's, bit for
//! bit. A tail of fewer than four pairs runs the scalar loop.
//!
//! The filter, for a semi-spring at `p` of one edge and the target edge
//! `a -> b` (direction `d`) of a triangle `a b c`:
//!
//! ```text
//! d_1 . d_2 > 0            facing away or the same way (the exact test's
//!                          own first step, with its margin)
//! (p - a) x d > 0          in front of the target edge     (g > 0)
//! (p - b) x (c - b) > 0    outside edge b c
//! (p - c) x (a - c) > 0    outside edge c a
//! ```
//!
//! (The exact test's span condition, `0 <= s <= 1`, is left to it: as a
//! filter it cost more than it saved.)
//!
//! Each sign is that of the exact test's quantity (the same differences,
//! divided by lengths) up to a relative error of a few units in the last
//! place in each of its terms. So a quantity counts only if it passes its
//! threshold by more than 1e-12 of its terms' magnitudes, and those
//! magnitudes are above 1e-290, far from underflow.

use std::arch::x86_64::*;

use super::budgets::{skips, update_budget};
use super::pair::{Contact, ForceSink, INDENT, PairInputs, edge_nodes};
use super::semi_spring_scalar::{one_pair, pair_forces_scalar};
use crate::simd::gather;

/// `a - b` beyond `1e-12 (|a| + |b|) > 1e-290`, lane by lane: `a > b`
/// whatever the rounding of a few units in the last place in each.
#[inline]
#[target_feature(enable = "avx2")]
fn beyond(a: __m256d, b: __m256d, abs: __m256d, tiny: __m256d, floor: __m256d) -> __m256d {
    let margin = _mm256_mul_pd(tiny, _mm256_add_pd(_mm256_and_pd(a, abs), _mm256_and_pd(b, abs)));
    _mm256_and_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(_mm256_sub_pd(a, b), margin), _mm256_cmp_pd::<_CMP_GT_OQ>(margin, floor))
}

/// # Safety
/// The processor must have AVX2.
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
pub(super) unsafe fn pair_forces<S: ForceSink + ?Sized>(
    inp: &PairInputs,
    pairs: &[[u32; 2]],
    shear: &mut [[f64; 4]],
    budget: &mut [f64],
    sink: &mut S,
    list: &mut Vec<Contact>,
    dissipated: &mut impl FnMut(f64),
) {
    let (pos, active) = (inp.pos, inp.active);
    let n = pairs.len();
    assert_eq!(shear.len(), n, "a carried shear per pair");
    let budgets = !budget.is_empty();
    assert!(!budgets || budget.len() == n, "a budget per pair, or none");
    let nodes = pos.len();
    let pp = pos.as_ptr() as *const f64;
    let abs = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX));
    let tiny = _mm256_set1_pd(1e-12);
    let floor = _mm256_set1_pd(1e-290);
    let ends = [_mm256_set1_pd(INDENT), _mm256_set1_pd(1.0 - INDENT)];
    let third = |e: u32| 3 * (e / 3) + (e % 3 + 2) % 3;
    for blk in 0..n / 4 {
        let k0 = 4 * blk;
        // Pairs within their budgets: no contact, nothing to do.
        let mut skip = 0;
        if budgets {
            for l in 0..4 {
                skip |= usize::from(skips(budget[k0 + l], inp.drift)) << l;
            }
            if skip == 0xf {
                continue;
            }
        }
        let e1: [u32; 4] = std::array::from_fn(|l| active[pairs[k0 + l][0] as usize]);
        let e2: [u32; 4] = std::array::from_fn(|l| active[pairs[k0 + l][1] as usize]);
        let (a1, b1, c1) = (e1.map(|e| edge_nodes(e).0), e1.map(|e| edge_nodes(e).1), e1.map(third));
        let (a2, b2, c2) = (e2.map(|e| edge_nodes(e).0), e2.map(|e| edge_nodes(e).1), e2.map(third));
        // Every node of an edge's element is below 3 (e / 3) + 3.
        let mut top = 0;
        for l in 0..4 {
            top = top.max(e1[l] / 3).max(e2[l] / 3);
        }
        assert!(3 * (top as usize) + 2 < nodes, "element nodes of the model");
        // SAFETY: every index is below pos.len() (asserted).
        let ((x1x, x1y), (y1x, y1y)) = unsafe { (gather(pp, a1), gather(pp, b1)) };
        // SAFETY: as above.
        let ((x2x, x2y), (y2x, y2y)) = unsafe { (gather(pp, a2), gather(pp, b2)) };
        let (d1x, d1y) = (_mm256_sub_pd(y1x, x1x), _mm256_sub_pd(y1y, x1y));
        let (d2x, d2y) = (_mm256_sub_pd(y2x, x2x), _mm256_sub_pd(y2y, x2y));
        // The exact test's first step: n_1 . n_2 >= 0 by the sign of
        // d_1 . d_2 with its margin (narrow_phase::test_both).
        let (p0, p1) = (_mm256_mul_pd(d1x, d2x), _mm256_mul_pd(d1y, d2y));
        let q = _mm256_add_pd(p0, p1);
        let margin = _mm256_mul_pd(tiny, _mm256_add_pd(_mm256_and_pd(p0, abs), _mm256_and_pd(p1, abs)));
        let mut faces = !_mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(q, margin)) & 0xf & !(skip as i32);
        for l in 0..4 {
            if e1[l] / 3 == e2[l] / 3 {
                faces &= !(1 << l);
            }
        }
        let mut left = 0;
        if faces != 0 {
            // SAFETY: as above.
            let ((c1x, c1y), (c2x, c2y)) = unsafe { (gather(pp, c1), gather(pp, c2)) };
            let halves = [
                ((x1x, x1y), (d1x, d1y), ((x2x, x2y), (y2x, y2y), (c2x, c2y)), (d2x, d2y)),
                ((x2x, x2y), (d2x, d2y), ((x1x, x1y), (y1x, y1y), (c1x, c1y)), (d1x, d1y)),
            ];
            for &((xix, xiy), (dsx, dsy), tri, (dx, dy)) in &halves {
                let ((xax, xay), (xbx, xby), (xcx, xcy)) = tri;
                for &x in &ends {
                    let px = _mm256_add_pd(xix, _mm256_mul_pd(x, dsx));
                    let py = _mm256_add_pd(xiy, _mm256_mul_pd(x, dsy));
                    let (rx, ry) = (_mm256_sub_pd(px, xax), _mm256_sub_pd(py, xay));
                    // g > 0: (p - a) x d = r_x d_y - r_y d_x.
                    let front = beyond(_mm256_mul_pd(rx, dy), _mm256_mul_pd(ry, dx), abs, tiny, floor);
                    let cross = |(ox, oy): (__m256d, __m256d), (qx, qy): (__m256d, __m256d)| {
                        let (ex, ey) = (_mm256_sub_pd(qx, ox), _mm256_sub_pd(qy, oy));
                        let (wx, wy) = (_mm256_sub_pd(px, ox), _mm256_sub_pd(py, oy));
                        beyond(_mm256_mul_pd(wx, ey), _mm256_mul_pd(wy, ex), abs, tiny, floor)
                    };
                    let out =
                        _mm256_or_pd(front, _mm256_or_pd(cross((xbx, xby), (xcx, xcy)), cross((xcx, xcy), (xax, xay))));
                    left |= !_mm256_movemask_pd(out) & faces;
                }
            }
        }
        for l in 0..4 {
            if skip & (1 << l) != 0 {
                continue;
            }
            let k = k0 + l;
            let start = list.len();
            shear[k] = if left & (1 << l) != 0 {
                one_pair(inp, e1[l], e2[l], shear[k], sink, list, dissipated)
            } else {
                [0.0; 4]
            };
            if budgets {
                update_budget(inp, &mut budget[k], e1[l], e2[l], list.len() > start);
            }
        }
    }
    let rest = 4 * (n / 4)..n;
    let tail_budget = if budgets { &mut budget[rest.clone()] } else { &mut [] };
    pair_forces_scalar(inp, &pairs[rest.clone()], &mut shear[rest], tail_budget, sink, list, dissipated);
}

#[cfg(test)]
mod tests {
    use super::super::pair::{ContactParams, sub};
    use super::*;

    /// The AVX2 loop gives the scalar loop's contacts, forces, carried
    /// shear and dissipated energies bit for bit, on the 600,006 candidate
    /// pairs of 100,001 random pairs of
    /// overlapping triangles (as in the narrow phase's own test): faces at
    /// right angles to within a few units in the last place, faces on each
    /// other to within a few units in the last place, degenerate
    /// edges, pairs of edges of one element, a carried shear on every slot,
    /// some flaw faces, and a tail of two pairs.
    #[test]
    fn avx2_loop_matches_the_scalar_loop() {
        if !crate::simd::avx2() {
            return;
        }
        let mut rnd = crate::testing::uniform(0x2545_f491_4f6c_dd1du64);
        let cases = 100_001u32;
        let mut pos = Vec::new();
        let mut pairs = Vec::new();
        for case in 0..cases {
            let mut x: Vec<[f64; 2]> = (0..6).map(|_| [0.01 * rnd(), 0.01 * rnd()]).collect();
            match case % 4 {
                1 => {
                    let d = sub(x[1], x[0]);
                    let k = 1.0 + 1e-15 * rnd();
                    x[4] = [x[3][0] - d[1] * k, x[3][1] + d[0]];
                }
                2 if case % 64 == 2 => x[4] = x[3],
                // Edge 3 (3 -> 4) on edge 0 (0 -> 1) reversed, to within a
                // few units in the last place: a closed crack, semi-springs
                // on the target edge's line.
                3 => {
                    let mut jitter = |v: f64| v * (1.0 + 4e-16 * rnd());
                    x[3] = x[1].map(&mut jitter);
                    x[4] = x[0].map(&mut jitter);
                }
                _ => {}
            }
            pos.extend(x);
            let e = 6 * case;
            pairs.extend([(3, 0), (0, 3), (4, 1), (5, 2), (3, 2), (0, 1)].map(|(a, b)| [e + a, e + b]));
        }
        assert_eq!(pairs.len() % 4, 2, "a tail");
        let active: Vec<u32> = (0..pos.len() as u32).collect();
        let vel: Vec<[f64; 2]> = (0..pos.len()).map(|_| [rnd(), rnd()]).collect();
        let flaw_edge: Vec<bool> = (0..pos.len()).map(|_| rnd() > 0.3).collect();
        let before: Vec<[f64; 4]> = (0..pairs.len()).map(|_| [rnd(), rnd(), rnd(), rnd()]).collect();
        let p = ContactParams { kn: 1e11, ks: 1e11, friction: 0.2, flaw_friction: 0.6, dt: 1e-3 };
        let run = |vector: bool| {
            let mut force = vec![[0.5, -0.25]; pos.len()];
            let mut shear = before.clone();
            let (mut list, mut work) = (Vec::new(), Vec::new());
            let mut sink = |d: f64| work.push(d.to_bits());
            let inp = PairInputs {
                pos: &pos,
                vel: &vel,
                active: &active,
                flaw_edge: &flaw_edge,
                p: &p,
                drift: f64::INFINITY,
            };
            if vector {
                // SAFETY: the processor has AVX2 (checked above).
                unsafe { pair_forces(&inp, &pairs, &mut shear, &mut [], &mut force[..], &mut list, &mut sink) };
            } else {
                pair_forces_scalar(&inp, &pairs, &mut shear, &mut [], &mut force[..], &mut list, &mut sink);
            }
            let key = |c: &Contact| (c.spring, c.target, [c.gap, c.s, c.weight, c.normal, c.shear].map(f64::to_bits));
            let force: Vec<[u64; 2]> = force.iter().map(|f| f.map(f64::to_bits)).collect();
            let shear: Vec<[u64; 4]> = shear.iter().map(|s| s.map(f64::to_bits)).collect();
            (list.iter().map(key).collect::<Vec<_>>(), force, shear, work)
        };
        let (scalar, vector) = (run(false), run(true));
        let sliding = scalar.3.iter().filter(|&&d| d != 0).count();
        assert!(scalar.0.len() > 10_000 && sliding > 1000, "{} contacts, {sliding} sliding", scalar.0.len());
        assert!(scalar.0 == vector.0, "contacts differ");
        assert!(scalar.1 == vector.1, "forces differ");
        assert!(scalar.2 == vector.2, "carried shear differs");
        assert!(scalar.3 == vector.3, "dissipated energies differ");
    }
}
