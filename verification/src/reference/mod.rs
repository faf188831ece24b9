//! Reference elastic solutions from scikit-fem and FEniCSx (dolfinx): the
//! problems both sides read ([`problem`]), the shared meshes and their
//! export ([`mesh`]), the committed reference data and the norms
//! ([`data`]), the FDEM solution of a problem ([`fdem_run`]) and a sweep of them in
//! mesh level and spring stiffness ([`sweep`]).
//!
//! Workflow: `cargo run -p fdem-verification --bin export-mesh -- --all DIR`
//! writes every mesh; `references/skfem_ref.py DIR OUT` and
//! `references/dolfinx_ref.py DIR OUT` solve P1 on them and P2 on the fine
//! mesh; the results are committed under `verification/data/reference/`,
//! which the tests in `verification/tests/reference/` read (no Python
//! needed to run `cargo test`); `.ci/run` regenerates them and checks they
//! have not drifted.

// Numerical kernels index several arrays with one loop variable.
#![allow(clippy::needless_range_loop)]

pub mod case;
pub mod data;
pub mod fdem_run;
pub mod mesh;
pub mod problem;
pub mod sweep;
