//! A reference problem with both libraries' committed solutions, and its
//! meshes regenerated and checked against the ones the references were
//! computed on (shared by the reference tests and the report).

use fdem::mesh::ConformingMesh;

use super::data::{ReferenceFile, read};
use super::mesh::{Fingerprint, cracked, mesh};
use super::problem::{Problem, problem};

/// A problem with both libraries' committed solutions.
#[derive(Debug, Clone)]
pub struct Case {
    pub problem: Problem,
    pub skfem: ReferenceFile,
    pub dolfinx: ReferenceFile,
}

impl Case {
    /// The problem `name` of `problems.json` with its scikit-fem and dolfinx
    /// files, which must hold the same mesh levels.
    pub fn load(name: &str) -> Result<Case, String> {
        let problem = problem(name)?;
        let skfem = read(name, "scikit-fem")?;
        let dolfinx = read(name, "dolfinx")?;
        for r in [&skfem, &dolfinx] {
            if r.levels.len() != problem.levels.len() {
                return Err(format!("{name}: the {} file has other levels than problems.json", r.library));
            }
        }
        Ok(Case { problem, skfem, dolfinx })
    }

    /// The mesh of `level`, regenerated (the solver's, with its flaw edges),
    /// and its export with the flaw nodes duplicated (the references' mesh,
    /// on which their nodal fields live; same triangles in the same order).
    /// An error, saying what to do, if it is not the mesh the committed
    /// references were computed on.
    pub fn meshes(&self, level: usize) -> Result<(ConformingMesh, ConformingMesh), String> {
        let p = &self.problem;
        let h = *p.levels.get(level).ok_or_else(|| format!("{} has no level {level}", p.name))?;
        let m = mesh(p, h)?;
        let c = cracked(&m);
        let got = Fingerprint::of(&c);
        for r in [&self.skfem, &self.dolfinx] {
            let want = &r.levels[level].fingerprint;
            if !got.matches(want) {
                return Err(format!(
                    "{} level {level}: the regenerated mesh {got:?} is not the one the {} references were computed \
                     on ({want:?}); regenerate them (references/README.md)",
                    p.name, r.library
                ));
            }
        }
        Ok((m, c))
    }

    /// [`Case::meshes`] of every level, in order.
    pub fn all_meshes(&self) -> Result<Vec<(ConformingMesh, ConformingMesh)>, String> {
        (0..self.problem.levels.len()).map(|l| self.meshes(l)).collect()
    }

    /// The mesh of `level`, for problems without flaws (where the solver's
    /// mesh and the references' are the same).
    pub fn mesh(&self, level: usize) -> Result<ConformingMesh, String> {
        let (m, c) = self.meshes(level)?;
        if !m.flaw_edges.is_empty() {
            return Err(format!("{} has flaws: use Case::meshes", self.problem.name));
        }
        Ok(c)
    }
}
