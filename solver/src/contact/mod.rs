//! Contact of broken interfaces and free faces (seed eq. 8), by the
//! semi-spring model of Feng, Li and Liu (2011) reduced to 2D.
//!
//! Contact lives on *element edges* (edge `3e + k` runs from node `3e + k`
//! to node `3e + (k + 1) % 3`, counter-clockwise for element e). An edge
//! takes part only once it is active: the faces of a flaw from the start,
//! both faces of an interface as soon as one of its springs breaks, and,
//! where a scene asks for it, the free boundary. A scene with no active
//! edge pays nothing for contact.
//!
//! Each step: [`broad_phase`] lists the pairs of active edges whose boxes
//! overlap (a uniform cell grid, or the all-pairs scan it is tested
//! against), then [`semi_spring`] finds the semi-springs that have
//! penetrated a target edge and applies their normal and friction forces.

pub mod broad_phase;
pub mod semi_spring;

pub use semi_spring::Contact;

/// The contact state of a simulation, with its scratch buffers (kept from
/// step to step, so a step does not allocate once they have grown).
#[derive(Debug, Clone, Default)]
pub struct Contacts {
    /// Per element edge: whether it takes part in contact.
    pub edge_active: Vec<bool>,
    /// The active edges, in the order they became active.
    pub active: Vec<u32>,
    /// Which broad phase to use.
    pub broad: broad_phase::Method,
    /// Contacts of the current step, sorted by (semi-spring, target edge).
    pub list: Vec<Contact>,
    /// Contacts of the previous step (for the incremental friction).
    pub prev: Vec<Contact>,
    /// Broad-phase scratch.
    pub scratch: broad_phase::Scratch,
    /// Candidate edge pairs of the last broad phase.
    pub pairs: Vec<[u32; 2]>,
}

impl Contacts {
    /// No edge active, for a mesh of `elements` triangles.
    pub fn new(elements: usize) -> Contacts {
        Contacts { edge_active: vec![false; 3 * elements], ..Default::default() }
    }

    /// Make an element edge take part in contact (idempotent).
    #[inline]
    pub fn activate(&mut self, edge: u32) {
        let a = &mut self.edge_active[edge as usize];
        if !*a {
            *a = true;
            self.active.push(edge);
        }
    }
}

/// The element edge that side `[n0, n1]` of an interface lies on: sides
/// are counter-clockwise for their element (side a) or clockwise (side b).
#[inline]
pub fn edge_of(n0: u32, n1: u32) -> u32 {
    let (e, k0, k1) = (n0 / 3, n0 % 3, n1 % 3);
    if (k0 + 1) % 3 == k1 { 3 * e + k0 } else { 3 * e + k1 }
}
