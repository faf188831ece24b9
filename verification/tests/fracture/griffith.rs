//! Mode I growth against Griffith under the softening law
//! (`fdem_verification::fracture::griffith`): the plate with a central
//! crack of half-length 12.5 mm on the committed meshes of 0.8 and 0.4 mm
//! on the crack's line (`references/griffith_plate.py 0.0125 H 0.004 OUT
//! straight`), and the committed results of the whole suite
//! (`reports/fracture-griffith.json`, from `fracture-study griffith`).
//!
//! Checked against LEFM and the law's own energy: the peak force across
//! the crack's line within 10% of the critical load `P_c`; the plate split
//! along the crack's line and nowhere else; the fracture energy dissipated
//! equal to `G_I` times the crack area created; the energy balance closed
//! within 1% under both laws; the brittle law on the same mesh weaker;
//! each run the same
//! as the committed study's; and, in the committed results, every crack
//! length within 10% on the finest level, the changes from level to level
//! shrinking, and the brittle law further from Griffith.

use std::path::Path;

use fdem_verification::fracture::griffith::{self, G_I, G_II};
use fdem_verification::fracture::{Law, Outcome};

const A: f64 = 0.0125;

fn mesh(h_mm: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("data/griffith-a12.5-h{h_mm}.msh"))
}

fn softening() -> Law {
    Law::Softening { g_i: G_I, g_ii: G_II }
}

/// The checks every softening run must pass; returns its error against
/// `P_c`.
fn check_softening(o: &Outcome, what: &str) -> f64 {
    let pc = griffith::critical_load(A);
    let error = o.section_peak / pc - 1.0;
    assert!(o.past_peak, "{what}: the load did not fall past its peak in {} steps", o.steps);
    assert!(
        error.abs() < 0.10,
        "{what}: peak across the line {:.1} N is {:+.2}% from P_c = {pc:.1} N",
        o.section_peak,
        100.0 * error
    );
    // Split along the ligament, every end spring on it broken, none off it.
    let lig = griffith::ligament_area(A);
    assert!(
        (o.crack_area_on_line / lig - 1.0).abs() < 1e-9,
        "{what}: crack area on the line {:e} of {lig:e}",
        o.crack_area_on_line
    );
    assert!(
        o.crack_area - o.crack_area_on_line < 1e-9 * lig,
        "{what}: {:e} m^2 of crack off the line",
        o.crack_area - o.crack_area_on_line
    );
    // Each end spring absorbed G_I A_s from intact to broken; the springs
    // off the line may hold some damage short of breaking, none here.
    let ratio = o.fracture_energy / (G_I * o.crack_area);
    assert!((ratio - 1.0).abs() < 1e-3, "{what}: fracture energy / (G_I area) = {ratio}");
    assert!(o.balance_residual.abs() < 0.01, "{what}: energy balance misses {:e} of the energy in", o.balance_residual);
    error
}

/// The committed study's run of crack half-length `A`, mesh level `h`
/// and law `law`.
fn committed(h: f64, law: &str) -> serde_json::Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../reports/fracture-griffith.json");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    v["runs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["a"].as_f64() == Some(A) && r["h"].as_f64() == Some(h) && r["law_name"] == law)
        .unwrap_or_else(|| panic!("{}: no run of a = {A}, h = {h}, {law}", path.display()))
        .clone()
}

/// The run is the committed study's (its results are the same on any
/// thread count): the committed results are this code's.
fn check_committed(o: &Outcome, h: f64, law: &str) {
    let keys = [("section_peak", o.section_peak), ("peak_load", o.peak_load), ("fracture_energy", o.fracture_energy)];
    super::same_as_committed(&committed(h, law), o.steps, &keys, &format!("h = {h}, {law}"));
}

#[test]
fn softening_crack_runs_at_the_griffith_load_and_absorbs_g_per_area() {
    let soft = griffith::run(&mesh("0.80"), A, softening()).unwrap();
    check_softening(&soft, "0.8 mm, softening");
    check_committed(&soft, 0.0008, "softening");
    // The brittle springs reach the same envelope but carry nothing past
    // it: the same plate is weaker (here only a little: with l_ch / h =
    // 1.6 the process zone is one element, and the softening law acts
    // almost as a brittle one), and breaking dissipates no fracture energy.
    let brittle = griffith::run(&mesh("0.80"), A, Law::Brittle).unwrap();
    assert!(
        brittle.section_peak < soft.section_peak,
        "brittle peak {:.1} N against softening {:.1} N",
        brittle.section_peak,
        soft.section_peak
    );
    assert_eq!(brittle.fracture_energy, 0.0);
    assert!(
        brittle.balance_residual.abs() < 0.01,
        "brittle: energy balance misses {:e} of the energy in",
        brittle.balance_residual
    );
    check_committed(&brittle, 0.0008, "brittle");
}

/// About three minutes on two cores: the finer committed mesh.
#[test]
#[ignore]
fn griffith_at_0_4_mm_is_the_committed_run() {
    let o = griffith::run(&mesh("0.40"), A, softening()).unwrap();
    check_softening(&o, "0.4 mm");
    check_committed(&o, 0.0004, "softening");
}

#[test]
fn committed_griffith_results_converge_within_ten_percent() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../reports/fracture-griffith.json");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let runs = v["runs"].as_array().unwrap();
    let lengths: Vec<f64> = v["references"].as_array().unwrap().iter().map(|r| r["a"].as_f64().unwrap()).collect();
    assert!(lengths.len() >= 2, "two crack lengths");
    for a in lengths {
        let pc = griffith::critical_load(a);
        let mut finest = Vec::new();
        for law in ["softening", "brittle"] {
            let mut of: Vec<(f64, f64, &serde_json::Value)> = runs
                .iter()
                .filter(|r| r["a"].as_f64() == Some(a) && r["law_name"] == law)
                .map(|r| (r["h"].as_f64().unwrap(), r["section_peak"].as_f64().unwrap(), r))
                .collect();
            of.sort_by(|x, y| y.0.total_cmp(&x.0));
            assert!(of.len() >= 3, "a = {a}, {law}: {} levels", of.len());
            let p: Vec<f64> = of.iter().map(|x| x.1).collect();
            finest.push(p[p.len() - 1] / pc - 1.0);
            for (h, _, r) in &of {
                let res = r["balance_residual"].as_f64().unwrap();
                assert!(res.abs() < 0.01, "a = {a}, h = {h}, {law}: energy residual {res:e}");
            }
            if law == "softening" {
                let e = finest[0];
                assert!(e.abs() < 0.10, "a = {a}: {:+.2}% on the finest level", 100.0 * e);
                // Converging: each refinement changes the load less than
                // the one before.
                let changes: Vec<f64> = p.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
                assert!(
                    changes.windows(2).all(|c| c[1] < c[0]),
                    "a = {a}: the changes {changes:?} N do not shrink at every refinement"
                );
                for (h, _, r) in &of {
                    let e = r["energy_ratio"].as_f64().unwrap();
                    assert!((e - 1.0).abs() < 0.05, "a = {a}, h = {h}: fracture energy / (G_I area) = {e}");
                }
            }
        }
        // The brittle law's finest level is further from Griffith.
        assert!(
            finest[1].abs() > finest[0].abs(),
            "a = {a}: brittle {:+.2}%, softening {:+.2}% on the finest level",
            100.0 * finest[1],
            100.0 * finest[0]
        );
    }
}

/// The critical load of this plate, with its platens and finite height,
/// from scikit-fem (`references/griffith_lefm.py`: P2 elements, the
/// compliance derivative on a quarter model, checked by the J-integral
/// and the crack-face opening), against Tada's strip formula the suite
/// measures its error by.
#[test]
fn the_plate_critical_load_from_scikit_fem_is_tada_within_0_15_percent() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/griffith-lefm.json");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let results = v["results"].as_array().unwrap();
    assert_eq!(results.len(), 2, "two crack lengths");
    for r in results {
        let (a, pc) = (r["a"].as_f64().unwrap(), r["P_c"].as_f64().unwrap());
        let tada = griffith::critical_load(a);
        assert!((pc / tada - 1.0).abs() < 1.5e-3, "a = {a}: scikit-fem {pc:.2} N, Tada {tada:.2} N");
        // Converged: the two finest meshes and the two differencing steps.
        assert!(r["P_c_change_finest"].as_f64().unwrap().abs() < 1e-4);
        assert!(r["P_c_change_half_da"].as_f64().unwrap().abs() < 1e-4);
    }
}

/// The continuum cohesive crack the softening law discretises, from
/// scikit-fem (`references/griffith_cohesive.py`: the same plate with a
/// linear-softening cohesive zone of the law's strength and energy ahead of
/// each tip, P1, the zone's tip as the control): converged in its element
/// size, its bonded ligament nowhere over the strength, below Griffith's
/// load, and approaching it as the strength is raised (`l_ch -> 0`), as a
/// cohesive crack must, with the deficit falling about as `l_ch` (a factor
/// of 4 for each doubling of the strength; accepted 2.5 to 6).
#[test]
fn the_cohesive_crack_is_converged_and_tends_to_griffith() {
    let (coh, lefm) = (super::json("data/griffith-cohesive.json"), super::json("data/griffith-lefm.json"));
    let results = coh["results"].as_array().unwrap();
    assert_eq!(results.len(), 2, "two crack lengths");
    for r in results {
        let a = r["a"].as_f64().unwrap();
        let p = r["P_peak"].as_f64().unwrap();
        assert_eq!(griffith::cohesive_load(a), Some(p), "a = {a}: the library reads the committed value");
        let change = r["P_peak_change_finest"].as_f64().unwrap();
        assert!(change.abs() < 5e-4, "a = {a}: the finest halving still moves the load by {change:e}");
        let levels = r["levels"].as_array().unwrap();
        assert!(levels.len() >= 4, "a = {a}: {} levels", levels.len());
        for l in levels {
            let s = l["max_held_stress_ratio"].as_f64().unwrap();
            assert!(s <= 1.0 + 1e-9, "a = {a}: a bonded node at {s} of the strength");
        }
        let pc = lefm["results"].as_array().unwrap().iter().find(|x| x["a"].as_f64() == Some(a)).unwrap()["P_c"]
            .as_f64()
            .unwrap();
        let mut deficits = vec![1.0 - p / pc];
        for c in levels.last().unwrap()["strength_check"].as_array().unwrap() {
            deficits.push(1.0 - c["P_peak"].as_f64().unwrap() / pc);
        }
        assert!(deficits.iter().all(|&d| d > 0.0), "a = {a}: deficits against LEFM {deficits:?}");
        for d in deficits.windows(2) {
            let fall = d[0] / d[1];
            assert!((2.5..6.0).contains(&fall), "a = {a}: the deficit {deficits:?} falls by {fall} per doubling");
        }
    }
}

/// The elastic part of the study's meshes (`references/griffith_mesh_lefm.py`:
/// scikit-fem on the upper half of each level's own mesh, P1 and P2, the
/// critical load from the J-integral): on the same triangles as the
/// study's runs, P1's LEFM load lies above Tada's and falls at every
/// refinement, and P2's is within 0.6% of it. So the levels, although their
/// fine band narrows with h while the far field stays at 4 mm, refine the
/// elastic field as a nested family would, and the 0.2 mm level's rise in
/// the committed study is not its mesh's elastic error. The fourth level,
/// 0.1 mm, is the short-window study's.
#[test]
fn the_study_meshes_refine_the_elastic_critical_load_monotonically() {
    let bias = super::json("data/griffith-mesh-lefm.json");
    let studies = [
        super::json("../reports/fracture-griffith.json"),
        super::json("../reports/fracture-griffith-window/fracture-griffith.json"),
    ];
    let results = bias["results"].as_array().unwrap();
    for a in [0.0125, 0.0175] {
        let rows: Vec<&serde_json::Value> = results.iter().filter(|r| r["a"].as_f64() == Some(a)).collect();
        assert_eq!(rows.len(), 4, "a = {a}: four levels");
        for r in &rows {
            let h = r["h"].as_f64().unwrap();
            let run = studies
                .iter()
                .flat_map(|s| s["runs"].as_array().unwrap())
                .find(|x| x["a"].as_f64() == Some(a) && x["h"].as_f64() == Some(h))
                .unwrap_or_else(|| panic!("a = {a}, h = {h}: no study run"));
            assert_eq!(r["triangles"], run["elements"], "a = {a}, h = {h}: not the study's mesh");
            let tada = griffith::critical_load(a);
            assert!((r["P_tada"].as_f64().unwrap() / tada - 1.0).abs() < 1e-12, "a = {a}: Tada's load");
            let p2 = r["P2"]["error"].as_f64().unwrap();
            assert!(p2.abs() < 6e-3, "a = {a}, h = {h}: P2 {p2:e} from Tada");
        }
        let p1: Vec<f64> = rows.iter().map(|r| r["P1"]["error"].as_f64().unwrap()).collect();
        assert!(p1.iter().all(|&e| e > 0.0), "a = {a}: P1 errors {p1:?}");
        assert!(p1.windows(2).all(|w| w[1] < w[0]), "a = {a}: P1 errors {p1:?} do not fall at every refinement");
    }
}

/// The rate check of the finest level (`reports/fracture-griffith-rate/`,
/// `fracture-study griffith --levels 0.0002 --lengths 0.0125 --speed
/// 0.5`): at half the platen speed the peak across the line moves by less
/// than the 3% per halving the suite's quasi-static check allows, so the
/// study's 0.2 mm level is not a loading-rate artefact.
#[test]
fn the_finest_griffith_level_is_quasi_static() {
    let (study, half) = (
        super::json("../reports/fracture-griffith.json"),
        super::json("../reports/fracture-griffith-rate/half-a12.5-h0.20.json"),
    );
    let speed = |v: &serde_json::Value| v["speed"].as_f64().unwrap();
    assert!((speed(&half) / speed(&study) - 0.5).abs() < 1e-12, "half the study's speed");
    let peak = |v: &serde_json::Value| {
        v["runs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["a"].as_f64() == Some(A) && r["h"].as_f64() == Some(0.0002) && r["law_name"] == "softening")
            .expect("the 0.2 mm softening run of a = 12.5 mm")["section_peak"]
            .as_f64()
            .unwrap()
    };
    let change = peak(&half) / peak(&study) - 1.0;
    assert!(change.abs() < 0.03, "half the speed moves the peak by {:+.2}%", 100.0 * change);
}

/// The study again under a sixteenth of its damping window
/// (`reports/fracture-griffith-window/`, `fracture-study griffith --window
/// 1.525e-5 --laws softening --levels 0.0008,0.0004,0.0002,0.0001`), with
/// a fourth, 0.1 mm level. Local damping acts against each node's
/// departure from its mean motion over the window, and while the process
/// zone opens that carries load like a viscosity. With the shorter window
/// every level finer than the coarsest (where the process zone spans one
/// element) is within 3% of the continuum cohesive crack the law
/// discretises (`griffith::cohesive_load`, scikit-fem), the 3% a halving of
/// the loading rate may move a quasi-static load by; the finest level is
/// within 10% of Griffith's load; and every level splits the plate along
/// the crack's line only, its broken springs absorbing `G_I` per unit of
/// crack area, dissipates `G_I` times the crack area within 5% in all and
/// closes the energy balance within 1%. (The error against the cohesive
/// crack does not fall at every refinement: `docs/results.md`.)
#[test]
fn under_a_short_damping_window_the_finer_levels_run_at_the_cohesive_load() {
    let (study, short) = (
        super::json("../reports/fracture-griffith.json"),
        super::json("../reports/fracture-griffith-window/fracture-griffith.json"),
    );
    let window = short["mean_window"].as_f64().unwrap();
    assert!(window < study["mean_window"].as_f64().unwrap() / 10.0, "a window of {window:e} s");
    assert_eq!(short["speed"], study["speed"], "the study's platen speed");
    for a in [0.0125, 0.0175] {
        let errors = check_four_levels(&short, a);
        assert!(
            errors[1..].iter().all(|e| e.abs() < 0.03),
            "a = {a}: the errors against the cohesive crack, {errors:?}, exceed 3% below 0.8 mm"
        );
    }
}

/// The softening runs of crack half-length `a` in a study on the four
/// levels 0.8 to 0.1 mm: each past its peak, split along the crack's line
/// only, its broken springs on the line absorbing `G_I` per unit of crack
/// area (to 1e-3), `G_I` times the crack area within 5% in all, the energy
/// balance within 1%; the finest level within 10% of Griffith's load. The
/// peaks' errors against the continuum cohesive crack, coarsest first.
fn check_four_levels(v: &serde_json::Value, a: f64) -> Vec<f64> {
    let coh = griffith::cohesive_load(a).unwrap();
    let mut of: Vec<&serde_json::Value> = v["runs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["a"].as_f64() == Some(a) && r["law_name"] == "softening")
        .collect();
    of.sort_by(|x, y| y["h"].as_f64().unwrap().total_cmp(&x["h"].as_f64().unwrap()));
    let h: Vec<f64> = of.iter().map(|r| r["h"].as_f64().unwrap()).collect();
    assert_eq!(h, [0.0008, 0.0004, 0.0002, 0.0001], "a = {a}: the levels");
    let lig = griffith::ligament_area(a);
    for r in &of {
        let what = format!("a = {a}, h = {}", r["h"]);
        let get = |k: &str| r[k].as_f64().unwrap_or_else(|| panic!("{what}: no `{k}`"));
        assert_eq!(r["past_peak"], true, "{what}: not past its peak");
        assert!((get("crack_area_on_line") / lig - 1.0).abs() < 1e-9, "{what}: not split along the line");
        assert!(get("crack_area") - get("crack_area_on_line") < 1e-9 * lig, "{what}: a crack off the line");
        // The broken springs on the line took G_I A_s each; with a short
        // window springs beside the line also soften a little, short of
        // breaking, so the total is held to the 5% a straight crack is
        // held to.
        let on_line = r["dissipation"]["on_line_broken"].as_f64().unwrap() / (G_I * get("crack_area"));
        assert!((on_line - 1.0).abs() < 1e-3, "{what}: the line's broken springs took {on_line} G_I A");
        assert!(
            (get("energy_ratio") - 1.0).abs() < 0.05,
            "{what}: fracture energy / (G_I area) {}",
            get("energy_ratio")
        );
        assert!(get("balance_residual").abs() < 0.01, "{what}: energy residual {:e}", get("balance_residual"));
    }
    let finest = of[3]["section_peak"].as_f64().unwrap() / griffith::critical_load(a) - 1.0;
    assert!(finest.abs() < 0.10, "a = {a}: {:+.2}% from Griffith's load on the finest level", 100.0 * finest);
    of.iter().map(|r| r["section_peak"].as_f64().unwrap() / coh - 1.0).collect()
}

/// The short-window study again at half the platen speed
/// (`reports/fracture-griffith-half/`, `fracture-study griffith --window
/// 1.525e-5 --laws softening --levels 0.0008,0.0004,0.0002,0.0001 --speed
/// 0.5`). Each level moves by less than 3% from the full speed's (the
/// suite's tolerance for a halving of a quasi-static rate), every run
/// passes the per-run checks of the full-speed study, and the peak's error
/// against the continuum cohesive crack the law discretises falls at every
/// refinement for both crack lengths: the finest level's rise at full
/// speed (a = 12.5 mm, +0.73%) was the loading rate's.
///
/// Measured: against `P_coh`, +5.73, -0.34, -0.30 and +0.22% (a = 12.5
/// mm) and +3.27, -0.41, -0.18 and +0.11% (17.5 mm); the finest levels
/// are 3.45 and 4.59% below Griffith's load.
#[test]
fn at_half_speed_the_error_against_the_cohesive_crack_falls_at_every_refinement() {
    let (full, half) = (
        super::json("../reports/fracture-griffith-window/fracture-griffith.json"),
        super::json("../reports/fracture-griffith-half/fracture-griffith.json"),
    );
    assert_eq!(half["mean_window"], full["mean_window"], "the full-speed study's window");
    let ratio = half["speed"].as_f64().unwrap() / full["speed"].as_f64().unwrap();
    assert!((ratio - 0.5).abs() < 1e-12, "half the platen speed, not {ratio}");
    for a in [0.0125, 0.0175] {
        let (at_half, at_full) = (check_four_levels(&half, a), check_four_levels(&full, a));
        for (k, (e_half, e_full)) in at_half.iter().zip(&at_full).enumerate() {
            let change = (1.0 + e_half) / (1.0 + e_full) - 1.0;
            assert!(
                change.abs() < 0.03,
                "a = {a}, level {k}: half the speed moves the peak by {:+.2}%",
                100.0 * change
            );
        }
        assert!(
            at_half.windows(2).all(|w| w[1].abs() < w[0].abs()),
            "a = {a}: the errors against the cohesive crack at half speed, {at_half:?}, do not fall at every refinement"
        );
    }
}
