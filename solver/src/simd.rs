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
