//! Loads: a block pulled suddenly by 1e-9 to 1e3 times its tensile
//! strength T (and pushed by 1e3 T); below T its top displacement is P1's
//! within `C / beta` plus the round-off of positions, above T it breaks.
//!
//! A 0.1 x 0.2 m block of 4 x 8 cells of the paper's material (beta 50,
//! fracture on, alpha 0.8), bottom roller, the top pulled suddenly by
//! [`LOAD_FACTORS`] (1e-9, 0.4, 3, 1e3 and -1e3) times the tensile strength
//! T = 20 kPa, 4000 steps (20,000 unless quick). Every value finite after
//! every step, and no error. Below the strength (1e-9, 0.4; a sudden load
//! overshoots to at most twice the static stress, 0.8 T): no break, and
//! after relaxing on (to 1e-4, at most 100,000 more steps) the mean top
//! displacement is P1's within `C_BETA / beta + 4 ulp(H) / |u|`. The
//! second term is the resolution of a displacement stored as a position
//! minus its reference: at 1e-9 T the top moves 1.9e-16 m, and
//! ulp(0.2 m) = 2.8e-17 m, so only about one digit survives (measured 0.49
//! of P1 against a bound of 1 +- 0.63), and the relaxation cannot converge
//! there: the spring forces of that rounding, `k ulp` = 2.8e-6 N, are a
//! hundred times the nodal load (unbalanced ratio about 200). Above the
//! strength (3 T, 1e3 T): breaks, all tensile. In compression at 1e3 T:
//! breaks, finite.

use std::time::Instant;

use fdem::Simulation;
use fdem::mesh::generate::structured;

use super::{C_BETA, PAPER_BETA, all_finite, paper_material, relax_to, run_finite};
use crate::p1;

/// One load level on the tension block.
#[derive(Debug, Clone, serde::Serialize)]
pub struct LoadRun {
    /// Top traction over the tensile strength (negative: compression).
    pub factor: f64,
    pub steps: u64,
    pub seconds: f64,
    pub dt_ratio: f64,
    /// Whether every position, velocity, force and stress was finite after
    /// every step taken.
    pub finite: bool,
    pub breaks: usize,
    pub tensile_breaks: usize,
    /// Mean top displacement over the P1 value (the relaxed runs below
    /// the strength; NaN otherwise).
    pub top_over_p1: f64,
    /// Predicted resolution limit of that ratio: 4 ulp(H) / |u_top|, the
    /// round-off of a displacement stored as position minus reference
    /// position.
    pub resolution: f64,
    /// How the run ended.
    pub outcome: String,
}

/// The 0.1 m x 0.2 m block of 4 x 8 cells, fracture on: bottom roller in y
/// (corner pinned in x), the top pulled by `factor` times the tensile
/// strength (20 kPa), local damping 0.8, `steps` steps.
pub fn load_run(factor: f64, steps: u64) -> LoadRun {
    let start = Instant::now();
    let m = paper_material();
    let mesh = structured(0.1, 0.2, 4, 8);
    let mut sim =
        Simulation::from_model(fdem::mesh::explode::explode(&mesh), &m, &crate::springs(&m, PAPER_BETA), 0.8, 1.0);
    let strength = sim.params().springs.tensile_strength;
    for &i in &sim.model.group("bottom").expect("bottom").nodes.clone() {
        sim.model.nodes.fixed[i as usize] |= 0b10;
    }
    for i in 0..sim.model.nodes.len() {
        if sim.model.nodes.pos0[i] == [0.0, 0.0] {
            sim.model.nodes.fixed[i] |= 0b01;
        }
    }
    let traction = factor * strength;
    for &[i, j] in &sim.model.group("top").expect("top").edges.clone() {
        for v in [i, j] {
            sim.model.nodes.ext[v as usize][1] += 0.5 * traction * 0.025 * m.thickness;
        }
    }
    sim.model.nodes.force.copy_from_slice(&sim.model.nodes.ext);
    let reference = p1::solve_like(&mesh, &m, &sim);
    let top_nodes: Vec<u32> = mesh.group("top").expect("top").edges.iter().flatten().copied().collect();
    let p1_top = top_nodes.iter().map(|&v| reference.u[v as usize][1]).sum::<f64>() / top_nodes.len() as f64;
    let (mut finite, mut outcome) = run_finite(&mut sim, steps, |_| {});
    if finite && factor.abs() < 1.0 && sim.breaks.is_empty() {
        // Below the strength: relax on to the static state, as far as the
        // positions can resolve it.
        if let Err(e) = relax_to(&mut sim, 1e-4, 100_000) {
            outcome = format!("ran {} steps; {e}", sim.step);
        } else {
            outcome = format!("relaxed to 1e-4 in {} steps", sim.step);
        }
        finite = all_finite(&sim);
    }
    let top = sim.model.groups.iter().position(|g| g.name == "top").expect("top");
    let g = &sim.model.groups[top];
    let mean_top =
        g.nodes.iter().map(|&i| sim.model.nodes.displacement(i as usize)[1]).sum::<f64>() / g.nodes.len() as f64;
    let ulp = 0.2f64.to_bits();
    let ulp = f64::from_bits(ulp + 1) - 0.2;
    LoadRun {
        factor,
        steps: sim.step,
        seconds: start.elapsed().as_secs_f64(),
        dt_ratio: sim.params().step.dt / sim.params().step.limit,
        finite,
        breaks: sim.breaks.len(),
        tensile_breaks: sim.breaks.iter().filter(|b| b.mode == fdem::model::SpringState::Tension).count(),
        top_over_p1: mean_top / p1_top,
        resolution: 4.0 * ulp / p1_top.abs(),
        outcome,
    }
}

/// Load factors of the load runs: tiny, below the strength (even with the
/// dynamic overshoot of a suddenly applied load, at most twice the static
/// stress), above it, far beyond it in tension and in compression.
pub const LOAD_FACTORS: [f64; 5] = [1e-9, 0.4, 3.0, 1e3, -1e3];

pub fn loads(quick: bool) -> Vec<LoadRun> {
    let steps = if quick { 4_000 } else { 20_000 };
    LOAD_FACTORS.iter().map(|&f| load_run(f, steps)).collect()
}

impl LoadRun {
    /// The bound on `top_over_p1 - 1` below the strength.
    pub fn bound(&self) -> f64 {
        C_BETA / PAPER_BETA + self.resolution
    }

    pub fn passed(&self) -> bool {
        let ran = !self.outcome.starts_with("stopped") && self.finite;
        if self.factor.abs() < 1.0 {
            ran && self.breaks == 0 && (self.top_over_p1 - 1.0).abs() <= self.bound()
        } else if self.factor > 0.0 {
            ran && self.breaks > 0 && self.tensile_breaks > 0
        } else {
            ran && self.breaks > 0
        }
    }
}
