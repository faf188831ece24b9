//! Which vector instructions the hot kernels may use, decided once per
//! process at run time.
//!
//! The kernels keep a scalar reference version and, on x86-64, vector
//! versions (AVX2, four doubles a register; AVX-512, eight) that perform
//! the same IEEE operations in the same order in every lane (no fused
//! multiply-add, no reassociation, sums kept in the AVX2 kernels' lanes),
//! so a run gives the same bits on any of them. `FDEM_SIMD` in the
//! environment picks a narrower set: `off` forces the scalar kernels,
//! `avx2` the AVX2 ones (to compare them, or to rule a vector path out),
//! `avx512` (as unset) the widest the processor has. The programs refuse
//! any other value ([`check_setting`]).

use std::sync::OnceLock;

/// The values `FDEM_SIMD` may take, narrowest first.
pub const SETTINGS: [&str; 3] = ["off", "avx2", "avx512"];

/// The widest instruction set `FDEM_SIMD` allows: 0 scalar, 1 AVX2,
/// 2 AVX-512 (its default).
fn allowed() -> u8 {
    static LEVEL: OnceLock<u8> = OnceLock::new();
    *LEVEL.get_or_init(|| match std::env::var("FDEM_SIMD").as_deref() {
        Ok("off") => 0,
        Ok("avx2") => 1,
        _ => 2,
    })
}

/// An error naming `FDEM_SIMD`'s value when it is set to none of
/// [`SETTINGS`] (the kernels would then take the widest set, as unset):
/// for a program to refuse it rather than run with a setting it was not
/// asked for.
pub fn check_setting() -> Result<(), String> {
    let Some(v) = std::env::var_os("FDEM_SIMD") else { return Ok(()) };
    match v.to_str() {
        Some(s) if SETTINGS.contains(&s) => Ok(()),
        _ => Err(format!(
            "FDEM_SIMD={:?} is not one of {} (or unset, for the widest the processor has)",
            v.to_string_lossy(),
            SETTINGS.join(", ")
        )),
    }
}

/// Whether the AVX2 kernels are used: the processor has AVX2 and
/// `FDEM_SIMD` is not `off`.
#[inline]
pub fn avx2() -> bool {
    static USE: OnceLock<bool> = OnceLock::new();
    *USE.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        let has = std::arch::is_x86_feature_detected!("avx2");
        #[cfg(not(target_arch = "x86_64"))]
        let has = false;
        allowed() >= 1 && has
    })
}

/// Whether the AVX-512 kernels are used where a stage has them: the
/// processor has AVX-512 F and DQ (and AVX2), and `FDEM_SIMD` is neither
/// `off` nor `avx2`.
#[inline]
pub fn avx512() -> bool {
    static USE: OnceLock<bool> = OnceLock::new();
    *USE.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        let has = std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("avx512dq");
        #[cfg(not(target_arch = "x86_64"))]
        let has = false;
        allowed() >= 2 && has && avx2()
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
