//! The automatic time step against the true stability limit.
//!
//! With damping off, a mesh set vibrating with small random velocities is
//! run for 10,000 steps: at the computed step the total energy stays
//! bounded. (Energy is measured with the half-step velocities, which
//! oscillates by tens of percent for modes near the limit; bounded means
//! no growth from the first half of the run to the second; with every node
//! near the limit the half-step energy reads up to `1 / (1 - (omega dt /
//! 2)^2)` times the true one, five times at 0.9 of the limit, so only its
//! growth is judged.) The true limit is found by bisection on the step
//! (stable = the largest energy of the second 5,000 of 10,000 steps below
//! twice that of the first 5,000); it must lie above the
//! computed step, and the ratio says how much speed the Gershgorin estimate
//! gives away. A run at twice the true limit must be stopped by the
//! divergence check with an error naming the step and the element.
//!
//! The same holds with nodal masses (`[time] mass = "nodal"`), which put
//! every node at the computed limit: the Gershgorin bound must still lie
//! below the true limit when no node has room to spare.

use crate::paper;
use fdem::Simulation;
use fdem::SolverError;
use fdem::drive::{Flow, Rules, drive};
use fdem::mesh::explode::explode;

fn setup(nodal: bool) -> Simulation {
    // The bonded mesh's linear stability: no flaw, so no contact, and no
    // breaking.
    let mesh = paper::intact_mesh(0.012);
    let mat = paper::material();
    let springs = paper::springs();
    let mut sim = Simulation::from_model(explode(&mesh), &mat, &springs, 0.0, 1.0);
    sim.set_fracture(false);
    if nodal {
        sim.use_nodal_masses();
    }
    // Deterministic pseudo-random velocities of 1 mm/s.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    for v in sim.model.nodes.vel.iter_mut().flatten() {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        *v = 1e-3 * ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
    }
    sim
}

/// Run `steps` steps at `factor` times the computed limit; the largest
/// total energy relative to the start in the first and in the second half
/// of the run, or the error that stopped it.
fn run(factor: f64, steps: u64, nodal: bool) -> Result<(f64, f64), SolverError> {
    let mut sim = setup(nodal);
    sim.set_dt(factor * sim.params().step.limit);
    let e0 = sim.energies().total();
    let mut worst = [1.0f64; 2];
    let mut record = |sim: &mut Simulation, _: &Rules| -> Result<Flow, SolverError> {
        let k = sim.step - 1;
        if k.is_multiple_of(10) || k + 1 == steps {
            let half = (2 * k / steps) as usize;
            worst[half] = worst[half].max(sim.energies().total() / e0);
        }
        Ok(Flow::Continue)
    };
    drive(&mut sim, &mut Rules::until(steps), &mut [&mut record]).into_result()?;
    Ok((worst[0], worst[1]))
}

#[test]
fn computed_step_is_stable_and_below_the_true_limit() {
    check(false);
}

#[test]
fn computed_step_is_stable_and_below_the_true_limit_with_nodal_masses() {
    check(true);
}

fn check(nodal: bool) {
    let run = |factor, steps| run(factor, steps, nodal);
    let (first, second) = run(0.9, 10_000).expect("stable at 0.9 of the computed limit");
    println!("largest energy / start at 0.9 x computed step: {first:.4} in steps 0-5000, {second:.4} in 5000-10000");
    assert!(second < 1.02 * first, "energy grew at the computed step: {first} then {second}");

    let stable = |f: f64| matches!(run(f, 10_000), Ok((a, b)) if b < 2.0 * a);
    assert!(stable(1.0), "unstable at the computed limit itself");
    let (mut lo, mut hi) = (1.0, 1.0);
    while stable(hi) {
        lo = hi;
        hi *= 2.0;
        assert!(hi < 64.0, "no instability found below 64 x the computed limit");
    }
    for _ in 0..8 {
        let mid = 0.5 * (lo + hi);
        if stable(mid) { lo = mid } else { hi = mid }
    }
    println!("true stability limit / computed limit = {lo:.3} .. {hi:.3}");
    assert!(lo >= 1.0, "the true limit lies below the computed one");

    match run(2.0 * hi, 10_000) {
        Err(e @ (SolverError::Diverged { .. } | SolverError::InvertedElement { .. })) => {
            let msg = e.to_string();
            println!("at 2 x the true limit: {msg}");
            assert!(msg.contains("step") && msg.contains("element"), "error does not name step and element: {msg}");
        }
        other => panic!("a run at twice the true limit was not stopped: {other:?}"),
    }
}
