//! Bonded interface springs (seed eq. 6, fig. 1).
//!
//! An interface joins edge `a0 a1` of one element with the coincident edge
//! `b0 b1` of its neighbour. In the current configuration its unit tangent
//! and normal are
//!
//! ```text
//! tau = normalise((x_a1 - x_a0) + (x_b1 - x_b0))
//! n   = (tau_y, -tau_x)          (outward from element a, towards b)
//! ```
//!
//! and at each end k the relative displacement `d = x_bk - x_ak` (m) of the
//! two coincident nodes splits into `dn = d.n` and `ds = d.tau`. The end
//! spring carries
//!
//! ```text
//! Fn = kn dn        (N, tension positive: dn > 0 opens the interface)
//! Fs = ks ds        (N)
//! ```
//!
//! and pulls the nodes together: `+(Fn n + Fs tau)` on `a_k`, the opposite
//! on `b_k` (the seed's `F = -K dd` as the restoring force on `b_k`): equal
//! and opposite, so momentum is conserved. A rigid motion keeps the node
//! pairs coincident and gives no force. Springs that are not intact carry
//! no spring force.
//!
//! With `fracture` given, each intact end spring is then checked against
//! its Mohr-Coulomb envelope ([`super::mohr_coulomb`], area `t L / 2`); one
//! that breaks carries only what the criterion leaves it this step, turns
//! into [`SpringState::Tension`] or [`SpringState::Shear`] for good, and is
//! reported in `breaks`.

use super::Break;
use super::mohr_coulomb::{Envelope, Outcome, check};
use crate::model::{Interfaces, SpringState};
use crate::ownership::{Kept, NONE, RangeWriter, SharedForce, add_kept, claim};

/// Strengths for breaking: tensile strength and cohesion in Pa, friction
/// coefficient, thickness in m.
#[derive(Debug, Clone, Copy)]
pub struct Fracture {
    pub tensile_strength: f64,
    pub cohesion: f64,
    pub friction: f64,
    pub thickness: f64,
}

/// What one interface's springs did this step.
#[derive(Debug, Clone, Copy, Default)]
struct Ends {
    /// Force on the side-a node of each end, N (its opposite acts on the
    /// side-b node).
    force: [[f64; 2]; 2],
    /// Bit k set: end k broke this step.
    broke: u8,
    /// Normal and shear force of each end just before it broke, N.
    before: [[f64; 2]; 2],
}

/// The current unit normal and tangent of an interface, and the spring
/// forces `[Fn, Fs]` its two ends would carry if intact, N.
#[inline(always)]
fn trial_forces(a: [u32; 2], b: [u32; 2], pos: &[[f64; 2]], kn: f64, ks: f64) -> ([f64; 2], [f64; 2], [[f64; 2]; 2]) {
    let [a0, a1] = a;
    let [b0, b1] = b;
    let (xa0, xa1, xb0, xb1) = (pos[a0 as usize], pos[a1 as usize], pos[b0 as usize], pos[b1 as usize]);
    let tx = (xa1[0] - xa0[0]) + (xb1[0] - xb0[0]);
    let ty = (xa1[1] - xa0[1]) + (xb1[1] - xb0[1]);
    let inv = 1.0 / (tx * tx + ty * ty).sqrt();
    let (tx, ty) = (tx * inv, ty * inv);
    let (nx, ny) = (ty, -tx);
    let mut trial = [[0.0; 2]; 2];
    for (k, (xa, xb)) in [(xa0, xb0), (xa1, xb1)].into_iter().enumerate() {
        let (dx, dy) = (xb[0] - xa[0], xb[1] - xa[1]);
        trial[k] = [kn * (dx * nx + dy * ny), ks * (dx * tx + dy * ty)];
    }
    ([nx, ny], [tx, ty], trial)
}

/// Both end springs of interface `i`: their forces, breaking, and the
/// stored `normal`, `shear` and `state`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn interface_ends(
    a: [u32; 2],
    b: [u32; 2],
    length: f64,
    state: &mut [SpringState; 2],
    normal: &mut [f64; 2],
    shear: &mut [f64; 2],
    pos: &[[f64; 2]],
    kn: f64,
    ks: f64,
    fracture: Option<&Fracture>,
) -> Ends {
    let mut out = Ends::default();
    if !state[0].is_intact() && !state[1].is_intact() {
        *normal = [0.0; 2];
        *shear = [0.0; 2];
        return out;
    }
    let ([nx, ny], [tx, ty], trial) = trial_forces(a, b, pos, kn, ks);
    for k in 0..2 {
        if state[k] != SpringState::Intact {
            normal[k] = 0.0;
            shear[k] = 0.0;
            continue;
        }
        let [mut fnor, mut fsh] = trial[k];
        if let Some(fr) = fracture {
            let env = Envelope::new(fr.tensile_strength, fr.cohesion, fr.friction, 0.5 * fr.thickness * length);
            if let Outcome::Breaks { mode, normal, shear } = check(&env, fnor, fsh) {
                state[k] = mode;
                out.broke |= 1 << k;
                out.before[k] = [fnor, fsh];
                fnor = normal;
                fsh = shear;
            }
        }
        out.force[k] = [fnor * nx + fsh * tx, fnor * ny + fsh * ty];
        normal[k] = fnor;
        shear[k] = fsh;
    }
    out
}

/// The record of end `k` of interface `i` breaking (step, time, position
/// and platen load are the caller's).
fn record(i: usize, k: usize, mode: SpringState, before: [f64; 2]) -> Break {
    Break {
        step: 0,
        time: 0.0,
        interface: i as u32,
        end: k as u8,
        mode,
        pos: [0.0; 2],
        normal: before[0],
        shear: before[1],
        platen_load: f64::NAN,
    }
}

/// The rows of a run of consecutive interfaces, `first..first + a.len()`.
pub(super) struct Rows<'a> {
    pub first: usize,
    pub a: &'a [[u32; 2]],
    pub b: &'a [[u32; 2]],
    pub length: &'a [f64],
    pub state: &'a mut [[SpringState; 2]],
    pub normal: &'a mut [[f64; 2]],
    pub shear: &'a mut [[f64; 2]],
}

impl<'a> Rows<'a> {
    /// Every interface.
    fn all(ifs: &'a mut Interfaces) -> Rows<'a> {
        Rows {
            first: 0,
            a: &ifs.a,
            b: &ifs.b,
            length: &ifs.length,
            state: &mut ifs.state,
            normal: &mut ifs.normal,
            shear: &mut ifs.shear,
        }
    }

    pub fn len(&self) -> usize {
        self.a.len()
    }
}

/// Where the end forces go: node `n` takes `+f` (the side-a node of an end)
/// or `-f` (the side-b node).
pub(super) trait Sink {
    fn add(&mut self, n: usize, f: [f64; 2]);
    fn sub(&mut self, n: usize, f: [f64; 2]);

    /// Which of the nodes that interfaces `first..first + 4` (global
    /// indices, `first` a multiple of 4) act on may be written straight
    /// away, with [`Sink::add_owned`] and [`Sink::sub_owned`]: bit
    /// `4 l + 2 k` for the side-a node of end k of interface `first + l`,
    /// the next bit for its side-b node ([`ALL_OWNED`]: every one).
    fn block_owned(&self, first: usize) -> u16;

    /// [`Sink::add`] for a node that [`Sink::block_owned`] said is owned.
    fn add_owned(&mut self, n: usize, f: [f64; 2]);
    fn sub_owned(&mut self, n: usize, f: [f64; 2]);

    /// [`Sink::add`] for a node that [`Sink::block_owned`] said is not
    /// owned: kept for after the pass.
    fn keep(&mut self, n: usize, f: [f64; 2]);
}

/// [`Sink::block_owned`] of a block whose nodes are all owned.
pub(super) const ALL_OWNED: u16 = u16::MAX;

/// Straight into the force array.
struct Direct<'a>(&'a mut [[f64; 2]]);

impl Sink for Direct<'_> {
    #[inline(always)]
    fn add(&mut self, n: usize, f: [f64; 2]) {
        let x = &mut self.0[n];
        x[0] += f[0];
        x[1] += f[1];
    }

    #[inline(always)]
    fn sub(&mut self, n: usize, f: [f64; 2]) {
        let x = &mut self.0[n];
        x[0] -= f[0];
        x[1] -= f[1];
    }

    #[inline(always)]
    fn block_owned(&self, _first: usize) -> u16 {
        ALL_OWNED
    }

    #[inline(always)]
    fn keep(&mut self, n: usize, f: [f64; 2]) {
        self.add(n, f);
    }

    #[inline(always)]
    fn add_owned(&mut self, n: usize, f: [f64; 2]) {
        self.add(n, f);
    }

    #[inline(always)]
    fn sub_owned(&mut self, n: usize, f: [f64; 2]) {
        self.sub(n, f);
    }
}

/// Add the forces of all intact springs to `force`, and store each end
/// spring's normal and shear force in `ifs.normal`, `ifs.shear`. With
/// `fracture`, break the springs outside their envelope and append a
/// [`Break`] for each (step, time and platen load left for the caller).
/// Interfaces are visited in order, so the sum is deterministic. The step
/// itself runs the parallel [`SpringStage`], which gives the same result
/// bit for bit.
pub fn add_spring_forces(
    ifs: &mut Interfaces,
    pos: &[[f64; 2]],
    kn: f64,
    ks: f64,
    fracture: Option<&Fracture>,
    force: &mut [[f64; 2]],
    breaks: &mut Vec<Break>,
) {
    run_rows(&mut Rows::all(ifs), pos, kn, ks, fracture, &mut Direct(force), breaks);
}

/// The interfaces of `rows` in order, with AVX2 where the processor has it
/// (the same bits).
fn run_rows<S: Sink>(
    rows: &mut Rows,
    pos: &[[f64; 2]],
    kn: f64,
    ks: f64,
    fracture: Option<&Fracture>,
    sink: &mut S,
    breaks: &mut Vec<Break>,
) {
    #[cfg(target_arch = "x86_64")]
    if crate::simd::avx2() {
        // SAFETY: the processor has AVX2.
        unsafe { super::spring_avx2::run(rows, pos, kn, ks, fracture, sink, breaks) };
        return;
    }
    let all = 0..rows.len();
    run_rows_range(all, rows, pos, kn, ks, fracture, sink, breaks);
}

/// Rows `range` of `rows`, one interface at a time (the reference loop).
#[allow(clippy::too_many_arguments)]
pub(super) fn run_rows_range<S: Sink>(
    range: std::ops::Range<usize>,
    rows: &mut Rows,
    pos: &[[f64; 2]],
    kn: f64,
    ks: f64,
    fracture: Option<&Fracture>,
    sink: &mut S,
    breaks: &mut Vec<Break>,
) {
    for j in range {
        one_interface(j, rows, pos, kn, ks, fracture, sink, breaks);
    }
}

/// Row `j` of `rows`: its end forces, breaking, and the forces added to its
/// four nodes (side a then side b, end 0 then end 1).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn one_interface<S: Sink>(
    j: usize,
    rows: &mut Rows,
    pos: &[[f64; 2]],
    kn: f64,
    ks: f64,
    fracture: Option<&Fracture>,
    sink: &mut S,
    breaks: &mut Vec<Break>,
) {
    let (a, b) = (rows.a[j], rows.b[j]);
    let (state, normal, shear) = (&mut rows.state[j], &mut rows.normal[j], &mut rows.shear[j]);
    let e = interface_ends(a, b, rows.length[j], state, normal, shear, pos, kn, ks, fracture);
    for k in 0..2 {
        if e.broke & (1 << k) != 0 {
            breaks.push(record(rows.first + j, k, state[k], e.before[k]));
        }
        if state[k].is_intact() || e.broke & (1 << k) != 0 {
            sink.add(a[k] as usize, e.force[k]);
            sink.sub(b[k] as usize, e.force[k]);
        }
    }
}

/// Interfaces per range of the parallel stage. Fixed, not derived from the
/// thread count, so that which range owns a node, and with it every sum,
/// is the same on any number of threads.
const RANGE: usize = 2048;

/// The spring stage of a step, in parallel and bit-identical to
/// [`add_spring_forces`] for any number of threads.
///
/// The interfaces are cut into fixed ranges of 2,048, and each node is
/// owned by the first range whose interfaces act on it. Ranges run in
/// parallel; each adds its end forces straight into the nodes it owns (no
/// other range writes them then) and keeps those on nodes owned by an
/// earlier range. After the parallel pass the kept forces are added range
/// by range, in interface order. Every node therefore sums its forces in
/// interface order, as the serial loop does: first its owner's, then each
/// later range's. In a mesh numbered along a space-filling curve most
/// interfaces of a range act only on nodes it owns; what is kept is the
/// range's boundary with earlier ones.
#[derive(Debug, Clone, Default)]
pub struct SpringStage {
    /// Per node: the first range whose interfaces act on it ([`NONE`]:
    /// none).
    owner: Vec<u32>,
    /// Per range: this step's end forces on nodes of earlier ranges, in
    /// order (capacity for all of them, so a step does not allocate).
    deferred: Vec<Vec<Kept>>,
    /// Per range: this step's breaks.
    breaks: Vec<Vec<Break>>,
    /// Per block of four interfaces (`4 b..4 b + 4`): which of the nodes
    /// it acts on its range owns ([`Sink::block_owned`]), so that it may
    /// write them without looking each one up.
    owned_block: Vec<u16>,
}

/// A range's sink: straight into its own nodes, kept for the others; in
/// the blocks of four, which is which read off the block's mask rather
/// than looked up node by node.
struct Owned<'a> {
    w: RangeWriter<'a>,
    owned_block: &'a [u16],
}

impl Sink for Owned<'_> {
    #[inline(always)]
    fn add(&mut self, n: usize, f: [f64; 2]) {
        self.w.add(n, f);
    }

    #[inline(always)]
    fn sub(&mut self, n: usize, f: [f64; 2]) {
        self.w.sub(n, f);
    }

    #[inline(always)]
    fn block_owned(&self, first: usize) -> u16 {
        self.owned_block.get(first / 4).copied().unwrap_or(0)
    }

    #[inline(always)]
    fn keep(&mut self, n: usize, f: [f64; 2]) {
        self.w.kept.push((n as u32, f));
    }

    #[inline(always)]
    fn add_owned(&mut self, n: usize, f: [f64; 2]) {
        self.w.add_owned(n, f);
    }

    #[inline(always)]
    fn sub_owned(&mut self, n: usize, f: [f64; 2]) {
        self.w.sub_owned(n, f);
    }
}

impl SpringStage {
    /// For the interfaces of a model with `nodes` exploded nodes.
    pub fn new(ifs: &Interfaces, nodes: usize) -> SpringStage {
        let ranges = ifs.len().div_ceil(RANGE);
        let mut owner = vec![NONE; nodes];
        let mut kept = vec![0usize; ranges];
        for i in 0..ifs.len() {
            let r = (i / RANGE) as u32;
            for k in 0..2 {
                for n in [ifs.a[i][k], ifs.b[i][k]] {
                    if claim(&mut owner, n, r) != r {
                        kept[r as usize] += 1;
                    }
                }
            }
        }
        let owned_block = (0..ifs.len() / 4)
            .map(|blk| {
                let r = (4 * blk / RANGE) as u32;
                let mut mask = 0u16;
                for l in 0..4 {
                    let i = 4 * blk + l;
                    for k in 0..2 {
                        let bit = 4 * l + 2 * k;
                        mask |= u16::from(owner[ifs.a[i][k] as usize] == r) << bit;
                        mask |= u16::from(owner[ifs.b[i][k] as usize] == r) << (bit + 1);
                    }
                }
                mask
            })
            .collect();
        SpringStage {
            owner,
            deferred: kept.iter().map(|&c| Vec::with_capacity(c)).collect(),
            breaks: vec![Vec::new(); ranges],
            owned_block,
        }
    }

    /// The share of end forces kept for after the parallel pass.
    #[cfg(test)]
    fn kept_share(&self) -> f64 {
        let kept: usize = self.deferred.iter().map(|d| d.capacity()).sum();
        kept as f64 / (4 * RANGE * self.deferred.len()).max(1) as f64
    }

    /// [`add_spring_forces`], in parallel.
    #[allow(clippy::too_many_arguments)]
    pub fn run(
        &mut self,
        ifs: &mut Interfaces,
        pos: &[[f64; 2]],
        kn: f64,
        ks: f64,
        fracture: Option<&Fracture>,
        force: &mut [[f64; 2]],
        breaks: &mut Vec<Break>,
    ) {
        use rayon::prelude::*;
        if ifs.len() < 2 * RANGE || rayon::current_num_threads() == 1 {
            // Too few (a model under about 2,700 elements), or one thread:
            // the serial loop, the same bits.
            add_spring_forces(ifs, pos, kn, ks, fracture, force, breaks);
            return;
        }
        assert_eq!(self.owner.len(), force.len(), "the stage was made for this model");
        assert_eq!(self.deferred.len(), ifs.len().div_ceil(RANGE), "the stage was made for these interfaces");
        let shared = SharedForce::new(force);
        let (owner, owned_block) = (&self.owner, &self.owned_block);
        (
            ifs.a.par_chunks(RANGE),
            ifs.b.par_chunks(RANGE),
            ifs.length.par_chunks(RANGE),
            ifs.state.par_chunks_mut(RANGE),
            ifs.normal.par_chunks_mut(RANGE),
            ifs.shear.par_chunks_mut(RANGE),
            self.deferred.par_iter_mut(),
            self.breaks.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(r, (a, b, length, state, normal, shear, deferred, brk))| {
                deferred.clear();
                brk.clear();
                let mut rows = Rows { first: r * RANGE, a, b, length, state, normal, shear };
                let w = RangeWriter { force: shared, owner, range: r as u32, kept: deferred };
                let mut sink = Owned { w, owned_block };
                run_rows(&mut rows, pos, kn, ks, fracture, &mut sink, brk);
            });
        add_kept(force, &self.deferred);
        for b in &self.breaks {
            breaks.extend_from_slice(b);
        }
    }
}

/// Elastic energy `(Fn^2/kn + Fs^2/ks) / 2` stored in the intact springs, J.
pub fn spring_energy(ifs: &Interfaces, kn: f64, ks: f64) -> f64 {
    let mut e = 0.0;
    for i in 0..ifs.len() {
        for k in 0..2 {
            if ifs.state[i][k].is_intact() {
                e += 0.5 * (ifs.normal[i][k].powi(2) / kn + ifs.shear[i][k].powi(2) / ks);
            }
        }
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::explode::explode;
    use crate::mesh::generate::structured;

    /// The parallel stage gives the serial loop's forces, states, stored
    /// forces and break records bit for bit, on a jumbled mesh where many
    /// springs break in both modes; and again with every interface's two
    /// sides swapped, so that the forces kept for after the parallel pass
    /// are on the other side's nodes (those that take `-f`).
    #[test]
    fn parallel_stage_matches_the_serial_loop() {
        let model = explode(&structured(0.1, 0.1, 50, 50));
        let mut rnd = crate::testing::uniform(0x2545_f491_4f6c_dd1du64);
        let pos: Vec<[f64; 2]> = model.nodes.pos0.iter().map(|p| [p[0] + 5e-8 * rnd(), p[1] + 5e-8 * rnd()]).collect();
        let fr = Fracture { tensile_strength: 2e4, cohesion: 1e5, friction: 0.2, thickness: 0.1 };
        for swapped in [false, true] {
            let mut ifs = model.interfaces.clone();
            if swapped {
                std::mem::swap(&mut ifs.a, &mut ifs.b);
            }
            let (mut s_ifs, mut p_ifs) = (ifs.clone(), ifs.clone());
            let n = model.nodes.len();
            let (mut s_force, mut p_force) = (vec![[0.5, -0.25]; n], vec![[0.5, -0.25]; n]);
            let (mut s_breaks, mut p_breaks) = (Vec::new(), Vec::new());
            let mut stage = SpringStage::new(&ifs, n);
            assert!(ifs.len() >= 2 * RANGE, "the parallel path runs");
            let share = stage.kept_share();
            assert!(share > 0.0 && share < 0.2, "kept for after the parallel pass: {share}");
            let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().expect("a pool");
            for _ in 0..2 {
                add_spring_forces(&mut s_ifs, &pos, 1e11, 1e11, Some(&fr), &mut s_force, &mut s_breaks);
                pool.install(|| stage.run(&mut p_ifs, &pos, 1e11, 1e11, Some(&fr), &mut p_force, &mut p_breaks));
            }
            let tension = s_breaks.iter().filter(|b| b.mode == SpringState::Tension).count();
            assert!(tension > 10 && s_breaks.len() - tension > 10, "both modes: {tension} of {}", s_breaks.len());
            let bits = |v: &[[f64; 2]]| v.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect::<Vec<_>>();
            assert!(bits(&s_force) == bits(&p_force), "swapped {swapped}: forces differ");
            assert!(bits(&s_ifs.normal) == bits(&p_ifs.normal) && bits(&s_ifs.shear) == bits(&p_ifs.shear));
            assert_eq!(s_ifs.state, p_ifs.state);
            // (Not `==` on the records: their platen load is NaN here.)
            let key = |b: &Break| (b.interface, b.end, b.mode, b.normal.to_bits(), b.shear.to_bits());
            assert!(s_breaks.iter().map(key).eq(p_breaks.iter().map(key)), "break records differ");
        }
    }

    /// The AVX2 loop gives the scalar loop's forces, stored forces, states
    /// and break records bit for bit: intact blocks, blocks with broken
    /// ends, a few breaks, with and without fracture, and an interface
    /// count that leaves a scalar tail.
    #[test]
    fn avx2_loop_matches_the_scalar_loop() {
        #[cfg(target_arch = "x86_64")]
        {
            if !std::arch::is_x86_feature_detected!("avx2") {
                return;
            }
            let model = explode(&structured(0.1, 0.1, 21, 17));
            let mut rnd = crate::testing::uniform(0x9e37_79b9_7f4a_7c15u64);
            let pos: Vec<[f64; 2]> =
                model.nodes.pos0.iter().map(|p| [p[0] + 8e-11 * rnd(), p[1] + 8e-11 * rnd()]).collect();
            let fr = Fracture { tensile_strength: 2e4, cohesion: 1e5, friction: 0.2, thickness: 0.1 };
            let mut ifs = model.interfaces.clone();
            // Ends not intact: one end of every fifth interface, both of
            // every eleventh.
            for i in (0..ifs.len()).step_by(5) {
                ifs.state[i][i % 2] = SpringState::Flaw;
            }
            for i in (0..ifs.len()).step_by(11) {
                ifs.state[i] = [SpringState::Tension; 2];
            }
            // A run broken through (whole blocks of four).
            ifs.state[40..49].fill([SpringState::Shear; 2]);
            assert!(!ifs.len().is_multiple_of(4), "a scalar tail");
            let n = model.nodes.len();
            for fracture in [None, Some(&fr)] {
                let (mut s_ifs, mut v_ifs) = (ifs.clone(), ifs.clone());
                let (mut s_force, mut v_force) = (vec![[0.5, -0.25]; n], vec![[0.5, -0.25]; n]);
                let (mut s_breaks, mut v_breaks) = (Vec::new(), Vec::new());
                let mut sink = Direct(&mut s_force);
                let mut rows = Rows::all(&mut s_ifs);
                run_rows_range(0..rows.len(), &mut rows, &pos, 1e11, 1e11, fracture, &mut sink, &mut s_breaks);
                let (mut rows, mut sink) = (Rows::all(&mut v_ifs), Direct(&mut v_force));
                // SAFETY: AVX2 is present (checked above).
                unsafe {
                    super::super::spring_avx2::run(&mut rows, &pos, 1e11, 1e11, fracture, &mut sink, &mut v_breaks)
                };
                if fracture.is_some() {
                    assert!(!s_breaks.is_empty() && s_breaks.len() < ifs.len() / 8, "{} breaks", s_breaks.len());
                }
                let bits = |v: &[[f64; 2]]| v.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect::<Vec<_>>();
                assert!(bits(&s_force) == bits(&v_force), "forces differ");
                assert!(bits(&s_ifs.normal) == bits(&v_ifs.normal) && bits(&s_ifs.shear) == bits(&v_ifs.shear));
                assert_eq!(s_ifs.state, v_ifs.state);
                let key = |b: &Break| (b.interface, b.end, b.mode, b.normal.to_bits(), b.shear.to_bits());
                assert!(s_breaks.iter().map(key).eq(v_breaks.iter().map(key)), "break records differ");
            }
        }
    }
    /// A block writes without looking up exactly the nodes no earlier range
    /// acts on (what makes the unchecked writes race-free and in order),
    /// and most blocks write all their nodes so.
    #[test]
    fn owned_blocks_act_only_on_their_ranges_nodes() {
        let model = explode(&structured(0.1, 0.1, 50, 50));
        let ifs = &model.interfaces;
        let stage = SpringStage::new(ifs, model.nodes.len());
        // The first range acting on each node, found afresh.
        let mut first = vec![usize::MAX; model.nodes.len()];
        for i in 0..ifs.len() {
            for n in ifs.a[i].iter().chain(&ifs.b[i]) {
                first[*n as usize] = first[*n as usize].min(i / RANGE);
            }
        }
        let mut owned = 0;
        for (blk, &mask) in stage.owned_block.iter().enumerate() {
            let mut expected = 0u16;
            for l in 0..4 {
                let i = 4 * blk + l;
                for k in 0..2 {
                    for (side, n) in [ifs.a[i][k], ifs.b[i][k]].into_iter().enumerate() {
                        let own = first[n as usize] == 4 * blk / RANGE;
                        expected |= u16::from(own) << (4 * l + 2 * k + side);
                    }
                }
            }
            assert_eq!(mask, expected, "block {blk}");
            owned += usize::from(mask == ALL_OWNED);
        }
        let share = owned as f64 / stage.owned_block.len() as f64;
        assert!(share > 0.8, "owned blocks: {share}");
    }
}
