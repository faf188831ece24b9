//! Running a scene: mesh it, build the simulation, step it with the output
//! schedule and the quasi-static stop, and write what it produced.
//!
//! The output folder holds `elements.pvd` / `interfaces.pvd` with their
//! `.vtu` frames, `history.csv` (see [`crate::output::history`]) and
//! `summary.json` (the scene as validated, mesh figures, step counts, wall
//! time, why the run stopped). Each is rewritten atomically at every frame,
//! so whatever stops the run, what is on disk is complete and says how far
//! it got; a run that stops writes why as the last line of `history.csv`
//! (`# stop: ...`) and as `stop` in `summary.json`.
//!
//! With `output.checkpoint_every` (or [`RunOptions::checkpoint_every`]) the
//! run also writes `checkpoint.bin` ([`crate::checkpoint`]) every that many
//! steps, and always when it is interrupted ([`RunOptions::interrupt`]).
//! [`RunOptions::resume`] continues a run from its checkpoint in the same
//! output folder: the files it ends with are those of the uninterrupted
//! run, bit for bit, but for the wall times in `summary.json`.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use crate::analysis::cracks::{Coalescence, Onset, Wing, analyse};
use crate::checkpoint::{self, Fingerprint, RunState};
use crate::drive::{Flow, Rules, drive};
use crate::error::{SceneError, SolverError};
use crate::health::{self, Warning};
use crate::measure::Energies;
use crate::mesh::{ConformingMesh, MeshStats, generate, gmsh};
use crate::model::SpringState;
use crate::output::breaks::BreaksFile;
use crate::output::folder;
use crate::output::history::{History, HistoryFile};
use crate::output::{atomic::write_atomic, vtu};
use crate::pipeline::{Params, Simulation};
use crate::scene::{MeshSource, Scene};
use crate::timing::StageTimes;

/// Mesh a scene and build its simulation.
pub fn build(scene: &Scene) -> Result<(ConformingMesh, Simulation), SceneError> {
    let mesh = match &scene.mesh {
        MeshSource::Generated(s) => generate::specimen(s),
        MeshSource::Gmsh(path) => gmsh::read(path),
    }
    .map_err(|source| SceneError::Mesh { file: scene.origin.clone(), source })?;
    let sim = Simulation::new(scene, &mesh)?;
    Ok((mesh, sim))
}

pub use crate::drive::{PeakWatch, Stop};

/// The `# stop: ...` line of `history.csv` (without the `# `): the stop's
/// name, the step, and what it means.
pub fn stop_note(stop: &Stop, step: u64, ratio: f64, checkpoint: &Path) -> String {
    let why = match stop {
        Stop::Steps => "all steps taken".to_string(),
        Stop::Converged => format!("converged (unbalanced-force ratio {ratio:.3e})"),
        Stop::PastPeak { load, peak, fraction } => {
            format!("past the peak (platen load {load:.4e} N, under {fraction} of its peak {peak:.4e} N)")
        }
        Stop::Stalled { ratio, earlier } => {
            format!("stalled (unbalanced-force ratio {ratio:.3e}, a window earlier {earlier:.3e})")
        }
        Stop::Observer(why) | Stop::Error(why) => why.clone(),
        Stop::Interrupted => format!("interrupted; resume with `fdem run --resume {}`", checkpoint.display()),
    };
    format!("stop: {} at step {step}: {why}", stop.name())
}

/// What a run reports at its end, also written as `summary.json`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Summary {
    pub scene: Scene,
    pub mesh: MeshStats,
    pub elements: usize,
    pub nodes: usize,
    pub interfaces: usize,
    pub flaw_interfaces: usize,
    pub params: Params,
    pub steps: u64,
    pub time: f64,
    pub wall_seconds: f64,
    pub element_steps_per_second: f64,
    pub unbalanced_ratio: f64,
    /// With `[damping] search`: the moves the search made.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub searches: Option<u64>,
    /// Springs broken in tension and in shear.
    pub breaks_tension: usize,
    pub breaks_shear: usize,
    /// Energy dissipated by contact friction, J.
    pub friction_work: f64,
    /// The energies of the last state and the energy balance so far.
    pub energies: Energies,
    /// Wall time spent in each stage of the step, s.
    pub stage_times: StageTimes,
    /// Wing onset, wing angles, coalescence (the crack paths themselves are
    /// in `cracks.json`).
    pub onset: Option<Onset>,
    pub wings: Vec<Wing>,
    pub coalescence: Option<Coalescence>,
    pub stop: Stop,
    /// The run's checks of its own health ([`crate::health`]).
    pub warnings: Vec<Warning>,
    /// Where it ran: the threads of the pool, the machine's processor and
    /// the program's version.
    pub threads: usize,
    pub machine: String,
    pub version: String,
}

/// The processor this runs on, as `/proc/cpuinfo` names it (where there
/// is one), and its logical cores.
pub fn machine() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{model}, {cores} logical cores")
}

/// What a run reports as it goes, every few hundred steps.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    pub step: u64,
    /// The step the run goes to (it may stop sooner).
    pub steps: u64,
    /// Simulated time, s.
    pub time: f64,
    /// The platen's y load, N (compression negative), if there is a platen.
    pub load: Option<f64>,
    /// Springs broken so far.
    pub breaks: usize,
    pub elements: usize,
}

/// Options of a run beyond the scene.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub out: PathBuf,
    /// Override `time.steps` (and, on resuming, the step target recorded
    /// in the checkpoint).
    pub steps: Option<u64>,
    /// Override `output.checkpoint_every` (and, on resuming, the interval
    /// recorded in the checkpoint): steps between checkpoints.
    pub checkpoint_every: Option<u64>,
    /// Continue the run from this checkpoint (written by a run of the same
    /// scene into `out`).
    pub resume: Option<PathBuf>,
    /// When this becomes true (a signal handler sets it), the run stops at
    /// the end of the step (or of the next: the first that stores the
    /// fields, [`Rules::fields_every`]), writes a checkpoint and its
    /// files, and reports
    /// [`Stop::Interrupted`].
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Remove the files of another run in `out` first (only those:
    /// [`crate::output::folder`]) instead of refusing the folder.
    pub overwrite: bool,
}

impl RunOptions {
    /// Write to `out`, no other option.
    pub fn new(out: impl Into<PathBuf>) -> RunOptions {
        RunOptions { out: out.into(), ..Default::default() }
    }
}

/// Run a built simulation (or resume it from [`RunOptions::resume`]: then
/// `sim` must be freshly built from `scene`). `progress` is called every
/// few hundred steps. The returned summary is also on disk; on a solver
/// error the files say so and the error is returned after they are
/// written.
///
/// A new run needs a folder of its own ([`folder::claim`]). A resumed run
/// is refused, with nothing changed, when its checkpoint records a run
/// that is complete or when `steps` is below the checkpoint's step. When a
/// run ends other than by an interrupt, a checkpoint it wrote is brought
/// up to its final state and marked complete.
pub fn run(
    scene: &Scene,
    mesh: &ConformingMesh,
    mut sim: Simulation,
    opts: &RunOptions,
    progress: &mut (dyn FnMut(&Progress) + Send),
) -> Result<(Summary, Simulation), SolverError> {
    let out = &opts.out;
    if opts.resume.is_none() {
        folder::claim(out, opts.overwrite)?;
    }
    let names: Vec<&str> = scene.boundaries.iter().map(|b| b.edge.as_str()).collect();
    let mut history = History::new(&sim, &names);
    let mut frames: Vec<(f64, String)> = Vec::new();
    let o = scene.output;
    let mut checkpoint_every = opts.checkpoint_every.or(o.checkpoint_every);
    let checkpoint_file = out.join(checkpoint::FILE_NAME);
    let fingerprint = Fingerprint::of(scene, &sim);
    let mut steps = opts.steps.unwrap_or(scene.time.steps);
    let mut wall_before = 0.0;
    let mut peak = None;
    let resumed = match &opts.resume {
        Some(path) => {
            let state = checkpoint::read(path, scene, &mut sim)?;
            if let Some(r) = state.history.iter().find(|r| r.len() != history.header.len()) {
                return Err(crate::error::CheckpointError::Corrupt {
                    file: path.clone(),
                    reason: format!(
                        "a history row of {} columns, this scene's history has {}",
                        r.len(),
                        history.header.len()
                    ),
                }
                .into());
            }
            let refuse = |reason: String| SolverError::Folder { dir: out.clone(), reason };
            if let Some(done) = &state.complete {
                return Err(refuse(format!(
                    "the run in it is complete ({done}); nothing to resume (start it again with --overwrite)"
                )));
            }
            if let Some(n) = opts.steps
                && n < sim.step
            {
                return Err(refuse(format!(
                    "--steps {n} is below the step {} the checkpoint {} was written at; a resumed run goes on from there",
                    sim.step,
                    path.display()
                )));
            }
            // Frames after the last one the checkpoint lists (the last
            // frame of an interrupted run) are not the resumed run's.
            let listed = state.frames.last().and_then(|(_, n)| n.parse::<u64>().ok()).unwrap_or(0);
            folder::drop_frames_after(out, listed)?;
            history.rows = state.history;
            frames = state.frames;
            wall_before = state.wall_seconds;
            steps = opts.steps.unwrap_or(state.steps);
            checkpoint_every = opts.checkpoint_every.or(state.checkpoint_every);
            peak = state.peak;
            true
        }
        None => false,
    };
    let start = Instant::now();
    // A checkpoint of the run as it stands; `complete` is the stop line of a
    // run that has ended.
    let save =
        |sim: &Simulation, rules: &Rules, history: &History, frames: &[(f64, String)], complete: Option<&str>| {
            let state = RunState {
                steps,
                checkpoint_every,
                history: history.rows.clone(),
                frames: frames.to_vec(),
                wall_seconds: wall_before + start.elapsed().as_secs_f64(),
                peak: rules.watch().copied(),
                complete: complete.map(str::to_string),
            };
            checkpoint::write(&checkpoint_file, sim, &fingerprint, &state)
        };
    let frame_options = vtu::Options::of_scene(scene);
    let frame = |sim: &Simulation, frames: &mut Vec<(f64, String)>| -> Result<(), SolverError> {
        if o.vtu {
            let name = format!("{:06}", sim.step);
            vtu::write_elements(sim, &frame_options, &out.join(format!("elements_{name}.vtu")))?;
            vtu::write_interfaces(sim, &frame_options, &out.join(format!("interfaces_{name}.vtu")))?;
            frames.push((sim.time, name));
            let list = |kind: &str| frames.iter().map(|(t, n)| (*t, format!("{kind}_{n}.vtu"))).collect::<Vec<_>>();
            vtu::write_pvd(&out.join("elements.pvd"), &list("elements"))?;
            vtu::write_pvd(&out.join("interfaces.pvd"), &list("interfaces"))?;
        }
        Ok(())
    };
    let history_csv = out.join("history.csv");
    if !resumed {
        history.record(&sim);
    } else if o.vtu {
        // The frames the checkpoint lists, and no later one.
        let list = |kind: &str| frames.iter().map(|(t, n)| (*t, format!("{kind}_{n}.vtu"))).collect::<Vec<_>>();
        vtu::write_pvd(&out.join("elements.pvd"), &list("elements"))?;
        vtu::write_pvd(&out.join("interfaces.pvd"), &list("interfaces"))?;
    }
    let mut history_file = HistoryFile::start(&history_csv, &history)?;
    let mut breaks_file = BreaksFile::start(&out.join("breaks.csv"), &sim.breaks, &sim.onsets)?;
    if !resumed {
        frame(&sim, &mut frames)?;
    }
    // The fields (stresses, strains, spring forces) are read at history
    // rows, frames and checkpoints only.
    let reads = [Some(o.history_every), Some(o.every), checkpoint_every];
    let fields_every = reads.into_iter().flatten().fold(0, gcd).max(1);
    let mut rules =
        Rules::of_scene(scene, &sim, Some(steps)).interrupt(opts.interrupt.clone()).fields_every(fields_every);
    // A resumed run's peak so far.
    if let (Some(p), Some(watch)) = (&mut rules.peak, peak) {
        p.watch = watch;
    }
    let progress_every = (steps / 200).max(1);
    let mut outputs = |sim: &mut Simulation, rules: &Rules| -> Result<Flow, SolverError> {
        let s = sim.step;
        if s.is_multiple_of(o.history_every) {
            history.record(sim);
            history_file.append(history.rows.last().expect("just recorded"))?;
            breaks_file.append(&sim.breaks, &sim.onsets)?;
        }
        if s.is_multiple_of(o.every) {
            frame(sim, &mut frames)?;
        }
        if s.is_multiple_of(progress_every) {
            let load = sim.platen.map(|g| sim.group_load(g).0[1]);
            let elements = sim.model.elements.len();
            progress(&Progress { step: s, steps, time: sim.time, load, breaks: sim.breaks.len(), elements });
        }
        if checkpoint_every.is_some_and(|n| s.is_multiple_of(n)) {
            save(sim, rules, &history, &frames, None)?;
        }
        Ok(Flow::Continue)
    };
    let outcome = drive(&mut sim, &mut rules, &mut [&mut outputs]);
    let (mut stop, mut result) = (outcome.stop, outcome.error.map_or(Ok(()), Err));
    if stop == Stop::Interrupted
        && let Err(e) = save(&sim, &rules, &history, &frames, None)
    {
        stop = Stop::Error(e.to_string());
        result = Err(e);
    }
    let wall = wall_before + start.elapsed().as_secs_f64();
    let note = stop_note(&stop, sim.step, sim.unbalanced_ratio(), &checkpoint_file);
    // The closing writes; after an error they are made as far as they can
    // be, and the error that stopped the run is the one returned.
    let written = (|| -> Result<Summary, SolverError> {
        let last_row = |history: &mut History, file: &mut HistoryFile| -> Result<(), SolverError> {
            if history.rows.last().map(|r| r[0] as u64) != Some(sim.step) {
                history.record(&sim);
                file.append(history.rows.last().expect("just recorded"))?;
            }
            Ok(())
        };
        if stop == Stop::Interrupted {
            // The state is in the checkpoint; the history and a last frame
            // show where the run stopped (a resumed run cuts both back to
            // the checkpoint's step).
            last_row(&mut history, &mut history_file)?;
            if o.vtu && frames.last().map(|f| f.1.as_str()) != Some(format!("{:06}", sim.step).as_str()) {
                let mut shown = frames.clone();
                frame(&sim, &mut shown)?;
            }
        } else if result.is_ok() {
            last_row(&mut history, &mut history_file)?;
            if o.vtu && frames.last().map(|f| f.1.as_str()) != Some(format!("{:06}", sim.step).as_str()) {
                frame(&sim, &mut frames)?;
            }
        }
        // After an error: the last good frames stay; the history up to the
        // failure is valid.
        history_file.finish(&note)?;
        breaks_file.append(&sim.breaks, &sim.onsets)?;
        if stop != Stop::Interrupted && checkpoint_file.exists() {
            save(&sim, &rules, &history, &frames, Some(&note))?;
        }
        let m = &sim.model;
        let report = analyse(m, &sim.breaks);
        write_atomic(&out.join("cracks.json"), |w| {
            serde_json::to_writer_pretty(&mut *w, &report).map_err(std::io::Error::other)?;
            std::io::Write::write_all(w, b"\n")
        })?;
        let summary = Summary {
            scene: scene.clone(),
            mesh: mesh.stats(),
            elements: m.elements.len(),
            nodes: m.nodes.len(),
            interfaces: m.interfaces.len(),
            flaw_interfaces: m.interfaces.flaw.iter().filter(|&&f| f != u32::MAX).count(),
            params: sim.params,
            steps: sim.step,
            time: sim.time,
            wall_seconds: wall,
            element_steps_per_second: m.elements.len() as f64 * sim.step as f64 / wall.max(1e-9),
            unbalanced_ratio: sim.unbalanced_ratio(),
            searches: sim.search.as_ref().map(|s| s.searches),
            breaks_tension: sim.breaks.iter().filter(|b| b.mode == SpringState::Tension).count(),
            breaks_shear: sim.breaks.iter().filter(|b| b.mode == SpringState::Shear).count(),
            friction_work: sim.friction_work,
            energies: sim.energies(),
            stage_times: sim.stage_times,
            onset: report.onset,
            wings: report.wings.clone(),
            coalescence: report.coalescence.clone(),
            warnings: Vec::new(),
            threads: rayon::current_num_threads(),
            machine: machine(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            stop,
        };
        let platen_fy = sim.platen.and_then(|g| {
            let name = format!("{}_fy", sim.model.groups[g].name);
            history.header.iter().position(|h| *h == name)
        });
        let summary = Summary {
            warnings: health::check(scene, &summary.energies, &history, platen_fy, &sim.breaks, m.interfaces.len()),
            ..summary
        };
        write_summary(&summary, &out.join("summary.json"))?;
        Ok(summary)
    })();
    result?;
    written.map(|summary| (summary, sim))
}

fn write_summary(s: &Summary, path: &Path) -> Result<(), SolverError> {
    write_atomic(path, |w| {
        serde_json::to_writer_pretty(&mut *w, s).map_err(std::io::Error::other)?;
        std::io::Write::write_all(w, b"\n")
    })
}

/// Greatest common divisor (`gcd(0, b) = b`).
fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 { a } else { gcd(b, a % b) }
}
