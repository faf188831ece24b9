//! The spring loop of [`super::spring`] four interfaces at a time with
//! AVX2: lane l holds interface `i + l`. Every lane does the scalar loop's
//! operations in its order (no fused multiply-add, no reassociation), and
//! the forces are added to the nodes interface by interface, end by end, as
//! the scalar loop adds them, so the result is the same bit for bit. Ends
//! that are not intact are masked out (no force, stored forces zero), as
//! the scalar loop skips them; a block of four in which any end breaks this
//! step, or (softening law) reaches its envelope, goes through the scalar
//! loop instead (breaks are rare). Under the softening law an interface
//! with an end that has softened and not yet broken goes through the
//! scalar loop alone, in its place in the order, and the block's other
//! lanes through the vector code. An interface of an unbreakable zone
//! that is beyond its envelope sends its block through the scalar loop,
//! which keeps it elastic. With [`Rows::store`] false, under the brittle
//! law, the vector blocks compute the end forces without storing them.

use std::arch::x86_64::*;

use super::Break;
use super::force_law::Fracture;
use super::rows::{ALL_OWNED, Rows, Sink};
use super::spring_scalar::{one_interface, run_rows_range};
use crate::model::SpringState;
use crate::simd::LANE_MASKS as LANES;
use crate::simd::gather;

/// Entry m: the even bits 0, 2, 4, 6 of m as bits 0 to 3.
const EVEN_BITS: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut m = 0;
    while m < 256 {
        t[m] = ((m & 1) | (m >> 1 & 2) | (m >> 2 & 4) | (m >> 3 & 8)) as u8;
        m += 1;
    }
    t
};

const _: () = assert!(SpringState::Intact as u8 == 0 && size_of::<[SpringState; 2]>() == 2);

/// Lane vectors `(k0, k1)` of four interfaces as their `[f64; 2]` rows
/// (8 doubles at `out`).
///
/// # Safety
/// 8 writable doubles at `out`.
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn store_pairs(out: *mut f64, k0: __m256d, k1: __m256d) {
    let (lo, hi) = (_mm256_unpacklo_pd(k0, k1), _mm256_unpackhi_pd(k0, k1));
    // SAFETY: the caller's bounds.
    unsafe {
        _mm256_storeu_pd(out, _mm256_permute2f128_pd::<0x20>(lo, hi));
        _mm256_storeu_pd(out.add(4), _mm256_permute2f128_pd::<0x31>(lo, hi));
    }
}

/// # Safety
/// The processor must have AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn run<S: Sink>(
    rows: &mut Rows,
    pos: &[[f64; 2]],
    kn: f64,
    ks: f64,
    fracture: Option<&Fracture>,
    sink: &mut S,
    breaks: &mut Vec<Break>,
) {
    let n = rows.len();
    assert!(
        rows.b.len() == n
            && rows.length.len() == n
            && rows.state.len() == n
            && rows.normal.len() == n
            && rows.shear.len() == n,
        "interface rows of one length"
    );
    let nodes = pos.len();
    let soft = fracture.is_some_and(|f| f.softening.is_some());
    // (The softening law reads the stored forces of its next step.)
    let store = rows.store || soft;
    assert!(
        !soft || (rows.softening.len() == n && rows.soft.len() == n),
        "a softening law's memory for every interface"
    );
    let pp = pos.as_ptr() as *const f64;
    let (kn_v, ks_v) = (_mm256_set1_pd(kn), _mm256_set1_pd(ks));
    let one = _mm256_set1_pd(1.0);
    let zero = _mm256_setzero_pd();
    let abs = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX));
    let sign_bit = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MIN));
    // Envelope::new(T, C, mu, 0.5 t L): T (0.5 t) L and C (0.5 t) L.
    let env = fracture.map(|fr| {
        (
            _mm256_set1_pd(fr.tensile_strength),
            _mm256_set1_pd(fr.cohesion),
            _mm256_set1_pd(fr.friction),
            _mm256_set1_pd(0.5 * fr.thickness),
        )
    });
    // Whether every node index of the rows is in `pos` (checked once here;
    // a block is checked on its own only if not).
    let all_in_bounds = (rows.a.iter().chain(rows.b).flatten().fold(0u32, |m, &v| m.max(v)) as usize) < nodes;
    let mut i = 0;
    while i + 4 <= n {
        let (a, b) = (&rows.a[i..i + 4], &rows.b[i..i + 4]);
        // Bit l of live[k]: end k of interface i + l is intact
        // ([`SpringState::Intact`] is the byte 0).
        let mut live = {
            // SAFETY: rows i..i + 4 of `state`: eight bytes, one per end.
            let bytes = unsafe { std::ptr::read_unaligned(rows.state.as_ptr().add(i) as *const i64) };
            let zero_bytes = _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_cvtsi64_si128(bytes), _mm_setzero_si128())) as usize;
            [EVEN_BITS[zero_bytes & 0xff] as usize, EVEN_BITS[(zero_bytes >> 1) & 0x7f] as usize]
        };
        if live == [0, 0] {
            // Broken through: no force, as the scalar loop.
            rows.normal[i..i + 4].fill([0.0; 2]);
            rows.shear[i..i + 4].fill([0.0; 2]);
            i += 4;
            continue;
        }
        let in_bounds = all_in_bounds || a.iter().chain(b).all(|e| (e[0] as usize) < nodes && (e[1] as usize) < nodes);
        // Bit l: interface i + l has a softening end (damaged, not yet
        // broken), which follows its law in the scalar loop, in its place
        // in the order; the vector lanes leave it out.
        let mut soft_lanes = 0usize;
        if soft {
            for l in 0..4 {
                soft_lanes |= usize::from(rows.soft[i + l] != 0) << l;
            }
            live = live.map(|m| m & !soft_lanes);
        }
        if !in_bounds || live == [0, 0] {
            run_rows_range(i..i + 4, rows, pos, kn, ks, fracture, sink, breaks);
            i += 4;
            continue;
        }
        // SAFETY: entries of a table of 16.
        let mask = live.map(|m| unsafe { _mm256_loadu_pd(LANES[m].as_ptr() as *const f64) });
        let col = |s: &[[u32; 2]], k: usize| [s[0][k], s[1][k], s[2][k], s[3][k]];
        // SAFETY: every index is below `nodes` (checked above).
        let (xa0, xa1, xb0, xb1) =
            unsafe { (gather(pp, col(a, 0)), gather(pp, col(a, 1)), gather(pp, col(b, 0)), gather(pp, col(b, 1))) };
        let (add, sub, mul) = (
            |p: __m256d, q: __m256d| _mm256_add_pd(p, q),
            |p: __m256d, q: __m256d| _mm256_sub_pd(p, q),
            |p: __m256d, q: __m256d| _mm256_mul_pd(p, q),
        );
        let tx = add(sub(xa1.0, xa0.0), sub(xb1.0, xb0.0));
        let ty = add(sub(xa1.1, xa0.1), sub(xb1.1, xb0.1));
        let inv = _mm256_div_pd(one, _mm256_sqrt_pd(add(mul(tx, tx), mul(ty, ty))));
        let (tx, ty) = (mul(tx, inv), mul(ty, inv));
        let (nx, ny) = (ty, _mm256_xor_pd(tx, sign_bit));
        let mut fnor = [zero; 2];
        let mut fsh = [zero; 2];
        for (k, (xa, xb)) in [(xa0, xb0), (xa1, xb1)].into_iter().enumerate() {
            let (dx, dy) = (sub(xb.0, xa.0), sub(xb.1, xa.1));
            fnor[k] = mul(kn_v, add(mul(dx, nx), mul(dy, ny)));
            fsh[k] = mul(ks_v, add(mul(dx, tx), mul(dy, ty)));
        }
        if let Some((t, c, mu, half_t)) = env {
            // SAFETY: rows i..i + 4 exist.
            let area = mul(half_t, unsafe { _mm256_loadu_pd(rows.length.as_ptr().add(i)) });
            let (tension, cohesion) = (mul(t, area), mul(c, area));
            let mut breaks_here = zero;
            for k in 0..2 {
                let limit = add(cohesion, mul(_mm256_max_pd(_mm256_xor_pd(fnor[k], sign_bit), zero), mu));
                let out = _mm256_or_pd(
                    _mm256_cmp_pd::<_CMP_GT_OQ>(fnor[k], tension),
                    _mm256_cmp_pd::<_CMP_GT_OQ>(_mm256_and_pd(fsh[k], abs), limit),
                );
                breaks_here = _mm256_or_pd(breaks_here, _mm256_and_pd(out, mask[k]));
            }
            if _mm256_movemask_pd(breaks_here) != 0 {
                run_rows_range(i..i + 4, rows, pos, kn, ks, fracture, sink, breaks);
                i += 4;
                continue;
            }
        }
        if store {
            // Stored forces: zero (+0.0, as the scalar loop) at ends not
            // intact.
            let (n0, n1) = (_mm256_and_pd(fnor[0], mask[0]), _mm256_and_pd(fnor[1], mask[1]));
            let (s0, s1) = (_mm256_and_pd(fsh[0], mask[0]), _mm256_and_pd(fsh[1], mask[1]));
            // The softening lanes keep their stored forces for the scalar
            // loop (which reads them as the forces before a break).
            // (Copied only where there is one: built every block, the
            // copy's narrow stores read back wide stall the loop.)
            let kept: Option<[[[f64; 2]; 2]; 4]> =
                (soft_lanes != 0).then(|| std::array::from_fn(|l| [rows.normal[i + l], rows.shear[i + l]]));
            // SAFETY: rows i..i + 4 of normal and shear: 8 doubles each.
            unsafe {
                store_pairs(rows.normal.as_mut_ptr().add(i) as *mut f64, n0, n1);
                store_pairs(rows.shear.as_mut_ptr().add(i) as *mut f64, s0, s1);
            }
            if let Some(kept) = kept {
                for l in (0..4).filter(|l| soft_lanes & (1 << l) != 0) {
                    [rows.normal[i + l], rows.shear[i + l]] = kept[l];
                }
            }
        }
        // The end forces fn n + fs tau, then added in interface order.
        let mut f = [[[0.0f64; 4]; 2]; 2];
        for k in 0..2 {
            let fx = add(mul(fnor[k], nx), mul(fsh[k], tx));
            let fy = add(mul(fnor[k], ny), mul(fsh[k], ty));
            // SAFETY: local arrays of four doubles.
            unsafe {
                _mm256_storeu_pd(f[k][0].as_mut_ptr(), fx);
                _mm256_storeu_pd(f[k][1].as_mut_ptr(), fy);
            }
        }
        let owned = sink.block_owned(rows.first + i);
        for l in 0..4 {
            if soft_lanes & (1 << l) != 0 {
                one_interface(i + l, rows, pos, kn, ks, fracture, sink, breaks);
                continue;
            }
            for k in 0..2 {
                if live[k] & (1 << l) != 0 {
                    let end = [f[k][0][l], f[k][1][l]];
                    let (na, nb) = (a[l][k] as usize, b[l][k] as usize);
                    if owned == ALL_OWNED {
                        sink.add_owned(na, end);
                        sink.sub_owned(nb, end);
                    } else {
                        let bit = 4 * l + 2 * k;
                        if owned & (1 << bit) != 0 {
                            sink.add_owned(na, end);
                        } else {
                            sink.keep(na, end);
                        }
                        if owned & (2 << bit) != 0 {
                            sink.sub_owned(nb, end);
                        } else {
                            sink.keep(nb, [-end[0], -end[1]]);
                        }
                    }
                }
            }
        }
        i += 4;
    }
    run_rows_range(i..n, rows, pos, kn, ks, fracture, sink, breaks);
}
