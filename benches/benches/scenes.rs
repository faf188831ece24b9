//! The paper's two cases, the single flaw and the en echelon pair, each
//! from its first step until the platen load has passed its peak and fallen
//! to half of it (the scene's own stop, or `MAX_STEPS`), at the embedded
//! scenes' quasi-static rate, on their own meshes (about 10,500 elements):
//! the fracture issue's end-to-end performance figure (the single flaw)
//! and the performance issue's "two paper scenes from start to end".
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
//! Measured (session 4, 2 threads, loaded machine, the `fdem` program):
//! the peak, 1,176 N, comes at step 149,000; at step 380,000 the load is
//! still 62% of it, and a run then ended at its cap of 400,000 steps.
//! Session 5, this bench, 2 threads: the same peak at the same step after
//! 89.4 s, the 400,000 steps in 338 s. Session 6, another machine (an AMD
//! EPYC VM), 2 threads, the loop inside the thread pool: the peak after
//! 44.4 s, the 400,000 steps in 180.4 s, the load then 705 N (60% of the
//! peak). Session 7, the same machine: the load goes on falling slowly
//! after step 400,000 (broken faces sliding) and first reads under half
//! the peak at step 750,800 (586 N; the `fdem` program's history, every
//! 50 steps, has it at 750,750). So the cap is now 1,000,000 steps, and
//! a run stops at half the peak: 443.1 s, the peak after 44.7 s (one run).
//! Session 9: the scenes damp against each node's mean motion and stop at
//! half their peak themselves (`time.stop_below_peak`, which this loop
//! reads as the `fdem` program does): the peak, 820 N, at step 108,050,
//! half of it at step 131,400; 37.7, 38.6 and 41.4 s on two threads, the
//! peak after 29.4 to 32.0 s (36.7 to 37.4 s in a quieter stretch). The
//! en echelon pair, added then: 85,150 steps to half its peak (743 N on
//! the bottom platen at step 62,700) in 26.6 to 27.7 s.

use std::time::Instant;

use fdem::run::{PeakWatch, build};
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
    let platen = sim.platen.expect("the scene has a platen");
    // The scene's own stop, read as the `fdem` program reads it: the
    // platen's load at each history row.
    let every = scene.output.history_every;
    let mut watch = PeakWatch::new(scene.time.stop_below_peak.expect("the scene stops past its peak"));
    watch.past_peak(sim.step, sim.group_load(platen).0[1]);
    let start = Instant::now();
    let mut last = 0.0f64;
    let mut post_peak = false;
    let mut seconds_to_peak = 0.0;
    // On a worker of the thread pool, as the `fdem` program runs its loop:
    // the step's parallel stages then start from inside the pool.
    rayon::scope(|_| {
        while sim.step < max_steps {
            sim.step().expect("stable");
            if sim.step.is_multiple_of(every) {
                last = sim.group_load(platen).0[1].abs();
                if watch.past_peak(sim.step, last) {
                    post_peak = true;
                    break;
                }
                if watch.peak_step == sim.step {
                    seconds_to_peak = start.elapsed().as_secs_f64();
                }
            }
        }
    });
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
