//! Patch test on an irregular mesh with the springs intact.
//!
//! Every boundary node (all element copies) is held at `u = A X` and the
//! interior relaxes. A conforming P1 mesh reproduces the constant stress
//! `D sym(A)` exactly. The FDEM mesh does so only in the limit of rigid
//! springs: equilibrium of each exploded node needs its end springs to
//! carry the element's traction over their half edges, i.e. jumps
//! `[u] = sigma n t L / (2 k)` on every interface, and on an irregular mesh
//! those jumps do not close around an interior vertex (their sum is
//! `sigma` times the sum of the edge vectors at the vertex, turned by 90
//! degrees, which vanishes only where a vertex is the centroid of its
//! neighbours). So the element stresses differ from `D sym(A)` by
//! `O(E t / k) = O(1 / beta)`. The test checks that the spread falls like
//! `1 / beta` (a fitted rate near 1) with a constant of order one, down
//! to 1e-3 at beta = 1e3, each relaxed to an unbalanced-force ratio of 1e-7.

use fdem::mesh::generate::specimen;
use fdem::scene::{Plane, Specimen};
use fdem_verification::{material, prescribe, relax, simulation};

/// Largest deviation of any element stress component from `D sym(A)`,
/// relative to the largest exact component.
fn patch_spread(beta: f64) -> (f64, usize) {
    let mesh =
        specimen(&Specimen { width: 1.0, height: 0.8, element_size: 0.15, min_angle: 25.0, flaws: vec![] }).unwrap();
    let m = material(0.3, Plane::Stress);
    let mut sim = simulation(&mesh, &m, beta, 0.8);
    let a = [[1.0e-4, 0.4e-4], [-0.2e-4, -0.5e-4]];
    prescribe(&mut sim, &["bottom", "right", "top", "left"], |x| {
        [a[0][0] * x[0] + a[0][1] * x[1], a[1][0] * x[0] + a[1][1] * x[1]]
    });
    let steps = relax(&mut sim, 1e-7, 3_000_000);
    println!("beta {beta}: relaxed to 1e-7 in {steps} steps");
    let (lambda, mu) = m.plane_lame();
    let (exx, eyy, exy) = (a[0][0], a[1][1], 0.5 * (a[0][1] + a[1][0]));
    let exact = [lambda * (exx + eyy) + 2.0 * mu * exx, lambda * (exx + eyy) + 2.0 * mu * eyy, 2.0 * mu * exy];
    let scale = exact.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let mut dev = 0.0f64;
    for s in &sim.model.elements.stress {
        for c in 0..3 {
            dev = dev.max((s[c] - exact[c]).abs() / scale);
        }
    }
    (dev, mesh.triangles.len())
}

#[test]
fn constant_stress_to_penalty_order() {
    let betas = [1e1, 1e2, 1e3];
    let spreads: Vec<f64> = betas.iter().map(|&b| patch_spread(b).0).collect();
    let n = patch_spread(1e1).1;
    println!("patch test, {n} irregular elements: relative stress spread {spreads:?} at beta {betas:?}");
    // The theory gives spread = C / beta with C set by the mesh geometry
    // (about 1 for this one, min angle 25 degrees); C must stay O(1).
    for (b, s) in betas.iter().zip(&spreads) {
        assert!(s * b < 2.0, "beta {b}: spread {s:e} is {:.2} / beta", s * b);
    }
    let rate = -(spreads[2] / spreads[0]).log10() / 2.0;
    println!("fitted rate of the spread in 1/beta: {rate:.3}");
    assert!((rate - 1.0).abs() < 0.15, "spread falls with rate {rate}, expected 1");
    assert!(spreads[2] < 2e-3);
}
