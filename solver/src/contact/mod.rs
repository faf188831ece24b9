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
//! [`broad_phase`] lists the pairs of active edges whose boxes, grown by a
//! margin, overlap and whose faces face each other (a uniform cell grid, or
//! the all-pairs scan it is tested against). The list is kept while no node
//! of an active edge has moved more than a quarter of the margin since it
//! was made (a Verlet list), and remade then, or within
//! [`REBUILD_AFTER_BREAKS`] steps of new edges becoming active; the two
//! faces of a newly broken interface are paired at once. Each step
//! [`semi_spring`] then finds the semi-springs of the listed pairs that
//! have entered a target element and applies their normal and friction
//! forces, skipping the pairs whose semi-springs were too far from their
//! targets' triangles, when last tested, to have entered one since (the
//! nodes' largest displacement bounds how far they can have come; see
//! `budgets::Budgets`): the same contacts, forces and bits.

pub mod broad_phase;
mod budgets;
pub mod force_law;
pub mod narrow_phase;
mod pair;
pub mod parallel;
pub mod semi_spring;
#[cfg(target_arch = "x86_64")]
mod semi_spring_avx2;
mod semi_spring_scalar;
mod state;

pub use broad_phase::Method;
pub use pair::{Contact, edge_of};
pub use parallel::ContactStage;
pub use state::{Contacts, REBUILD_AFTER_BREAKS};
