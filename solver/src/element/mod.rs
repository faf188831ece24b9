//! Elements: constant-strain triangles (seed eqs. 2-5).

pub mod batch;
pub mod cst;
