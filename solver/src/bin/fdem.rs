//! The `fdem` command-line program.
//!
//! Exit codes: 0 done; 1 an error (the message says what and where);
//! 2 a command-line usage error; 3 the run finished but warned and
//! `--strict` was given; 130 interrupted (SIGINT or SIGTERM), with a
//! checkpoint to resume from.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use fdem::checkpoint;
use fdem::run::{Progress, RunOptions, Stop, build, run};
use fdem::scene::{Scene, builtin};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

#[derive(Parser)]
#[command(name = "fdem", version, about = "2D combined finite-discrete element solver for crack propagation in rock")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene: a TOML file, or `builtin:NAME` (default: builtin:single-flaw).
    ///
    /// SIGINT (Ctrl-C) or SIGTERM stops the run at the end of the step with
    /// a checkpoint and all its files written (a second signal ends it at
    /// once); `--resume` continues it.
    Run {
        /// Scene file or `builtin:NAME` (on `--resume`, default: the scene
        /// recorded in the checkpoint).
        scene: Option<String>,
        /// Output folder (default: out/<scene file stem>, out/<NAME> for
        /// `builtin:NAME`; on `--resume`, the checkpoint's folder). A folder
        /// that holds another run's files is refused (see `--overwrite`).
        #[arg(short, long)]
        out: Option<PathBuf>,
        /// Remove the files of the run already in the output folder (only
        /// those) before starting.
        #[arg(long)]
        overwrite: bool,
        /// Exit with code 3 when the run warns about its own health
        /// (energy balance, quasi-static loading, a burst of breaks).
        #[arg(long)]
        strict: bool,
        /// Threads of the thread pool (default: the machine's cores).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
        threads: Option<u64>,
        /// Number of steps, overriding the scene's `time.steps` (on
        /// `--resume`, the step target of the interrupted run).
        #[arg(long)]
        steps: Option<u64>,
        /// Write `checkpoint.bin` every N steps, overriding the scene's
        /// `output.checkpoint_every` (on `--resume`, the interrupted run's).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
        checkpoint_every: Option<u64>,
        /// Continue a run from its checkpoint: the checkpoint file, or the
        /// output folder that holds `checkpoint.bin`.
        #[arg(long, value_name = "PATH")]
        resume: Option<PathBuf>,
        /// Validate and mesh only; print the figures and do not step.
        #[arg(long)]
        check: bool,
    },
    /// List the embedded scenes.
    Scenes,
    /// Print an embedded scene's TOML, as a starting point for your own.
    Show { name: String },
    /// Draw a run's figures into DIR/figures/: the crack pattern
    /// (cracks.png), the platen load against its travel (load.png), the
    /// breaks against step (breaks.png) and the displacement magnitude at
    /// the last frame (displacement.png).
    Plot {
        /// The run's output folder.
        dir: PathBuf,
        /// Steps of the crack pattern, comma-separated (default: the last
        /// frame's step and three evenly spaced before it).
        #[arg(long, value_name = "STEPS")]
        steps: Option<String>,
    },
}

fn load(spec: &str) -> Result<Scene> {
    Ok(match spec.strip_prefix("builtin:") {
        Some(name) => builtin::load(name)?,
        None => Scene::from_file(std::path::Path::new(spec))?,
    })
}

/// An error's message and its causes, each once: a cause whose text the
/// message before it already holds is left out.
fn chain(e: &anyhow::Error) -> String {
    let mut out = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !out.contains(&c) {
            out.push_str(": ");
            out.push_str(&c);
        }
    }
    out
}

fn main() -> ExitCode {
    match main_inner() {
        Ok(code) => code,
        Err(e) => {
            // The message only: user errors need no backtrace, whatever
            // RUST_BACKTRACE says.
            eprintln!("error: {}", chain(&e));
            ExitCode::from(1)
        }
    }
}

/// A line of progress for a log, at most every ten seconds.
struct LogProgress {
    /// Ten seconds, or `FDEM_PROGRESS_SECONDS`.
    every: Duration,
    start: Instant,
    last: Instant,
    first_step: Option<u64>,
}

impl LogProgress {
    fn line(&mut self, p: &Progress) {
        let now = Instant::now();
        let first = *self.first_step.get_or_insert(p.step);
        if now.duration_since(self.last) < self.every {
            return;
        }
        self.last = now;
        let wall = now.duration_since(self.start).as_secs_f64();
        let rate = (p.step - first) as f64 * p.elements as f64 / wall.max(1e-9);
        let left = (p.steps - p.step) as f64 * p.elements as f64 / rate.max(1e-9);
        let load = p.load.map_or(String::new(), |l| format!(", platen load {l:.4e} N"));
        eprintln!(
            "step {}/{} ({:.1}%), t = {:.4e} s{load}, {} breaks, {:.3e} element-steps/s, at most {:.0} s left",
            p.step,
            p.steps,
            100.0 * p.step as f64 / p.steps.max(1) as f64,
            p.time,
            p.breaks,
            rate,
            left
        );
    }
}

fn main_inner() -> Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Plot { dir, steps } => plot::plot(&dir, steps.as_deref())?,
        Command::Scenes => {
            for (name, text) in builtin::SCENES {
                let desc =
                    Scene::from_toml(text, name, std::path::Path::new(".")).map(|s| s.description).unwrap_or_default();
                println!("builtin:{name:<14} {desc}");
            }
        }
        Command::Show { name } => {
            let text =
                builtin::text(&name).with_context(|| format!("no embedded scene `{name}` (see `fdem scenes`)"))?;
            print!("{text}");
        }
        Command::Run { scene, out, overwrite, strict, threads, steps, checkpoint_every, resume, check } => {
            if let Some(o) = &out
                && o.exists()
                && !o.is_dir()
            {
                bail!("-o {}: is a file, not a folder; give the run a folder of its own", o.display());
            }
            if let Some(n) = threads {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n as usize)
                    .build_global()
                    .context("starting the thread pool")?;
            }
            let resume = resume.map(|p| if p.is_dir() { p.join(checkpoint::FILE_NAME) } else { p });
            let spec = match (scene, &resume) {
                (Some(s), _) => s,
                (None, Some(ck)) => checkpoint::origin(ck)?,
                (None, None) => format!("builtin:{}", builtin::DEFAULT),
            };
            let scene = match &resume {
                Some(ck) => load(&spec).with_context(|| {
                    format!("cannot load the scene `{spec}` to resume {}; give it as the first argument", ck.display())
                })?,
                None => load(&spec)?,
            };
            let (mesh, sim) = build(&scene)?;
            let st = mesh.stats();
            let p = sim.params().step;
            eprintln!(
                "{}: {} elements, {} interfaces ({} on flaws), min angle {:.1} deg, dt {:.3e} s ({:.2} of the computed limit {:.3e} s)",
                scene.name,
                sim.model.elements.len(),
                sim.model.interfaces.len(),
                sim.model.interfaces.flaw.iter().filter(|&&f| f != u32::MAX).count(),
                st.min_angle_deg,
                p.dt,
                p.dt / p.limit,
                p.limit
            );
            if check {
                return Ok(ExitCode::SUCCESS);
            }
            let out = out.unwrap_or_else(|| match resume.as_ref().and_then(|r| r.parent()) {
                Some(dir) => dir.to_path_buf(),
                None => PathBuf::from("out").join(match spec.strip_prefix("builtin:") {
                    Some(name) => name.to_string(),
                    None => std::path::Path::new(&spec)
                        .file_stem()
                        .map_or_else(|| scene.name.clone(), |s| s.to_string_lossy().into_owned()),
                }),
            });
            let total = steps.unwrap_or(scene.time.steps);
            let bar = ProgressBar::new(total);
            if !std::io::stderr().is_terminal() {
                bar.set_draw_target(ProgressDrawTarget::hidden());
            }
            bar.set_style(
                ProgressStyle::with_template("{bar:40} {pos}/{len} steps  {per_sec}  eta {eta}  {msg}")
                    .expect("valid template"),
            );
            // A run that stops past its peak ends before the bar's cap; say
            // so beside the estimate, which is the cap's.
            if let Some(f) = scene.time.stop_below_peak {
                bar.set_message(format!("(or sooner: it stops once the load falls below {f} of its peak)"));
            }
            // SIGINT/SIGTERM set the flag; a second one, with the flag set,
            // ends the program at once.
            let interrupt = Arc::new(AtomicBool::new(false));
            for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
                signal_hook::flag::register_conditional_shutdown(sig, 130, Arc::clone(&interrupt))
                    .context("installing the signal handler")?;
                signal_hook::flag::register(sig, Arc::clone(&interrupt)).context("installing the signal handler")?;
            }
            if let Some(r) = &resume {
                eprintln!("resuming from {}", r.display());
            }
            let opts =
                RunOptions { out: out.clone(), steps, checkpoint_every, resume, interrupt: Some(interrupt), overwrite };
            let terminal = std::io::stderr().is_terminal();
            let every = std::env::var("FDEM_PROGRESS_SECONDS").ok().and_then(|v| v.parse::<f64>().ok()).unwrap_or(10.0);
            let every = Duration::from_secs_f64(every.clamp(0.0, 3600.0));
            let mut log = LogProgress { every, start: Instant::now(), last: Instant::now(), first_step: None };
            let result = run(&scene, &mesh, sim, &opts, &mut |p: &Progress| {
                if terminal {
                    bar.set_length(p.steps);
                    bar.set_position(p.step);
                } else {
                    log.line(p);
                }
            });
            bar.finish_and_clear();
            let (summary, _) = match result {
                Err(e @ fdem::SolverError::Folder { .. }) | Err(e @ fdem::SolverError::Checkpoint(_)) => {
                    // Refused before anything ran.
                    return Err(e.into());
                }
                r => r.with_context(|| format!("run stopped; what was written so far is in {}", out.display()))?,
            };
            let why = match &summary.stop {
                Stop::Steps => "all steps taken".to_string(),
                Stop::Converged => format!("converged (unbalanced-force ratio {:.2e})", summary.unbalanced_ratio),
                Stop::PastPeak { load, peak, fraction } => {
                    format!(
                        "past the peak: the platen load fell to {load:.1} N, under {fraction} of its peak {peak:.1} N"
                    )
                }
                Stop::Stalled { ratio, earlier } => {
                    format!("stalled: unbalanced-force ratio {ratio:.2e}, a window earlier {earlier:.2e}")
                }
                Stop::Observer(e) | Stop::Error(e) => e.clone(),
                Stop::Interrupted => format!(
                    "interrupted; checkpoint written, resume with `fdem run --resume {}`",
                    out.join(checkpoint::FILE_NAME).display()
                ),
            };
            println!(
                "{}: {} elements, {} steps ({:.4e} s simulated), {:.2} s wall, {:.3e} element-steps/s; {}",
                scene.name,
                summary.elements,
                summary.steps,
                summary.time,
                summary.wall_seconds,
                summary.element_steps_per_second,
                why
            );
            println!(
                "breaks: {} tensile, {} shear; friction dissipated {:.3e} J",
                summary.breaks_tension, summary.breaks_shear, summary.friction_work
            );
            let e = &summary.energies;
            println!(
                "energy: work in {:.4e} J = kinetic {:.3e} + strain {:.3e} + springs {:.3e} + contact {:.3e} \
                 + damped {:.3e} + friction {:.3e} + broken {:.3e} (start {:.3e}, residual {:.1e} of the energy in)",
                e.work_in,
                e.kinetic,
                e.strain,
                e.spring,
                e.contact,
                e.damped,
                e.friction,
                e.broken,
                e.initial,
                e.balance_residual() / (e.work_in + e.initial).max(f64::MIN_POSITIVE)
            );
            let t = &summary.stage_times;
            let per = |s: f64| 1e9 * s / (summary.steps.max(1) as f64 * summary.elements.max(1) as f64);
            println!(
                "time per element-step: elements {:.1} ns, springs {:.1} ns, contact detection {:.1} ns, \
                 contact forces {:.1} ns, integration {:.1} ns",
                per(t.elements),
                per(t.springs),
                per(t.contact_detection),
                per(t.contact_forces),
                per(t.integration)
            );
            if let Some(o) = summary.onset {
                println!(
                    "wing onset: step {} (platen load {:.4e} N) at ({:.4}, {:.4}) m",
                    o.step, o.platen_load, o.pos[0], o.pos[1]
                );
            }
            for w in &summary.wings {
                let end = match (w.end_orientation, w.end_step) {
                    (Some(e), Some(s)) => {
                        format!("; {e:.1} deg from horizontal where it reached its flaw's length at step {s}")
                    }
                    (Some(e), None) => format!("; its far half at {e:.1} deg from horizontal"),
                    _ => String::new(),
                };
                let root = if w.root_from_tip > 0.0 {
                    format!(", leaving the flaw {:.1} mm from the tip", 1e3 * w.root_from_tip)
                } else {
                    String::new()
                };
                println!(
                    "wing at tip {}: {:.1} deg from the flaw plane at step {} ({} interfaces{root}), {:.1} mm long{end}",
                    w.tip,
                    w.angle,
                    w.angle_step,
                    w.breaks,
                    1e3 * w.length
                );
            }
            if let Some(c) = &summary.coalescence {
                println!(
                    "coalescence of flaws {} and {}: step {}, {} ({} tensile, {} shear breaks on the link)",
                    c.flaws[0], c.flaws[1], c.step, c.mode, c.tension, c.shear
                );
            }
            println!(
                "output: {} (elements.pvd, interfaces.pvd, history.csv, breaks.csv, cracks.json, summary.json)",
                out.display()
            );
            for w in &summary.warnings {
                eprintln!("warning: {}", w.message);
            }
            if summary.stop == Stop::Interrupted {
                return Ok(ExitCode::from(130));
            }
            if strict && !summary.warnings.is_empty() {
                eprintln!("error: {} warning(s) and --strict: exit code 3", summary.warnings.len());
                return Ok(ExitCode::from(3));
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `fdem plot`: a run's figures from its output folder.
mod plot {
    use std::path::{Path, PathBuf};

    use anyhow::{Context, Result, anyhow, bail};
    use fdem::model::SpringState;
    use fdem::output::vtu::{Array, read_arrays};
    use fdem::plot::{self as draw, CrackMesh, LoadLabels};

    fn read(path: &Path) -> Result<Vec<u8>> {
        std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))
    }

    /// The named array of a frame.
    fn array<'a>(arrays: &'a [Array], name: &str, path: &Path) -> Result<&'a [f64]> {
        arrays
            .iter()
            .find(|a| a.name == name)
            .map(|a| a.values.as_slice())
            .ok_or_else(|| anyhow!("{}: no `{name}` array", path.display()))
    }

    /// The last frame of `prefix` (`elements`, `interfaces`): its path and step.
    fn last_frame(dir: &Path, prefix: &str) -> Result<(PathBuf, u64)> {
        let mut best = None;
        for e in std::fs::read_dir(dir).with_context(|| format!("cannot read the folder {}", dir.display()))? {
            let name = e?.file_name().to_string_lossy().into_owned();
            let step = name
                .strip_prefix(prefix)
                .and_then(|r| r.strip_prefix('_'))
                .and_then(|r| r.strip_suffix(".vtu"))
                .and_then(|r| r.parse::<u64>().ok());
            if let Some(s) = step
                && best.as_ref().is_none_or(|(b, _)| s > *b)
            {
                best = Some((s, name));
            }
        }
        let (step, name) = best.ok_or_else(|| {
            anyhow!("no {prefix}_NNNNNN.vtu frame in {} (is it a run's output folder?)", dir.display())
        })?;
        Ok((dir.join(name), step))
    }

    /// `history.csv`: its header and rows (comment lines skipped).
    fn history(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
        let text = String::from_utf8(read(path)?).with_context(|| format!("{} is not text", path.display()))?;
        let mut lines = text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty());
        let header: Vec<String> =
            lines.next().ok_or_else(|| anyhow!("{} is empty", path.display()))?.split(',').map(String::from).collect();
        let rows = lines
            .filter_map(|l| l.split(',').map(|v| v.trim().parse::<f64>().ok()).collect::<Option<Vec<f64>>>())
            .filter(|r| r.len() == header.len())
            .collect();
        Ok((header, rows))
    }

    /// A break of `breaks.csv`: step, interface, end, tensile?, platen load.
    type BreakRow = (u64, usize, usize, bool, f64);

    fn breaks(path: &Path) -> Result<Vec<BreakRow>> {
        let text = String::from_utf8(read(path)?).with_context(|| format!("{} is not text", path.display()))?;
        let mut out = Vec::new();
        for (k, line) in text.lines().enumerate().skip(1) {
            if line.trim().is_empty() || line.starts_with('#') {
                continue;
            }
            let f: Vec<&str> = line.split(',').collect();
            let bad = || anyhow!("{} line {}: not a break row: {line}", path.display(), k + 1);
            if f.len() < 10 {
                return Err(bad());
            }
            out.push((
                f[0].parse().map_err(|_| bad())?,
                f[2].parse().map_err(|_| bad())?,
                f[3].parse().map_err(|_| bad())?,
                f[4] == "tension",
                f[9].parse().map_err(|_| bad())?,
            ));
        }
        Ok(out)
    }

    /// The platen's edge group and the sign turning its travel and load
    /// positive (the first velocity boundary of the scene in summary.json).
    fn platen(summary: &serde_json::Value) -> Option<(String, f64)> {
        summary["scene"]["boundaries"].as_array()?.iter().find_map(|b| {
            let v = b["kind"].get("Velocity")?;
            let vy = v.get(1).and_then(|x| x.as_f64()).unwrap_or(0.0);
            Some((b["edge"].as_str()?.to_string(), if vy < 0.0 { -1.0 } else { 1.0 }))
        })
    }

    pub fn plot(dir: &Path, steps: Option<&str>) -> Result<()> {
        if !dir.is_dir() {
            bail!("{} is not a folder", dir.display());
        }
        let history_path = dir.join("history.csv");
        if !history_path.is_file() {
            bail!("no history.csv in {} (is it a run's output folder?)", dir.display());
        }
        let breaks_path = dir.join("breaks.csv");
        if !breaks_path.is_file() {
            bail!("no breaks.csv in {} (it is written when the run ends)", dir.display());
        }
        let (epath, estep) = last_frame(dir, "elements")?;
        let (ipath, _) = last_frame(dir, "interfaces")?;
        let (header, rows) = history(&history_path)?;
        let breaks = breaks(&breaks_path)?;
        let summary_path = dir.join("summary.json");
        let summary: Option<serde_json::Value> = if summary_path.is_file() {
            Some(
                serde_json::from_slice(&read(&summary_path)?)
                    .with_context(|| format!("{} is not JSON", summary_path.display()))?,
            )
        } else {
            None
        };
        let crack_steps: Vec<u64> = match steps {
            Some(s) => s
                .split(',')
                .map(|v| v.trim().parse::<u64>().with_context(|| format!("--steps: `{v}` is not a step")))
                .collect::<Result<_>>()?,
            None => {
                let mut v: Vec<u64> = (1..=4).map(|k| estep * k / 4).collect();
                v.dedup();
                v
            }
        };
        if crack_steps.is_empty() {
            bail!("--steps: no steps given");
        }
        draw::register_font().map_err(|e| anyhow!(e))?;
        let figures = dir.join("figures");
        std::fs::create_dir_all(&figures).with_context(|| format!("cannot create {}", figures.display()))?;
        let fig = |e: String, p: &Path| anyhow!("{}: {e}", p.display());

        // The meshes of the last frames.
        let ebytes = read(&epath)?;
        let earr = read_arrays(&ebytes).map_err(|e| anyhow!("{}: {e}", epath.display()))?;
        let pts = array(&earr, "Points", &epath)?;
        let disp = array(&earr, "displacement", &epath)?;
        if pts.len() % 9 != 0 || disp.len() != pts.len() {
            bail!("{}: the points are not three per triangle", epath.display());
        }
        let cur: Vec<[f64; 2]> = pts.chunks_exact(3).map(|p| [p[0], p[1]]).collect();
        let u: Vec<[f64; 2]> = disp.chunks_exact(3).map(|p| [p[0], p[1]]).collect();
        let ibytes = read(&ipath)?;
        let iarr = read_arrays(&ibytes).map_err(|e| anyhow!("{}: {e}", ipath.display()))?;
        let ipts = array(&iarr, "Points", &ipath)?;
        let flaw: Vec<bool> = array(&iarr, "flaw", &ipath)?.iter().map(|&f| f >= 0.0).collect();
        let segments: Vec<[[f64; 2]; 2]> = ipts.chunks_exact(6).map(|p| [[p[0], p[1]], [p[3], p[4]]]).collect();
        if segments.len() != flaw.len() {
            bail!("{}: {} segments but {} flaw flags", ipath.display(), segments.len(), flaw.len());
        }

        // 1. The crack pattern at the chosen steps, on the last frame's mesh.
        let triangles: Vec<[[f64; 2]; 3]> = cur.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
        let bounds = draw::bounds(cur.iter().copied());
        let mesh = CrackMesh { bounds, triangles, interfaces: segments, flaw: flaw.clone() };
        let panel = draw::panel_size(bounds, 600);
        let states: Vec<Vec<[SpringState; 2]>> = crack_steps
            .iter()
            .map(|&s| {
                let mut st: Vec<[SpringState; 2]> =
                    flaw.iter().map(|&f| if f { [SpringState::Flaw; 2] } else { [SpringState::Intact; 2] }).collect();
                for b in breaks.iter().filter(|b| b.0 <= s) {
                    if let Some(x) = st.get_mut(b.1).and_then(|x| x.get_mut(b.2)) {
                        *x = if b.3 { SpringState::Tension } else { SpringState::Shear };
                    }
                }
                st
            })
            .collect();
        let frames: Vec<(u64, &[[SpringState; 2]])> =
            crack_steps.iter().zip(&states).map(|(&s, st)| (s, st.as_slice())).collect();
        let p = figures.join("cracks.png");
        draw::crack_figure(&p, &mesh, panel, &frames).map_err(|e| fig(e, &p))?;
        println!("{} ({} x {})", p.display(), panel.0 * frames.len() as u32, panel.1);

        // 2. The platen load against its travel, or a load against time.
        let col = |name: &str| header.iter().position(|h| h == name);
        let platen = summary.as_ref().and_then(platen);
        let (labels, curve, marks) = match platen
            .as_ref()
            .and_then(|(g, k)| Some((g, *k, col(&format!("{g}_fy"))?, col(&format!("{g}_uy"))?)))
        {
            Some((g, k, fy, uy)) => {
                let curve: Vec<(f64, f64)> = rows.iter().map(|r| (k * r[uy] * 1e6, k * r[fy])).collect();
                let step = col("step").ok_or_else(|| anyhow!("{}: no step column", history_path.display()))?;
                let travel = |s: u64| {
                    let i = rows.partition_point(|r| r[step] <= s as f64);
                    match (i.checked_sub(1).map(|j| &rows[j]), rows.get(i)) {
                        (Some(a), Some(b)) => {
                            let f = (s as f64 - a[step]) / (b[step] - a[step]).max(1.0);
                            k * (a[uy] + (b[uy] - a[uy]) * f) * 1e6
                        }
                        (Some(a), None) => k * a[uy] * 1e6,
                        (None, _) => 0.0,
                    }
                };
                let marks: Vec<(bool, f64, f64)> = breaks.iter().map(|b| (b.3, travel(b.0), k * b.4)).collect();
                let labels = LoadLabels {
                    caption: format!("platen ({g}) load against its travel"),
                    x: format!("platen travel ({}{g}_uy), um", if k < 0.0 { "-" } else { "" }),
                    y: format!("platen load ({}{g}_fy), N", if k < 0.0 { "-" } else { "" }),
                    curve: "platen load".into(),
                };
                (labels, curve, marks)
            }
            None => {
                let t = col("time").ok_or_else(|| anyhow!("{}: no time column", history_path.display()))?;
                let fy = header.iter().position(|h| h.ends_with("_fy"));
                let name = fy.map_or("no loaded group".to_string(), |c| header[c].clone());
                let curve: Vec<(f64, f64)> = match fy {
                    Some(c) => rows.iter().map(|r| (r[t], r[c])).collect(),
                    None => Vec::new(),
                };
                let labels = LoadLabels {
                    caption: format!("{name} against time (no platen)"),
                    x: "time, s".into(),
                    y: format!("{name}, N"),
                    curve: name.clone(),
                };
                (labels, curve, Vec::new())
            }
        };
        let p = figures.join("load.png");
        draw::load_figure(&p, (900, 520), &labels, &curve, &marks).map_err(|e| fig(e, &p))?;
        println!("{} (900 x 520)", p.display());

        // 3. Cumulative breaks against step.
        let last = rows.last().and_then(|r| col("step").map(|c| r[c] as u64)).unwrap_or(estep).max(estep);
        let mut sorted: Vec<(u64, bool)> = breaks.iter().map(|b| (b.0, b.3)).collect();
        sorted.sort_by_key(|b| b.0);
        let mut counts = vec![(0u64, 0usize, 0usize)];
        for (s, tension) in sorted {
            let &(_, t, sh) = counts.last().expect("one row");
            counts.push((s, t + tension as usize, sh + !tension as usize));
        }
        let &(_, t, sh) = counts.last().expect("one row");
        counts.push((last, t, sh));
        let p = figures.join("breaks.png");
        draw::breaks_figure(&p, (900, 480), "cumulative spring breaks", &counts, last, &[]).map_err(|e| fig(e, &p))?;
        println!("{} (900 x 480)", p.display());

        // 4. The displacement magnitude at the last frame, per element, on
        // the reference mesh.
        let reference: Vec<[[f64; 2]; 3]> = cur
            .chunks_exact(3)
            .zip(u.chunks_exact(3))
            .map(|(x, d)| std::array::from_fn(|k| [x[k][0] - d[k][0], x[k][1] - d[k][1]]))
            .collect();
        let magnitude: Vec<f64> =
            u.chunks_exact(3).map(|d| d.iter().map(|v| v[0].hypot(v[1])).sum::<f64>() / 3.0).collect();
        let rb = draw::bounds(reference.iter().flatten().copied());
        let dpanel = draw::panel_size(rb, 600);
        let p = figures.join("displacement.png");
        draw::displacement_figure(&p, dpanel, &format!("step {estep}: |u|"), rb, &reference, &magnitude)
            .map_err(|e| fig(e, &p))?;
        println!("{} ({} x {})", p.display(), dpanel.0, dpanel.1);
        Ok(())
    }
}
