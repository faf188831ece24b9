//! The fracture convergence suite: cases whose fracture load has a value
//! the mesh should converge to, run on several mesh levels under the
//! softening interface law and under the seed's brittle springs.
//!
//! * [`griffith`]: mode I growth of a central crack in a plate under
//!   tension, against linear elastic fracture mechanics.
//! * [`beam`]: a notched concrete beam in three-point bending, against a
//!   published experiment.
//!
//! Each run goes on until the platen load has passed its peak and fallen
//! below a fraction of it; what it records is [`Outcome`]: the peak load,
//! the energy balance, the fracture energy dissipated and the crack area
//! created (broken bulk end springs, each `t L / 2`). SI units; tension
//! positive; a platen's load is the force the boundary exerts on the body.

pub mod beam;
pub mod griffith;

use fdem::drive::{Flow, Rules, Stop, drive};
use fdem::run::build;
use fdem::scene::Scene;
use fdem::{Simulation, SolverError};

/// The interface law of a run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Law {
    /// The seed's springs: they carry their force up to the envelope and
    /// break at once.
    Brittle,
    /// The softening law with fracture energies `G_I`, `G_II` (J/m^2).
    Softening { g_i: f64, g_ii: f64 },
}

impl Law {
    /// Its `[interface]` lines.
    pub fn toml(&self) -> String {
        match self {
            Law::Brittle => "law = \"brittle\"\n".into(),
            Law::Softening { g_i, g_ii } => {
                format!("law = \"softening\"\nfracture_energy = {g_i:e}\nfracture_energy_shear = {g_ii:e}\n")
            }
        }
    }

    /// `"brittle"` or `"softening"`.
    pub fn name(&self) -> &'static str {
        match self {
            Law::Brittle => "brittle",
            Law::Softening { .. } => "softening",
        }
    }
}

/// What one run of a case measured.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Outcome {
    pub elements: usize,
    /// The time step, s.
    pub dt: f64,
    pub steps: u64,
    /// Whether the load fell below the stop fraction of its peak (else the
    /// step cap ended the run).
    pub past_peak: bool,
    /// The highest platen load read, N (magnitude), and the platen's
    /// travel at it, m.
    pub peak_load: f64,
    pub peak_travel: f64,
    /// The highest force carried across the crack's line (the normal
    /// forces of its intact end springs, tension positive, read with the
    /// platen load), N, and the platen load at that reading, N. Where the
    /// crack runs, this force falls at once, while the platen's load keeps
    /// rising until the unloading wave reaches it: its peak is the
    /// remote load at which the crack runs, without that overshoot.
    pub section_peak: f64,
    pub platen_at_section_peak: f64,
    /// Energy the softening law dissipated, J (0 for the brittle law).
    pub fracture_energy: f64,
    /// Where the softening law dissipated it, J ([`Dissipation`]; zero
    /// for the brittle law and in runs recorded before it was kept).
    #[serde(default)]
    pub dissipation: Dissipation,
    /// Spring energy released by breaks, J.
    pub broken_energy: f64,
    /// Crack area created: `t L / 2` summed over the broken end springs of
    /// bulk interfaces, m^2.
    pub crack_area: f64,
    /// Of that, the area on the line `on_line` selects, m^2.
    pub crack_area_on_line: f64,
    /// `(work in + initial - stored - dissipated) / (work in + initial)`.
    pub balance_residual: f64,
    /// `[travel m, load N]`, at most [`CURVE_POINTS`] evenly spaced readings.
    pub curve: Vec<[f64; 2]>,
    /// The [`Gauge`]'s opening at each of those readings, m (empty when
    /// the run had no gauge).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub opening: Vec<f64>,
    pub wall_seconds: f64,
}

/// The softening law's dissipated energy by where it went, J: in end
/// springs on the crack's line (`on_line`) or off it, each split into
/// springs that broke (`D = 1`) and springs left damaged. With the broken
/// on-line springs' area `A`, `on_line_broken / (G_I A)` is 1 for a crack
/// opened in pure mode I and more where the springs also slid (up to
/// `G_II / G_I`) or failed under compression.
#[derive(Debug, Clone, Copy, Default, serde::Serialize, serde::Deserialize)]
pub struct Dissipation {
    pub on_line_broken: f64,
    pub on_line_damaged: f64,
    pub off_line_broken: f64,
    pub off_line_damaged: f64,
}

/// Readings of a load curve kept in an [`Outcome`].
pub const CURVE_POINTS: usize = 300;

/// A crack-mouth gauge: the opening is the mean x displacement of the
/// `right` nodes less that of the `left` ones, m.
#[derive(Debug, Clone, Default)]
pub struct Gauge {
    pub left: Vec<u32>,
    pub right: Vec<u32>,
}

impl Gauge {
    /// The exploded nodes at reference point `p`, split by the side of
    /// `x = p[0]` their element lies on: a gauge across a vertical slit
    /// whose mouth is at `p`.
    pub fn across(sim: &Simulation, p: [f64; 2]) -> Gauge {
        let n = &sim.model.nodes;
        let mut g = Gauge::default();
        for i in 0..n.len() {
            let q = n.pos0[i];
            if (q[0] - p[0]).abs() > 1e-9 || (q[1] - p[1]).abs() > 1e-9 {
                continue;
            }
            // An exploded node `3e + k` is corner `k` of element `e`.
            let e = i / 3;
            let cx: f64 = (0..3).map(|k| n.pos0[3 * e + k][0]).sum::<f64>() / 3.0;
            if cx < p[0] { g.left.push(i as u32) } else { g.right.push(i as u32) }
        }
        g
    }

    /// The opening now, m (0 when a side has no node).
    pub fn opening(&self, sim: &Simulation) -> f64 {
        let mean = |ids: &[u32]| {
            ids.iter().map(|&i| sim.model.nodes.displacement(i as usize)[0]).sum::<f64>() / ids.len().max(1) as f64
        };
        if self.left.is_empty() || self.right.is_empty() { 0.0 } else { mean(&self.right) - mean(&self.left) }
    }
}

/// Run `scene` (a platen, `time.stop_below_peak` and `output.history_every`
/// set) until its platen load has fallen below the scene's fraction of its
/// peak, or its step cap; `on_line` says whether a bulk interface (its two
/// reference end points) lies on the line whose crack area is counted apart.
pub fn run(scene: &Scene, on_line: impl Fn([f64; 2], [f64; 2]) -> bool) -> Result<Outcome, String> {
    let (_, sim) = build(scene).map_err(|e| e.to_string())?;
    run_built(scene, sim, on_line, None)
}

/// [`run`] on `sim`, built from `scene` and perhaps set in motion, with
/// the opening of `gauge` read beside the load.
pub fn run_built(
    scene: &Scene,
    mut sim: Simulation,
    on_line: impl Fn([f64; 2], [f64; 2]) -> bool,
    gauge: Option<&Gauge>,
) -> Result<Outcome, String> {
    let start = std::time::Instant::now();
    let platen = sim.platen.ok_or_else(|| format!("{}: no velocity boundary to load through", scene.origin))?;
    let fraction = scene.time.stop_below_peak.ok_or_else(|| format!("{}: no time.stop_below_peak", scene.origin))?;
    let every = scene.output.history_every;
    let mut rules = Rules::until(scene.time.steps).past_peak(platen, fraction, every);
    let line: Vec<usize> = {
        let (ifs, pos0) = (&sim.model.interfaces, &sim.model.nodes.pos0);
        (0..ifs.len())
            .filter(|&i| ifs.flaw[i] == u32::MAX && on_line(pos0[ifs.a[i][0] as usize], pos0[ifs.a[i][1] as usize]))
            .collect()
    };
    let (mut readings, mut peak_travel) = (vec![[0.0, 0.0]], 0.0);
    let mut openings = vec![0.0];
    let (mut section_peak, mut platen_at_section_peak) = (0.0f64, 0.0);
    let mut curve = |sim: &mut Simulation, rules: &Rules| -> Result<Flow, SolverError> {
        if rules.readings.load_now {
            let (f, u) = sim.group_load(platen);
            let travel = u[1].abs();
            if rules.watch().is_some_and(|w| w.peak_step == sim.step) {
                peak_travel = travel;
            }
            readings.push([travel, f[1].abs()]);
            if let Some(g) = gauge {
                openings.push(g.opening(sim));
            }
            let ifs = &sim.model.interfaces;
            let section: f64 = line
                .iter()
                .flat_map(|&i| (0..2).filter(move |&k| ifs.state[i][k].is_intact()).map(move |k| ifs.normal[i][k]))
                .sum();
            if section > section_peak {
                (section_peak, platen_at_section_peak) = (section, f[1].abs());
            }
        }
        Ok(Flow::Continue)
    };
    let stop = drive(&mut sim, &mut rules, &mut [&mut curve]).into_result().map_err(|e| e.to_string())?;
    let watch = *rules.watch().expect("a peak rule");
    let e = sim.energies();
    let m = &sim.model;
    let t = sim.params().elastic.thickness;
    let (mut area, mut on) = (0.0, 0.0);
    let mut dissipation = Dissipation::default();
    for i in 0..m.interfaces.len() {
        if m.interfaces.flaw[i] != u32::MAX {
            continue;
        }
        let a = m.interfaces.a[i];
        let ends = [m.nodes.pos0[a[0] as usize], m.nodes.pos0[a[1] as usize]];
        let broken = m.interfaces.state[i].iter().filter(|s| !s.is_intact()).count() as f64;
        let da = broken * t * m.interfaces.length[i] / 2.0;
        area += da;
        let line = on_line(ends[0], ends[1]);
        if line {
            on += da;
        }
        if let Some(h) = m.interfaces.softening.get(i) {
            for (end, state) in h.iter().zip(&m.interfaces.state[i]) {
                let w = end.dissipated;
                let into = match (line, state.is_intact()) {
                    (true, false) => &mut dissipation.on_line_broken,
                    (true, true) => &mut dissipation.on_line_damaged,
                    (false, false) => &mut dissipation.off_line_broken,
                    (false, true) => &mut dissipation.off_line_damaged,
                };
                *into += w;
            }
        }
    }
    let every_kept = readings.len().div_ceil(CURVE_POINTS).max(1);
    Ok(Outcome {
        elements: m.elements.len(),
        dt: sim.params().step.dt,
        steps: sim.step,
        past_peak: matches!(stop, Stop::PastPeak { .. }),
        peak_load: watch.peak,
        peak_travel,
        section_peak,
        platen_at_section_peak,
        fracture_energy: e.fracture,
        dissipation,
        broken_energy: e.broken,
        crack_area: area,
        crack_area_on_line: on,
        balance_residual: e.balance_residual() / (e.work_in + e.initial).max(f64::MIN_POSITIVE),
        curve: readings.iter().step_by(every_kept).copied().collect(),
        opening: if gauge.is_some() { openings.iter().step_by(every_kept).copied().collect() } else { Vec::new() },
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}
