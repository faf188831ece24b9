//! The scalar kernel of semi-spring contact: the candidate pairs one at a
//! time, each through the narrow phase, the force law and its budget (the
//! reference loop, which the AVX2 kernel falls back to pair by pair).

use super::budgets::{skips, update_budget};
use super::force_law::{Sides, pair_contact_forces};
use super::narrow_phase::test_both;
use super::pair::{Contact, ForceSink, PairInputs};

/// [`pair_forces`](super::semi_spring::pair_forces) one pair at a time (the
/// reference loop).
#[inline(always)]
pub(super) fn pair_forces_scalar<S: ForceSink + ?Sized>(
    inp: &PairInputs,
    pairs: &[[u32; 2]],
    shear: &mut [[f64; 4]],
    budget: &mut [f64],
    sink: &mut S,
    list: &mut Vec<Contact>,
    dissipated: &mut impl FnMut(f64),
) {
    let budgets = !budget.is_empty();
    assert!(!budgets || budget.len() == pairs.len(), "a budget per pair, or none");
    for (k, &[i, j]) in pairs.iter().enumerate() {
        if budgets && skips(budget[k], inp.drift) {
            continue;
        }
        let (e1, e2) = (inp.active[i as usize], inp.active[j as usize]);
        let start = list.len();
        shear[k] = one_pair(inp, e1, e2, shear[k], sink, list, dissipated);
        if budgets {
            update_budget(inp, &mut budget[k], e1, e2, list.len() > start);
        }
    }
}

/// One candidate pair of edges `e1`, `e2` (whose four slots carried the
/// elastic shear `before`): its contacts appended to `list`, their forces
/// through `sink`; returns the shear the slots carry into the next step.
#[inline(always)]
pub(super) fn one_pair<S: ForceSink + ?Sized>(
    inp: &PairInputs,
    e1: u32,
    e2: u32,
    before: [f64; 4],
    sink: &mut S,
    list: &mut Vec<Contact>,
    dissipated: &mut impl FnMut(f64),
) -> [f64; 4] {
    let start = list.len();
    let frames = if e1 / 3 != e2 / 3 { test_both(inp.pos, e1, e2, list) } else { None };
    match frames {
        Some((first, frames)) if list.len() > start => {
            let sides = Sides::of(inp, e1, e2);
            pair_contact_forces(inp.p, &mut list[start..], first, &frames, &sides, before, sink, dissipated)
        }
        _ => [0.0; 4],
    }
}
