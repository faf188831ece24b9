//! What the narrow phase, the force law, the budgets and the two kernels of
//! semi-spring contact share: the element edges and their nodes, where a
//! semi-spring sits on its edge, an edge's frame, the record of a contact,
//! the contact constants and the inputs of a step, and where the forces go.
//!
//! Edge `3e + k` of element e runs from node `3e + k` to node
//! `3e + (k + 1) % 3`, counter-clockwise for its element.

/// The indentation of a semi-spring from its edge's end, as a fraction of
/// the edge length.
pub const INDENT: f64 = 0.05;

/// One semi-spring in contact with a target edge.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Contact {
    /// `2 * edge + end`: end 0 at `xi = INDENT`, end 1 at `1 - INDENT`.
    pub spring: u32,
    /// The target element edge.
    pub target: u32,
    /// Gap, m (negative: penetration).
    pub gap: f64,
    /// Position of the foot point along the target edge, in [0, 1].
    pub s: f64,
    /// The share of the force this semi-spring carries (1/2).
    pub weight: f64,
    /// Normal force, N, tension positive (so `<= 0`), before the weight.
    pub normal: f64,
    /// Shear force along the target edge, N, before the weight.
    pub shear: f64,
}

impl Contact {
    #[inline]
    pub(super) fn key(&self) -> (u32, u32) {
        (self.spring, self.target)
    }
}

/// The two nodes of element edge `edge`.
#[inline]
pub fn edge_nodes(edge: u32) -> (u32, u32) {
    let (e, k) = (edge / 3, edge % 3);
    (3 * e + k, 3 * e + (k + 1) % 3)
}

/// Contact constants.
#[derive(Debug, Clone, Copy)]
pub struct ContactParams {
    pub kn: f64,
    pub ks: f64,
    pub friction: f64,
    /// Friction where either face belongs to a pre-existing flaw.
    pub flaw_friction: f64,
    pub dt: f64,
}

/// What the narrow phase and the contact forces of a step read: positions and
/// velocities of the nodes, the active edges (candidate pairs index them),
/// which edges are flaw faces, the contact constants, and a bound on how far
/// any node is from its reference position
/// ([`Budgets`](super::budgets::Budgets)).
#[derive(Clone, Copy)]
pub(crate) struct PairInputs<'a> {
    pub pos: &'a [[f64; 2]],
    pub vel: &'a [[f64; 2]],
    pub active: &'a [u32],
    pub flaw_edge: &'a [bool],
    pub p: &'a ContactParams,
    /// `max_n |x_n - X_n|` for the positions `pos`, m; infinite when
    /// unknown (nothing is then skipped).
    pub drift: f64,
}

#[inline]
pub(super) fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

#[inline]
pub(super) fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// An edge's length, unit tangent and outward normal (outward from its
/// element: the tangent turned clockwise), from its direction `d`.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Frame {
    pub(super) l: f64,
    pub(super) t: [f64; 2],
    pub(super) n: [f64; 2],
}

impl Frame {
    #[inline(always)]
    pub(super) fn of(d: [f64; 2], l: f64) -> Frame {
        let t = [d[0] / l, d[1] / l];
        Frame { l, t, n: [t[1], -t[0]] }
    }
}

/// Semi-spring `end` of an edge from `xi` along `ds`.
#[inline(always)]
pub(super) fn semi_spring_point(xi: [f64; 2], ds: [f64; 2], end: u32) -> [f64; 2] {
    let x = if end == 0 { INDENT } else { 1.0 - INDENT };
    [xi[0] + x * ds[0], xi[1] + x * ds[1]]
}

/// Where contact forces go: node `n` takes `f`.
pub(crate) trait ForceSink {
    fn add(&mut self, n: usize, f: [f64; 2]);
}

/// Straight into the force array.
impl ForceSink for [[f64; 2]] {
    #[inline(always)]
    fn add(&mut self, n: usize, f: [f64; 2]) {
        let x = &mut self[n];
        x[0] += f[0];
        x[1] += f[1];
    }
}

/// The element edge that side `[n0, n1]` of an interface lies on: sides
/// are counter-clockwise for their element (side a) or clockwise (side b).
#[inline]
pub fn edge_of(n0: u32, n1: u32) -> u32 {
    let (e, k0, k1) = (n0 / 3, n0 % 3, n1 % 3);
    if (k0 + 1) % 3 == k1 { 3 * e + k0 } else { 3 * e + k1 }
}
