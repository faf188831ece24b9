//! Helpers of the study binaries (`mesh-study`, `rate-study`): their
//! `main`, the embedded scenes with a few of their lines changed.

use std::io::IsTerminal;
use std::path::Path;

use fdem::scene::{Scene, builtin};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A study program's `main`: refuse an unknown `FDEM_SIMD`, run `study`,
/// and print an error as its message (not its debug form, which quotes
/// it) with a failure code.
pub fn main_of(study: fn() -> Result<(), Box<dyn std::error::Error>>) -> std::process::ExitCode {
    match fdem::simd::check_setting().map_err(Into::into).and_then(|()| study()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// The embedded scene `name` with each `(line, replacement)` of `edits`
/// made once. A line the scene does not have is an error that names it, so
/// that a study cannot silently run the scene unchanged after its text has
/// moved on.
pub fn edited_builtin(name: &str, edits: &[(&str, String)]) -> Result<Scene, String> {
    let mut text = builtin::text(name).ok_or_else(|| format!("no embedded scene `{name}`"))?.to_string();
    for (line, new) in edits {
        if !text.contains(line) {
            return Err(format!("the embedded `{name}` scene has no `{line}` line"));
        }
        text = text.replacen(line, new, 1);
    }
    let label = edits.iter().map(|(_, n)| n.as_str()).collect::<Vec<_>>().join(", ");
    Scene::from_toml(&text, &format!("{name} ({label})"), Path::new(".")).map_err(|e| e.to_string())
}

/// A bar over a run's step cap, drawn on a terminal only (a log gets the
/// study's own line per run); its message is set by the study (the load).
pub fn step_bar(cap: u64) -> ProgressBar {
    let bar = ProgressBar::new(cap);
    if !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar.set_style(
        ProgressStyle::with_template("  {bar:30} step {pos}/{len} {elapsed} {msg}").expect("a valid bar template"),
    );
    bar
}

/// The smallest and largest of `v`, `None` if it is empty.
pub fn range(v: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    v.fold(None, |acc, x| match acc {
        None => Some((x, x)),
        Some((lo, hi)) => Some((lo.min(x), hi.max(x))),
    })
}

/// The standard normal distribution function `Phi(z)`, from the
/// complementary error function of Abramowitz and Stegun 7.1.26
/// (`erfc(x) = t (a1 + t (a2 + ...)) exp(-x^2)`, `t = 1 / (1 + p x)`,
/// absolute error below 1.5e-7): `Phi(z) = 1 - erfc(z / sqrt 2) / 2` for
/// `z >= 0`, and `1 - Phi(-z)` below.
pub fn normal_cdf(z: f64) -> f64 {
    let x = z.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * x);
    let poly =
        t * (0.254_829_592 + t * (-0.284_496_736 + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let upper = 0.5 * poly * (-x * x).exp();
    if z >= 0.0 { 1.0 - upper } else { upper }
}

/// The probability that a value drawn from a normal distribution of mean
/// `mean` and standard deviation `sd` lies within `band` of `centre`.
pub fn within_band(mean: f64, sd: f64, centre: f64, band: f64) -> f64 {
    if sd <= 0.0 {
        return if (mean - centre).abs() < band { 1.0 } else { 0.0 };
    }
    normal_cdf((centre + band - mean) / sd) - normal_cdf((centre - band - mean) / sd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_distribution_matches_the_tables() {
        // Phi(1), Phi(1.96), Phi(3) from the standard tables.
        for (z, phi) in [(0.0, 0.5), (1.0, 0.841_344_746), (1.96, 0.975_002_105), (3.0, 0.998_650_102)] {
            assert!((normal_cdf(z) - phi).abs() < 2e-7, "Phi({z}) = {}, not {phi}", normal_cdf(z));
            assert!((normal_cdf(-z) - (1.0 - phi)).abs() < 2e-7, "Phi(-{z})");
        }
        // Within one sd of the mean: 68.27%.
        assert!((within_band(70.0, 10.0, 70.0, 10.0) - 0.682_689_49).abs() < 4e-7);
        assert_eq!(within_band(80.0, 0.0, 70.5, 15.0), 1.0);
    }

    #[test]
    fn edits_the_scene_and_names_a_missing_line() {
        let s = edited_builtin("single-flaw", &[("steps = 250000", "steps = 1234".into())])
            .expect("the single-flaw scene has its step cap line");
        assert_eq!(s.time.steps, 1234);
        assert!(s.origin.contains("steps = 1234"), "{}", s.origin);
        let e = edited_builtin("single-flaw", &[("element_size = 0.0099", "x".into())]).unwrap_err();
        assert!(e.contains("`element_size = 0.0099`"), "{e}");
        assert!(edited_builtin("no-such-scene", &[]).unwrap_err().contains("no-such-scene"));
    }
}
