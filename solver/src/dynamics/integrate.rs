//! Central differences (seed eqs. 10-11) with boundary conditions.
//!
//! ```text
//! v(t + dt/2) = v(t - dt/2) + (F(t) + F_d(t)) / m * dt
//! x(t + dt)   = x(t) + v(t + dt/2) * dt
//! ```
//!
//! A constrained component takes its prescribed velocity instead (zero for
//! fixed and roller conditions, the platen speed for a velocity boundary);
//! the force it would have felt is the boundary's reaction. The loop also
//! returns the kinetic energy at time t, `sum m |v(t)|^2 / 2` with the
//! central `v(t) = (v(t - dt/2) + v(t + dt/2)) / 2` (so that it sums with
//! the potential energy of x(t) to a conserved total), and the
//! first node whose state is not finite or has moved more than
//! `max_travel` metres, which marks a diverged run.
//!
//! It also returns the step's energy flows, with the central velocity
//! `v(t)` and `dx = v(t) dt` (the trapezoidal work of a force over the
//! step, so that the sums telescope against the potential energy):
//!
//! ```text
//! damped  = - sum_free F_d . v(t) dt          (J, local damping)
//! work_in =   sum_free F_ext . v(t) dt
//!           - sum_constrained (F - F_ext) . v(t) dt   (J, boundaries)
//! ```
//!
//! A constrained component moves at its prescribed velocity whatever
//! acts on it: the boundary supplies the reaction `-(F - F_ext)` to the
//! internal force there, and that reaction's work enters the body. With
//! them the balance `work_in = d(kinetic + potential) + damped` holds
//! step by step up to `O(dt^2)` (the energy balance of the stability suite).

use super::damping::{DampingFrame, local_damping};
use crate::model::Nodes;

/// What one integration pass saw.
#[derive(Debug, Clone, Copy, Default)]
pub struct IntegrateOut {
    /// Kinetic energy at `t`, from the central velocity, J.
    pub kinetic: f64,
    /// Energy dissipated by local damping in this step, J.
    pub damped: f64,
    /// Work done on the body by boundaries and external forces in this
    /// step, J.
    pub work_in: f64,
    /// The first node found non-finite or beyond `max_travel`.
    pub diverged: Option<u32>,
    /// The largest displacement `|x(t + dt) - X|` of any node from its
    /// reference position, m (what the contact stage bounds motion by).
    pub drift: f64,
}

/// One chunk's share of an integration pass.
#[derive(Debug, Clone, Copy, Default)]
pub struct Partial {
    /// Twice the kinetic energy, J.
    pub kinetic: f64,
    pub damped: f64,
    pub work_in: f64,
    /// A node is non-finite or too far.
    pub bad: bool,
    /// The largest squared displacement `|x - X|^2` of the chunk's nodes,
    /// m^2.
    pub max_d2: f64,
}

/// Nodes per parallel task. Fixed, not derived from the thread count, so
/// that the kinetic energy (summed per chunk, then over the chunks in
/// order) is the same bit for bit on any number of threads.
pub const CHUNK: usize = 2048;

/// Chunks below which the pass runs on the calling thread: 10,240 nodes,
/// a model of about 3,400 elements, where one pass takes tens of
/// microseconds and starting parallel work would cost a good part of that.
const PARALLEL_CHUNKS: usize = 5;

/// The rows of one chunk's fields other than position and velocity, all
/// of the chunk's length.
#[derive(Clone, Copy)]
pub(crate) struct Rows<'a> {
    pub mass: &'a [f64],
    pub fixed: &'a [u8],
    pub vel_bc: &'a [[f64; 2]],
    pub force: &'a [[f64; 2]],
    pub ext: &'a [[f64; 2]],
    pub pos0: &'a [[f64; 2]],
}

/// The constants of an integration pass.
#[derive(Clone, Copy)]
pub(crate) struct Consts {
    pub dt: f64,
    /// The interval of the velocity update, s: `dt`, or `dt / 2` for the
    /// first step from rest of a kinetic-damping restart ([`integrate`]).
    pub kick: f64,
    pub alpha: f64,
    pub frame: DampingFrame,
    /// The steps tau of each node's mean velocity, which damping then
    /// measures motion against instead of `frame` ([`integrate`]); 0 for
    /// none.
    pub mean_steps: f64,
    /// `max_travel^2`, m^2.
    pub max2: f64,
}

/// The running sums of a chunk, in lanes: component c of node j adds to
/// lane `2 (j % 2) + c` (the kinetic energy of node j to lane `j % 2`), the
/// lanes of the AVX2 kernel, so that the sums need not be taken one node
/// after the other. The lanes are combined in a fixed order
/// ([`Sums::partial`]): the same bits on any machine and thread count.
#[derive(Clone, Copy, Default)]
struct Sums {
    kinetic: [f64; 2],
    damped: [f64; 4],
    work_in: [f64; 4],
    bad: bool,
    max_d2: f64,
}

impl Sums {
    fn partial(&self, dt: f64) -> Partial {
        let four = |l: [f64; 4]| (l[0] + l[1]) + (l[2] + l[3]);
        Partial {
            kinetic: self.kinetic[0] + self.kinetic[1],
            damped: four(self.damped) * dt,
            work_in: four(self.work_in) * dt,
            bad: self.bad,
            max_d2: self.max_d2,
        }
    }
}

/// Advance node `j` of a chunk: the reference arithmetic, which the SIMD
/// kernel reproduces bit for bit.
#[inline(always)]
fn node(p: &mut [f64; 2], vel: &mut [f64; 2], mean: &mut [[f64; 2]], r: &Rows, j: usize, k: &Consts, s: &mut Sums) {
    let m = r.mass[j];
    let old = *vel;
    let mut v = old;
    let x0 = r.pos0[j];
    let rel = if k.mean_steps > 0.0 { mean[j] } else { k.frame.velocity(x0) };
    let dtm = k.kick / m;
    let lane = 2 * (j % 2);
    for c in 0..2 {
        let f = r.force[j][c];
        if r.fixed[j] & (1 << c) != 0 {
            v[c] = r.vel_bc[j][c];
            s.work_in[lane + c] -= (f - r.ext[j][c]) * (0.5 * (old[c] + v[c]));
        } else {
            let fd = local_damping(f, v[c] - rel[c], k.alpha);
            v[c] += (f + fd) * dtm;
            let central = 0.5 * (old[c] + v[c]);
            s.damped[lane + c] -= fd * central;
            s.work_in[lane + c] += r.ext[j][c] * central;
        }
    }
    if k.mean_steps > 0.0 {
        let u = &mut mean[j];
        u[0] += (v[0] - u[0]) / k.mean_steps;
        u[1] += (v[1] - u[1]) / k.mean_steps;
    }
    p[0] += v[0] * k.dt;
    p[1] += v[1] * k.dt;
    let (cx, cy) = (0.5 * (old[0] + v[0]), 0.5 * (old[1] + v[1]));
    *vel = v;
    s.kinetic[j % 2] += m * (cx * cx + cy * cy);
    let (ux, uy) = (p[0] - x0[0], p[1] - x0[1]);
    let d2 = ux * ux + uy * uy;
    s.bad |= d2.is_nan() | (d2 > k.max2);
    s.max_d2 = s.max_d2.max(d2);
}

/// One chunk, node by node (the reference kernel).
fn chunk_scalar(pos: &mut [[f64; 2]], vel: &mut [[f64; 2]], mean: &mut [[f64; 2]], r: &Rows, k: &Consts) -> Partial {
    let mut s = Sums::default();
    for (j, (p, v)) in pos.iter_mut().zip(vel.iter_mut()).enumerate() {
        node(p, v, mean, r, j, k, &mut s);
    }
    s.partial(k.dt)
}

/// One chunk: with AVX2 where the processor has it (two nodes per 256-bit
/// register, the same operations in the same order, so the same bits), else
/// node by node.
fn chunk(pos: &mut [[f64; 2]], vel: &mut [[f64; 2]], mean: &mut [[f64; 2]], r: &Rows, k: &Consts) -> Partial {
    let n = pos.len();
    assert!(k.mean_steps == 0.0 || mean.len() == n, "a mean velocity per node, or none");
    assert!(
        vel.len() == n
            && r.mass.len() == n
            && r.fixed.len() == n
            && r.vel_bc.len() == n
            && r.force.len() == n
            && r.ext.len() == n
            && r.pos0.len() == n,
        "a chunk's rows have one length"
    );
    #[cfg(target_arch = "x86_64")]
    if crate::simd::avx512() {
        // SAFETY: the processor has AVX-512 F and DQ and AVX2, and every
        // row has the chunk's length (asserted above).
        return unsafe { avx512::chunk(pos, vel, mean, r, k) };
    }
    #[cfg(target_arch = "x86_64")]
    if crate::simd::avx2() {
        // SAFETY: the processor has AVX2, and every row has the chunk's
        // length (asserted above).
        return unsafe { avx2::chunk(pos, vel, mean, r, k) };
    }
    chunk_scalar(pos, vel, mean, r, k)
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    //! [`super::node`] on two nodes at a time: lanes `[x_j, y_j, x_j+1,
    //! y_j+1]`, matching the interleaved `[f64; 2]` rows. Every lane does
    //! exactly the scalar operations (no fused multiply-add, no
    //! reassociation), and the energy sums are kept in the same lanes as
    //! the scalar kernel's [`super::Sums`].
    use std::arch::x86_64::*;

    use super::{Consts, Partial, Rows, Sums, node};

    /// Lane masks of the constrained components of a node pair, by
    /// `fixed[j] & 3 | (fixed[j + 1] & 3) << 2`.
    use crate::simd::LANE_MASKS as MASKS;

    /// # Safety
    /// The processor must have AVX2, and every row of `r` and `vel` must
    /// have the length of `pos`, and `mean` too if `k.mean_steps > 0`.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn chunk(
        pos: &mut [[f64; 2]],
        vel: &mut [[f64; 2]],
        mean: &mut [[f64; 2]],
        r: &Rows,
        k: &Consts,
    ) -> Partial {
        // SAFETY: the caller's duties.
        unsafe { chunk_from(pos, vel, mean, r, k, 0, Lanes::default()) }
    }

    /// The running sums of the vector kernels, in the lanes of
    /// [`super::Sums`]: what a chunk has summed so far.
    #[derive(Clone, Copy)]
    pub(super) struct Lanes {
        pub damped: __m256d,
        pub work_in: __m256d,
        pub kinetic: __m256d,
        pub bad: __m256d,
        pub max_d2: __m256d,
    }

    impl Default for Lanes {
        fn default() -> Lanes {
            // SAFETY: SSE2 is part of x86-64 (a zeroed register).
            let z = unsafe { _mm256_setzero_pd() };
            Lanes { damped: z, work_in: z, kinetic: z, bad: z, max_d2: z }
        }
    }

    /// Nodes `from..` of a chunk (`from` even), after sums `lanes` of
    /// the nodes before.
    ///
    /// # Safety
    /// As [`chunk`].
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn chunk_from(
        pos: &mut [[f64; 2]],
        vel: &mut [[f64; 2]],
        mean: &mut [[f64; 2]],
        r: &Rows,
        k: &Consts,
        from: usize,
        lanes: Lanes,
    ) -> Partial {
        let n = pos.len();
        debug_assert!(from.is_multiple_of(2));
        let by_mean = k.mean_steps > 0.0;
        let (mp, tau) = (mean.as_mut_ptr() as *mut f64, _mm256_set1_pd(k.mean_steps));
        let mut s = Sums::default();
        let (pp, vp) = (pos.as_mut_ptr() as *mut f64, vel.as_mut_ptr() as *mut f64);
        let (fp, ep, x0p, bcp) = (
            r.force.as_ptr() as *const f64,
            r.ext.as_ptr() as *const f64,
            r.pos0.as_ptr() as *const f64,
            r.vel_bc.as_ptr() as *const f64,
        );
        let dt = _mm256_set1_pd(k.dt);
        let kick = _mm256_set1_pd(k.kick);
        let neg_alpha = _mm256_set1_pd(-k.alpha);
        let (half, one, zero) = (_mm256_set1_pd(0.5), _mm256_set1_pd(1.0), _mm256_setzero_pd());
        let abs = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX));
        let sign_bit = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MIN));
        let fr = k.frame;
        let (fa, fb) = (_mm256_setr_pd(fr.x0, fr.y0, fr.x0, fr.y0), _mm256_setr_pd(fr.xx, fr.yy, fr.xx, fr.yy));
        let max2 = _mm256_set1_pd(k.max2);
        let Lanes { mut damped, mut work_in, mut kinetic, mut bad, mut max_d2 } = lanes;
        for q in from / 2..n / 2 {
            let j = 2 * q;
            let o = 2 * j;
            // SAFETY (all loads and stores): j + 1 < n, so lanes o..o + 4
            // lie inside every row.
            let (old, f, x0, e) = unsafe {
                (
                    _mm256_loadu_pd(vp.add(o)),
                    _mm256_loadu_pd(fp.add(o)),
                    _mm256_loadu_pd(x0p.add(o)),
                    _mm256_loadu_pd(ep.add(o)),
                )
            };
            let m2 = _mm256_permute4x64_pd::<0b01_01_00_00>(_mm256_castpd128_pd256(unsafe {
                _mm_loadu_pd(r.mass.as_ptr().add(j))
            }));
            let bits = (r.fixed[j] & 3) as usize | ((r.fixed[j + 1] & 3) as usize) << 2;
            let mask = unsafe { _mm256_loadu_pd(MASKS[bits].as_ptr() as *const f64) };
            // Damping against the frame's velocity, x0 + xx X (per lane),
            // or against the node's mean velocity.
            let rel = if by_mean {
                // SAFETY: mean has the chunk's length (the caller's duty).
                unsafe { _mm256_loadu_pd(mp.add(o)) }
            } else {
                _mm256_add_pd(fa, _mm256_mul_pd(fb, x0))
            };
            let dv = _mm256_sub_pd(old, rel);
            let sign = _mm256_sub_pd(
                _mm256_and_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(dv, zero), one),
                _mm256_and_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(dv, zero), one),
            );
            let fd = _mm256_mul_pd(_mm256_mul_pd(neg_alpha, _mm256_and_pd(f, abs)), sign);
            let dtm = _mm256_div_pd(kick, m2);
            let free = _mm256_add_pd(old, _mm256_mul_pd(_mm256_add_pd(f, fd), dtm));
            let v = if bits == 0 { free } else { _mm256_blendv_pd(free, unsafe { _mm256_loadu_pd(bcp.add(o)) }, mask) };
            let central = _mm256_mul_pd(half, _mm256_add_pd(old, v));
            // Free lanes: damped -= fd c, work_in += ext c; constrained:
            // work_in -= (f - ext) c, which is work_in + (-(f - ext) c).
            let dterm = _mm256_andnot_pd(mask, _mm256_mul_pd(fd, central));
            let wfix = _mm256_xor_pd(_mm256_mul_pd(_mm256_sub_pd(f, e), central), sign_bit);
            let wterm = _mm256_blendv_pd(_mm256_mul_pd(e, central), wfix, mask);
            if by_mean {
                let u = _mm256_add_pd(rel, _mm256_div_pd(_mm256_sub_pd(v, rel), tau));
                // SAFETY: as for the load of rel.
                unsafe { _mm256_storeu_pd(mp.add(o), u) };
            }
            let p = _mm256_add_pd(unsafe { _mm256_loadu_pd(pp.add(o)) }, _mm256_mul_pd(v, dt));
            unsafe {
                _mm256_storeu_pd(pp.add(o), p);
                _mm256_storeu_pd(vp.add(o), v);
            }
            // m (cx^2 + cy^2) per node, in lanes 0 and 2.
            let c2 = _mm256_mul_pd(central, central);
            let kin = _mm256_mul_pd(m2, _mm256_hadd_pd(c2, c2));
            let u = _mm256_sub_pd(p, x0);
            let u2 = _mm256_mul_pd(u, u);
            let d2 = _mm256_hadd_pd(u2, u2);
            bad = _mm256_or_pd(
                bad,
                _mm256_or_pd(_mm256_cmp_pd::<_CMP_UNORD_Q>(d2, d2), _mm256_cmp_pd::<_CMP_GT_OQ>(d2, max2)),
            );
            max_d2 = _mm256_max_pd(max_d2, d2);
            damped = _mm256_sub_pd(damped, dterm);
            work_in = _mm256_add_pd(work_in, wterm);
            kinetic = _mm256_add_pd(kinetic, kin);
        }
        let mut ke = [0.0f64; 4];
        let mut md = [0.0f64; 4];
        // SAFETY: local arrays of four doubles.
        unsafe {
            _mm256_storeu_pd(md.as_mut_ptr(), max_d2);
            _mm256_storeu_pd(s.damped.as_mut_ptr(), damped);
            _mm256_storeu_pd(s.work_in.as_mut_ptr(), work_in);
            _mm256_storeu_pd(ke.as_mut_ptr(), kinetic);
        }
        s.kinetic = [ke[0], ke[2]];
        s.bad |= _mm256_movemask_pd(bad) != 0;
        s.max_d2 = md[0].max(md[2]);
        if n % 2 == 1 {
            node(&mut pos[n - 1], &mut vel[n - 1], mean, r, n - 1, k, &mut s);
        }
        s.partial(k.dt)
    }
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    //! [`super::node`] on four nodes at a time: lanes `[x_j, y_j, ...,
    //! x_j+3, y_j+3]`. Every lane does the scalar operations, and the
    //! sums are taken in the AVX2 kernel's lanes and order: the lower half
    //! of each register (nodes j, j + 1) is added before the upper half
    //! (nodes j + 2, j + 3), as the AVX2 kernel's two iterations would. The
    //! last one to three nodes are left to the AVX2 kernel, which goes on
    //! from these sums.
    use std::arch::x86_64::*;

    use super::avx2::{Lanes, chunk_from};
    use super::{Consts, Partial, Rows};

    /// The lower and upper four lanes of `v`.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn halves(v: __m512d) -> (__m256d, __m256d) {
        (_mm512_castpd512_pd256(v), _mm512_extractf64x4_pd::<1>(v))
    }

    /// # Safety
    /// The processor must have AVX-512 F and DQ and AVX2, and every row of
    /// `r` and `vel` must have the length of `pos`, and `mean` too if
    /// `k.mean_steps > 0`.
    #[target_feature(enable = "avx512f,avx512dq,avx2")]
    pub(super) unsafe fn chunk(
        pos: &mut [[f64; 2]],
        vel: &mut [[f64; 2]],
        mean: &mut [[f64; 2]],
        r: &Rows,
        k: &Consts,
    ) -> Partial {
        let n = pos.len();
        let by_mean = k.mean_steps > 0.0;
        let (mp, tau) = (mean.as_mut_ptr() as *mut f64, _mm512_set1_pd(k.mean_steps));
        let (pp, vp) = (pos.as_mut_ptr() as *mut f64, vel.as_mut_ptr() as *mut f64);
        let (fp, ep, x0p, bcp) = (
            r.force.as_ptr() as *const f64,
            r.ext.as_ptr() as *const f64,
            r.pos0.as_ptr() as *const f64,
            r.vel_bc.as_ptr() as *const f64,
        );
        let dt = _mm512_set1_pd(k.dt);
        let kick = _mm512_set1_pd(k.kick);
        let neg_alpha = _mm512_set1_pd(-k.alpha);
        let (half, one, zero) = (_mm512_set1_pd(0.5), _mm512_set1_pd(1.0), _mm512_setzero_pd());
        let sign_bit = _mm512_castsi512_pd(_mm512_set1_epi64(i64::MIN));
        let fr = k.frame;
        let fa = _mm512_setr_pd(fr.x0, fr.y0, fr.x0, fr.y0, fr.x0, fr.y0, fr.x0, fr.y0);
        let fb = _mm512_setr_pd(fr.xx, fr.yy, fr.xx, fr.yy, fr.xx, fr.yy, fr.xx, fr.yy);
        let max2 = _mm512_set1_pd(k.max2);
        // Each node's mass in both of its lanes.
        let pairs = _mm512_setr_epi64(0, 0, 1, 1, 2, 2, 3, 3);
        let mut s = Lanes::default();
        let mut bad: __mmask8 = 0;
        let add = |a: __m256d, (lo, hi): (__m256d, __m256d)| _mm256_add_pd(_mm256_add_pd(a, lo), hi);
        for q in 0..n / 4 {
            let j = 4 * q;
            let o = 2 * j;
            // SAFETY (all loads and stores): j + 3 < n, so lanes o..o + 8
            // lie inside every row.
            let (old, f, x0, e, m4) = unsafe {
                (
                    _mm512_loadu_pd(vp.add(o)),
                    _mm512_loadu_pd(fp.add(o)),
                    _mm512_loadu_pd(x0p.add(o)),
                    _mm512_loadu_pd(ep.add(o)),
                    _mm512_permutexvar_pd(pairs, _mm512_castpd256_pd512(_mm256_loadu_pd(r.mass.as_ptr().add(j)))),
                )
            };
            let fixed = |i: usize| r.fixed[j + i] & 3;
            let mask: __mmask8 = fixed(0) | fixed(1) << 2 | fixed(2) << 4 | fixed(3) << 6;
            let rel = if by_mean {
                // SAFETY: mean has the chunk's length (the caller's duty).
                unsafe { _mm512_loadu_pd(mp.add(o)) }
            } else {
                _mm512_add_pd(fa, _mm512_mul_pd(fb, x0))
            };
            let dv = _mm512_sub_pd(old, rel);
            let sign = _mm512_sub_pd(
                _mm512_maskz_mov_pd(_mm512_cmp_pd_mask::<_CMP_GT_OQ>(dv, zero), one),
                _mm512_maskz_mov_pd(_mm512_cmp_pd_mask::<_CMP_LT_OQ>(dv, zero), one),
            );
            let fd = _mm512_mul_pd(_mm512_mul_pd(neg_alpha, _mm512_abs_pd(f)), sign);
            let dtm = _mm512_div_pd(kick, m4);
            let free = _mm512_add_pd(old, _mm512_mul_pd(_mm512_add_pd(f, fd), dtm));
            // SAFETY: as above (a masked load reads only the lanes of mask).
            let v = if mask == 0 { free } else { unsafe { _mm512_mask_loadu_pd(free, mask, bcp.add(o)) } };
            let central = _mm512_mul_pd(half, _mm512_add_pd(old, v));
            let dterm = _mm512_maskz_mov_pd(!mask, _mm512_mul_pd(fd, central));
            let wfix = _mm512_xor_pd(_mm512_mul_pd(_mm512_sub_pd(f, e), central), sign_bit);
            let wterm = _mm512_mask_blend_pd(mask, _mm512_mul_pd(e, central), wfix);
            if by_mean {
                let u = _mm512_add_pd(rel, _mm512_div_pd(_mm512_sub_pd(v, rel), tau));
                // SAFETY: as for the load of rel.
                unsafe { _mm512_storeu_pd(mp.add(o), u) };
            }
            let p = _mm512_add_pd(unsafe { _mm512_loadu_pd(pp.add(o)) }, _mm512_mul_pd(v, dt));
            unsafe {
                _mm512_storeu_pd(pp.add(o), p);
                _mm512_storeu_pd(vp.add(o), v);
            }
            // m (cx^2 + cy^2) per node, in its x lane (the y lane too).
            let c2 = _mm512_mul_pd(central, central);
            let kin = _mm512_mul_pd(m4, _mm512_add_pd(c2, _mm512_permute_pd::<0b0101_0101>(c2)));
            let u = _mm512_sub_pd(p, x0);
            let u2 = _mm512_mul_pd(u, u);
            let d2 = _mm512_add_pd(u2, _mm512_permute_pd::<0b0101_0101>(u2));
            bad |= _mm512_cmp_pd_mask::<_CMP_UNORD_Q>(d2, d2) | _mm512_cmp_pd_mask::<_CMP_GT_OQ>(d2, max2);
            let (lo, hi) = halves(d2);
            s.max_d2 = _mm256_max_pd(_mm256_max_pd(s.max_d2, lo), hi);
            let (dlo, dhi) = halves(dterm);
            s.damped = _mm256_sub_pd(_mm256_sub_pd(s.damped, dlo), dhi);
            s.work_in = add(s.work_in, halves(wterm));
            s.kinetic = add(s.kinetic, halves(kin));
        }
        if bad != 0 {
            s.bad = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
        }
        // SAFETY: the caller's duties; the nodes from 4 (n / 4) on.
        unsafe { chunk_from(pos, vel, mean, r, k, 4 * (n / 4), s) }
    }
}

/// Advance every node by one step, in parallel over fixed chunks of nodes;
/// `partials` holds one [`Partial`] per chunk
/// (`nodes.len().div_ceil(CHUNK)` of them).
///
/// Local damping measures each node's motion against `frame`, or, with
/// `mean_steps = tau > 0`, against the node's own mean velocity `mean`
/// (one per node), a moving average over about tau steps updated here
/// after the velocity:
///
/// ```text
/// u <- u + (v(t + dt/2) - u) / tau          (m/s)
/// ```
///
/// Near a flaw the quasi-static motion departs steadily from any frame
/// of the intact specimen; against such a frame the relative velocity
/// hardly changes sign there, and the damping becomes a drag that carries
/// part of the load (`docs/results.md`, "The paper's cases"). Against the node's own
/// mean motion only the departures from it are damped. As with a moving
/// frame, the damping then opposes the motion relative to the mean, not
/// the velocity itself, so its work may have either sign in a step; the
/// energy balance counts it as it is.
///
/// `kick` is the interval the velocity is advanced over, s: `dt` in every
/// step but the first from rest after a kinetic-damping restart, which
/// takes `dt / 2`: velocities zeroed at time t make `v(t) = 0`, and the
/// central-difference start from rest is `v(t + dt/2) = a(t) dt / 2`.
/// A full kick instead starts the motion from `v(t - dt/2) = 0`, which is
/// a start half a step earlier, at a displacement up to
/// `1 / sqrt(1 - (omega dt / 2)^2)` times the one at t for a mode of
/// frequency omega: 2.3 times for a mode at 0.9 of the stable step. With
/// every node near its limit (nodal masses) repeated restarts then pumped
/// the highest modes up until the springs broke.
#[allow(clippy::too_many_arguments)]
pub fn integrate(
    nodes: &mut Nodes,
    dt: f64,
    kick: f64,
    alpha: f64,
    frame: &DampingFrame,
    mean_steps: f64,
    mean: &mut [[f64; 2]],
    max_travel: f64,
    partials: &mut [Partial],
) -> IntegrateOut {
    use rayon::iter::Either;
    use rayon::prelude::*;
    let max2 = max_travel * max_travel;
    let (mass, fixed, vel_bc, force, ext, pos0) =
        (&nodes.mass, &nodes.fixed, &nodes.vel_bc, &nodes.force, &nodes.ext, &nodes.pos0);
    assert_eq!(partials.len(), nodes.pos.len().div_ceil(CHUNK), "one partial per chunk of nodes");
    let by_mean = mean_steps > 0.0;
    assert!(!by_mean || mean.len() == nodes.pos.len(), "a mean velocity per node");
    let consts = Consts { dt, kick, alpha, frame: *frame, mean_steps, max2 };
    let kernel = |chunk_index: usize, pos: &mut [[f64; 2]], vel: &mut [[f64; 2]], mean: &mut [[f64; 2]]| {
        // The chunk's own rows of every field, all of one length.
        let rows = chunk_index * CHUNK..chunk_index * CHUNK + pos.len();
        let r = Rows {
            mass: &mass[rows.clone()],
            fixed: &fixed[rows.clone()],
            vel_bc: &vel_bc[rows.clone()],
            force: &force[rows.clone()],
            ext: &ext[rows.clone()],
            pos0: &pos0[rows],
        };
        chunk(pos, vel, mean, &r, &consts)
    };
    if partials.len() < PARALLEL_CHUNKS || rayon::current_num_threads() == 1 {
        // Few chunks or one thread: no parallel work to start; the chunks
        // in order, so the same sums.
        let chunks = nodes.pos.chunks_mut(CHUNK).zip(nodes.vel.chunks_mut(CHUNK));
        let mut means = mean.chunks_mut(CHUNK);
        for (chunk, ((pos, vel), part)) in chunks.zip(partials.iter_mut()).enumerate() {
            let m = if by_mean { means.next().expect("a mean per node") } else { &mut [] };
            *part = kernel(chunk, pos, vel, m);
        }
    } else {
        // A chunk of mean velocities per chunk of nodes, or none.
        let means = if by_mean {
            Either::Left(mean.par_chunks_mut(CHUNK).map(Some))
        } else {
            Either::Right((0..partials.len()).into_par_iter().map(|_| None))
        };
        (nodes.pos.par_chunks_mut(CHUNK), nodes.vel.par_chunks_mut(CHUNK), means, partials.par_iter_mut())
            .into_par_iter()
            .enumerate()
            .for_each(|(chunk, (pos, vel, mean, part))| *part = kernel(chunk, pos, vel, mean.unwrap_or(&mut [])));
    }
    let kinetic: f64 = partials.iter().map(|p| p.kinetic).sum();
    let damped: f64 = partials.iter().map(|p| p.damped).sum();
    let work_in: f64 = partials.iter().map(|p| p.work_in).sum();
    let diverged = partials
        .iter()
        .any(|p| p.bad)
        .then(|| {
            nodes.pos.iter().zip(&nodes.pos0).position(|(p, p0)| {
                let d2 = (p[0] - p0[0]).powi(2) + (p[1] - p0[1]).powi(2);
                d2.is_nan() || d2 > max2
            })
        })
        .flatten()
        .map(|i| i as u32);
    let drift = partials.iter().fold(0.0f64, |m, p| m.max(p.max_d2)).sqrt();
    IntegrateOut { kinetic: 0.5 * kinetic, damped, work_in, diverged, drift }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 and AVX-512 kernels give the scalar kernel's positions, velocities and
    /// sums bit for bit: free, constrained and loaded nodes mixed, an odd
    /// chunk length (the scalar tail), a moving damping frame, and nodes at
    /// rest relative to it (where the damping's sign is zero).
    #[test]
    fn vector_chunks_match_the_scalar_kernel() {
        #[cfg(target_arch = "x86_64")]
        {
            if !std::arch::is_x86_feature_detected!("avx2") {
                return;
            }
            let avx512 =
                std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("avx512dq");
            let mut rnd = crate::testing::uniform(0x9e37_79b9_7f4a_7c15u64);
            for n in [1usize, 2, 3, 4, 5, 6, 7, 2048, 2047, 2046, 2045] {
                let frame = DampingFrame { x0: 1e-4, xx: -2e-3, y0: -3e-4, yy: 5e-3 };
                let pos0: Vec<[f64; 2]> = (0..n).map(|_| [rnd(), rnd()]).collect();
                let pos: Vec<[f64; 2]> = pos0.iter().map(|p| [p[0] + 1e-6 * rnd(), p[1] + 1e-6 * rnd()]).collect();
                let mut vel: Vec<[f64; 2]> = (0..n).map(|_| [1e-3 * rnd(), 1e-3 * rnd()]).collect();
                for j in (0..n).step_by(5) {
                    vel[j] = frame.velocity(pos0[j]);
                }
                let force: Vec<[f64; 2]> = (0..n).map(|_| [rnd(), rnd()]).collect();
                let ext: Vec<[f64; 2]> = (0..n).map(|j| if j % 3 == 0 { [rnd(), rnd()] } else { [0.0; 2] }).collect();
                let mass: Vec<f64> = (0..n).map(|_| 1.0 + rnd()).collect();
                let fixed: Vec<u8> = (0..n).map(|j| [0, 0, 1, 2, 3, 0, 0][j % 7]).collect();
                let vel_bc: Vec<[f64; 2]> = (0..n).map(|_| [rnd(), rnd()]).collect();
                let r = Rows { mass: &mass, fixed: &fixed, vel_bc: &vel_bc, force: &force, ext: &ext, pos0: &pos0 };
                // The node's own mean velocity: the frame's, near it, or
                // the node's own (zero relative velocity).
                let mean0: Vec<[f64; 2]> = (0..n)
                    .map(|j| match j % 3 {
                        0 => vel[j],
                        1 => frame.velocity(pos0[j]),
                        _ => [1e-3 * rnd(), 1e-3 * rnd()],
                    })
                    .collect();
                let bits = |v: &[[f64; 2]]| v.iter().flat_map(|p| [p[0].to_bits(), p[1].to_bits()]).collect::<Vec<_>>();
                // The half kick of a kinetic-damping restart too.
                for (mean_steps, kick) in [(0.0, 1e-3), (1000.0, 1e-3), (0.0, 5e-4)] {
                    let k = Consts { dt: 1e-3, kick, alpha: 0.8, frame, mean_steps, max2: 0.25 };
                    let (mut p1, mut v1, mut m1) = (pos.clone(), vel.clone(), mean0.clone());
                    let (mut p2, mut v2, mut m2) = (pos.clone(), vel.clone(), mean0.clone());
                    let a = chunk_scalar(&mut p1, &mut v1, &mut m1, &r, &k);
                    // SAFETY: AVX2 is present (checked above); equal lengths.
                    let b = unsafe { avx2::chunk(&mut p2, &mut v2, &mut m2, &r, &k) };
                    let sums = |p: &Partial| [p.kinetic.to_bits(), p.damped.to_bits(), p.work_in.to_bits()];
                    let same = |p2: &[[f64; 2]], v2: &[[f64; 2]], m2: &[[f64; 2]], b: &Partial, kernel: &str| {
                        let at = format!("{kernel}, n = {n}, tau {mean_steps}");
                        assert!(bits(&p1) == bits(p2), "positions differ ({at})");
                        assert!(bits(&v1) == bits(v2), "velocities differ ({at})");
                        assert!(bits(&m1) == bits(m2), "mean velocities differ ({at})");
                        assert_eq!(sums(&a), sums(b), "sums differ ({at})");
                        assert_eq!(a.bad, b.bad, "{at}");
                    };
                    same(&p2, &v2, &m2, &b, "AVX2");
                    assert_eq!(bits(&m1) == bits(&mean0), mean_steps == 0.0, "the means move only when used");
                    if avx512 {
                        let (mut p3, mut v3, mut m3) = (pos.clone(), vel.clone(), mean0.clone());
                        // SAFETY: AVX-512 F and DQ are present (checked
                        // above); equal lengths.
                        let c = unsafe { avx512::chunk(&mut p3, &mut v3, &mut m3, &r, &k) };
                        same(&p3, &v3, &m3, &c, "AVX-512");
                    }
                }
                let k = Consts { dt: 1e-3, kick: 1e-3, alpha: 0.8, frame, mean_steps: 0.0, max2: 0.25 };
                // A node beyond the travel limit, and a non-finite one, are
                // seen by both.
                for poison in [[10.0, 0.0], [f64::NAN, 0.0]] {
                    let mut p3 = pos.clone();
                    p3[n / 2] = poison;
                    let (mut p4, mut v3, mut v4) = (p3.clone(), vel.clone(), vel.clone());
                    assert!(chunk_scalar(&mut p3, &mut v3, &mut [], &r, &k).bad);
                    // SAFETY: as above.
                    assert!(unsafe { avx2::chunk(&mut p4, &mut v4, &mut [], &r, &k) }.bad);
                    if avx512 {
                        let (mut p5, mut v5) = (p3.clone(), vel.clone());
                        p5[n / 2] = poison;
                        // SAFETY: as above.
                        assert!(unsafe { avx512::chunk(&mut p5, &mut v5, &mut [], &r, &k) }.bad);
                    }
                }
            }
        }
    }
}
