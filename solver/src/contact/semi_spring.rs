//! Semi-spring contact, reduced to 2D (Feng, Li and Liu 2011; Feng, Li,
//! Liu and Zhang 2014; seed section 2.2, fig. 3; `docs/method.md` section 5), over
//! the candidate pairs of a step.
//!
//! Which semi-springs have entered a target element is the narrow phase
//! ([`detect`]; [`super::narrow_phase`]), the forces they then carry the
//! force law ([`apply`]; [`super::force_law`]), and the pairs that cannot
//! touch yet are skipped by their budgets (`budgets`). [`detect_and_apply`]
//! runs them over a list of candidate pairs, through `pair_forces`, which
//! picks at run time ([`crate::simd`]) the scalar kernel
//! (`semi_spring_scalar`, one pair at a time) or, where the processor has it,
//! the AVX2 kernel (`semi_spring_avx2`, four pairs at a time): the same bits.

pub use super::force_law::apply;
pub use super::narrow_phase::detect;
pub use super::pair::{Contact, ContactParams, INDENT, edge_nodes};
use super::pair::{ForceSink, PairInputs};
use super::semi_spring_scalar::pair_forces_scalar;

/// Candidate pairs per range. Fixed, not derived from the thread count,
/// so that which range owns a node, and with it every sum, is the same on
/// any number of threads. About 0.1 ms of work on this machine.
pub const RANGE: usize = 1024;

/// [`detect`] and [`apply`] in one pass, as a step runs them: the elastic
/// shear of each candidate pair's four possible contacts (the two
/// semi-springs of the first edge on the second, then those of the second
/// on the first) lives in `shear`, beside the pair, so nothing is sorted or
/// searched. The same contacts and forces as `detect` then `apply`, found
/// in the pairs' order; `list` receives them. Returns the friction work, J,
/// summed range by range of [`RANGE`] pairs.
#[allow(clippy::too_many_arguments)]
pub fn detect_and_apply(
    pos: &[[f64; 2]],
    vel: &[[f64; 2]],
    active: &[u32],
    pairs: &[[u32; 2]],
    shear: &mut [[f64; 4]],
    p: &ContactParams,
    flaw_edge: &[bool],
    force: &mut [[f64; 2]],
    list: &mut Vec<Contact>,
) -> f64 {
    let inp = PairInputs { pos, vel, active, flaw_edge, p, drift: f64::INFINITY };
    detect_and_apply_skipping(&inp, pairs, shear, &mut [], force, list)
}

/// [`detect_and_apply`] with a budget per pair (or none: `budget` empty),
/// skipping the pairs within theirs at `inp.drift`
/// ([`Budgets`](super::budgets::Budgets)): the same bits.
pub(crate) fn detect_and_apply_skipping(
    inp: &PairInputs,
    pairs: &[[u32; 2]],
    shear: &mut [[f64; 4]],
    budget: &mut [f64],
    force: &mut [[f64; 2]],
    list: &mut Vec<Contact>,
) -> f64 {
    list.clear();
    let mut work = 0.0;
    // Summed per run of the parallel stage's ranges of pairs, then the runs
    // in order: the parallel stage's sum, bit for bit.
    let range = RANGE;
    let budgets = !budget.is_empty();
    for (r, (pairs, shear)) in pairs.chunks(range).zip(shear.chunks_mut(range)).enumerate() {
        let mut part = 0.0;
        let b = if budgets { &mut budget[r * range..r * range + pairs.len()] } else { &mut [] };
        pair_forces(inp, pairs, shear, b, force, list, |d| part += d);
        work += part;
    }
    work
}

/// The body of [`detect_and_apply`] for a run of consecutive pairs (with
/// their carried shear): contacts appended to `list`, forces through
/// `sink`, and the energy each contact dissipates handed to `dissipated`,
/// in order. Four pairs at a time with AVX2 where the processor has it
/// (the same bits). With a budget per pair (`budget` as long as `pairs`;
/// empty for none), the pairs within theirs are skipped and the budgets
/// of the pairs tested are brought up to date
/// ([`Budgets`](super::budgets::Budgets)); the same bits again.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn pair_forces<S: ForceSink + ?Sized>(
    inp: &PairInputs,
    pairs: &[[u32; 2]],
    shear: &mut [[f64; 4]],
    budget: &mut [f64],
    sink: &mut S,
    list: &mut Vec<Contact>,
    mut dissipated: impl FnMut(f64),
) {
    #[cfg(target_arch = "x86_64")]
    if crate::simd::avx2() {
        // SAFETY: the processor has AVX2.
        unsafe { super::semi_spring_avx2::pair_forces(inp, pairs, shear, budget, sink, list, &mut dissipated) };
        return;
    }
    pair_forces_scalar(inp, pairs, shear, budget, sink, list, &mut dissipated);
}
