//! The energy balance of a damped, loaded, fracturing run.
//!
//! ```text
//! work_in + initial = kinetic + strain + spring + contact + damped + friction + broken
//! ```
//!
//! The embedded single-flaw scene on a 4 mm mesh (local damping 0.8, the
//! platen driving the top, the body started on its uniaxial motion) is run
//! past wing onset, while springs break and the flaw faces slide. At every
//! check the residual of the balance is below 1% of the work done, every
//! dissipation is non-negative, and each term is in play (the test would
//! pass vacuously if a term were always zero).
//!
//! Started at rest instead, the platen sends a loading wave down the
//! specimen and damping takes a large share of the work: there the balance
//! must close too, and a control shows the test can fail: leaving
//! damping's share out misses by far more than the tolerance.

use std::path::Path;

use fdem::run::build;
use fdem::scene::{Scene, builtin};

fn scene(edits: &[(&str, &str)]) -> Scene {
    let mut text = builtin::text("single-flaw").unwrap().to_string();
    for (from, to) in [("element_size = 0.0026", "element_size = 0.004")].iter().chain(edits) {
        assert!(text.contains(from), "no `{from}` in the scene");
        text = text.replacen(from, to, 1);
    }
    Scene::from_toml(&text, "single-flaw (4 mm)", Path::new(".")).unwrap()
}

/// Run `checks` times `every` steps; the worst relative residual of the
/// balance, and the worst with the damping term left out.
fn balance(sim: &mut fdem::Simulation, checks: u32, every: u32) -> (f64, f64) {
    let mut worst = 0.0f64;
    let mut without_damping = 0.0f64;
    for check in 1..=checks {
        fdem::drive::steps(sim, every.into()).unwrap();
        let e = sim.energies();
        for (name, v) in [("damped", e.damped), ("friction", e.friction), ("broken", e.broken)] {
            assert!(v >= 0.0, "step {}: {name} dissipation {v:e} J is negative", sim.step);
        }
        assert!(e.work_in > 0.0, "step {}: the platen did no work ({:e} J)", sim.step, e.work_in);
        // Relative to the energy that entered: the work plus the start's.
        let scale = e.work_in + e.initial;
        let rel = e.balance_residual().abs() / scale;
        worst = worst.max(rel);
        without_damping = without_damping.max((e.balance_residual() + e.damped).abs() / scale);
        if check % 4 == 0 || check == checks {
            println!(
                "step {:>5}: work {:.4e} initial {:.4e} | kinetic {:.3e} strain {:.3e} spring {:.3e} contact {:.3e} \
                 | damped {:.3e} friction {:.3e} broken {:.3e} | residual {:.2e} of work + initial",
                sim.step,
                e.work_in,
                e.initial,
                e.kinetic,
                e.strain,
                e.spring,
                e.contact,
                e.damped,
                e.friction,
                e.broken,
                rel
            );
        }
    }
    (worst, without_damping)
}

#[test]
fn balance_closes_through_breaking_and_sliding() {
    let (_, mut sim) = build(&scene(&[])).unwrap();
    let (worst, _) = balance(&mut sim, 24, 500);
    let e = sim.energies();
    assert!(!sim.breaks.is_empty(), "the run must break springs");
    assert!(e.broken > 0.0 && e.friction > 0.0 && e.damped > 0.0 && e.contact > 0.0, "every term in play: {e:?}");
    assert!(worst < 0.01, "the balance misses {:.3}% of the energy in", 100.0 * worst);
}

/// Under the softening law the damage's dissipation is a term of its own
/// (and a spring that softened to its break releases nothing more): the
/// balance closes as tightly, and at the end leaving the fracture term out
/// misses by ten times more than the balance does with it (a control that the term
/// is carried; it is a small share of the energy in: most of the work goes
/// into strain and damping before the wings run).
#[test]
fn balance_closes_under_the_softening_law() {
    let law = ("cohesion = 100e3", "cohesion = 100e3\nlaw = \"softening\"\nfracture_energy = 1.5e-4");
    // Eight times the scene's rate, so the wing cracks grow within the run.
    let (_, mut sim) = build(&scene(&[law, ("vy = -1e-5", "vy = -8e-5")])).unwrap();
    let (worst, _) = balance(&mut sim, 24, 500);
    let e = sim.energies();
    let softened =
        sim.breaks.iter().filter(|b| sim.model.interfaces.softening[b.interface as usize][b.end as usize].kappa > 0.0);
    assert!(softened.count() > 10, "springs must soften to their break: {} breaks", sim.breaks.len());
    assert!(e.fracture > 0.0 && e.friction > 0.0 && e.damped > 0.0, "every term in play: {e:?}");
    assert!(worst < 0.01, "the balance misses {:.3}% of the energy in", 100.0 * worst);
    let scale = e.work_in + e.initial;
    let (with, without) = (e.balance_residual().abs() / scale, (e.balance_residual() + e.fracture).abs() / scale);
    assert!(
        without > 10.0 * with,
        "at the end the balance misses {with:.2e} of the energy in, without fracture {without:.2e}"
    );
    println!("fracture {:.3e} J of {:.3e} J in; residual {:.2e}", e.fracture, e.work_in, worst);
}

#[test]
fn balance_closes_when_damping_takes_a_loading_wave() {
    let (_, mut sim) =
        build(&scene(&[("\ninitial_velocity = \"uniaxial\"", "\ninitial_velocity = \"rest\"")])).unwrap();
    let (worst, without_damping) = balance(&mut sim, 8, 500);
    assert!(worst < 0.01, "the balance misses {:.3}% of the energy in", 100.0 * worst);
    assert!(without_damping > 0.1, "control: without the damping term the balance still closed ({without_damping:e})");
}
