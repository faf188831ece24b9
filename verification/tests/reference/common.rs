//! Shared pieces of the reference comparisons: the committed data of a
//! problem with its regenerated mesh, and the error-against-time record.

use std::collections::BTreeMap;

pub use fdem_verification::reference::case::Case;

/// The problem `name` with both libraries' committed solutions; panics,
/// saying what is wrong, if they cannot be read.
pub fn case(name: &str) -> Case {
    Case::load(name).unwrap_or_else(|e| panic!("{e}"))
}

/// One row of the error-against-run-time record.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Row {
    pub problem: String,
    pub code: String,
    pub level: usize,
    pub h: f64,
    pub elements: usize,
    /// Spring stiffness factor (FDEM only).
    pub beta: Option<f64>,
    /// Relaxation tolerance reached (FDEM only).
    pub tol: Option<f64>,
    pub steps: Option<u64>,
    /// What the error is measured against.
    pub against: String,
    pub displacement_l2: f64,
    pub stress_l2: f64,
    pub seconds: f64,
}

/// Write `rows` to `CARGO_TARGET_TMPDIR/reference/NAME.json` (data for the
/// report: error against wall time for each code) and print them.
pub fn record(name: &str, rows: &[Row]) {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("reference");
    std::fs::create_dir_all(&dir).expect("create the record folder");
    let mut by: BTreeMap<&str, &[Row]> = BTreeMap::new();
    by.insert("rows", rows);
    let path = dir.join(format!("{name}.json"));
    std::fs::write(&path, serde_json::to_string_pretty(&by).expect("rows serialise")).expect("write the record");
    for r in rows {
        println!(
            "{} {} level {} ({} el){}: u L2 {:.3e}, stress L2 {:.3e} vs {}, {:.3} s",
            r.problem,
            r.code,
            r.level,
            r.elements,
            r.beta
                .map(|b| format!(" beta {b:e} tol {:e} {} steps", r.tol.unwrap_or(0.0), r.steps.unwrap_or(0)))
                .unwrap_or_default(),
            r.displacement_l2,
            r.stress_l2,
            r.against,
            r.seconds
        );
    }
    println!("recorded in {}", path.display());
}
