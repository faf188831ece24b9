//! What a state measures: its energies and the energy balance, the
//! unbalanced-force ratio (the quasi-static convergence measure) and the
//! load a boundary carries.

use crate::element::cst;
use crate::interface::force_law::fracture_energy;
use crate::interface::spring::spring_energy;
use crate::pipeline::Simulation;

/// Energies of the current state, and the energy that has flowed in and
/// out since the start, J.
///
/// ```text
/// work_in + initial = kinetic + strain + spring + contact
///                     + damped + friction + broken + fracture
///                     (+ O(dt^2) per step)
/// ```
///
/// `initial` is the total of the first state (the initial velocities'
/// kinetic energy, plus the strain of any prescribed initial
/// displacement); `work_in` the work of the boundaries and external
/// forces; `damped`, `friction` and `broken` what local damping, contact
/// friction and spring breaks took out (a break releases the spring's
/// energy above what its end still carries that step); `fracture` what the
/// softening law dissipated in damage (`psi_0 dD`,
/// [`crate::interface::softening`]; a spring that softened to its break
/// releases nothing more when it breaks).
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct Energies {
    pub kinetic: f64,
    pub strain: f64,
    pub spring: f64,
    /// Elastic energy in the contact penalty springs.
    pub contact: f64,
    pub work_in: f64,
    pub initial: f64,
    pub damped: f64,
    pub friction: f64,
    pub broken: f64,
    /// Energy the softening law dissipated in damaging springs (zero for
    /// the brittle law), J.
    pub fracture: f64,
}

impl Energies {
    /// Kinetic plus potential energy of the state.
    pub fn total(&self) -> f64 {
        self.kinetic + self.strain + self.spring + self.contact
    }

    /// Energy dissipated so far: damping, friction, breaking and the
    /// softening law's fracture.
    pub fn dissipated(&self) -> f64 {
        self.damped + self.friction + self.broken + self.fracture
    }

    /// `work_in + initial - (total + dissipated)`: what the balance misses, J.
    pub fn balance_residual(&self) -> f64 {
        self.work_in + self.initial - (self.total() + self.dissipated())
    }
}

impl Simulation {
    /// Energies of the state at the start of the last step, time
    /// `time - dt`: strain, spring and contact energy of the positions the
    /// forces were computed from, kinetic energy of the central velocity
    /// there. Their sum is what central differences conserve (up to
    /// `O(dt^2)`) with damping off. Before the first step all are zero but
    /// the kinetic energy of the initial velocities.
    pub fn energies(&self) -> Energies {
        let (m, p) = (&self.model, &self.params);
        let el = &m.elements;
        let strain: f64 =
            (0..el.len()).map(|e| cst::energy_of(el.stress[e], el.strain[e], el.area[e], p.elastic.thickness)).sum();
        let kinetic = if self.step == 0 {
            (0..m.nodes.len())
                .map(|i| 0.5 * m.nodes.mass[i] * (m.nodes.vel[i][0].powi(2) + m.nodes.vel[i][1].powi(2)))
                .sum()
        } else {
            self.kinetic
        };
        let contact = self
            .contacts
            .list()
            .map(|c| 0.5 * c.weight * (c.normal * c.normal / p.springs.kn + c.shear * c.shear / p.springs.ks))
            .sum();
        Energies {
            kinetic,
            strain,
            spring: spring_energy(&m.interfaces, p.springs.kn, p.springs.ks),
            contact,
            work_in: self.external_work,
            initial: if self.step == 0 { kinetic } else { self.initial_energy },
            damped: self.damping_work,
            friction: self.friction_work,
            broken: self.breaking_energy,
            fracture: fracture_energy(&m.interfaces),
        }
    }

    /// The ratio of the largest unbalanced force on a free component to the
    /// largest applied force (reactions of constrained components and
    /// external forces), after the last step. The quasi-static convergence
    /// measure of seed section 2; 1 when nothing is applied but something is
    /// unbalanced, 0 when nothing is.
    pub fn unbalanced_ratio(&self) -> f64 {
        let n = &self.model.nodes;
        let (mut free, mut applied) = (0.0f64, 0.0f64);
        for i in 0..n.len() {
            for c in 0..2 {
                let f = n.force[i][c].abs();
                if n.fixed[i] & (1 << c) != 0 {
                    applied = applied.max(f);
                } else {
                    free = free.max(f);
                }
                applied = applied.max(n.ext[i][c].abs());
            }
        }
        if applied > 0.0 {
            free / applied
        } else if free > 0.0 {
            1.0
        } else {
            0.0
        }
    }

    /// The force the boundary exerts on the body through the constrained
    /// components of a group's nodes (N, summed), and the mean displacement
    /// of those nodes (m).
    pub fn group_load(&self, group: usize) -> ([f64; 2], [f64; 2]) {
        let n = &self.model.nodes;
        let g = &self.model.groups[group];
        let (mut f, mut u) = ([0.0; 2], [0.0; 2]);
        for &i in &g.nodes {
            let i = i as usize;
            let d = n.displacement(i);
            for c in 0..2 {
                if n.fixed[i] & (1 << c) != 0 {
                    f[c] -= n.force[i][c];
                }
                u[c] += d[c];
            }
        }
        let k = g.nodes.len().max(1) as f64;
        (f, [u[0] / k, u[1] / k])
    }
}
