//! Helpers of the study binaries (`mesh-study`, `rate-study`): the
//! embedded scenes with a few of their lines changed.

use std::io::IsTerminal;
use std::path::Path;

use fdem::scene::{Scene, builtin};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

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

#[cfg(test)]
mod tests {
    use super::*;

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
