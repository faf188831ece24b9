//! Static relaxation on a graded mesh: nodal masses with kinetic damping
//! (`[time] mass = "nodal"`, `[damping] kind = "kinetic"`) against the
//! physical masses with local damping, both to the unbalanced-force ratio
//! 1e-5.
//!
//! The mesh is `verification/data/graded-plate.msh`
//! (`references/graded_plate.py`, gmsh 4.13.1): a 0.2 m square plate with
//! a central hole of radius 10 mm, target edge lengths graded 10:1 from
//! 0.8 mm at the hole to 8 mm (1,790 triangles, edges 0.68 to 11 mm).
//! Rollers hold the left edge in x and the bottom in y; tractions of
//! 100 kPa in x on the right edge and 50 kPa in y on the top; E = 1 GPa,
//! nu = 0.25, plane stress, end springs `100 E t`, as a user's first
//! scene might have them. With the physical masses the smallest elements
//! at the hole set the one step; with nodal masses every node steps at
//! its own limit.
//!
//! Asserted: nodal masses reach 1e-5 in at least 5 times fewer steps than
//! the physical masses under local damping at the tuned alpha = 0.2 (the
//! reference problems' `fdem_run::alpha` for the Kirsch plate; the
//! paper's 0.8 is slower still), and the two relaxed displacement fields
//! agree within 1e-4 (relative L2 over every node copy); both also with a
//! search over the last three motions at each restart (`[damping] search
//! = 3`, `fdem::dynamics::search`), whose energy balance closes. Measured (2026-12-21,
//! 2 vCPU AMD EPYC, `fdem run` on one thread): 723,180 steps (85 s)
//! against 6,730 (0.8 s), 107 times fewer.

use std::path::Path;

use fdem::Simulation;
use fdem::drive::{Rules, Stop, drive_bare};
use fdem::scene::Scene;

/// The plate's scene with `damping` and `mass` as given.
fn scene(damping: &str, mass: &str) -> Scene {
    let text = format!(
        r#"name = "graded-plate"
[gmsh]
file = "graded-plate.msh"
[material]
youngs_modulus = 1e9
poisson_ratio = 0.25
density = 1000.0
thickness = 1.0
plane = "stress"
[interface]
normal_stiffness = {{ times_e = 100 }}
shear_stiffness = {{ times_e = 100 }}
tensile_strength = 1e9
cohesion = 1e9
friction = 0.2
[[boundary]]
edge = "left"
kind = "roller"
fix = "x"
[[boundary]]
edge = "bottom"
kind = "roller"
fix = "y"
[[boundary]]
edge = "right"
kind = "traction"
tx = 1e5
[[boundary]]
edge = "top"
kind = "traction"
ty = 5e4
[damping]
{damping}
[time]
steps = 3000000
mass = "{mass}"
"#
    );
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    Scene::from_toml(&text, "graded plate", &data).unwrap_or_else(|e| panic!("{e}"))
}

/// Relax to 1e-5 (read every 50 steps); the simulation and its steps.
fn relax(scene: &Scene) -> (Simulation, u64) {
    let (_, mut sim) = fdem::run::build(scene).unwrap_or_else(|e| panic!("{e}"));
    let mut rules = Rules::until(scene.time.steps).converged(1e-5, 50);
    let out = drive_bare(&mut sim, &mut rules);
    assert_eq!(
        out.stop,
        Stop::Converged,
        "{}: ratio {:e} after {} steps",
        scene.origin,
        rules.readings.ratio,
        sim.step
    );
    let steps = sim.step;
    (sim, steps)
}

/// The relative L2 difference of `a`'s nodal displacements from `b`'s
/// (every node copy; the same mesh).
fn difference(a: &Simulation, b: &Simulation) -> f64 {
    let u = |s: &Simulation| (0..s.model.nodes.len()).map(|i| s.model.nodes.displacement(i)).collect::<Vec<_>>();
    fdem_verification::reference::fdem_run::relative_difference(&u(a), &u(b))
}

#[test]
#[ignore = "heavy: about 1.3e9 element-steps with the physical masses (about 90 s); run by .ci/run"]
fn nodal_masses_relax_a_graded_plate_in_five_times_fewer_steps() {
    let (uniform, n_uniform) = relax(&scene("alpha = 0.2", "uniform"));
    let (nodal, n_nodal) = relax(&scene("kind = \"kinetic\"", "nodal"));
    let (searched, n_searched) = relax(&scene("kind = \"kinetic\"\nsearch = 3", "nodal"));
    let (rel, rel_searched) = (difference(&nodal, &uniform), difference(&searched, &uniform));
    println!(
        "graded plate ({} elements): physical masses, local damping 0.2: {n_uniform} steps; nodal masses, kinetic \
         damping: {n_nodal} steps ({:.1} times fewer), displacements {rel:.2e} from the first (relative L2); with \
         the search: {n_searched} steps ({:.1} times fewer), {rel_searched:.2e}",
        nodal.model.elements.len(),
        n_uniform as f64 / n_nodal as f64,
        n_uniform as f64 / n_searched as f64
    );
    // The search's moves are booked as damping: the balance closes as
    // the energy tests ask (1% of the work done).
    for (what, sim) in [("nodal masses", &nodal), ("with the search", &searched)] {
        let e = sim.energies();
        println!("{what}: work in {:.6e} J, balance residual {:.3e} J", e.work_in, e.balance_residual());
        assert!(e.balance_residual().abs() < 1e-2 * e.work_in.abs(), "{what}: {e:?}");
    }
    for (what, n, rel) in [("nodal masses", n_nodal, rel), ("with the search", n_searched, rel_searched)] {
        assert!(n_uniform >= 5 * n, "{what}: only {:.2} times fewer steps", n_uniform as f64 / n as f64);
        assert!(rel < 1e-4, "{what}: the relaxed displacements differ by {rel:e}");
    }
}

/// Kirsch's plate (level 1, 379 elements), the Griffith plate (level 0,
/// 365 elements, graded from 20 to 1.5 mm at the crack's tips), the
/// uniaxial block (level 0, 42 elements) and the single-flaw specimen with
/// its slot (level 1, 349 elements; elements at the slot's ends about ten
/// times smaller than elsewhere), springs `1e3 E t`: nodal masses with
/// kinetic damping and a search over the last three motions at each
/// restart, the held points released for a first stage
/// (`fdem_run::relax_nodal`), reach the ratio 1e-5 in at least 5 times
/// fewer steps than the physical masses under local damping at the tuned
/// alpha, and the two fields agree within 1e-4 (relative L2 over every
/// node copy) at 1e-5 and again both relaxed on to 1e-6.
///
/// Without the search the uniaxial block's and the single flaw's fields at
/// 1e-5 are 2.4e-4 and 1.2e-4 from local damping's: kinetic damping takes
/// the fast modes out first and leaves its residual in the slowest, which
/// displaces most per unit of force, and the search takes that mode out.
/// Measured (2026-12-24, `cargo run --release -p fdem-verification
/// --example relaxation -- PROBLEM LEVEL local,nodal-kinetic-ls`): Kirsch
/// 66,000 against 10,650 steps, Griffith 55,400 against 6,361, the
/// uniaxial block 48,250 against 4,109, the single flaw 282,900 against
/// 10,029 (`docs/results.md`, "Static relaxation").
#[test]
#[ignore = "heavy: about 4e8 element-steps (about 30 s); run by .ci/run"]
fn nodal_masses_relax_the_reference_meshes_to_the_same_field() {
    use fdem_verification::reference::case::Case;
    use fdem_verification::reference::fdem_run::{alpha, relax_nodal, search_to, setup};
    for (name, level) in [("kirsch", 1), ("griffith", 0), ("uniaxial-stress", 0), ("single-flaw", 1)] {
        let c = Case::load(name).unwrap_or_else(|e| panic!("{e}"));
        let mesh = c.meshes(level).unwrap_or_else(|e| panic!("{e}")).0;
        let mut uniform = setup(&c.problem, &mesh, 1e3, alpha(name)).unwrap_or_else(|e| panic!("{e}"));
        let local = |sim: &mut Simulation, tol: f64| {
            let mut rules = Rules::until(6_000_000).converged(tol, 50);
            let out = drive_bare(sim, &mut rules);
            assert_eq!(out.stop, Stop::Converged, "{name}: ratio {:e} at {tol:e}", rules.readings.ratio);
            sim.step
        };
        let n_uniform = local(&mut uniform, 1e-5);
        let mut nodal = setup(&c.problem, &mesh, 1e3, 0.0).unwrap_or_else(|e| panic!("{e}"));
        nodal.use_nodal_masses();
        nodal.set_damping(fdem::dynamics::damping::Damping::Kinetic);
        let ratio = relax_nodal(&mut nodal, &c.problem, 1e-5, 6_000_000).unwrap_or_else(|e| panic!("{e}"));
        assert!(ratio < 1e-5, "{name}: nodal masses reached only {ratio:e}");
        let n_nodal = nodal.step;
        let at_5 = difference(&nodal, &uniform);
        local(&mut uniform, 1e-6);
        let ratio = search_to(&mut nodal, 1e-6, 6_000_000).unwrap_or_else(|e| panic!("{e}"));
        assert!(ratio < 1e-6, "{name}: nodal masses reached only {ratio:e} on the way to 1e-6");
        let at_6 = difference(&nodal, &uniform);
        println!(
            "{name} level {level}: to 1e-5 {n_uniform} steps with the physical masses, {n_nodal} with nodal masses \
             ({:.1} times fewer); fields differ by {at_5:.2e} at 1e-5, {at_6:.2e} at 1e-6",
            n_uniform as f64 / n_nodal as f64
        );
        assert!(n_uniform >= 5 * n_nodal, "{name}: {n_uniform} against {n_nodal} steps");
        assert!(at_5 < 1e-4, "{name}: relaxed to 1e-5 the displacements differ by {at_5:e}");
        assert!(at_6 < 1e-4, "{name}: relaxed to 1e-6 the displacements differ by {at_6:e}");
    }
}
