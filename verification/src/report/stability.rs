//! The stiff and extreme cases of the stability suite, as a
//! table: case, setting, time step used against the computed limit,
//! energy drift, outcome.
//!
//! The cases themselves live in [`crate::stability`];
//! `rows` is the one place that calls them. The full report runs their
//! quick subset (`cases(true)`, the tests' small meshes and short runs,
//! about a minute on two cores; the larger set takes several minutes); the
//! report's own quick mode runs none.

use serde::Serialize;

/// One stability case: the cases' own row.
pub use crate::stability::StabilityRow as Row;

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
        return Err("quick mode: the stiff and extreme cases of the stability suite are not run".into());
    }
    Ok(crate::stability::cases(true))
}

/// Run the stability cases, if they exist (quietly: the report runs them
/// beside its elastic relaxations, whose progress it shows).
pub fn collect(quick: bool) -> StabilityResult {
    match rows(quick) {
        Ok(rows) => StabilityResult { rows, missing: None },
        Err(why) => StabilityResult { rows: vec![], missing: Some(why) },
    }
}
