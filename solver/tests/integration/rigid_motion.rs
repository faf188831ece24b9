//! A rigidly moved specimen (translation plus rotation up to 90 degrees)
//! must carry no element and no interface force: the corotational element
//! and the current-configuration spring frame are objective.

use crate::paper;
use fdem::Simulation;
use fdem::mesh::explode::explode;

#[test]
fn rigid_motion_gives_no_force() {
    let mesh = paper::mesh(0.01);
    let mat = paper::material();
    let springs = paper::springs();
    // Force scale: a strain of 1 on one element edge, E t h.
    let scale = mat.youngs_modulus * mat.thickness * 0.01;
    for &deg in &[0.0, 1e-3, 17.0, 45.0, 90.0] {
        let mut sim = Simulation::from_model(explode(&mesh), &mat, &springs, 0.0, 1.0);
        let (s, c) = f64::to_radians(deg).sin_cos();
        let shift = [0.37, -1.25];
        for p in sim.model.nodes.pos.iter_mut() {
            *p = [c * p[0] - s * p[1] + shift[0], s * p[0] + c * p[1] + shift[1]];
        }
        fdem::drive::steps(&mut sim, 1).unwrap();
        let fmax = sim.model.nodes.force.iter().flatten().fold(0.0f64, |m, f| m.max(f.abs()));
        let imax = sim
            .model
            .interfaces
            .normal
            .iter()
            .chain(&sim.model.interfaces.shear)
            .flatten()
            .fold(0.0f64, |m, f| m.max(f.abs()));
        let smax = sim.model.elements.stress.iter().flatten().fold(0.0f64, |m, f| m.max(f.abs()));
        println!("rotation {deg} deg: max node force {fmax:.2e} N, interface force {imax:.2e} N, stress {smax:.2e} Pa");
        // Round-off only: positions of order 1 m carry errors of 1e-16 m.
        assert!(fmax < 1e-9 * scale, "{deg} deg: node force {fmax:e} N");
        assert!(imax < 1e-9 * scale, "{deg} deg: interface force {imax:e} N");
        assert!(smax < 1e-9 * mat.youngs_modulus, "{deg} deg: stress {smax:e} Pa");
    }
    // The check can fail: a stretch does produce forces.
    let mut sim = Simulation::from_model(explode(&mesh), &mat, &springs, 0.0, 1.0);
    for p in sim.model.nodes.pos.iter_mut() {
        p[0] *= 1.0 + 1e-6;
    }
    fdem::drive::steps(&mut sim, 1).unwrap();
    let fmax = sim.model.nodes.force.iter().flatten().fold(0.0f64, |m, f| m.max(f.abs()));
    assert!(fmax > 1e-7 * scale, "a stretch of 1e-6 gave only {fmax:e} N");
}
