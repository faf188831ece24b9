//! Uniaxial compression of an intact block: the apparent Young's modulus.
//!
//! On the structured mesh (square cells of side h, each split by its
//! lower-left to upper-right diagonal) the uniform-stress state is an exact
//! discrete equilibrium: every element carries the same stress sigma and
//! every interface opens by the jump that makes its end springs carry the
//! traction over their half edge, `[u] = sigma n (t L / 2) / k`. With
//! `k = beta E t` (kn = ks) that is `sigma n L / (2 beta E)`. A family of
//! parallel interfaces of spacing s adds the strain `sym(n (x) [u]) / s`:
//! under `sigma_yy` the horizontal edges (L = h, s = h) add
//! `sigma / (2 beta E)`, the diagonals (L = sqrt(2) h, s = h / sqrt(2)) add
//! `sigma / (2 beta E)` too, the vertical edges nothing. Hence
//!
//! ```text
//! eps_yy = sigma / E' + sigma / (beta E),   E_app = E' / (1 + E' / (beta E))
//! ```
//!
//! with `E' = E` in plane stress and `E / (1 - nu^2)` in plane strain. The
//! bottom roller conflicts with the diagonal jumps in the first row of
//! cells, so the strain is measured between two interior rows, where the
//! state is the periodic one; there the expression is exact up to the
//! relaxation tolerance. The block is loaded by a pressure on its top.

use fdem::mesh::generate::structured;
use fdem::scene::Plane;
use fdem_verification::{material, relax, simulation};

/// Apparent modulus measured between rows `j1` and `j2` of an `nx x ny`
/// block of cells of side 0.1 m under a top pressure of 1 MPa.
fn apparent_modulus(nu: f64, plane: Plane, beta: f64) -> f64 {
    let (nx, ny, h) = (4usize, 20usize, 0.1);
    let mesh = structured(nx as f64 * h, ny as f64 * h, nx, ny);
    let m = material(nu, plane);
    let mut sim = simulation(&mesh, &m, beta, 0.8);
    let p = 1e6;
    // Bottom roller in y, and the corner (0, 0) pinned in x.
    for &i in &sim.model.group("bottom").unwrap().nodes.clone() {
        sim.model.nodes.fixed[i as usize] |= 0b10;
    }
    for i in 0..sim.model.nodes.len() {
        if sim.model.nodes.pos0[i] == [0.0, 0.0] {
            sim.model.nodes.fixed[i] |= 0b01;
        }
    }
    // Top pressure: p t h per edge, half to each node.
    for &[a, b] in &sim.model.group("top").unwrap().edges.clone() {
        for v in [a, b] {
            sim.model.nodes.ext[v as usize][1] -= 0.5 * p * h * m.thickness;
        }
    }
    let steps = relax(&mut sim, RELAX_TOL, 2_000_000);
    println!("beta {beta}: relaxed to {RELAX_TOL:e} in {steps} steps");
    let row_mean = |j: usize| {
        let y = j as f64 * h;
        let (mut s, mut n) = (0.0, 0.0);
        for i in 0..sim.model.nodes.len() {
            if (sim.model.nodes.pos0[i][1] - y).abs() < 1e-9 {
                s += sim.model.nodes.displacement(i)[1];
                n += 1.0;
            }
        }
        s / n
    };
    let (j1, j2) = (6, 14);
    let eps = (row_mean(j2) - row_mean(j1)) / ((j2 - j1) as f64 * h);
    -p / eps
}

/// The unbalanced-force ratio the block is relaxed to. Local damping stalls
/// near 1e-5 on this column once the springs are much stiffer than the
/// elements (the fast relative motion of coincident nodes sets the sign of
/// the damping force, so the slow sway of the column is barely damped);
/// 1e-4 is the tolerance the strain is measured at, well inside the 1%.
const RELAX_TOL: f64 = 1e-4;

fn expected(nu: f64, plane: Plane, beta: f64) -> f64 {
    let m = material(nu, plane);
    let ep = m.plane_modulus();
    ep / (1.0 + ep / (beta * m.youngs_modulus))
}

#[test]
fn apparent_modulus_matches_spring_compliance_and_tends_to_e() {
    for &(nu, plane) in &[(0.25, Plane::Stress), (0.25, Plane::Strain)] {
        let e = material(nu, plane).plane_modulus();
        let mut ratios = Vec::new();
        for &beta in &[1.0, 10.0, 100.0, 1000.0] {
            let got = apparent_modulus(nu, plane, beta);
            let want = expected(nu, plane, beta);
            let err = (got / want - 1.0).abs();
            println!("{plane:?} nu={nu} beta={beta}: E_app = {got:.6e}, expected {want:.6e}, error {err:.2e}");
            assert!(err < 0.01, "{plane:?} beta={beta}: E_app {got:e} vs {want:e} ({err:.2e})");
            ratios.push(got / e);
        }
        println!("{plane:?}: E_app / E' at beta 1, 10, 100, 1000: {ratios:?}");
        assert!(ratios.windows(2).all(|w| w[1] > w[0]), "not increasing with stiffness: {ratios:?}");
        assert!((1.0 - ratios[3]).abs() < 2e-3, "beta = 1000 still {:.2e} away from E'", 1.0 - ratios[3]);
    }
}
