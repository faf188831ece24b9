//! The simulation and its time step.
//!
//! [`Simulation::step`] is the one place where the stage order of a step
//! is written (seed eq. 1, `m a = F_element + F_interface + F_damping +
//! F_external`):
//!
//! 1. external forces (tractions) start the unbalanced force;
//! 2. element forces, corotational CST ([`crate::element::cst`]);
//! 3. interface forces of the bonded springs ([`crate::interface::spring`]);
//! 4. contact forces of broken interfaces (the fracture issue; a scene with
//!    no broken interface costs nothing here);
//! 5. local damping and central-difference integration with the boundary
//!    conditions ([`crate::dynamics`]), which also checks for divergence.
//!
//! No step allocates: every array is sized when the simulation is built.

use crate::dynamics::integrate::integrate;
use crate::dynamics::timestep::stable_step;
use crate::element::cst;
use crate::error::{SceneError, SolverError};
use crate::interface::spring::{add_spring_forces, spring_energy};
use crate::mesh::ConformingMesh;
use crate::mesh::explode::explode;
use crate::model::Model;
use crate::scene::{Axis, BoundaryKind, Material, Scene, Springs, UnstableDt};

/// Constants of a run.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Params {
    /// Plane Lame constants `(lambda', mu)`, Pa.
    pub lame: (f64, f64),
    pub thickness: f64,
    pub kn: f64,
    pub ks: f64,
    /// Local damping coefficient.
    pub alpha: f64,
    /// Time step in use, s.
    pub dt: f64,
    /// Computed stability limit, s: the Gershgorin bound divided by
    /// `sqrt(1 + alpha)` for the damping (before the safety factor).
    pub dt_limit: f64,
    /// Node whose limit is the smallest.
    pub dt_node: u32,
    /// A node that moves further than this (m) marks a diverged run.
    pub max_travel: f64,
}

/// Energies of the current state, J.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct Energies {
    pub kinetic: f64,
    pub strain: f64,
    pub spring: f64,
}

impl Energies {
    pub fn total(&self) -> f64 {
        self.kinetic + self.strain + self.spring
    }
}

/// A running FDEM simulation.
#[derive(Debug, Clone)]
pub struct Simulation {
    pub model: Model,
    pub params: Params,
    /// Steps taken.
    pub step: u64,
    /// Simulated time, s.
    pub time: f64,
    /// Kinetic energy at the last half step, J.
    pub kinetic: f64,
}

impl Simulation {
    /// Build the simulation of a validated scene on its conforming mesh:
    /// explode, masses, reference shapes, boundary conditions, time step.
    pub fn new(scene: &Scene, mesh: &ConformingMesh) -> Result<Simulation, SceneError> {
        let model = explode(mesh);
        let mut sim =
            Simulation::from_model(model, &scene.material, &scene.springs, scene.damping, scene.time.density_scale);
        let err = |key: String, reason: String| SceneError::Invalid { file: scene.origin.clone(), key, reason };
        // Which boundary set each constrained component, for conflict messages.
        let mut owner = vec![[usize::MAX; 2]; sim.model.nodes.len()];
        for (k, b) in scene.boundaries.iter().enumerate() {
            let Some(gi) = sim.model.groups.iter().position(|g| g.name == b.edge) else {
                let names: Vec<&str> = sim.model.groups.iter().map(|g| g.name.as_str()).collect();
                return Err(err(
                    format!("boundary[{k}].edge"),
                    format!("the mesh has no edge group \"{}\"; it has {:?}", b.edge, names),
                ));
            };
            let comps: [Option<f64>; 2] = match b.kind {
                BoundaryKind::Fixed => [Some(0.0), Some(0.0)],
                BoundaryKind::Roller(Axis::X) => [Some(0.0), None],
                BoundaryKind::Roller(Axis::Y) => [None, Some(0.0)],
                BoundaryKind::Velocity(v) => v,
                BoundaryKind::Traction { t, pressure } => {
                    let th = sim.params.thickness;
                    let nodes = &mut sim.model.nodes;
                    for &[p, q] in &sim.model.groups[gi].edges {
                        let (xp, xq) = (nodes.pos0[p as usize], nodes.pos0[q as usize]);
                        let (dx, dy) = (xq[0] - xp[0], xq[1] - xp[1]);
                        // Outward normal times length: the edge turned clockwise.
                        let (nl_x, nl_y) = (dy, -dx);
                        let l = (dx * dx + dy * dy).sqrt();
                        let fx = 0.5 * th * (t[0] * l - pressure * nl_x);
                        let fy = 0.5 * th * (t[1] * l - pressure * nl_y);
                        for v in [p, q] {
                            nodes.ext[v as usize][0] += fx;
                            nodes.ext[v as usize][1] += fy;
                        }
                    }
                    continue;
                }
            };
            for &node in &sim.model.groups[gi].nodes {
                let nodes = &mut sim.model.nodes;
                let i = node as usize;
                for (c, val) in comps.iter().enumerate() {
                    let Some(v) = *val else { continue };
                    if nodes.fixed[i] & (1 << c) != 0 && nodes.vel_bc[i][c] != v {
                        let prior = owner[i][c];
                        return Err(err(
                            format!("boundary[{k}]"),
                            format!(
                                "prescribes the {} velocity {v} m/s at a node that boundary[{prior}] already holds at {} m/s (at ({:.4}, {:.4})); the two edges meet there",
                                ["x", "y"][c],
                                nodes.vel_bc[i][c],
                                nodes.pos0[i][0],
                                nodes.pos0[i][1]
                            ),
                        ));
                    }
                    nodes.fixed[i] |= 1 << c;
                    nodes.vel_bc[i][c] = v;
                    owner[i][c] = k;
                }
            }
        }
        sim.model.nodes.force.copy_from_slice(&sim.model.nodes.ext);
        if let Some(dt) = scene.time.dt {
            let limit = sim.params.dt_limit;
            if dt > limit {
                match scene.time.unstable_dt {
                    UnstableDt::Error => {
                        return Err(err("time.dt".into(), SolverError::UnstableTimeStep { dt, limit }.to_string()));
                    }
                    UnstableDt::Clamp => {
                        eprintln!(
                            "warning: time.dt = {dt:e} s is above the stability limit {limit:e} s; using {:e} s",
                            scene.time.safety * limit
                        );
                        sim.params.dt = scene.time.safety * limit;
                    }
                }
            } else {
                sim.params.dt = dt;
            }
        } else {
            sim.params.dt = scene.time.safety * sim.params.dt_limit;
        }
        Ok(sim)
    }

    /// Build from an exploded model with no boundary conditions: reference
    /// shapes, lumped masses `rho s A t / 3` (s the density scale) and the
    /// time step `0.9` times the computed limit.
    ///
    /// # Panics
    /// If an element is degenerate or clockwise: [`ConformingMesh::check`]
    /// rules that out for every mesh the crate builds or reads.
    pub fn from_model(
        mut model: Model,
        material: &Material,
        springs: &Springs,
        alpha: f64,
        density_scale: f64,
    ) -> Simulation {
        let t = material.thickness;
        let rho = material.density * density_scale;
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for e in 0..model.elements.len() {
            let x = [model.nodes.pos0[3 * e], model.nodes.pos0[3 * e + 1], model.nodes.pos0[3 * e + 2]];
            let (g, a) = cst::reference(x).expect("mesh checked: counter-clockwise, non-degenerate");
            model.elements.grad[e] = g;
            model.elements.area[e] = a;
            for (k, p) in x.iter().enumerate() {
                model.nodes.mass[3 * e + k] = rho * a * t / 3.0;
                for c in 0..2 {
                    lo[c] = lo[c].min(p[c]);
                    hi[c] = hi[c].max(p[c]);
                }
            }
        }
        let lame = material.plane_lame();
        let (dt_free, dt_node) = stable_step(&model, lame, t, springs.kn, springs.ks);
        // Local damping adds up to alpha |F| to a decelerating node's force,
        // which acts as a stiffness up to (1 + alpha) times the elastic one.
        let dt_limit = dt_free / (1.0 + alpha).sqrt();
        let diameter = ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2)).sqrt();
        Simulation {
            model,
            params: Params {
                lame,
                thickness: t,
                kn: springs.kn,
                ks: springs.ks,
                alpha,
                dt: 0.9 * dt_limit,
                dt_limit,
                dt_node,
                max_travel: 10.0 * diameter,
            },
            step: 0,
            time: 0.0,
            kinetic: 0.0,
        }
    }

    /// One time step; the stage order is the module's list.
    pub fn step(&mut self) -> Result<(), SolverError> {
        let p = self.params;
        let m = &mut self.model;
        // 1. External forces start the sum.
        m.nodes.force.copy_from_slice(&m.nodes.ext);
        // 2. Element forces.
        let el = &mut m.elements;
        let (pos, force) = (&m.nodes.pos, &mut m.nodes.force);
        let mut inverted = None;
        for e in 0..el.area.len() {
            let x = [pos[3 * e], pos[3 * e + 1], pos[3 * e + 2]];
            let o = cst::element(x, &el.grad[e], el.area[e], p.lame, p.thickness);
            for k in 0..3 {
                force[3 * e + k][0] += o.force[k][0];
                force[3 * e + k][1] += o.force[k][1];
            }
            el.stress[e] = o.stress;
            el.strain[e] = o.strain;
            if inverted.is_none() && (o.jacobian.is_nan() || o.jacobian <= 0.0) {
                inverted = Some((e as u32, o.jacobian));
            }
        }
        if let Some((element, ratio)) = inverted {
            if !ratio.is_finite() {
                return Err(self.diverged(element, 3 * element, "a non-finite element deformation"));
            }
            return Err(SolverError::InvertedElement { element, step: self.step, ratio });
        }
        // 3. Bonded interface springs.
        add_spring_forces(&mut m.interfaces, &m.nodes.pos, p.kn, p.ks, &mut m.nodes.force);
        // 4. Contact: no broken interface carries contact yet.
        // 5. Damping and integration.
        let out = integrate(&mut m.nodes, p.dt, p.alpha, p.max_travel);
        self.step += 1;
        self.time += p.dt;
        self.kinetic = out.kinetic;
        if let Some(node) = out.diverged {
            let what = if m.nodes.pos[node as usize].iter().all(|v| v.is_finite()) {
                format!("a displacement beyond {:.3e} m (10 times the specimen's size)", p.max_travel)
            } else {
                "a non-finite position".to_string()
            };
            return Err(self.diverged(node / 3, node, &what));
        }
        Ok(())
    }

    fn diverged(&self, element: u32, node: u32, what: &str) -> SolverError {
        SolverError::Diverged {
            step: self.step,
            element,
            node,
            what: what.to_string(),
            dt: self.params.dt,
            dt_stable: self.params.dt_limit,
        }
    }

    /// Energies of the current state (positions at t, velocities at the
    /// last half step).
    pub fn energies(&self) -> Energies {
        let (m, p) = (&self.model, &self.params);
        let mut strain = 0.0;
        for e in 0..m.elements.len() {
            let x = [m.nodes.pos[3 * e], m.nodes.pos[3 * e + 1], m.nodes.pos[3 * e + 2]];
            strain += cst::energy(x, &m.elements.grad[e], m.elements.area[e], p.lame, p.thickness);
        }
        let kinetic = (0..m.nodes.len())
            .map(|i| 0.5 * m.nodes.mass[i] * (m.nodes.vel[i][0].powi(2) + m.nodes.vel[i][1].powi(2)))
            .sum();
        Energies { kinetic, strain, spring: spring_energy(&m.interfaces, p.kn, p.ks) }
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
