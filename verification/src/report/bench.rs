//! The latest criterion results (`cargo bench -p fdem-benches`), where
//! present: for each benchmark `<dir>/criterion/<group>/<bench>/new/`
//! holds `estimates.json` (the median time per iteration in ns) and
//! `benchmark.json` (its throughput, in elements for the step benches).
//! Element-steps per second = elements / median time. All of it is timing:
//! it differs from machine to machine and run to run, so the section
//! records the machine, the thread count and the version beside it.
//!
//! A stage that did not run in the timed steps (the broad phase, rebuilt
//! only when a face has moved far enough) takes a clock read's time, a
//! negligible share of its step and an absurd rate: it is marked
//! [`BenchRow::skipped`] and left out of the figure.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BenchRow {
    /// Criterion's id, `group/bench[/parameter]`.
    pub id: String,
    /// Elements per iteration (criterion's throughput), if given.
    pub elements: Option<u64>,
    pub median_seconds: f64,
    pub element_steps_per_second: Option<f64>,
    /// For a stage (`stage/{stage}/{model}/{size}`): its median over the
    /// median of the whole step of the same model (`step/{model}/{size}`).
    pub share_of_step: Option<f64>,
    /// A stage under [`SKIPPED_SHARE`] of its step, or a row without a
    /// positive time: it did not run in the timed steps.
    pub skipped: bool,
}

/// A stage that takes less than this share of its step did not run in the
/// timed steps (a running stage takes a few percent at least).
pub const SKIPPED_SHARE: f64 = 0.01;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Performance {
    /// Where the results were read, relative to the workspace if inside it.
    pub source: String,
    /// The processor and its logical cores ([`fdem::run::machine`]) and
    /// the threads of the pool, as the process that read the results sees
    /// them: the benchmarks run on the same default pool unless
    /// `RAYON_NUM_THREADS` was set for them.
    pub machine: String,
    pub threads: usize,
    pub rows: Vec<BenchRow>,
    pub figure: Option<String>,
    /// The `fdem` version of an earlier report whose results these are,
    /// when this report found no criterion results of its own
    /// ([`carried_over`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub carried_from: Option<String>,
}

/// The performance section of an earlier report (`report.json` at
/// `path`), for a report that finds no criterion results of its own: a
/// report made on a machine where the benchmarks have not run keeps the
/// last ones measured rather than dropping them. `None` when there is no
/// such file or it has no performance section.
pub fn carried_over(path: &Path) -> Option<Performance> {
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    let mut p: Performance = serde_json::from_value(v.get("performance")?.clone()).ok()?;
    if p.carried_from.is_none() {
        p.carried_from = Some(v.get("fdem_version").and_then(|s| s.as_str()).unwrap_or("?").to_string());
    }
    Some(p)
}

/// The folders criterion may have written to: `$CARGO_TARGET_DIR` and the
/// workspace's `target/`.
pub fn default_dirs() -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    if let Some(d) = std::env::var_os("CARGO_TARGET_DIR") {
        dirs.push(PathBuf::from(d));
    }
    dirs.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("target"));
    dirs
}

fn walk(dir: &Path, found: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let mut entries: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            if p.file_name().is_some_and(|n| n == "new") {
                if p.join("estimates.json").is_file() {
                    found.push(p);
                }
            } else if p.file_name().is_some_and(|n| n != "report" && n != "base" && n != "change") {
                walk(&p, found);
            }
        }
    }
}

fn row(new: &Path) -> Option<BenchRow> {
    let est: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(new.join("estimates.json")).ok()?).ok()?;
    let median_ns = est.pointer("/median/point_estimate")?.as_f64()?;
    let meta: Option<serde_json::Value> =
        std::fs::read_to_string(new.join("benchmark.json")).ok().and_then(|t| serde_json::from_str(&t).ok());
    let id = meta
        .as_ref()
        .and_then(|m| m.get("full_id"))
        .and_then(|v| v.as_str())
        .map(str::to_string)
        .unwrap_or_else(|| new.parent().map(|p| p.display().to_string()).unwrap_or_default());
    let elements = meta.as_ref().and_then(|m| m.pointer("/throughput/Elements")).and_then(|v| v.as_u64());
    let median_seconds = median_ns * 1e-9;
    Some(BenchRow {
        id,
        elements,
        median_seconds,
        element_steps_per_second: elements.map(|n| n as f64 / median_seconds),
        share_of_step: None,
        skipped: !(median_seconds > 0.0 && median_seconds.is_finite()),
    })
}

/// The share of its step each stage row takes, and which stages were
/// skipped.
fn mark_stages(rows: &mut [BenchRow]) {
    let step: Vec<(String, f64)> =
        rows.iter().filter(|r| r.id.starts_with("step/")).map(|r| (r.id.clone(), r.median_seconds)).collect();
    for r in rows.iter_mut() {
        let Some(rest) = r.id.strip_prefix("stage/") else { continue };
        // `stage/{stage}/{model}/{size}` against `step/{model}/{size}`.
        let Some((_, model_size)) = rest.split_once('/') else { continue };
        let whole = format!("step/{model_size}");
        if let Some((_, t)) = step.iter().find(|(id, _)| *id == whole) {
            let share = r.median_seconds / t;
            r.share_of_step = Some(share);
            r.skipped |= share.is_nan() || share < SKIPPED_SHARE;
        }
    }
}

/// The results of the first folder that has any.
pub fn collect(dirs: &[PathBuf]) -> Option<Performance> {
    for d in dirs {
        let root = d.join("criterion");
        let mut found = Vec::new();
        walk(&root, &mut found);
        let mut rows: Vec<BenchRow> = found.iter().filter_map(|p| row(p)).collect();
        mark_stages(&mut rows);
        if !rows.is_empty() {
            let ws = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
            let source = match (root.canonicalize(), ws.canonicalize()) {
                (Ok(r), Ok(w)) => {
                    r.strip_prefix(&w).map(|p| p.display().to_string()).unwrap_or(r.display().to_string())
                }
                _ => root.display().to_string(),
            };
            return Some(Performance {
                source,
                machine: fdem::run::machine(),
                threads: rayon::current_num_threads(),
                rows,
                figure: None,
                carried_from: None,
            });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(id: &str, median_seconds: f64) -> BenchRow {
        BenchRow {
            id: id.into(),
            elements: Some(10_000),
            median_seconds,
            element_steps_per_second: Some(10_000.0 / median_seconds),
            share_of_step: None,
            skipped: false,
        }
    }

    #[test]
    fn a_stage_that_did_not_run_is_marked_skipped() {
        let mut rows = vec![
            row("step/cracked/10k", 5.7e-4),
            row("stage/elements/cracked/10k", 6.6e-5),
            row("stage/contact_detection/cracked/10k", 1.0e-7),
            row("stage/elements/intact/10k", 6.6e-5),
            row("broad_phase/grid/10k", 1.9e-3),
        ];
        mark_stages(&mut rows);
        let skipped: Vec<&str> = rows.iter().filter(|r| r.skipped).map(|r| r.id.as_str()).collect();
        assert_eq!(skipped, ["stage/contact_detection/cracked/10k"]);
        assert!((rows[1].share_of_step.unwrap() - 6.6e-5 / 5.7e-4).abs() < 1e-12);
        // No whole step of the intact model to compare with: no share.
        assert_eq!(rows[3].share_of_step, None);
        assert_eq!(rows[4].share_of_step, None);
    }

    /// The committed report's benchmarks come back whole from its
    /// `report.json`, marked with the version they were measured with; a
    /// report without them, or no file, gives none.
    #[test]
    fn an_earlier_reports_benchmarks_are_carried_over() {
        let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("../reports/report.json");
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&committed).unwrap()).unwrap();
        let p = carried_over(&committed).expect("the committed report has its benchmarks");
        assert_eq!(p.rows.len(), v["performance"]["rows"].as_array().unwrap().len());
        assert_eq!(p.rows[0].id, v["performance"]["rows"][0]["id"].as_str().unwrap());
        assert_eq!(p.carried_from.as_deref(), v["fdem_version"].as_str());
        let dir = std::env::temp_dir().join(format!("fdem-carried-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bare = dir.join("report.json");
        std::fs::write(&bare, r#"{"fdem_version": "0.1.0", "performance": null}"#).unwrap();
        assert!(carried_over(&bare).is_none(), "a report without benchmarks");
        assert!(carried_over(&dir.join("none.json")).is_none(), "no report");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
