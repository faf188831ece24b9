//! Which vector instructions the hot kernels may use, decided once per
//! process at run time.
//!
//! The kernels keep a scalar reference version and, on x86-64, an AVX2
//! version that performs the same IEEE operations in the same order (no
//! fused multiply-add, no reassociation), so a run gives the same bits with
//! or without it. `FDEM_SIMD=off` in the environment forces the scalar
//! kernels (to compare the two, or to rule the vector path out).

use std::sync::OnceLock;

/// Whether the AVX2 kernels are used: the processor has AVX2 and
/// `FDEM_SIMD` is not `off`.
#[inline]
pub fn avx2() -> bool {
    static USE: OnceLock<bool> = OnceLock::new();
    *USE.get_or_init(|| {
        let allowed = std::env::var("FDEM_SIMD").map(|v| v != "off").unwrap_or(true);
        #[cfg(target_arch = "x86_64")]
        let has = std::arch::is_x86_feature_detected!("avx2");
        #[cfg(not(target_arch = "x86_64"))]
        let has = false;
        allowed && has
    })
}

/// Lane masks of a 256-bit register of four doubles: entry m has lane l
/// all ones where bit l of m is set, zero elsewhere (for blends and
/// masking by a 4-bit pattern).
pub(crate) const LANE_MASKS: [[u64; 4]; 16] = {
    let mut m = [[0u64; 4]; 16];
    let mut i = 0;
    while i < 16 {
        let mut l = 0;
        while l < 4 {
            if i & (1 << l) != 0 {
                m[i][l] = u64::MAX;
            }
            l += 1;
        }
        i += 1;
    }
    m
};

/// Positions of the nodes `idx` as lane vectors `(x, y)`.
///
/// # Safety
/// Every index must be below `pos.len()` (as [f64; 2] rows at `pp`).
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn gather(pp: *const f64, idx: [u32; 4]) -> (std::arch::x86_64::__m256d, std::arch::x86_64::__m256d) {
    use std::arch::x86_64::*;
    // SAFETY: the caller's bounds.
    let p: [__m128d; 4] = std::array::from_fn(|l| unsafe { _mm_loadu_pd(pp.add(2 * idx[l] as usize)) });
    let v02 = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(p[0]), p[2]);
    let v13 = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(p[1]), p[3]);
    (_mm256_unpacklo_pd(v02, v13), _mm256_unpackhi_pd(v02, v13))
}
