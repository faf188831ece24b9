//! Comparisons with the reference elastic solutions of scikit-fem and
//! FEniCSx (dolfinx). The tests read only the committed files in
//! `verification/data/reference/` (no Python needed); `.ci/run`
//! regenerates those files with both libraries and checks they have not
//! drifted.
//!
//! * `references`: the libraries against each other (to solver precision),
//!   P1's patch test and rate, the analytical values (Timoshenko's tip
//!   deflection, Kirsch's hoop stress);
//! * `fdem_p1`: FDEM against P1 on the same triangles, as the springs
//!   stiffen (`1 / beta`);
//! * `fdem_p2`: FDEM against the fine P2 solution under refinement on the
//!   Kirsch plate (heavy, run by `.ci/run`);
//! * `cantilever`: FDEM on the cantilever against P1, the fine P2 solution
//!   (rate 2 under refinement) and Timoshenko's tip deflection (heavy, run
//!   by `.ci/run`);
//! * `single_flaw`: the paper's single-flaw specimen (its flaw an open
//!   1 mm slot) under its platens below breaking: the problem against the
//!   embedded scene, P1 below the scene's strength with the slot open, and
//!   FDEM against P1 and against the fine P2 solution on every level
//!   (relaxed at a thousand times its load and half the stable step; see
//!   its docs).
//!
//! Each comparison records its errors and wall times (FDEM, scikit-fem,
//! dolfinx) under `CARGO_TARGET_TMPDIR/reference/` for the report.

mod cantilever;
mod common;
mod fdem_p1;
mod fdem_p2;
mod references;
mod relaxation;
mod single_flaw;
