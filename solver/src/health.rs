//! Checks of a finished run's own health: what a run can say about
//! itself that a user would otherwise not see.
//!
//! * **Energy balance**: `|work_in + initial - (kinetic + potential +
//!   dissipated)|` above [`BALANCE_LIMIT`] (1%) of `work_in + initial`
//!   ([`crate::measure::Energies::balance_residual`]; the tests hold the
//!   embedded scenes and the stability suite's runs to it): the step is too
//!   long for what happens in it, or the loading too violent.
//! * **Quasi-static loading**: for a scene that loads quasi-statically
//!   (`time.initial_velocity = "uniaxial"` or `time.stop_below_peak`), the
//!   kinetic energy at the history row of the highest platen load (once
//!   the load has come down from it: a load still rising has no peak yet)
//!   above [`KINETIC_LIMIT`] (5%) of the elastic energy (strain and
//!   springs) there: the loading is not slow enough for the peak to mean a
//!   strength.
//! * **A burst of breaks**: more than [`BURST_LIMIT`] (5%) of all end
//!   springs broken within [`BURST_STEPS`] steps: the body shattered at
//!   once rather than cracked.

use serde::Serialize;

use crate::interface::Break;
use crate::measure::Energies;
use crate::output::history::History;
use crate::scene::{InitialVelocity, Scene};

/// The share of the energy put in that the balance may miss.
pub const BALANCE_LIMIT: f64 = 0.01;
/// The kinetic over the elastic energy at the peak load of a quasi-static
/// scene above which the loading is not quasi-static.
pub const KINETIC_LIMIT: f64 = 0.05;
/// Steps of the window of [`BURST_LIMIT`].
pub const BURST_STEPS: u64 = 100;
/// The share of all end springs that may break within [`BURST_STEPS`].
pub const BURST_LIMIT: f64 = 0.05;

/// One warning: a short name and what it means and what to change.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Warning {
    pub kind: &'static str,
    pub message: String,
}

/// The warnings of a run that ended with `energies`, `history` and
/// `breaks`, on a model of `interfaces` interfaces; `platen_fy` is the
/// history column of the platen's y load, if there is one.
pub fn check(
    scene: &Scene,
    energies: &Energies,
    history: &History,
    platen_fy: Option<usize>,
    breaks: &[Break],
    interfaces: usize,
) -> Vec<Warning> {
    let mut out = Vec::new();
    let put_in = energies.work_in + energies.initial;
    let missed = energies.balance_residual().abs() / put_in.abs().max(f64::MIN_POSITIVE);
    if put_in != 0.0 && missed > BALANCE_LIMIT {
        out.push(Warning {
            kind: "energy_balance",
            message: format!(
                "the energy balance misses by {:.1}% of the energy put in (at most {:.0}% is expected): the run is not resolving its own motion; lower `[time] safety` or the loading speed, or check the boundary conditions",
                100.0 * missed,
                100.0 * BALANCE_LIMIT
            ),
        });
    }
    let quasi_static = scene.time.initial_velocity == InitialVelocity::Uniaxial || scene.time.stop_below_peak.is_some();
    let column = |name: &str| history.header.iter().position(|h| h == name);
    if quasi_static
        && let (Some(fy), Some(k), Some(s), Some(sp)) =
            (platen_fy, column("kinetic_energy"), column("strain_energy"), column("spring_energy"))
        && let Some((at, row)) = history.rows.iter().enumerate().max_by(|a, b| a.1[fy].abs().total_cmp(&b.1[fy].abs()))
        && at + 1 < history.rows.len()
    {
        let elastic = row[s] + row[sp];
        if elastic > 0.0 && row[k] > KINETIC_LIMIT * elastic {
            out.push(Warning {
                kind: "not_quasi_static",
                message: format!(
                    "at the peak load (step {}) the kinetic energy is {:.0}% of the elastic energy (at most {:.0}% for quasi-static loading): the peak is not a strength; load more slowly (a lower platen speed, or a larger `[time] density_scale` with the same travel per step)",
                    row[0] as u64,
                    100.0 * row[k] / elastic,
                    100.0 * KINETIC_LIMIT
                ),
            });
        }
    }
    let ends = 2 * interfaces;
    if ends > 0 && !breaks.is_empty() {
        let (mut most, mut at, mut first) = (0usize, 0u64, 0usize);
        for (k, b) in breaks.iter().enumerate() {
            while breaks[first].step + BURST_STEPS <= b.step {
                first += 1;
            }
            if k + 1 - first > most {
                (most, at) = (k + 1 - first, breaks[first].step);
            }
        }
        if most as f64 > BURST_LIMIT * ends as f64 {
            out.push(Warning {
                kind: "burst_of_breaks",
                message: format!(
                    "{most} end springs ({:.0}% of all) broke within {BURST_STEPS} steps from step {at}: the body shattered rather than cracked; the loading is too fast or too strong for the springs' strengths",
                    100.0 * most as f64 / ends as f64
                ),
            });
        }
    }
    out
}
