//! The scalar kernel of the spring stage: the interfaces one at a time, each
//! through the force law (the reference loop, which the AVX2 kernel falls
//! back to for a block in which a spring breaks, and for its tail).

use super::Break;
use super::force_law::{Fracture, interface_ends, record};
use super::rows::{Rows, Sink};
use crate::model::SpringState;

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
    let history = rows.softening.get_mut(j);
    // An interface of an unbreakable zone: its springs as without fracture.
    let fracture = if rows.unbreakable.get(j) == Some(&true) { None } else { fracture };
    let e = interface_ends(a, b, rows.length[j], state, normal, shear, history, pos, kn, ks, fracture);
    if let (Some(soft), Some(h)) = (rows.soft.get_mut(j), rows.softening.get(j)) {
        *soft = u8::from(state[0].is_intact() && h[0].kappa > 0.0)
            | u8::from(state[1].is_intact() && h[1].kappa > 0.0) << 1;
    }
    for k in 0..2 {
        if e.onset & (1 << k) != 0 {
            // A damage onset: recorded as an event of an intact spring.
            breaks.push(record(rows.first + j, k, SpringState::Intact, [normal[k], shear[k]]));
        }
        if e.broke & (1 << k) != 0 {
            breaks.push(record(rows.first + j, k, state[k], e.before[k]));
        }
        if state[k].is_intact() || e.broke & (1 << k) != 0 {
            sink.add(a[k] as usize, e.force[k]);
            sink.sub(b[k] as usize, e.force[k]);
        }
    }
}
