//! Bonded interface springs (seed eq. 6, fig. 1): the spring stage of a
//! step.
//!
//! The force of an interface's two end springs, and their breaking by
//! Mohr-Coulomb, is the force law ([`super::force_law`]). Here
//! [`add_spring_forces`] applies it to every interface in order, through
//! `run_rows`, which picks at run time ([`crate::simd`]) the scalar kernel
//! (`spring_scalar`, one interface at a time) or, where the processor has
//! it, the AVX2 kernel (`spring_avx2`, four at a time): the same bits. The
//! step runs the parallel [`SpringStage`], bit-identical to it on any number
//! of threads.

use super::Break;
pub use super::force_law::{Fracture, spring_energy};
use super::rows::{Direct, Rows, Sink};
use super::spring_scalar::run_rows_range;
use crate::model::Interfaces;
use crate::ownership::{Kept, NONE, RangeWriter, SharedForce, add_kept, claim};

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

    /// [`add_spring_forces`], in parallel. With `store` false the stored
    /// end forces need only be written where the force law reads them (it
    /// may leave those of intact ends under the brittle law as they were);
    /// the forces, states and breaks are the same bits.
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
        store: bool,
    ) {
        use rayon::prelude::*;
        if ifs.len() < 2 * RANGE || rayon::current_num_threads() == 1 {
            // Too few (a model under about 2,700 elements), or one thread:
            // the serial loop, the same bits.
            run_rows(&mut Rows { store, ..Rows::all(ifs) }, pos, kn, ks, fracture, &mut Direct(force), breaks);
            return;
        }
        assert_eq!(self.owner.len(), force.len(), "the stage was made for this model");
        assert_eq!(self.deferred.len(), ifs.len().div_ceil(RANGE), "the stage was made for these interfaces");
        let shared = SharedForce::new(force);
        let (owner, owned_block) = (&self.owner, &self.owned_block);
        let ranges = self.deferred.len();
        let unbreakable = &ifs.unbreakable;
        // The softening law's memory per range, or an empty slice for each
        // range under the brittle law.
        let softening = if ifs.softening.is_empty() {
            rayon::iter::Either::Left(rayon::iter::repeat_n((), ranges).map(|_| (&mut [][..], &mut [][..])))
        } else {
            rayon::iter::Either::Right(ifs.softening.par_chunks_mut(RANGE).zip(ifs.soft.par_chunks_mut(RANGE)))
        };
        (
            (
                ifs.a.par_chunks(RANGE),
                ifs.b.par_chunks(RANGE),
                ifs.length.par_chunks(RANGE),
                ifs.state.par_chunks_mut(RANGE),
                ifs.normal.par_chunks_mut(RANGE),
                ifs.shear.par_chunks_mut(RANGE),
            ),
            softening,
            self.deferred.par_iter_mut(),
            self.breaks.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(r, ((a, b, length, state, normal, shear), (softening, soft), deferred, brk))| {
                deferred.clear();
                brk.clear();
                let unbreakable = unbreakable.get(r * RANGE..(r * RANGE + RANGE).min(unbreakable.len())).unwrap_or(&[]);
                let first = r * RANGE;
                let mut rows = Rows { first, a, b, length, state, normal, shear, softening, soft, unbreakable, store };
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::rows::ALL_OWNED;
    use crate::mesh::explode::explode;
    use crate::mesh::generate::structured;
    use crate::model::SpringState;

    /// The parallel stage gives the serial loop's forces, states, stored
    /// forces and break records bit for bit, on a jumbled mesh where many
    /// springs break in both modes; and again with every interface's two
    /// sides swapped, so that the forces kept for after the parallel pass
    /// are on the other side's nodes (those that take `-f`). Its first pass
    /// does not store the end forces, the second does: the second's stored
    /// forces are the serial loop's all the same.
    #[test]
    fn parallel_stage_matches_the_serial_loop() {
        let model = explode(&structured(0.1, 0.1, 50, 50));
        let mut rnd = crate::testing::uniform(0x2545_f491_4f6c_dd1du64);
        let pos: Vec<[f64; 2]> = model.nodes.pos0.iter().map(|p| [p[0] + 5e-8 * rnd(), p[1] + 5e-8 * rnd()]).collect();
        let fr = Fracture { tensile_strength: 2e4, cohesion: 1e5, friction: 0.2, thickness: 0.1, softening: None };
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
            for store in [false, true] {
                add_spring_forces(&mut s_ifs, &pos, 1e11, 1e11, Some(&fr), &mut s_force, &mut s_breaks);
                pool.install(|| stage.run(&mut p_ifs, &pos, 1e11, 1e11, Some(&fr), &mut p_force, &mut p_breaks, store));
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
    /// count that leaves a scalar tail. Twice over: a first pass that
    /// leaves the stored forces alone where it may ([`Rows::store`] false)
    /// gives the same forces, states and breaks, and the second, storing,
    /// the same stored forces as the scalar loop's second.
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
            let fr = Fracture { tensile_strength: 2e4, cohesion: 1e5, friction: 0.2, thickness: 0.1, softening: None };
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
                let bits = |v: &[[f64; 2]]| v.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect::<Vec<_>>();
                for store in [false, true] {
                    let mut sink = Direct(&mut s_force);
                    let mut rows = Rows::all(&mut s_ifs);
                    run_rows_range(0..rows.len(), &mut rows, &pos, 1e11, 1e11, fracture, &mut sink, &mut s_breaks);
                    let (mut rows, mut sink) = (Rows { store, ..Rows::all(&mut v_ifs) }, Direct(&mut v_force));
                    // SAFETY: AVX2 is present (checked above).
                    unsafe {
                        super::super::spring_avx2::run(&mut rows, &pos, 1e11, 1e11, fracture, &mut sink, &mut v_breaks)
                    };
                    assert!(bits(&s_force) == bits(&v_force), "forces differ (store {store})");
                    assert_eq!(s_ifs.state, v_ifs.state);
                }
                if fracture.is_some() {
                    assert!(!s_breaks.is_empty() && s_breaks.len() < ifs.len() / 8, "{} breaks", s_breaks.len());
                }
                assert!(bits(&s_ifs.normal) == bits(&v_ifs.normal) && bits(&s_ifs.shear) == bits(&v_ifs.shear));
                let key = |b: &Break| (b.interface, b.end, b.mode, b.normal.to_bits(), b.shear.to_bits());
                assert!(s_breaks.iter().map(key).eq(v_breaks.iter().map(key)), "break records differ");
            }
        }
    }
    /// Under the softening law, over steps that load the springs further:
    /// the AVX2 loop and the parallel stage give the scalar loop's forces,
    /// stored forces, states, the law's memory and the records of onsets
    /// and breaks bit for bit, with springs softening, snapping and
    /// breaking after softening; with [`Rows::store`] false, which the
    /// softening law overrides.
    #[test]
    fn softening_kernels_match_the_scalar_loop() {
        use crate::interface::softening::Softening;
        let model = explode(&structured(0.1, 0.1, 50, 50));
        let mut rnd = crate::testing::uniform(0x5851_f42d_4c95_7f2du64);
        let jitter: Vec<[f64; 2]> = model.nodes.pos0.iter().map(|_| [rnd(), rnd()]).collect();
        let soft = Softening { fracture_energy: 4e-6, fracture_energy_shear: 5.5e-6 };
        let fr =
            Fracture { tensile_strength: 2e4, cohesion: 1e5, friction: 0.2, thickness: 0.1, softening: Some(soft) };
        let mut ifs = model.interfaces.clone();
        ifs.softening = vec![Default::default(); ifs.len()];
        ifs.soft = vec![0; ifs.len()];
        let n = model.nodes.len();
        let (mut s_ifs, mut v_ifs, mut p_ifs) = (ifs.clone(), ifs.clone(), ifs.clone());
        let mut stage = SpringStage::new(&ifs, n);
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().expect("a pool");
        let (mut s_breaks, mut v_breaks, mut p_breaks) = (Vec::new(), Vec::new(), Vec::new());
        let avx2 = cfg!(target_arch = "x86_64") && crate::simd::avx2();
        for step in 1..=6 {
            // Displacements growing step by step, so that springs load on.
            let amp = 8e-11 * step as f64;
            let pos: Vec<[f64; 2]> =
                model.nodes.pos0.iter().zip(&jitter).map(|(p, j)| [p[0] + amp * j[0], p[1] + amp * j[1]]).collect();
            let (mut s_force, mut v_force, mut p_force) = (vec![[0.0; 2]; n], vec![[0.0; 2]; n], vec![[0.0; 2]; n]);
            let mut rows = Rows::all(&mut s_ifs);
            run_rows_range(
                0..rows.len(),
                &mut rows,
                &pos,
                1e11,
                1e11,
                Some(&fr),
                &mut Direct(&mut s_force),
                &mut s_breaks,
            );
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // (Not storing the forces is not asked of the softening
                // law, which reads them: the comparisons below check so.)
                let mut rows = Rows { store: false, ..Rows::all(&mut v_ifs) };
                // SAFETY: AVX2 is present (checked above).
                unsafe {
                    super::super::spring_avx2::run(
                        &mut rows,
                        &pos,
                        1e11,
                        1e11,
                        Some(&fr),
                        &mut Direct(&mut v_force),
                        &mut v_breaks,
                    )
                };
            }
            pool.install(|| stage.run(&mut p_ifs, &pos, 1e11, 1e11, Some(&fr), &mut p_force, &mut p_breaks, false));
            let bits = |v: &[[f64; 2]]| v.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect::<Vec<_>>();
            let key = |b: &Break| (b.interface, b.end, b.mode, b.normal.to_bits(), b.shear.to_bits());
            let memory = |f: &Interfaces| {
                f.softening
                    .iter()
                    .flatten()
                    .map(|h| [h.kappa, h.onset, h.dissipated].map(f64::to_bits))
                    .collect::<Vec<_>>()
            };
            let mut others = vec![("parallel", &p_ifs, &p_force, &p_breaks)];
            if avx2 {
                others.push(("avx2", &v_ifs, &v_force, &v_breaks));
            }
            for (what, o_ifs, o_force, o_breaks) in others {
                assert!(bits(&s_force) == bits(o_force), "step {step}, {what}: forces differ");
                assert!(bits(&s_ifs.normal) == bits(&o_ifs.normal) && bits(&s_ifs.shear) == bits(&o_ifs.shear));
                assert_eq!(s_ifs.state, o_ifs.state, "step {step}, {what}");
                assert!(memory(&s_ifs) == memory(o_ifs), "step {step}, {what}: the law's memory differs");
                assert_eq!(s_ifs.soft, o_ifs.soft, "step {step}, {what}");
                assert!(s_breaks.iter().map(key).eq(o_breaks.iter().map(key)), "step {step}, {what}: records differ");
            }
        }
        let onsets = s_breaks.iter().filter(|b| b.mode == SpringState::Intact).count();
        let softening = s_ifs.soft.iter().filter(|&&b| b != 0).count();
        let softened_broken = (0..s_ifs.len())
            .flat_map(|i| (0..2).map(move |k| (i, k)))
            .filter(|&(i, k)| !s_ifs.state[i][k].is_intact() && s_ifs.softening[i][k].kappa > 0.0)
            .count();
        let breaks = s_breaks.len() - onsets;
        assert!(
            onsets > 100 && softening > 50 && softened_broken > 20 && breaks > softened_broken,
            "{onsets} onsets, {softening} interfaces softening, {softened_broken} ends broken after softening, {breaks} breaks"
        );
    }

    /// Interfaces of an unbreakable zone stay elastic in every kernel: over
    /// steps that load the springs far past their envelope, under both
    /// laws, the scalar loop, the AVX2 loop and the parallel stage agree
    /// bit for bit; no unbreakable end breaks, softens or is recorded, and
    /// each carries the force it would without fracture, while the other
    /// interfaces break.
    #[test]
    fn unbreakable_interfaces_stay_elastic_in_every_kernel() {
        use crate::interface::softening::Softening;
        let model = explode(&structured(0.1, 0.1, 50, 50));
        let mut rnd = crate::testing::uniform(0x2f6b_1f09_77d4_a3c1u64);
        let jitter: Vec<[f64; 2]> = model.nodes.pos0.iter().map(|_| [rnd(), rnd()]).collect();
        let soft = Softening { fracture_energy: 4e-6, fracture_energy_shear: 5.5e-6 };
        let n = model.nodes.len();
        let avx2 = cfg!(target_arch = "x86_64") && crate::simd::avx2();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().expect("a pool");
        for softening in [None, Some(soft)] {
            let fr = Fracture { tensile_strength: 2e4, cohesion: 1e5, friction: 0.2, thickness: 0.1, softening };
            let mut ifs = model.interfaces.clone();
            if softening.is_some() {
                ifs.softening = vec![Default::default(); ifs.len()];
                ifs.soft = vec![0; ifs.len()];
            }
            // Every third interface, and a run of them across a range's end.
            ifs.unbreakable = (0..ifs.len()).map(|i| i % 3 == 0 || (RANGE - 37..RANGE + 50).contains(&i)).collect();
            let (mut s_ifs, mut v_ifs, mut p_ifs, mut e_ifs) = (ifs.clone(), ifs.clone(), ifs.clone(), ifs.clone());
            let mut stage = SpringStage::new(&ifs, n);
            let (mut s_breaks, mut v_breaks, mut p_breaks, mut e_breaks) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            let mut beyond = 0;
            for step in 1..=6 {
                let amp = 8e-11 * step as f64;
                let pos: Vec<[f64; 2]> =
                    model.nodes.pos0.iter().zip(&jitter).map(|(p, j)| [p[0] + amp * j[0], p[1] + amp * j[1]]).collect();
                let mut force = [vec![[0.0; 2]; n], vec![[0.0; 2]; n], vec![[0.0; 2]; n], vec![[0.0; 2]; n]];
                let mut rows = Rows::all(&mut s_ifs);
                let all = 0..rows.len();
                run_rows_range(all, &mut rows, &pos, 1e11, 1e11, Some(&fr), &mut Direct(&mut force[0]), &mut s_breaks);
                #[cfg(target_arch = "x86_64")]
                if avx2 {
                    let mut rows = Rows::all(&mut v_ifs);
                    let sink = &mut Direct(&mut force[1]);
                    // SAFETY: AVX2 is present (checked above).
                    unsafe {
                        super::super::spring_avx2::run(&mut rows, &pos, 1e11, 1e11, Some(&fr), sink, &mut v_breaks)
                    };
                }
                pool.install(|| stage.run(&mut p_ifs, &pos, 1e11, 1e11, Some(&fr), &mut force[2], &mut p_breaks, true));
                // Without fracture: the elastic forces.
                add_spring_forces(&mut e_ifs, &pos, 1e11, 1e11, None, &mut force[3], &mut e_breaks);
                let bits = |v: &[[f64; 2]]| v.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect::<Vec<_>>();
                let key = |b: &Break| (b.interface, b.end, b.mode, b.normal.to_bits(), b.shear.to_bits());
                let mut others = vec![("parallel", &p_ifs, &force[2], &p_breaks)];
                if avx2 {
                    others.push(("avx2", &v_ifs, &force[1], &v_breaks));
                }
                for (what, o_ifs, o_force, o_breaks) in others {
                    assert!(bits(&force[0]) == bits(o_force), "step {step}, {what}: forces differ");
                    assert!(bits(&s_ifs.normal) == bits(&o_ifs.normal) && bits(&s_ifs.shear) == bits(&o_ifs.shear));
                    assert_eq!(s_ifs.state, o_ifs.state, "step {step}, {what}");
                    assert_eq!(s_ifs.soft, o_ifs.soft, "step {step}, {what}");
                    assert!(s_breaks.iter().map(key).eq(o_breaks.iter().map(key)), "step {step}, {what}: records");
                }
                for i in (0..ifs.len()).filter(|&i| ifs.unbreakable[i]) {
                    assert_eq!(s_ifs.state[i], [SpringState::Intact; 2], "unbreakable interface {i}");
                    assert!(s_ifs.softening.get(i).is_none_or(|h| h[0].kappa == 0.0 && h[1].kappa == 0.0));
                    assert!(bits(&s_ifs.normal[i..=i]) == bits(&e_ifs.normal[i..=i]), "interface {i}: not elastic");
                    assert!(bits(&s_ifs.shear[i..=i]) == bits(&e_ifs.shear[i..=i]), "interface {i}: not elastic");
                    let area = 0.05 * s_ifs.length[i];
                    beyond += (0..2).filter(|&k| s_ifs.normal[i][k] > 2e4 * area).count();
                }
            }
            assert!(s_breaks.iter().all(|b| !ifs.unbreakable[b.interface as usize]), "a record of an unbreakable end");
            let broken = s_ifs.state.iter().flatten().filter(|s| !s.is_intact()).count();
            assert!(
                broken > 100 && beyond > 100,
                "{broken} ends broken, {beyond} unbreakable ends beyond the strength"
            );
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
