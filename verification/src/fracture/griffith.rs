//! Mode I growth against Griffith: a plate `W x H = 50 x 100 mm`,
//! `t = 0.1 m`, plane strain, with a central horizontal slit of half-length
//! `a` on `y = H/2`, pulled apart by its top edge (a frictionless platen,
//! `u_y` prescribed, `x` free) over a roller bottom edge.
//!
//! # The reference
//!
//! A crack in an infinite plate under remote tension `sigma` runs when its
//! energy release rate `K_I^2 / E'` reaches the fracture energy, at
//!
//! ```text
//! sigma_c = sqrt(E' G_I / (pi a)),      E' = E / (1 - nu^2) (plane strain)
//! ```
//!
//! (Griffith; Anderson, *Fracture Mechanics*, 3rd ed., 2005, eq. 2.22 with
//! `G = K^2 / E'`). In a strip of width `W` the stress intensity is raised
//! by Feddersen's width factor as refined by Tada,
//!
//! ```text
//! K_I = sigma sqrt(pi a) F(alpha),   alpha = 2a / W,
//! F(alpha) = (1 - 0.025 alpha^2 + 0.06 alpha^4) sqrt(sec(pi alpha / 2))
//! ```
//!
//! (Tada, Paris & Irwin, *The Stress Analysis of Cracks Handbook*, 3rd
//! ed., 2000, p. 2.2; 0.1% for any `alpha`), so the platen load at which the
//! crack runs is `P_c = sigma_c W t / F(alpha)`.
//!
//! # The mesh and the material
//!
//! The meshes are from `references/griffith_plate.py ... straight`: edge
//! `h` in a band of `+-8 h` about the crack's line, 4 mm away from it, and
//! the line meshed on from each tip to the plate's edge, so that a mode I
//! crack can run straight along element edges, as it does in the
//! continuum; its area is then the ligament's, `(W - 2a) t`. The material
//! is the single-flaw scene's rock (E = 20 GPa, nu = 0.25) with a tensile
//! strength of 1 MPa and `G_I = 0.0586 J/m^2`: the characteristic length
//! `l_ch = E' G_I / T^2` is 1.25 mm, a tenth of the shorter crack.
//!
//! # The loading
//!
//! The platen moves at the same speed on every level (`SPEED`, in the
//! density-scaled time), the body starting on the uniaxial motion, and
//! local damping measures each node's motion against its mean over the
//! same time on every level (`MEAN_WINDOW`): the time step halves with
//! `h`, so a fixed travel per step or a fixed number of steps would load
//! or damp the finer levels faster in time.

use std::path::Path;

use fdem::scene::Scene;

use super::{Law, Outcome};

/// Plate width, height and thickness, m.
pub const W: f64 = 0.05;
pub const H: f64 = 0.1;
pub const THICKNESS: f64 = 0.1;
/// Young's modulus (Pa) and Poisson's ratio; plane strain.
pub const E: f64 = 20e9;
pub const NU: f64 = 0.25;
/// Tensile strength and cohesion, Pa.
pub const TENSILE: f64 = 1e6;
pub const COHESION: f64 = 5e6;
/// Mode I and mode II fracture energies of the softening law, J/m^2
/// (`G_II` 25 times `G_I`: the cracks here open in mode I).
pub const G_I: f64 = 0.0586;
pub const G_II: f64 = 1.465;
/// The platen's speed, m/s of density-scaled time.
pub const SPEED: f64 = 4.36e-5;
/// The time local damping averages each node's motion over, s.
pub const MEAN_WINDOW: f64 = 2.44e-4;
/// The scene's density scale.
pub const DENSITY_SCALE: f64 = 2500.0;
/// Stop when the load has fallen below this fraction of its peak: the
/// plate is then split.
pub const STOP_BELOW_PEAK: f64 = 0.02;

/// The plane-strain modulus `E'`, Pa.
pub fn plane_modulus() -> f64 {
    E / (1.0 - NU * NU)
}

/// `l_ch = E' G_I / T^2`, m.
pub fn characteristic_length() -> f64 {
    plane_modulus() * G_I / (TENSILE * TENSILE)
}

/// Tada's width factor `F(2a / W)`.
pub fn width_factor(a: f64) -> f64 {
    let x = 2.0 * a / W;
    (1.0 - 0.025 * x * x + 0.06 * x.powi(4)) * (1.0 / (std::f64::consts::FRAC_PI_2 * x).cos()).sqrt()
}

/// The remote stress at which the crack runs in an infinite plate,
/// `sqrt(E' G_I / (pi a))`, Pa.
pub fn griffith_stress(a: f64) -> f64 {
    (plane_modulus() * G_I / (std::f64::consts::PI * a)).sqrt()
}

/// The platen load at which the crack runs in the strip, `sigma_c W t / F`, N.
pub fn critical_load(a: f64) -> f64 {
    griffith_stress(a) * W * THICKNESS / width_factor(a)
}

/// The committed cohesive-crack solution (`references/griffith_cohesive.py`).
const COHESIVE: &str = include_str!("../../data/griffith-cohesive.json");

/// The peak platen load (N) of the same plate with a continuum crack whose
/// tips carry a linear-softening cohesive zone of strength [`TENSILE`] and
/// energy [`G_I`] (the softening law's own shape), solved by scikit-fem on
/// its finest level (`references/griffith_cohesive.py`, a Petersson
/// fictitious crack with the zone's tip as the control); `None` for a
/// crack length it was not solved for.
///
/// This is the continuum problem the softening law discretises, and so
/// the load it should converge to under refinement. It
/// lies below [`critical_load`]: a cohesive crack approaches Griffith
/// only as `l_ch / a -> 0`: at the suite's `l_ch = a / 10` and `a / 14`
/// it runs 3.6% and 4.6% below it (724.5 and 483.2 N).
pub fn cohesive_load(a: f64) -> Option<f64> {
    let v: serde_json::Value = serde_json::from_str(COHESIVE).expect("the committed cohesive solution is JSON");
    v["results"].as_array()?.iter().find(|r| r["a"].as_f64().is_some_and(|x| (x - a).abs() < 1e-9))?["P_peak"].as_f64()
}

/// Whether an interface with these reference end points lies on the
/// crack's line.
pub fn on_crack_line(p: [f64; 2], q: [f64; 2]) -> bool {
    (p[1] - H / 2.0).abs() < 1e-9 && (q[1] - H / 2.0).abs() < 1e-9
}

/// The ligament's area, `(W - 2a) t`, m^2: the crack area once the plate
/// is split along its line.
pub fn ligament_area(a: f64) -> f64 {
    (W - 2.0 * a) * THICKNESS
}

/// The scene of the plate meshed in `mesh` (a `griffith_plate.py` mesh),
/// with local damping's mean over `mean_steps` steps.
pub fn scene_text(mesh: &Path, law: Law, speed: f64, mean_steps: u64, steps: u64) -> String {
    format!(
        "name = \"griffith\"\n\
         description = \"Plate with a central crack under tension, {law} law\"\n\
         [gmsh]\nfile = {mesh:?}\n\
         [material]\nyoungs_modulus = {E:e}\npoisson_ratio = {NU}\ndensity = 2700.0\nthickness = {THICKNESS}\n\
         plane = \"strain\"\n\
         [interface]\nnormal_stiffness = {{ times_e = 100 }}\nshear_stiffness = {{ times_e = 100 }}\n\
         tensile_strength = {TENSILE:e}\ncohesion = {COHESION:e}\nfriction = 0.6\n{law_lines}\
         [[boundary]]\nedge = \"bottom\"\nkind = \"roller\"\nfix = \"y\"\n\
         [[boundary]]\nedge = \"top\"\nkind = \"velocity\"\nvy = {speed:e}\n\
         [damping]\nalpha = 0.8\nmean_steps = {mean_steps}\n\
         [time]\nsteps = {steps}\nstop_below_peak = {STOP_BELOW_PEAK}\nsafety = 0.9\n\
         density_scale = {DENSITY_SCALE}\nmass = \"nodal\"\ninitial_velocity = \"uniaxial\"\n\
         [output]\nevery = {steps}\nhistory_every = 100\n",
        mesh = mesh.display().to_string(),
        law = law.name(),
        law_lines = law.toml(),
    )
}

/// The plate in `mesh` under `law` with the platen at [`SPEED`].
pub fn run(mesh: &Path, a: f64, law: Law) -> Result<Outcome, String> {
    run_at(mesh, a, law, SPEED)
}

/// The plate in `mesh` under `law` with the platen at `speed` (m/s):
/// built once to read its time step, then run with the mean over
/// [`MEAN_WINDOW`] and a cap of 20 times the steps the platen needs to
/// reach the critical load's elastic travel.
pub fn run_at(mesh: &Path, a: f64, law: Law, speed: f64) -> Result<Outcome, String> {
    run_with_window(mesh, a, law, speed, MEAN_WINDOW)
}

/// [`run_at`] with the damping's mean motion taken over `window` seconds
/// instead of [`MEAN_WINDOW`] (a check of what the window does to the
/// peak: `examples/griffith_window.rs`).
pub fn run_with_window(mesh: &Path, a: f64, law: Law, speed: f64, window: f64) -> Result<Outcome, String> {
    let probe = Scene::from_toml(&scene_text(mesh, law, speed, 1000, 1), "griffith (probe)", Path::new("."))
        .map_err(|e| e.to_string())?;
    let (_, sim) = fdem::run::build(&probe).map_err(|e| e.to_string())?;
    let dt = sim.params().step.dt;
    let mean_steps = (window / dt).round().max(1.0) as u64;
    let travel = critical_load(a) / (W * THICKNESS) * H / plane_modulus();
    let steps = (20.0 * travel / (speed * dt)).ceil() as u64;
    let text = scene_text(mesh, law, speed, mean_steps, steps);
    let scene = Scene::from_toml(&text, &format!("griffith ({})", mesh.display()), Path::new("."))
        .map_err(|e| e.to_string())?;
    super::run(&scene, on_crack_line)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_load_is_griffith_with_tada_width_factor() {
        // F(0) = 1; F(0.5) = 0.9975 sqrt(sec(pi/4)) = 1.18623,
        // F(0.7) = 1.00215 sqrt(sec(0.35 pi)) = 1.48735, by hand.
        assert!((width_factor(1e-9) - 1.0).abs() < 1e-12);
        assert!((width_factor(0.0125) - 1.18623).abs() < 1e-5, "{}", width_factor(0.0125));
        assert!((width_factor(0.0175) - 1.48735).abs() < 1e-5, "{}", width_factor(0.0175));
        // E' = 21.33 GPa; l_ch = 1.25 mm; sigma_c(12.5 mm) = 0.17842 MPa.
        assert!((characteristic_length() - 1.25e-3).abs() < 1e-6);
        assert!((griffith_stress(0.0125) - 0.17842e6).abs() < 5.0, "{}", griffith_stress(0.0125));
        assert!((critical_load(0.0125) - 752.05).abs() < 0.01, "{}", critical_load(0.0125));
    }
}
