//! The time step, whole and by stage, from 1,000 to 1,000,000 elements,
//! intact and with a grown crack network (see the library for the
//! set-ups), and the contact broad phase over many broken interfaces.
//!
//! * `step/{intact,cracked}/{size}`: one whole step; criterion's throughput
//!   is the element count, so its "elem/s" is element-steps per second.
//! * `stage/{stage}/{intact,cracked}/{size}`: the wall time one stage takes
//!   inside real steps, read from the step's own stage timers
//!   ([`fdem::timing`]), per step.
//! * `law/{brittle,softening}/{size}`: one step of the cracked specimen
//!   with breaking on under each interface law (strengths out of reach, and
//!   under the softening law one intact interface in 25 softening), for the
//!   cost of the softening law's path.
//! * `broad_phase/{grid,all_pairs}/{size}`: one rebuild of the contact
//!   candidates of every active face of the cracked specimen, by the cell
//!   grid and by the all-pairs scan (which is only run where it takes less
//!   than a second).
//!
//! The steps run on a worker of rayon's pool, as in a run
//! ([`fdem::run::run`]); the thread count is rayon's
//! (`RAYON_NUM_THREADS=1` for one thread). Run with
//! `cargo bench -p fdem-benches --bench step` (`FDEM_BENCH_SIZES=10k,100k`
//! for some sizes only); `cargo test --benches` runs each once.

use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use fdem::Simulation;
use fdem::contact::broad_phase::{Method, Scratch, candidates};
use fdem::timing::StageTimes;
use fdem_benches::{broken, cracked, cracked_law, intact, memory, peak_memory, sizes};

/// What a benchmark times, read off the stage timers of its steps; `None`
/// for the whole wall time.
type Measure = fn(&StageTimes) -> Option<f64>;

/// Step `iters` times (through the driver, on a worker of the pool); the time `measure` reads
/// off the stage timers (or the whole wall time when it gives `None`).
fn timed(sim: &mut Simulation, iters: u64, measure: Measure) -> Duration {
    rayon::scope(|_| {
        let before = sim.stage_times;
        let start = Instant::now();
        fdem::drive::steps(sim, iters).expect("stable");
        let wall = start.elapsed();
        let after = sim.stage_times;
        let delta = StageTimes {
            elements: after.elements - before.elements,
            springs: after.springs - before.springs,
            contact_detection: after.contact_detection - before.contact_detection,
            contact_forces: after.contact_forces - before.contact_forces,
            integration: after.integration - before.integration,
        };
        measure(&delta).map_or(wall, Duration::from_secs_f64)
    })
}

const STAGES: [(&str, Measure); 5] = [
    ("elements", |t| Some(t.elements)),
    ("springs", |t| Some(t.springs)),
    ("contact_detection", |t| Some(t.contact_detection)),
    ("contact_forces", |t| Some(t.contact_forces)),
    ("integration", |t| Some(t.integration)),
];

fn configure(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>, n: usize) {
    if n >= 500 {
        g.sample_size(10).warm_up_time(Duration::from_secs(2)).measurement_time(Duration::from_secs(12));
    } else {
        g.sample_size(20).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    }
}

fn steps(c: &mut Criterion) {
    for (label, n) in sizes() {
        for (variant, mut sim) in [("intact", intact(n)), ("cracked", cracked(n, 5))] {
            let elements = sim.model.elements.len() as u64;
            eprintln!(
                "{variant} {label}: {elements} elements, {} interfaces, {} broken, {} nodes; memory {:.0} MB, peak so far {:.0} MB",
                sim.model.interfaces.len(),
                broken(&sim),
                sim.model.nodes.len(),
                memory().unwrap_or(0) as f64 / 1e6,
                peak_memory().unwrap_or(0) as f64 / 1e6
            );
            let mut g = c.benchmark_group(format!("step/{variant}"));
            configure(&mut g, n);
            g.throughput(Throughput::Elements(elements));
            g.bench_function(BenchmarkId::from_parameter(label), |b| {
                b.iter_custom(|iters| timed(&mut sim, iters, |_| None))
            });
            g.finish();
            for (stage, measure) in STAGES {
                if variant == "intact" && stage.starts_with("contact") {
                    // An intact mesh has no contact stage: it costs nothing.
                    continue;
                }
                let mut g = c.benchmark_group(format!("stage/{stage}/{variant}"));
                configure(&mut g, n);
                g.throughput(Throughput::Elements(elements));
                g.bench_function(BenchmarkId::from_parameter(label), |b| {
                    b.iter_custom(|iters| timed(&mut sim, iters, measure))
                });
                g.finish();
            }
        }
    }
}

fn broad_phase(c: &mut Criterion) {
    for (label, n) in sizes() {
        let sim = cracked(n, 5);
        let (pos, active, margin) = (&sim.model.nodes.pos, &sim.contacts.active, sim.params().margins.contact);
        let mut scratch = Scratch::default();
        let mut pairs = Vec::new();
        let mut g = c.benchmark_group("broad_phase/grid");
        configure(&mut g, n);
        g.throughput(Throughput::Elements(active.len() as u64));
        g.bench_function(BenchmarkId::from_parameter(label), |b| {
            b.iter(|| candidates(Method::Grid, pos, active, margin, &mut scratch, &mut pairs))
        });
        g.finish();
        eprintln!("broad phase {label}: {} active faces, {} candidate pairs", active.len(), pairs.len());
        if active.len() <= 20_000 {
            let mut g = c.benchmark_group("broad_phase/all_pairs");
            configure(&mut g, n);
            g.throughput(Throughput::Elements(active.len() as u64));
            g.bench_function(BenchmarkId::from_parameter(label), |b| {
                b.iter(|| candidates(Method::AllPairs, pos, active, margin, &mut scratch, &mut pairs))
            });
            g.finish();
        }
    }
}

/// The cracked step under each interface law, breaking on, in one run so
/// that their ratio is measured on the same machine state.
fn laws(c: &mut Criterion) {
    for (label, n) in sizes() {
        for (variant, softening) in [("brittle", false), ("softening", true)] {
            let mut sim = cracked_law(n, 5, softening);
            let elements = sim.model.elements.len() as u64;
            let mut g = c.benchmark_group(format!("law/{variant}"));
            configure(&mut g, n);
            g.throughput(Throughput::Elements(elements));
            g.bench_function(BenchmarkId::from_parameter(label), |b| {
                b.iter_custom(|iters| timed(&mut sim, iters, |_| None))
            });
            g.finish();
        }
    }
}

criterion_group!(benches, steps, laws, broad_phase);
criterion_main!(benches);
