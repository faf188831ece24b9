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

mod plot;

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
    /// SIGINT (Ctrl-C) or SIGTERM stops the run at the end of the step (or
    /// of the next, which stores the stresses its files show) with a
    /// checkpoint and all its files written (a second signal ends it at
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
        // The rate is measured from the first step seen; no line before
        // there is a rate to give.
        let first = match self.first_step {
            Some(f) => f,
            None => {
                self.start = now;
                *self.first_step.insert(p.step)
            }
        };
        if p.step == first || now.duration_since(self.last) < self.every {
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
    fdem::simd::check_setting().map_err(anyhow::Error::msg)?;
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
            let ifs = &sim.model.interfaces;
            let held = ifs.unbreakable.iter().filter(|&&u| u).count();
            let unbreakable = if held > 0 { format!(", {held} unbreakable") } else { String::new() };
            eprintln!(
                "{}: {} elements, {} interfaces ({} on flaws{unbreakable}), min angle {:.1} deg, dt {:.3e} s ({:.2} of the computed limit {:.3e} s)",
                scene.name,
                sim.model.elements.len(),
                ifs.len(),
                ifs.flaw.iter().filter(|&&f| f != u32::MAX).count(),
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
                Stop::Converged => match summary.searches {
                    Some(n) => format!(
                        "converged (unbalanced-force ratio {:.2e}, read after the last of {n} searches)",
                        summary.unbalanced_ratio
                    ),
                    None => format!("converged (unbalanced-force ratio {:.2e})", summary.unbalanced_ratio),
                },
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
            // An empty sum is -0: printed as 0.
            let z = |v: f64| v + 0.0;
            println!(
                "energy: work in {:.4e} J = kinetic {:.3e} + strain {:.3e} + springs {:.3e} + contact {:.3e} \
                 + damped {:.3e} + friction {:.3e} + broken {:.3e} + fracture {:.3e} (start {:.3e}, residual {:.1e} of \
                 the energy in)",
                z(e.work_in),
                z(e.kinetic),
                z(e.strain),
                z(e.spring),
                z(e.contact),
                z(e.damped),
                z(e.friction),
                z(e.broken),
                z(e.fracture),
                z(e.initial),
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
