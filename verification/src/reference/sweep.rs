//! A sweep of one reference problem in mesh level and spring stiffness:
//! FDEM relaxed at each `(level, beta)` with springs `k = beta E t`, and
//! each relaxed field against the committed scikit-fem P1 solution on the
//! same mesh (the spring compliance, `C / beta`) and against the fine P2
//! solution sampled on that mesh (P1's discretisation error plus it).
//! Errors are the relative discrete L2 norms of [`data`] and their
//! largest pointwise values, on the references' mesh (the flaw nodes
//! duplicated; the solver's own mesh where there are no flaws).
//!
//! The reference tests and the report's elastic section run their sweeps
//! here; each says which pairs, how they are damped ([`Damping`]), to which
//! unbalanced-force ratio ([`Tol`]) and within how many steps.
//!
//! [`data`]: super::data

use fdem::mesh::ConformingMesh;
use serde::{Serialize, Serializer};

use super::case::Case;
use super::data::{displacement_error, per_vertex, stress_error};
use super::fdem_run::{FdemField, solve, solve_kinetic, solve_nodal, sweep_tol};

/// How a sweep's relaxations are damped; serialised as its kind alone,
/// `"local"`, `"kinetic"` or `"nodal"`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping {
    /// Local damping `alpha` ([`solve`]).
    Local { alpha: f64 },
    /// Kinetic damping ([`solve_kinetic`]): for the slender cantilever,
    /// which local damping relaxes too slowly.
    Kinetic,
    /// Nodal masses and kinetic damping ([`solve_nodal`]).
    Nodal,
}

impl Serialize for Damping {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(match self {
            Damping::Local { .. } => "local",
            Damping::Kinetic => "kinetic",
            Damping::Nodal => "nodal",
        })
    }
}

/// The unbalanced-force ratio a relaxation stops at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tol {
    /// [`sweep_tol`]`(beta) = 1e-2 / beta`: what the relaxation leaves
    /// stays about 1% of the spring error `C / beta` it is meant to show.
    OfBeta,
    /// The same ratio at every beta.
    Fixed(f64),
}

impl Tol {
    pub fn at(self, beta: f64) -> f64 {
        match self {
            Tol::OfBeta => sweep_tol(beta),
            Tol::Fixed(t) => t,
        }
    }
}

/// The `(level, beta)` pairs of one problem, relaxed in the order given.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    pub runs: Vec<(usize, f64)>,
    pub damping: Damping,
    pub tol: Tol,
    /// Steps allowed for one relaxation.
    pub max_steps: u64,
}

/// One relaxed point of a sweep, with the meshes it was relaxed and
/// measured on.
#[derive(Debug, Clone)]
pub struct Point<'a> {
    pub level: usize,
    /// The level's element size (from the committed data).
    pub h: f64,
    pub beta: f64,
    pub damping: Damping,
    /// The unbalanced-force ratio aimed at (`field.ratio` is the one
    /// reached).
    pub tol: f64,
    /// The solver's mesh (with its flaw edges), which FDEM was relaxed on.
    pub mesh: &'a ConformingMesh,
    /// The references' mesh (flaw nodes duplicated), the errors' mesh.
    pub cracked: &'a ConformingMesh,
    pub field: FdemField,
    /// FDEM against scikit-fem's P1 on the same mesh: displacement and
    /// stress, (relative L2, largest pointwise relative).
    pub u_p1: (f64, f64),
    pub stress_p1: (f64, f64),
    /// FDEM against the fine P2 solution, likewise.
    pub u_p2: (f64, f64),
    pub stress_p2: (f64, f64),
}

impl Point<'_> {
    /// Elements of the mesh.
    pub fn elements(&self) -> usize {
        self.mesh.triangles.len()
    }
}

impl Sweep {
    /// Every beta of `betas` on every level of `levels`, levels outer.
    pub fn grid(levels: &[usize], betas: &[f64], damping: Damping, tol: Tol, max_steps: u64) -> Sweep {
        Sweep {
            runs: levels.iter().flat_map(|&l| betas.iter().map(move |&b| (l, b))).collect(),
            damping,
            tol,
            max_steps,
        }
    }

    /// The relaxed points in order, lazily: `meshes[level]` is the
    /// level's pair of meshes ([`Case::all_meshes`]). A point that did not
    /// relax is an error saying why; so is a level beyond `meshes`.
    pub fn points<'a>(
        &'a self,
        case: &'a Case,
        meshes: &'a [(ConformingMesh, ConformingMesh)],
    ) -> impl Iterator<Item = Result<Point<'a>, String>> + 'a {
        self.runs.iter().map(move |&(level, beta)| self.point(case, meshes, level, beta))
    }

    /// Relax one point and measure it.
    pub fn point<'a>(
        &self,
        case: &Case,
        meshes: &'a [(ConformingMesh, ConformingMesh)],
        level: usize,
        beta: f64,
    ) -> Result<Point<'a>, String> {
        let name = &case.problem.name;
        let (mesh, cracked) = meshes.get(level).ok_or_else(|| format!("{name}: no level {level}"))?;
        let lv = case.skfem.levels.get(level).ok_or_else(|| format!("{name}: no reference on level {level}"))?;
        let tol = self.tol.at(beta);
        let field = match self.damping {
            Damping::Local { alpha } => solve(&case.problem, mesh, beta, alpha, tol, self.max_steps)?,
            Damping::Kinetic => solve_kinetic(&case.problem, mesh, beta, tol, self.max_steps)?,
            Damping::Nodal => solve_nodal(&case.problem, mesh, beta, tol, self.max_steps)?,
        };
        let (p1, p2) = (per_vertex(cracked, &lv.u), per_vertex(cracked, &lv.fine_u));
        Ok(Point {
            level,
            h: lv.h,
            beta,
            damping: self.damping,
            tol,
            mesh,
            cracked,
            u_p1: displacement_error(cracked, &field.u, &p1),
            stress_p1: stress_error(cracked, &field.stress, &lv.stress),
            u_p2: displacement_error(cracked, &field.u, &p2),
            stress_p2: stress_error(cracked, &field.stress, &lv.fine_stress),
            field,
        })
    }
}
