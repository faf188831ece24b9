//! Contact between separate bodies: a block on a frictional incline, and
//! two blocks bouncing head-on between two walls.
//!
//! Both use free-face contact ([`Simulation::enable_boundary_contact`]) on
//! structured meshes of separate bodies, damping off, nothing breaking.

use fdem::Simulation;
use fdem::drive::{Flow, Rules, drive, drive_bare};
use fdem::mesh::ConformingMesh;
use fdem::mesh::explode::explode;
use fdem::mesh::generate::structured;
use fdem::scene::{Material, Plane, Springs};

const G: f64 = 9.81;

fn material() -> Material {
    Material { youngs_modulus: 1e8, poisson_ratio: 0.25, density: 2000.0, thickness: 1.0, plane: Plane::Strain }
}

fn springs(friction: f64) -> Springs {
    Springs {
        kn: 2e9,
        ks: 2e9,
        tensile_strength: 1e12,
        cohesion: 1e12,
        friction,
        flaw_friction: friction,
        softening: None,
    }
}

fn simulation(mesh: &ConformingMesh, friction: f64) -> Simulation {
    let mut sim = Simulation::from_model(explode(mesh), &material(), &springs(friction), 0.0, 1.0);
    sim.set_fracture(false);
    sim.enable_boundary_contact();
    sim
}

/// Hold every node of elements `first_tri .. first_tri + tris` (a body).
fn fix_body(sim: &mut Simulation, first_tri: usize, tris: usize) {
    for e in first_tri..first_tri + tris {
        for k in 0..3 {
            sim.model.nodes.fixed[3 * e + k] = 0b11;
        }
    }
}

/// Mass-weighted mean of coordinate `c` over the nodes of elements `range`.
fn mean(sim: &Simulation, range: std::ops::Range<usize>, c: usize) -> f64 {
    let n = &sim.model.nodes;
    let (mut s, mut m) = (0.0, 0.0);
    for e in range {
        for k in 0..3 {
            s += n.mass[3 * e + k] * n.pos[3 * e + k][c];
            m += n.mass[3 * e + k];
        }
    }
    s / m
}

/// A 0.2 m block on a fixed 1.2 m x 0.2 m base; gravity tilted by `psi`
/// so the base is an incline. Returns the block's mean acceleration down
/// the slope over 0.25 s, and the most tensile contact normal force seen.
fn incline(psi_deg: f64, mu: f64) -> (f64, f64) {
    let mut mesh = structured(1.2, 0.2, 12, 2);
    let base_tris = mesh.triangles.len();
    mesh.append(&structured(0.2, 0.2, 2, 2), [0.1, 0.2], "block");
    let block = base_tris..mesh.triangles.len();
    let mut sim = simulation(&mesh, mu);
    fix_body(&mut sim, 0, base_tris);
    let psi = psi_deg.to_radians();
    let g = [G * psi.sin(), -G * psi.cos()];
    for e in block.clone() {
        for k in 0..3 {
            let i = 3 * e + k;
            let m = sim.model.nodes.mass[i];
            sim.model.nodes.ext[i] = [m * g[0], m * g[1]];
        }
    }
    let x0 = mean(&sim, block.clone(), 0);
    let t_end = 0.25;
    let mut worst_normal = f64::NEG_INFINITY;
    let mut watch = |sim: &mut Simulation, _: &Rules| -> Result<Flow, fdem::SolverError> {
        for c in sim.contacts.list() {
            worst_normal = worst_normal.max(c.normal);
        }
        Ok(if sim.time < t_end { Flow::Continue } else { Flow::Stop("t_end".into()) })
    };
    if sim.time < t_end {
        drive(&mut sim, &mut Rules::until(u64::MAX), &mut [&mut watch]).into_result().unwrap();
    }
    let dx = mean(&sim, block, 0) - x0;
    (2.0 * dx / (sim.time * sim.time), worst_normal)
}

#[test]
fn block_slides_down_incline_at_coulomb_acceleration() {
    let (psi, mu) = (30.0f64, 0.2);
    let (a, worst) = incline(psi, mu);
    let want = G * (psi.to_radians().sin() - mu * psi.to_radians().cos());
    println!("incline {psi} deg, mu {mu}: a = {a:.4} m/s^2, expected {want:.4} ({:+.2}%)", 100.0 * (a / want - 1.0));
    assert!((a / want - 1.0).abs() < 0.02, "a = {a}, expected {want}");
    assert!(worst <= 0.0, "a tensile contact force {worst} N");
}

#[test]
fn block_stays_put_when_friction_exceeds_slope() {
    let (psi, mu) = (10.0f64, 0.3);
    let (a, worst) = incline(psi, mu);
    let free = G * psi.to_radians().sin();
    println!("incline {psi} deg, mu {mu}: a = {a:.3e} m/s^2 (sliding freely would be {free:.3})");
    assert!(a.abs() < 1e-3 * free, "the block moved: a = {a}");
    assert!(worst <= 0.0, "a tensile contact force {worst} N");
}

/// The step, as a fraction of the stability limit, of the impact test.
/// A penalty contact's onset falls between steps: a semi-spring first
/// meets its target already `O(v dt)` deep, so each impact changes the
/// energy by about `kn (v dt)^2` per semi-spring, a second-order error in
/// the contact's `omega dt`. Near the limit (0.9) that is a few per cent
/// per impact (7.7% after ten, measured); at 0.07 of it the ten
/// impacts stay within 0.1%.
const DT_FRACTION: f64 = 0.07;

#[test]
fn head_on_impacts_conserve_energy() {
    // wall | 0.02 | A -> | 0.02 | <- B | 0.02 | wall, frictionless.
    let wall = structured(0.1, 0.2, 1, 2);
    let body = structured(0.2, 0.2, 4, 4);
    let mut mesh = wall.clone();
    let nw = mesh.triangles.len();
    mesh.append(&body, [0.12, 0.0], "a");
    let na = mesh.triangles.len();
    mesh.append(&body, [0.34, 0.0], "b");
    let nb = mesh.triangles.len();
    mesh.append(&wall, [0.56, 0.0], "wall2");
    let mut sim = simulation(&mesh, 0.0);
    sim.set_dt(DT_FRACTION * sim.params().step.limit);
    fix_body(&mut sim, 0, nw);
    fix_body(&mut sim, nb, mesh.triangles.len() - nb);
    for e in nw..nb {
        let v = if e < na { 1.0 } else { -1.0 };
        for k in 0..3 {
            sim.model.nodes.vel[3 * e + k] = [v, 0.0];
        }
    }
    let e0 = sim.energies().total();
    // An impact starts when contact returns after at least 2 ms apart.
    let (mut impacts, mut last_touch, mut worst, mut tensile) = (0, -1.0, 0.0f64, f64::NEG_INFINITY);
    let mut watch = |sim: &mut Simulation, _: &Rules| -> Result<Flow, fdem::SolverError> {
        if sim.contacts.contact_count() > 0 {
            if sim.time - last_touch > 2e-3 {
                impacts += 1;
            }
            last_touch = sim.time;
        }
        let e = sim.energies();
        worst = worst.max((e.total() / e0 - 1.0).abs());
        for c in sim.contacts.list() {
            tensile = tensile.max(c.normal);
        }
        assert!(sim.time < 2.0, "only {impacts} impacts in 2 s");
        Ok(if impacts < 10 { Flow::Continue } else { Flow::Stop("ten impacts".into()) })
    };
    drive(&mut sim, &mut Rules::until(u64::MAX), &mut [&mut watch]).into_result().unwrap();
    println!("{impacts} impacts in {:.3} s ({} steps): largest energy error {worst:.2e}", sim.time, sim.step);
    assert!(worst < 1e-3, "energy drifted by {worst:e}");
    assert!(tensile <= 0.0, "a tensile contact force {tensile} N");
}

/// The seed paper's neighbour-list broad phase (section 2.3) finds the same
/// contacts as the cell grid while the elements have not separated (its
/// candidates are a subset of the grid's: the grid also pairs edges of
/// non-neighbour elements whose grown boxes overlap, which never touch
/// before separation), and the grid the same pairs as the all-pairs scan:
/// on the coarse
/// single-flaw specimen loaded eight times faster than its scene (so that
/// wings have broken within a few thousand steps), at several moments.
#[test]
fn neighbour_list_finds_what_the_grid_finds_before_separation() {
    use fdem::contact::Method;
    use fdem::contact::broad_phase::{Scratch, candidates, neighbour_candidates};
    use fdem::contact::semi_spring::detect;

    let text = fdem::scene::builtin::text("single-flaw").unwrap();
    let text =
        text.replacen("element_size = 0.0026", "element_size = 0.004", 1).replacen("vy = -1e-5", "vy = -8e-5", 1);
    let scene = fdem::scene::Scene::from_toml(&text, "single-flaw (coarse, fast)", std::path::Path::new(".")).unwrap();
    let (_, mut sim) = fdem::run::build(&scene).unwrap();
    assert_eq!(sim.contacts.broad, Method::Auto);
    let mut checked = 0;
    for stop in [1000, 6000, 11000, 16000] {
        drive_bare(&mut sim, &mut Rules::until(stop)).into_result().unwrap();
        let c = &sim.contacts;
        let pos = &sim.model.nodes.pos;
        let m = sim.params().margins.contact;
        let (mut grid, mut all, mut near) = (Vec::new(), Vec::new(), Vec::new());
        let mut scratch = Scratch::default();
        candidates(Method::Grid, pos, &c.active, m, &mut scratch, &mut grid);
        candidates(Method::AllPairs, pos, &c.active, m, &mut scratch, &mut all);
        neighbour_candidates(pos, &c.active, &c.active_index, &c.neighbours, m, &mut near);
        assert_eq!(grid, all, "step {stop}: grid and all-pairs differ");
        let missing: Vec<_> = near.iter().filter(|p| grid.binary_search(p).is_err()).collect();
        assert!(missing.is_empty(), "step {stop}: neighbour pairs the grid lacks: {missing:?}");
        let (mut from_near, mut from_grid) = (Vec::new(), Vec::new());
        detect(pos, &c.active, &near, &mut from_near);
        detect(pos, &c.active, &grid, &mut from_grid);
        assert_eq!(from_near, from_grid, "step {stop}: contacts differ");
        assert!(!from_grid.is_empty(), "step {stop}: the flaw faces should be pressed together");
        println!(
            "step {stop}: {} active edges, {} breaks, {} grid / {} neighbour pairs, {} contacts, separated: {}",
            c.active.len(),
            sim.breaks.len(),
            grid.len(),
            near.len(),
            from_grid.len(),
            c.separated
        );
        checked += 1;
    }
    assert!(sim.breaks.len() > 10, "the scene should have broken by now: {} breaks", sim.breaks.len());
    assert!(!sim.contacts.separated, "still bonded enough for the neighbour list");
    assert_eq!(checked, 4);
}
