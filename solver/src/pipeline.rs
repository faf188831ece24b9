//! The simulation and its time step.
//!
//! [`Simulation::step`] is the one place where the stage order of a step
//! is written (seed eq. 1, `m a = F_element + F_interface + F_damping +
//! F_external`):
//!
//! 1. external forces (tractions) start the unbalanced force, and
//! 2. element forces, corotational CST ([`crate::element::cst`]), are
//!    added in one pass (each element owns its three nodes);
//! 3. interface forces of the bonded springs, and their breaking by
//!    Mohr-Coulomb with a tension cut-off ([`crate::interface::spring`]);
//!    a break activates both faces of its interface for contact;
//! 4. contact forces of the active faces, semi-spring model
//!    ([`crate::contact`], in parallel by node ownership as the springs,
//!    [`crate::contact::parallel`]; a scene with no active face costs
//!    nothing here);
//! 5. local damping and central-difference integration with the boundary
//!    conditions ([`crate::dynamics`]), which also checks for divergence.
//!
//! No step allocates: every array is sized when the simulation is built.

use rayon::prelude::*;

use crate::contact::broad_phase::Neighbours;
use crate::contact::semi_spring::{self, ContactParams};
use crate::contact::{ContactStage, Contacts, edge_of};
use crate::dynamics::damping::DampingFrame;
use crate::dynamics::integrate::{Partial, integrate};
use crate::dynamics::timestep::{nodal_limits, stable_step};
use crate::element::{batch, cst};
use crate::error::{SceneError, SolverError};
use crate::interface::Break;
use crate::interface::spring::{Fracture, SpringStage, spring_energy};
use crate::mesh::ConformingMesh;
use crate::mesh::explode::explode;
use crate::model::Model;
use crate::scene::{Axis, BoundaryKind, InitialVelocity, Material, Plane, Scene, Springs, UnstableDt};
use crate::timing::{Lap, StageTimes};

/// Elements per parallel task.
const ELEMENT_CHUNK: usize = 256;

/// Elements below which the element stage runs on the calling thread
/// (below about 3,000 elements a stage takes tens of microseconds, and
/// starting parallel work costs a good part of that).
const PARALLEL_ELEMENTS: usize = 12 * ELEMENT_CHUNK;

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
    /// The motion local damping is measured against (at rest unless the
    /// scene starts on the uniaxial field).
    pub damping_frame: DampingFrame,
    /// With `tau > 0`, local damping measures each node's motion against
    /// its own mean velocity over about tau steps instead
    /// ([`Simulation::damp_against_mean_motion`]); 0 for the frame.
    pub damping_mean_steps: f64,
    /// Kinetic damping, for static problems (off in scenes): each time the
    /// kinetic energy falls from one step to the next, a peak has been
    /// passed, and every free velocity is set to zero (Cundall's kinetic
    /// damping of dynamic relaxation; Underwood 1983). It takes the whole
    /// body to rest near each maximum of its kinetic energy, which removes
    /// the slow modes that local damping leaves ringing (the bending of a
    /// slender beam); the static solution is the same.
    pub kinetic_damping: bool,
    /// Time step in use, s.
    pub dt: f64,
    /// Computed stability limit, s: the Gershgorin bound divided by
    /// `sqrt(1 + alpha)` for the damping (before the safety factor).
    pub dt_limit: f64,
    /// Node whose limit is the smallest.
    pub dt_node: u32,
    /// A node that moves further than this (m) marks a diverged run.
    pub max_travel: f64,
    /// Whether springs break (off for purely elastic problems).
    pub fracture: bool,
    /// Tensile strength and cohesion (Pa), friction coefficient.
    pub tensile_strength: f64,
    pub cohesion: f64,
    pub friction: f64,
    pub flaw_friction: f64,
    /// Margin by which the broad phase grows edge boxes, m (a tenth of the
    /// longest reference edge).
    pub contact_margin: f64,
    /// Opening or slip of a broken interface (m) beyond which the elements
    /// count as separated and contact candidates come from the cell grid
    /// rather than the mesh neighbours: a tenth of the shortest interface.
    pub separation_limit: f64,
}

/// Whether some broken interface (or flaw) has opened or slid by more than
/// `limit` metres at either end.
fn separated(ifs: &crate::model::Interfaces, pos: &[[f64; 2]], limit: f64) -> bool {
    let lim2 = limit * limit;
    (0..ifs.len()).any(|i| {
        (0..2).any(|k| {
            !ifs.state[i][k].is_intact() && {
                let (p, q) = (pos[ifs.a[i][k] as usize], pos[ifs.b[i][k] as usize]);
                (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) > lim2
            }
        })
    })
}

/// Energies of the current state, and the energy that has flowed in and
/// out since the start, J.
///
/// ```text
/// work_in + initial = kinetic + strain + spring + contact
///                     + damped + friction + broken  (+ O(dt^2) per step)
/// ```
///
/// `initial` is the total of the first state (the initial velocities'
/// kinetic energy, plus the strain of any prescribed initial
/// displacement); `work_in` the work of the boundaries and external
/// forces; `damped`, `friction` and `broken` what local damping, contact
/// friction and spring breaks took out (a break releases the spring's
/// energy above what its end still carries that step).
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
}

impl Energies {
    /// Kinetic plus potential energy of the state.
    pub fn total(&self) -> f64 {
        self.kinetic + self.strain + self.spring + self.contact
    }

    /// Energy dissipated so far: damping, friction and breaking.
    pub fn dissipated(&self) -> f64 {
        self.damped + self.friction + self.broken
    }

    /// `work_in + initial - (total + dissipated)`: what the balance misses, J.
    pub fn balance_residual(&self) -> f64 {
        self.work_in + self.initial - (self.total() + self.dissipated())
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
    /// Kinetic energy at the start of the last step (central velocity), J.
    pub kinetic: f64,
    /// Contact state and buffers.
    pub contacts: Contacts,
    /// Every spring break so far, in order.
    pub breaks: Vec<Break>,
    /// The group whose load is recorded with each break (the first
    /// velocity boundary), if any.
    pub platen: Option<usize>,
    /// Energy dissipated by friction so far, J.
    pub friction_work: f64,
    /// Energy dissipated by local damping so far, J.
    pub damping_work: f64,
    /// Work done on the body by boundaries and external forces so far, J.
    pub external_work: f64,
    /// Spring energy released by breaks so far, J.
    pub breaking_energy: f64,
    /// Total energy of the first state (set by the first step), J.
    pub initial_energy: f64,
    /// Wall time spent in each stage so far.
    pub stage_times: StageTimes,
    /// The parallel spring stage's buffers and node-to-interface rows.
    pub(crate) springs: SpringStage,
    /// The parallel contact stage's ownership and buffers.
    pub(crate) contact_stage: ContactStage,
    /// `max_n |x_n - X_n|` over every node at the current positions, m, as
    /// the last integration left them; infinite when not known. The
    /// contact stage skips the candidate pairs that cannot touch within it
    /// ([`Simulation::positions_changed`]).
    pub(crate) drift: f64,
    /// Per chunk of nodes: kinetic energy and whether a node diverged.
    pub(crate) partials: Vec<Partial>,
    /// Per node: the mean velocity local damping measures motion against
    /// when `params.damping_mean_steps > 0` (m/s); empty otherwise.
    pub(crate) vel_mean: Vec<[f64; 2]>,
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
            if matches!(b.kind, BoundaryKind::Velocity(_)) && sim.platen.is_none() {
                sim.platen = Some(gi);
            }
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
                    // A constrained component moves at its prescribed
                    // velocity from the start (the state's kinetic energy
                    // and the boundary's work count it from step 0).
                    nodes.fixed[i] |= 1 << c;
                    nodes.vel_bc[i][c] = v;
                    nodes.vel[i][c] = v;
                    owner[i][c] = k;
                }
            }
        }
        sim.model.nodes.force.copy_from_slice(&sim.model.nodes.ext);
        if scene.time.initial_velocity == InitialVelocity::Uniaxial {
            let nu = scene.material.poisson_ratio;
            let lateral = if scene.material.plane == Plane::Strain { nu / (1.0 - nu) } else { nu };
            sim.start_uniaxial(lateral).map_err(|reason| err("time.initial_velocity".into(), reason))?;
        }
        if let Some(tau) = scene.damping_mean_steps {
            sim.damp_against_mean_motion(tau);
        }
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
        let mut contacts = Contacts::new(model.elements.len());
        contacts.neighbours = Neighbours::new(&model.nodes.parent, model.elements.len());
        let ifs = &model.interfaces;
        for i in 0..ifs.len() {
            if ifs.flaw[i] != u32::MAX {
                let (ea, eb) = (edge_of(ifs.a[i][0], ifs.a[i][1]), edge_of(ifs.b[i][0], ifs.b[i][1]));
                contacts.flaw_edge[ea as usize] = true;
                contacts.flaw_edge[eb as usize] = true;
                contacts.activate_interface(ea, eb);
            }
        }
        let spring_stage = SpringStage::new(ifs, model.nodes.len());
        let nodes = model.nodes.len();
        let longest = ifs.length.iter().fold(0.0f64, |m, &l| m.max(l));
        let shortest = ifs.length.iter().fold(f64::INFINITY, |m, &l| m.min(l));
        Simulation {
            model,
            params: Params {
                lame,
                thickness: t,
                kn: springs.kn,
                ks: springs.ks,
                alpha,
                damping_frame: DampingFrame::default(),
                damping_mean_steps: 0.0,
                kinetic_damping: false,
                dt: 0.9 * dt_limit,
                dt_limit,
                dt_node,
                max_travel: 10.0 * diameter,
                fracture: true,
                tensile_strength: springs.tensile_strength,
                cohesion: springs.cohesion,
                friction: springs.friction,
                flaw_friction: springs.flaw_friction,
                contact_margin: 0.1 * longest.max(diameter * 1e-3),
                separation_limit: 0.1 * if shortest.is_finite() { shortest } else { diameter },
            },
            step: 0,
            time: 0.0,
            kinetic: 0.0,
            contacts,
            breaks: Vec::new(),
            platen: None,
            friction_work: 0.0,
            damping_work: 0.0,
            external_work: 0.0,
            breaking_energy: 0.0,
            initial_energy: 0.0,
            stage_times: StageTimes::default(),
            springs: spring_stage,
            contact_stage: ContactStage::default(),
            drift: f64::INFINITY,
            partials: vec![Partial::default(); nodes.div_ceil(crate::dynamics::integrate::CHUNK)],
            vel_mean: Vec::new(),
        }
    }

    /// Measure local damping against each node's own mean motion, a moving
    /// average of its velocity over about `tau` steps (at least 1), which
    /// starts from the nodes' current velocities ([`integrate`]'s
    /// equation), instead of the damping frame.
    pub fn damp_against_mean_motion(&mut self, tau: f64) {
        assert!(tau >= 1.0 && tau.is_finite(), "a mean over at least one step, got {tau}");
        self.params.damping_mean_steps = tau;
        self.vel_mean.clone_from(&self.model.nodes.vel);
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
        let spring = 2.0 * (p.kn.max(p.ks) + 0.5 * (p.kn - p.ks).abs());
        let mut extra = vec![0.0; m.nodes.len()];
        for (edge, &is_side) in side.iter().enumerate() {
            if !is_side {
                self.contacts.activate(edge as u32);
                let (a, b) = semi_spring::edge_nodes(edge as u32);
                extra[a as usize] += spring;
                extra[b as usize] += spring;
            }
        }
        let lim = nodal_limits(&self.model, p.lame, p.thickness, p.kn, p.ks);
        let mut best = f64::INFINITY;
        for (i, &d) in lim.iter().enumerate() {
            let k = 4.0 * self.model.nodes.mass[i] / (d * d) + extra[i];
            best = best.min(2.0 * (self.model.nodes.mass[i] / k).sqrt());
        }
        let limit = best / (1.0 + p.alpha).sqrt();
        // Free faces can meet any other body's faces: the mesh neighbours
        // no longer bound the candidates.
        self.contacts.separated = true;
        self.params.dt *= limit / p.dt_limit;
        self.params.dt_limit = limit;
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
        self.params.damping_frame = frame;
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

    /// Say that node positions were changed other than by [`step`]
    /// (`model.nodes.pos` written directly between steps). The contact
    /// stage skips candidate pairs that cannot touch before the nodes have
    /// moved some way from their reference positions, and knows how far
    /// they are from the last integration; after this call it tests every
    /// pair again until the next step has measured it. Positions set before
    /// the first step need no call.
    ///
    /// [`step`]: Simulation::step
    pub fn positions_changed(&mut self) {
        self.drift = f64::INFINITY;
    }

    /// One time step; the stage order is the module's list.
    ///
    /// Called from outside the thread pool (on two threads or more), the
    /// step hands itself to a worker of the pool and waits, so that its
    /// parallel stages start from inside the pool: a stage started from
    /// outside costs a hand-over and a wake-up of about 10 us on a VM
    /// (0.2 us from inside), and a step has three to six of them. A caller
    /// that steps in a loop does better still to run the loop inside the
    /// pool (`rayon::scope`), as `run` does: then no step pays a hand-over.
    pub fn step(&mut self) -> Result<(), SolverError> {
        if rayon::current_thread_index().is_none() && rayon::current_num_threads() > 1 {
            return rayon::scope(|_| self.step_in_pool());
        }
        self.step_in_pool()
    }

    /// [`Simulation::step`] on the calling thread.
    fn step_in_pool(&mut self) -> Result<(), SolverError> {
        let p = self.params;
        let mut lap = Lap::start();
        let m = &mut self.model;
        // 1-2. External plus element forces: element e owns nodes 3e..3e+2,
        // so it sets their sums outright (no separate pass over `ext`), and
        // elements run in parallel with no synchronisation.
        let el = &mut m.elements;
        let (pos, ext, force) = (&m.nodes.pos, &m.nodes.ext, &mut m.nodes.force);
        let (grad, area) = (&el.grad, &el.area);
        let run = |pos, ext, grad, area, force, stress, strain| {
            let inputs = batch::Inputs { pos, ext, grad, area, lame: p.lame, thickness: p.thickness };
            batch::forces(&inputs, &mut batch::Outputs { force, stress, strain })
        };
        // A small model, or a pool of one thread, runs on the calling
        // thread: there a parallel stage costs more to start than it saves.
        let bad = if area.len() >= PARALLEL_ELEMENTS && rayon::current_num_threads() > 1 {
            let nodes = 3 * ELEMENT_CHUNK;
            (
                pos.par_chunks(nodes),
                ext.par_chunks(nodes),
                grad.par_chunks(ELEMENT_CHUNK),
                area.par_chunks(ELEMENT_CHUNK),
                force.par_chunks_mut(nodes),
                el.stress.par_chunks_mut(ELEMENT_CHUNK),
                el.strain.par_chunks_mut(ELEMENT_CHUNK),
            )
                .into_par_iter()
                .map(|(x, ext, g, a, f, stress, strain)| run(x, ext, g, a, f, stress, strain))
                .reduce(|| false, |x, y| x | y)
        } else {
            run(pos, ext, grad, area, force, &mut el.stress, &mut el.strain)
        };
        if bad {
            // The first inverted element, in element order.
            let (e, ratio) = (0..area.len())
                .map(|e| {
                    let x = [pos[3 * e], pos[3 * e + 1], pos[3 * e + 2]];
                    (e as u32, cst::element(x, &grad[e], area[e], p.lame, p.thickness).jacobian)
                })
                .find(|&(_, j)| j.is_nan() || j <= 0.0)
                .expect("an element was found inverted");
            if !ratio.is_finite() {
                return Err(self.diverged(e, 3 * e, "a non-finite element deformation"));
            }
            return Err(SolverError::InvertedElement { element: e, step: self.step, ratio });
        }
        self.stage_times.elements += lap.lap();
        // 3. Bonded interface springs, and their breaking.
        let fracture = Fracture {
            tensile_strength: p.tensile_strength,
            cohesion: p.cohesion,
            friction: p.friction,
            thickness: p.thickness,
        };
        let first_new = self.breaks.len();
        self.springs.run(
            &mut m.interfaces,
            &m.nodes.pos,
            p.kn,
            p.ks,
            p.fracture.then_some(&fracture),
            &mut m.nodes.force,
            &mut self.breaks,
        );
        for b in &mut self.breaks[first_new..] {
            let i = b.interface as usize;
            let ifs = &m.interfaces;
            b.step = self.step + 1;
            b.time = self.time + p.dt;
            let k = b.end as usize;
            b.pos = m.nodes.pos0[ifs.a[i][k] as usize];
            let energy = |fnor: f64, fsh: f64| 0.5 * (fnor * fnor / p.kn + fsh * fsh / p.ks);
            self.breaking_energy += energy(b.normal, b.shear) - energy(ifs.normal[i][k], ifs.shear[i][k]);
            self.contacts.activate_interface(edge_of(ifs.a[i][0], ifs.a[i][1]), edge_of(ifs.b[i][0], ifs.b[i][1]));
        }
        self.stage_times.springs += lap.lap();
        // 4. Contact of the active faces.
        let c = &mut self.contacts;
        if !c.active.is_empty() {
            let (pos, ifs) = (&m.nodes.pos, &m.interfaces);
            c.update_candidates(pos, &m.nodes.pos0, p.contact_margin, self.drift, || {
                separated(ifs, pos, p.separation_limit)
            });
            self.stage_times.contact_detection += lap.lap();
            let cp =
                ContactParams { kn: p.kn, ks: p.ks, friction: p.friction, flaw_friction: p.flaw_friction, dt: p.dt };
            let (pos, vel) = (&m.nodes.pos, &m.nodes.vel);
            self.friction_work += self.contact_stage.run(c, pos, vel, &cp, self.drift, &mut m.nodes.force);
        }
        if first_new < self.breaks.len()
            && let Some(g) = self.platen
        {
            let load = self.group_load(g).0[1];
            for b in &mut self.breaks[first_new..] {
                b.platen_load = load;
            }
        }
        self.stage_times.contact_forces += lap.lap();
        let m = &mut self.model;
        // 5. Damping and integration.
        let out = integrate(
            &mut m.nodes,
            p.dt,
            p.alpha,
            &p.damping_frame,
            p.damping_mean_steps,
            &mut self.vel_mean,
            p.max_travel,
            &mut self.partials,
        );
        self.stage_times.integration += lap.lap();
        self.step += 1;
        self.time += p.dt;
        if p.kinetic_damping && out.kinetic < self.kinetic {
            // Past a peak of the kinetic energy: stop every free component.
            // The energy taken counts as damping.
            let n = &mut m.nodes;
            for i in 0..n.len() {
                for c in 0..2 {
                    if n.fixed[i] & (1 << c) == 0 {
                        self.damping_work += 0.5 * n.mass[i] * n.vel[i][c] * n.vel[i][c];
                        n.vel[i][c] = 0.0;
                    }
                }
            }
        }
        self.kinetic = out.kinetic;
        self.drift = out.drift;
        self.damping_work += out.damped;
        self.external_work += out.work_in;
        if let Some(node) = out.diverged {
            let what = if self.model.nodes.pos[node as usize].iter().all(|v| v.is_finite()) {
                format!("a displacement beyond {:.3e} m (10 times the specimen's size)", p.max_travel)
            } else {
                "a non-finite position".to_string()
            };
            return Err(self.diverged(node / 3, node, &what));
        }
        if self.step == 1 {
            self.initial_energy = self.energies().total();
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
            (0..el.len()).map(|e| cst::energy_of(el.stress[e], el.strain[e], el.area[e], p.thickness)).sum();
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
            .map(|c| 0.5 * c.weight * (c.normal * c.normal / p.kn + c.shear * c.shear / p.ks))
            .sum();
        Energies {
            kinetic,
            strain,
            spring: spring_energy(&m.interfaces, p.kn, p.ks),
            contact,
            work_in: self.external_work,
            initial: if self.step == 0 { kinetic } else { self.initial_energy },
            damped: self.damping_work,
            friction: self.friction_work,
            broken: self.breaking_energy,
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
