//! Interfaces between elements: bonded springs (seed eq. 6) that break by
//! Mohr-Coulomb with a tension cut-off (eq. 7). A broken spring's interface
//! becomes a frictional contact ([`crate::contact`]).

pub mod force_law;
pub mod mohr_coulomb;
mod rows;
pub mod softening;
pub mod spring;
#[cfg(target_arch = "x86_64")]
mod spring_avx2;
mod spring_scalar;

use crate::model::SpringState;

/// One spring that broke.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Break {
    /// The step in which it broke (the step count after that step).
    pub step: u64,
    /// Simulated time, s.
    pub time: f64,
    pub interface: u32,
    /// Which end of the interface (0 or 1).
    pub end: u8,
    /// [`SpringState::Tension`] or [`SpringState::Shear`].
    pub mode: SpringState,
    /// Where, m (the reference position of the end).
    pub pos: [f64; 2],
    /// Normal and shear force just before it broke, N.
    pub normal: f64,
    pub shear: f64,
    /// The load on the first velocity boundary (platen) at that step, N
    /// (y component; compression negative). NaN where there is none.
    pub platen_load: f64,
}
