//! A notched concrete beam in three-point bending against a published
//! experiment: the beam of depth `D = 50 mm` of Grégoire, Rojas-Solano &
//! Pijaudier-Cabot, *Failure and size effect for notched and unnotched
//! concrete beams*, Int. J. Numer. Anal. Meth. Geomech. 37 (2013) 1434.
//!
//! # The geometry and the material
//!
//! `L x D = 175 x 50 mm`, 50 mm thick, on a pin and a roller 125 mm apart, loaded at
//! mid-span, with a central notch of depth `D / 2` from the bottom edge
//! (here a slit). The concrete: `E = 37 GPa`, `nu = 0.21`, density
//! 2346 kg/m^3, tensile strength 3.9 MPa, fracture energy
//! `G_F = 143.2 J/m^2`, the values the pypd peridynamics code's model of
//! this beam uses beside the experiment's load against crack-mouth
//! opening (CMOD), whose envelope over the tests it distributes
//! (`verification/data/beam-gregoire-2013.csv`). Its characteristic length
//! `E G_F / f_t^2 = 348 mm` is seven times the beam's depth: the process
//! zone spans the whole ligament before the peak, so the peak load is a
//! matter of the softening law and of the ligament's resolution. The
//! source gives no shear strength; the cohesion (10 MPa, friction 0.6) is
//! set so that nothing breaks in shear away from the ligament, and
//! `G_II = 10 G_F` (the crack opens in mode I). Plane stress.
//!
//! # The mesh and the loading
//!
//! The meshes are from `references/notched_beam.py`: edge `h` in a band of
//! `+-8 h` about the ligament, which is meshed on (so the crack can run
//! straight up from the notch), 2.5 mm away from it. The beam rests on a
//! pin at the left support's middle and a roller at the right one's (a
//! node of the mesh each, so that the beam turns freely about them, as
//! on the experiment's rollers), and is loaded through a 5 mm strip
//! moving down at [`SPEED`]. The interfaces within 10 mm of the supports,
//! and of the strip off the ligament's line, are unbreakable
//! ([`zones`]). Nodal masses make the
//! run's time fictitious; the beam starts on the elastic motion for its
//! speed (the static field under a small load, relaxed with kinetic
//! damping, scaled to the strip's speed), so that no loading wave
//! travels, and local damping measures each node's motion against its
//! mean over [`MEAN_WINDOW`]. Each run goes on until the load has fallen
//! below [`STOP_BELOW_PEAK`] of its peak.

use std::path::Path;

use fdem::drive::{Rules, Stop, drive_bare};
use fdem::scene::Scene;

use super::{Gauge, Law, Outcome};

/// Length, depth, span, thickness and notch depth, m.
pub const L: f64 = 0.175;
pub const D: f64 = 0.05;
pub const SPAN: f64 = 0.125;
pub const THICKNESS: f64 = 0.05;
pub const NOTCH: f64 = 0.025;
/// Half the width of the loading strip (and of the supports' edge groups
/// in the mesh, which the scene leaves unused), m.
pub const STRIP_HALF: f64 = 0.0025;
/// Young's modulus (Pa), Poisson's ratio, density (kg/m^3); plane stress.
pub const E: f64 = 37e9;
pub const NU: f64 = 0.21;
pub const DENSITY: f64 = 2346.0;
/// Tensile strength, cohesion (Pa) and friction coefficient.
pub const TENSILE: f64 = 3.9e6;
pub const COHESION: f64 = 10e6;
pub const FRICTION: f64 = 0.6;
/// Mode I and mode II fracture energies of the softening law, J/m^2.
pub const G_I: f64 = 143.2;
pub const G_II: f64 = 1432.0;
/// The loading strip's speed, m/s of the run's (fictitious) time.
pub const SPEED: f64 = 0.02;
/// The time local damping averages each node's motion over, s: short
/// enough that the damping does not carry load as the process zone opens
/// (`docs/results.md`), and still 78 steps on the 4 mm level and more on
/// the finer ones (148 at 2 mm), far longer than an element's own period
/// of a few steps.
pub const MEAN_WINDOW: f64 = 1.25e-6;
/// Stop when the load has fallen below this fraction of its peak.
pub const STOP_BELOW_PEAK: f64 = 0.5;
/// The experiment's peak load, N: the lowest and the highest of the
/// envelope over the tests.
pub const PUBLISHED_PEAK: [f64; 2] = [932.8, 1113.9];
/// The unbalanced-force ratio the static field is relaxed to: the pins'
/// concentrated reactions leave its max norm a floor of about 1.5e-6
/// (measured on the 4 mm mesh), so 1e-6 is never reached.
pub const STATIC_RATIO: f64 = 1e-5;
/// The load of the static field the run starts from, N: well below any
/// spring's strength away from the notch's tip.
pub const START_LOAD: f64 = 100.0;

/// Half the width and the height of the elastic zone about each support
/// and the strip, m.
pub const ZONE_HALF: f64 = 0.01;
pub const ZONE_HEIGHT: f64 = 0.01;

/// The unbreakable zones (`interface.unbreakable`), boxes
/// `[x_min, y_min, x_max, y_max]` in m: [`ZONE_HALF`] either side of each
/// support and [`ZONE_HEIGHT`] up from the bottom edge, and the same
/// under the loading strip on either side of the ligament's line, which
/// stays free to break. They stand for the bearing plates: without them
/// the springs next to the pins' concentrated reactions, and at the
/// strip's edges, would soften and take a share of the fracture energy
/// that belongs to no crack.
pub fn zones() -> [[f64; 4]; 4] {
    let (xl, xr, xc) = ((L - SPAN) / 2.0, (L + SPAN) / 2.0, L / 2.0);
    let off = 1e-6;
    [
        [xl - ZONE_HALF, 0.0, xl + ZONE_HALF, ZONE_HEIGHT],
        [xr - ZONE_HALF, 0.0, xr + ZONE_HALF, ZONE_HEIGHT],
        [xc - ZONE_HALF, D - ZONE_HEIGHT, xc - off, D],
        [xc + off, D - ZONE_HEIGHT, xc + ZONE_HALF, D],
    ]
}

/// `l_ch = E G_I / T^2` (plane stress), m.
pub fn characteristic_length() -> f64 {
    E * G_I / (TENSILE * TENSILE)
}

/// The crack mouth: the notch's end on the bottom edge.
pub fn mouth() -> [f64; 2] {
    [L / 2.0, 0.0]
}

/// Whether an interface with these reference end points lies on the
/// ligament, above the notch at mid-span.
pub fn on_ligament(p: [f64; 2], q: [f64; 2]) -> bool {
    let x = L / 2.0;
    (p[0] - x).abs() < 1e-9 && (q[0] - x).abs() < 1e-9 && p[1].min(q[1]) >= NOTCH - 1e-9
}

/// The ligament's area, `(D - notch) t`, m^2.
pub fn ligament_area() -> f64 {
    (D - NOTCH) * THICKNESS
}

/// The experiment's load against CMOD, `[CMOD m, lowest N, highest N]`,
/// from `verification/data/beam-gregoire-2013.csv`.
pub fn published_curve() -> Result<Vec<[f64; 3]>, String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/beam-gregoire-2013.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut rows = Vec::new();
    for (k, line) in text.lines().enumerate().filter(|(_, l)| !l.starts_with('#')).skip(1) {
        let v: Vec<f64> = line
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{} line {}: {e}", path.display(), k + 1))?;
        if v.len() != 3 {
            return Err(format!("{} line {}: {} columns, not 3", path.display(), k + 1, v.len()));
        }
        rows.push([v[0] * 1e-3, v[1], v[2]]);
    }
    Ok(rows)
}

/// The scene of the beam in `mesh` (a `notched_beam.py` mesh): the strip
/// at `speed`, or, with `static_load`, a traction of that total (N) on it
/// relaxed by kinetic damping.
pub fn scene_text(mesh: &Path, law: Law, speed: f64, steps: u64, static_load: Option<f64>) -> String {
    let (load, damping, stop) = match static_load {
        Some(p) => (
            format!("kind = \"traction\"\nty = {:e}\n", -p / (2.0 * STRIP_HALF * THICKNESS)),
            "kind = \"kinetic\"\n".to_string(),
            String::new(),
        ),
        None => (
            format!("kind = \"velocity\"\nvy = {:e}\n", -speed),
            "alpha = 0.8\n".to_string(),
            format!("stop_below_peak = {STOP_BELOW_PEAK}\n"),
        ),
    };
    format!(
        "name = \"notched-beam\"\n\
         description = \"Half-notched beam in three-point bending, {law} law\"\n\
         [gmsh]\nfile = {mesh:?}\n\
         [material]\nyoungs_modulus = {E:e}\npoisson_ratio = {NU}\ndensity = {DENSITY}\nthickness = {THICKNESS}\n\
         plane = \"stress\"\n\
         [interface]\nnormal_stiffness = {{ times_e = 100 }}\nshear_stiffness = {{ times_e = 100 }}\n\
         tensile_strength = {TENSILE:e}\ncohesion = {COHESION:e}\nfriction = {FRICTION}\n{law_lines}\
         unbreakable = {zones:?}\n\
         [[boundary]]\npoint = [{xl:e}, 0.0]\nkind = \"fixed\"\n\
         [[boundary]]\npoint = [{xr:e}, 0.0]\nkind = \"roller\"\nfix = \"y\"\n\
         [[boundary]]\nedge = \"load\"\n{load}\
         [damping]\n{damping}\
         [time]\nsteps = {steps}\n{stop}safety = 0.9\nmass = \"nodal\"\n\
         [output]\nevery = {steps}\nhistory_every = 100\n",
        mesh = mesh.display().to_string(),
        law = law.name(),
        law_lines = law.toml(),
        zones = zones(),
        xl = (L - SPAN) / 2.0,
        xr = (L + SPAN) / 2.0,
    )
}

/// The static displacement of every node under [`START_LOAD`] on the
/// strip (springs unbreakable), relaxed to the unbalanced-force ratio
/// [`STATIC_RATIO`], and the strip's mean deflection under it, m.
pub fn elastic_field(mesh: &Path, law: Law) -> Result<(Vec<[f64; 2]>, f64), String> {
    let text = scene_text(mesh, law, SPEED, 5_000_000, Some(START_LOAD));
    let scene = Scene::from_toml(&text, &format!("notched beam, static ({})", mesh.display()), Path::new("."))
        .map_err(|e| e.to_string())?;
    let (_, mut sim) = fdem::run::build(&scene).map_err(|e| e.to_string())?;
    sim.set_fracture(false);
    let mut rules = Rules::until(scene.time.steps).converged(STATIC_RATIO, 100);
    let stop = drive_bare(&mut sim, &mut rules).into_result().map_err(|e| e.to_string())?;
    if stop != Stop::Converged {
        return Err(format!("{}: the static field did not converge in {} steps", scene.origin, sim.step));
    }
    let n = &sim.model.nodes;
    let u: Vec<[f64; 2]> = (0..n.len()).map(|i| n.displacement(i)).collect();
    let strip = sim.model.groups.iter().find(|g| g.name == "load").ok_or("no group `load`")?;
    let deflection = strip.nodes.iter().map(|&i| u[i as usize][1]).sum::<f64>() / strip.nodes.len() as f64;
    Ok((u, deflection))
}

/// The beam in `mesh` under `law` with the strip at [`SPEED`].
pub fn run(mesh: &Path, law: Law) -> Result<Outcome, String> {
    run_at(mesh, law, SPEED)
}

/// The beam in `mesh` under `law` with the strip at `speed` (m/s),
/// started on the elastic motion, with a cap of 40 times the steps the
/// strip needs to reach the elastic deflection of the experiment's
/// highest peak.
pub fn run_at(mesh: &Path, law: Law, speed: f64) -> Result<Outcome, String> {
    run_until(mesh, law, speed, STOP_BELOW_PEAK)
}

/// [`run_at`], stopping once the load has fallen below `stop` of its peak
/// (a peak-only run, such as a loading-rate check, stops sooner than the
/// study's [`STOP_BELOW_PEAK`]).
pub fn run_until(mesh: &Path, law: Law, speed: f64, stop: f64) -> Result<Outcome, String> {
    run_with(mesh, law, speed, MEAN_WINDOW, stop)
}

/// [`run_until`] with local damping against each node's mean motion over
/// `window` seconds.
pub fn run_with(mesh: &Path, law: Law, speed: f64, window: f64, stop: f64) -> Result<Outcome, String> {
    if !(stop > 0.0 && stop < 1.0) {
        return Err(format!("notched beam: a stop below the peak of {stop} is not between 0 and 1"));
    }
    let (u, deflection) = elastic_field(mesh, law)?;
    let text = scene_text(mesh, law, speed, 1, None);
    let mut scene = Scene::from_toml(&text, &format!("notched beam ({})", mesh.display()), Path::new("."))
        .map_err(|e| e.to_string())?;
    scene.time.stop_below_peak = Some(stop);
    let (_, mut sim) = fdem::run::build(&scene).map_err(|e| e.to_string())?;
    let dt = sim.params().step.dt;
    let travel = (deflection * PUBLISHED_PEAK[1] / START_LOAD).abs();
    scene.time.steps = (40.0 * travel / (speed * dt)).ceil() as u64;
    start_on_elastic_motion(&mut sim, &u, deflection, speed);
    sim.damp_against_mean_motion((window / dt).round().max(1.0));
    let gauge = Gauge::across(&sim, mouth());
    super::run_built(&scene, sim, on_ligament, Some(&gauge))
}

/// Every free component of `sim` set moving as the static field `u`
/// (from [`elastic_field`], with the strip's mean `deflection`) does, at
/// the rate that takes the strip down at `speed` (m/s).
pub fn start_on_elastic_motion(sim: &mut fdem::Simulation, u: &[[f64; 2]], deflection: f64, speed: f64) {
    let rate = -speed / deflection;
    let n = &mut sim.model.nodes;
    for ((v, ui), &fixed) in n.vel.iter_mut().zip(u).zip(&n.fixed) {
        for c in 0..2 {
            if fixed & (1 << c) == 0 {
                v[c] = rate * ui[c];
            }
        }
    }
}
