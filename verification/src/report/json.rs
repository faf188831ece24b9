//! `report.json`: the report's numbers for machines, and the comparison of
//! two reports' non-timing numbers (what CI checks against the committed
//! report).
//!
//! Timing keys end in `_seconds` or `_per_second`; the top-level
//! `performance` section (benchmark results) is all timings. Everything
//! else is a deterministic function of the code and the committed data.

use std::path::Path;

use serde_json::Value;

use super::ReportError;

/// Write `value` as pretty JSON, through a temporary file.
pub fn write(value: &Value, path: &Path) -> Result<(), ReportError> {
    let mut text = serde_json::to_string_pretty(value).map_err(ReportError::Json)?;
    text.push('\n');
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text).map_err(|e| ReportError::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| ReportError::io(path, e))
}

/// Whether a key holds a timing (which differs from run to run).
pub fn is_timing_key(key: &str) -> bool {
    key.ends_with("_seconds") || key.ends_with("_per_second")
}

/// Sections left out of the comparison as a whole.
pub const TIMING_SECTIONS: &[&str] = &["performance"];

/// The differences between the non-timing numbers (and strings, and the
/// shape) of two reports, as JSON pointers with both values. Numbers must
/// agree to `rel_tol` of the larger magnitude (0 asks for equality).
pub fn compare(new: &Value, old: &Value, rel_tol: f64) -> Vec<String> {
    let mut out = Vec::new();
    walk(new, old, String::new(), rel_tol, &mut out);
    out
}

fn walk(a: &Value, b: &Value, at: String, tol: f64, out: &mut Vec<String>) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                if is_timing_key(k) || (at.is_empty() && TIMING_SECTIONS.contains(&k.as_str())) {
                    continue;
                }
                let p = format!("{at}/{k}");
                match (x.get(k), y.get(k)) {
                    (Some(u), Some(v)) => walk(u, v, p, tol, out),
                    (Some(_), None) => out.push(format!("{p}: only in the new report")),
                    (None, Some(_)) => out.push(format!("{p}: only in the old report")),
                    (None, None) => {}
                }
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            if x.len() != y.len() {
                out.push(format!("{at}: {} entries, was {}", x.len(), y.len()));
            }
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                walk(u, v, format!("{at}/{i}"), tol, out);
            }
        }
        (Value::Number(x), Value::Number(y)) => {
            let (u, v) = (x.as_f64().unwrap_or(f64::NAN), y.as_f64().unwrap_or(f64::NAN));
            if (u - v).abs() > tol * u.abs().max(v.abs()) {
                out.push(format!("{at}: {u:e}, was {v:e}"));
            }
        }
        _ => {
            if a != b {
                out.push(format!("{at}: {a}, was {b}"));
            }
        }
    }
}
