//! The contact state of a simulation: which element edges take part in
//! contact, the candidate pairs of the broad phase kept as a Verlet list
//! (remade when a node has moved far enough, or some steps after edges
//! became active), the carried shear of each pair, and the contacts of the
//! current step.

use super::broad_phase::{self, Method};
use super::pair::{Contact, edge_nodes};

/// The contact state of a simulation, with its scratch buffers (kept from
/// step to step, so a step does not allocate once they have grown).
#[derive(Debug, Clone, Default)]
pub struct Contacts {
    /// Per element edge: whether it takes part in contact.
    pub edge_active: Vec<bool>,
    /// The active edges, in the order they became active.
    pub active: Vec<u32>,
    /// Per element edge: whether it is a face of a pre-existing flaw.
    pub flaw_edge: Vec<bool>,
    /// Which broad phase to use.
    pub broad: broad_phase::Method,
    /// Whether [`broad_phase::Method::Auto`] has switched to the grid.
    pub separated: bool,
    /// Per element edge: its index in `active`, `u32::MAX` if inactive.
    pub active_index: Vec<u32>,
    /// Elements sharing a mesh node, for the neighbour-list broad phase.
    pub neighbours: broad_phase::Neighbours,
    /// Contacts of the current step, in the order of `pairs`, in runs
    /// ([`Contacts::list`] joins them): one per range of the parallel contact
    /// stage ([`ContactStage`](super::parallel::ContactStage)), which so need
    /// not be copied into one list each step; one when the stage runs
    /// serially.
    pub(crate) lists: Vec<Vec<Contact>>,
    /// Broad-phase scratch.
    pub scratch: broad_phase::Scratch,
    /// Candidate edge pairs (indices into `active`) of the last broad
    /// phase, plus the faces of interfaces broken since.
    pub pairs: Vec<[u32; 2]>,
    /// Per pair: the elastic shear (N) its four possible contacts carry into
    /// the next step
    /// ([`detect_and_apply`](super::semi_spring::detect_and_apply)).
    pub pair_shear: Vec<[f64; 4]>,
    /// Scratch of a rebuild: the pairs that carried shear, sorted.
    pub(crate) carried: Vec<([u32; 2], [f64; 4])>,
    /// Positions of the active edges' nodes when `pairs` was made.
    pub built_at: Vec<[[f64; 2]; 2]>,
    /// The active edges' nodes' largest displacement from their reference
    /// positions when `pairs` was made (m), infinite if not known: with the
    /// drift of a step, it bounds how far any of them has moved since, so
    /// that the Verlet check need not look at each edge while their sum is
    /// below its limit.
    pub built_drift: f64,
    /// Steps since `pairs` was made, and whether edges became active since.
    pub since_build: u64,
    pub stale: bool,
    /// How many times the candidate list was made.
    pub builds: u64,
}

/// The runs of a contact list ([`Contacts::lists`]) emptied, the first
/// `runs` of them there to be written (their room kept from step to step).
pub(crate) fn clear_runs(lists: &mut Vec<Vec<Contact>>, runs: usize) -> &mut [Vec<Contact>] {
    if lists.len() < runs {
        lists.resize_with(runs, Vec::new);
    }
    for l in lists.iter_mut() {
        l.clear();
    }
    &mut lists[..runs]
}

/// Active edges per parallel task of the Verlet-list check.
const MOVED_CHUNK: usize = 8192;

/// Steps after which edges that became active are entered into a fresh
/// candidate list (their own interface partner is paired at once).
pub const REBUILD_AFTER_BREAKS: u64 = 50;

impl Contacts {
    /// No edge active, for a mesh of `elements` triangles.
    pub fn new(elements: usize) -> Contacts {
        Contacts {
            edge_active: vec![false; 3 * elements],
            flaw_edge: vec![false; 3 * elements],
            active_index: vec![u32::MAX; 3 * elements],
            built_drift: f64::INFINITY,
            ..Default::default()
        }
    }

    /// The contacts of the current step, in the order of `pairs`.
    pub fn list(&self) -> impl Iterator<Item = &Contact> + '_ {
        self.lists.iter().flatten()
    }

    /// How many contacts the current step has.
    pub fn contact_count(&self) -> usize {
        self.lists.iter().map(Vec::len).sum()
    }

    /// Make an element edge take part in contact (idempotent); its index
    /// in `active`.
    #[inline]
    pub fn activate(&mut self, edge: u32) -> Option<u32> {
        let a = &mut self.edge_active[edge as usize];
        if !*a {
            *a = true;
            self.active_index[edge as usize] = self.active.len() as u32;
            self.active.push(edge);
            self.stale = true;
            return Some(self.active.len() as u32 - 1);
        }
        None
    }

    /// Activate both faces of a broken interface and pair them at once.
    pub fn activate_interface(&mut self, face_a: u32, face_b: u32) {
        let (ia, ib) = (self.activate(face_a), self.activate(face_b));
        if let (Some(i), Some(j)) = (ia, ib) {
            self.pairs.push([i, j]);
            self.pair_shear.push([0.0; 4]);
        }
    }

    /// Bring the candidate pairs up to date for the positions `pos`.
    /// `separation` is called at a rebuild under [`broad_phase::Method::Auto`]
    /// while the neighbour list is in use: whether the elements have
    /// separated enough that it may miss a contact.
    ///
    /// `drift` bounds every node's distance from its reference position
    /// X, `reference` (m; infinite if not known). A node of an active edge
    /// has moved since the list was made by at most `|x - X| + |x_built -
    /// X| <= drift + built_drift`, so while that sum is below a quarter of
    /// the margin (less `1e-9` of it for roundings) no edge can fail the
    /// Verlet check, and the edges are not looked at: the same decision at
    /// the cost of one comparison.
    pub fn update_candidates(
        &mut self,
        pos: &[[f64; 2]],
        reference: &[[f64; 2]],
        margin: f64,
        drift: f64,
        separation: impl FnOnce() -> bool,
    ) {
        self.since_build += 1;
        let moved_far = || {
            use rayon::prelude::*;
            if drift + self.built_drift < 0.25 * margin * (1.0 - 1e-9) {
                return false;
            }
            let lim2 = (0.25 * margin).powi(2);
            let far = |(&e, old): (&u32, &[[f64; 2]; 2])| {
                let (a, b) = edge_nodes(e);
                [a, b].iter().zip(old).any(|(&n, o)| {
                    let p = pos[n as usize];
                    (p[0] - o[0]).powi(2) + (p[1] - o[1]).powi(2) > lim2
                })
            };
            // A yes or no: the same answer on any number of threads.
            let built = &self.built_at[..self.built_at.len().min(self.active.len())];
            if built.len() < 2 * MOVED_CHUNK {
                self.active.iter().zip(built).any(far)
            } else {
                self.active[..built.len()]
                    .par_chunks(MOVED_CHUNK)
                    .zip(built.par_chunks(MOVED_CHUNK))
                    .any(|(edges, old)| edges.iter().zip(old).any(far))
            }
        };
        let rebuild =
            self.built_at.is_empty() || (self.stale && self.since_build >= REBUILD_AFTER_BREAKS) || moved_far();
        if !rebuild {
            return;
        }
        // Carry the elastic shear of the pairs in contact over to the new
        // list (pair indices into `active` do not change: it only grows).
        self.carried.clear();
        self.carried.extend(
            self.pairs.iter().zip(&self.pair_shear).filter(|(_, s)| s.iter().any(|&v| v != 0.0)).map(|(&p, &s)| (p, s)),
        );
        self.carried.sort_unstable_by_key(|c| c.0);
        let neighbours = match self.broad {
            Method::Neighbours => true,
            Method::Auto if !self.separated && !self.neighbours.start.is_empty() => {
                self.separated = separation();
                !self.separated
            }
            _ => false,
        };
        if neighbours {
            broad_phase::neighbour_candidates(
                pos,
                &self.active,
                &self.active_index,
                &self.neighbours,
                margin,
                &mut self.pairs,
            );
        } else {
            broad_phase::candidates(self.broad, pos, &self.active, margin, &mut self.scratch, &mut self.pairs);
        }
        self.pair_shear.clear();
        let carried = &self.carried;
        self.pair_shear.extend(self.pairs.iter().map(|p| match carried.binary_search_by_key(p, |c| c.0) {
            Ok(k) => carried[k].1,
            Err(_) => [0.0; 4],
        }));
        // The positions the list is made at, and in the same pass the
        // largest distance of those nodes from their reference positions.
        let mut far2 = 0.0f64;
        self.built_at.clear();
        self.built_at.extend(self.active.iter().map(|&e| {
            let (a, b) = edge_nodes(e);
            let ends = [pos[a as usize], pos[b as usize]];
            for (p, n) in ends.iter().zip([a, b]) {
                let x = reference[n as usize];
                far2 = far2.max((p[0] - x[0]).powi(2) + (p[1] - x[1]).powi(2));
            }
            ends
        }));
        self.built_drift = far2.sqrt();
        self.since_build = 0;
        self.stale = false;
        self.builds += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Verlet check's shortcut by the drift bound makes the exact
    /// check's decision. Node 1 (on a face) is 0.6 of the check's limit (a
    /// quarter of the margin) from its reference position when the list is
    /// made, and again, the other way, two steps later: it has moved 1.2
    /// limits, and the list must be made again, though that step's drift
    /// alone is below the limit. A step within the bound keeps the list;
    /// and a drift that claims no motion is trusted (the edges are not
    /// looked at).
    #[test]
    fn the_drift_bound_makes_the_verlet_checks_decision() {
        let reference = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [0.0, 1.0], [1.0, 0.0]];
        let (margin, limit) = (0.1, 0.025);
        let at = |dx: f64| {
            let mut pos = reference.to_vec();
            pos[1][0] += dx;
            pos
        };
        let mut c = Contacts::new(2);
        c.broad = Method::AllPairs;
        c.activate_interface(1, 4);
        c.update_candidates(&at(0.6 * limit), &reference, margin, f64::INFINITY, || false);
        assert_eq!((c.builds, c.pairs.len()), (1, 1), "the two faces paired");
        c.update_candidates(&at(-0.2 * limit), &reference, margin, 0.2 * limit, || false);
        assert_eq!(c.builds, 1, "moved 0.8 limits: the list is kept");
        c.update_candidates(&at(-0.6 * limit), &reference, margin, 0.6 * limit, || false);
        assert_eq!(c.builds, 2, "moved 1.2 limits since the list was made: made again");
        c.update_candidates(&at(0.6 * limit), &reference, margin, 0.0, || false);
        assert_eq!(c.builds, 2, "a drift of 0.6 + 0 limits: the edges are not looked at");
        c.update_candidates(&at(0.6 * limit), &reference, margin, f64::INFINITY, || false);
        assert_eq!(c.builds, 3, "no drift known: the edges are looked at");
    }
}
