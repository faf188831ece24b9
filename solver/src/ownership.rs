//! The force array shared by the ranges of a parallel stage, each of which
//! writes only the nodes it owns.
//!
//! The spring stage ([`crate::interface::spring::SpringStage`]) and the
//! contact stage ([`crate::contact::parallel::ContactStage`]) cut their
//! items (interfaces, candidate pairs) into fixed ranges and give each node
//! to the first range that acts on it. During the parallel pass a range
//! adds straight into the nodes it owns and keeps its forces on the others
//! for after; no two ranges then write the same node, and nothing reads
//! the array. Adding the kept forces afterwards, range by range, makes
//! every node sum its forces in item order, as a serial loop does.

/// Node `n`'s owner when no range acts on it.
pub(crate) const NONE: u32 = u32::MAX;

/// Give `node` to `range` if no range has it yet (ranges are visited in
/// order, so the first one to act on a node keeps it); its owner.
#[inline]
pub(crate) fn claim(owner: &mut [u32], node: u32, range: u32) -> u32 {
    let o = &mut owner[node as usize];
    if *o == NONE {
        *o = range;
    }
    *o
}

/// A force kept for after the parallel pass: node, force to add.
pub(crate) type Kept = (u32, [f64; 2]);

/// What one range writes during the parallel pass: straight into the nodes
/// it owns, kept in order for the others.
pub(crate) struct RangeWriter<'a> {
    pub force: SharedForce,
    pub owner: &'a [u32],
    pub range: u32,
    pub kept: &'a mut Vec<Kept>,
}

impl RangeWriter<'_> {
    /// `+f` on node `n`.
    #[inline(always)]
    pub(crate) fn add(&mut self, n: usize, f: [f64; 2]) {
        if self.owner[n] == self.range {
            self.add_owned(n, f);
        } else {
            self.kept.push((n as u32, f));
        }
    }

    /// `-f` on node `n` (kept as `+(-f)`, which IEEE arithmetic adds to the
    /// same bits).
    #[inline(always)]
    pub(crate) fn sub(&mut self, n: usize, f: [f64; 2]) {
        if self.owner[n] == self.range {
            self.sub_owned(n, f);
        } else {
            self.kept.push((n as u32, [-f[0], -f[1]]));
        }
    }

    /// `+f` on a node this range owns.
    #[inline(always)]
    pub(crate) fn add_owned(&mut self, n: usize, f: [f64; 2]) {
        assert!(n < self.owner.len(), "a node of the model");
        // SAFETY: n is in the force array (as long as `owner`, asserted),
        // and only this range, its owner, writes it during the pass.
        let x = unsafe { &mut *self.force.get().add(n) };
        x[0] += f[0];
        x[1] += f[1];
    }

    /// `-f` on a node this range owns.
    #[inline(always)]
    pub(crate) fn sub_owned(&mut self, n: usize, f: [f64; 2]) {
        assert!(n < self.owner.len(), "a node of the model");
        // SAFETY: as for add_owned.
        let x = unsafe { &mut *self.force.get().add(n) };
        x[0] -= f[0];
        x[1] -= f[1];
    }
}

/// Add the forces the ranges kept, range by range, in order.
pub(crate) fn add_kept(force: &mut [[f64; 2]], kept: &[Vec<Kept>]) {
    for &(n, f) in kept.iter().flatten() {
        let x = &mut force[n as usize];
        x[0] += f[0];
        x[1] += f[1];
    }
}

/// An array that the tasks of a parallel pass write at disjoint places
/// (the force array at the nodes each range owns).
pub(crate) struct Shared<T>(*mut T);

/// The force array during a parallel pass.
pub(crate) type SharedForce = Shared<[f64; 2]>;

impl<T> Clone for Shared<T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for Shared<T> {}

// SAFETY: the tasks write disjoint elements, and nothing reads them during
// the parallel pass.
unsafe impl<T> Send for Shared<T> {}
unsafe impl<T> Sync for Shared<T> {}

impl<T> Shared<T> {
    pub(crate) fn new(array: &mut [T]) -> Shared<T> {
        Shared(array.as_mut_ptr())
    }

    pub(crate) fn get(self) -> *mut T {
        self.0
    }
}
