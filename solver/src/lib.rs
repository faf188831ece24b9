//! # fdem: a 2D combined finite-discrete element solver for rock fracture
//!
//! The method is that of Sun, Liu and Xue, "Application of combined
//! finite-discrete element method for crack propagation" (the seed paper;
//! equation numbers here are the paper's), restated in `docs/method.md`:
//! constant-strain triangles that each own their nodes
//! ([`element::cst`]), joined across every interior edge by normal and
//! shear springs ([`interface::spring`]), local non-viscous damping and
//! central differences with an automatic stable step ([`dynamics`]).
//!
//! ## Contracts
//!
//! * **Units**: SI throughout: m, s, kg, N, Pa, N/m for spring stiffness.
//! * **Signs**: tension positive, for stresses and for interface normal
//!   forces; reactions are the forces the boundary exerts on the body.
//! * **Determinism**: a scene gives the same mesh, the same model and the
//!   same results, bit for bit, on every run: every sum runs in a fixed
//!   order.
//! * **No allocation inside a step**: [`pipeline::Simulation::step`] works
//!   on arrays sized when the simulation is built.
//!
//! ## Data flow
//!
//! scene TOML -> [`scene::raw`] -> [`scene::validate`] -> [`scene::Scene`]
//! -> [`mesh::generate`] or [`mesh::gmsh`] -> [`mesh::ConformingMesh`] ->
//! [`mesh::explode`] -> [`model::Model`] -> [`pipeline::Simulation`] ->
//! [`run`] -> [`output`].

// Numerical kernels index several arrays with one loop variable.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod checkpoint;
pub mod contact;
pub mod drive;
pub mod dynamics;
pub mod element;
pub mod error;
pub mod geometry;
pub mod health;
pub mod interface;
pub mod measure;
pub mod mesh;
pub mod model;
pub mod output;
mod ownership;
pub mod pipeline;
pub mod plot;
pub mod run;
pub mod scene;
pub mod setup;
pub mod simd;
pub mod state;
pub mod timing;

#[cfg(test)]
mod testing;
#[cfg(test)]
mod tests;

pub use error::{CheckpointError, MeshError, SceneError, SolverError};
pub use pipeline::Simulation;
pub use scene::Scene;
