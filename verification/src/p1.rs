//! A small, independent P1 (linear triangle) finite-element solver, the
//! reference for the stability cases on meshes the Python references do
//! not cover (slivers, graded meshes, other Poisson's ratios, other units).
//!
//! The textbook constant-strain triangle (Zienkiewicz and Taylor, The
//! Finite Element Method, vol. 1, ch. 4 of the 5th ed.): for a triangle of
//! area A and thickness t with vertices `(x_a, y_a)`,
//!
//! ```text
//! b_a = y_{a+1} - y_{a+2},   c_a = x_{a+2} - x_{a+1}     (indices mod 3)
//! B_a = 1/(2A) [[b_a, 0], [0, c_a], [c_a, b_a]]           (Voigt, engineering shear)
//! D   = [[l + 2m, l, 0], [l, l + 2m, 0], [0, 0, m]]       (l, m the in-plane Lame constants)
//! K_e = A t B^T D B
//! ```
//!
//! with `m = E / (2 (1 + nu))` and `l = E nu / ((1 + nu)(1 - 2 nu))` in
//! plane strain, `2 l m / (l + 2 m)` in plane stress. The global system is
//! assembled densely and solved by LU (nalgebra) after eliminating the
//! prescribed components: meant for meshes of up to about a thousand
//! nodes. Nothing here calls the solver's element code: the Lame constants,
//! gradients and stiffness are written out again from the formulas above.
//! Checked against the committed scikit-fem solution of the Kirsch plate
//! in `verification/tests/stability`.

// Numerical kernels index several arrays with one loop variable.
#![allow(clippy::needless_range_loop)]

use fdem::Simulation;
use fdem::mesh::ConformingMesh;
use fdem::scene::{Material, Plane};
use nalgebra::{DMatrix, DVector};

/// The in-plane Lame constants `(l, m)` of the formulas above.
pub fn lame(m: &Material) -> (f64, f64) {
    let (e, nu) = (m.youngs_modulus, m.poisson_ratio);
    let mu = e / (2.0 * (1.0 + nu));
    let l = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    match m.plane {
        Plane::Strain => (l, mu),
        Plane::Stress => (2.0 * l * mu / (l + 2.0 * mu), mu),
    }
}

/// `B` (3 x 6) and the area of triangle `e`.
fn strain_matrix(mesh: &ConformingMesh, e: usize) -> ([[f64; 6]; 3], f64) {
    let x = mesh.triangles[e].map(|v| mesh.points[v as usize]);
    let area = 0.5 * ((x[1][0] - x[0][0]) * (x[2][1] - x[0][1]) - (x[2][0] - x[0][0]) * (x[1][1] - x[0][1]));
    let mut b = [[0.0; 6]; 3];
    for a in 0..3 {
        let (p, q) = (x[(a + 1) % 3], x[(a + 2) % 3]);
        let (ba, ca) = ((p[1] - q[1]) / (2.0 * area), (q[0] - p[0]) / (2.0 * area));
        b[0][2 * a] = ba;
        b[1][2 * a + 1] = ca;
        b[2][2 * a] = ca;
        b[2][2 * a + 1] = ba;
    }
    (b, area)
}

/// A P1 solution: nodal displacements of the conforming mesh (m) and the
/// element stresses `[xx, yy, xy]` (Pa).
#[derive(Debug, Clone)]
pub struct P1 {
    pub u: Vec<[f64; 2]>,
    pub stress: Vec<[f64; 3]>,
}

/// Solve `K u = f` on `mesh` with the components in `held` (node,
/// component, displacement) prescribed and the nodal loads `f` (N).
pub fn solve(mesh: &ConformingMesh, m: &Material, held: &[(usize, usize, f64)], f: &[[f64; 2]]) -> P1 {
    let n = mesh.points.len();
    let (l, mu) = lame(m);
    let d = [[l + 2.0 * mu, l, 0.0], [l, l + 2.0 * mu, 0.0], [0.0, 0.0, mu]];
    let mut k = DMatrix::<f64>::zeros(2 * n, 2 * n);
    for e in 0..mesh.triangles.len() {
        let (b, area) = strain_matrix(mesh, e);
        let dofs: Vec<usize> = mesh.triangles[e].iter().flat_map(|&v| [2 * v as usize, 2 * v as usize + 1]).collect();
        for r in 0..6 {
            for c in 0..6 {
                let mut s = 0.0;
                for i in 0..3 {
                    for j in 0..3 {
                        s += b[i][r] * d[i][j] * b[j][c];
                    }
                }
                k[(dofs[r], dofs[c])] += area * m.thickness * s;
            }
        }
    }
    let mut value = vec![None; 2 * n];
    for &(node, c, v) in held {
        value[2 * node + c] = Some(v);
    }
    let free: Vec<usize> = (0..2 * n).filter(|&r| value[r].is_none()).collect();
    let mut u = DVector::<f64>::zeros(2 * n);
    for r in 0..2 * n {
        if let Some(v) = value[r] {
            u[r] = v;
        }
    }
    let kff = DMatrix::from_fn(free.len(), free.len(), |i, j| k[(free[i], free[j])]);
    let rhs = DVector::from_fn(free.len(), |i, _| {
        let r = free[i];
        f[r / 2][r % 2] - (0..2 * n).filter(|&c| value[c].is_some()).map(|c| k[(r, c)] * u[c]).sum::<f64>()
    });
    let x = kff.lu().solve(&rhs).expect("a P1 system with enough supports is regular");
    for (i, &r) in free.iter().enumerate() {
        u[r] = x[i];
    }
    let u: Vec<[f64; 2]> = (0..n).map(|i| [u[2 * i], u[2 * i + 1]]).collect();
    let stress = (0..mesh.triangles.len())
        .map(|e| {
            let (b, _) = strain_matrix(mesh, e);
            let ue: Vec<f64> = mesh.triangles[e].iter().flat_map(|&v| u[v as usize]).collect();
            let eps: [f64; 3] = std::array::from_fn(|i| (0..6).map(|c| b[i][c] * ue[c]).sum());
            std::array::from_fn(|i| (0..3).map(|j| d[i][j] * eps[j]).sum())
        })
        .collect();
    P1 { u, stress }
}

/// The P1 solution of the problem an FDEM simulation of `mesh` (not yet
/// stepped) is set up to solve: a conforming node is held in a component
/// when any of its copies is, at that copy's displacement, and carries the
/// sum of its copies' external forces.
pub fn solve_like(mesh: &ConformingMesh, m: &Material, sim: &Simulation) -> P1 {
    let nodes = &sim.model.nodes;
    let mut f = vec![[0.0; 2]; mesh.points.len()];
    let mut held: Vec<Option<f64>> = vec![None; 2 * mesh.points.len()];
    for i in 0..nodes.len() {
        let p = nodes.parent[i] as usize;
        let d = nodes.displacement(i);
        for c in 0..2 {
            f[p][c] += nodes.ext[i][c];
            if nodes.fixed[i] & (1 << c) != 0 && held[2 * p + c].is_none() {
                held[2 * p + c] = Some(d[c]);
            }
        }
    }
    let held: Vec<(usize, usize, f64)> =
        held.iter().enumerate().filter_map(|(r, v)| v.map(|v| (r / 2, r % 2, v))).collect();
    solve(mesh, m, &held, &f)
}
