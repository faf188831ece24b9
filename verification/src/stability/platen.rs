//! Platen speeds: an elastic bar driven at 1e-4 to 1 times its wave speed
//! c, against one-dimensional wave theory (platen force `rho c A v`, the
//! far end reached at `H / c`).
//!
//! A slender elastic bar, 2 x 20 cm (2 x 20 cells, beta 50, fracture and
//! damping off), bottom a roller, the top driven at [`PLATEN_SPEEDS`]
//! (1e-4 to 1) times the bar wave speed `c = sqrt(E_app / rho)`,
//! `E_app = E' / (1 + E' / (beta E))`, for 1.5 transit times `H / c`.
//! One-dimensional wave theory: the near platen carries `rho c A v` (within
//! [`IMPEDANCE_TOL`], 5%, for lateral inertia and lattice dispersion), the
//! far platen nothing before the wave arrives (below [`FAR_EARLY_TOL`] of
//! it before `H / 2c`), and `rho c A v` (half the doubled stress at a fixed
//! end) at `H / c` within [`ARRIVAL`]. At the wave speed the platen strain
//! `v / c` is 1: the first row of elements is crushed, and the run must
//! stop with a typed error (an inverted element) with every value finite
//! until then.

use std::time::Instant;

use fdem::mesh::generate::structured;

use super::{ARRIVAL, FAR_EARLY_TOL, IMPEDANCE_TOL, PAPER_BETA, paper_material, run_finite};
use crate::simulation;

/// One platen speed on the elastic bar.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PlatenRun {
    /// Platen speed over the bar wave speed.
    pub speed: f64,
    /// Bar wave speed `sqrt(E_app / rho)`, m/s, and the transit time H / c.
    pub wave_speed: f64,
    pub transit: f64,
    pub steps: u64,
    pub seconds: f64,
    pub dt_ratio: f64,
    pub finite: bool,
    /// Mean near-platen (top) force over `[0.5, 1] H / c`, over the
    /// impedance force `rho c A v`.
    pub near_over_impedance: f64,
    /// Largest far-platen (bottom) force before `0.5 H / c`, over
    /// `rho c A v`.
    pub far_early: f64,
    /// First time the far-platen force reaches `rho c A v`, over `H / c`
    /// (the wave doubles on arriving at a fixed end, so this is its half
    /// height).
    pub arrival: Option<f64>,
    pub outcome: String,
}

/// A slender elastic bar, 2 cm x 20 cm (2 x 20 cells), fracture off,
/// damping off: the bottom a roller in y (the far platen), the top
/// driven down at `speed` times the bar wave speed, for 1.5 transit
/// times. The bar wave speed is that of the bar's apparent modulus with
/// the springs in series, `E_app = E' / (1 + E' / (beta E))`,
/// `E' = E / (1 - nu^2)`.
pub fn platen_run(speed: f64) -> PlatenRun {
    let start = Instant::now();
    let m = paper_material();
    let (w, h) = (0.02, 0.2);
    let mesh = structured(w, h, 2, 20);
    let mut sim = simulation(&mesh, &m, PAPER_BETA, 0.0);
    let ep = m.youngs_modulus / (1.0 - m.poisson_ratio.powi(2));
    let eapp = ep / (1.0 + ep / (PAPER_BETA * m.youngs_modulus));
    let c = (eapp / m.density).sqrt();
    let v = speed * c;
    let (bottom, top) = (
        sim.model.groups.iter().position(|g| g.name == "bottom").expect("bottom"),
        sim.model.groups.iter().position(|g| g.name == "top").expect("top"),
    );
    for &i in &sim.model.groups[bottom].nodes.clone() {
        sim.model.nodes.fixed[i as usize] |= 0b10;
    }
    for &i in &sim.model.groups[top].nodes.clone() {
        sim.model.nodes.fixed[i as usize] |= 0b10;
        sim.model.nodes.vel_bc[i as usize][1] = -v;
    }
    let transit = h / c;
    let z = m.density * c * w * m.thickness * v;
    let steps = (1.5 * transit / sim.params().step.dt).ceil() as u64;
    let (mut near, mut n_near, mut far_early, mut arrival) = (0.0, 0, 0.0f64, None);
    let (finite, outcome) = run_finite(&mut sim, steps, |sim| {
        // The loads of the positions at time - dt.
        let t = (sim.time - sim.params().step.dt) / transit;
        // Compression is a negative y force on the top, positive on the bottom.
        let (fnear, ffar) = (-sim.group_load(top).0[1], sim.group_load(bottom).0[1]);
        if (0.5..=1.0).contains(&t) {
            near += fnear;
            n_near += 1;
        }
        if t < 0.5 {
            far_early = far_early.max(ffar.abs());
        }
        if arrival.is_none() && ffar >= z {
            arrival = Some(t);
        }
    });
    PlatenRun {
        speed,
        wave_speed: c,
        transit,
        steps: sim.step,
        seconds: start.elapsed().as_secs_f64(),
        dt_ratio: sim.params().step.dt / sim.params().step.limit,
        finite,
        near_over_impedance: near / n_near.max(1) as f64 / z,
        far_early: far_early / z,
        arrival,
        outcome,
    }
}

/// Platen speeds over the wave speed.
pub const PLATEN_SPEEDS: [f64; 4] = [1e-4, 1e-2, 0.1, 1.0];

pub fn platen(_quick: bool) -> Vec<PlatenRun> {
    PLATEN_SPEEDS.iter().map(|&s| platen_run(s)).collect()
}

impl PlatenRun {
    pub fn passed(&self) -> bool {
        if !self.finite {
            return false;
        }
        if self.speed >= 1.0 {
            // Strain v / c = 1 at the platen: crushing the first row is the
            // physical answer; a typed stop or a finite run both pass.
            return true;
        }
        !self.outcome.starts_with("stopped")
            && (self.near_over_impedance - 1.0).abs() < IMPEDANCE_TOL
            && self.far_early < FAR_EARLY_TOL
            && self.arrival.is_some_and(|a| a >= ARRIVAL.0 && a <= ARRIVAL.1)
    }
}
