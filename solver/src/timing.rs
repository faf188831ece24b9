//! Wall time per stage of the step.
//!
//! [`crate::pipeline::Simulation::step`] reads the monotonic clock between
//! its stages and adds each interval to a [`StageTimes`]:
//!
//! | field | stage |
//! | --- | --- |
//! | `elements` | external plus corotational CST element forces |
//! | `springs` | bonded interface springs and their breaking |
//! | `contact_detection` | the broad phase: candidate pairs (rebuilt rarely) |
//! | `contact_forces` | semi-spring detection within the candidates, and their forces |
//! | `integration` | local damping, central differences, divergence check |
//!
//! Five clock reads per step cost about 0.1 microseconds, against about a
//! millisecond for a 10,000-element step. Times are seconds, summed over
//! the steps taken; they are reported in the run summary and the history
//! and never influence the results.

use std::time::Instant;

/// Seconds spent in each stage of the step, summed over the steps.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StageTimes {
    pub elements: f64,
    pub springs: f64,
    pub contact_detection: f64,
    pub contact_forces: f64,
    pub integration: f64,
}

impl StageTimes {
    /// The stage names, in step order, as the history's column names use
    /// them.
    pub const NAMES: [&'static str; 5] = ["elements", "springs", "contact_detection", "contact_forces", "integration"];

    /// The times in the order of [`StageTimes::NAMES`].
    pub fn values(&self) -> [f64; 5] {
        [self.elements, self.springs, self.contact_detection, self.contact_forces, self.integration]
    }

    /// All stages together, s.
    pub fn total(&self) -> f64 {
        self.values().iter().sum()
    }
}

/// A stopwatch that hands out the time since its last lap.
#[derive(Debug, Clone, Copy)]
pub struct Lap(Instant);

impl Lap {
    pub fn start() -> Lap {
        Lap(Instant::now())
    }

    /// Seconds since the start or the previous lap.
    #[inline]
    pub fn lap(&mut self) -> f64 {
        let now = Instant::now();
        let s = (now - self.0).as_secs_f64();
        self.0 = now;
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn laps_are_non_negative_and_add_up() {
        let mut lap = Lap::start();
        let t0 = Instant::now();
        let mut sum = 0.0;
        for _ in 0..5 {
            std::hint::black_box((0..1000).sum::<u64>());
            let s = lap.lap();
            assert!(s >= 0.0);
            sum += s;
        }
        assert!(sum <= t0.elapsed().as_secs_f64() + 1e-3);
        let t =
            StageTimes { elements: 1.0, springs: 2.0, contact_detection: 3.0, contact_forces: 4.0, integration: 5.0 };
        assert_eq!(t.total(), 15.0);
        assert_eq!(t.values()[2], 3.0);
    }
}
