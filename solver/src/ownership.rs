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

/// The force array during a parallel pass.
#[derive(Clone, Copy)]
pub(crate) struct SharedForce(*mut [f64; 2]);

// SAFETY: the ranges write disjoint nodes (each only those it owns), and
// nothing reads the array during the parallel pass.
unsafe impl Send for SharedForce {}
unsafe impl Sync for SharedForce {}

impl SharedForce {
    pub(crate) fn new(force: &mut [[f64; 2]]) -> SharedForce {
        SharedForce(force.as_mut_ptr())
    }

    pub(crate) fn get(self) -> *mut [f64; 2] {
        self.0
    }
}
