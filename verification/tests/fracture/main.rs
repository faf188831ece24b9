//! Fracture on the paper's specimens (the embedded scenes, as they are but
//! for a coarser mesh: 4 mm, about 4,500 elements), so that they run in
//! seconds.
//!
//! Checked: the first breaks are tensile and start at the flaw tips (wing
//! cracks); the wings leave each tip at 70.5 +/- 15 degrees from the flaw
//! plane (the maximum tangential stress prediction for a closed sliding
//! flaw); a frictionless flaw starts its wings earlier (at a smaller platen
//! travel) than the paper's friction of 0.2.
//!
//! Not yet checked here (the fracture issue is open): the loading is not
//! quasi-static at this rate (the bottom reaction lags the top one), so
//! the onset *load* is not a material figure yet, and the later turn of the
//! wings toward the loading axis is not measured.

use std::path::Path;

use fdem::Simulation;
use fdem::analysis::cracks::{CrackReport, analyse};
use fdem::model::SpringState;
use fdem::run::build;
use fdem::scene::{Scene, builtin};

/// An embedded scene's text with the 4 mm mesh.
fn coarse(name: &str) -> String {
    let text = builtin::text(name).unwrap();
    assert!(text.contains("element_size = 0.0026"), "{name}: mesh size key changed");
    text.replace("element_size = 0.0026", "element_size = 0.004")
}

fn scene(flaw_friction: f64) -> Scene {
    let text = coarse("single-flaw");
    assert!(text.contains("\nfriction = 0.2\n"));
    let text = text.replace("\nfriction = 0.2\n", &format!("\nfriction = 0.2\nflaw_friction = {flaw_friction}\n"));
    Scene::from_toml(&text, "single-flaw (coarse)", Path::new(".")).unwrap()
}

/// Step until `wanted` bulk springs have broken (or 40,000 steps).
fn run_until_breaks(flaw_friction: f64, wanted: usize) -> (Simulation, CrackReport) {
    let (_, mut sim) = build(&scene(flaw_friction)).unwrap();
    while sim.breaks.len() < wanted && sim.step < 40_000 {
        sim.step().unwrap();
    }
    let report = analyse(&sim.model, &sim.breaks);
    (sim, report)
}

#[test]
fn wings_start_in_tension_at_the_tips_at_the_mts_angle() {
    let (sim, report) = run_until_breaks(0.2, 14);
    let h = sim.model.interfaces.length.iter().sum::<f64>() / sim.model.interfaces.len() as f64;
    let onset = report.onset.expect("a wing crack started");
    println!(
        "onset at step {} (platen load {:.1} N), {} breaks by step {}",
        onset.step,
        onset.platen_load,
        sim.breaks.len(),
        sim.step
    );
    assert!(sim.breaks.len() >= 14, "only {} breaks in {} steps", sim.breaks.len(), sim.step);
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
        println!("wing at tip {}: {:.1} degrees from the flaw plane", w.tip, w.angle);
        assert!((w.angle - 70.5).abs() < 15.0, "wing at tip {} leaves at {:.1} degrees", w.tip, w.angle);
    }
}

#[test]
fn frictionless_flaw_starts_its_wings_earlier() {
    let (with, r_with) = run_until_breaks(0.2, 1);
    let (without, r_without) = run_until_breaks(0.0, 1);
    let (a, b) = (r_with.onset.unwrap(), r_without.onset.unwrap());
    println!(
        "onset step: friction 0.2 -> {} ({:.1} N), friction 0 -> {} ({:.1} N)",
        a.step, a.platen_load, b.step, b.platen_load
    );
    assert!(b.step < a.step, "frictionless flaw: onset at step {} not before {}", b.step, a.step);
    let _ = (with, without);
}

/// The en echelon scene, coarse like the single flaw: wing cracks
/// first, then the bridge between the inner tips breaks through, mainly in
/// tension, later.
#[test]
fn en_echelon_wings_then_tensile_coalescence() {
    let text = coarse("en-echelon");
    let scene = Scene::from_toml(&text, "en-echelon (coarse)", Path::new(".")).unwrap();
    let (_, mut sim) = build(&scene).unwrap();
    let mut report = analyse(&sim.model, &sim.breaks);
    while report.coalescence.is_none() && sim.step < 60_000 {
        for _ in 0..2000 {
            sim.step().unwrap();
        }
        report = analyse(&sim.model, &sim.breaks);
    }
    let onset = report.onset.expect("wing cracks");
    let c = report.coalescence.expect("the flaws linked up within 60,000 steps");
    println!(
        "en echelon: wing onset at step {}, coalescence at step {} ({}: {} tensile, {} shear on the link)",
        onset.step, c.step, c.mode, c.tension, c.shear
    );
    assert!(sim.breaks[0].mode == SpringState::Tension, "the first break is {:?}", sim.breaks[0].mode);
    assert!(c.step > onset.step, "coalescence at {} before wing onset at {}", c.step, onset.step);
    assert!(c.tension > c.shear, "the link is not mainly tensile: {} tension, {} shear", c.tension, c.shear);
}
