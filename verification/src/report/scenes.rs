//! The paper's crack cases: the embedded scenes, stepped by hand (no
//! ParaView output), with the platen stress and strain every 50 steps, the
//! break events, snapshots of the positions and spring states at the steps
//! the figures show, and the crack analysis at the end
//! ([`fdem::analysis::cracks`]).
//!
//! Platen stress and strain are compressive positive here (the solver's
//! convention is tension positive): stress `-f_y / (w t)` on the top
//! platen, strain `(u_y(bottom) - u_y(top)) / H` from the platens' mean
//! displacements.

use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use fdem::analysis::cracks::analyse;
use fdem::drive::{Flow, Rules, Stop, drive};
use fdem::model::SpringState;
use fdem::run::build;
use fdem::scene::{MeshSource, Scene, builtin};
use serde::Serialize;

use super::{Progress, ReportError};

/// The maximum tangential stress prediction of the wing angle for a closed
/// sliding flaw, degrees from the flaw plane.
pub const MTS_WING_ANGLE: f64 = 70.5;

/// What the paper reports for a scene (section 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Paper {
    /// No crack growth in the first 2000 steps, tensile wings by 4000.
    SingleFlaw,
    /// Wings first, then tensile coalescence between 6000 and 8000 steps.
    EnEchelon,
    None,
}

/// One scene of the report (from the report's plan, [`super::plan`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SceneRun {
    /// Embedded scene name.
    pub builtin: String,
    /// Exact text replacements in the scene's TOML, each checked to apply.
    pub edits: Vec<(String, String)>,
    /// Steps, overriding `time.steps`.
    pub steps: Option<u64>,
    /// Steps at which the crack pattern is drawn.
    pub crack_steps: Vec<u64>,
    /// Steps at which the horizontal displacement field is drawn.
    pub field_steps: Vec<u64>,
    pub paper: Paper,
    /// How this run differs from the embedded scene, for the page.
    pub note: String,
}

/// One row of a scene's events table.
#[derive(Debug, Clone, Serialize)]
pub struct EventRow {
    pub quantity: String,
    pub value: Option<f64>,
    pub unit: String,
    pub detail: String,
    /// The paper's report or the theory's prediction.
    pub paper: String,
    /// `"yes"`, `"no"` or `"-"` (nothing to compare).
    pub agrees: String,
}

/// One wing crack.
#[derive(Debug, Clone, Serialize)]
pub struct WingRow {
    pub tip: usize,
    pub flaw: u32,
    /// `"upper"` or `"lower"` tip of its flaw.
    pub end: String,
    pub angle_deg: f64,
    /// The step the initiation angle was measured at.
    pub angle_step: u64,
    pub mts_prediction_deg: f64,
    pub difference_deg: f64,
    pub path_interfaces: usize,
    pub length_m: f64,
    pub end_orientation_deg: Option<f64>,
    /// The step the wing reached its flaw's length and its end orientation
    /// was taken; `None` if it has not (then of the path at the end).
    pub end_step: Option<u64>,
}

/// Contact figures, for scenes with active contact faces.
#[derive(Debug, Clone, Serialize)]
pub struct ContactStats {
    pub active_faces: usize,
    pub candidate_pairs: usize,
    pub contacts_last_step: usize,
    pub max_contacts: usize,
    pub broad_phase_builds: u64,
    pub friction_work_joules: f64,
}

/// Figure file names in `figures/`.
#[derive(Debug, Clone, Default, Serialize)]
pub struct SceneFigures {
    pub cracks: Option<String>,
    pub fields: Option<String>,
    pub stress_strain: Option<String>,
    pub breaks: Option<String>,
}

/// What a scene run gives, as in `report.json`.
#[derive(Debug, Clone, Serialize)]
pub struct SceneResult {
    pub name: String,
    pub description: String,
    pub note: String,
    pub elements: usize,
    pub interfaces: usize,
    pub flaw_interfaces: usize,
    pub steps: u64,
    /// Time step and its computed stability limit, s of simulated time.
    pub dt: f64,
    pub dt_limit: f64,
    pub width_m: f64,
    pub height_m: f64,
    /// Whether the scene can fracture (flaws or breaks): the page shows a
    /// crack section only then.
    pub fracture: bool,
    pub breaks_tension: usize,
    pub breaks_shear: usize,
    pub peak_stress_kpa: f64,
    pub peak_step: u64,
    pub events: Vec<EventRow>,
    pub wings: Vec<WingRow>,
    pub contact: Option<ContactStats>,
    pub crack_steps: Vec<u64>,
    pub field_steps: Vec<u64>,
    pub figures: SceneFigures,
    pub wall_seconds: f64,
    pub element_steps_per_second: f64,
}

/// The state at one step, for the figures.
#[derive(Debug, Clone)]
pub struct Snapshot {
    pub step: u64,
    pub pos: Vec<[f64; 2]>,
    pub state: Vec<[SpringState; 2]>,
}

/// One history row (every 50 steps).
#[derive(Debug, Clone, Copy)]
pub struct HistoryRow {
    pub step: u64,
    pub strain: f64,
    pub stress_kpa: f64,
    pub breaks_tension: usize,
    pub breaks_shear: usize,
}

/// What the figures need beyond the JSON.
#[derive(Debug, Clone)]
pub struct SceneData {
    pub pos0: Vec<[f64; 2]>,
    /// Side `a` node pairs of each interface, and whether it is a flaw face.
    pub iface_nodes: Vec<[u32; 2]>,
    pub iface_flaw: Vec<bool>,
    pub snapshots: Vec<Snapshot>,
    pub history: Vec<HistoryRow>,
    /// Each break: step, tensile?, strain and platen stress (kPa) there.
    pub breaks: Vec<(u64, bool, f64, f64)>,
    /// Steps the paper names, with what it says there.
    pub paper_marks: Vec<(u64, String)>,
}

const HISTORY_EVERY: u64 = 50;

fn scene_err(scene: &str, reason: impl std::fmt::Display) -> ReportError {
    ReportError::Scene { scene: scene.into(), reason: reason.to_string() }
}

/// The scene of `run`: the embedded text with its edits.
pub fn load(run: &SceneRun) -> Result<Scene, ReportError> {
    let name = run.builtin.as_str();
    let mut text = builtin::text(name).ok_or_else(|| scene_err(name, "no such embedded scene"))?.to_string();
    for (from, to) in &run.edits {
        if !text.contains(from.as_str()) {
            return Err(scene_err(name, format!("no `{from}` in the scene text to replace")));
        }
        text = text.replacen(from.as_str(), to, 1);
    }
    Scene::from_toml(&text, &format!("builtin:{name}"), Path::new(".")).map_err(|e| scene_err(name, e))
}

/// Run the scenes side by side on the thread pool, each a task of its
/// own whose steps take the threads the others leave free: on two cores
/// the two paper cases first step one core each, and the longer one takes
/// both once the other is done. A step's result is the same bits on any
/// number of threads ([`fdem::Simulation::step`]), so every number but the
/// wall times is what the scenes give one after the other; a scene's wall
/// time and element-steps per second are then shares of the machine, not
/// a benchmark (the scenes bench times each scene alone). The progress
/// bar counts the steps of all scenes; the results come in the order of
/// `runs`, and the first error in that order is returned.
pub fn run_all(runs: &[SceneRun], progress: &dyn Progress) -> Result<Vec<(SceneResult, SceneData)>, ReportError> {
    use rayon::prelude::*;
    if runs.is_empty() {
        return Ok(Vec::new());
    }
    let scenes = runs.iter().map(load).collect::<Result<Vec<Scene>, ReportError>>()?;
    let budgets: Vec<u64> = runs.iter().zip(&scenes).map(|(r, s)| budget(r, s)).collect();
    let names: Vec<&str> = runs.iter().map(|r| r.builtin.as_str()).collect();
    progress.start(&format!("scenes {}, side by side", names.join(", ")), budgets.iter().sum());
    let done: Vec<AtomicU64> = runs.iter().map(|_| AtomicU64::new(0)).collect();
    let start = Instant::now();
    let results: Vec<_> = runs
        .par_iter()
        .enumerate()
        .with_max_len(1)
        .map(|(i, r)| {
            let tick = |step: u64| {
                done[i].store(step, Ordering::Relaxed);
                progress.set(done.iter().map(|d| d.load(Ordering::Relaxed)).sum());
            };
            let out = run(r, &scenes[i], progress, &tick);
            // A scene that stopped before its budget counts as done.
            tick(budgets[i]);
            out
        })
        .collect();
    let results = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    progress.finish(&format!("scenes: {} side by side, {:.1} s", results.len(), start.elapsed().as_secs_f64()));
    Ok(results)
}

/// The steps `run` may take of `scene` (its own, unless the run sets them).
fn budget(run: &SceneRun, scene: &Scene) -> u64 {
    run.steps.unwrap_or(scene.time.steps)
}

/// Run one scene, `scene` as [`load`] read it for `run`, passing its step
/// to `tick` every 500 steps and noting its start and end on `progress`.
pub fn run(
    run: &SceneRun,
    scene: &Scene,
    progress: &dyn Progress,
    tick: &(dyn Fn(u64) + Sync),
) -> Result<(SceneResult, SceneData), ReportError> {
    let name = scene.name.clone();
    let (width, height) = match &scene.mesh {
        MeshSource::Generated(s) => (s.width, s.height),
        MeshSource::Gmsh(_) => return Err(scene_err(&name, "the report draws generated specimens only")),
    };
    let thickness = scene.material.thickness;
    let start = Instant::now();
    let (_, mut sim) = build(scene).map_err(|e| scene_err(&name, e))?;
    let steps = budget(run, scene);
    let group = |g: &str| sim.model.groups.iter().position(|x| x.name == g);
    let (top, bottom) = (
        group("top").ok_or_else(|| scene_err(&name, "no top edge"))?,
        group("bottom").ok_or_else(|| scene_err(&name, "no bottom edge"))?,
    );
    // Compressive stress from the load on the platen that break records
    // carry (the first velocity boundary): the top one pushes down, the
    // bottom one up.
    let platen_sign = match sim.platen {
        Some(g) if g == bottom => 1.0,
        _ => -1.0,
    };
    let area = width * thickness;
    let pos0 = sim.model.nodes.pos0.clone();
    let ifs = &sim.model.interfaces;
    let iface_nodes = ifs.a.clone();
    let iface_flaw: Vec<bool> = ifs.flaw.iter().map(|&f| f != u32::MAX).collect();
    let mut snap_steps: Vec<u64> =
        run.crack_steps.iter().chain(&run.field_steps).copied().filter(|&s| s <= steps).collect();
    snap_steps.sort_unstable();
    snap_steps.dedup();

    let mut history = Vec::new();
    let mut snapshots = Vec::new();
    let (mut nt, mut ns, mut counted) = (0usize, 0usize, 0usize);
    let mut max_contacts = 0usize;
    let record = |sim: &fdem::Simulation, nt: usize, ns: usize| {
        let (ft, ut) = sim.group_load(top);
        let (_, ub) = sim.group_load(bottom);
        HistoryRow {
            step: sim.step,
            strain: (ub[1] - ut[1]) / height,
            stress_kpa: -ft[1] / area * 1e-3,
            breaks_tension: nt,
            breaks_shear: ns,
        }
    };
    history.push(record(&sim, 0, 0));
    // The scene's own stops, as the `fdem` program's: past the peak on the
    // platen's load read at each of its history rows.
    // (The observer below reads positions, loads and spring states only.)
    let mut rules = Rules::of_scene(scene, &sim, Some(steps)).fields_every(HISTORY_EVERY);
    progress.note(&format!("scene {name} ({} elements) ...", sim.model.elements.len()));
    let mut observe = |sim: &mut fdem::Simulation, _: &Rules| -> Result<Flow, fdem::SolverError> {
        for b in &sim.breaks[counted..] {
            if b.mode == SpringState::Tension {
                nt += 1;
            } else {
                ns += 1;
            }
        }
        counted = sim.breaks.len();
        if sim.step.is_multiple_of(HISTORY_EVERY) || sim.step == steps {
            history.push(record(sim, nt, ns));
            max_contacts = max_contacts.max(sim.contacts.contact_count());
        }
        if snap_steps.binary_search(&sim.step).is_ok() {
            snapshots.push(Snapshot {
                step: sim.step,
                pos: sim.model.nodes.pos.clone(),
                state: sim.model.interfaces.state.clone(),
            });
        }
        if sim.step.is_multiple_of(500) {
            tick(sim.step);
        }
        Ok(Flow::Continue)
    };
    let outcome = drive(&mut sim, &mut rules, &mut [&mut observe]);
    if let Some(e) = outcome.error {
        return Err(scene_err(&name, e));
    }
    if matches!(outcome.stop, Stop::PastPeak { .. }) && history.last().map(|r| r.step) != Some(sim.step) {
        history.push(record(&sim, nt, ns));
    }
    let wall = start.elapsed().as_secs_f64();
    let report = analyse(&sim.model, &sim.breaks);
    let strain_at = |step: u64| {
        let i = history.partition_point(|r| r.step <= step);
        match (i.checked_sub(1).map(|k| history[k]), history.get(i)) {
            (Some(a), Some(b)) => {
                a.strain + (b.strain - a.strain) * (step - a.step) as f64 / (b.step - a.step).max(1) as f64
            }
            (Some(a), None) => a.strain,
            (None, _) => 0.0,
        }
    };
    let breaks: Vec<(u64, bool, f64, f64)> = sim
        .breaks
        .iter()
        .map(|b| (b.step, b.mode == SpringState::Tension, strain_at(b.step), platen_sign * b.platen_load / area * 1e-3))
        .collect();
    let peak = history.iter().max_by(|a, b| a.stress_kpa.total_cmp(&b.stress_kpa)).copied().expect("history");
    let flaws = iface_flaw.iter().any(|&f| f);
    let fracture = sim.params().springs.fracture && (flaws || !sim.breaks.is_empty());

    // Wings, labelled by the tip's end of its flaw.
    let mut wings = Vec::new();
    for w in &report.wings {
        let tip = report.tips[w.tip];
        let other = report.tips.iter().filter(|t| t.flaw == tip.flaw).map(|t| t.pos[1]).fold(tip.pos[1], f64::min);
        let end = if tip.pos[1] > other { "upper" } else { "lower" };
        wings.push(WingRow {
            tip: w.tip,
            flaw: tip.flaw,
            end: end.into(),
            angle_deg: w.angle,
            angle_step: w.angle_step,
            mts_prediction_deg: MTS_WING_ANGLE,
            difference_deg: w.angle - MTS_WING_ANGLE,
            path_interfaces: w.path_interfaces,
            length_m: w.length,
            end_orientation_deg: w.end_orientation,
            end_step: w.end_step,
        });
    }
    let breaks_before = |s: u64| sim.breaks.iter().filter(|b| b.step <= s).count();
    let mut events = Vec::new();
    let yes_no = |b: bool| if b { "yes" } else { "no" }.to_string();
    if fracture {
        let onset = report.onset;
        let paper_onset = match run.paper {
            Paper::SingleFlaw => "after step 2000, by step 4000",
            Paper::EnEchelon => "wings first (before coalescence)",
            Paper::None => "-",
        };
        let onset_agrees = match (run.paper, onset) {
            (Paper::SingleFlaw, Some(o)) => yes_no(o.step > 2000 && o.step <= 4000),
            (Paper::SingleFlaw, None) => "no".into(),
            (Paper::EnEchelon, Some(o)) => yes_no(report.coalescence.as_ref().is_none_or(|c| o.step < c.step)),
            _ => "-".into(),
        };
        events.push(EventRow {
            quantity: "wing onset (first tensile break at a tip), step".into(),
            value: onset.map(|o| o.step as f64),
            unit: "step".into(),
            detail: onset
                .map(|o| {
                    let t = report.tips[o.tip];
                    format!("flaw {} tip at ({:.4}, {:.4}) m", t.flaw, t.pos[0], t.pos[1])
                })
                .unwrap_or_else(|| "no wing onset in this run".into()),
            paper: paper_onset.into(),
            agrees: onset_agrees,
        });
        events.push(EventRow {
            quantity: "platen load at onset".into(),
            value: onset.map(|o| o.platen_load.abs()),
            unit: "N".into(),
            detail: onset
                .map(|o| format!("{:.2} kPa on the platen", o.platen_load.abs() / area * 1e-3))
                .unwrap_or_default(),
            paper: "not reported".into(),
            agrees: "-".into(),
        });
        if run.paper == Paper::SingleFlaw {
            events.push(EventRow {
                quantity: "breaks by step 2000".into(),
                value: Some(breaks_before(2000) as f64),
                unit: "springs".into(),
                detail: String::new(),
                paper: "none (no crack growth)".into(),
                agrees: yes_no(breaks_before(2000) == 0),
            });
            events.push(EventRow {
                quantity: "breaks by step 4000".into(),
                value: Some(breaks_before(4000) as f64),
                unit: "springs".into(),
                detail: String::new(),
                paper: "wings at the tips".into(),
                agrees: yes_no(breaks_before(4000) > 0),
            });
        }
        for w in &wings {
            events.push(EventRow {
                quantity: format!("wing angle from the flaw plane, flaw {} {} tip", w.flaw, w.end),
                value: Some(w.angle_deg),
                unit: "deg".into(),
                detail: format!("{} path interfaces, {:.1} mm long", w.path_interfaces, w.length_m * 1e3),
                paper: format!("{MTS_WING_ANGLE} (maximum tangential stress, closed sliding flaw)"),
                agrees: yes_no((w.angle_deg - MTS_WING_ANGLE).abs() <= 15.0),
            });
        }
        if report.tips.iter().map(|t| t.flaw).max() > report.tips.iter().map(|t| t.flaw).min() {
            let c = report.coalescence.as_ref();
            let in_window = c.is_some_and(|c| (6000..=8000).contains(&c.step));
            events.push(EventRow {
                quantity: "coalescence through the bridge, step".into(),
                value: c.map(|c| c.step as f64),
                unit: "step".into(),
                detail: c
                    .map(|c| format!("flaws {} and {}", c.flaws[0], c.flaws[1]))
                    .unwrap_or_else(|| "no coalescence in this run".into()),
                paper: if run.paper == Paper::EnEchelon { "between 6000 and 8000" } else { "-" }.into(),
                agrees: if run.paper == Paper::EnEchelon { yes_no(in_window) } else { "-".into() },
            });
            events.push(EventRow {
                quantity: "coalescence mode (breaks on the linking path)".into(),
                value: None,
                unit: String::new(),
                detail: c
                    .map(|c| format!("{} ({} tensile, {} shear)", c.mode, c.tension, c.shear))
                    .unwrap_or_else(|| "-".into()),
                paper: if run.paper == Paper::EnEchelon { "tensile" } else { "-" }.into(),
                agrees: if run.paper == Paper::EnEchelon {
                    yes_no(c.is_some_and(|c| c.mode == "tensile"))
                } else {
                    "-".into()
                },
            });
        }
    }
    let c = &sim.contacts;
    let contact = (!c.active.is_empty()).then_some(ContactStats {
        active_faces: c.active.len(),
        candidate_pairs: c.pairs.len(),
        contacts_last_step: c.contact_count(),
        max_contacts,
        broad_phase_builds: c.builds,
        friction_work_joules: sim.friction_work,
    });
    let paper_marks = match run.paper {
        Paper::SingleFlaw => vec![(2000, "paper: no growth yet".into()), (4000, "paper: wings".into())],
        Paper::EnEchelon => vec![(6000, "paper: coalescence from".into()), (8000, "paper: coalescence by".into())],
        Paper::None => vec![],
    };
    let elements = sim.model.elements.len();
    let result = SceneResult {
        name: name.clone(),
        description: scene.description.clone(),
        note: run.note.clone(),
        elements,
        interfaces: sim.model.interfaces.len(),
        flaw_interfaces: iface_flaw.iter().filter(|&&f| f).count(),
        steps: sim.step,
        dt: sim.params().step.dt,
        dt_limit: sim.params().step.limit,
        width_m: width,
        height_m: height,
        fracture,
        breaks_tension: nt,
        breaks_shear: ns,
        peak_stress_kpa: peak.stress_kpa,
        peak_step: peak.step,
        events,
        wings,
        contact,
        crack_steps: run.crack_steps.iter().copied().filter(|&s| s <= sim.step).collect(),
        field_steps: run.field_steps.iter().copied().filter(|&s| s <= sim.step).collect(),
        figures: SceneFigures::default(),
        wall_seconds: wall,
        element_steps_per_second: elements as f64 * sim.step as f64 / wall.max(1e-9),
    };
    progress.note(&format!("scene {name}: {} steps, {} tensile and {} shear breaks, {wall:.1} s", sim.step, nt, ns));
    let data = SceneData { pos0, iface_nodes, iface_flaw, snapshots, history, breaks, paper_marks };
    Ok((result, data))
}
