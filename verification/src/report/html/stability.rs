//! The stability section of the page: the stiff and extreme cases of the
//! stability suite, or why they are not in this report.

use std::fmt::Write as _;

use serde_json::Value;

use super::table::{Col, Fmt, escape, str_at, table};
use crate::report::format::text;

pub fn section(s: &mut String, v: &Value) {
    *s += "<h2 id=\"stability\">Stability</h2>\n";
    if let Some(why) = str_at(v, "/stability/missing") {
        let _ = writeln!(s, "<p class=\"note\">{}.</p>", escape(&text(why.trim_end_matches('.'))));
        return;
    }
    *s += "<p>The stiff and extreme cases of the stability suite (<code>verification/src/stability/</code>, \
          the subset its tests run: small meshes, short runs): the time step used against the computed limit, \
          the energy drift, and what happened. A ratio shown as a dash is a case without a time step (P1 \
          only).</p>\n";
    *s += &table(
        v,
        "/stability/rows",
        &[
            Col("case", "case", Fmt::Text),
            Col("setting", "setting", Fmt::Text),
            Col("dt / computed limit", "dt_ratio", Fmt::Num(3)),
            Col("energy drift", "energy_drift", Fmt::Num(3)),
            Col("outcome", "outcome", Fmt::Text),
            Col("passed", "passed", Fmt::Text),
            Col("wall time, s", "wall_seconds", Fmt::Num(2)),
        ],
    );
}
