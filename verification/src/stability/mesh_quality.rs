//! Mesh quality: slivers, graded sizes and a density contrast; FDEM within
//! `C / beta` of P1 on the same mesh, P1 against the exact field.
//!
//! * Slivers: [`sliver_mesh`] (smallest angle 15 and 5 degrees), every boundary
//!   node held on the affine field [`PATCH`] (plane stress, beta 1e3). P1
//!   passes the patch test on any mesh, so P1 is the exact field; FDEM's
//!   element stresses differ from it by the interface jumps over the
//!   element heights, `sigma L / (2 beta E h)` per edge: bounded by
//!   `aspect / beta` with `aspect` the largest longest-edge-to-altitude
//!   ratio (11.5 for these slivers). Displacements within `C_BETA / beta`.
//! * Graded sizes: [`graded_annulus`], `r` from 0.01 to 1 m, element sizes
//!   in proportion to r (100 times), every boundary held on Lame's
//!   cylinder ([`lame_displacement`], plane strain, internal pressure):
//!   FDEM within `C_BETA / beta` of P1 (beta 100: the smallest elements set
//!   the step, the largest relax slowest).
//! * Density contrast: a block on a fixed base under a top pressure, its
//!   upper half 1000 times denser (masses set by hand, the step recomputed
//!   by the solver's rule, [`retime`]). The static field does not depend on
//!   the density: FDEM within `C_BETA / beta` of P1. The step limit is the
//!   light half's (asserted equal to the light block's to 1e-12), and the
//!   same block suddenly loaded with damping off conserves
//!   `kinetic + strain + spring - f_ext . u` to [`DRIFT_TOL`] of the
//!   largest strain energy.

// Numerical kernels index several arrays with one loop variable.
#![allow(clippy::needless_range_loop)]

use std::time::Instant;

use fdem::drive::{Flow, Rules, drive};
use fdem::mesh::generate::structured;
use fdem::mesh::{ConformingMesh, EdgeGroup};
use fdem::scene::{Material, Plane};
use fdem::{Simulation, SolverError};

use super::{C_BETA, DRIFT_TOL, displacements, mesh_shape, relax_to, retime};
use crate::p1;
use crate::reference::data::{displacement_error, per_vertex};
use crate::{material, prescribe, simulation};

/// A unit square of 5 x 5 cells (union-jack diagonals) with one column
/// and one row of cells only `d` wide, so that their triangles
/// have the smallest angle `theta` (degrees): the lines of the grid are
/// at 0, 0.25, 0.5, 0.5 + d, 0.75, 1 with `d = 0.25 tan(theta)`.
pub fn sliver_mesh(theta: f64) -> ConformingMesh {
    let mut m = structured(1.0, 1.0, 5, 5);
    let d = 0.25 * theta.to_radians().tan();
    let lines = [0.0, 0.25, 0.5, 0.5 + d, 0.75, 1.0];
    for p in &mut m.points {
        for c in 0..2 {
            p[c] = lines[(p[c] * 5.0).round() as usize];
        }
    }
    m
}

/// A quarter annulus `a <= r <= b`, `0 <= theta <= pi/2`, meshed on a
/// log-polar grid: `n` sectors and as many rings as make each cell nearly
/// square (`r_{i+1} / r_i = exp(pi / (2 n))`), each cell split by a
/// diagonal. Element sizes grow in proportion to r, so `b / a` is the
/// ratio of the largest to the smallest. Groups `inner`, `outer`,
/// `bottom` (theta = 0) and `left` (theta = pi/2).
pub fn graded_annulus(a: f64, b: f64, n: usize) -> ConformingMesh {
    let dt = 0.5 * std::f64::consts::PI / n as f64;
    let rings = ((b / a).ln() / dt).round() as usize;
    let id = |i: usize, j: usize| (j * (rings + 1) + i) as u32;
    let mut points = Vec::new();
    for j in 0..=n {
        for i in 0..=rings {
            let (r, t) = (a * (b / a).powf(i as f64 / rings as f64), dt * j as f64);
            points.push(if j == n { [0.0, r] } else { [r * t.cos(), r * t.sin()] });
        }
    }
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..rings {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    let groups = vec![
        EdgeGroup { name: "bottom".into(), edges: (0..rings).map(|i| [id(i, 0), id(i + 1, 0)]).collect() },
        EdgeGroup { name: "outer".into(), edges: (0..n).map(|j| [id(rings, j), id(rings, j + 1)]).collect() },
        EdgeGroup { name: "left".into(), edges: (0..rings).map(|i| [id(i + 1, n), id(i, n)]).collect() },
        EdgeGroup { name: "inner".into(), edges: (0..n).map(|j| [id(0, j + 1), id(0, j)]).collect() },
    ];
    let m = ConformingMesh { points, triangles, groups, flaw_edges: Vec::new() };
    m.check().expect("a valid annulus mesh");
    m
}

/// Lame's thick cylinder under internal pressure p, plane strain
/// (Timoshenko and Goodier, Theory of Elasticity, sec. 28): the radial
/// displacement `u_r = A r + B / r` with
/// `A = p a^2 (1 + nu)(1 - 2 nu) / (E (b^2 - a^2))`,
/// `B = p a^2 b^2 (1 + nu) / (E (b^2 - a^2))`.
pub fn lame_displacement(m: &Material, a: f64, b: f64, p: f64, x: [f64; 2]) -> [f64; 2] {
    let (e, nu) = (m.youngs_modulus, m.poisson_ratio);
    let c = p * a * a / (e * (b * b - a * a));
    let (ca, cb) = (c * (1.0 + nu) * (1.0 - 2.0 * nu), c * b * b * (1.0 + nu));
    let r = x[0].hypot(x[1]);
    let ur = ca * r + cb / r;
    [ur * x[0] / r, ur * x[1] / r]
}

/// One mesh-quality run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct MeshRun {
    pub name: String,
    pub elements: usize,
    pub beta: f64,
    /// Smallest angle (degrees), largest edge-to-altitude ratio, ratio of
    /// the longest edge to the shortest.
    pub min_angle: f64,
    pub aspect: f64,
    pub size_ratio: f64,
    pub steps: u64,
    pub seconds: f64,
    pub dt: f64,
    pub dt_limit: f64,
    /// FDEM against P1 on the same mesh, relative L2 displacement; the
    /// largest element-stress deviation from P1 relative to the largest
    /// P1 stress component; P1 against the exact field.
    pub fdem_vs_p1: f64,
    pub stress_vs_p1: f64,
    pub p1_vs_exact: f64,
    pub fdem_vs_exact: f64,
    /// For the density contrast: the undamped run's largest departure of
    /// `kinetic + strain + spring - f_ext . u` from zero, relative to the
    /// largest strain energy.
    pub energy_drift: Option<f64>,
    /// The step limit of the same mesh at the light density alone (density
    /// contrast only).
    pub light_dt_limit: Option<f64>,
    pub error: Option<String>,
}

fn max_stress_dev(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    let scale = b.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter().flatten().zip(b.iter().flatten()).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// Relax `sim` (boundary conditions set) and compare with P1 on `mesh`.
fn mesh_run(
    name: &str,
    mesh: &ConformingMesh,
    m: &Material,
    mut sim: Simulation,
    tol: f64,
    exact: impl Fn([f64; 2]) -> [f64; 2],
) -> MeshRun {
    let start = Instant::now();
    let reference = p1::solve_like(mesh, m, &sim);
    let got = relax_to(&mut sim, tol, 3_000_000);
    let u = displacements(&sim);
    let p1u = per_vertex(mesh, &reference.u);
    let ex: Vec<[f64; 2]> = mesh.points.iter().map(|&x| exact(x)).collect();
    let (min_angle, aspect, size_ratio) = mesh_shape(mesh);
    MeshRun {
        name: name.into(),
        elements: mesh.triangles.len(),
        beta: sim.params().springs.kn / (m.youngs_modulus * m.thickness),
        min_angle,
        aspect,
        size_ratio,
        steps: sim.step,
        seconds: start.elapsed().as_secs_f64(),
        dt: sim.params().step.dt,
        dt_limit: sim.params().step.limit,
        fdem_vs_p1: displacement_error(mesh, &u, &p1u).0,
        stress_vs_p1: max_stress_dev(&sim.model.elements.stress, &reference.stress),
        p1_vs_exact: displacement_error(mesh, &p1u, &per_vertex(mesh, &ex)).0,
        fdem_vs_exact: displacement_error(mesh, &u, &per_vertex(mesh, &ex)).0,
        energy_drift: None,
        light_dt_limit: None,
        error: got.err(),
    }
}

/// Spring stiffness of the mesh-quality runs, times E t.
pub const MESH_BETA: f64 = 1e3;

/// Spring stiffness of the graded mesh, times E t: its smallest elements
/// set the step and its largest relax slowest, so it runs at 100 (a
/// step limit sqrt(10) times longer than at 1000).
pub const GRADED_BETA: f64 = 1e2;

/// Relaxation tolerance of the density-contrast block: the heavy half
/// relaxes sqrt(1000) times slower than the light one, and local damping
/// stalls near 2e-5 on it (3,000,000 steps at 1e-5 did not converge);
/// 1e-4 leaves a residual well below the spring error `C / beta` = 1e-3
/// that the comparison with P1 resolves.
pub const DENSITY_TOL: f64 = 1e-4;

/// Smallest angles of the sliver meshes, degrees.
pub const SLIVER_ANGLES: [f64; 2] = [15.0, 5.0];

/// The affine field of the sliver patch test.
pub const PATCH: [[f64; 2]; 2] = [[1.0e-4, 0.4e-4], [-0.2e-4, -0.5e-4]];

/// Slivers (5 degrees), a mesh graded 100 times in size, and a density
/// contrast of 1000 times.
pub fn mesh_quality(quick: bool) -> Vec<MeshRun> {
    let mut out = Vec::new();
    let affine = |x: [f64; 2]| [PATCH[0][0] * x[0] + PATCH[0][1] * x[1], PATCH[1][0] * x[0] + PATCH[1][1] * x[1]];
    // Slivers: patch test, every boundary node held on the affine field.
    let m = material(0.3, Plane::Stress);
    for theta in SLIVER_ANGLES {
        let sl = sliver_mesh(theta);
        let mut sim = simulation(&sl, &m, MESH_BETA, 0.3);
        prescribe(&mut sim, &["bottom", "right", "top", "left"], affine);
        out.push(mesh_run(&format!("slivers ({theta} deg), patch test"), &sl, &m, sim, 1e-7, affine));
    }
    // Graded: Lame's cylinder, every boundary held on the exact field.
    let m = material(0.3, Plane::Strain);
    let (a, b, p) = (0.01, 1.0, 1e6);
    let gr = graded_annulus(a, b, if quick { 4 } else { 8 });
    let mut sim = simulation(&gr, &m, GRADED_BETA, 0.3);
    let exact = |x: [f64; 2]| lame_displacement(&m, a, b, p, x);
    prescribe(&mut sim, &["bottom", "outer", "left", "inner"], exact);
    out.push(mesh_run("graded 100x, Lame cylinder", &gr, &m, sim, 1e-2 / GRADED_BETA, exact));
    // Density contrast: a block on a fixed base under a top pressure, its
    // upper half 1000 times denser.
    let m = material(0.25, Plane::Strain);
    let (w, h, pressure) = (0.1, 0.2, 1e6);
    let bl = structured(w, h, 2, 4);
    let build = |contrast: f64| {
        let mut sim = simulation(&bl, &m, MESH_BETA, 0.3);
        prescribe(&mut sim, &["bottom"], |_| [0.0, 0.0]);
        for &[i, j] in &sim.model.group("top").expect("top").edges.clone() {
            for v in [i, j] {
                sim.model.nodes.ext[v as usize][1] -= 0.5 * pressure * (w / 2.0) * m.thickness;
            }
        }
        for e in 0..sim.model.elements.len() {
            let cy: f64 = (0..3).map(|k| sim.model.nodes.pos0[3 * e + k][1]).sum::<f64>() / 3.0;
            if cy > 0.5 * h {
                for k in 0..3 {
                    sim.model.nodes.mass[3 * e + k] *= contrast;
                }
            }
        }
        retime(&mut sim);
        sim.model.nodes.force.copy_from_slice(&sim.model.nodes.ext);
        sim
    };
    let light = build(1.0).params().step.limit;
    let sim = build(1000.0);
    let mut undamped = sim.clone();
    // The uniaxial-strain field is not exact here (the base is fixed):
    // P1 is the reference, the exact field column is left to P1 itself.
    let mut run = mesh_run("density 1000x, loaded block", &bl, &m, sim, DENSITY_TOL, |_| [f64::NAN; 2]);
    run.p1_vs_exact = f64::NAN;
    run.fdem_vs_exact = f64::NAN;
    run.light_dt_limit = Some(light);
    // The same block undamped, suddenly loaded: the conserved quantity of
    // central differences is kinetic + strain + spring - f_ext . u.
    undamped.set_damping(fdem::dynamics::damping::Damping::Off);
    let (mut worst, mut peak) = (0.0f64, 0.0f64);
    let steps = if quick { 20_000 } else { 100_000 };
    let mut conserved = |sim: &mut Simulation, _: &Rules| -> Result<Flow, SolverError> {
        let n = &sim.model.nodes;
        // energies() describes the state the last forces were computed
        // from (time - dt): the work term uses the positions before the
        // last update.
        let en = sim.energies();
        let work: f64 = (0..n.len())
            .map(|i| {
                let d = n.displacement(i);
                let v = n.vel[i];
                let before = [d[0] - v[0] * sim.params().step.dt, d[1] - v[1] * sim.params().step.dt];
                n.ext[i][0] * before[0] + n.ext[i][1] * before[1]
            })
            .sum();
        peak = peak.max(en.strain + en.spring);
        worst = worst.max((en.kinetic + en.strain + en.spring - work).abs());
        Ok(Flow::Continue)
    };
    let mut rules = Rules::steps_from(&undamped, steps);
    if let Some(e) = drive(&mut undamped, &mut rules, &mut [&mut conserved]).error {
        run.error = Some(format!("undamped: {e}"));
    }
    run.energy_drift = Some(worst / peak);
    out.push(run);
    out
}

impl MeshRun {
    /// The stated bound of the FDEM-vs-P1 stress deviation: the element
    /// aspect ratio over beta on slivers, `C_BETA / beta` elsewhere.
    pub fn stress_bound(&self) -> f64 {
        self.aspect.max(C_BETA) / self.beta
    }

    pub fn passed(&self) -> bool {
        let base =
            self.error.is_none() && self.fdem_vs_p1 < C_BETA / self.beta && self.stress_vs_p1 < self.stress_bound();
        let density = match (self.energy_drift, self.light_dt_limit) {
            (Some(d), Some(l)) => d < DRIFT_TOL && (l / self.dt_limit - 1.0).abs() < 1e-12,
            _ => true,
        };
        base && density
    }
}
