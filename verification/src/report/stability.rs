//! The stiff and extreme cases of the robustness issue (issue 8), as a
//! table: case, setting, time step used against the computed limit,
//! energy drift, outcome.
//!
//! The cases themselves live in [`crate::stability`] (issue 8);
//! [`rows`] is the one place that calls them. The full report runs their
//! quick subset (`cases(true)`, the tests' small meshes and short runs,
//! about a minute on two cores; the larger set takes several minutes); the
//! report's own quick mode runs none.

use serde::Serialize;

use super::Progress;

/// One stability case.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub case: String,
    pub setting: String,
    /// Time step used over the computed stability limit.
    pub dt_ratio: f64,
    /// Relative drift of the total energy, where the case measures it.
    pub energy_drift: Option<f64>,
    pub outcome: String,
    pub passed: bool,
    pub wall_seconds: f64,
}

/// The stability section: its rows, or why there are none.
#[derive(Debug, Clone, Serialize)]
pub struct StabilityResult {
    pub rows: Vec<Row>,
    pub missing: Option<String>,
}

/// The stability cases for a report (`quick`: the tests' tiny report,
/// which runs none).
fn rows(quick: bool) -> Result<Vec<Row>, String> {
    if quick {
        return Err("quick mode: the stiff and extreme cases (issue 8) are not run".into());
    }
    Ok(crate::stability::cases(true)
        .into_iter()
        .map(|r| Row {
            case: r.case,
            setting: r.setting,
            dt_ratio: r.dt_ratio,
            energy_drift: r.energy_drift,
            outcome: r.outcome,
            passed: r.passed,
            wall_seconds: r.wall_seconds,
        })
        .collect())
}

/// Run the stability cases, if they exist.
pub fn collect(quick: bool, progress: &dyn Progress) -> StabilityResult {
    progress.start("stability cases", 1);
    let r = match rows(quick) {
        Ok(rows) => StabilityResult { rows, missing: None },
        Err(why) => StabilityResult { rows: vec![], missing: Some(why) },
    };
    progress.finish(&format!("stability: {} cases", r.rows.len()));
    r
}
