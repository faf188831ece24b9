//! The paper's two cases, the single flaw and the en echelon pair, each
//! from its first step until the platen load has passed its peak and fallen
//! to half of it (the scene's own stop, or `MAX_STEPS`), at the embedded
//! scenes' quasi-static rate, on their own meshes (about 10,500 elements):
//! the end-to-end performance figure of both paper scenes.
//!
//! A whole run takes most of a minute, too long for criterion's ten
//! samples, so this is a plain harness: `cargo bench -p fdem-benches
//! --bench scenes` runs each case `REPEATS` times and prints each wall time
//! and the median, the steps, the peak load and why it stopped; `cargo
//! test --benches` (no `--bench` argument) runs the first `SMOKE_STEPS`
//! steps of each once, as a check that they still run.
//! `FDEM_BENCH_REPEATS` sets the number of runs, `FDEM_BENCH_SCENES` the
//! scenes (a comma-separated list of embedded names), and each run also
//! reports when the peak came: its step and the wall time up to it.
//!
//! The scenes damp against each node's mean motion and stop at half their
//! peak themselves (`time.stop_below_peak`, which this loop reads as the
//! `fdem` program does). Measured on 2026-12-25 on a 2 vCPU AMD EPYC VM
//! (Zen 5, AVX-512), shared host, two threads: the single flaw peaks at
//! 820 N at step 108,050 and is under half of it at step 131,400, in
//! 20.0, 20.3 and 23.6 s in a quiet stretch, the peak after 15.4 to
//! 18.5 s; the en echelon pair takes 85,150 steps to half its peak (743 N
//! on the bottom platen at step 62,700) in 14.5 to 16.7 s (median
//! 14.9 s). `MAX_STEPS` leaves
//! room for scenes that fall more slowly: damped against the uniaxial
//! frame instead, the single flaw's load, past its peak (1,176 N at step
//! 149,000), first read under half at step 750,800.
//! `benches/README.md` has the figures by date and machine.

use std::time::Instant;

use fdem::drive::{Flow, Rules, Stop, drive};
use fdem::run::build;
use fdem::scene::{Scene, builtin};

/// A cap well beyond the scene's own (`time.steps`), which it stops before.
const MAX_STEPS: u64 = 1_000_000;
const SMOKE_STEPS: u64 = 200;
/// The paper's two cases, each run to the stop its scene gives.
const SCENES: [&str; 2] = ["single-flaw", "en-echelon"];
const REPEATS: usize = 3;

struct Outcome {
    seconds: f64,
    steps: u64,
    /// The step of the highest load, and the wall time up to it, s.
    peak_step: u64,
    seconds_to_peak: f64,
    elements: usize,
    peak: f64,
    last: f64,
    post_peak: bool,
}

fn run(scene: &Scene, max_steps: u64) -> Outcome {
    let (_, mut sim) = build(scene).expect("the embedded scene builds");
    sim.platen.expect("the scene has a platen");
    // The scene's own stops, as the `fdem` program's (past the peak on the
    // platen's load read at each history row), capped at `max_steps`.
    // (As the `fdem` program's: fields stored at its history rows.)
    let mut rules = Rules::of_scene(scene, &sim, Some(max_steps)).fields_every(scene.output.history_every);
    let start = Instant::now();
    let mut last = 0.0f64;
    let mut seconds_to_peak = 0.0;
    let mut timer = |sim: &mut fdem::Simulation, rules: &Rules| -> Result<Flow, fdem::SolverError> {
        if rules.readings.load_now {
            last = rules.readings.load.abs();
            if rules.watch().is_some_and(|w| w.peak_step == sim.step) {
                seconds_to_peak = start.elapsed().as_secs_f64();
            }
        }
        Ok(Flow::Continue)
    };
    let stop = drive(&mut sim, &mut rules, &mut [&mut timer]).into_result().expect("stable");
    let post_peak = matches!(stop, Stop::PastPeak { .. });
    let watch = *rules.watch().expect("the scene stops past its peak");
    Outcome {
        seconds: start.elapsed().as_secs_f64(),
        steps: sim.step,
        peak_step: watch.peak_step,
        seconds_to_peak,
        elements: sim.model.elements.len(),
        peak: watch.peak,
        last,
        post_peak,
    }
}

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    // `FDEM_BENCH_SCENES=single-flaw` (a comma-separated list) picks some.
    let names: Vec<String> = std::env::var("FDEM_BENCH_SCENES")
        .map(|v| v.split(',').map(|s| s.trim().to_string()).collect())
        .unwrap_or_else(|_| SCENES.iter().map(|s| s.to_string()).collect());
    let repeats = std::env::var("FDEM_BENCH_REPEATS").ok().and_then(|v| v.parse().ok()).unwrap_or(REPEATS).max(1);
    for name in &names {
        let text = builtin::text(name).unwrap_or_else(|| panic!("no embedded scene {name}"));
        let scene = Scene::from_toml(text, &format!("builtin:{name}"), std::path::Path::new(".")).expect("valid scene");
        let label = name.replace('-', "_");
        if !bench {
            let o = run(&scene, SMOKE_STEPS);
            assert_eq!(o.steps, SMOKE_STEPS);
            println!("scenes/{label}: {} steps of {} elements ran (smoke test)", o.steps, o.elements);
            continue;
        }
        let mut times = Vec::new();
        for k in 0..repeats {
            let o = run(&scene, MAX_STEPS);
            println!(
                "scenes/{label} run {}: {:.1} s, {} steps of {} elements ({:.2} M element-steps/s), peak load {:.0} N \
                 at step {} after {:.1} s, last {:.0} N, {}",
                k + 1,
                o.seconds,
                o.steps,
                o.elements,
                o.elements as f64 * o.steps as f64 / o.seconds / 1e6,
                o.peak,
                o.peak_step,
                o.seconds_to_peak,
                o.last,
                if o.post_peak { "stopped past the peak" } else { "step cap reached before the load fell" }
            );
            times.push(o.seconds);
        }
        times.sort_by(f64::total_cmp);
        println!("scenes/{label}: median {:.1} s over {repeats} runs", times[repeats / 2]);
    }
}
