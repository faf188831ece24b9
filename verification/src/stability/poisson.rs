//! Poisson's ratio: FDEM within `C / beta` of P1, and no further from
//! Kirsch's solution than P1 is plus that, for nu up to 0.49; P1's locking
//! in bending against Timoshenko's solution.
//!
//! Kirsch's plate (level 0; level 1 unless quick) in plane strain with
//! nu = 0, 0.3, 0.45, 0.49 (beta 1e3, relaxed to 1e-5):
//! FDEM within `C_BETA / beta` of P1 on the same mesh, and no further from
//! Kirsch's solution than P1 is plus that (triangle inequality). Locking:
//! P1 on the coarsest cantilever (135 elements) in plane strain against
//! Timoshenko's solution (with `E' = E / (1 - nu^2)`, `nu' = nu / (1 - nu)`):
//! constant-strain triangles lock in bending as nu -> 1/2; asserted as an
//! error at 0.49 more than 1.5 times that at 0.3.

use std::time::Instant;

use super::{C_BETA, displacements, relax_to};
use crate::p1;
use crate::reference::data::{displacement_error, per_vertex};
use crate::reference::fdem_run::setup;
use crate::reference::mesh::mesh;
use crate::reference::problem::problem;

/// One Poisson's ratio on the Kirsch plate in plane strain.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PoissonRun {
    pub problem: String,
    pub nu: f64,
    pub elements: usize,
    pub beta: f64,
    pub steps: u64,
    pub seconds: f64,
    pub dt: f64,
    pub dt_limit: f64,
    /// Relative L2 displacement errors: FDEM against P1 on the same mesh,
    /// P1 against Kirsch's exact field, FDEM against Kirsch.
    pub fdem_vs_p1: f64,
    pub p1_vs_exact: f64,
    pub fdem_vs_exact: f64,
    pub error: Option<String>,
}

/// Spring stiffness of the Poisson's-ratio runs, times E t.
pub const POISSON_BETA: f64 = 1e3;

/// The Kirsch plate in plane strain with nu = 0, 0.3, 0.45, 0.49 (level 0;
/// level 1 unless `quick`), against P1 ([`p1`]) and Kirsch's solution.
pub fn poisson(quick: bool) -> Vec<PoissonRun> {
    let base = problem("kirsch").expect("the kirsch problem");
    let level = if quick { 0 } else { 1 };
    let m = mesh(&base, base.levels[level]).expect("the kirsch mesh");
    let mut out = Vec::new();
    for nu in [0.0, 0.3, 0.45, 0.49] {
        let start = Instant::now();
        let mut p = base.clone();
        p.material.poisson_ratio = nu;
        let mut sim = setup(&p, &m, POISSON_BETA, 0.2).expect("kirsch setup");
        let reference = p1::solve_like(&m, &p.material.material(), &sim);
        let got = relax_to(&mut sim, 1e-2 / POISSON_BETA, 4_000_000);
        let u = displacements(&sim);
        let exact: Vec<[f64; 2]> = m.points.iter().map(|&x| p.exact(x).0).collect();
        let (p1u, exu) = (per_vertex(&m, &reference.u), per_vertex(&m, &exact));
        out.push(PoissonRun {
            problem: "kirsch".into(),
            nu,
            elements: m.triangles.len(),
            beta: POISSON_BETA,
            steps: sim.step,
            seconds: start.elapsed().as_secs_f64(),
            dt: sim.params().step.dt,
            dt_limit: sim.params().step.limit,
            fdem_vs_p1: displacement_error(&m, &u, &p1u).0,
            p1_vs_exact: displacement_error(&m, &p1u, &exu).0,
            fdem_vs_exact: displacement_error(&m, &u, &exu).0,
            error: got.err(),
        });
    }
    out
}

/// P1 on the coarsest cantilever mesh (135 elements) in plane strain
/// against Timoshenko's solution (the plane-stress solution with
/// `E' = E / (1 - nu^2)`, `nu' = nu / (1 - nu)`), for the Poisson's ratios
/// of [`poisson`]: `(nu, relative L2 displacement error)`. Bending on
/// constant-strain triangles is where they lock. P1 only: FDEM follows P1
/// within `C / beta` (shown on the Kirsch plate), and its relaxation of
/// this slender plane-strain beam did not converge to 1e-5 in 1,000,000
/// steps at beta = 1000 (unbalanced ratio 5e-5 to 2e-3, 45 s a run).
pub fn cantilever_locking() -> Vec<(f64, f64)> {
    let base = problem("cantilever").expect("the cantilever problem");
    let m = mesh(&base, base.levels[0]).expect("the cantilever mesh");
    [0.0, 0.3, 0.45, 0.49]
        .iter()
        .map(|&nu| {
            let mut strain = base.clone();
            strain.material.poisson_ratio = nu;
            strain.material.plane = crate::reference::problem::PlaneDef::Strain;
            let mut equiv = base.clone();
            equiv.material.youngs_modulus = base.material.youngs_modulus / (1.0 - nu * nu);
            equiv.material.poisson_ratio = nu / (1.0 - nu);
            let mut sim = setup(&strain, &m, POISSON_BETA, 0.1).expect("cantilever setup");
            let n = &mut sim.model.nodes;
            for i in 0..n.len() {
                let u = equiv.exact(n.pos0[i]).0;
                for c in 0..2 {
                    if n.fixed[i] & (1 << c) != 0 {
                        n.pos[i][c] = n.pos0[i][c] + u[c];
                    }
                }
            }
            let reference = p1::solve_like(&m, &strain.material.material(), &sim);
            let exact: Vec<[f64; 2]> = m.points.iter().map(|&x| equiv.exact(x).0).collect();
            (nu, displacement_error(&m, &per_vertex(&m, &reference.u), &per_vertex(&m, &exact)).0)
        })
        .collect()
}

impl PoissonRun {
    pub fn passed(&self) -> bool {
        let tol = C_BETA / self.beta;
        self.error.is_none() && self.fdem_vs_p1 < tol && self.fdem_vs_exact <= self.p1_vs_exact + tol
    }
}
