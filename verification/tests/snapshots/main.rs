//! Snapshot tests of crack paths: a refactor that moves a crack,
//! or changes when one starts, fails here and has to be accepted on purpose
//! (`cargo insta review`, or `INSTA_UPDATE=always` and a look at the diff).
//!
//! What is run: the paper's two embedded scenes and variants of them, each
//! edited in its TOML text (every edit checked to apply):
//!
//! * the mesh coarsened from 2.6 mm to 4 mm (about 4,500 elements instead
//!   of 10,500), and
//! * the platen speed multiplied by 8 (`vy` 1e-5 -> 8e-5 m/s; both platens
//!   of the en echelon pair),
//!
//! then stepped a fixed number of steps: [`single_flaw::STEPS`] (8,000)
//! for the single flaws (the wings have grown a few elements) and
//! [`en_echelon::STEPS`] (5,500) for the en echelon pairs (past
//! coalescence). Nothing else changes. That keeps the whole target well
//! under a minute at the test profile (25-40 s measured on two cores
//! shared with other builds, 28-40 CPU-seconds). The faster loading is
//! no longer quite quasi-static; it does not need to be: these tests catch
//! change, the physics is checked at the scenes' own speed in
//! `verification/tests/fracture`.
//!
//! Each test first asserts what must hold whatever the snapshot says (the
//! first break is a tensile wing onset at a flaw tip; the en echelon flaws
//! link up after it), then snapshots only discrete or rounded data, as
//! text: the wing-onset step and tip, the coalescence step and the modes
//! on the linking path, the count of spring breaks by mode, the wings (angle
//! to the degree, length to 0.1 mm), and every crack as its sorted broken
//! interface ids with the step and mode of their first break and the
//! interface's reference midpoint in mm to 0.1 mm. All of it is
//! bit-for-bit reproducible (the solver is deterministic on any number of
//! threads), so any difference is a real change.

mod en_echelon;
mod single_flaw;

use std::fmt::Write;
use std::path::Path;

use fdem::Simulation;
use fdem::analysis::cracks::{CrackReport, analyse};
use fdem::model::SpringState;
use fdem::run::build;
use fdem::scene::{Scene, builtin};

/// Element size of every snapshot run, m (the scenes': 2.6 mm).
const ELEMENT_SIZE: &str = "0.004";

/// Platen speed of every snapshot run, m/s (the scenes': 1e-5).
const PLATEN_SPEED: &str = "8e-5";

/// An embedded scene on the snapshot mesh and speed, with `edits` (exact
/// text replacements, each checked to apply once).
fn scene(name: &str, edits: &[(String, String)]) -> Scene {
    let mut text = builtin::text(name).unwrap().to_string();
    let common = [
        ("element_size = 0.0026".to_string(), format!("element_size = {ELEMENT_SIZE}")),
        ("vy = -1e-5".to_string(), format!("vy = -{PLATEN_SPEED}")),
    ];
    let mut all: Vec<(String, String)> = common.to_vec();
    if name == "en-echelon" {
        all.push(("vy = 1e-5".to_string(), format!("vy = {PLATEN_SPEED}")));
    }
    all.extend_from_slice(edits);
    for (from, to) in &all {
        assert_eq!(text.matches(from.as_str()).count(), 1, "{name}: `{from}` is not in the scene exactly once");
        text = text.replacen(from.as_str(), to, 1);
    }
    Scene::from_toml(&text, &format!("{name} (snapshot)"), Path::new(".")).unwrap()
}

/// Build `scene` and take `steps` steps; the crack report at the end.
fn run(scene: &Scene, steps: u64) -> (Simulation, CrackReport) {
    let (_, mut sim) = build(scene).unwrap();
    fdem::drive::drive_bare(&mut sim, &mut fdem::drive::Rules::until(steps)).into_result().unwrap();
    let report = analyse(&sim.model, &sim.breaks);
    (sim, report)
}

/// Millimetres to 0.1 mm.
fn mm(x: f64) -> String {
    format!("{:.1}", 1e3 * x)
}

/// Reference midpoint of interface `i` (its side a), m.
fn midpoint(sim: &Simulation, i: u32) -> [f64; 2] {
    let [p, q] = sim.model.interfaces.a[i as usize].map(|n| sim.model.nodes.pos0[n as usize]);
    [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])]
}

/// Spring breaks (each interface has two end springs) by mode.
fn breaks_by_mode(sim: &Simulation) -> (usize, usize) {
    let count = |mode| sim.breaks.iter().filter(|b| b.mode == mode).count();
    (count(SpringState::Tension), count(SpringState::Shear))
}

/// Checks every snapshot run must pass: the first break is a tensile wing
/// onset at a flaw tip and nothing broke before it; the break counts add
/// up; every broken bulk interface is in exactly one crack, listed in
/// ascending id order, and the crack the onset started touches a flaw.
fn assert_common(label: &str, sim: &Simulation, report: &CrackReport) {
    let onset = report.onset.unwrap_or_else(|| panic!("{label}: no wing onset in {} steps", sim.step));
    let first = sim.breaks.first().expect("breaks");
    assert_eq!(first.mode, SpringState::Tension, "{label}: the first break is {:?}", first.mode);
    assert_eq!(first.step, onset.step, "{label}: something broke before the wing onset");
    assert!(onset.step > 0 && onset.step < sim.step, "{label}: onset at step {}", onset.step);
    let (tension, shear) = breaks_by_mode(sim);
    assert_eq!(tension + shear, sim.breaks.len(), "{label}: breaks that are neither tensile nor shear");
    assert!(tension > shear, "{label}: {tension} tensile breaks, {shear} shear");
    let mut broken: Vec<u32> = sim.breaks.iter().map(|b| b.interface).collect();
    broken.sort_unstable();
    broken.dedup();
    let mut listed: Vec<u32> = report.cracks.iter().flat_map(|c| c.interfaces.iter().map(|x| x.0)).collect();
    assert!(report.cracks.iter().all(|c| c.interfaces.is_sorted_by_key(|x| x.0)), "{label}: a crack is not sorted");
    listed.sort_unstable();
    assert_eq!(listed, broken, "{label}: the cracks do not hold each broken interface once");
    let start = report.cracks.iter().find(|c| c.interfaces.iter().any(|x| x.0 == first.interface)).unwrap();
    assert!(!start.flaws.is_empty(), "{label}: the onset crack touches no flaw");
}

/// The snapshot text of a run: discrete or rounded data only.
fn render(title: &str, sim: &Simulation, report: &CrackReport) -> String {
    let mut s = String::new();
    let w = &mut s;
    writeln!(w, "{title}").unwrap();
    writeln!(
        w,
        "mesh: {} elements, {} interfaces; {} steps",
        sim.model.elements.len(),
        sim.model.interfaces.len(),
        sim.step
    )
    .unwrap();
    match &report.onset {
        Some(o) => {
            let tip = &report.tips[o.tip];
            writeln!(
                w,
                "wing onset: step {}, tip {} of flaw {} at ({}, {}) mm",
                o.step,
                o.tip,
                tip.flaw,
                mm(tip.pos[0]),
                mm(tip.pos[1])
            )
            .unwrap();
        }
        None => writeln!(w, "wing onset: none").unwrap(),
    }
    match &report.coalescence {
        Some(c) => writeln!(
            w,
            "coalescence: step {}, flaws {:?}, {} on the linking path ({} tension, {} shear)",
            c.step, c.flaws, c.mode, c.tension, c.shear
        )
        .unwrap(),
        None => writeln!(w, "coalescence: none").unwrap(),
    }
    let (tension, shear) = breaks_by_mode(sim);
    writeln!(w, "spring breaks: {} ({tension} tension, {shear} shear)", sim.breaks.len()).unwrap();
    for wing in &report.wings {
        writeln!(
            w,
            "wing at tip {}: {:.0} degrees from the flaw plane, {} path interfaces, {} mm long",
            wing.tip,
            wing.angle,
            wing.path_interfaces,
            mm(wing.length)
        )
        .unwrap();
    }
    writeln!(w, "cracks (interface id, step of its first break, mode, reference midpoint in mm):").unwrap();
    for (k, crack) in report.cracks.iter().enumerate() {
        let n = crack.interfaces.len();
        writeln!(w, "crack {k}: flaws {:?}, {n} interfaces", crack.flaws).unwrap();
        for &(id, step, mode) in &crack.interfaces {
            let p = midpoint(sim, id);
            writeln!(w, "  {id:>6} {step:>6} {:<7} ({}, {})", format!("{mode:?}"), mm(p[0]), mm(p[1])).unwrap();
        }
    }
    s
}
