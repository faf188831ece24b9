//! The notched concrete beam in three-point bending
//! (`fdem_verification::fracture::beam`): the beam on the committed 4 and
//! 2 mm meshes (`references/notched_beam.py H 0.0025 OUT`, the 4 mm one
//! with `H_FAR = H`), and the committed results of the whole study
//! (`reports/fracture-beam.json`, from `fracture-study beam`).
//!
//! Checked against statics and the law's own bounds: the peak load below
//! the ligament's plastic limit `4 f_t t (D - a)^2 / (2 S)` (mid-span
//! moment `P S / 4`; no end spring carries more than `f_t A_s` in
//! tension); the energy balance closed within 1% under both laws; under
//! the softening law the crack on the ligament and nowhere else; a
//! softening branch after the peak; the brittle law weaker; each run the
//! same as the committed study's; and the same of every run in the
//! committed results.

use std::path::Path;

use fdem_verification::fracture::beam::{self, G_I, G_II};
use fdem_verification::fracture::{Law, Outcome};

fn mesh(h_mm: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("data/beam-h{h_mm}.msh"))
}

fn softening() -> Law {
    Law::Softening { g_i: G_I, g_ii: G_II }
}

/// The ligament's plastic limit load: the whole ligament at the tensile
/// strength, balanced by a compressive force at the top edge, N.
fn plastic_limit() -> f64 {
    let d = beam::D - beam::NOTCH;
    beam::TENSILE * beam::THICKNESS * d * d / 2.0 * 4.0 / beam::SPAN
}

fn committed_runs() -> Vec<serde_json::Value> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../reports/fracture-beam.json");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    v["runs"].as_array().unwrap().clone()
}

/// The run is the committed study's (its results are the same on any
/// thread count): the committed results are this code's.
fn check_committed(o: &Outcome, h: f64, law: &str) {
    let r = committed_runs()
        .into_iter()
        .find(|r| r["h"].as_f64() == Some(h) && r["law_name"] == law)
        .unwrap_or_else(|| panic!("no committed beam run of h = {h}, {law}"));
    let keys = [("peak_load", o.peak_load), ("peak_travel", o.peak_travel), ("fracture_energy", o.fracture_energy)];
    super::same_as_committed(&r, o.steps, &keys, &format!("h = {h}, {law}"));
}

/// What every run must show, whatever the law (the energy balance closed
/// within 1% among it); the straight crack under the softening law.
fn check_run(o: &Outcome, what: &str, softening: bool) {
    assert!(o.past_peak, "{what}: the load did not fall past its peak in {} steps", o.steps);
    assert!(
        o.peak_load < plastic_limit(),
        "{what}: peak {:.1} N above the plastic limit {:.1} N",
        o.peak_load,
        plastic_limit()
    );
    assert!(o.crack_area_on_line > 0.0, "{what}: nothing broke on the ligament");
    if softening {
        // Straight up the ligament (the brittle law's crack wanders off
        // it by an element or two).
        assert!(
            o.crack_area - o.crack_area_on_line < 1e-9 * beam::ligament_area(),
            "{what}: {:e} m^2 of crack off the ligament",
            o.crack_area - o.crack_area_on_line
        );
        // The springs broken on the ligament opened in mode I: each took
        // G_I A_s from intact to broken (sliding would add up to G_II /
        // G_I = 10 times that). What the law dissipates besides is in
        // springs damaged short of breaking.
        let d = o.dissipation;
        let ratio = d.on_line_broken / (G_I * o.crack_area_on_line);
        assert!((ratio - 1.0).abs() < 0.05, "{what}: broken on the ligament, dissipated / (G_I area) = {ratio}");
        let parts = d.on_line_broken + d.on_line_damaged + d.off_line_broken + d.off_line_damaged;
        assert!((parts / o.fracture_energy - 1.0).abs() < 1e-6, "{what}: the parts sum to {parts:e} J");
        // With the beam on pins and the unbreakable zones about them and
        // the strip, almost nothing is dissipated off the ligament: the
        // energy goes into the crack and its process zone.
        let off = (d.off_line_broken + d.off_line_damaged) / o.fracture_energy;
        assert!(off < 0.05, "{what}: {:.2}% of the fracture energy dissipated off the ligament", 100.0 * off);
    }
    assert!(o.balance_residual.abs() < 0.01, "{what}: energy balance misses {:e} of the energy in", o.balance_residual);
    // The softening branch: past the peak, the load falls below 60% of
    // it while the strip goes on down.
    let k = (0..o.curve.len()).max_by(|&i, &j| o.curve[i][1].total_cmp(&o.curve[j][1])).unwrap();
    assert!(
        o.curve[k..].iter().any(|p| p[1] < 0.6 * o.peak_load && p[0] > o.curve[k][0]),
        "{what}: no softening branch after the peak"
    );
    assert_eq!(o.opening.len(), o.curve.len(), "{what}: an opening per reading");
}

#[test]
fn the_coarse_beam_softens_within_the_plastic_limit_and_is_the_committed_run() {
    let soft = beam::run(&mesh("4.00"), softening()).unwrap();
    check_run(&soft, "4 mm, softening", true);
    check_committed(&soft, 0.004, "softening");
    // The process zone still spans the ligament when the load is down to
    // half its peak: the law has dissipated more than G_I times the area
    // of the springs fully broken, and less than over the whole ligament.
    assert!(soft.fracture_energy > G_I * soft.crack_area, "fracture energy {:e} J", soft.fracture_energy);
    assert!(soft.fracture_energy < G_I * beam::ligament_area(), "fracture energy {:e} J", soft.fracture_energy);
    let brittle = beam::run(&mesh("4.00"), Law::Brittle).unwrap();
    check_run(&brittle, "4 mm, brittle", false);
    assert!(
        brittle.peak_load < soft.peak_load,
        "brittle {:.1} N, softening {:.1} N",
        brittle.peak_load,
        soft.peak_load
    );
    assert_eq!(brittle.fracture_energy, 0.0);
    check_committed(&brittle, 0.004, "brittle");
}

/// About seven minutes on one core: the 2 mm committed mesh.
#[test]
#[ignore]
fn the_beam_at_2_mm_is_the_committed_run() {
    let o = beam::run(&mesh("2.00"), softening()).unwrap();
    check_run(&o, "2 mm, softening", true);
    check_committed(&o, 0.002, "softening");
}

/// The committed study's runs: every level past its peak and below the
/// plastic limit, its energy balance closed; under the softening law the
/// crack straight up the ligament, less than 5% of the fracture energy
/// dissipated off it, and the peak converged under refinement (each
/// refinement changes it less than the one before, the two finest levels
/// within 3%: the suite's target); the brittle law weaker on the finest
/// level.
#[test]
fn committed_beam_runs_stay_below_the_plastic_limit_and_converge() {
    let runs = committed_runs();
    let mut finest = Vec::new();
    for law in ["softening", "brittle"] {
        let mut of: Vec<(f64, &serde_json::Value)> =
            runs.iter().filter(|r| r["law_name"] == law).map(|r| (r["h"].as_f64().unwrap(), r)).collect();
        of.sort_by(|x, y| y.0.total_cmp(&x.0));
        assert!(of.len() >= 3, "{law}: {} levels", of.len());
        for (h, r) in &of {
            let num = |key: &str| r[key].as_f64().unwrap();
            assert!(r["past_peak"] == true, "h = {h}, {law}: the load did not fall past its peak");
            let peak = num("peak_load");
            assert!(peak < plastic_limit(), "h = {h}, {law}: peak {peak:.1} N above the plastic limit");
            let res = num("balance_residual");
            assert!(res.abs() < 0.01, "h = {h}, {law}: energy residual {res:e}");
            if law == "softening" {
                let off = num("crack_area") - num("crack_area_on_line");
                assert!(off < 1e-9 * beam::ligament_area(), "h = {h}: {off:e} m^2 of crack off the ligament");
                let d = &r["dissipation"];
                let off = (d["off_line_broken"].as_f64().unwrap() + d["off_line_damaged"].as_f64().unwrap())
                    / num("fracture_energy");
                assert!(off < 0.05, "h = {h}: {:.2}% of the fracture energy off the ligament", 100.0 * off);
            }
        }
        if law == "softening" {
            let p: Vec<f64> = of.iter().map(|(_, r)| r["peak_load"].as_f64().unwrap()).collect();
            let changes: Vec<f64> = p.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
            assert!(changes.windows(2).all(|c| c[1] < c[0]), "the refinements change the peak by {changes:?} N");
            let two = p[p.len() - 1] / p[p.len() - 2] - 1.0;
            assert!(two.abs() < 0.03, "the two finest levels differ by {:+.2}%", 100.0 * two);
        }
        finest.push(of.last().unwrap().1["peak_load"].as_f64().unwrap());
    }
    assert!(finest[1] < finest[0], "finest level: brittle {:.1} N, softening {:.1} N", finest[1], finest[0]);
}

/// The loading-rate series (`reports/fracture-beam-rate/`, from
/// `fracture-study beam --levels H --laws softening --speed 0.5` and
/// `--speed 0.25`, made with the beam held over its 5 mm support edges
/// and damped against the mean motion over 20 us, as `docs/results.md`
/// cites them): on 4, 2 and 1 mm, each level's peak at a quarter of
/// the strip's speed is within 3% of its peak at half the speed (the
/// rate's share is down to that), and at a quarter of the speed each
/// refinement changes the peak less than the one before and the two
/// finest levels agree within 3%.
#[test]
fn the_peak_converges_at_a_quarter_of_the_strip_speed() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../reports/fracture-beam-rate");
    let peak = |name: &str, factor: f64| -> f64 {
        let path = dir.join(format!("{name}.json"));
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let speed = v["speed"].as_f64().unwrap();
        assert!((speed / (factor * beam::SPEED) - 1.0).abs() < 1e-12, "{name}: speed {speed} m/s");
        let runs = v["runs"].as_array().unwrap();
        assert_eq!(runs.len(), 1, "{name}: one run");
        let r = &runs[0];
        assert_eq!(r["law_name"], "softening", "{name}");
        assert!(r["past_peak"] == true, "{name}: the load did not fall past its peak");
        let res = r["balance_residual"].as_f64().unwrap();
        assert!(res.abs() < 0.01, "{name}: energy residual {res:e}");
        let p = r["peak_load"].as_f64().unwrap();
        assert!(p < plastic_limit(), "{name}: peak {p:.1} N above the plastic limit");
        p
    };
    let mut quarter = Vec::new();
    for h in ["4.00", "2.00", "1.00"] {
        let (q, half) = (peak(&format!("quarter-h{h}"), 0.25), peak(&format!("half-h{h}"), 0.5));
        println!("h = {h} mm: peak {half:.1} N at half the speed, {q:.1} N at a quarter");
        assert!((q / half - 1.0).abs() < 0.03, "h = {h} mm: {half:.1} N at half the speed, {q:.1} N at a quarter");
        quarter.push(q);
    }
    let changes: Vec<f64> = quarter.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    assert!(changes[1] < changes[0], "the refinements change the peak by {changes:?} N");
    let finest = quarter[2] / quarter[1] - 1.0;
    assert!(finest.abs() < 0.03, "the two finest levels differ by {:+.2}%", 100.0 * finest);
}
