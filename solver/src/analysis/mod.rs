//! Analysis of a run's results: crack paths, wing-crack onset and angle,
//! coalescence of flaws.

pub mod cracks;
