//! The latest criterion results (`cargo bench -p fdem-benches`), where
//! present: for each benchmark `<dir>/criterion/<group>/<bench>/new/`
//! holds `estimates.json` (the median time per iteration in ns) and
//! `benchmark.json` (its throughput, in elements for the step benches).
//! Element-steps per second = elements / median time. All of it is timing:
//! it differs from machine to machine and run to run.

use std::path::{Path, PathBuf};

use serde::Serialize;

#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    /// Criterion's id, `group/bench[/parameter]`.
    pub id: String,
    /// Elements per iteration (criterion's throughput), if given.
    pub elements: Option<u64>,
    pub median_seconds: f64,
    pub element_steps_per_second: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Performance {
    /// Where the results were read, relative to the workspace if inside it.
    pub source: String,
    pub rows: Vec<BenchRow>,
    pub figure: Option<String>,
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
    })
}

/// The results of the first folder that has any.
pub fn collect(dirs: &[PathBuf]) -> Option<Performance> {
    for d in dirs {
        let root = d.join("criterion");
        let mut found = Vec::new();
        walk(&root, &mut found);
        let rows: Vec<BenchRow> = found.iter().filter_map(|p| row(p)).collect();
        if !rows.is_empty() {
            let ws = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
            let source = match (root.canonicalize(), ws.canonicalize()) {
                (Ok(r), Ok(w)) => {
                    r.strip_prefix(&w).map(|p| p.display().to_string()).unwrap_or(r.display().to_string())
                }
                _ => root.display().to_string(),
            };
            return Some(Performance { source, rows, figure: None });
        }
    }
    None
}
