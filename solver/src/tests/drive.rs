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

/// A block on rollers under a traction on its top, nodal masses and
/// kinetic damping, `[damping] search` as given (0: none).
fn static_block(search: usize) -> Simulation {
    let text = format!(
        r#"name = "static block"
[geometry]
width = 0.1
height = 0.2
element_size = 0.02
min_angle = 25.0
[material]
youngs_modulus = 20e9
poisson_ratio = 0.25
density = 2700.0
thickness = 0.1
plane = "strain"
[interface]
normal_stiffness = {{ times_e = 1000 }}
shear_stiffness = {{ times_e = 1000 }}
tensile_strength = 1e12
cohesion = 1e12
friction = 0.2
[[boundary]]
edge = "bottom"
kind = "roller"
fix = "y"
[[boundary]]
edge = "left"
kind = "roller"
fix = "x"
[[boundary]]
edge = "top"
kind = "traction"
ty = -1e7
[damping]
kind = "kinetic"
{}
[time]
steps = 1000000
mass = "nodal"
"#,
        if search > 0 { format!("search = {search}") } else { String::new() }
    );
    let scene = crate::Scene::from_toml(&text, "static block", std::path::Path::new(".")).unwrap();
    crate::run::build(&scene).unwrap().1
}

/// The relative L2 difference of `a`'s displacements from `b`'s.
fn field_difference(a: &Simulation, b: &Simulation) -> f64 {
    let (mut d, mut n) = (0.0, 0.0);
    for i in 0..a.model.nodes.len() {
        let (ua, ub) = (a.model.nodes.displacement(i), b.model.nodes.displacement(i));
        d += (ua[0] - ub[0]).powi(2) + (ua[1] - ub[1]).powi(2);
        n += ub[0].powi(2) + ub[1].powi(2);
    }
    (d / n).sqrt()
}

/// With a search the convergence rule reads the ratio only on a step after
/// a move, and the field it stops at is nearer the static state than
/// kinetic damping's alone at the same ratio; the moves are booked as
/// damping, so the energy balance closes (1% of the work done, as the
/// energy tests ask).
#[test]
fn a_search_stops_after_a_move_nearer_the_static_state() {
    let mut exact = static_block(3);
    let mut rules = Rules::until(1_000_000).converged(1e-7, 50);
    let out = drive_bare(&mut exact, &mut rules);
    println!(
        "exact: {:?} at {} steps, ratio {:e}, {} elements",
        out.stop,
        exact.step,
        rules.readings.ratio,
        exact.model.elements.len()
    );
    assert_eq!(out.stop, Stop::Converged, "ratio {:e}", rules.readings.ratio);
    let (mut plain, mut searched) = (static_block(0), static_block(3));
    for sim in [&mut plain, &mut searched] {
        let mut rules = Rules::until(1_000_000).converged(1e-5, 50);
        assert_eq!(drive_bare(sim, &mut rules).stop, Stop::Converged);
        assert!(rules.readings.ratio < 1e-5);
    }
    assert!(searched.searched, "the stop was read on a step after a move");
    assert!(searched.search.as_ref().unwrap().searches > 0);
    let (e_plain, e_searched) = (field_difference(&plain, &exact), field_difference(&searched, &exact));
    println!("plain {} steps {e_plain:e}, searched {} steps {e_searched:e}", plain.step, searched.step);
    assert!(e_searched < e_plain, "with the search {e_searched:e} from the static state, without {e_plain:e}");
    for sim in [&plain, &searched, &exact] {
        let e = sim.energies();
        assert!(e.balance_residual().abs() < 1e-2 * e.work_in.abs(), "{e:?}");
    }
}

/// A search set under local damping does nothing (there are no restarts)
/// and leaves the convergence rule reading every `every` steps: the drive
/// stops at the step it stops at without one, with the same bits.
#[test]
fn a_search_under_local_damping_is_inert() {
    let mut plain = loaded_block();
    let mut with = plain.clone();
    with.set_search(3);
    // A tolerance some reading up to step 400 is below (as above).
    let mut probe = plain.clone();
    while probe.step < 400 {
        probe.step().unwrap();
    }
    let tol = probe.unbalanced_ratio() * (1.0 + 1e-9);
    for sim in [&mut plain, &mut with] {
        let mut rules = Rules::until(5000).converged(tol, 25);
        assert_eq!(drive_bare(sim, &mut rules).stop, Stop::Converged);
    }
    assert_eq!(with.step, plain.step);
    assert_eq!(with.model.nodes.pos, plain.model.nodes.pos);
    assert_eq!(with.search.as_ref().unwrap().searches, 0);
}
