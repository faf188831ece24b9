//! A search over the last kinetic-damping cycles' motions at each
//! restart, for the static relaxation of a linear elastic problem.
//!
//! Kinetic damping ([`fdem::dynamics::damping::Damping::Kinetic`]) takes the
//! fast modes out first; late in a relaxation the error `e = x - x*` is
//! almost all in the slowest modes, which each cycle (from one restart to
//! the next) lowers only by a factor `rho` near 1, and which displace the
//! most per unit of unbalanced force. The motions of the last cycles, `d_j =
//! x_(j+1) - x_j` between the known points `x_j` (restarts, and the points
//! earlier searches moved to), are then almost those modes, and the energy
//! of the state at the newest point `x_k` moved by `sum_j a_j d_j`,
//!
//! ```text
//! E(x_k + D a) = E(x_k) - a . g + a . H a / 2,
//! g_i  = d_i . F_k                                  (N m)
//! H_ij = d_i . K d_j = -d_i . (F_(j+1) - F_j)       (N m)
//! ```
//!
//! (`F` the unbalanced force at each point, N; `K` the stiffness), is least
//! at `H a = g`. For one mode alone, `a = rho / (1 - rho)`: the rest of its
//! geometric decay taken at once. Both come from the known points'
//! positions and forces, with no extra force evaluation. At each restart
//! the positions move to that minimum (over the directions with positive
//! curvature: `H`'s pseudo-inverse) and the body starts again from rest.
//! The move lowers the energy of the state whatever the `d_j` hold, so it
//! cannot make the error worse in the energy norm. This is the secant form
//! of a Krylov (conjugate-gradient-like) step taken at the restarts of
//! dynamic relaxation, after the accelerations of dynamic relaxation by
//! conjugate gradients (Papadrakakis 1981, "A method for the automatic
//! evaluation of the dynamic relaxation parameters", Computer Methods in
//! Applied Mechanics and Engineering 25). It assumes a linear problem
//! (intact springs, no contact): the reference comparisons'.
//!
//! The unbalanced-force ratio is read only the step after a move, where the
//! slow modes have just been taken out: read at any other step, the same
//! ratio may leave them in the field (the single flaw's level 1 relaxed to
//! 1e-5 reading every 50 steps: 1.2e-4 from the converged field; reading
//! after the searches: 2.6e-5, `docs/results.md`, "Static relaxation").

use std::collections::VecDeque;

use fdem::drive::{Flow, Observer, Rules};
use fdem::{Simulation, SolverError};
use nalgebra::{DMatrix, DVector};

/// A state the search knows: positions and the unbalanced force there.
type Point = (Vec<[f64; 2]>, Vec<[f64; 2]>);

/// The search, as an observer of a kinetic-damping relaxation.
#[derive(Debug)]
pub struct Search {
    /// Directions searched over: the last `depth` differences of the
    /// points in `points`.
    depth: usize,
    /// Positions at the start of the last step (where `force` was taken).
    start: Vec<[f64; 2]>,
    /// The last `depth + 1` known points, oldest first: restarts, and the
    /// points searches moved to.
    points: VecDeque<Point>,
    /// A search moved the body: the next step's force is that point's.
    moved: bool,
    /// Stop when the ratio is below this at a point a search moved to.
    tol: Option<f64>,
    /// The unbalanced-force ratio at the last point a search moved to.
    pub ratio: f64,
    /// Searches taken.
    pub searches: u32,
}

impl Search {
    /// A search over the last `depth` motions (at least 1).
    pub fn new(depth: usize) -> Search {
        Search {
            depth: depth.max(1),
            start: Vec::new(),
            points: VecDeque::new(),
            moved: false,
            tol: None,
            ratio: f64::INFINITY,
            searches: 0,
        }
    }

    /// The search that also stops the drive at the first point a search
    /// moved to where the unbalanced-force ratio is below `tol` (read the
    /// step after the move, when the force there is known).
    pub fn stopping_at(depth: usize, tol: f64) -> Search {
        Search { tol: Some(tol), ..Search::new(depth) }
    }

    /// Record the point `start` with the force `force`, reusing the oldest
    /// point's buffers once `depth + 1` are known.
    fn push(&mut self, force: &[[f64; 2]]) {
        let mut p = if self.points.len() > self.depth { self.points.pop_front().unwrap() } else { Point::default() };
        p.0.clear();
        p.0.extend_from_slice(&self.start);
        p.1.clear();
        p.1.extend_from_slice(force);
        self.points.push_back(p);
    }

    /// The step `a` over the known directions that minimises the energy
    /// from the newest point, or `None` if no direction has curvature.
    fn search(&self, fixed: &[u8]) -> Option<Vec<f64>> {
        let k = self.points.len() - 1;
        let f = &self.points[k].1;
        // d_j = x_(j+1) - x_j, K d_j = -(F_(j+1) - F_j), over free components.
        let m = k;
        let mut h = DMatrix::<f64>::zeros(m, m);
        let mut g = DVector::<f64>::zeros(m);
        let (xs, fs): (Vec<_>, Vec<_>) = self.points.iter().map(|(x, f)| (x, f)).unzip();
        for i in 0..fixed.len() {
            for c in 0..2 {
                if fixed[i] & (1 << c) != 0 {
                    continue;
                }
                for a in 0..m {
                    let da = xs[a + 1][i][c] - xs[a][i][c];
                    g[a] += da * f[i][c];
                    for b in 0..m {
                        h[(a, b)] -= da * (fs[b + 1][i][c] - fs[b][i][c]);
                    }
                }
            }
        }
        let h = 0.5 * (&h + h.transpose());
        let eig = h.symmetric_eigen();
        let top = eig.eigenvalues.iter().cloned().fold(0.0, f64::max);
        if top <= 0.0 {
            return None;
        }
        // The pseudo-inverse over the directions with curvature.
        let mut a = DVector::<f64>::zeros(m);
        for (j, &l) in eig.eigenvalues.iter().enumerate() {
            if l > 1e-10 * top {
                let v = eig.eigenvectors.column(j);
                a += v * (v.dot(&g) / l);
            }
        }
        Some(a.iter().copied().collect())
    }
}

impl Observer for Search {
    fn after_step(&mut self, sim: &mut Simulation, _: &Rules) -> Result<Flow, SolverError> {
        if self.start.len() != sim.model.nodes.len() {
            // The first call: nothing is known of the step's start.
            self.start = sim.model.nodes.pos.clone();
            return Ok(Flow::Continue);
        }
        let restart = sim.kinetic == 0.0;
        if self.moved || restart {
            // `force` is F at `start`.
            let force = std::mem::take(&mut sim.model.nodes.force);
            self.push(&force);
            sim.model.nodes.force = force;
        }
        if self.moved {
            self.ratio = sim.unbalanced_ratio();
            if self.tol.is_some_and(|t| self.ratio < t) {
                return Ok(Flow::Stop(format!("ratio {:.2e} after a search", self.ratio)));
            }
        }
        let n = &mut sim.model.nodes;
        if restart
            && !self.moved
            && self.points.len() > 1
            && let Some(a) = self.search(&n.fixed)
        {
            let k = self.points.len() - 1;
            let xs: Vec<&Vec<[f64; 2]>> = self.points.iter().map(|p| &p.0).collect();
            for i in 0..n.len() {
                for c in 0..2 {
                    if n.fixed[i] & (1 << c) == 0 {
                        let mut x = xs[k][i][c];
                        for (j, aj) in a.iter().enumerate() {
                            x += aj * (xs[j + 1][i][c] - xs[j][i][c]);
                        }
                        n.pos[i][c] = x;
                        n.vel[i][c] = 0.0;
                    }
                }
            }
            self.searches += 1;
            self.moved = true;
            self.start.copy_from_slice(&n.pos);
            sim.positions_changed();
            return Ok(Flow::Continue);
        }
        self.moved = false;
        self.start.copy_from_slice(&n.pos);
        Ok(Flow::Continue)
    }
}
