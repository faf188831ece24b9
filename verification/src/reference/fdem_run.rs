//! The FDEM solution of a reference problem: the exploded mesh with its
//! springs intact (`k = beta E t` per end spring, breaking off), the
//! problem's boundary conditions, relaxed by dynamic relaxation to an
//! unbalanced-force ratio `tol`.
//!
//! Tractions become consistent nodal loads, the same ones as P1's:
//! `f_a = t_z sum_g w_g t(x_g) N_a(x_g) L` over a 5-point Gauss rule on
//! each loaded edge (exact for a traction up to degree 8; the Python
//! scripts integrate with their own quadrature). Held components are placed
//! at the exact displacement on every copy of the node.

use std::time::Instant;

use fdem::Simulation;
use fdem::mesh::ConformingMesh;

use super::problem::{Condition, Problem};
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
}

/// The relaxation tolerance (unbalanced-force ratio) of the comparisons
/// under mesh refinement.
pub const TOL: f64 = 1e-5;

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
        let found: Vec<usize> = (0..sim.model.nodes.len())
            .filter(|&i| {
                let q = sim.model.nodes.pos0[i];
                (q[0] - p[0]).hypot(q[1] - p[1]) < 1e-12 * (1.0 + p[0].abs() + p[1].abs())
            })
            .collect();
        if found.is_empty() {
            return Err(format!("{}: no mesh node at the held point {p:?}", problem.name));
        }
        for i in found {
            hold(&mut sim, problem, i, bits);
        }
    }
    sim.model.nodes.force.copy_from_slice(&sim.model.nodes.ext);
    Ok(sim)
}

/// Hold the components `bits` of node `i` at the exact displacement.
fn hold(sim: &mut Simulation, problem: &Problem, i: usize, bits: u8) {
    let n = &mut sim.model.nodes;
    let u = problem.exact(n.pos0[i]).0;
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
    let start = Instant::now();
    let mut sim = setup(problem, mesh, beta, alpha)?;
    let mut ratio = f64::INFINITY;
    while sim.step < max_steps {
        sim.step().map_err(|e| format!("{}: {e}", problem.name))?;
        if sim.step.is_multiple_of(50) {
            ratio = sim.unbalanced_ratio();
            if ratio < tol {
                break;
            }
        }
    }
    if ratio >= tol {
        return Err(format!(
            "{} (beta {beta:e}, {} elements): no convergence to {tol:e} in {max_steps} steps (ratio {ratio:e})",
            problem.name,
            mesh.triangles.len()
        ));
    }
    let n = &sim.model.nodes;
    Ok(FdemField {
        u: (0..n.len()).map(|i| n.displacement(i)).collect(),
        stress: sim.model.elements.stress.clone(),
        steps: sim.step,
        seconds: start.elapsed().as_secs_f64(),
        ratio,
    })
}
