//! The simulation state, stored per field (structure of arrays) with `u32`
//! indices, after rapier's `SolverBodies` and scikit-fem's `doflocs`/`t`.
//!
//! The FDEM mesh is *exploded*: element `e` owns nodes `3e`, `3e + 1`,
//! `3e + 2` (counter-clockwise), so no node array stores element
//! connectivity. Two elements that shared an edge in the conforming mesh
//! are joined by an [`Interfaces`] entry: one normal and one shear spring at
//! each end of the edge (seed fig. 1, eq. 6).

/// Per-node fields. Positions in m, velocities in m/s (at the half step
/// `t - dt/2` between steps), forces in N, masses in kg.
#[derive(Debug, Clone, Default)]
pub struct Nodes {
    /// Current position x(t). Moved by `Simulation::step`; code that moves
    /// nodes itself between steps calls `Simulation::positions_changed`.
    pub pos: Vec<[f64; 2]>,
    /// Reference (initial) position X.
    pub pos0: Vec<[f64; 2]>,
    /// Velocity v(t - dt/2).
    pub vel: Vec<[f64; 2]>,
    /// Unbalanced force of the last step, without damping.
    pub force: Vec<[f64; 2]>,
    /// Constant external force (tractions), N.
    pub ext: Vec<[f64; 2]>,
    /// Lumped mass `rho A t / 3` (after any density scaling).
    pub mass: Vec<f64>,
    /// The conforming-mesh node this node is a copy of.
    pub parent: Vec<u32>,
    /// Constrained components: bit 0 for x, bit 1 for y.
    pub fixed: Vec<u8>,
    /// Prescribed velocity of the constrained components, m/s.
    pub vel_bc: Vec<[f64; 2]>,
}

impl Nodes {
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Displacement `x - X` of node `i`.
    #[inline]
    pub fn displacement(&self, i: usize) -> [f64; 2] {
        [self.pos[i][0] - self.pos0[i][0], self.pos[i][1] - self.pos0[i][1]]
    }
}

/// Per-element fields of the constant-strain triangles.
#[derive(Debug, Clone, Default)]
pub struct Elements {
    /// Reference gradients of the three shape functions, 1/m.
    pub grad: Vec<[[f64; 2]; 3]>,
    /// Reference area, m^2.
    pub area: Vec<f64>,
    /// Cauchy-like corotated stress `[xx, yy, xy]` in the global frame, Pa,
    /// tension positive (of the last step).
    pub stress: Vec<[f64; 3]>,
    /// Corotated small strain `[xx, yy, xy]` (tensor xy, not engineering).
    pub strain: Vec<[f64; 3]>,
}

impl Elements {
    pub fn len(&self) -> usize {
        self.area.len()
    }

    pub fn is_empty(&self) -> bool {
        self.area.is_empty()
    }
}

/// State of one end spring of an interface. Breaking never heals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[repr(u8)]
pub enum SpringState {
    /// Bonded: carries normal and shear spring forces.
    Intact = 0,
    /// Broken in tension.
    Tension = 1,
    /// Broken in shear.
    Shear = 2,
    /// A face of a pre-existing flaw: broken from the start.
    Flaw = 3,
}

impl SpringState {
    pub fn is_intact(self) -> bool {
        self == SpringState::Intact
    }
}

/// Interfaces between element pairs. Side `a` is an edge of the first
/// element, counter-clockwise for it; `b[k]` is the node of the second
/// element that coincides with `a[k]` in the reference configuration.
#[derive(Debug, Clone, Default)]
pub struct Interfaces {
    pub a: Vec<[u32; 2]>,
    pub b: Vec<[u32; 2]>,
    /// Reference edge length L, m.
    pub length: Vec<f64>,
    pub state: Vec<[SpringState; 2]>,
    /// The flaw an interface belongs to, `u32::MAX` for bulk interfaces.
    pub flaw: Vec<u32>,
    /// Normal force of each end spring, N, tension positive.
    pub normal: Vec<[f64; 2]>,
    /// Shear force of each end spring, N (along the edge direction of side a).
    pub shear: Vec<[f64; 2]>,
    /// What each end spring of the softening law remembers
    /// ([`crate::interface::softening`]); empty for the brittle law.
    pub softening: Vec<[crate::interface::softening::History; 2]>,
    /// Per interface under the softening law, bit k set where end k is
    /// softening (intact, damage above zero): derived from `state` and
    /// `softening` ([`Interfaces::mark_softening`]) and kept by the spring
    /// stage, so that its vector kernel finds the blocks that need the law
    /// from one byte an interface. Empty for the brittle law.
    pub soft: Vec<u8>,
    /// Per interface, whether it lies in one of the scene's unbreakable
    /// zones (`interface.unbreakable`): its springs stay elastic whatever
    /// their force, and never soften or break. Empty where the scene has
    /// no such zone.
    pub unbreakable: Vec<bool>,
}

impl Interfaces {
    pub fn len(&self) -> usize {
        self.a.len()
    }

    pub fn is_empty(&self) -> bool {
        self.a.is_empty()
    }

    /// Set [`Interfaces::soft`] from the states and the softening law's
    /// memory (after they were written other than by a step).
    pub fn mark_softening(&mut self) {
        self.soft = (0..self.softening.len())
            .map(|i| {
                (0..2).map(|k| u8::from(self.state[i][k].is_intact() && self.softening[i][k].kappa > 0.0) << k).sum()
            })
            .collect();
    }

    /// The two elements of interface `i`.
    #[inline]
    pub fn elements(&self, i: usize) -> [u32; 2] {
        [self.a[i][0] / 3, self.b[i][0] / 3]
    }
}

/// A named edge group of the exploded mesh.
#[derive(Debug, Clone, Default)]
pub struct NodeGroup {
    pub name: String,
    /// Every exploded node at a conforming node of the group, sorted.
    pub nodes: Vec<u32>,
    /// The group's edges as node pairs of their one element, counter-
    /// clockwise for it (so the outward normal is the edge turned clockwise).
    pub edges: Vec<[u32; 2]>,
}

/// The whole exploded model.
#[derive(Debug, Clone, Default)]
pub struct Model {
    pub nodes: Nodes,
    pub elements: Elements,
    pub interfaces: Interfaces,
    pub groups: Vec<NodeGroup>,
}

impl Model {
    /// The group with this name.
    pub fn group(&self, name: &str) -> Option<&NodeGroup> {
        self.groups.iter().find(|g| g.name == name)
    }
}
