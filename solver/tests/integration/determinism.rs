//! Results are bit-identical for any number of threads: the coarse
//! single-flaw specimen, loaded eight times faster than its scene so that
//! wings break within a few thousand steps, stepped on pools of 1 and 2
//! threads (and 4, more than this machine has cores), and twice on one
//! thread, compared bit for bit: positions, velocities, interface states,
//! every break record, the kinetic energy and the friction work. The
//! coarse mesh (4,456 elements, 6,585 interfaces) is above every stage's
//! threshold for running in parallel (about 3,000 elements).

use fdem::Simulation;

/// The softening law's lines for the coarse single flaw's `[interface]`
/// (G_I about 250 times the smallest the mesh accepts).
pub const SOFTENING: &str = "cohesion = 100e3\nlaw = \"softening\"\nfracture_energy = 1.5e-4";

fn run(threads: usize, steps: u64, softening: bool) -> Simulation {
    let text = fdem::scene::builtin::text("single-flaw").unwrap();
    let mut text =
        text.replacen("element_size = 0.0026", "element_size = 0.004", 1).replacen("vy = -1e-5", "vy = -8e-5", 1);
    if softening {
        text = text.replacen("cohesion = 100e3", SOFTENING, 1);
    }
    let scene = fdem::scene::Scene::from_toml(&text, "single-flaw (coarse, fast)", std::path::Path::new(".")).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let (_, mut sim) = fdem::run::build(&scene).unwrap();
        fdem::drive::drive_bare(&mut sim, &mut fdem::drive::Rules::until(steps)).into_result().unwrap();
        sim
    })
}

fn bits(v: &[[f64; 2]]) -> Vec<[u64; 2]> {
    v.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect()
}

#[test]
fn any_thread_count_gives_the_same_bits() {
    same_bits(7000, false);
}

/// The same under the softening law, with its memory and damage onsets.
#[test]
fn any_thread_count_gives_the_same_bits_softening() {
    let one = same_bits(7000, true);
    assert!(one.onsets.len() > one.breaks.len(), "{} onsets, {} breaks", one.onsets.len(), one.breaks.len());
}

fn same_bits(steps: u64, softening: bool) -> Simulation {
    let one = run(1, steps, softening);
    assert!(one.breaks.len() >= 5, "the run should have broken springs by step {steps}: {}", one.breaks.len());
    for threads in [1, 2, 4] {
        let other = run(threads, steps, softening);
        let memory = |s: &Simulation| {
            let h = s.model.interfaces.softening.iter().flatten();
            h.map(|h| [h.kappa, h.onset, h.dissipated].map(f64::to_bits)).collect::<Vec<_>>()
        };
        assert!(memory(&one) == memory(&other), "{threads} threads: the softening law's memory differs");
        assert_eq!(one.onsets, other.onsets, "{threads} threads: damage onsets differ");
        assert!(bits(&one.model.nodes.pos) == bits(&other.model.nodes.pos), "{threads} threads: positions differ");
        assert!(bits(&one.model.nodes.vel) == bits(&other.model.nodes.vel), "{threads} threads: velocities differ");
        assert_eq!(one.breaks, other.breaks, "{threads} threads: breaks differ");
        assert_eq!(one.model.interfaces.state, other.model.interfaces.state, "{threads} threads: states differ");
        assert_eq!(one.kinetic.to_bits(), other.kinetic.to_bits(), "{threads} threads: kinetic energy differs");
        assert_eq!(one.friction_work.to_bits(), other.friction_work.to_bits());
    }
    one
}
