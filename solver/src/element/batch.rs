//! The element stage over a run of consecutive elements: the external force
//! plus the corotational CST force ([`super::cst::element`]) on each of
//! their nodes, and their stress and strain.
//!
//! ```text
//! f_3e+k = f_ext,3e+k + f_k(x_3e, x_3e+1, x_3e+2)      (N)
//! ```
//!
//! Element e owns nodes `3e..3e + 2`, so a run of elements reads and
//! writes one contiguous block of each node field. The scalar loop is the
//! reference; on x86-64 with AVX2 ([`crate::simd`]) four elements go
//! through [`super::cst::element`]'s operations at once, lane by lane the
//! same IEEE operations in the same order, so the bits are the same.

use super::cst;

/// The fields of a run of `n` elements: `3 n` node rows, `n` element rows.
#[derive(Clone, Copy)]
pub struct Inputs<'a> {
    pub pos: &'a [[f64; 2]],
    pub ext: &'a [[f64; 2]],
    pub grad: &'a [[[f64; 2]; 3]],
    pub area: &'a [f64],
    /// Plane Lame constants `(lambda', mu)`, Pa.
    pub lame: (f64, f64),
    /// Thickness, m.
    pub thickness: f64,
}

/// What the run writes: `3 n` node forces, `n` stresses and strains.
pub struct Outputs<'a> {
    pub force: &'a mut [[f64; 2]],
    pub stress: &'a mut [[f64; 3]],
    pub strain: &'a mut [[f64; 3]],
}

/// Evaluate the run. Returns whether any element is inverted or
/// non-finite (`det F <= 0` or NaN); the caller finds which.
pub fn forces(i: &Inputs, o: &mut Outputs) -> bool {
    let n = i.area.len();
    assert!(
        i.grad.len() == n
            && i.pos.len() == 3 * n
            && i.ext.len() == 3 * n
            && o.force.len() == 3 * n
            && o.stress.len() == n
            && o.strain.len() == n,
        "an element run's rows have matching lengths"
    );
    #[cfg(target_arch = "x86_64")]
    if crate::simd::avx2() {
        // SAFETY: the processor has AVX2; the lengths are checked above.
        return unsafe { avx2::forces(i, o, 0) };
    }
    scalar(i, o, 0)
}

/// Elements `from..` of the run, one at a time (the reference).
fn scalar(i: &Inputs, o: &mut Outputs, from: usize) -> bool {
    let mut bad = false;
    for e in from..i.area.len() {
        let x = [i.pos[3 * e], i.pos[3 * e + 1], i.pos[3 * e + 2]];
        let r = cst::element(x, &i.grad[e], i.area[e], i.lame, i.thickness);
        for k in 0..3 {
            let ext = i.ext[3 * e + k];
            o.force[3 * e + k] = [ext[0] + r.force[k][0], ext[1] + r.force[k][1]];
        }
        o.stress[e] = r.stress;
        o.strain[e] = r.strain;
        bad |= r.jacobian.is_nan() || r.jacobian <= 0.0;
    }
    bad
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::*;

    use super::{Inputs, Outputs, scalar};

    /// Split four elements' node rows (`[f64; 2]` per node, three nodes per
    /// element: 24 doubles from `p`) into the six lane vectors
    /// `[x0, y0, x1, y1, x2, y2]`, lane l for element l.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn load_nodes(p: *const f64) -> [__m256d; 6] {
        // SAFETY: the caller guarantees 24 readable doubles at p.
        let l: [__m256d; 6] = std::array::from_fn(|k| unsafe { _mm256_loadu_pd(p.add(4 * k)) });
        // Node k of elements (a, c) and (b, d), as 128-bit (x, y) halves.
        let pairs = [
            (_mm256_permute2f128_pd::<0x20>(l[0], l[3]), _mm256_permute2f128_pd::<0x31>(l[1], l[4])),
            (_mm256_permute2f128_pd::<0x31>(l[0], l[3]), _mm256_permute2f128_pd::<0x20>(l[2], l[5])),
            (_mm256_permute2f128_pd::<0x20>(l[1], l[4]), _mm256_permute2f128_pd::<0x31>(l[2], l[5])),
        ];
        let mut out = [_mm256_setzero_pd(); 6];
        for (k, (t, u)) in pairs.into_iter().enumerate() {
            out[2 * k] = _mm256_unpacklo_pd(t, u);
            out[2 * k + 1] = _mm256_unpackhi_pd(t, u);
        }
        out
    }

    /// The inverse of [`load_nodes`]: store six lane vectors as four
    /// elements' node rows at `p`.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn store_nodes(p: *mut f64, v: [__m256d; 6]) {
        // (t, u) pairs of node k: t = [a, c], u = [b, d].
        let tu: [(__m256d, __m256d); 3] = std::array::from_fn(|k| {
            (_mm256_unpacklo_pd(v[2 * k], v[2 * k + 1]), _mm256_unpackhi_pd(v[2 * k], v[2 * k + 1]))
        });
        let l = [
            _mm256_permute2f128_pd::<0x20>(tu[0].0, tu[1].0),
            _mm256_permute2f128_pd::<0x20>(tu[2].0, tu[0].1),
            _mm256_permute2f128_pd::<0x20>(tu[1].1, tu[2].1),
            _mm256_permute2f128_pd::<0x31>(tu[0].0, tu[1].0),
            _mm256_permute2f128_pd::<0x31>(tu[2].0, tu[0].1),
            _mm256_permute2f128_pd::<0x31>(tu[1].1, tu[2].1),
        ];
        for (k, v) in l.into_iter().enumerate() {
            // SAFETY: the caller guarantees 24 writable doubles at p.
            unsafe { _mm256_storeu_pd(p.add(4 * k), v) };
        }
    }

    /// # Safety
    /// The processor must have AVX2 and the rows the lengths
    /// [`super::forces`] checks.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn forces(i: &Inputs, o: &mut Outputs, from: usize) -> bool {
        let n = i.area.len();
        let (lambda, mu) = i.lame;
        let (lambda, two_mu, t) = (_mm256_set1_pd(lambda), _mm256_set1_pd(2.0 * mu), _mm256_set1_pd(i.thickness));
        let (zero, one, half, two) =
            (_mm256_setzero_pd(), _mm256_set1_pd(1.0), _mm256_set1_pd(0.5), _mm256_set1_pd(2.0));
        let sign_bit = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MIN));
        let neg = |a: __m256d| _mm256_xor_pd(a, sign_bit);
        let (add, sub, mul) = (|a, b| _mm256_add_pd(a, b), |a, b| _mm256_sub_pd(a, b), |a, b| _mm256_mul_pd(a, b));
        let mut bad = _mm256_setzero_pd();
        let mut e = from;
        while e + 4 <= n {
            // SAFETY: elements e..e + 4 exist: 24 doubles of node rows and
            // of gradients from element e, 4 areas.
            let (x, g, ext, area) = unsafe {
                (
                    load_nodes(i.pos.as_ptr().add(3 * e) as *const f64),
                    load_nodes(i.grad.as_ptr().add(e) as *const f64),
                    load_nodes(i.ext.as_ptr().add(3 * e) as *const f64),
                    _mm256_loadu_pd(i.area.as_ptr().add(e)),
                )
            };
            // F = sum_k x_k (x) g_k, summed from zero in k order.
            let (mut f00, mut f01, mut f10, mut f11) = (zero, zero, zero, zero);
            for k in 0..3 {
                let (xk, yk, gx, gy) = (x[2 * k], x[2 * k + 1], g[2 * k], g[2 * k + 1]);
                f00 = add(f00, mul(xk, gx));
                f01 = add(f01, mul(xk, gy));
                f10 = add(f10, mul(yk, gx));
                f11 = add(f11, mul(yk, gy));
            }
            let (cx, sx) = (add(f00, f11), sub(f10, f01));
            let r = _mm256_sqrt_pd(add(mul(cx, cx), mul(sx, sx)));
            let positive = _mm256_cmp_pd::<_CMP_GT_OQ>(r, zero);
            let c = _mm256_blendv_pd(one, _mm256_div_pd(cx, r), positive);
            let s = _mm256_blendv_pd(zero, _mm256_div_pd(sx, r), positive);
            let u00 = add(mul(c, f00), mul(s, f10));
            let u11 = add(mul(neg(s), f01), mul(c, f11));
            let u01 = mul(half, add(add(mul(c, f01), mul(s, f11)), add(mul(neg(s), f00), mul(c, f10))));
            let (exx, eyy, exy) = (sub(u00, one), sub(u11, one), u01);
            let tr = mul(lambda, add(exx, eyy));
            let (sxx, syy, sxy) = (add(tr, mul(two_mu, exx)), add(tr, mul(two_mu, eyy)), mul(two_mu, exy));
            let p00 = sub(mul(c, sxx), mul(s, sxy));
            let p01 = sub(mul(c, sxy), mul(s, syy));
            let p10 = add(mul(s, sxx), mul(c, sxy));
            let p11 = add(mul(s, sxy), mul(c, syy));
            let at = neg(mul(area, t));
            let mut force = [zero; 6];
            for k in 0..3 {
                let (gx, gy) = (g[2 * k], g[2 * k + 1]);
                force[2 * k] = add(ext[2 * k], mul(at, add(mul(p00, gx), mul(p01, gy))));
                force[2 * k + 1] = add(ext[2 * k + 1], mul(at, add(mul(p10, gx), mul(p11, gy))));
            }
            // SAFETY: as for the loads.
            unsafe { store_nodes(o.force.as_mut_ptr().add(3 * e) as *mut f64, force) };
            // Global-frame stress and strain, as cst::element's `rot`.
            let (cc, ss, cs) = (mul(c, c), mul(s, s), mul(c, s));
            let two_cs = mul(two, cs);
            let rot = |a: __m256d, b: __m256d, d: __m256d| {
                [
                    add(sub(mul(cc, a), mul(two_cs, d)), mul(ss, b)),
                    add(add(mul(ss, a), mul(two_cs, d)), mul(cc, b)),
                    add(mul(cs, sub(a, b)), mul(sub(cc, ss), d)),
                ]
            };
            let (st, sn) = (rot(sxx, syy, sxy), rot(exx, eyy, exy));
            let mut lanes = [[0.0f64; 4]; 6];
            for (k, v) in st.into_iter().chain(sn).enumerate() {
                // SAFETY: a local array of four doubles.
                unsafe { _mm256_storeu_pd(lanes[k].as_mut_ptr(), v) };
            }
            for l in 0..4 {
                o.stress[e + l] = [lanes[0][l], lanes[1][l], lanes[2][l]];
                o.strain[e + l] = [lanes[3][l], lanes[4][l], lanes[5][l]];
            }
            let jac = sub(mul(f00, f11), mul(f01, f10));
            bad = _mm256_or_pd(bad, _mm256_cmp_pd::<_CMP_NGT_UQ>(jac, zero));
            e += 4;
        }
        (_mm256_movemask_pd(bad) != 0) | scalar(i, o, e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 run gives the scalar run's forces, stresses and strains bit
    /// for bit, on strained, rotated, inverted and degenerate elements, with
    /// a run length that leaves a scalar tail.
    #[test]
    fn avx2_run_matches_the_scalar_loop() {
        #[cfg(target_arch = "x86_64")]
        {
            if !std::arch::is_x86_feature_detected!("avx2") {
                return;
            }
            let mut rnd = crate::testing::uniform(0x2545_f491_4f6c_dd1du64);
            for n in [1usize, 4, 5, 11, 256] {
                let (mut pos, mut grad, mut area) = (Vec::new(), Vec::new(), Vec::new());
                for e in 0..n {
                    let x0 = [[0.0, 0.0], [0.01 + 0.002 * rnd(), 0.001 * rnd()], [0.003 * rnd(), 0.01 + 0.002 * rnd()]];
                    let (g, a) = cst::reference(x0).expect("a proper triangle");
                    let theta = 6.0 * rnd();
                    let (sn, cs) = f64::sin_cos(theta);
                    let shift = [rnd(), rnd()];
                    for (k, p) in x0.iter().enumerate() {
                        let q = [p[0] * (1.0 + 1e-3 * rnd()), p[1] * (1.0 + 1e-3 * rnd())];
                        let mut y = [cs * q[0] - sn * q[1] + shift[0], sn * q[0] + cs * q[1] + shift[1]];
                        match e % 9 {
                            // Inverted: node 2 across the opposite edge.
                            7 if k == 2 => y = [2.0 * shift[0] - y[0], 2.0 * shift[1] - y[1]],
                            // Degenerate: all nodes at one point (r = 0).
                            8 => y = [0.5, 0.5],
                            _ => {}
                        }
                        pos.push(y);
                    }
                    grad.push(g);
                    area.push(a);
                }
                let ext: Vec<[f64; 2]> =
                    (0..3 * n).map(|j| if j % 4 == 0 { [rnd(), rnd()] } else { [0.0; 2] }).collect();
                let inputs =
                    Inputs { pos: &pos, ext: &ext, grad: &grad, area: &area, lame: (8e9, 8e9), thickness: 0.1 };
                let mut a = (vec![[0.0; 2]; 3 * n], vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
                let mut b = a.clone();
                let bad_a = scalar(&inputs, &mut Outputs { force: &mut a.0, stress: &mut a.1, strain: &mut a.2 }, 0);
                // SAFETY: AVX2 is present (checked above); matching lengths.
                let bad_b = unsafe {
                    avx2::forces(&inputs, &mut Outputs { force: &mut b.0, stress: &mut b.1, strain: &mut b.2 }, 0)
                };
                assert_eq!(bad_a, bad_b, "n = {n}");
                assert_eq!(bad_a, n > 7, "the inverted element is seen (n = {n})");
                let bits2 = |v: &[[f64; 2]]| v.iter().flat_map(|p| p.map(f64::to_bits)).collect::<Vec<_>>();
                let bits3 = |v: &[[f64; 3]]| v.iter().flat_map(|p| p.map(f64::to_bits)).collect::<Vec<_>>();
                assert!(bits2(&a.0) == bits2(&b.0), "forces differ (n = {n})");
                assert!(bits3(&a.1) == bits3(&b.1), "stresses differ (n = {n})");
                assert!(bits3(&a.2) == bits3(&b.2), "strains differ (n = {n})");
            }
        }
    }
}
