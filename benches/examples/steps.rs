//! Step one benchmark model a given number of times and print the stage
//! times: for profilers (`perf stat`, `perf record`), whose cycle counts
//! are the process's own and so less disturbed by a busy machine than wall
//! time. `cargo run --release -p fdem-benches --example steps -- intact 10k 2000`.
//!
//! `brittle` and `softening` are the `law/` benchmark's models (the cracked
//! specimen with breaking on under each interface law): run them in turn,
//! several times, for the softening law's cost per element-step on a
//! shared machine (`benches/laws.sh`).

use fdem_benches::{SIZES, broken, cracked, cracked_law, intact, memory, peak_memory};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: steps {intact|cracked|brittle|softening} {1k|10k|100k|1M} STEPS";
    let (variant, size, steps) = match args.as_slice() {
        [_, v, s, n] => (v.as_str(), s.as_str(), n.parse::<u64>().expect(usage)),
        _ => panic!("{usage}"),
    };
    let n = SIZES.iter().find(|s| s.0 == size).expect(usage).1;
    let mut sim = match variant {
        "intact" => intact(n),
        "cracked" => cracked(n, 5),
        "brittle" => cracked_law(n, 5, false),
        "softening" => cracked_law(n, 5, true),
        _ => panic!("{usage}"),
    };
    let broken_before = broken(&sim);
    let start = std::time::Instant::now();
    fdem::drive::steps(&mut sim, steps).expect("stable");
    let wall = start.elapsed().as_secs_f64();
    let per = |s: f64| 1e9 * s / (steps as f64 * sim.model.elements.len() as f64);
    let t = sim.stage_times;
    println!(
        "{variant} {size}: {} elements, {steps} steps in {wall:.3} s: {:.1} ns per element-step \
         (elements {:.1}, springs {:.1}, contact detection {:.1}, contact forces {:.1}, integration {:.1}); \
         memory {:.0} MB, peak {:.0} MB; {} interfaces broken before, {} after, {} contact pairs",
        sim.model.elements.len(),
        per(wall),
        per(t.elements),
        per(t.springs),
        per(t.contact_detection),
        per(t.contact_forces),
        per(t.integration),
        memory().unwrap_or(0) as f64 / 1e6,
        peak_memory().unwrap_or(0) as f64 / 1e6,
        broken_before,
        broken(&sim),
        sim.contacts.pairs.len()
    );
}
