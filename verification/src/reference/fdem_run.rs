//! The FDEM solution of a reference problem: the exploded mesh with its
//! springs intact (`k = beta E t` per end spring, breaking off), the
//! problem's boundary conditions, relaxed by dynamic relaxation to an
//! unbalanced-force ratio `tol`.
//!
//! Tractions become consistent nodal loads, the same ones as P1's:
//! `f_a = t_z sum_g w_g t(x_g) N_a(x_g) L` over a 5-point Gauss rule on
//! each loaded edge (exact for a traction up to degree 8; the Python
//! scripts integrate with their own quadrature). Held components are placed
//! at the exact displacement on every copy of the node. For `flaw` (held
//! platens, no load) every node starts on the uniform field between the
//! platens, as the scene's `initial_velocity = "uniaxial"` starts it on the
//! uniform motion: the relaxation then has only the flaw's disturbance to
//! remove (the static state it reaches is the same from any start); its
//! masses are then made nodal (`Simulation::use_nodal_masses`: the slot's
//! 1 mm ends make elements ten times smaller than h next to them, which
//! would otherwise set a step ten times shorter than the rest of the mesh
//! needs) and it is relaxed first
//! with the corner pin released (`release_pin`). Two more things let every
//! level of `flaw` relax to 1e-5 ([`FLAW_LOAD_SCALE`], [`FLAW_STEP`]): it
//! is relaxed at a thousand times its platen displacement (the problem is
//! linear, and the field is scaled back), so that its forces stand well
//! above the round-off of positions near 0.2 m in springs of 2e12 N/m;
//! and at half the stable step, where local damping removes the highest
//! modes that ring on at the full one.

use std::time::Instant;

use fdem::drive::{Flow, Rules, drive, drive_bare};
use fdem::mesh::ConformingMesh;
use fdem::{Simulation, SolverError};

use super::problem::{Condition, Problem, Shape};
use crate::simulation;

/// The relaxed FDEM field.
#[derive(Debug, Clone)]
pub struct FdemField {
    /// Displacement of exploded node `3 e + k` (element e, vertex k), m.
    pub u: Vec<[f64; 2]>,
    /// Element stress `[xx, yy, xy]`, Pa.
    pub stress: Vec<[f64; 3]>,
    pub steps: u64,
    /// Wall time of setup and relaxation, s.
    pub seconds: f64,
    /// Unbalanced-force ratio reached.
    pub ratio: f64,
    /// The factor the problem's displacements were relaxed at
    /// ([`FLAW_LOAD_SCALE`] for `flaw`, else 1). `u` and `stress` are
    /// divided by it; the forces of a simulation returned beside the field
    /// ([`solve_keeping`]) are not.
    pub load_scale: f64,
}

/// The relaxation tolerance (unbalanced-force ratio) of the comparisons
/// under mesh refinement.
pub const TOL: f64 = 1e-5;

/// The kinetic cycles' motions a nodal-mass relaxation searches over at
/// each restart ([`fdem::dynamics::search`]), and reads its ratio after.
pub const SEARCH_DEPTH: usize = 3;

/// The factor on `flaw`'s platen displacement while it relaxes; the field
/// and stresses returned are divided by it (the problem is linear: no
/// breaking, no contact, strains of 3e-4 at this factor, where the
/// corotational elements are linear to about 1e-7).
///
/// Why: at the problem's own 3e-8 m (3.2 kPa) the top-node reactions are
/// about 1 N, and a bonded pair of copies whose positions near 0.2 m round
/// apart by one unit in the last place (2.8e-17 m) pulls with 5.6e-5 N
/// through a spring of `1e3 E t = 2e12` N/m. Measured on level 2 (856
/// elements, half step): the ratio stops near 3.5e-4 (largest free force
/// 6e-4 N, about ten such units) and the field 7e-3 from P1; at a
/// thousand times the displacement it falls to 4e-6 and the field to
/// 1.6e-4 from P1 in 200,000 steps.
pub const FLAW_LOAD_SCALE: f64 = 1e3;

/// The fraction of the stable step `flaw` relaxes at. Local damping takes
/// the sign of the velocity half a step back; for the highest modes, whose
/// phase advances by up to about 120 degrees a step at the full step
/// (`2 asin(omega dt / 2)` with `omega dt` up to 0.9 * 2 / sqrt(1 + alpha)
/// = 1.72 at alpha = 0.1), that sign is often the wrong one. That is the
/// likely reading of what was measured on `flaw`'s level 2, whose
/// nodal masses put every node near the limit: at the full step, even at
/// [`FLAW_LOAD_SCALE`], the ratio stays near 1e-3 for 200,000 steps, the
/// kinetic energy falling only from 1.3e-9 to 5e-10 J. At half the step it
/// falls to 4e-6 (above).
pub const FLAW_STEP: f64 = 0.5;

/// The factor on the displacements a problem is relaxed at.
fn load_scale(problem: &Problem) -> f64 {
    if let Shape::Flaw { .. } = problem.shape { FLAW_LOAD_SCALE } else { 1.0 }
}

/// The local damping used to relax each problem: not the paper's 0.8,
/// which takes up to 30 times more steps to the same static state (the
/// table in `tests/reference/fdem_p1.rs`).
pub fn alpha(problem: &str) -> f64 {
    if problem == "kirsch" { 0.2 } else { 0.1 }
}

/// The relaxation tolerance of a sweep in beta: `1e-2 / beta`, so that what
/// the relaxation leaves stays about 1% of the spring error `C / beta`.
pub fn sweep_tol(beta: f64) -> f64 {
    1e-2 / beta
}

/// Gauss-Legendre points and weights on [0, 1], 5 points (from those on
/// [-1, 1]: x = +-0.906179845938664, +-0.538469310105683, 0 with weights
/// 0.236926885056189, 0.478628670499366, 0.568888888888889).
fn gauss5() -> [(f64, f64); 5] {
    let x = [-0.906_179_845_938_664, -0.538_469_310_105_683, 0.0, 0.538_469_310_105_683, 0.906_179_845_938_664];
    let w = [
        0.236_926_885_056_189,
        0.478_628_670_499_366,
        0.568_888_888_888_889,
        0.478_628_670_499_366,
        0.236_926_885_056_189,
    ];
    std::array::from_fn(|i| (0.5 * (1.0 + x[i]), 0.5 * w[i]))
}

/// Build the simulation of `problem` on `mesh` with spring stiffness
/// `beta E t` and damping `alpha`, boundary conditions applied.
pub fn setup(problem: &Problem, mesh: &ConformingMesh, beta: f64, alpha: f64) -> Result<Simulation, String> {
    let m = problem.material.material();
    let mut sim = simulation(mesh, &m, beta, alpha);
    let (groups, points) = problem.conditions();
    for (name, cond) in groups {
        let Some(g) = sim.model.group(name).cloned() else {
            return Err(format!("{}: the mesh has no group {name}", problem.name));
        };
        match cond {
            Condition::Held(bits) => {
                for &i in &g.nodes {
                    hold(&mut sim, problem, i as usize, bits);
                }
            }
            Condition::Traction => {
                let n = &mut sim.model.nodes;
                for &[a, b] in &g.edges {
                    let (xa, xb) = (n.pos0[a as usize], n.pos0[b as usize]);
                    let (dx, dy) = (xb[0] - xa[0], xb[1] - xa[1]);
                    let l = dx.hypot(dy);
                    // Counter-clockwise edge of its element: outward normal is
                    // the edge turned clockwise.
                    let normal = [dy / l, -dx / l];
                    for (s, w) in gauss5() {
                        let x = [xa[0] + s * dx, xa[1] + s * dy];
                        let t = problem.traction(x, normal);
                        for (v, shape) in [(a, 1.0 - s), (b, s)] {
                            for c in 0..2 {
                                n.ext[v as usize][c] += m.thickness * w * l * shape * t[c];
                            }
                        }
                    }
                }
            }
        }
    }
    for (p, bits) in points {
        let found = copies_at(&sim.model.nodes, p);
        if found.is_empty() {
            return Err(format!("{}: no mesh node at the held point {p:?}", problem.name));
        }
        for i in found {
            hold(&mut sim, problem, i, bits);
        }
    }
    if let Shape::Flaw { .. } = problem.shape {
        let s = load_scale(problem);
        let n = &mut sim.model.nodes;
        for i in 0..n.len() {
            let u = problem.exact(n.pos0[i]).0;
            n.pos[i] = [n.pos0[i][0] + s * u[0], n.pos0[i][1] + s * u[1]];
        }
    }
    sim.model.nodes.force.copy_from_slice(&sim.model.nodes.ext);
    Ok(sim)
}

/// The first stage of a `flaw` relaxation. The corner pin (0, 0) is the
/// only x support and at equilibrium carries no force (nothing else acts
/// in x), so it only fixes the body's x translation; but relaxing against
/// it is slow: the translation is a mode whose only stiffness is the
/// pinned corner element's, against the whole body's mass (measured on the
/// 856-element mesh: the FDEM field, 3.8e-2 from P1, almost all of it a
/// uniform x shift, lost only 4% to 5% of that per 50,000 steps with local
/// damping 0.1 to 0.8). So the pin is released, the body relaxes with its mean x
/// velocity removed after every step (no x momentum: the unpinned body
/// would otherwise drift under the damping forces), until the
/// unbalanced-force ratio is below `tol`; then the body is shifted in x so
/// that the corner copies are at the exact displacement again, and the pin
/// is restored. The caller relaxes the pinned body to `tol` (the shift
/// leaves only what the springs between the corner copies carry). Returns
/// the ratio the first stage reached.
fn release_pin(sim: &mut Simulation, problem: &Problem, tol: f64, max_steps: u64) -> Result<f64, String> {
    let (_, points) = problem.conditions();
    let n = sim.model.nodes.len();
    let pinned: Vec<usize> = (0..n)
        .filter(|&i| points.iter().any(|&(p, bits)| bits & 1 != 0 && at_point(sim.model.nodes.pos0[i], p)))
        .collect();
    for &i in &pinned {
        sim.model.nodes.fixed[i] &= !1;
    }
    // No x momentum: the mean x velocity of the free components is
    // removed after every step.
    let mut no_drift = |sim: &mut Simulation, _: &Rules| -> Result<Flow, SolverError> {
        let nodes = &mut sim.model.nodes;
        let (mut mv, mut mass) = (0.0, 0.0);
        for i in 0..n {
            if nodes.fixed[i] & 1 == 0 {
                mv += nodes.mass[i] * nodes.vel[i][0];
                mass += nodes.mass[i];
            }
        }
        let v = mv / mass;
        for i in 0..n {
            if nodes.fixed[i] & 1 == 0 {
                nodes.vel[i][0] -= v;
            }
        }
        Ok(Flow::Continue)
    };
    let mut rules = Rules::until(max_steps).converged(tol, 50);
    drive(sim, &mut rules, &mut [&mut no_drift]).into_result().map_err(|e| format!("{}: {e}", problem.name))?;
    let ratio = rules.readings.ratio;
    let nodes = &mut sim.model.nodes;
    let s = load_scale(problem);
    let shift = pinned.iter().map(|&i| nodes.displacement(i)[0] - s * problem.exact(nodes.pos0[i]).0[0]).sum::<f64>()
        / pinned.len().max(1) as f64;
    for i in 0..n {
        nodes.pos[i][0] -= shift;
    }
    for &i in &pinned {
        hold(sim, problem, i, 0b01);
    }
    Ok(ratio)
}

/// The first stage of a nodal-mass relaxation of a problem held at points
/// ([`Problem::conditions`]: the corner pins and rollers that only fix a
/// rigid motion, and carry no force at equilibrium, because the loads on
/// the rest balance). Against such a point the rigid motion it fixes is a
/// mode whose only stiffness is the elements at the point, against the
/// whole body's mass, far the slowest of the body (the Griffith plate's
/// level 0: `omega dt` about 3.6e-4, a period of about 17,000 steps).
/// So the points are released and the body relaxes to `tol` with the rigid
/// motions they fixed taken out of its velocity after every step (those
/// no other support fixes: a translation in x or y where no node is held in
/// that direction, the rotation where none is held at all; mass-weighted
/// mean velocity, and angular velocity about the centre of mass); then the
/// body is moved rigidly (a translation and an exact rotation, least
/// squares over the held components, three Newton passes) so that the
/// points' copies are at their exact displacement on average, and the
/// points are held again. The caller relaxes the held body to `tol`: what
/// is left is what the springs between the copies of each point carry.
/// Nothing is done for a problem without points. The static state is the
/// one the held body would reach. With `search` above 0 the first
/// stage searches over that many of its last motions at each kinetic
/// restart and reads its ratio only after a search
/// ([`Simulation::set_search`]), and the held body starts a new search
/// of the same depth; with 0 it reads the ratio every 50 steps.
pub fn release_points(
    sim: &mut Simulation,
    problem: &Problem,
    tol: f64,
    max_steps: u64,
    search: usize,
) -> Result<(), String> {
    let (_, points) = problem.conditions();
    if points.is_empty() {
        return Ok(());
    }
    let held: Vec<(Vec<usize>, u8, [f64; 2])> =
        points.iter().map(|&(p, bits)| (copies_at(&sim.model.nodes, p), bits, p)).collect();
    for (copies, bits, _) in &held {
        for &i in copies {
            sim.model.nodes.fixed[i] &= !bits;
        }
    }
    let fixed = &sim.model.nodes.fixed;
    let free = [0, 1].map(|c| fixed.iter().all(|&f| f & (1 << c) == 0));
    let turn = free[0] && free[1];
    let mut no_rigid_motion = move |sim: &mut Simulation, _: &Rules| -> Result<Flow, SolverError> {
        remove_rigid_motion(&mut sim.model.nodes, free, turn);
        Ok(Flow::Continue)
    };
    sim.set_search(search);
    drive(sim, &mut Rules::until(max_steps).converged(tol, 50), &mut [&mut no_rigid_motion])
        .into_result()
        .map_err(|e| format!("{}: {e}", problem.name))?;
    // The rigid motion (tx, ty, theta) that puts the held components at
    // their exact displacement, in the least-squares sense.
    let s = load_scale(problem);
    let unknowns: Vec<usize> = (0..3).filter(|&k| if k < 2 { free[k] } else { turn }).collect();
    for _ in 0..3 {
        let nodes = &sim.model.nodes;
        let (mut ata, mut atb) = (
            nalgebra::DMatrix::<f64>::zeros(unknowns.len(), unknowns.len()),
            nalgebra::DVector::<f64>::zeros(unknowns.len()),
        );
        // Every point has a copy: `setup` fails on a point without one.
        for (copies, bits, p) in &held {
            let m = copies.len() as f64;
            let at = |c: usize| copies.iter().map(|&i| nodes.pos[i][c]).sum::<f64>() / m;
            let q = [at(0), at(1)];
            let exact = problem.exact(*p).0;
            for c in 0..2 {
                if bits & (1 << c) == 0 {
                    continue;
                }
                let r = p[c] + s * exact[c] - q[c];
                // d(position c) / d(tx, ty, theta) about the origin.
                let row =
                    [if c == 0 { 1.0 } else { 0.0 }, if c == 1 { 1.0 } else { 0.0 }, if c == 0 { -q[1] } else { q[0] }];
                for (a, &ka) in unknowns.iter().enumerate() {
                    atb[a] += row[ka] * r;
                    for (b, &kb) in unknowns.iter().enumerate() {
                        ata[(a, b)] += row[ka] * row[kb];
                    }
                }
            }
        }
        let Some(x) = ata.lu().solve(&atb) else {
            return Err(format!("{}: the held points do not fix the released rigid motions", problem.name));
        };
        let mut m = [0.0; 3];
        for (a, &k) in unknowns.iter().enumerate() {
            m[k] = x[a];
        }
        let (sin, cos) = m[2].sin_cos();
        for p in &mut sim.model.nodes.pos {
            *p = [cos * p[0] - sin * p[1] + m[0], sin * p[0] + cos * p[1] + m[1]];
        }
    }
    for v in &mut sim.model.nodes.vel {
        *v = [0.0; 2];
    }
    for (copies, bits, _) in &held {
        for &i in copies {
            hold(sim, problem, i, *bits);
        }
    }
    // The points the search knew are those of the released body.
    sim.set_search(search);
    Ok(())
}

/// Take out of `nodes`' velocities their mass-weighted mean in each
/// direction `free`, and, if `turn`, their angular velocity about the
/// centre of mass c (`omega = sum m (x - c) x (v - V) / sum m |x - c|^2`,
/// V the mean velocity). One pass gathers the sums, a second applies them.
fn remove_rigid_motion(nodes: &mut fdem::model::Nodes, free: [bool; 2], turn: bool) {
    let (mut m, mut p, mut mx, mut l, mut j) = (0.0, [0.0; 2], [0.0; 2], 0.0, 0.0);
    for i in 0..nodes.len() {
        let (w, x, v) = (nodes.mass[i], nodes.pos[i], nodes.vel[i]);
        m += w;
        for c in 0..2 {
            p[c] += w * v[c];
            mx[c] += w * x[c];
        }
        l += w * (x[0] * v[1] - x[1] * v[0]);
        j += w * (x[0] * x[0] + x[1] * x[1]);
    }
    let v = [0, 1].map(|c| if free[c] { p[c] / m } else { 0.0 });
    let (centre, mut omega) = ([mx[0] / m, mx[1] / m], 0.0);
    if turn {
        // About the centre and relative to the mean motion (both
        // directions are free when the body may turn).
        let l_c = l - (centre[0] * p[1] - centre[1] * p[0]);
        let j_c = j - m * (centre[0] * centre[0] + centre[1] * centre[1]);
        omega = l_c / j_c;
    }
    for i in 0..nodes.len() {
        let (x, y) = (nodes.pos[i][0] - centre[0], nodes.pos[i][1] - centre[1]);
        nodes.vel[i][0] -= v[0] - omega * y;
        nodes.vel[i][1] -= v[1] + omega * x;
    }
}

/// Whether the reference position `q` is the held point `p` (to round-off
/// in its coordinates).
fn at_point(q: [f64; 2], p: [f64; 2]) -> bool {
    (q[0] - p[0]).hypot(q[1] - p[1]) < 1e-12 * (1.0 + p[0].abs() + p[1].abs())
}

/// The node copies whose reference position is the held point `p`.
fn copies_at(nodes: &fdem::model::Nodes, p: [f64; 2]) -> Vec<usize> {
    (0..nodes.len()).filter(|&i| at_point(nodes.pos0[i], p)).collect()
}

/// The relative L2 difference of the displacements `a` from `b`, over
/// every node copy (the same mesh): `sqrt(sum |a - b|^2 / sum |b|^2)`.
pub fn relative_difference(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    let (mut diff, mut norm) = (0.0, 0.0);
    for (ua, ub) in a.iter().zip(b) {
        diff += (ua[0] - ub[0]).powi(2) + (ua[1] - ub[1]).powi(2);
        norm += ub[0].powi(2) + ub[1].powi(2);
    }
    (diff / norm).sqrt()
}

/// Hold the components `bits` of node `i` at the exact displacement
/// (times the problem's [`load_scale`]).
fn hold(sim: &mut Simulation, problem: &Problem, i: usize, bits: u8) {
    let s = load_scale(problem);
    let n = &mut sim.model.nodes;
    let u = problem.exact(n.pos0[i]).0.map(|c| s * c);
    for c in 0..2 {
        if bits & (1 << c) != 0 {
            n.pos[i][c] = n.pos0[i][c] + u[c];
            n.fixed[i] |= 1 << c;
            n.vel_bc[i][c] = 0.0;
        }
    }
}

/// Relax `problem` on `mesh` with springs `beta E t` and local damping
/// `alpha` to the unbalanced-force ratio `tol` (checked every 50 steps),
/// at most `max_steps` steps.
pub fn solve(
    problem: &Problem,
    mesh: &ConformingMesh,
    beta: f64,
    alpha: f64,
    tol: f64,
    max_steps: u64,
) -> Result<FdemField, String> {
    solve_keeping(problem, mesh, beta, alpha, tol, max_steps).map(|(f, _)| f)
}

/// [`solve`], also returning the relaxed simulation (its spring forces
/// and boundary reactions).
pub fn solve_keeping(
    problem: &Problem,
    mesh: &ConformingMesh,
    beta: f64,
    alpha: f64,
    tol: f64,
    max_steps: u64,
) -> Result<(FdemField, Simulation), String> {
    let start = Instant::now();
    let mut sim = setup(problem, mesh, beta, alpha)?;
    let mut ratio = f64::INFINITY;
    if let Shape::Flaw { .. } = problem.shape {
        sim.use_nodal_masses();
        let dt = sim.params().step.dt;
        sim.set_dt(dt * FLAW_STEP);
        let first = release_pin(&mut sim, problem, tol, max_steps)?;
        // The pinned body's ratio is known after its first step; if the
        // first stage used every step, report what it reached.
        ratio = if sim.step >= max_steps { first } else { f64::INFINITY };
    }
    if sim.step < max_steps {
        let mut rules = Rules::until(max_steps).converged(tol, 50);
        drive_bare(&mut sim, &mut rules).into_result().map_err(|e| format!("{}: {e}", problem.name))?;
        ratio = rules.readings.ratio;
    }
    converged(&format!("{} (beta {beta:e}, {} elements)", problem.name, mesh.triangles.len()), tol, max_steps, ratio)?;
    Ok((field(&sim, problem, start, ratio), sim))
}

/// An error naming the relaxation `what` if its ratio did not fall below
/// `tol` within `max_steps`.
fn converged(what: &str, tol: f64, max_steps: u64, ratio: f64) -> Result<(), String> {
    if ratio >= tol {
        return Err(format!("{what}: no convergence to {tol:e} in {max_steps} steps (ratio {ratio:e})"));
    }
    Ok(())
}

/// The relaxed field of `sim`, scaled back by the problem's [`load_scale`].
fn field(sim: &Simulation, problem: &Problem, start: Instant, ratio: f64) -> FdemField {
    let n = &sim.model.nodes;
    let s = load_scale(problem);
    FdemField {
        u: (0..n.len()).map(|i| n.displacement(i).map(|c| c / s)).collect(),
        stress: sim.model.elements.stress.iter().map(|t| t.map(|c| c / s)).collect(),
        steps: sim.step,
        seconds: start.elapsed().as_secs_f64(),
        ratio,
        load_scale: s,
    }
}

/// Relax `problem` on `mesh` (springs `beta E t`) with nodal masses
/// ([`fdem::dynamics::mass`]: every node at the stability limit of the one
/// step) and kinetic damping with a search at each restart, to the
/// unbalanced-force ratio `tol` (read after each search) within
/// `max_steps` ([`relax_nodal`]); the relaxed simulation is returned beside
/// the field. A problem held at points relaxes first with them released
/// ([`release_points`]); no load scale other than the problem's, the full
/// step. Measured on the committed levels, this takes 5.9 to 121 times
/// fewer steps to 1e-5 than local damping at the tuned [`alpha`] with the
/// physical masses, and its fields are within 7.6e-5 of fields relaxed a
/// million steps further (3.3e-5 but for the cantilever; the tables in
/// `docs/results.md`, "Static relaxation").
pub fn solve_nodal_keeping(
    problem: &Problem,
    mesh: &ConformingMesh,
    beta: f64,
    tol: f64,
    max_steps: u64,
) -> Result<(FdemField, Simulation), String> {
    let start = Instant::now();
    let mut sim = setup(problem, mesh, beta, 0.0)?;
    sim.use_nodal_masses();
    sim.set_damping(fdem::dynamics::damping::Damping::Kinetic);
    let ratio = relax_nodal(&mut sim, problem, tol, max_steps)?;
    let what = format!("{} (beta {beta:e}, {} elements, nodal masses)", problem.name, mesh.triangles.len());
    converged(&what, tol, max_steps, ratio)?;
    Ok((field(&sim, problem, start, ratio), sim))
}

/// Relax `sim` (nodal masses, kinetic damping, `problem`'s conditions) to
/// the ratio `tol` within `max_steps` in all: the points released first
/// ([`release_points`]), then the held body ([`search_to`]), both
/// searching over their last [`SEARCH_DEPTH`] motions at each restart.
/// Returns the ratio reached (read after the last search).
pub fn relax_nodal(sim: &mut Simulation, problem: &Problem, tol: f64, max_steps: u64) -> Result<f64, String> {
    release_points(sim, problem, tol, max_steps, SEARCH_DEPTH)?;
    search_to(sim, tol, max_steps).map_err(|e| format!("{}: {e}", problem.name))
}

/// Relax `sim` by its kinetic damping with a search over the last
/// [`SEARCH_DEPTH`] motions at each restart
/// ([`fdem::dynamics::search`]) until the ratio read after a search is
/// below `tol`, or until step `max_steps`. Returns the last ratio read
/// (infinite if no search was made).
pub fn search_to(sim: &mut Simulation, tol: f64, max_steps: u64) -> Result<f64, SolverError> {
    if sim.search.as_ref().map(|s| s.depth()) != Some(SEARCH_DEPTH) {
        sim.set_search(SEARCH_DEPTH);
    }
    let mut rules = Rules::until(max_steps).converged(tol, 50);
    drive_bare(sim, &mut rules).into_result()?;
    Ok(rules.readings.ratio)
}

/// [`solve_nodal_keeping`]'s field.
pub fn solve_nodal(
    problem: &Problem,
    mesh: &ConformingMesh,
    beta: f64,
    tol: f64,
    max_steps: u64,
) -> Result<FdemField, String> {
    solve_nodal_keeping(problem, mesh, beta, tol, max_steps).map(|(f, _)| f)
}

/// Steps over which a kinetic relaxation must lower its unbalanced-force
/// ratio by [`KINETIC_STALL`] to go on.
pub const KINETIC_WINDOW: u64 = 100_000;
/// The least fall of the ratio over [`KINETIC_WINDOW`] steps (5%) for a
/// kinetic relaxation to go on.
pub const KINETIC_STALL: f64 = 0.95;

/// Relax `problem` on `mesh` (springs `beta E t`) by kinetic damping
/// ([`fdem::dynamics::damping::Damping::Kinetic`]: every velocity zeroed at
/// each peak of the kinetic energy, no local damping) until the
/// unbalanced-force ratio is below `tol` (checked every 50 steps), or it
/// falls by less than 5% over [`KINETIC_WINDOW`] steps, or `max_steps`.
///
/// For slender bodies, which local damping relaxes too slowly (the
/// cantilever: at beta = 1e3 and alpha = 0.1 its ratio is still 1.9e-4
/// after 3,000,000 steps on the 135-element level, where kinetic damping
/// reaches 1e-5 in 43,000). On finer levels the ratio stalls (near 3e-5
/// on the cantilever's level 1, 1e-4 on level 2: the high-frequency motion
/// of the bonded node pairs keeps resetting it), so a stall ends the
/// relaxation rather than failing it; the field's `ratio` says what it
/// reached, and the callers compare the field with P1 on the same mesh.
pub fn solve_kinetic(
    problem: &Problem,
    mesh: &ConformingMesh,
    beta: f64,
    tol: f64,
    max_steps: u64,
) -> Result<FdemField, String> {
    let start = Instant::now();
    let mut sim = setup(problem, mesh, beta, 0.0)?;
    sim.set_damping(fdem::dynamics::damping::Damping::Kinetic);
    let mut rules = Rules::until(max_steps).converged(tol, 50).stall(KINETIC_WINDOW, KINETIC_STALL);
    drive_bare(&mut sim, &mut rules).into_result().map_err(|e| format!("{}: {e}", problem.name))?;
    let ratio = rules.readings.ratio;
    Ok(field(&sim, problem, start, ratio))
}
