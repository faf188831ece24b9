//! The contact stage of a step in parallel, the same bits as the serial
//! [`semi_spring::detect_and_apply`] on any number of threads.
//!
//! The candidate pairs are cut into fixed ranges of [`RANGE`], and each
//! node is owned by the first range with the node on one of its pairs'
//! edges (a contact's force acts only on the four nodes of its pair's two
//! edges). The ranges run in parallel (the crate's `ownership` module).
//! Each one finds its contacts into a list of its own, updates the carried
//! shear of its own pairs, adds forces straight into the nodes it owns and
//! keeps those on nodes of earlier ranges. Afterwards the kept forces are
//! added range by range (the ranges' lists, in order, are the step's
//! contact list: nothing is copied), and the ranges' sums of the energy
//! their contacts dissipate are added in order. Every node
//! therefore sums its contact forces in pair order, and the friction work
//! is the same sum as in the serial loop, which adds it up range by range
//! of [`RANGE`] pairs too ([`semi_spring::detect_and_apply`]).
//!
//! Ownership follows the candidate list. It is made again when the broad
//! phase remakes the list ([`Contacts::builds`] changes), and extended
//! when pairs are appended to it (the faces of a newly broken interface):
//! an appended pair cannot change which range first acts on a node that
//! already has an owner.

pub use super::semi_spring::RANGE;

use super::budgets::{Budgets, skips};
use super::pair::{ContactParams, ForceSink, PairInputs, edge_nodes};
use super::semi_spring;
use super::state::{Contacts, clear_runs};
use crate::ownership::{Kept, NONE, RangeWriter, SharedForce, add_kept, claim};

/// The parallel contact stage's ownership and per-range buffers (kept from
/// step to step, so that a step does not allocate once they have grown).
#[derive(Debug, Clone, Default)]
pub struct ContactStage {
    /// Per node: the first range with the node on a pair's edge.
    owner: Vec<u32>,
    /// The candidate list `owner` was made for (its [`Contacts::builds`]),
    /// and how many of its pairs it covers.
    made_for: Option<u64>,
    covered: usize,
    /// Per range: this step's forces on nodes of earlier ranges, in order.
    deferred: Vec<Vec<Kept>>,
    /// Per range: the energy its contacts dissipated this step (summed in
    /// contact order), J.
    work: Vec<f64>,
    /// Per candidate pair: how far the nodes may drift before it can touch
    /// ([`Budgets`]), for the list of broad-phase build
    /// `budgets_for`, its first `budgets.len()` pairs.
    budgets: Vec<f64>,
    budgets_for: Option<u64>,
    /// Pairs skipped so far (counted in the crate's tests only).
    pub(crate) skipped: u64,
}

impl ForceSink for RangeWriter<'_> {
    #[inline(always)]
    fn add(&mut self, n: usize, f: [f64; 2]) {
        RangeWriter::add(self, n, f);
    }
}

impl ContactStage {
    /// The contacts and forces of the candidate pairs of `c` for positions
    /// `pos` and velocities `vel`, added to `force`; the contact list (one
    /// run per range, [`Contacts::list`]) and `c.pair_shear` updated.
    /// Returns the friction work, J. The same bits as
    /// [`semi_spring::detect_and_apply`], which it runs itself for fewer
    /// than two ranges of pairs or on one thread.
    ///
    /// `drift` bounds how far any node of `pos` is from its reference
    /// position (m; infinite if unknown): pairs that cannot touch within it
    /// are skipped (`budgets::Budgets`), with the same result.
    #[allow(clippy::too_many_arguments)]
    pub fn run(
        &mut self,
        c: &mut Contacts,
        pos: &[[f64; 2]],
        vel: &[[f64; 2]],
        p: &ContactParams,
        drift: f64,
        force: &mut [[f64; 2]],
    ) -> f64 {
        use rayon::prelude::*;
        self.budgets_for_list(c.builds, c.pairs.len());
        if c.pairs.len() < 2 * RANGE || rayon::current_num_threads() == 1 {
            let Contacts { active, flaw_edge, pairs, pair_shear, lists, .. } = c;
            let list = &mut clear_runs(lists, 1)[0];
            let inp = PairInputs { pos, vel, active, flaw_edge, p, drift };
            self.skipped += self.countable(drift);
            return semi_spring::detect_and_apply_skipping(&inp, pairs, pair_shear, &mut self.budgets, force, list);
        }
        assert_eq!(c.pair_shear.len(), c.pairs.len(), "a carried shear per candidate pair");
        self.own(c.builds, &c.active, &c.pairs, force.len());
        let ranges = c.pairs.len().div_ceil(RANGE);
        if self.deferred.len() < ranges {
            self.deferred.resize_with(ranges, Vec::new);
            self.work.resize(ranges, 0.0);
        }
        let Contacts { active, flaw_edge, pairs, pair_shear, lists, .. } = c;
        let lists = clear_runs(lists, ranges);
        assert_eq!(self.owner.len(), force.len(), "ownership for this model's nodes");
        let shared = SharedForce::new(force);
        let owner = &self.owner;
        let inp = PairInputs { pos, vel, active, flaw_edge, p, drift };
        self.skipped += self.countable(drift);
        (
            pairs.par_chunks(RANGE),
            pair_shear.par_chunks_mut(RANGE),
            self.budgets.par_chunks_mut(RANGE),
            lists.par_iter_mut(),
            self.deferred[..ranges].par_iter_mut(),
            self.work[..ranges].par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(r, (pairs, shear, budget, list, deferred, work))| {
                deferred.clear();
                let mut sink = RangeWriter { force: shared, owner, range: r as u32, kept: deferred };
                let mut part = 0.0;
                semi_spring::pair_forces(&inp, pairs, shear, budget, &mut sink, list, |d| part += d);
                *work = part;
            });
        add_kept(force, &self.deferred[..ranges]);
        // The ranges' sums in order, as the serial loop adds them.
        self.work[..ranges].iter().fold(0.0, |w, &part| w + part)
    }

    /// Budgets for the `pairs` pairs of broad-phase build `builds`: all
    /// fresh for a new list, fresh ones for pairs appended to it.
    fn budgets_for_list(&mut self, builds: u64, pairs: usize) {
        if self.budgets_for != Some(builds) || self.budgets.len() > pairs {
            self.budgets.clear();
            self.budgets_for = Some(builds);
        }
        self.budgets.resize(pairs, Budgets::FRESH);
    }

    /// The pairs a step at `drift` skips: those whose budget exceeds it
    /// (counted in the crate's tests only).
    fn countable(&self, drift: f64) -> u64 {
        if cfg!(test) { self.budgets.iter().filter(|&&b| skips(b, drift)).count() as u64 } else { 0 }
    }

    /// Bring the ownership up to date for the candidate list `pairs` (of
    /// broad-phase build `builds`) on a model of `nodes` nodes.
    fn own(&mut self, builds: u64, active: &[u32], pairs: &[[u32; 2]], nodes: usize) {
        if self.made_for != Some(builds) || self.covered > pairs.len() || self.owner.len() != nodes {
            self.owner.clear();
            self.owner.resize(nodes, NONE);
            self.made_for = Some(builds);
            self.covered = 0;
        }
        for (k, pair) in pairs.iter().enumerate().skip(self.covered) {
            let r = (k / RANGE) as u32;
            for &e in pair {
                let (a, b) = edge_nodes(active[e as usize]);
                for n in [a, b] {
                    claim(&mut self.owner, n, r);
                }
            }
        }
        self.covered = pairs.len();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::broad_phase::Neighbours;
    use crate::contact::pair::edge_of;
    use crate::mesh::explode::explode;
    use crate::mesh::generate::structured;
    use crate::model::Model;

    /// A 50 x 50 mesh (10,000 elements) with every third interface broken
    /// and its faces active, nodes displaced by up to 25 nm so that broken
    /// faces overlap, random velocities.
    fn cracked() -> (Model, Contacts, Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let model = explode(&structured(0.1, 0.1, 50, 50));
        let mut rnd = crate::testing::uniform(0x9e37_79b9_7f4a_7c15u64);
        let mut c = Contacts::new(model.elements.len());
        c.neighbours = Neighbours::new(&model.nodes.parent, model.elements.len());
        let ifs = &model.interfaces;
        for i in (0..ifs.len()).filter(|i| i % 3 == 0) {
            c.activate_interface(edge_of(ifs.a[i][0], ifs.a[i][1]), edge_of(ifs.b[i][0], ifs.b[i][1]));
        }
        let pos = model.nodes.pos0.iter().map(|p| [p[0] + 5e-8 * rnd(), p[1] + 5e-8 * rnd()]).collect();
        let vel = (0..model.nodes.len()).map(|_| [1e-3 * rnd(), 1e-3 * rnd()]).collect();
        (model, c, pos, vel)
    }

    fn bits(v: &[[f64; 2]]) -> Vec<[u64; 2]> {
        v.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect()
    }

    /// On 2 and 3 threads the stage gives the serial loop's forces,
    /// contacts, carried shear and friction work bit for bit, over steps
    /// that carry shear over, after pairs are appended (ownership
    /// extended) and after the broad phase remakes the list (ownership
    /// made again; the list in another order makes that matter), with
    /// forces kept for after the parallel pass, and skipping the pairs
    /// that cannot touch (the serial loop skips none).
    #[test]
    fn parallel_stage_matches_the_serial_loop() {
        let (model, mut serial, mut pos, vel) = cracked();
        let margin = 2e-4;
        serial.update_candidates(&pos, &pos, margin, f64::INFINITY, || false);
        let mut parallel = serial.clone();
        let p = ContactParams { kn: 1e11, ks: 1e11, friction: 0.2, flaw_friction: 0.6, dt: 1e-7 };
        let n = model.nodes.len();
        let (mut s_force, mut p_force) = (vec![[0.5, -0.25]; n], vec![[0.5, -0.25]; n]);
        let mut stage = ContactStage::default();
        let ifs = &model.interfaces;
        let mut kept = 0;
        for threads in [2, 3] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool");
            for step in 0..6 {
                if step == 2 {
                    // Newly broken interfaces: their faces' pairs are
                    // appended to the list.
                    for i in (0..ifs.len()).filter(|i| i % 7 == 1 && i % 3 != 0) {
                        for c in [&mut serial, &mut parallel] {
                            c.activate_interface(edge_of(ifs.a[i][0], ifs.a[i][1]), edge_of(ifs.b[i][0], ifs.b[i][1]));
                        }
                    }
                }
                if step == 4 {
                    // Far enough to remake the list.
                    for q in pos.iter_mut().step_by(5) {
                        q[0] += margin;
                    }
                    let builds = serial.builds;
                    for c in [&mut serial, &mut parallel] {
                        c.update_candidates(&pos, &pos, margin, f64::INFINITY, || false);
                    }
                    assert_eq!(serial.builds, builds + 1, "the list was remade");
                }
                if step == 5 {
                    // A list remade in another order: nearly every node has
                    // another first range.
                    for c in [&mut serial, &mut parallel] {
                        c.pairs.reverse();
                        c.pair_shear.reverse();
                        c.builds += 1;
                    }
                }
                let Contacts { active, pairs, pair_shear, flaw_edge, lists, .. } = &mut serial;
                let list = &mut clear_runs(lists, 1)[0];
                let s_work = semi_spring::detect_and_apply(
                    &pos,
                    &vel,
                    active,
                    pairs,
                    pair_shear,
                    &p,
                    flaw_edge,
                    &mut s_force,
                    list,
                );
                // The exact drift from the reference positions: the stage
                // skips pairs, and the serial loop, which skips none, checks
                // that this changes nothing.
                let drift = pos
                    .iter()
                    .zip(&model.nodes.pos0)
                    .map(|(a, b)| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt())
                    .fold(0.0, f64::max);
                let p_work = pool.install(|| stage.run(&mut parallel, &pos, &vel, &p, drift, &mut p_force));
                assert!(parallel.pairs.len() >= 2 * RANGE, "the parallel path runs");
                kept += stage.deferred.iter().map(Vec::len).sum::<usize>();
                let what = format!("{threads} threads, step {step}");
                assert!(bits(&s_force) == bits(&p_force), "{what}: forces differ");
                assert_eq!(s_work.to_bits(), p_work.to_bits(), "{what}: friction work");
                assert!(serial.list().eq(parallel.list()), "{what}: contacts");
                assert!(parallel.lists.iter().filter(|l| !l.is_empty()).count() > 1, "{what}: one run per range");
                let shear = |c: &Contacts| c.pair_shear.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert!(shear(&serial) == shear(&parallel), "{what}: carried shear");
                let count = serial.contact_count();
                assert!(count > 1000 && s_work > 0.0, "{what}: {count} contacts");
            }
        }
        assert!(kept > 0, "some forces are kept for after the parallel pass");
        assert!(stage.skipped > 10_000, "pairs skipped: {}", stage.skipped);
    }
}
