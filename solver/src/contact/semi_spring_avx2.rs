//! The narrow phase of [`super::semi_spring`] four candidate pairs at a
//! time with AVX2: lane l holds pair `k + l`.
//!
//! The vector part is what every pair pays: the facing test, both edges'
//! frames, and for each of the four semi-springs (the first edge's two on
//! the second, then the second's two on the first) its gap `g` and foot
//! point `s`, with the first test, `g < 0` and `0 <= s <= 1`. It does the
//! scalar loop's IEEE operations in its order (no fused multiply-add, no
//! reassociation; square roots and divisions are correctly rounded in both).
//! The few semi-springs that pass (about one in seven in a crushed
//! specimen) then go through the scalar loop's second test
//! ([`super::semi_spring::enters`]) and forces lane by lane, pair by pair,
//! in the scalar loop's order. So the contacts, forces and carried shear
//! are the same bits. A tail of fewer than four pairs runs the scalar loop.

use std::arch::x86_64::*;

use super::semi_spring::{
    Contact, ContactParams, ForceSink, Frame, INDENT, Others, edge_nodes, enters, pair_contact_forces,
    pair_forces_scalar, semi_spring_point, sub,
};
use crate::simd::gather;

/// # Safety
/// The processor must have AVX2.
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
pub(super) unsafe fn pair_forces<S: ForceSink + ?Sized>(
    pos: &[[f64; 2]],
    vel: &[[f64; 2]],
    active: &[u32],
    pairs: &[[u32; 2]],
    shear: &mut [[f64; 4]],
    p: &ContactParams,
    flaw_edge: &[bool],
    sink: &mut S,
    list: &mut Vec<Contact>,
    dissipated: &mut impl FnMut(f64),
) {
    let n = pairs.len();
    assert_eq!(shear.len(), n, "a carried shear per pair");
    let nodes = pos.len();
    let pp = pos.as_ptr() as *const f64;
    let zero = _mm256_setzero_pd();
    let one = _mm256_set1_pd(1.0);
    let abs = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX));
    let sign_bit = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MIN));
    let tiny = _mm256_set1_pd(1e-12);
    let ends = [_mm256_set1_pd(INDENT), _mm256_set1_pd(1.0 - INDENT)];
    let blocks = n / 4;
    for blk in 0..blocks {
        let k0 = 4 * blk;
        let e1: [u32; 4] = std::array::from_fn(|l| active[pairs[k0 + l][0] as usize]);
        let e2: [u32; 4] = std::array::from_fn(|l| active[pairs[k0 + l][1] as usize]);
        let (a1, b1, a2, b2) = (
            e1.map(|e| edge_nodes(e).0),
            e1.map(|e| edge_nodes(e).1),
            e2.map(|e| edge_nodes(e).0),
            e2.map(|e| edge_nodes(e).1),
        );
        let top = [a1, b1, a2, b2].iter().flatten().copied().max().unwrap_or(0);
        assert!((top as usize) < nodes, "edge nodes of the model");
        // SAFETY: every index is below pos.len() (asserted).
        let ((x1x, x1y), (y1x, y1y), (x2x, x2y), (y2x, y2y)) =
            unsafe { (gather(pp, a1), gather(pp, b1), gather(pp, a2), gather(pp, b2)) };
        let (d1x, d1y) = (_mm256_sub_pd(y1x, x1x), _mm256_sub_pd(y1y, x1y));
        let (d2x, d2y) = (_mm256_sub_pd(y2x, x2x), _mm256_sub_pd(y2y, x2y));
        // The facing test as test_both makes it.
        let (p0, p1) = (_mm256_mul_pd(d1x, d2x), _mm256_mul_pd(d1y, d2y));
        let q = _mm256_add_pd(p0, p1);
        let margin = _mm256_mul_pd(tiny, _mm256_add_pd(_mm256_and_pd(p0, abs), _mm256_and_pd(p1, abs)));
        let l2 = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(d2x, d2x), _mm256_mul_pd(d2y, d2y)));
        let l1 = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(d1x, d1x), _mm256_mul_pd(d1y, d1y)));
        let (t1x, t1y) = (_mm256_div_pd(d1x, l1), _mm256_div_pd(d1y, l1));
        let (t2x, t2y) = (_mm256_div_pd(d2x, l2), _mm256_div_pd(d2y, l2));
        // n = (t_y, -t_x).
        let (n1x, n1y) = (t1y, _mm256_xor_pd(t1x, sign_bit));
        let (n2x, n2y) = (t2y, _mm256_xor_pd(t2x, sign_bit));
        let nn = _mm256_add_pd(_mm256_mul_pd(n1x, n2x), _mm256_mul_pd(n1y, n2y));
        let away = _mm256_cmp_pd::<_CMP_GT_OQ>(q, margin);
        let degenerate = _mm256_or_pd(_mm256_cmp_pd::<_CMP_NGT_UQ>(l2, zero), _mm256_cmp_pd::<_CMP_NGT_UQ>(l1, zero));
        let close_no = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_GE_OQ>(q, _mm256_xor_pd(margin, sign_bit)),
            _mm256_cmp_pd::<_CMP_GE_OQ>(nn, zero),
        );
        let rejected = _mm256_or_pd(_mm256_or_pd(away, degenerate), close_no);
        let mut faces = !_mm256_movemask_pd(rejected) & 0xf;
        for l in 0..4 {
            if e1[l] / 3 == e2[l] / 3 {
                faces &= !(1 << l);
            }
        }
        // Gap and foot point of the four semi-springs: (source, target)
        // = (1, 2) then (2, 1), each at its two ends.
        let mut g = [zero; 4];
        let mut s = [zero; 4];
        let mut pass = [0i32; 4];
        if faces != 0 {
            let halves = [
                ((x1x, x1y), (d1x, d1y), (x2x, x2y), (t2x, t2y), (n2x, n2y), l2),
                ((x2x, x2y), (d2x, d2y), (x1x, x1y), (t1x, t1y), (n1x, n1y), l1),
            ];
            for (h, &((xix, xiy), (dsx, dsy), (xax, xay), (tx, ty), (nx, ny), l)) in halves.iter().enumerate() {
                for (end, &x) in ends.iter().enumerate() {
                    let m = 2 * h + end;
                    let px = _mm256_add_pd(xix, _mm256_mul_pd(x, dsx));
                    let py = _mm256_add_pd(xiy, _mm256_mul_pd(x, dsy));
                    let (rx, ry) = (_mm256_sub_pd(px, xax), _mm256_sub_pd(py, xay));
                    g[m] = _mm256_add_pd(_mm256_mul_pd(rx, nx), _mm256_mul_pd(ry, ny));
                    s[m] = _mm256_div_pd(_mm256_add_pd(_mm256_mul_pd(rx, tx), _mm256_mul_pd(ry, ty)), l);
                    let ok = _mm256_and_pd(
                        _mm256_cmp_pd::<_CMP_LT_OQ>(g[m], zero),
                        _mm256_and_pd(_mm256_cmp_pd::<_CMP_GE_OQ>(s[m], zero), _mm256_cmp_pd::<_CMP_LE_OQ>(s[m], one)),
                    );
                    pass[m] = _mm256_movemask_pd(ok) & faces;
                }
            }
        }
        let any = pass[0] | pass[1] | pass[2] | pass[3];
        if any == 0 {
            shear[k0..k0 + 4].fill([0.0; 4]);
            continue;
        }
        let lanes = |v: __m256d| {
            let mut a = [0.0; 4];
            // SAFETY: four writable doubles.
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), v) };
            a
        };
        let (g, s) = (g.map(lanes), s.map(lanes));
        let (l1, t1x, t1y, l2, t2x, t2y) = (lanes(l1), lanes(t1x), lanes(t1y), lanes(l2), lanes(t2x), lanes(t2y));
        for l in 0..4 {
            let k = k0 + l;
            if any & (1 << l) == 0 {
                shear[k] = [0.0; 4];
                continue;
            }
            let start = list.len();
            let mut first = 0;
            for h in 0..2 {
                let (src, tgt) = if h == 0 { (e1[l], e2[l]) } else { (e2[l], e1[l]) };
                let (i, j) = edge_nodes(src);
                let (a, b) = edge_nodes(tgt);
                let (xi, xa, xb) = (pos[i as usize], pos[a as usize], pos[b as usize]);
                let ds = sub(pos[j as usize], xi);
                let mut others: Others = None;
                for end in 0..2u32 {
                    let m = 2 * h + end as usize;
                    if pass[m] & (1 << l) != 0 {
                        let pt = semi_spring_point(xi, ds, end);
                        enters(pos, 2 * src + end, pt, tgt, xa, xb, g[m][l], s[m][l], &mut others, list);
                    }
                }
                if h == 0 {
                    first = list.len() - start;
                }
            }
            let frame = |len: f64, tx: f64, ty: f64| Frame { l: len, t: [tx, ty], n: [ty, -tx] };
            let frames = [frame(l1[l], t1x[l], t1y[l]), frame(l2[l], t2x[l], t2y[l])];
            shear[k] =
                pair_contact_forces(vel, &mut list[start..], first, &frames, shear[k], p, flaw_edge, sink, dissipated);
        }
    }
    let rest = 4 * blocks..n;
    pair_forces_scalar(pos, vel, active, &pairs[rest.clone()], &mut shear[rest], p, flaw_edge, sink, list, dissipated);
}

#[cfg(test)]
mod tests {
    use super::super::semi_spring::pair_forces_scalar;
    use super::*;

    /// The AVX2 loop gives the scalar loop's contacts, forces, carried
    /// shear and dissipated energies bit for bit, on the 600,006 candidate
    /// pairs of 100,001 random pairs of
    /// overlapping triangles (as in the narrow phase's own test): faces at
    /// right angles to within a few units in the last place, degenerate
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
            if vector {
                // SAFETY: the processor has AVX2 (checked above).
                unsafe {
                    pair_forces(
                        &pos,
                        &vel,
                        &active,
                        &pairs,
                        &mut shear,
                        &p,
                        &flaw_edge,
                        &mut force[..],
                        &mut list,
                        &mut sink,
                    )
                };
            } else {
                pair_forces_scalar(
                    &pos,
                    &vel,
                    &active,
                    &pairs,
                    &mut shear,
                    &p,
                    &flaw_edge,
                    &mut force[..],
                    &mut list,
                    &mut sink,
                );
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
