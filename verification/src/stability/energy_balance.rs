//! Energy balance: damped runs, elastic and fracturing, whose work in
//! equals their stored and dissipated energies to 1%.
//!
//! With damping on, `work_in + initial = kinetic + strain +
//! spring + contact + damped + friction + broken` (the solver's
//! `Energies::balance_residual`) within 1% ([`BALANCE_TOL`]) of the
//! largest `work_in + initial` at every sample, and the dissipated terms
//! never negative nor decreasing: the tension block at 0.4 T (elastic), and
//! the small single flaw of [`units_scene`] past wing onset (breaks,
//! friction; the builtin single flaw at 4 mm, 12,000 steps, unless quick).

use std::time::Instant;

use fdem::drive::{Flow, Rules, drive};
use fdem::mesh::generate::structured;
use fdem::{Simulation, SolverError};

use super::{BALANCE_TOL, PAPER_BETA, paper_material, units_scene};

/// The energy balance of a damped run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Balance {
    pub name: String,
    pub elements: usize,
    pub steps: u64,
    pub breaks: usize,
    /// The accumulators at the end, J.
    pub energies: fdem::measure::Energies,
    /// Largest `|balance_residual| / max(work_in + initial)` over the
    /// samples, and the residual at the end over the same scale.
    pub worst: f64,
    pub end: f64,
    /// Whether the dissipated energies (damping, friction, breaking) were
    /// never negative and never decreased between samples.
    pub dissipation_ok: bool,
    pub dt_ratio: f64,
    pub seconds: f64,
    pub error: Option<String>,
}

/// Step `sim` for `steps` steps checking the balance every `every`.
pub fn balance_run(name: &str, mut sim: Simulation, steps: u64, every: u64) -> Balance {
    let start = Instant::now();
    let mut out = Balance {
        name: name.into(),
        elements: sim.model.elements.len(),
        steps: 0,
        breaks: 0,
        energies: sim.energies(),
        worst: 0.0,
        end: 0.0,
        dissipation_ok: true,
        dt_ratio: sim.params().step.dt / sim.params().step.limit,
        seconds: 0.0,
        error: None,
    };
    let (mut scale, mut last) = (0.0f64, [0.0f64; 3]);
    let mut residuals = Vec::new();
    let mut sample = |sim: &mut Simulation, _: &Rules| -> Result<Flow, SolverError> {
        if sim.step.is_multiple_of(every) || sim.step == steps {
            let e = sim.energies();
            let d = [e.damped, e.friction, e.broken];
            if d.iter().zip(&last).any(|(now, before)| *now < 0.0 || now < before) {
                out.dissipation_ok = false;
            }
            last = d;
            scale = scale.max((e.work_in + e.initial).abs()).max(e.total());
            residuals.push(e.balance_residual());
            out.energies = e;
        }
        Ok(Flow::Continue)
    };
    if let Some(e) = drive(&mut sim, &mut Rules::until(steps), &mut [&mut sample]).error {
        out.error = Some(e.to_string());
    }
    out.worst = residuals.iter().fold(0.0f64, |m, r| m.max(r.abs())) / scale;
    out.end = out.energies.balance_residual().abs() / scale;
    out.steps = sim.step;
    out.breaks = sim.breaks.len();
    out.seconds = start.elapsed().as_secs_f64();
    out
}

/// The energy balance of two damped runs: the elastic tension block
/// (suddenly loaded to 0.4 of the strength, alpha = 0.8, no break) and the
/// single-flaw specimen of [`units_scene`] loaded past wing onset (breaks,
/// friction on the flaw and the broken faces).
pub fn balances(quick: bool) -> Vec<Balance> {
    let m = paper_material();
    let mesh = structured(0.1, 0.2, 4, 8);
    let mut sim =
        Simulation::from_model(fdem::mesh::explode::explode(&mesh), &m, &crate::springs(&m, PAPER_BETA), 0.8, 1.0);
    for &i in &sim.model.group("bottom").expect("bottom").nodes.clone() {
        sim.model.nodes.fixed[i as usize] |= 0b10;
    }
    for i in 0..sim.model.nodes.len() {
        if sim.model.nodes.pos0[i] == [0.0, 0.0] {
            sim.model.nodes.fixed[i] |= 0b01;
        }
    }
    let traction = 0.4 * sim.params().springs.tensile_strength;
    for &[i, j] in &sim.model.group("top").expect("top").edges.clone() {
        for v in [i, j] {
            sim.model.nodes.ext[v as usize][1] += 0.5 * traction * 0.025 * m.thickness;
        }
    }
    sim.model.nodes.force.copy_from_slice(&sim.model.nodes.ext);
    let elastic = balance_run("elastic block, alpha 0.8", sim, 20_000, 10);
    let fracture = if quick {
        let scene = fdem::scene::Scene::from_toml(&units_scene(1.0, ""), "balance", std::path::Path::new("."))
            .expect("the units scene is valid");
        let (_, sim) = fdem::run::build(&scene).expect("builds");
        balance_run("small single flaw (5 x 10 cm, 4 mm), alpha 0.8", sim, 6_000, 50)
    } else {
        let text = fdem::scene::builtin::text("single-flaw").expect("the builtin scene").replacen(
            "element_size = 0.0026",
            "element_size = 0.004",
            1,
        );
        let scene = fdem::scene::Scene::from_toml(&text, "single-flaw (4 mm)", std::path::Path::new("."))
            .expect("the builtin scene is valid");
        let (_, sim) = fdem::run::build(&scene).expect("builds");
        balance_run("builtin single flaw at 4 mm, alpha 0.8", sim, 12_000, 50)
    };
    vec![elastic, fracture]
}

impl Balance {
    pub fn passed(&self) -> bool {
        self.error.is_none() && self.worst < BALANCE_TOL && self.dissipation_ok
    }
}
