//! Unit scaling: the same specimen in metres and in millimetres; the
//! dimensionless fields `u / H`, `load / (E t W)` and `stress / E` agree to
//! `10 n eps` after n steps.
//!
//! The small single-flaw specimen of [`units_scene`] in metres (SI) and in
//! millimetres (mm, N, s, tonne: stresses / 1e6, densities / 1e12,
//! stiffnesses / 1e3, speeds x 1e3), on the same structured mesh
//! ([`units_mesh`], scaled). Times and forces are the same numbers in both
//! systems, so dt and every dimensionless field (`u / H`,
//! `load / (E t W)`, `stress / E`) must agree. The scaled inputs differ by
//! a rounding (1000 and 1e-12 are not powers of two), so the runs agree to
//! round-off, and not bit for bit: each step adds about one rounding of
//! the positions, so after n steps the fields may differ by n eps; the
//! tolerance is `10 n eps` ([`units_tol`]), asserted without damping up to
//! the first break, and the first break must be the same (step,
//! interface, end, mode) with and without damping. Beyond that, equality
//! is not expected and not asserted: a freshly broken interface has
//! coincident faces, so whether its contact engages is decided by a gap of
//! round-off size, and local damping's `sign(v)` is decided by round-off
//! wherever the relative velocity is near zero (with the uniaxial start it
//! is exactly zero at step 0); both are discontinuous, and from there the
//! two runs are different runs. (Measured: 3e-15 in u / H before the first
//! break undamped, 1.5e-10 damped; the damped runs differ at the second
//! break, in the same step.) The scene's own mesher is not scale-exact
//! either: spade's refinement gives 1157 triangles in m and 1152 in mm
//! ([`Units::generated_same`]), so the comparison uses a structured mesh.

// Numerical kernels index several arrays with one loop variable.
#![allow(clippy::needless_range_loop)]

use std::time::Instant;

use fdem::drive::{Flow, Rules, drive};
use fdem::mesh::ConformingMesh;
use fdem::mesh::generate::structured;
use fdem::{Simulation, SolverError};

use super::units_tol;

/// A small single-flaw specimen (5 cm x 10 cm, a 1.5 cm slit at 45 degrees,
/// 4 mm elements, the paper's material and strengths, a platen at
/// 1e-4 m/s with the density scaled by 2500, the uniaxial start) written in
/// units of `1 / s` metres: s = 1 is SI, s = 1000 is mm-N-s-tonne (MPa for
/// stress, t/mm^3 for density, N/mm for stiffness). In those units a
/// length scales by s, a stress by 1 / s^2, a density by 1 / s^4 (the mass
/// unit is 1000 kg), a speed by s; forces (N) and times (s) do not change.
pub fn units_scene(s: f64, extra: &str) -> String {
    let l = |v: f64| v * s;
    let p = |v: f64| v / (s * s);
    format!(
        r#"name = "units"
description = "stability: unit scaling"

[geometry]
width = {w}
height = {h}
element_size = {es}
min_angle = 25.0

[[geometry.flaw]]
center = [{cx}, {cy}]
length = {fl}
angle = 45.0

[material]
youngs_modulus = {e}
poisson_ratio = 0.25
density = {rho}
thickness = {t}
plane = "strain"

[interface]
normal_stiffness = {{ times_e = 50 }}
shear_stiffness = {{ times_e = 50 }}
tensile_strength = {ts}
cohesion = {co}
friction = 0.2

[[boundary]]
edge = "bottom"
kind = "roller"
fix = "y"

[[boundary]]
edge = "top"
kind = "velocity"
vy = {vy}

[damping]
alpha = 0.8

[time]
steps = 100000
density_scale = 2500
initial_velocity = "uniaxial"
{extra}
[output]
vtu = false
"#,
        w = l(0.05),
        h = l(0.1),
        es = l(0.004),
        cx = l(0.025),
        cy = l(0.05),
        fl = l(0.015),
        e = p(20e9),
        rho = 2700.0 / s.powi(4),
        t = l(0.1),
        ts = p(20e3),
        co = p(100e3),
        vy = l(-1e-4),
    )
}

/// The mesh of the unit-scaling runs, in units of `1 / s` metres: the
/// 5 cm x 10 cm specimen as 10 x 20 structured cells of 5 mm, with a slit
/// flaw along three cell diagonals at 45 degrees (from (15, 35) mm to
/// (30, 50) mm). Scaling a generated mesh instead is not exact: see
/// [`Units::generated_same`].
pub fn units_mesh(s: f64) -> ConformingMesh {
    let mut m = structured(0.05 * s, 0.1 * s, 10, 20);
    let id = |i: u32, j: u32| j * 11 + i;
    m.flaw_edges = (3..6).map(|i| ([id(i, i + 4), id(i + 1, i + 5)], 0)).collect();
    m.check().expect("a valid mesh");
    m
}

/// The specimen in metres and in millimetres, compared in dimensionless
/// form.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Units {
    pub alpha: f64,
    /// Whether the scene's mesher (spade CDT refinement) gave the same
    /// triangles in m and in mm, and how many each.
    pub generated_same: bool,
    pub generated: [usize; 2],
    /// Elements of the compared (structured) mesh.
    pub elements: usize,
    pub steps: u64,
    /// Whether the two meshes have the same triangles, and the largest
    /// node position difference relative to the specimen size.
    pub same_topology: bool,
    pub mesh_difference: f64,
    /// Relative difference of the time steps (s in both).
    pub dt_difference: f64,
    /// Breaks in each run, and whether the two break sequences (step,
    /// interface, end, mode) are the same.
    pub breaks: [usize; 2],
    pub same_breaks: bool,
    /// The first break that differs between the runs: its index and the
    /// steps at which each run made it (the runs stop there).
    pub first_mismatch: Option<(usize, u64, u64)>,
    /// The largest difference of `u / H` after the first break, while the
    /// two runs still had made the same breaks.
    pub u_difference_after: f64,
    pub first_break: Option<u64>,
    /// Largest differences before the first break (every step) of the
    /// dimensionless displacement `u / H`, of the platen load over `E t W`,
    /// and of `stress / E`.
    pub u_difference: f64,
    pub load_difference: f64,
    pub stress_difference: f64,
    pub dt_ratio: f64,
    pub seconds: f64,
    pub error: Option<String>,
}

/// Run the specimen in m and in mm for `steps` steps with local damping
/// `alpha` (0 or the scene's 0.8), comparing every `every` steps.
pub fn units(quick: bool, alpha: f64) -> Units {
    use fdem::run::build;
    use fdem::scene::Scene;
    let start = Instant::now();
    let steps = if quick { 3_000 } else { 20_000 };
    let every = 100;
    let scene = |s: f64| {
        let text = units_scene(s, "").replace("alpha = 0.8", &format!("alpha = {alpha:?}"));
        Scene::from_toml(&text, &format!("units (s = {s})"), std::path::Path::new("."))
            .expect("the units scene is valid")
    };
    let (s0, s1) = (scene(1.0), scene(1000.0));
    // The scene's own mesher, at both scales.
    let (g0, _) = build(&s0).expect("builds in m");
    let (g1, _) = build(&s1).expect("builds in mm");
    let generated_same = g0.triangles == g1.triangles;
    let generated = [g0.triangles.len(), g1.triangles.len()];
    let (m0, m1) = (units_mesh(1.0), units_mesh(1000.0));
    let mut a = Simulation::new(&s0, &m0).expect("builds in m");
    let mut b = Simulation::new(&s1, &m1).expect("builds in mm");
    let same_topology = m0.triangles == m1.triangles && m0.points.len() == m1.points.len();
    let mesh_difference = if same_topology {
        m0.points
            .iter()
            .zip(&m1.points)
            .fold(0.0f64, |d, (p, q)| d.max((p[0] - q[0] / 1000.0).abs().max((p[1] - q[1] / 1000.0).abs()) / 0.1))
    } else {
        f64::INFINITY
    };
    let mut out = Units {
        alpha,
        generated_same,
        generated,
        elements: m0.triangles.len(),
        steps: 0,
        same_topology,
        mesh_difference,
        dt_difference: (a.params().step.dt / b.params().step.dt - 1.0).abs(),
        breaks: [0, 0],
        same_breaks: false,
        first_mismatch: None,
        u_difference_after: 0.0,
        first_break: None,
        u_difference: 0.0,
        load_difference: 0.0,
        stress_difference: 0.0,
        dt_ratio: a.params().step.dt / a.params().step.limit,
        seconds: 0.0,
        error: None,
    };
    if !same_topology {
        out.error = Some("the mesher gave different meshes in m and mm".into());
        return out;
    }
    let top = a.model.groups.iter().position(|g| g.name == "top").expect("top group");
    let (mut du, mut dl, mut ds) = (0.0f64, 0.0f64, 0.0f64);
    // Scales of the dimensionless fields: the specimen height, E, and
    // E t W for a force.
    let (l, e, f) = ([0.1, 100.0], [20e9, 20e9 / 1e6], 20e9 * 0.1 * 0.05);
    let key = |s: &Simulation| s.breaks.iter().map(|k| (k.step, k.interface, k.end, k.mode)).collect::<Vec<_>>();
    let mut u_after = 0.0f64;
    // `b` steps with `a`, in lock-step.
    let mut lockstep = |a: &mut Simulation, _: &Rules| -> Result<Flow, SolverError> {
        b.step()?;
        if a.breaks.len() != b.breaks.len() || key(a) != key(&b) {
            // The runs have taken different breaks: from here on they are
            // different runs, and nothing more is compared.
            return Ok(Flow::Stop("different breaks".into()));
        }
        // Every step until the first break, then every `every` steps.
        if a.breaks.is_empty() || a.step.is_multiple_of(every) {
            let mut d = 0.0f64;
            for i in 0..a.model.nodes.len() {
                let (p, q) = (a.model.nodes.displacement(i), b.model.nodes.displacement(i));
                for c in 0..2 {
                    d = d.max((p[c] / l[0] - q[c] / l[1]).abs());
                }
            }
            if a.breaks.is_empty() {
                let (fa, fb) = (a.group_load(top).0[1], b.group_load(top).0[1]);
                du = du.max(d);
                dl = dl.max((fa - fb).abs() / f);
                for (sa, sb) in a.model.elements.stress.iter().zip(&b.model.elements.stress) {
                    for c in 0..3 {
                        ds = ds.max((sa[c] / e[0] - sb[c] / e[1]).abs());
                    }
                }
            } else {
                u_after = u_after.max(d);
            }
        }
        Ok(Flow::Continue)
    };
    if let Some(err) = drive(&mut a, &mut Rules::until(steps), &mut [&mut lockstep]).error {
        out.error = Some(err.to_string());
    }
    out.u_difference_after = u_after;
    out.steps = a.step;
    out.breaks = [a.breaks.len(), b.breaks.len()];
    let (ka, kb) = (key(&a), key(&b));
    out.same_breaks = ka == kb;
    out.first_mismatch = (0..ka.len().max(kb.len()))
        .find(|&i| ka.get(i) != kb.get(i))
        .map(|i| (i, ka.get(i).map(|k| k.0).unwrap_or(u64::MAX), kb.get(i).map(|k| k.0).unwrap_or(u64::MAX)));
    out.first_break = a.breaks.first().map(|k| k.step);
    out.u_difference = du;
    out.load_difference = dl;
    out.stress_difference = ds;
    out.seconds = start.elapsed().as_secs_f64();
    out
}

impl Units {
    pub fn passed(&self) -> bool {
        let tol = units_tol(self.steps);
        let fields = self.u_difference < tol && self.load_difference < tol && self.stress_difference < tol;
        let exact = self.same_topology && self.dt_difference < 1e-12;
        let first = self.first_break.is_some() && self.first_mismatch.is_none_or(|m| m.0 > 0);
        if self.alpha == 0.0 {
            self.error.is_none() && exact && first && fields
        } else {
            // Damped: only the first break must agree (module docs).
            self.error.is_none() && exact && first
        }
    }
}
