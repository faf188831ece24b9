//! A drive that stores the fields for output only on a schedule
//! (`Rules::fields_every`) takes the same steps as one that stores them
//! every step: the same positions, velocities and breaks, and at the
//! schedule's steps the same stresses, strains, spring forces and
//! energies. Between those steps the stored fields are an earlier step's,
//! and a stop off the schedule (an observer's, an interrupt) takes one
//! more step, which stores them.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use fdem::Simulation;
use fdem::drive::{Flow, Rules, Stop, drive};

/// The coarse, fast-loaded single flaw, built.
fn simulation() -> Simulation {
    let text = super::coarse_scene_text();
    let scene = fdem::Scene::from_toml(&text, "coarse single flaw", ".".as_ref()).expect("the scene");
    fdem::run::build(&scene).expect("it builds").1
}

/// The bits of every stored field and of the energies they give.
fn fields(sim: &Simulation) -> Vec<u64> {
    let (el, ifs) = (&sim.model.elements, &sim.model.interfaces);
    let e = sim.energies();
    el.stress
        .iter()
        .chain(&el.strain)
        .flatten()
        .chain(ifs.normal.iter().chain(&ifs.shear).flatten())
        .chain(&[e.strain, e.spring, e.total()])
        .map(|v| v.to_bits())
        .collect()
}

/// The bits of the motion and the break records.
fn motion(sim: &Simulation) -> Vec<u64> {
    let n = &sim.model.nodes;
    let breaks = sim.breaks.iter().flat_map(|b| [b.step, u64::from(b.interface), b.normal.to_bits()]);
    n.pos.iter().chain(&n.vel).chain(&n.force).flatten().map(|v| v.to_bits()).chain(breaks).collect()
}

/// Drive to `until` under `rules`, keeping the fields at the steps `at`
/// and stopping at `stop_at` if given.
fn run(rules: Rules, at: &[u64], stop_at: Option<u64>) -> (Simulation, Vec<(u64, Vec<u64>)>, Stop) {
    let mut sim = simulation();
    let mut kept = Vec::new();
    let mut rules = rules;
    let mut observer = |sim: &mut Simulation, _: &Rules| -> Result<Flow, fdem::SolverError> {
        if at.contains(&sim.step) {
            kept.push((sim.step, fields(sim)));
        }
        Ok(if stop_at == Some(sim.step) { Flow::Stop("asked".into()) } else { Flow::Continue })
    };
    let out = drive(&mut sim, &mut rules, &mut [&mut observer]);
    assert!(out.error.is_none(), "{:?}", out.error);
    (sim, kept, out.stop)
}

#[test]
fn a_fields_schedule_changes_only_the_fields_between_its_steps() {
    let at = [250, 500, 3000, 5750, 6000];
    let (every, every_kept, _) = run(Rules::until(6000), &at, None);
    let (sched, sched_kept, stop) = run(Rules::until(6000).fields_every(500), &at, None);
    assert_eq!(stop, Stop::Steps);
    assert!(every.breaks.len() > 10, "springs break by step 6000 ({} breaks)", every.breaks.len());
    assert!(motion(&every) == motion(&sched), "the schedule changed the motion or the breaks");
    for ((step, a), (_, b)) in every_kept.iter().zip(&sched_kept) {
        if step % 500 == 0 {
            assert!(a == b, "step {step}: the fields differ from a drive storing them every step");
        } else {
            // An earlier step's: the schedule does skip them.
            assert!(a != b, "step {step}: the fields were stored off the schedule");
        }
    }
}

#[test]
fn a_stop_off_the_schedule_takes_one_more_step() {
    // An observer's stop at step 777: the drive ends at 778.
    let (plain, plain_kept, _) = run(Rules::until(778), &[778], None);
    let (sched, sched_kept, stop) = run(Rules::until(6000).fields_every(500), &[778], Some(777));
    assert_eq!((stop, sched.step), (Stop::Observer("asked".into()), 778));
    assert!(motion(&plain) == motion(&sched) && plain_kept == sched_kept, "step 778 differs");
    // An interrupt raised in step 1234: the drive ends at 1235; one raised
    // at a step of the schedule ends it there.
    for (raised, ends) in [(1234, 1235), (1500, 1500)] {
        let flag = Arc::new(AtomicBool::new(false));
        let mut sim = simulation();
        let f = flag.clone();
        let mut raise = move |s: &mut Simulation, _: &Rules| {
            if s.step == raised {
                f.store(true, Ordering::Relaxed);
            }
            Ok(Flow::Continue)
        };
        let mut rules = Rules::until(6000).fields_every(500).interrupt(Some(flag));
        assert_eq!(drive(&mut sim, &mut rules, &mut [&mut raise]).stop, Stop::Interrupted);
        assert_eq!(sim.step, ends, "raised at step {raised}");
        let (plain, plain_kept, _) = run(Rules::until(ends), &[ends], None);
        assert!(motion(&plain) == motion(&sim) && plain_kept[0].1 == fields(&sim), "step {ends} differs");
    }
}
