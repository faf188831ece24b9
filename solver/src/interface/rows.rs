//! What the kernels of the spring stage share: the rows of a run of
//! interfaces, and where their end forces go (a [`Sink`]: straight into the
//! force array, or a parallel range's own nodes and the forces it keeps).

use super::softening::History;
use crate::model::{Interfaces, SpringState};

/// The rows of a run of consecutive interfaces, `first..first + a.len()`.
pub(super) struct Rows<'a> {
    pub first: usize,
    pub a: &'a [[u32; 2]],
    pub b: &'a [[u32; 2]],
    pub length: &'a [f64],
    pub state: &'a mut [[SpringState; 2]],
    pub normal: &'a mut [[f64; 2]],
    pub shear: &'a mut [[f64; 2]],
    /// The softening law's memory of each end (empty for the brittle law).
    pub softening: &'a mut [[History; 2]],
    /// [`Interfaces::soft`] of the rows (empty for the brittle law).
    pub soft: &'a mut [u8],
    /// [`Interfaces::unbreakable`] of the rows (empty: every row may
    /// break).
    pub unbreakable: &'a [bool],
    /// Whether `normal` and `shear` are written for every row. False lets
    /// the vector kernel leave them as they were for its blocks of intact,
    /// unbroken brittle ends: nothing in a step reads them under the
    /// brittle law (they are output: energies, frames, checkpoints). Rows
    /// the scalar loop takes (breaks, the softening law) are always
    /// written.
    pub store: bool,
}

impl<'a> Rows<'a> {
    /// Every interface.
    pub(super) fn all(ifs: &'a mut Interfaces) -> Rows<'a> {
        Rows {
            first: 0,
            a: &ifs.a,
            b: &ifs.b,
            length: &ifs.length,
            state: &mut ifs.state,
            normal: &mut ifs.normal,
            shear: &mut ifs.shear,
            softening: &mut ifs.softening,
            soft: &mut ifs.soft,
            unbreakable: &ifs.unbreakable,
            store: true,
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
pub(super) struct Direct<'a>(pub(super) &'a mut [[f64; 2]]);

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
