//! The en echelon pair (the paper's section 3.2): two 2 cm flaws at 45
//! degrees whose inner tips are joined by a 2 cm rock bridge, standing at
//! 90 degrees to the horizontal (the embedded scene) or at 60.

use super::{assert_common, render, run, scene};

/// Steps of each en echelon run: at the snapshot speed the onset comes
/// near step 650 (90 degrees) or 920 (60 degrees) and the flaws link up
/// near step 4,100 or 5,000. The run ends soon after, before the pair is
/// crushed at its peak load (near step 7,000 at 90 degrees, where by step
/// 6,000 most new breaks are in shear).
pub const STEPS: u64 = 5500;

/// The flaws' centres, m, for a bridge at `bridge` degrees to the
/// horizontal: the inner tips sit 1 cm either side of the specimen's centre
/// (5 cm, 10 cm) along the bridge, and each flaw (2 cm at 45 degrees)
/// extends from its inner tip away from the bridge.
fn centres(bridge: f64) -> [[f64; 2]; 2] {
    let (half_bridge, half_flaw) = (0.01, 0.01);
    let (sb, cb) = bridge.to_radians().sin_cos();
    let (sf, cf) = 45f64.to_radians().sin_cos();
    let lower_tip = [0.05 - half_bridge * cb, 0.1 - half_bridge * sb];
    let upper_tip = [0.05 + half_bridge * cb, 0.1 + half_bridge * sb];
    [
        [lower_tip[0] - half_flaw * cf, lower_tip[1] - half_flaw * sf],
        [upper_tip[0] + half_flaw * cf, upper_tip[1] + half_flaw * sf],
    ]
}

/// A flaw centre as the scene writes it.
fn centre_line(c: [f64; 2]) -> String {
    format!("center = [{:.7}, {:.7}]", c[0], c[1])
}

fn en_echelon(bridge: u32) -> String {
    let label = format!("en echelon flaws, bridge at {bridge} degrees");
    let [lower, upper] = centres(f64::from(bridge));
    // The embedded scene's centres, which `centres(90.0)` reproduces.
    let [lower90, upper90] = centres(90.0).map(centre_line);
    let s = scene("en-echelon", &[(lower90, centre_line(lower)), (upper90, centre_line(upper))]);
    let (sim, report) = run(&s, STEPS);
    assert_common(&label, &sim, &report);
    let onset = report.onset.unwrap();
    assert_eq!(report.tips.len(), 4, "{label}: two flaws, four tips");
    let c = report.coalescence.as_ref().unwrap_or_else(|| panic!("{label}: no coalescence in {STEPS} steps"));
    assert!(c.step > onset.step, "{label}: coalescence at step {} before the onset at {}", c.step, onset.step);
    assert_eq!(c.flaws, [0, 1], "{label}: linked flaws");
    assert!(c.tension + c.shear > 0, "{label}: no break on the linking path");
    assert!(report.cracks.iter().any(|k| k.flaws.len() == 2), "{label}: no crack touches both flaws");
    render(&label, &sim, &report)
}

#[test]
fn en_echelon_90() {
    insta::assert_snapshot!(en_echelon(90));
}

#[test]
fn en_echelon_60() {
    insta::assert_snapshot!(en_echelon(60));
}
