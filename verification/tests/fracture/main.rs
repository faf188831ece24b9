//! Fracture on the paper's specimens: the embedded scenes as they are
//! (loading rate, damping against each node's mean motion, the uniaxial
//! start) but for a coarser mesh, 4 mm (about 4,500 elements), so that
//! they run in seconds; the quasi-static check runs on the scene's own
//! 2.6 mm mesh.
//!
//! Checked, against the physics rather than the paper's step counts:
//! the load at wing onset is quasi-static (each of two halvings of the
//! platen speed moves it by less than 3%, and the two platens carry the
//! same load); the first
//! breaks are tensile and start at the flaw tips (wing cracks), none before
//! the onset load; the wings leave each tip at 70.5 +/- 15 degrees from the
//! flaw plane (the maximum tangential stress prediction for a closed
//! sliding flaw) and then, as long as the flaw, end within 15 degrees of
//! the loading axis; a frictionless flaw starts its wings at a lower load than the
//! paper's friction of 0.2; en echelon flaws grow wings first and link up
//! through the rock bridge later, mainly in tension.

mod beam;
mod griffith;

/// The JSON file at `path` from the verification crate's folder.
fn json(path: &str) -> serde_json::Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A run equal to its committed record `r` (a run of a study's JSON):
/// each `(key, value)` to 1e-9 relative, and the step count exactly.
fn same_as_committed(r: &serde_json::Value, steps: u64, keys: &[(&str, f64)], what: &str) {
    for &(key, got) in keys {
        let want = r[key].as_f64().unwrap_or_else(|| panic!("{what}: no `{key}` in the committed run"));
        assert!((got - want).abs() <= 1e-9 * want.abs(), "{what}: {key} {got} here, {want} committed");
    }
    assert_eq!(r["steps"].as_u64(), Some(steps), "{what}: steps");
}

use std::path::Path;

use fdem::Simulation;
use fdem::analysis::cracks::{CrackReport, analyse};
use fdem::drive::{Flow, Rules, drive};
use fdem::model::SpringState;
use fdem::run::build;
use fdem::scene::{Scene, builtin};

/// An embedded scene's text on the 4 mm mesh, with `edits` (exact text
/// replacements, each checked to apply).
fn coarse(name: &str, edits: &[(&str, &str)]) -> Scene {
    let mut text = builtin::text(name).unwrap().to_string();
    for (from, to) in [("element_size = 0.0026", "element_size = 0.004")].iter().chain(edits) {
        assert!(text.contains(from), "{name}: no `{from}` to replace");
        text = text.replacen(from, to, 1);
    }
    Scene::from_toml(&text, &format!("{name} (coarse)"), Path::new(".")).unwrap()
}

/// The single flaw with the flaw's friction coefficient set.
fn single(flaw_friction: f64, edits: &[(&str, &str)]) -> Scene {
    let friction = format!("\nfriction = 0.2\nflaw_friction = {flaw_friction}\n");
    let mut all = vec![("\nfriction = 0.2\n", friction.as_str())];
    all.extend_from_slice(edits);
    coarse("single-flaw", &all)
}

/// Step until `done` (checked every `every` steps) or `max` steps.
fn run_until(
    scene: &Scene,
    every: u64,
    max: u64,
    mut done: impl FnMut(&Simulation) -> bool + Send,
) -> (Simulation, CrackReport) {
    let (_, mut sim) = build(scene).unwrap();
    // `done` is asked before the first step and every `every` steps after.
    if !done(&sim) {
        let mut ask = |sim: &mut Simulation, _: &Rules| -> Result<Flow, fdem::SolverError> {
            Ok(if sim.step.is_multiple_of(every) && done(sim) { Flow::Stop("done".into()) } else { Flow::Continue })
        };
        drive(&mut sim, &mut Rules::until(max.next_multiple_of(every)), &mut [&mut ask]).into_result().unwrap();
    }
    let report = analyse(&sim.model, &sim.breaks);
    (sim, report)
}

/// Mean reference interface length, m.
fn mean_h(sim: &Simulation) -> f64 {
    let l = &sim.model.interfaces.length;
    l.iter().sum::<f64>() / l.len() as f64
}

#[test]
fn wings_start_in_tension_at_the_tips_at_the_mts_angle() {
    let (sim, report) = run_until(&single(0.2, &[]), 1, 60_000, |s| s.breaks.len() >= 14);
    let h = mean_h(&sim);
    let onset = report.onset.expect("a wing crack started");
    println!(
        "onset at step {} (platen load {:.1} N), {} breaks by step {}",
        onset.step,
        onset.platen_load,
        sim.breaks.len(),
        sim.step
    );
    assert!(sim.breaks.len() >= 14, "only {} breaks in {} steps", sim.breaks.len(), sim.step);
    // Nothing broke before the onset load was reached (so none at half of it).
    assert_eq!(sim.breaks[0].step, onset.step, "something broke before the wing onset");
    for b in &sim.breaks[..10] {
        let d = report
            .tips
            .iter()
            .map(|t| ((b.pos[0] - t.pos[0]).powi(2) + (b.pos[1] - t.pos[1]).powi(2)).sqrt())
            .fold(f64::INFINITY, f64::min);
        assert_eq!(b.mode, SpringState::Tension, "break at step {} is {:?}", b.step, b.mode);
        assert!(d < 3.0 * h, "break at step {} is {:.2} element sizes from the nearest tip", b.step, d / h);
    }
    assert_eq!(report.wings.len(), 2, "a wing at each tip: {:?}", report.wings);
    for w in &report.wings {
        println!("wing at tip {}: {:.1} degrees from the flaw plane at step {}", w.tip, w.angle, w.angle_step);
        assert!((w.angle - 70.5).abs() < 15.0, "wing at tip {} leaves at {:.1} degrees", w.tip, w.angle);
    }

    // Later cracking about the tips, as when the specimen goes on to fail
    // (here every bulk interface within two element sizes of a tip, broken
    // in tension a step later), joins the wing paths but leaves the
    // initiation angles as they were measured.
    let ifs = &sim.model.interfaces;
    let pos0 = &sim.model.nodes.pos0;
    let mut later = sim.breaks.clone();
    for i in (0..ifs.len()).filter(|&i| ifs.flaw[i] == u32::MAX) {
        let [p, q] = ifs.a[i].map(|n| pos0[n as usize]);
        let mid = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
        if report.tips.iter().any(|t| ((mid[0] - t.pos[0]).powi(2) + (mid[1] - t.pos[1]).powi(2)).sqrt() < 2.0 * h) {
            later.push(fdem::interface::Break { step: sim.step + 1, interface: i as u32, pos: p, ..sim.breaks[0] });
        }
    }
    let again = analyse(&sim.model, &later);
    assert_eq!(again.wings.len(), 2);
    for (w, v) in report.wings.iter().zip(&again.wings) {
        assert!(v.path_interfaces > w.path_interfaces, "tip {}: the later breaks did not join the wing", w.tip);
        assert_eq!((v.angle, v.angle_step), (w.angle, w.angle_step), "tip {}: the initiation angle moved", w.tip);
    }
}

/// The platen load at wing onset, and how far the bottom reaction then
/// differs from the top one (relative).
fn onset_load(scene: &Scene) -> (f64, f64, u64) {
    let (sim, report) = run_until(scene, 1, 60_000, |s| !s.breaks.is_empty());
    let onset = report.onset.expect("the first break is a wing onset");
    let group = |name: &str| sim.model.groups.iter().position(|g| g.name == name).unwrap();
    let (ft, fb) = (sim.group_load(group("top")).0[1], sim.group_load(group("bottom")).0[1]);
    (onset.platen_load, (ft + fb).abs() / ft.abs(), onset.step)
}

/// The single flaw as embedded, on its own mesh (2.6 mm, about 10,500
/// elements), at the scene's platen speed and at a half and a quarter of
/// it: each halving moves the wing-onset load by less than 3% (the
/// quasi-static check, and the reason the scenes damp against each node's mean
/// motion: against the uniaxial frame the same halvings moved it by 3.5
/// to 6.1% on this mesh, `docs/results.md` "The paper's cases"), and the two platens
/// carry the same load to 1%.
#[test]
fn onset_load_is_quasi_static() {
    let text = builtin::text("single-flaw").unwrap();
    let runs: Vec<(f64, f64, u64)> = ["vy = -1e-5", "vy = -5e-6", "vy = -2.5e-6"]
        .iter()
        .map(|&vy| {
            assert!(text.contains("vy = -1e-5"), "single-flaw: no `vy = -1e-5` to replace");
            let edited = text.replacen("vy = -1e-5", vy, 1);
            onset_load(&Scene::from_toml(&edited, "single-flaw", Path::new(".")).unwrap())
        })
        .collect();
    for (k, (load, gap, step)) in runs.iter().enumerate() {
        println!(
            "speed 1/{}: onset load {load:.2} N at step {step}; top and bottom reactions {:.2}% apart",
            1 << k,
            100.0 * gap
        );
        assert!(*gap < 0.01, "platens out of balance at speed 1/{}: {gap:.3}", 1 << k);
    }
    for pair in runs.windows(2) {
        let change = (pair[0].0 - pair[1].0).abs() / pair[1].0.abs();
        let loads: Vec<f64> = runs.iter().map(|r| r.0).collect();
        assert!(change < 0.03, "halving the rate moved the onset load by {:.2}%: {loads:.2?} N", 100.0 * change);
    }
}

#[test]
fn frictionless_flaw_starts_its_wings_at_a_lower_load() {
    let (with, _, _) = onset_load(&single(0.2, &[]));
    let (without, _, _) = onset_load(&single(0.0, &[]));
    println!("onset load: flaw friction 0.2 -> {with:.1} N, 0 -> {without:.1} N");
    assert!(without.abs() < with.abs(), "frictionless flaw: onset at {without:.1} N, not below {with:.1} N");
}

/// Grown until each wing is as long as the flaw (3 cm), the wings have
/// turned toward the loading axis (vertical): the far half of each ends
/// within 15 degrees of it. (At 40% of the flaw's length the far half of
/// a wing spans about one and a half 4 mm elements, too few to give it a
/// direction: one such wing read 112 degrees.)
#[test]
fn wings_turn_toward_the_loading_axis() {
    let reach = 0.03;
    let (sim, report) = run_until(&single(0.2, &[]), 2000, 120_000, |s| {
        let r = analyse(&s.model, &s.breaks);
        r.wings.len() == 2 && r.wings.iter().all(|w| w.length >= reach)
    });
    for w in &report.wings {
        println!(
            "step {}: wing at tip {} leaves at {:.1} deg from the flaw, {:.1} mm long over {} interfaces, ends at {:?} deg",
            sim.step,
            w.tip,
            w.angle,
            1e3 * w.length,
            w.path_interfaces,
            w.end_orientation
        );
    }
    assert_eq!(report.wings.len(), 2);
    for w in &report.wings {
        assert!(w.length >= reach, "wing at tip {} only {:.1} mm long by step {}", w.tip, 1e3 * w.length, sim.step);
        let end = w.end_orientation.expect("enough of a path to orient");
        assert!((end - 90.0).abs() < 15.0, "wing at tip {} ends at {end:.1} degrees from horizontal", w.tip);
    }
}

/// The en echelon scene, coarse like the single flaw: wing cracks
/// first, then the bridge between the inner tips breaks through, mainly in
/// tension, later.
#[test]
fn en_echelon_wings_then_tensile_coalescence() {
    let scene = coarse("en-echelon", &[]);
    let (sim, report) = run_until(&scene, 2000, 120_000, |s| analyse(&s.model, &s.breaks).coalescence.is_some());
    let onset = report.onset.expect("wing cracks");
    let c = report.coalescence.expect("the flaws linked up within 120,000 steps");
    println!(
        "en echelon: wing onset at step {}, coalescence at step {} ({}: {} tensile, {} shear on the link)",
        onset.step, c.step, c.mode, c.tension, c.shear
    );
    assert!(sim.breaks[0].mode == SpringState::Tension, "the first break is {:?}", sim.breaks[0].mode);
    assert!(c.step > onset.step, "coalescence at {} before wing onset at {}", c.step, onset.step);
    assert!(c.tension > c.shear, "the link is not mainly tensile: {} tension, {} shear", c.tension, c.shear);
}

/// The single flaw under the softening law on the mesh study's two finest
/// sizes, seven meshes each (`reports/mesh-softening-fine.json` and
/// `mesh-softening-fine-more.json`, 1.7 mm; `mesh-softening-finest.json`
/// and `mesh-softening-finest-more.json`, 1.4 mm; every run past its peak
/// to half of it): the mean load at which the first interface is fully
/// broken at a tip agrees within 5% between the two sizes, and the mean
/// peak load within 10%, the convergence a fracture energy should give.
/// Under the brittle law the onset on the same scene keeps falling as the
/// mesh is refined (`mesh-sensitivity.json` at 4.0 mm against
/// `mesh-fine.json` at 1.4 mm): by more than a quarter.
///
/// Measured: onset 239.6 and 235.0 N (-1.9%), peak 1034.5 and 1086.1 N
/// (+5.0%; the three first meshes of each size alone: 10.2%); one mesh
/// scatters the peak by 92 and 122 N (sd), so the difference of the means
/// has a standard error of about 5.6%. The brittle onset: 96.3 N at 4.0 mm,
/// 59.5 N at 1.4 mm (-38%).
#[test]
fn the_single_flaw_softening_loads_agree_on_the_finest_sizes() {
    let cases = |names: &[&str], nominal: f64| -> Vec<serde_json::Value> {
        let mut all = Vec::new();
        for name in names {
            let v = json(&format!("../reports/{name}.json"));
            for c in v["cases"].as_array().unwrap() {
                if (c["nominal_size"].as_f64().unwrap() - nominal).abs() < 1e-9 {
                    all.push(c.clone());
                }
            }
        }
        all
    };
    let mean = |cases: &[serde_json::Value], key: &str| {
        cases.iter().map(|c| c[key].as_f64().unwrap()).sum::<f64>() / cases.len() as f64
    };
    let softening = |names: &[&str], nominal: f64| {
        let c = cases(names, nominal);
        assert_eq!(c.len(), 7, "{names:?}: seven meshes of {nominal} m");
        for run in &c {
            assert!(run["half_peak_step"].as_u64().is_some(), "{names:?}: a run did not fall to half its peak: {run}");
        }
        (mean(&c, "onset_load"), mean(&c, "peak_load"))
    };
    let fine = softening(&["mesh-softening-fine", "mesh-softening-fine-more"], 0.0017);
    let finest = softening(&["mesh-softening-finest", "mesh-softening-finest-more"], 0.0014);
    let (onset, peak) = (finest.0 / fine.0 - 1.0, finest.1 / fine.1 - 1.0);
    println!(
        "softening: onset {:.1} N at 1.7 mm, {:.1} N at 1.4 mm ({:+.1}%); peak {:.1} and {:.1} N ({:+.1}%)",
        fine.0,
        finest.0,
        100.0 * onset,
        fine.1,
        finest.1,
        100.0 * peak
    );
    assert!(onset.abs() < 0.05, "onset {:.1} N at 1.7 mm, {:.1} N at 1.4 mm: {:+.1}%", fine.0, finest.0, 100.0 * onset);
    assert!(peak.abs() < 0.10, "peak {:.1} N at 1.7 mm, {:.1} N at 1.4 mm: {:+.1}%", fine.1, finest.1, 100.0 * peak);
    let (coarse, fine) = (cases(&["mesh-sensitivity"], 0.004), cases(&["mesh-fine"], 0.0014));
    assert_eq!((coarse.len(), fine.len()), (3, 3), "three brittle meshes a size");
    let fall = mean(&fine, "onset_load") / mean(&coarse, "onset_load") - 1.0;
    println!("brittle: onset {:+.1}% from 4.0 to 1.4 mm", 100.0 * fall);
    assert!(fall < -0.25, "the brittle onset moved by only {:+.1}% from 4.0 to 1.4 mm", 100.0 * fall);
}
