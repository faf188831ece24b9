//! The contact stage in whole runs.

use crate::contact::edge_of;
use crate::contact::parallel::RANGE;
use crate::mesh::explode::explode;
use crate::mesh::generate::structured;

/// Whole steps of a specimen under a moving platen with one interface in
/// four broken (faces pressing on each other from the first step),
/// fracture on: skipping the pairs that cannot touch changes no bit of
/// the state, on one thread (the serial loop) and on two (the parallel
/// stage), against the same run told before every step that the
/// positions changed (which skips nothing and makes the Verlet check
/// look at every edge), and it skips most pairs.
#[test]
fn skipping_pairs_changes_nothing_in_a_run() {
    use crate::pipeline::Simulation;
    use crate::scene::{Material, Springs};
    let mat = Material::paper();
    let springs = Springs::paper();
    let make = || {
        let mut sim = Simulation::from_model(explode(&structured(0.1, 0.2, 24, 48)), &mat, &springs, 0.8, 1e6);
        let top = sim.model.group("top").expect("a top edge").nodes.clone();
        for i in top {
            sim.model.nodes.fixed[i as usize] |= 0b10;
            sim.model.nodes.vel_bc[i as usize][1] = -1e-2;
        }
        let bottom = sim.model.group("bottom").expect("a bottom edge").nodes.clone();
        for i in bottom {
            sim.model.nodes.fixed[i as usize] |= 0b10;
        }
        let mut rnd = crate::testing::uniform(0x2545_f491_4f6c_dd1du64);
        for i in 0..sim.model.interfaces.len() {
            if i % 4 == 1 {
                let ifs = &mut sim.model.interfaces;
                ifs.state[i] = [crate::model::SpringState::Tension; 2];
                let (a, b) = (ifs.a[i], ifs.b[i]);
                sim.contacts.activate_interface(edge_of(a[0], a[1]), edge_of(b[0], b[1]));
            }
        }
        for p in sim.model.nodes.pos.iter_mut() {
            p[0] += 1e-8 * rnd();
            p[1] += 1e-8 * rnd();
        }
        sim
    };
    let state = |sim: &Simulation| {
        let n = &sim.model.nodes;
        let bits = |v: &[[f64; 2]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
        let c = &sim.contacts;
        (
            (bits(&n.pos), bits(&n.vel), bits(&n.force)),
            c.list()
                .map(|k| (k.spring, k.target, [k.gap, k.s, k.normal, k.shear].map(f64::to_bits)))
                .collect::<Vec<_>>(),
            c.pair_shear.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>(),
            [sim.friction_work, sim.damping_work, sim.external_work].map(f64::to_bits),
            sim.breaks.len(),
            c.builds,
        )
    };
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool");
        let (mut skipping, mut testing_all) = (make(), make());
        pool.install(|| {
            for _ in 0..60 {
                skipping.step().expect("stable");
                testing_all.positions_changed();
                testing_all.step().expect("stable");
            }
        });
        assert!(state(&skipping) == state(&testing_all), "{threads} threads: the runs differ");
        let (pairs, contacts) = (skipping.contacts.pairs.len(), skipping.contacts.contact_count());
        assert!(pairs >= 2 * RANGE && contacts > 1000, "{pairs} pairs, {contacts} contacts");
        assert!(skipping.friction_work > 0.0, "friction works");
        assert_eq!(testing_all.contact_stage.skipped, 0, "{threads} threads");
        let per_step = skipping.contact_stage.skipped as f64 / 60.0;
        assert!(per_step > 0.4 * pairs as f64, "{threads} threads: {per_step} of {pairs} pairs skipped a step");
    }
}
