//! Setting a simulation up from a scene: the boundary conditions, the
//! initial velocities, the damping and the time step, and the few
//! constants a harness may change afterwards.
//!
//! [`Simulation::new`] is the scene's order: explode the mesh and build the
//! model's constants ([`Simulation::from_model`]: masses, reference shapes,
//! the Gershgorin time-step limit), set nodal masses where `time.mass`
//! asks for them and kinetic damping where `damping.kind` does, apply the
//! `[[boundary]]` list, start
//! on the uniaxial motion where `time.initial_velocity` asks for it,
//! damp against the mean motion where `damping.mean_steps` does, and take
//! the step the scene's time-step policy gives
//! ([`crate::dynamics::timestep::scene_dt`]).

use crate::contact::edge_of;
use crate::contact::semi_spring;
use crate::dynamics::damping::{Against, Damping, DampingFrame};
use crate::dynamics::mass::{MassRule, nodal_masses};
use crate::dynamics::search::Search;
use crate::dynamics::timestep::{TimeStep, damped_limit, limit_with_extra, scene_dt, stable_step};
use crate::error::SceneError;
use crate::geometry::diameter;
use crate::interface::softening::Softening;
use crate::mesh::ConformingMesh;
use crate::mesh::explode::explode;
use crate::pipeline::{Params, Simulation};
use crate::scene::{Axis, BoundaryKind, DampingKind, InitialVelocity, Plane, Scene};

/// Whether the softening law's fracture energies are large enough for every
/// spring of the model to soften ([`Softening::smallest`] at the longest
/// interface); the key and the reason if not.
fn check_softening(sim: &Simulation, soft: &Softening) -> Result<(), (&'static str, String)> {
    let (p, ifs) = (&sim.params, &sim.model.interfaces);
    let longest = ifs.length.iter().fold(0.0f64, |m, &l| m.max(l));
    let area = 0.5 * p.elastic.thickness * longest;
    let s = &p.springs;
    let (g1, g2) = Softening::smallest(s.tensile_strength, s.cohesion, s.kn, s.ks, area);
    for (key, g, least, strength, k, mode) in [
        ("interface.fracture_energy", soft.fracture_energy, g1, "T", s.kn, "opening"),
        ("interface.fracture_energy_shear", soft.fracture_energy_shear, g2, "C", s.ks, "slip"),
    ] {
        if g < least {
            return Err((
                key,
                format!(
                    "{g:e} J/m^2 is below the smallest the softening law accepts on this mesh, {least:.4e} J/m^2 \
                     ({strength}^2 A_s / (2 k) with k = {k:e} N/m and the longest interface's end-spring area \
                     A_s = {area:.4e} m^2): the spring's elastic energy at its strength in {mode} is more than G A_s, \
                     so it cannot soften; raise it, or refine the mesh or stiffen the springs"
                ),
            ));
        }
    }
    Ok(())
}

/// Mark the interfaces whose reference midpoints lie in one of `boxes`
/// (`interface.unbreakable`, closed boxes) as unbreakable; the key and the
/// reason for a box that holds no interface, or for one that holds a
/// flaw's interface (a flaw is broken from the start).
fn mark_unbreakable(sim: &mut Simulation, boxes: &[[f64; 4]]) -> Result<(), (String, String)> {
    if boxes.is_empty() {
        return Ok(());
    }
    let (ifs, pos0) = (&mut sim.model.interfaces, &sim.model.nodes.pos0);
    ifs.unbreakable = vec![false; ifs.len()];
    for (k, b) in boxes.iter().enumerate() {
        let key = format!("interface.unbreakable[{k}]");
        let mut held = 0usize;
        for i in 0..ifs.len() {
            let [p, q] = ifs.a[i].map(|n| pos0[n as usize]);
            let m = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
            if m[0] >= b[0] && m[0] <= b[2] && m[1] >= b[1] && m[1] <= b[3] {
                if ifs.flaw[i] != u32::MAX {
                    return Err((
                        key,
                        format!(
                            "the box [{}, {}, {}, {}] m holds the midpoint ({:e}, {:e}) m of a flaw's interface, \
                             which is broken from the start; keep the unbreakable zones off the flaws",
                            b[0], b[1], b[2], b[3], m[0], m[1]
                        ),
                    ));
                }
                ifs.unbreakable[i] = true;
                held += 1;
            }
        }
        if held == 0 {
            return Err((
                key,
                format!(
                    "the box [{}, {}, {}, {}] m holds no interface's midpoint: it lies outside the mesh or between \
                     its element edges",
                    b[0], b[1], b[2], b[3]
                ),
            ));
        }
    }
    Ok(())
}

impl Simulation {
    /// Build the simulation of a validated scene on its conforming mesh:
    /// explode, masses, reference shapes, boundary conditions, initial
    /// velocities, damping, time step.
    pub fn new(scene: &Scene, mesh: &ConformingMesh) -> Result<Simulation, SceneError> {
        let model = explode(mesh);
        let mut sim =
            Simulation::from_model(model, &scene.material, &scene.springs, scene.damping, scene.time.density_scale);
        let err =
            |key: &str, reason: String| SceneError::Invalid { file: scene.origin.clone(), key: key.into(), reason };
        if let Some(soft) = scene.springs.softening {
            check_softening(&sim, &soft).map_err(|(key, reason)| err(key, reason))?;
        }
        mark_unbreakable(&mut sim, &scene.unbreakable).map_err(|(key, reason)| err(&key, reason))?;
        if scene.time.mass == MassRule::Nodal {
            sim.use_nodal_masses();
        }
        if scene.damping_kind == DampingKind::Kinetic {
            sim.set_damping(Damping::Kinetic);
            sim.set_search(scene.damping_search.unwrap_or(0));
        }
        apply_boundaries(&mut sim, scene)?;
        sim.model.nodes.force.copy_from_slice(&sim.model.nodes.ext);
        if scene.time.initial_velocity == InitialVelocity::Uniaxial {
            let nu = scene.material.poisson_ratio;
            let lateral = if scene.material.plane == Plane::Strain { nu / (1.0 - nu) } else { nu };
            sim.start_uniaxial(lateral).map_err(|reason| err("time.initial_velocity", reason))?;
        }
        if let Some(tau) = scene.damping_mean_steps {
            sim.damp_against_mean_motion(tau);
        }
        sim.params.step.dt = scene_dt(&scene.time, sim.params.step.limit).map_err(|e| err("time.dt", e.to_string()))?;
        Ok(sim)
    }

    /// The run's constants.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Whether springs break (on when built; off for purely elastic
    /// problems).
    pub fn set_fracture(&mut self, on: bool) {
        self.params.springs.fracture = on;
    }

    /// Damp the motion from now on by `damping`. Against the mean motion,
    /// the mean starts from the current velocities. The time step is not
    /// changed: [`Simulation::retime`] takes the new damping's limit.
    pub fn set_damping(&mut self, damping: Damping) {
        if let Damping::Local { against: Against::MeanMotion { steps }, .. } = damping {
            assert!(steps >= 1.0 && steps.is_finite(), "a mean over at least one step, got {steps}");
            self.vel_mean.clone_from(&self.model.nodes.vel);
        } else {
            self.vel_mean.clear();
        }
        self.params.damping = damping;
    }

    /// Search over the last `depth` motions at each kinetic-damping
    /// restart ([`crate::dynamics::search`]; 1 to
    /// [`crate::dynamics::search::MAX_DEPTH`], clamped), starting with no
    /// point known; 0 removes the search. It acts only under kinetic
    /// damping. Setting it again after positions or constraints were
    /// changed by hand forgets the points known before.
    pub fn set_search(&mut self, depth: usize) {
        self.search = (depth > 0).then(|| Search::new(depth, self.model.nodes.len()));
        self.searched = false;
    }

    /// Set every node's mass from its own stiffness, so that each sits at
    /// the stability limit of the current step
    /// ([`crate::dynamics::mass`]): the step and its limit are unchanged,
    /// no node becomes heavier. For static relaxation and quasi-static
    /// loading; call it before the first step.
    pub fn use_nodal_masses(&mut self) {
        let p = self.params;
        nodal_masses(&mut self.model, p.elastic.lame, p.elastic.thickness, p.springs.kn, p.springs.ks);
    }

    /// Use the time step `dt` (s), whatever the limit: a step above it is
    /// for tests of what happens then.
    pub fn set_dt(&mut self, dt: f64) {
        self.params.step.dt = dt;
    }

    /// Scale the time step and its limit by `factor`: after the masses
    /// were scaled by hand so that every node's limit grew by it.
    pub fn scale_time_step(&mut self, factor: f64) {
        self.params.step.dt *= factor;
        self.params.step.limit *= factor;
    }

    /// Recompute the stable step's limit from the current masses and
    /// damping (the Gershgorin bound over `sqrt(1 + alpha)`) and use
    /// `safety` times it.
    pub fn retime(&mut self, safety: f64) {
        let p = self.params;
        let (free, node) = stable_step(&self.model, p.elastic.lame, p.elastic.thickness, p.springs.kn, p.springs.ks);
        let limit = damped_limit(free, p.damping.alpha());
        self.params.step = TimeStep { dt: safety * limit, limit, node };
    }

    /// Measure local damping against each node's own mean motion, a moving
    /// average of its velocity over about `tau` steps (at least 1), which
    /// starts from the nodes' current velocities ([`crate::dynamics::integrate::integrate`]'s
    /// equation), instead of the damping frame.
    pub fn damp_against_mean_motion(&mut self, tau: f64) {
        let alpha = self.params.damping.alpha();
        self.set_damping(Damping::Local { alpha, against: Against::MeanMotion { steps: tau } });
    }

    /// Let every free face (an element edge on no interface: the outer
    /// boundary of each body) take part in contact, for scenes of several
    /// bodies that meet. The stable step is lowered to cover the contact
    /// stiffness those faces may add (two semi-springs of `kn`, `ks` per
    /// face at each of its nodes) and the step in use is kept at the same
    /// fraction of the limit.
    pub fn enable_boundary_contact(&mut self) {
        let m = &self.model;
        let mut side = vec![false; 3 * m.elements.len()];
        for i in 0..m.interfaces.len() {
            side[edge_of(m.interfaces.a[i][0], m.interfaces.a[i][1]) as usize] = true;
            side[edge_of(m.interfaces.b[i][0], m.interfaces.b[i][1]) as usize] = true;
        }
        let p = self.params;
        let spring = 2.0 * (p.springs.kn.max(p.springs.ks) + 0.5 * (p.springs.kn - p.springs.ks).abs());
        let mut extra = vec![0.0; m.nodes.len()];
        for (edge, &is_side) in side.iter().enumerate() {
            if !is_side {
                self.contacts.activate(edge as u32);
                let (a, b) = semi_spring::edge_nodes(edge as u32);
                extra[a as usize] += spring;
                extra[b as usize] += spring;
            }
        }
        let best =
            limit_with_extra(&self.model, p.elastic.lame, p.elastic.thickness, p.springs.kn, p.springs.ks, &extra);
        let limit = damped_limit(best, p.damping.alpha());
        // Free faces can meet any other body's faces: the mesh neighbours
        // no longer bound the candidates.
        self.contacts.separated = true;
        self.params.step.dt *= limit / p.step.limit;
        self.params.step.limit = limit;
    }

    /// Start every free node on the homogeneous uniaxial motion between the
    /// platens ([`InitialVelocity::Uniaxial`]): `v_y = a + b y` fitted to
    /// the prescribed y velocities, `v_x = -lateral * b * (x - x_c)`, and
    /// measure local damping against that motion ([`DampingFrame`]).
    /// Errors (with the reason) when the prescribed y velocities do not
    /// span two heights or do not strain the body.
    pub fn start_uniaxial(&mut self, lateral: f64) -> Result<(), String> {
        let n = &mut self.model.nodes;
        let (mut s0, mut s1, mut s2, mut t0, mut t1) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let (mut mass, mut mx) = (0.0, 0.0);
        for i in 0..n.len() {
            mass += n.mass[i];
            mx += n.mass[i] * n.pos0[i][0];
            if n.fixed[i] & 2 != 0 {
                let (y, v) = (n.pos0[i][1], n.vel_bc[i][1]);
                s0 += 1.0;
                s1 += y;
                s2 += y * y;
                t0 += v;
                t1 += v * y;
            }
        }
        let det = s0 * s2 - s1 * s1;
        if s0 < 2.0 || det <= 1e-12 * s2 * s0 {
            return Err(
                "\"uniaxial\" needs y velocities prescribed at two heights (two platens); this scene has none or one"
                    .into(),
            );
        }
        let b = (s0 * t1 - s1 * t0) / det;
        let a = (t0 - b * s1) / s0;
        if b == 0.0 {
            return Err("\"uniaxial\" needs platens that move relative to each other; these prescribe no strain".into());
        }
        let xc = mx / mass;
        let frame = DampingFrame { x0: lateral * b * xc, xx: -lateral * b, y0: a, yy: b };
        if let Damping::Local { against, .. } = &mut self.params.damping {
            *against = Against::Frame(frame);
        }
        for i in 0..n.len() {
            let v = frame.velocity(n.pos0[i]);
            for c in 0..2 {
                if n.fixed[i] & (1 << c) == 0 {
                    n.vel[i][c] = v[c];
                }
            }
        }
        Ok(())
    }
}

/// Apply the scene's `[[boundary]]` list: constraints (fixed, roller,
/// velocity: each constrained component moves at its prescribed velocity
/// from the start) and tractions (lumped to the edge nodes as external
/// forces). The first velocity boundary is the platen whose load the
/// breaks record. An error names the boundary and the reason.
/// The exploded nodes at the mesh node at `p` (m): those of the conforming
/// node nearest to it, which must lie within a millionth of the model's
/// size of it; the reason if none does.
fn point_nodes(sim: &Simulation, p: [f64; 2]) -> Result<Vec<u32>, String> {
    let n = &sim.model.nodes;
    let d2 = |q: [f64; 2]| (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2);
    let Some(near) = (0..n.len()).min_by(|&i, &j| d2(n.pos0[i]).total_cmp(&d2(n.pos0[j]))) else {
        return Err("the mesh has no nodes".into());
    };
    let (q, d) = (n.pos0[near], d2(n.pos0[near]).sqrt());
    if d > 1e-6 * diameter(&n.pos0) {
        return Err(format!(
            "no node of the mesh at ({:e}, {:e}) m: the nearest is at ({:e}, {:e}) m, {d:.3e} m away; give a node's \
             coordinates (put a point there in the mesh)",
            p[0], p[1], q[0], q[1]
        ));
    }
    let parent = n.parent[near];
    Ok((0..n.len() as u32).filter(|&i| n.parent[i as usize] == parent).collect())
}

fn apply_boundaries(sim: &mut Simulation, scene: &Scene) -> Result<(), SceneError> {
    let err = |key: String, reason: String| SceneError::Invalid { file: scene.origin.clone(), key, reason };
    // Which boundary set each constrained component, for conflict messages.
    let mut owner = vec![[usize::MAX; 2]; sim.model.nodes.len()];
    for (k, b) in scene.boundaries.iter().enumerate() {
        // The nodes the boundary holds: at its point, or its edge group's.
        let (nodes, meet): (Vec<u32>, &str) = match b.point {
            Some(p) => {
                let nodes = point_nodes(sim, p).map_err(|reason| err(format!("boundary[{k}].point"), reason))?;
                (nodes, "the point lies on that boundary")
            }
            None => {
                let Some(gi) = sim.model.groups.iter().position(|g| g.name == b.edge) else {
                    let names: Vec<&str> = sim.model.groups.iter().map(|g| g.name.as_str()).collect();
                    return Err(err(
                        format!("boundary[{k}].edge"),
                        format!("the mesh has no edge group \"{}\"; it has {:?}", b.edge, names),
                    ));
                };
                if matches!(b.kind, BoundaryKind::Velocity(_)) && sim.platen.is_none() {
                    sim.platen = Some(gi);
                }
                if let BoundaryKind::Traction { t, pressure } = b.kind {
                    let th = sim.params.elastic.thickness;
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
                (sim.model.groups[gi].nodes.clone(), "the two edges meet there")
            }
        };
        let comps: [Option<f64>; 2] = match b.kind {
            BoundaryKind::Fixed => [Some(0.0), Some(0.0)],
            BoundaryKind::Roller(Axis::X) => [Some(0.0), None],
            BoundaryKind::Roller(Axis::Y) => [None, Some(0.0)],
            BoundaryKind::Velocity(v) => v,
            BoundaryKind::Traction { .. } => unreachable!("a traction acts on an edge and was applied above"),
        };
        let n = &mut sim.model.nodes;
        for i in nodes.into_iter().map(|node| node as usize) {
            for (c, val) in comps.iter().enumerate() {
                let Some(v) = *val else { continue };
                if n.fixed[i] & (1 << c) != 0 && n.vel_bc[i][c] != v {
                    let prior = owner[i][c];
                    return Err(err(
                        format!("boundary[{k}]"),
                        format!(
                            "prescribes the {} velocity {v} m/s at a node that boundary[{prior}] already holds at {} m/s (at ({:.4}, {:.4})); {meet}",
                            ["x", "y"][c],
                            n.vel_bc[i][c],
                            n.pos0[i][0],
                            n.pos0[i][1]
                        ),
                    ));
                }
                // A constrained component moves at its prescribed
                // velocity from the start (the state's kinetic energy
                // and the boundary's work count it from step 0).
                n.fixed[i] |= 1 << c;
                n.vel_bc[i][c] = v;
                n.vel[i][c] = v;
                owner[i][c] = k;
            }
        }
    }
    Ok(())
}
