//! The dynamic state of a simulation: everything a step writes that a later
//! step reads, apart from the model it acts on.
//!
//! A run's future is a function of the scene, the mesh (which give the
//! [`crate::model::Model`] and [`crate::pipeline::Params`], rebuilt
//! deterministically) and this state. [`Simulation::state`] takes it out,
//! [`Simulation::restore`] puts it back after checking it against the
//! model; a checkpoint ([`crate::checkpoint`]) is this struct in a binary
//! format. The fields:
//!
//! * step count, time (s), the kinetic energy of the last step (J), and
//!   the energy accounts ([`Accounts`], J);
//! * the wall time spent in each stage so far ([`StageTimes`]: not part of
//!   the results, but summed across a resume like the run's wall time);
//! * per node: position and velocity (m, m/s), the mean velocity local
//!   damping measures against where the scene asks for it (empty
//!   otherwise), the unbalanced force of the last step (N);
//! * per element: stress and strain of the last step (Pa, -);
//! * per interface: the state of both end springs and their forces (N);
//! * every break so far;
//! * under the softening law, each end spring's memory (largest effective
//!   separation, onset, energy dissipated) and every damage onset so far
//!   (both empty for the brittle law);
//! * the contact state ([`ContactState`]);
//! * a search's known points and moves where the scene sets one
//!   ([`SearchState`]), and whether the last step's forces were taken at a
//!   point it moved to.
//!
//! Left out are pure scratch buffers, which every step overwrites before it
//! reads them: the spring stage's end forces and node rows, the per-chunk
//! partial sums of the integration, the broad phase's boxes and entries,
//! the shear carried across a rebuild, the mesh-neighbour lists (derived
//! from the mesh), the index of each active edge (derived from the active
//! list) and the contact stage's ownership and skip budgets (made again by
//! the next step), and a search's copy of the positions at a step's start
//! (taken again at the next step's).
//!
//! Keeping it complete: a field added to [`Simulation`] that a step carries
//! forward must be added here; the unit test `restore_gives_back_every_field`
//! restores a mid-run state into a fresh simulation and compares the two
//! whole simulations as printed by `Debug` (every float exactly), so a
//! field left out fails it.

use serde::{Deserialize, Serialize};

use crate::contact::Contact;
use crate::contact::broad_phase::Method;
use crate::dynamics::search::{Search, SearchState};
use crate::interface::Break;
use crate::interface::softening::History;
use crate::model::SpringState;
use crate::pipeline::Simulation;
use crate::timing::StageTimes;

/// The energy that has flowed in and out since the start, J
/// ([`crate::measure::Energies`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Accounts {
    pub friction: f64,
    pub damping: f64,
    pub external: f64,
    pub breaking: f64,
    pub initial: f64,
}

/// What the contact stage carries from step to step.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ContactState {
    /// The active edges, in the order they became active.
    pub active: Vec<u32>,
    pub broad: Method,
    /// Whether the automatic broad phase has switched to the grid.
    pub separated: bool,
    /// Candidate pairs (indices into `active`) and the elastic shear (N)
    /// their four possible contacts carry.
    pub pairs: Vec<[u32; 2]>,
    pub pair_shear: Vec<[f64; 4]>,
    /// The contacts of the last step, in the order of `pairs`.
    pub list: Vec<Contact>,
    /// Positions of the active edges' nodes when `pairs` was made (m).
    pub built_at: Vec<[[f64; 2]; 2]>,
    /// Steps since `pairs` was made, whether edges became active since, and
    /// how many times it was made.
    pub since_build: u64,
    pub stale: bool,
    pub builds: u64,
}

/// The dynamic state of a [`Simulation`]: the module's list.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct State {
    pub step: u64,
    pub time: f64,
    pub kinetic: f64,
    pub accounts: Accounts,
    pub stage_times: StageTimes,
    pub pos: Vec<[f64; 2]>,
    pub vel: Vec<[f64; 2]>,
    pub vel_mean: Vec<[f64; 2]>,
    pub force: Vec<[f64; 2]>,
    pub stress: Vec<[f64; 3]>,
    pub strain: Vec<[f64; 3]>,
    pub spring_state: Vec<[SpringState; 2]>,
    pub spring_normal: Vec<[f64; 2]>,
    pub spring_shear: Vec<[f64; 2]>,
    pub breaks: Vec<Break>,
    /// The softening law's memory of each end spring and its damage
    /// onsets (both empty for the brittle law).
    pub softening: Vec<[History; 2]>,
    pub onsets: Vec<Break>,
    pub contact: ContactState,
    /// The search at kinetic-damping restarts, if the scene sets one
    /// (`[damping] search`), and whether the last step's forces were taken
    /// at a point it moved to.
    pub search: Option<SearchState>,
    pub searched: bool,
}

impl Simulation {
    /// A copy of the dynamic state.
    pub fn state(&self) -> State {
        let (m, c) = (&self.model, &self.contacts);
        State {
            step: self.step,
            time: self.time,
            kinetic: self.kinetic,
            accounts: Accounts {
                friction: self.friction_work,
                damping: self.damping_work,
                external: self.external_work,
                breaking: self.breaking_energy,
                initial: self.initial_energy,
            },
            stage_times: self.stage_times,
            pos: m.nodes.pos.clone(),
            vel: m.nodes.vel.clone(),
            vel_mean: self.vel_mean.clone(),
            force: m.nodes.force.clone(),
            stress: m.elements.stress.clone(),
            strain: m.elements.strain.clone(),
            spring_state: m.interfaces.state.clone(),
            spring_normal: m.interfaces.normal.clone(),
            spring_shear: m.interfaces.shear.clone(),
            breaks: self.breaks.clone(),
            softening: m.interfaces.softening.clone(),
            onsets: self.onsets.clone(),
            contact: ContactState {
                active: c.active.clone(),
                broad: c.broad,
                separated: c.separated,
                pairs: c.pairs.clone(),
                pair_shear: c.pair_shear.clone(),
                list: c.list().copied().collect(),
                built_at: c.built_at.clone(),
                since_build: c.since_build,
                stale: c.stale,
                builds: c.builds,
            },
            search: self.search.as_ref().map(Search::state),
            searched: self.searched,
        }
    }

    /// Put `state` in place of the current one, after checking that it
    /// fits the model (array lengths, flaw states, indices in range); an
    /// error says what does not fit and leaves the simulation untouched.
    pub fn restore(&mut self, state: State) -> Result<(), String> {
        self.check(&state)?;
        let s = state;
        self.step = s.step;
        self.time = s.time;
        self.kinetic = s.kinetic;
        self.friction_work = s.accounts.friction;
        self.damping_work = s.accounts.damping;
        self.external_work = s.accounts.external;
        self.breaking_energy = s.accounts.breaking;
        self.initial_energy = s.accounts.initial;
        self.stage_times = s.stage_times;
        let m = &mut self.model;
        m.nodes.pos = s.pos;
        m.nodes.vel = s.vel;
        m.nodes.force = s.force;
        self.vel_mean = s.vel_mean;
        m.elements.stress = s.stress;
        m.elements.strain = s.strain;
        m.interfaces.state = s.spring_state;
        m.interfaces.normal = s.spring_normal;
        m.interfaces.shear = s.spring_shear;
        self.breaks = s.breaks;
        m.interfaces.softening = s.softening;
        m.interfaces.mark_softening();
        self.onsets = s.onsets;
        let c = &mut self.contacts;
        let k = s.contact;
        c.active_index.iter_mut().for_each(|i| *i = u32::MAX);
        for (n, &e) in k.active.iter().enumerate() {
            c.active_index[e as usize] = n as u32;
        }
        for (a, &i) in c.edge_active.iter_mut().zip(&c.active_index) {
            *a = i != u32::MAX;
        }
        c.active = k.active;
        c.broad = k.broad;
        c.separated = k.separated;
        c.pairs = k.pairs;
        c.pair_shear = k.pair_shear;
        c.lists = vec![k.list];
        c.built_at = k.built_at;
        // Not stored: the Verlet check looks at every edge until the next build.
        c.built_drift = f64::INFINITY;
        c.since_build = k.since_build;
        c.stale = k.stale;
        c.builds = k.builds;
        // Scratch that holds for the state it was made in, not this one: the
        // contact stage's ownership and budgets, and the drift the budgets
        // are measured against (the next step measures it again).
        self.contact_stage = Default::default();
        if let (Some(search), Some(k)) = (&mut self.search, s.search) {
            search.restore(k);
        }
        self.searched = s.searched;
        self.positions_changed();
        Ok(())
    }

    /// Whether `s` fits this simulation's model; the reason if not.
    fn check(&self, s: &State) -> Result<(), String> {
        let m = &self.model;
        let (nodes, elements, interfaces) = (m.nodes.len(), m.elements.len(), m.interfaces.len());
        let means = if self.vel_mean.is_empty() { 0 } else { nodes };
        let lengths = [
            ("positions", s.pos.len(), nodes),
            ("velocities", s.vel.len(), nodes),
            ("mean velocities", s.vel_mean.len(), means),
            ("forces", s.force.len(), nodes),
            ("stresses", s.stress.len(), elements),
            ("strains", s.strain.len(), elements),
            ("interface states", s.spring_state.len(), interfaces),
            ("interface normal forces", s.spring_normal.len(), interfaces),
            ("interface shear forces", s.spring_shear.len(), interfaces),
            ("softening interface memories", s.softening.len(), m.interfaces.softening.len()),
        ];
        for (what, n, here) in lengths {
            if n != here {
                return Err(format!("{n} {what}, the model has {here}"));
            }
        }
        for (i, st) in s.spring_state.iter().enumerate() {
            let flaw = m.interfaces.flaw[i] != u32::MAX;
            if st.iter().any(|&e| (e == SpringState::Flaw) != flaw) {
                return Err(format!("interface {i}: flaw states that do not match the mesh's flaws"));
            }
        }
        for (k, b) in s.breaks.iter().enumerate() {
            if b.interface as usize >= interfaces
                || b.end > 1
                || !matches!(b.mode, SpringState::Tension | SpringState::Shear)
            {
                return Err(format!("break {k}: interface {}, end {}, mode {:?}", b.interface, b.end, b.mode));
            }
        }
        for (k, b) in s.onsets.iter().enumerate() {
            if b.interface as usize >= interfaces || b.end > 1 || b.mode != SpringState::Intact {
                return Err(format!("damage onset {k}: interface {}, end {}, mode {:?}", b.interface, b.end, b.mode));
            }
        }
        match (&self.search, &s.search) {
            (Some(here), Some(k)) => here.check(k)?,
            (None, None) => {}
            (Some(_), None) => return Err("no search state, the scene searches at kinetic-damping restarts".into()),
            (None, Some(_)) => return Err("a search state, the scene has no search".into()),
        }
        let c = &s.contact;
        let edges = 3 * elements;
        let mut seen = vec![false; edges];
        for &e in &c.active {
            if e as usize >= edges || std::mem::replace(&mut seen[e as usize], true) {
                return Err(format!("active edge {e} out of range or listed twice"));
            }
        }
        if c.pair_shear.len() != c.pairs.len() {
            return Err(format!("{} candidate pairs with {} shear records", c.pairs.len(), c.pair_shear.len()));
        }
        if let Some(p) = c.pairs.iter().find(|p| p.iter().any(|&i| i as usize >= c.active.len())) {
            return Err(format!("candidate pair {p:?} beyond the {} active edges", c.active.len()));
        }
        if let Some(k) = c.list.iter().find(|k| k.spring as usize >= 2 * edges || k.target as usize >= edges) {
            return Err(format!("contact of semi-spring {} on edge {} out of range", k.spring, k.target));
        }
        if c.built_at.len() > c.active.len() {
            return Err(format!("{} recorded edge positions for {} active edges", c.built_at.len(), c.active.len()));
        }
        Ok(())
    }
}
