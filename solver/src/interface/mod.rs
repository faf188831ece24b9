//! Interfaces between elements: bonded springs (seed eq. 6). Breaking by
//! Mohr-Coulomb with a tension cut-off (eq. 7) and contact of broken
//! interfaces (eq. 8) build on the same arrays.

pub mod spring;
