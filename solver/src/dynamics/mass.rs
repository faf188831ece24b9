//! Nodal fictitious masses for static relaxation (`[time] mass = "nodal"`).
//!
//! With the lumped physical mass `m_i = rho s A t / 3` (s the density
//! scale) every node steps at the one `dt` that the stiffest, lightest
//! node allows ([`crate::dynamics::timestep`]): `dt_i = 2 sqrt(m_i / k_i)`
//! with `k_i` its Gershgorin row sum. On a graded mesh the end springs
//! (a fixed stiffness per end, `kn = beta E t`) make `k_i` about the same at
//! every node while `m_i` grows with the element's area, so `dt_i` grows
//! with the element size and the small elements set a step that the large
//! ones need tens of thousands of times over to relax. Nodal masses put
//! every node at the stability limit of the one step the scene already
//! has:
//!
//! ```text
//! m_i' = k_i dt_min^2 / 4 = m_i (dt_min / dt_i)^2,   dt_min = min_j dt_j
//! ```
//!
//! so the step, its limit and the travel per step of a moving boundary are
//! unchanged, and no node becomes heavier (the node that sets the step
//! keeps its mass; every other one is lightened). `M^-1 K` then has the
//! spectrum of the Jacobi-scaled stiffness, whose lowest frequency (in
//! units of `1 / dt`) depends on the mesh's size in elements across rather
//! than on its ratio of largest to smallest element. This is Underwood's
//! fictitious-mass choice for adaptive dynamic relaxation (Underwood,
//! "Dynamic relaxation", in *Computational Methods for Transient
//! Analysis*, Belytschko and Hughes eds., 1983, ch. 5), the density
//! scaling of UDEC and PFC in their static mode, done once from the bonded
//! (intact) stiffness.
//!
//! The static state does not depend on the masses; the motion towards it
//! does, so nodal masses are for static relaxation and quasi-static
//! loading only. The solver has no body forces (no gravity): every load is
//! a traction, a prescribed velocity or a held displacement, so no load
//! depends on the mass. The kinetic energy, the damping work and the
//! energy balance are those of the fictitious masses, as with a density
//! scale; the frames then carry no nodal velocity by default
//! (`output.velocity`).
//!
//! Checked in the tests: after the scaling every node's own limit equals
//! the step's (to rounding), and the bisection test of the stability suite
//! finds the true limit above the computed one.

use crate::model::Model;

use super::timestep::nodal_limits;

/// How the nodal masses are set: `[time] mass`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub enum MassRule {
    /// The lumped physical mass times `time.density_scale` (the default).
    #[default]
    Uniform,
    /// Every node at the stability limit of the common step (the module's
    /// equation).
    Nodal,
}

/// Scale every node's mass by `(dt_min / dt_i)^2` from its Gershgorin
/// limit `dt_i` (elastic Lame constants `lame` in Pa, thickness `t` in m,
/// end-spring stiffnesses `kn`, `ks` in N/m). Returns `dt_min`, s, which
/// the scaling leaves unchanged. A model with no nodes is left as it is.
pub fn nodal_masses(model: &mut Model, lame: (f64, f64), t: f64, kn: f64, ks: f64) -> f64 {
    let lim = nodal_limits(model, lame, t, kn, ks);
    let lo = lim.iter().fold(f64::INFINITY, |m, &l| m.min(l));
    if !(lo > 0.0 && lo.is_finite()) {
        return lo;
    }
    for (m, &l) in model.nodes.mass.iter_mut().zip(&lim) {
        let r = lo / l;
        *m *= r * r;
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::nodal_masses;
    use crate::Simulation;
    use crate::dynamics::timestep::nodal_limits;
    use crate::mesh::explode::explode;
    use crate::mesh::generate::specimen;
    use crate::scene::{Flaw, Material, Specimen, Springs};

    /// On the paper's specimen with a slot (elements about ten times
    /// smaller at its ends than elsewhere), every node ends at the one
    /// limit, no node is heavier than before, and the node that set the
    /// step keeps its mass.
    #[test]
    fn every_node_ends_at_the_common_limit() {
        let mesh = specimen(&Specimen {
            width: 0.1,
            height: 0.2,
            element_size: 0.01,
            min_angle: 25.0,
            flaws: vec![Flaw { center: [0.05, 0.1], length: 0.03, angle: 0.5, width: 1e-3 }],
        })
        .expect("mesh");
        let m = Material::paper();
        let s = Springs::paper();
        let mut sim = Simulation::from_model(explode(&mesh), &m, &s, 0.8, 1.0);
        let before = sim.model.nodes.mass.clone();
        let lame = m.plane_lame();
        let lim0 = nodal_limits(&sim.model, lame, m.thickness, s.kn, s.ks);
        let (lo, hi) = lim0.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &l| (a.min(l), b.max(l)));
        assert!(hi / lo > 3.0, "a graded mesh: limits from {lo:e} to {hi:e} s");
        let dt = nodal_masses(&mut sim.model, lame, m.thickness, s.kn, s.ks);
        assert_eq!(dt, lo);
        let lim = nodal_limits(&sim.model, lame, m.thickness, s.kn, s.ks);
        for (i, &l) in lim.iter().enumerate() {
            assert!((l / lo - 1.0).abs() < 1e-12, "node {i}: limit {l:e} s, not {lo:e} s");
            assert!(sim.model.nodes.mass[i] <= before[i] * (1.0 + 1e-15), "node {i} became heavier");
        }
        let node = sim.params().step.node as usize;
        assert!((sim.model.nodes.mass[node] / before[node] - 1.0).abs() < 1e-12);
    }
}
