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
//! through [`super::cst::element`]'s operations at once, eight with
//! AVX-512, lane by lane the same IEEE operations in the same order, so
//! the bits are the same.
//!
//! The stresses and strains are what the step leaves for output (history
//! energies, frames, checkpoints); nothing in a step reads them. A run
//! with [`Outputs::fields`] false leaves them as they were and skips their
//! rotation to the global frame: the forces are the same bits either way.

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
    /// Whether the stresses and strains are written (false: left as they
    /// were).
    pub fields: bool,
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
    if crate::simd::avx512() {
        // SAFETY: the processor has AVX-512 F and DQ and AVX2; the lengths
        // are checked above.
        return unsafe { avx512::forces(i, o) };
    }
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
        if o.fields {
            o.stress[e] = r.stress;
            o.strain[e] = r.strain;
        }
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
    pub(super) unsafe fn load_nodes(p: *const f64) -> [__m256d; 6] {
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
    pub(super) unsafe fn store_nodes(p: *mut f64, v: [__m256d; 6]) {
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
            if o.fields {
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
            }
            let jac = sub(mul(f00, f11), mul(f01, f10));
            bad = _mm256_or_pd(bad, _mm256_cmp_pd::<_CMP_NGT_UQ>(jac, zero));
            e += 4;
        }
        (_mm256_movemask_pd(bad) != 0) | scalar(i, o, e)
    }
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    //! Eight elements at once: the AVX2 kernel's operations on registers
    //! of eight lanes, element l in lane l. The node rows go in and out
    //! through the AVX2 kernel's transposes, four elements per half.
    use std::arch::x86_64::*;

    use super::avx2::{load_nodes, store_nodes};
    use super::{Inputs, Outputs};

    /// Lane vectors of elements 0..4 and 4..8 as one register each.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn join(lo: [__m256d; 6], hi: [__m256d; 6]) -> [__m512d; 6] {
        std::array::from_fn(|k| _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(lo[k]), hi[k]))
    }

    /// Three lane vectors `(a, b, c)` of eight elements as their rows
    /// `[a_l, b_l, c_l]`, l = 0..8, stored at `p` (24 doubles).
    ///
    /// # Safety
    /// 24 writable doubles at `p`.
    #[inline]
    #[target_feature(enable = "avx512f")]
    unsafe fn store_rows(p: *mut f64, a: __m512d, b: __m512d, c: __m512d) {
        // Output register r takes lane i from a or b first (index + 8 is
        // b), then the c lanes are put in (index + 8 is c); 0 marks a
        // lane the second step fills.
        const AB: [[i64; 8]; 3] = [[0, 8, 0, 1, 9, 0, 2, 10], [0, 3, 11, 0, 4, 12, 0, 5], [13, 0, 6, 14, 0, 7, 15, 0]];
        const C: [[i64; 8]; 3] = [[0, 1, 8, 3, 4, 9, 6, 7], [10, 1, 2, 11, 4, 5, 12, 7], [0, 13, 2, 3, 14, 5, 6, 15]];
        for r in 0..3 {
            // SAFETY: eight i64 in each table row.
            let (ab_index, c_index) =
                unsafe { (_mm512_loadu_epi64(AB[r].as_ptr()), _mm512_loadu_epi64(C[r].as_ptr())) };
            let ab = _mm512_permutex2var_pd(a, ab_index, b);
            let row = _mm512_permutex2var_pd(ab, c_index, c);
            // SAFETY: the caller's 24 doubles.
            unsafe { _mm512_storeu_pd(p.add(8 * r), row) };
        }
    }

    /// # Safety
    /// The processor must have AVX-512 F and DQ and AVX2, and the rows the
    /// lengths [`super::forces`] checks.
    #[target_feature(enable = "avx512f,avx512dq,avx2")]
    pub(super) unsafe fn forces(i: &Inputs, o: &mut Outputs) -> bool {
        let n = i.area.len();
        let (lambda, mu) = i.lame;
        let (lambda, two_mu, t) = (_mm512_set1_pd(lambda), _mm512_set1_pd(2.0 * mu), _mm512_set1_pd(i.thickness));
        let (zero, one, half, two) =
            (_mm512_setzero_pd(), _mm512_set1_pd(1.0), _mm512_set1_pd(0.5), _mm512_set1_pd(2.0));
        let sign_bit = _mm512_castsi512_pd(_mm512_set1_epi64(i64::MIN));
        let neg = |a: __m512d| _mm512_xor_pd(a, sign_bit);
        let (add, sub, mul) = (|a, b| _mm512_add_pd(a, b), |a, b| _mm512_sub_pd(a, b), |a, b| _mm512_mul_pd(a, b));
        let mut bad: __mmask8 = 0;
        let mut e = 0;
        while e + 8 <= n {
            // SAFETY: elements e..e + 8 exist: 48 doubles of node rows and
            // of gradients from element e, 8 areas.
            let (x, g, ext, area) = unsafe {
                let nodes = |p: *const [f64; 2], at: usize| {
                    join(load_nodes(p.add(at) as *const f64), load_nodes(p.add(at + 12) as *const f64))
                };
                let grad = i.grad.as_ptr().add(e) as *const f64;
                (
                    nodes(i.pos.as_ptr(), 3 * e),
                    join(load_nodes(grad), load_nodes(grad.add(24))),
                    nodes(i.ext.as_ptr(), 3 * e),
                    _mm512_loadu_pd(i.area.as_ptr().add(e)),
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
            let r = _mm512_sqrt_pd(add(mul(cx, cx), mul(sx, sx)));
            let positive = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(r, zero);
            let c = _mm512_mask_blend_pd(positive, one, _mm512_div_pd(cx, r));
            let s = _mm512_mask_blend_pd(positive, zero, _mm512_div_pd(sx, r));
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
            let lo = force.map(|v| _mm512_castpd512_pd256(v));
            let hi = force.map(|v| _mm512_extractf64x4_pd::<1>(v));
            // SAFETY: as for the loads.
            unsafe {
                let f = o.force.as_mut_ptr().add(3 * e) as *mut f64;
                store_nodes(f, lo);
                store_nodes(f.add(24), hi);
            }
            if o.fields {
                // Global-frame stress and strain, as cst::element's `rot`.
                let (cc, ss, cs) = (mul(c, c), mul(s, s), mul(c, s));
                let two_cs = mul(two, cs);
                let rot = |a: __m512d, b: __m512d, d: __m512d| {
                    [
                        add(sub(mul(cc, a), mul(two_cs, d)), mul(ss, b)),
                        add(add(mul(ss, a), mul(two_cs, d)), mul(cc, b)),
                        add(mul(cs, sub(a, b)), mul(sub(cc, ss), d)),
                    ]
                };
                let (st, sn) = (rot(sxx, syy, sxy), rot(exx, eyy, exy));
                // SAFETY: elements e..e + 8 have stress and strain rows.
                unsafe {
                    store_rows(o.stress.as_mut_ptr().add(e) as *mut f64, st[0], st[1], st[2]);
                    store_rows(o.strain.as_mut_ptr().add(e) as *mut f64, sn[0], sn[1], sn[2]);
                }
            }
            let jac = sub(mul(f00, f11), mul(f01, f10));
            bad |= _mm512_cmp_pd_mask::<_CMP_NGT_UQ>(jac, zero);
            e += 8;
        }
        // SAFETY: the caller's duties; elements e.. are left.
        (bad != 0) | unsafe { super::avx2::forces(i, o, e) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 and AVX-512 runs give the scalar run's forces, stresses and
    /// strains bit for bit, on strained, rotated, inverted and degenerate
    /// elements, with run lengths that leave AVX2 and scalar tails; a run
    /// without the fields gives the same forces and leaves the stresses and
    /// strains alone.
    #[test]
    fn vector_runs_match_the_scalar_loop() {
        #[cfg(target_arch = "x86_64")]
        {
            if !std::arch::is_x86_feature_detected!("avx2") {
                return;
            }
            let mut rnd = crate::testing::uniform(0x2545_f491_4f6c_dd1du64);
            for n in [1usize, 4, 5, 8, 9, 11, 12, 13, 16, 23, 256] {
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
                let bits2 = |v: &[[f64; 2]]| v.iter().flat_map(|p| p.map(f64::to_bits)).collect::<Vec<_>>();
                let bits3 = |v: &[[f64; 3]]| v.iter().flat_map(|p| p.map(f64::to_bits)).collect::<Vec<_>>();
                let mut a = (vec![[0.0; 2]; 3 * n], vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
                type Rows = (Vec<[f64; 2]>, Vec<[f64; 3]>, Vec<[f64; 3]>);
                fn out(a: &mut Rows, fields: bool) -> Outputs<'_> {
                    Outputs { force: &mut a.0, stress: &mut a.1, strain: &mut a.2, fields }
                }
                let bad_a = scalar(&inputs, &mut out(&mut a, true), 0);
                assert_eq!(bad_a, n > 7, "the inverted element is seen (n = {n})");
                let avx512 =
                    std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("avx512dq");
                // Each kernel with and without the fields; without, the
                // stresses and strains keep what was there (a marker).
                for fields in [true, false] {
                    let marker = vec![[-7.5; 3]; n];
                    let mut runs = Vec::new();
                    let mut b = (vec![[0.0; 2]; 3 * n], marker.clone(), marker.clone());
                    runs.push(("scalar", scalar(&inputs, &mut out(&mut b, fields), 0), b));
                    let mut b = (vec![[0.0; 2]; 3 * n], marker.clone(), marker.clone());
                    // SAFETY: AVX2 is present (checked above); matching lengths.
                    runs.push(("AVX2", unsafe { avx2::forces(&inputs, &mut out(&mut b, fields), 0) }, b));
                    if avx512 {
                        let mut b = (vec![[0.0; 2]; 3 * n], marker.clone(), marker.clone());
                        // SAFETY: AVX-512 F and DQ and AVX2 are present;
                        // matching lengths.
                        runs.push(("AVX-512", unsafe { avx512::forces(&inputs, &mut out(&mut b, fields)) }, b));
                    }
                    for (kernel, bad, b) in runs {
                        let at = format!("{kernel}, n = {n}, fields {fields}");
                        assert_eq!(bad_a, bad, "{at}");
                        assert!(bits2(&a.0) == bits2(&b.0), "forces differ ({at})");
                        let (stress, strain) = if fields { (&a.1, &a.2) } else { (&marker, &marker) };
                        assert!(bits3(stress) == bits3(&b.1), "stresses differ ({at})");
                        assert!(bits3(strain) == bits3(&b.2), "strains differ ({at})");
                    }
                }
            }
        }
    }
}
