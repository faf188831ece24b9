//! A search over the last kinetic-damping cycles' motions at each restart
//! (`[damping] search`), for the static relaxation of a linear elastic
//! problem.
//!
//! Kinetic damping ([`super::damping::Damping::Kinetic`]) takes the fast
//! modes out first. Late in a relaxation the error `e = x - x*` is then
//! almost all in the slowest modes, which each cycle (from one restart to
//! the next) lowers only by a factor `rho` near 1, and which displace the
//! most per unit of unbalanced force: at the same unbalanced-force ratio
//! the field can be far further from equilibrium than local damping's,
//! whose residual sits in the fast modes. The motions of the last cycles,
//! `d_j = x_(j+1) - x_j` between the known points `x_j` (the restarts, and
//! the points earlier searches moved to), are almost those modes. The
//! energy of the newest point `x_k` moved by `sum_j a_j d_j` is
//!
//! ```text
//! E(x_k + D a) = E(x_k) - a . g + a . H a / 2,
//! g_i  = d_i . F_k                                  (J)
//! H_ij = d_i . K d_j = -d_i . (F_(j+1) - F_j)       (J)
//! ```
//!
//! (`F` the unbalanced force at each point, N; `K` the stiffness), least at
//! `H a = g`. For one mode alone, `a = rho / (1 - rho)`: the rest of its
//! geometric decay taken at once. `g` and `H` come from the known points'
//! positions and forces, with no force evaluation beyond the steps'. At
//! each restart after the first the free components move to that minimum
//! (over the directions of positive curvature: `H`'s pseudo-inverse,
//! eigenvalues below `1e-10` of the largest dropped) and the body starts
//! again from rest. The move lowers the energy whatever the `d_j` hold, so
//! it cannot make the error worse in the energy norm. It is the secant form
//! of a conjugate-gradient step taken at the restarts, after the
//! conjugate-gradient accelerations of dynamic relaxation (Papadrakakis
//! 1981, "A method for the automatic evaluation of the dynamic relaxation
//! parameters", Computer Methods in Applied Mechanics and Engineering 25).
//!
//! `E` is the potential energy, strain and spring energy less the work of
//! the external forces. What a move takes out of it is booked as damping:
//! `a . g - a . H a / 2` below `x_k`, less the `F_k . (x_(k+1) - x_k)` the
//! step it replaces had already released (to first order, as the balance
//! is kept); the external forces' work over the move is booked as work
//! done on the body (constrained components do not move).
//! A drive's convergence rule reads the unbalanced-force ratio only on the
//! step after a move ([`crate::drive`]), where the slow modes have just
//! been taken out: read at any other step, the same ratio may leave them in
//! the field (measured on the verification harness's single flaw at 1e-5:
//! 1.2e-4 from the converged field when read every 50 steps, 2.6e-5 when
//! read after the searches; `docs/results.md`, "Static relaxation").
//!
//! The energy model is quadratic: on a problem that breaks springs or
//! makes contact, a move may step across the change. The search is for
//! elastic static relaxation.

use nalgebra::{SMatrix, SVector};

use crate::model::Nodes;

/// The energy flows of one move, J.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Moved {
    /// The fall of the potential energy `E`, booked as damping.
    pub damped: f64,
    /// The work of the external forces over the move (`E` is the strain
    /// and spring energy less that work).
    pub work_in: f64,
}

/// The most motions a search takes.
pub const MAX_DEPTH: usize = 8;

/// The search's state: the last `depth + 1` known points.
#[derive(Debug, Clone)]
pub struct Search {
    depth: usize,
    /// Positions at the start of the step being taken.
    start: Vec<[f64; 2]>,
    /// Positions and unbalanced forces of the known points, a ring of
    /// `depth + 1` slots: `len` of them hold points, the oldest at `head`.
    xs: Vec<Vec<[f64; 2]>>,
    fs: Vec<Vec<[f64; 2]>>,
    head: usize,
    len: usize,
    /// The last restart moved the body: this step's forces are the moved
    /// point's.
    moved: bool,
    /// Moves made.
    pub searches: u64,
}

/// What a search knows between two steps, as a checkpoint stores it: the
/// ring of known points as it lies (every slot, the oldest at `head`),
/// whether the last restart moved the body, and the moves made. (The
/// positions at a step's start are taken again at the next step's.)
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SearchState {
    pub depth: u32,
    pub xs: Vec<Vec<[f64; 2]>>,
    pub fs: Vec<Vec<[f64; 2]>>,
    pub head: u32,
    pub len: u32,
    pub moved: bool,
    pub searches: u64,
}

impl Search {
    /// What the search knows now, for a checkpoint.
    pub fn state(&self) -> SearchState {
        SearchState {
            depth: self.depth as u32,
            xs: self.xs.clone(),
            fs: self.fs.clone(),
            head: self.head as u32,
            len: self.len as u32,
            moved: self.moved,
            searches: self.searches,
        }
    }

    /// Whether `s` fits this search (its depth, ring and model size); the
    /// reason if not.
    pub(crate) fn check(&self, s: &SearchState) -> Result<(), String> {
        let (slots, nodes) = (self.depth + 1, self.start.len());
        if s.depth as usize != self.depth {
            return Err(format!("a search over {} motions, the scene's searches over {}", s.depth, self.depth));
        }
        if s.xs.len() != slots || s.fs.len() != slots {
            return Err(format!(
                "{} and {} search points, a search over {} motions keeps {slots}",
                s.xs.len(),
                s.fs.len(),
                self.depth
            ));
        }
        if let Some(v) = s.xs.iter().chain(&s.fs).find(|v| v.len() != nodes) {
            return Err(format!("a search point of {} nodes, the model has {nodes}", v.len()));
        }
        if s.head as usize >= slots || s.len as usize > slots {
            return Err(format!("search ring position {} and count {} out of its {slots} slots", s.head, s.len));
        }
        Ok(())
    }

    /// Put a checked ([`Search::check`]) state in place.
    pub(crate) fn restore(&mut self, s: SearchState) {
        self.xs = s.xs;
        self.fs = s.fs;
        self.head = s.head as usize;
        self.len = s.len as usize;
        self.moved = s.moved;
        self.searches = s.searches;
    }

    /// Forget the positions at the last step's start, which the next step
    /// takes again (for tests that compare whole states).
    #[cfg(test)]
    pub(crate) fn clear_scratch(&mut self) {
        self.start.iter_mut().for_each(|p| *p = [0.0; 2]);
    }

    /// A search over the last `depth` motions (1 to [`MAX_DEPTH`]) of a
    /// model of `nodes` nodes, with no point known yet.
    pub fn new(depth: usize, nodes: usize) -> Search {
        let depth = depth.clamp(1, MAX_DEPTH);
        Search {
            depth,
            start: vec![[0.0; 2]; nodes],
            xs: vec![vec![[0.0; 2]; nodes]; depth + 1],
            fs: vec![vec![[0.0; 2]; nodes]; depth + 1],
            head: 0,
            len: 0,
            moved: false,
            searches: 0,
        }
    }

    /// The motions searched over.
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// The ring slot of known point `j` (0 the oldest).
    fn slot(&self, j: usize) -> usize {
        (self.head + j) % (self.depth + 1)
    }

    /// Keep `start` and `force` as the newest known point, over the oldest
    /// once the ring is full.
    fn push(&mut self, force: &[[f64; 2]]) {
        let s = if self.len <= self.depth {
            self.len += 1;
            self.slot(self.len - 1)
        } else {
            let s = self.head;
            self.head = (self.head + 1) % (self.depth + 1);
            s
        };
        self.xs[s].copy_from_slice(&self.start);
        self.fs[s].copy_from_slice(force);
    }

    /// At the start of a step: the positions its forces are taken at.
    pub(crate) fn begin_step(&mut self, pos: &[[f64; 2]]) {
        self.start.copy_from_slice(pos);
    }

    /// After the step's forces: if the last restart moved the body, keep
    /// the moved point with its force. Returns whether it did (this step
    /// reads the state just after a search).
    pub(crate) fn after_forces(&mut self, force: &[[f64; 2]]) -> bool {
        let moved = std::mem::take(&mut self.moved);
        if moved {
            self.push(force);
        }
        moved
    }

    /// At a kinetic-damping restart, after the step's integration
    /// (`nodes.pos` at the step's end, `nodes.force` the forces at its
    /// start): keep the step's start as a known point and, with two or more
    /// known, move the free components to the energy's minimum over the
    /// known motions. Returns the move's energy flows, or `None` if it did
    /// not move. Velocities are left to the restart to zero.
    pub(crate) fn at_restart(&mut self, nodes: &mut Nodes) -> Option<Moved> {
        self.push(&nodes.force);
        let m = self.len - 1;
        if m == 0 {
            return None;
        }
        // The known points' ring slots, oldest first.
        let slots: [usize; MAX_DEPTH + 1] = std::array::from_fn(|j| self.slot(j));
        let newest = slots[m];
        let (mut h, mut g) = (SMatrix::<f64, MAX_DEPTH, MAX_DEPTH>::zeros(), SVector::<f64, MAX_DEPTH>::zeros());
        let (mut replaced, fk) = (0.0, &self.fs[newest]);
        let (mut dx, mut df) = ([0.0; MAX_DEPTH], [0.0; MAX_DEPTH]);
        for i in 0..nodes.len() {
            for c in 0..2 {
                if nodes.fixed[i] & (1 << c) != 0 {
                    continue;
                }
                replaced += fk[i][c] * (nodes.pos[i][c] - self.start[i][c]);
                for a in 0..m {
                    dx[a] = self.xs[slots[a + 1]][i][c] - self.xs[slots[a]][i][c];
                    df[a] = self.fs[slots[a + 1]][i][c] - self.fs[slots[a]][i][c];
                }
                for a in 0..m {
                    g[a] += dx[a] * fk[i][c];
                    for b in 0..m {
                        h[(a, b)] -= dx[a] * df[b];
                    }
                }
            }
        }
        let h = 0.5 * (h + h.transpose());
        let eig = h.symmetric_eigen();
        let top = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
        if top <= 0.0 {
            return None;
        }
        let mut step = SVector::<f64, MAX_DEPTH>::zeros();
        for (j, &l) in eig.eigenvalues.iter().enumerate() {
            if l > 1e-10 * top {
                let v = eig.eigenvectors.column(j);
                step += v * (v.dot(&g) / l);
            }
        }
        let mut work = 0.0;
        for i in 0..nodes.len() {
            for c in 0..2 {
                if nodes.fixed[i] & (1 << c) != 0 {
                    continue;
                }
                let mut x = self.xs[newest][i][c];
                for a in 0..m {
                    x += step[a] * (self.xs[slots[a + 1]][i][c] - self.xs[slots[a]][i][c]);
                }
                work += nodes.ext[i][c] * (x - nodes.pos[i][c]);
                nodes.pos[i][c] = x;
            }
        }
        self.moved = true;
        self.searches += 1;
        Some(Moved { damped: step.dot(&g) - 0.5 * step.dot(&(h * step)) - replaced, work_in: work })
    }
}
