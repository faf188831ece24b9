//! The driver: the same bits as bare steps, and each stop at its step.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use super::loaded_block;
use crate::drive::*;
use crate::pipeline::Simulation;

#[test]
fn a_drive_is_the_same_bits_as_bare_steps() {
    let mut a = loaded_block();
    let mut b = a.clone();
    for _ in 0..300 {
        a.step().unwrap();
    }
    let mut rules = Rules::until(300).converged(1e-30, 7).stall(50, 2.0);
    let out = drive_bare(&mut b, &mut rules);
    assert_eq!(out.stop, Stop::Steps);
    assert_eq!(out.steps, 300);
    assert_eq!(a.model.nodes.pos, b.model.nodes.pos);
    assert_eq!(a.model.nodes.vel, b.model.nodes.vel);
}

#[test]
fn converged_stops_at_the_first_reading_below_tol() {
    let mut sim = loaded_block();
    // The tolerance: a little above the ratio at step 400, so that some
    // reading at a multiple of 25 up to step 400 is below it.
    let mut probe = sim.clone();
    let mut ratios = Vec::new();
    while probe.step < 400 {
        probe.step().unwrap();
        ratios.push((probe.step, probe.unbalanced_ratio()));
    }
    let tol = ratios.last().unwrap().1 * (1.0 + 1e-9);
    let expected = ratios.iter().find(|(s, r)| s.is_multiple_of(25) && *r < tol).unwrap().0;
    let mut rules = Rules::until(5000).converged(tol, 25);
    assert_eq!(drive_bare(&mut sim, &mut rules).stop, Stop::Converged);
    assert_eq!(sim.step, expected);
    assert!(rules.readings.ratio < tol);
}

#[test]
fn an_observer_sees_every_step_and_can_stop() {
    let mut sim = loaded_block();
    let mut seen = Vec::new();
    let mut obs = |s: &mut Simulation, _: &Rules| {
        seen.push(s.step);
        Ok(if s.step == 17 { Flow::Stop("enough".into()) } else { Flow::Continue })
    };
    let out = drive(&mut sim, &mut Rules::until(100), &mut [&mut obs]);
    assert_eq!(out.stop, Stop::Observer("enough".into()));
    assert_eq!(seen, (1..=17).collect::<Vec<_>>());
}

#[test]
fn a_drive_already_at_its_step_takes_none() {
    let mut sim = loaded_block();
    let out = drive_bare(&mut sim, &mut Rules::until(0));
    assert_eq!((out.stop, out.steps, sim.step), (Stop::Steps, 0, 0));
}

#[test]
fn interrupt_stops_at_the_end_of_the_step() {
    let mut sim = loaded_block();
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    let mut obs = move |s: &mut Simulation, _: &Rules| {
        if s.step == 5 {
            f.store(true, Ordering::Relaxed);
        }
        Ok(Flow::Continue)
    };
    let mut rules = Rules::until(100).interrupt(Some(flag));
    assert_eq!(drive(&mut sim, &mut rules, &mut [&mut obs]).stop, Stop::Interrupted);
    assert_eq!(sim.step, 5);
}
