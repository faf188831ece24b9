//! Output files: ParaView frames and time series, the history table, the
//! run summary. Every file is written whole to a temporary name in the same
//! folder and then renamed over its final name, so an interrupted run leaves
//! each file either as it was or complete, never half written.

pub mod atomic;
pub mod breaks;
pub mod folder;
pub mod history;
pub mod vtu;
