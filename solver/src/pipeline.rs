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
//!    conditions ([`crate::dynamics`]), which also checks for divergence;
//!    under kinetic damping, past a peak of the kinetic energy every free
//!    velocity is zeroed, after a search has moved the body to the
//!    energy's minimum over its last motions where one is set
//!    ([`crate::dynamics::search`]).
//!
//! No step allocates: every array is sized when the simulation is built.
//!
//! Building a simulation from a scene is [`crate::setup`]; what a state
//! measures (energies, the unbalanced-force ratio, boundary loads) is
//! [`crate::measure`]; the dynamic state as one value is [`crate::state`];
//! stepping under stop rules is [`crate::drive`].

use rayon::prelude::*;

use crate::contact::broad_phase::Neighbours;
use crate::contact::semi_spring::ContactParams;
use crate::contact::{ContactStage, Contacts, edge_of};
use crate::dynamics::damping::Damping;
use crate::dynamics::integrate::{Partial, integrate};
use crate::dynamics::search::Search;
use crate::dynamics::timestep::{TimeStep, damped_limit, stable_step};
use crate::element::{batch, cst};
use crate::error::SolverError;
use crate::interface::Break;
use crate::interface::spring::{Fracture, SpringStage};
use crate::model::{Model, SpringState};
use crate::scene::{Material, Springs};
use crate::timing::{Lap, StageTimes};

/// Elements per parallel task.
const ELEMENT_CHUNK: usize = 256;

/// Elements below which the element stage runs on the calling thread
/// (below about 3,000 elements a stage takes tens of microseconds, and
/// starting parallel work costs a good part of that).
const PARALLEL_ELEMENTS: usize = 12 * ELEMENT_CHUNK;

/// Constants of a run, in groups. Read them with [`Simulation::params`];
/// the few a harness may change have their own methods
/// ([`Simulation::set_fracture`], [`Simulation::set_damping`],
/// [`Simulation::set_dt`], [`Simulation::scale_time_step`],
/// [`Simulation::retime`]).
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Params {
    pub elastic: Elastic,
    pub springs: SpringParams,
    pub damping: Damping,
    pub step: TimeStep,
    pub margins: Margins,
}

/// The elastic constants of the elements.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Elastic {
    /// Plane Lame constants `(lambda', mu)`, Pa.
    pub lame: (f64, f64),
    /// Thickness, m.
    pub thickness: f64,
}

/// The interface springs: stiffness per end spring (N/m), whether they
/// break (off for purely elastic problems), their strengths (Pa) and the
/// friction coefficients of broken interfaces and of flaw faces.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct SpringParams {
    pub kn: f64,
    pub ks: f64,
    pub fracture: bool,
    pub tensile_strength: f64,
    pub cohesion: f64,
    pub friction: f64,
    pub flaw_friction: f64,
    /// The softening law's fracture energies; `None`: brittle.
    pub softening: Option<crate::interface::softening::Softening>,
}

/// Distances that bound what a step must look at, m.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Margins {
    /// A node that moves further than this from its reference position
    /// marks a diverged run (ten times the body's diameter).
    pub max_travel: f64,
    /// Margin by which the broad phase grows edge boxes (a tenth of the
    /// longest reference edge).
    pub contact: f64,
    /// Opening or slip of a broken interface beyond which the elements
    /// count as separated and contact candidates come from the cell grid
    /// rather than the mesh neighbours: a tenth of the shortest interface.
    pub separation: f64,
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

/// A running FDEM simulation.
#[derive(Debug, Clone)]
pub struct Simulation {
    pub model: Model,
    pub(crate) params: Params,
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
    /// Under the softening law, every damage onset so far (an end spring
    /// reaching its strength envelope for the first time), in order; the
    /// records' `mode` is [`SpringState::Intact`].
    pub onsets: Vec<Break>,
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
    /// against the mean motion (m/s; [`Against::MeanMotion`]); empty otherwise.
    pub(crate) vel_mean: Vec<[f64; 2]>,
    /// The search at kinetic-damping restarts, if set
    /// ([`Simulation::set_search`]).
    pub search: Option<Search>,
    /// The last step's forces were taken at a point a search moved to
    /// (what a drive's convergence rule reads, when there is a search).
    pub searched: bool,
}

impl Simulation {
    /// Build from an exploded model with no boundary conditions: reference
    /// shapes, lumped masses `rho s A t / 3` (s the density scale) and the
    /// time step `0.9` times the computed limit.
    ///
    /// # Panics
    /// If an element is degenerate or clockwise: [`crate::mesh::ConformingMesh::check`]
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
        for e in 0..model.elements.len() {
            let x = [model.nodes.pos0[3 * e], model.nodes.pos0[3 * e + 1], model.nodes.pos0[3 * e + 2]];
            let (g, a) = cst::reference(x).expect("mesh checked: counter-clockwise, non-degenerate");
            model.elements.grad[e] = g;
            model.elements.area[e] = a;
            for k in 0..3 {
                model.nodes.mass[3 * e + k] = rho * a * t / 3.0;
            }
        }
        if springs.softening.is_some() {
            model.interfaces.softening = vec![Default::default(); model.interfaces.len()];
            model.interfaces.soft = vec![0; model.interfaces.len()];
        }
        let lame = material.plane_lame();
        let (dt_free, dt_node) = stable_step(&model, lame, t, springs.kn, springs.ks);
        let dt_limit = damped_limit(dt_free, alpha);
        let diameter = crate::geometry::diameter(&model.nodes.pos0);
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
                elastic: Elastic { lame, thickness: t },
                springs: SpringParams {
                    kn: springs.kn,
                    ks: springs.ks,
                    fracture: true,
                    tensile_strength: springs.tensile_strength,
                    cohesion: springs.cohesion,
                    friction: springs.friction,
                    flaw_friction: springs.flaw_friction,
                    softening: springs.softening,
                },
                damping: Damping::local(alpha),
                step: TimeStep { dt: 0.9 * dt_limit, limit: dt_limit, node: dt_node },
                margins: Margins {
                    max_travel: 10.0 * diameter,
                    contact: 0.1 * longest.max(diameter * 1e-3),
                    separation: 0.1 * if shortest.is_finite() { shortest } else { diameter },
                },
            },
            step: 0,
            time: 0.0,
            kinetic: 0.0,
            contacts,
            breaks: Vec::new(),
            onsets: Vec::new(),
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
            search: None,
            searched: false,
        }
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
        self.step_storing(true)
    }

    /// [`Simulation::step`], storing the fields a step leaves for output
    /// only if `fields`: the element stresses and strains
    /// (`model.elements.stress`, `strain`) and the end forces of the
    /// intact springs (`model.interfaces.normal`, `shear`). Nothing in a
    /// step reads them, except the softening law its springs' forces
    /// (which it then always stores), so positions, velocities, forces,
    /// states and breaks are the same bits either way; with `fields` false
    /// they keep the values of an earlier step. They are what
    /// [`Simulation::energies`], frames and checkpoints read: a caller
    /// that reads them after a step must have stored them in it. The first
    /// step always stores them (it records the initial energy). A drive
    /// stores them on the schedule of [`crate::drive::Rules::fields_every`].
    pub fn step_storing(&mut self, fields: bool) -> Result<(), SolverError> {
        if rayon::current_thread_index().is_none() && rayon::current_num_threads() > 1 {
            return rayon::scope(|_| self.step_in_pool(fields));
        }
        self.step_in_pool(fields)
    }

    /// [`Simulation::step_storing`] on the calling thread.
    fn step_in_pool(&mut self, fields: bool) -> Result<(), SolverError> {
        let fields = fields || self.step == 0;
        let p = self.params;
        let mut lap = Lap::start();
        let m = &mut self.model;
        if let Some(s) = &mut self.search {
            s.begin_step(&m.nodes.pos);
        }
        // 1-2. External plus element forces: element e owns nodes 3e..3e+2,
        // so it sets their sums outright (no separate pass over `ext`), and
        // elements run in parallel with no synchronisation.
        let el = &mut m.elements;
        let (pos, ext, force) = (&m.nodes.pos, &m.nodes.ext, &mut m.nodes.force);
        let (grad, area) = (&el.grad, &el.area);
        let run = |pos, ext, grad, area, force, stress, strain| {
            let inputs = batch::Inputs { pos, ext, grad, area, lame: p.elastic.lame, thickness: p.elastic.thickness };
            batch::forces(&inputs, &mut batch::Outputs { force, stress, strain, fields })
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
                    (e as u32, cst::element(x, &grad[e], area[e], p.elastic.lame, p.elastic.thickness).jacobian)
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
            tensile_strength: p.springs.tensile_strength,
            cohesion: p.springs.cohesion,
            friction: p.springs.friction,
            thickness: p.elastic.thickness,
            softening: p.springs.softening,
        };
        let (first_new, first_onset) = (self.breaks.len(), self.onsets.len());
        self.springs.run(
            &mut m.interfaces,
            &m.nodes.pos,
            p.springs.kn,
            p.springs.ks,
            p.springs.fracture.then_some(&fracture),
            &mut m.nodes.force,
            &mut self.breaks,
            fields,
        );
        if p.springs.softening.is_some() && first_new < self.breaks.len() {
            // The damage onsets (events of springs still intact) go to
            // their own list.
            let mut k = first_new;
            while k < self.breaks.len() {
                if self.breaks[k].mode == SpringState::Intact {
                    let mut b = self.breaks.remove(k);
                    b.step = self.step + 1;
                    b.time = self.time + p.step.dt;
                    b.pos = m.nodes.pos0[m.interfaces.a[b.interface as usize][b.end as usize] as usize];
                    self.onsets.push(b);
                } else {
                    k += 1;
                }
            }
        }
        for b in &mut self.breaks[first_new..] {
            let i = b.interface as usize;
            let ifs = &m.interfaces;
            b.step = self.step + 1;
            b.time = self.time + p.step.dt;
            let k = b.end as usize;
            b.pos = m.nodes.pos0[ifs.a[i][k] as usize];
            // A spring that softened to its break has dissipated its energy
            // through the law; one that broke at once releases it.
            let softened = ifs.softening.get(i).is_some_and(|h| h[k].kappa > 0.0);
            if !softened {
                let energy = |fnor: f64, fsh: f64| 0.5 * (fnor * fnor / p.springs.kn + fsh * fsh / p.springs.ks);
                self.breaking_energy += energy(b.normal, b.shear) - energy(ifs.normal[i][k], ifs.shear[i][k]);
            }
            self.contacts.activate_interface(edge_of(ifs.a[i][0], ifs.a[i][1]), edge_of(ifs.b[i][0], ifs.b[i][1]));
        }
        self.stage_times.springs += lap.lap();
        // 4. Contact of the active faces.
        let c = &mut self.contacts;
        if !c.active.is_empty() {
            let (pos, ifs) = (&m.nodes.pos, &m.interfaces);
            c.update_candidates(pos, &m.nodes.pos0, p.margins.contact, self.drift, || {
                separated(ifs, pos, p.margins.separation)
            });
            self.stage_times.contact_detection += lap.lap();
            let cp = ContactParams {
                kn: p.springs.kn,
                ks: p.springs.ks,
                friction: p.springs.friction,
                flaw_friction: p.springs.flaw_friction,
                dt: p.step.dt,
            };
            let (pos, vel) = (&m.nodes.pos, &m.nodes.vel);
            self.friction_work += self.contact_stage.run(c, pos, vel, &cp, self.drift, &mut m.nodes.force);
        }
        if (first_new < self.breaks.len() || first_onset < self.onsets.len())
            && let Some(g) = self.platen
        {
            let load = self.group_load(g).0[1];
            for b in self.breaks[first_new..].iter_mut().chain(&mut self.onsets[first_onset..]) {
                b.platen_load = load;
            }
        }
        self.stage_times.contact_forces += lap.lap();
        let m = &mut self.model;
        self.searched = self.search.as_mut().is_some_and(|s| s.after_forces(&m.nodes.force));
        // 5. Damping and integration.
        // A kinetic-damping restart (velocities zeroed in the last step, its
        // kinetic energy recorded as 0; at rest at the start too) starts
        // from rest with a half kick ([`integrate`]).
        let (peak, restart) = (self.kinetic, p.damping == Damping::Kinetic && self.kinetic == 0.0);
        let out = integrate(
            &mut m.nodes,
            p.step.dt,
            if restart { 0.5 * p.step.dt } else { p.step.dt },
            p.damping.alpha(),
            &p.damping.frame(),
            p.damping.mean_steps(),
            &mut self.vel_mean,
            p.margins.max_travel,
            &mut self.partials,
        );
        self.stage_times.integration += lap.lap();
        self.step += 1;
        self.time += p.step.dt;
        self.kinetic = out.kinetic;
        let mut moved = false;
        if p.damping == Damping::Kinetic && out.kinetic < peak {
            // Past a peak of the kinetic energy: stop every free component.
            // The energy taken counts as damping; the kinetic energy is
            // then 0, and the next step a restart. A search first moves the
            // body to the energy's minimum over its last motions.
            self.kinetic = 0.0;
            let n = &mut m.nodes;
            if let Some(flows) = self.search.as_mut().and_then(|s| s.at_restart(n)) {
                self.damping_work += flows.damped;
                self.external_work += flows.work_in;
                moved = true;
            }
            for i in 0..n.len() {
                for c in 0..2 {
                    if n.fixed[i] & (1 << c) == 0 {
                        self.damping_work += 0.5 * n.mass[i] * n.vel[i][c] * n.vel[i][c];
                        n.vel[i][c] = 0.0;
                    }
                }
            }
        }
        // A move leaves the drift unknown.
        self.drift = if moved { f64::INFINITY } else { out.drift };
        self.damping_work += out.damped;
        self.external_work += out.work_in;
        if let Some(node) = out.diverged {
            let what = if self.model.nodes.pos[node as usize].iter().all(|v| v.is_finite()) {
                format!("a displacement beyond {:.3e} m (10 times the specimen's size)", p.margins.max_travel)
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
            dt: self.params.step.dt,
            dt_stable: self.params.step.limit,
        }
    }
}
