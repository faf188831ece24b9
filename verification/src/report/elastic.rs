//! The elastic reference problems: FDEM against the committed fine P2
//! solution over a sweep of mesh levels and spring stiffnesses
//! `k = beta E t`, beside scikit-fem's and dolfinx's P1 on the same
//! meshes, and the convergence slopes in h and in beta.
//!
//! Errors are the relative discrete L2 norms of [`data`]: displacement
//! `||u - u_P2|| / ||u_P2||`, stress likewise, with `u_P2` the fine P2
//! solution sampled on the level's mesh. The FDEM field is relaxed
//! ([`crate::reference::sweep`]) with the damping the plan gives the
//! problem to the unbalanced-force ratio `1e-2 / beta` ([`Tol::OfBeta`]). FDEM wall time is measured here, on this machine;
//! the libraries' times are their assembly and solve times
//! recorded in the committed data (measured when `.ci/run` regenerated
//! them), so the time axis compares like with like only roughly.
//!
//! Beside each problem's FDEM points stand the same relaxations as
//! recorded before nodal masses ([`BeforePoint`],
//! `verification/data/fdem-before.json`: the physical masses under local
//! damping, or kinetic damping for the cantilever), so that the figures
//! show how far nodal masses moved FDEM along the time axis.
//!
//! [`data`]: crate::reference::data

use serde::{Deserialize, Serialize};

use super::{Progress, ReportError};
use crate::reference::case::Case;
use crate::reference::data::{displacement_error, fitted_slope, per_vertex, stress_error};
pub use crate::reference::sweep::Damping;
use crate::reference::sweep::{self, Tol};

/// Steps allowed for one relaxation before the point is reported as not
/// converged.
const MAX_STEPS: u64 = 2_000_000;

/// The recorded relaxations before nodal masses, by problem.
const BEFORE: &str = include_str!("../../data/fdem-before.json");

/// One FDEM relaxation as recorded before nodal masses.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BeforePoint {
    pub level: usize,
    pub h: f64,
    pub elements: usize,
    pub beta: f64,
    /// `"local"` or `"kinetic"`.
    pub damping: String,
    pub steps: u64,
    pub u_error_p2: f64,
    pub wall_seconds: f64,
}

#[derive(Deserialize)]
struct Before {
    problems: std::collections::BTreeMap<String, Vec<BeforePoint>>,
}

/// The recorded points of problem `name` (none if it has no record).
fn before(name: &str) -> Result<Vec<BeforePoint>, ReportError> {
    let all: Before = serde_json::from_str(BEFORE).map_err(|e| err(name, format!("data/fdem-before.json: {e}")))?;
    Ok(all.problems.get(name).cloned().unwrap_or_default())
}

/// One problem's sweep: the (mesh level, beta) pairs FDEM is run at and
/// how they are damped, from the report's plan ([`super::plan`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    pub problem: String,
    pub runs: Vec<(usize, f64)>,
    pub damping: Damping,
}

/// One FDEM relaxation.
#[derive(Debug, Clone, Serialize)]
pub struct FdemPoint {
    pub level: usize,
    pub h: f64,
    pub elements: usize,
    pub beta: f64,
    pub damping: Damping,
    /// Unbalanced-force ratio aimed at, and the one reached (below `tol`,
    /// or above it where a kinetic relaxation stalled).
    pub tol: f64,
    pub ratio: f64,
    pub steps: u64,
    /// Relative L2 errors against the fine P2 solution.
    pub u_error_p2: f64,
    pub stress_error_p2: f64,
    /// Relative L2 differences from P1 (scikit-fem) on the same mesh.
    pub u_error_p1: f64,
    pub stress_error_p1: f64,
    /// Setup and relaxation, s.
    pub wall_seconds: f64,
}

/// A library's P1 solution on one level, against the fine P2 solution.
#[derive(Debug, Clone, Serialize)]
pub struct LibraryPoint {
    pub library: String,
    pub version: String,
    pub level: usize,
    pub h: f64,
    pub elements: usize,
    pub dofs: usize,
    pub u_error_p2: f64,
    pub stress_error_p2: f64,
    /// Assembly and solve as recorded in the committed data, s.
    pub solve_seconds: f64,
}

/// A library's fine P2 reference solve (error zero by definition).
#[derive(Debug, Clone, Serialize)]
pub struct FineReference {
    pub library: String,
    pub version: String,
    pub element: String,
    pub h: f64,
    pub dofs: usize,
    pub solve_seconds: f64,
}

/// A fitted slope of log(error) against log(h) or log(beta).
#[derive(Debug, Clone, Serialize)]
pub struct Slope {
    /// `"h"` or `"beta"`.
    pub variable: String,
    /// What is held fixed, e.g. `"beta = 1000"` or `"level 0"`.
    pub fixed: String,
    pub code: String,
    pub against: String,
    pub points: usize,
    pub u_slope: f64,
    pub stress_slope: f64,
    /// What theory expects of the displacement slope.
    pub expected: String,
}

/// Everything about one problem.
#[derive(Debug, Clone, Serialize)]
pub struct ProblemResult {
    pub name: String,
    /// Why FDEM was not run, if it was not.
    pub skipped: Option<String>,
    pub fdem: Vec<FdemPoint>,
    /// The same problem's relaxations as recorded before nodal masses.
    pub fdem_before: Vec<BeforePoint>,
    /// Relaxations that did not converge, with what they reached.
    pub failures: Vec<String>,
    pub libraries: Vec<LibraryPoint>,
    pub fine: Vec<FineReference>,
    pub slopes: Vec<Slope>,
    /// Figure file names (in `figures/`), filled in when drawn.
    pub figure_time: Option<String>,
    pub figure_convergence: Option<String>,
}

#[derive(Debug, Clone, Serialize)]
pub struct ElasticResult {
    pub problems: Vec<ProblemResult>,
}

/// Run every sweep.
pub fn run_all(sweeps: &[Sweep], progress: &dyn Progress) -> Result<ElasticResult, ReportError> {
    let total: usize = sweeps.iter().map(|s| s.runs.len()).sum();
    progress.start("elastic problems (FDEM relaxations)", total as u64);
    let mut done = 0;
    let mut problems = Vec::new();
    for s in sweeps {
        problems.push(run(s, &mut |line| {
            done += 1;
            progress.note(line);
            progress.set(done);
        })?);
    }
    progress.finish(&format!("elastic problems: {total} FDEM relaxations"));
    Ok(ElasticResult { problems })
}

fn err(problem: &str, reason: impl std::fmt::Display) -> ReportError {
    ReportError::Elastic { problem: problem.into(), reason: reason.to_string() }
}

/// One problem's sweep, libraries and slopes.
pub fn run(s: &Sweep, tick: &mut dyn FnMut(&str)) -> Result<ProblemResult, ReportError> {
    let name = s.problem.as_str();
    let c = Case::load(name).map_err(|e| err(name, e))?;
    let mut libraries = Vec::new();
    let levels = c.problem.levels.len();
    let meshes = c.all_meshes().map_err(|e| err(name, e))?;
    for r in [&c.skfem, &c.dolfinx] {
        for (level, lv) in r.levels.iter().enumerate() {
            let m = &meshes[level].1;
            let fine = per_vertex(m, &lv.fine_u);
            libraries.push(LibraryPoint {
                library: r.library.clone(),
                version: r.version.clone(),
                level,
                h: lv.h,
                elements: m.triangles.len(),
                dofs: lv.dofs,
                u_error_p2: displacement_error(m, &per_vertex(m, &lv.u), &fine).0,
                stress_error_p2: stress_error(m, &lv.stress, &lv.fine_stress).0,
                solve_seconds: lv.seconds,
            });
        }
    }
    let fine = [&c.skfem, &c.dolfinx]
        .iter()
        .map(|r| FineReference {
            library: r.library.clone(),
            version: r.version.clone(),
            element: r.fine.element.clone(),
            h: r.fine.h,
            dofs: r.fine.dofs,
            solve_seconds: r.fine.seconds,
        })
        .collect();
    let skipped = s.runs.is_empty().then(|| "not in this report's sweep".to_string());
    let mut runs = s.runs.clone();
    if let Some(&(level, _)) = runs.iter().find(|r| r.0 >= levels) {
        return Err(err(name, format!("no level {level}")));
    }
    // Coarse to fine, soft to stiff: the tables and lines read in order.
    runs.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let sweep = sweep::Sweep { runs, damping: s.damping, tol: Tol::OfBeta, max_steps: MAX_STEPS };
    let mut fdem = Vec::new();
    let mut failures = Vec::new();
    for point in sweep.points(&c, &meshes) {
        let line;
        match point {
            Ok(p) => {
                let f = &p.field;
                line = format!(
                    "{name} level {} ({} elements) beta {:e}: {} steps, ratio {:.1e}, {:.2} s",
                    p.level,
                    p.elements(),
                    p.beta,
                    f.steps,
                    f.ratio,
                    f.seconds
                );
                fdem.push(FdemPoint {
                    level: p.level,
                    h: p.h,
                    elements: p.elements(),
                    beta: p.beta,
                    damping: p.damping,
                    tol: p.tol,
                    ratio: f.ratio,
                    steps: f.steps,
                    u_error_p2: p.u_p2.0,
                    stress_error_p2: p.stress_p2.0,
                    u_error_p1: p.u_p1.0,
                    stress_error_p1: p.stress_p1.0,
                    wall_seconds: f.seconds,
                });
            }
            Err(e) => {
                line = e.clone();
                failures.push(e);
            }
        }
        tick(&line);
    }
    let slopes = slopes(name, &fdem, &libraries);
    Ok(ProblemResult {
        name: name.into(),
        skipped,
        fdem,
        fdem_before: if s.runs.is_empty() { Vec::new() } else { before(name)? },
        failures,
        libraries,
        fine,
        slopes,
        figure_time: None,
        figure_convergence: None,
    })
}

/// The fitted slopes: in h for each beta swept on at least two levels (and
/// for each library's P1), in beta on the first level against P1.
fn slopes(name: &str, fdem: &[FdemPoint], libraries: &[LibraryPoint]) -> Vec<Slope> {
    let mut out = Vec::new();
    let mut betas: Vec<f64> = fdem.iter().map(|p| p.beta).collect();
    betas.sort_by(f64::total_cmp);
    betas.dedup();
    // The uniform block is in the P1 space: there is no discretisation
    // error to converge, only the spring compliance.
    let smooth = !name.starts_with("uniaxial");
    for &beta in &betas {
        let pts: Vec<&FdemPoint> = fdem.iter().filter(|p| p.beta == beta).collect();
        let mut levels: Vec<usize> = pts.iter().map(|p| p.level).collect();
        levels.dedup();
        if levels.len() >= 2 {
            let h: Vec<f64> = pts.iter().map(|p| p.h).collect();
            out.push(Slope {
                variable: "h".into(),
                fixed: format!("beta = {beta}"),
                code: "FDEM".into(),
                against: "fine P2".into(),
                points: pts.len(),
                u_slope: fitted_slope(&h, &pts.iter().map(|p| p.u_error_p2).collect::<Vec<_>>()),
                stress_slope: fitted_slope(&h, &pts.iter().map(|p| p.stress_error_p2).collect::<Vec<_>>()),
                expected: if smooth {
                    "P1's rate while C / beta is below the P1 error; flattens once it is not".into()
                } else {
                    "none: P1 is exact here, the error is the spring compliance C / beta".into()
                },
            });
        }
    }
    for lib in ["scikit-fem", "dolfinx"] {
        let pts: Vec<&LibraryPoint> = libraries.iter().filter(|p| p.library == lib).collect();
        if smooth && pts.len() >= 2 {
            let h: Vec<f64> = pts.iter().map(|p| p.h).collect();
            out.push(Slope {
                variable: "h".into(),
                fixed: "-".into(),
                code: format!("{lib} P1"),
                against: "fine P2".into(),
                points: pts.len(),
                u_slope: fitted_slope(&h, &pts.iter().map(|p| p.u_error_p2).collect::<Vec<_>>()),
                stress_slope: fitted_slope(&h, &pts.iter().map(|p| p.stress_error_p2).collect::<Vec<_>>()),
                expected: "2 asymptotically (1 for stress)".into(),
            });
        }
    }
    if let Some(first) = fdem.first().map(|p| p.level) {
        let pts: Vec<&FdemPoint> = fdem.iter().filter(|p| p.level == first).collect();
        if pts.len() >= 2 {
            let b: Vec<f64> = pts.iter().map(|p| p.beta).collect();
            out.push(Slope {
                variable: "beta".into(),
                fixed: format!("level {first}"),
                code: "FDEM".into(),
                against: "P1 same mesh".into(),
                points: pts.len(),
                u_slope: fitted_slope(&b, &pts.iter().map(|p| p.u_error_p1).collect::<Vec<_>>()),
                stress_slope: fitted_slope(&b, &pts.iter().map(|p| p.stress_error_p1).collect::<Vec<_>>()),
                expected: "-1 (the spring compliance C / beta)".into(),
            });
        }
    }
    out
}
