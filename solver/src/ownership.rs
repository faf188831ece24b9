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

/// An array that the tasks of a parallel pass write at disjoint places
/// (the force array at the nodes each range owns; a list at the offsets
/// each range was given).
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

    /// From a pointer to at least as many elements as the tasks write.
    pub(crate) fn from_ptr(ptr: *mut T) -> Shared<T> {
        Shared(ptr)
    }

    pub(crate) fn get(self) -> *mut T {
        self.0
    }
}
