//! Tables and figures of the page. Each table row carries the JSON pointer
//! of the object it shows (`data-json`, and `data-file` when the object is
//! in a study's file rather than `report.json`) and each cell the key it
//! shows (`data-key`; a key with a `/` is a pointer below the row's
//! object), so a test can check that the page and the JSON hold the same
//! numbers. Every value goes through [`crate::report::format`].

use std::fmt::Write as _;

use serde_json::Value;

use crate::report::format::{MISSING, int, num, text, yes_no};

/// How a cell shows its value (missing values show as a dash, booleans as
/// yes/no, strings through [`text`]).
#[derive(Debug, Clone, Copy)]
pub enum Fmt {
    /// A number to this many significant digits ([`num`]).
    Num(usize),
    /// An integer with thousands separators.
    Int,
    /// A string (or a number to four significant digits).
    Text,
    /// A list of numbers to this many significant digits, `a, b`.
    List(usize),
    /// A range `[lo, hi]` to this many significant digits, `lo – hi`.
    Range(usize),
}

/// One column: its title, the key of the row object it shows, the format.
pub struct Col(pub &'static str, pub &'static str, pub Fmt);

pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The separator of a [`Fmt::Range`].
pub const RANGE: &str = " \u{2013} ";

/// The text a cell shows for `v`.
pub fn cell(v: Option<&Value>, fmt: Fmt) -> String {
    match v {
        None | Some(Value::Null) => MISSING.into(),
        Some(Value::Bool(b)) => yes_no(*b).into(),
        Some(Value::String(s)) => escape(&text(s)),
        Some(Value::Number(n)) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            match fmt {
                Fmt::Num(d) | Fmt::List(d) | Fmt::Range(d) => num(x, d),
                Fmt::Int if x.fract() == 0.0 && x.abs() < 9e15 => int(x as i64),
                Fmt::Int | Fmt::Text => num(x, 4),
            }
        }
        Some(Value::Array(items)) => {
            let (each, sep) = match fmt {
                Fmt::Range(d) => (Fmt::Num(d), RANGE),
                Fmt::List(d) => (Fmt::Num(d), ", "),
                other => (other, ", "),
            };
            items.iter().map(|x| cell(Some(x), each)).collect::<Vec<_>>().join(sep)
        }
        Some(other) => escape(&text(&other.to_string())),
    }
}

/// The value at `key` of `row`: a key, or a pointer below it if the key
/// holds a `/`.
pub fn at<'a>(row: &'a Value, key: &str) -> Option<&'a Value> {
    if key.contains('/') { row.pointer(&format!("/{key}")) } else { row.get(key) }
}

/// A cell showing `key` of `row`.
pub fn td(row: &Value, key: &str, fmt: Fmt) -> String {
    format!("<td data-key=\"{key}\">{}</td>", cell(at(row, key), fmt))
}

/// The opening of a row showing the object at `pointer` (of `file`, or of
/// `report.json` when `None`).
pub fn tr(file: Option<&str>, pointer: &str) -> String {
    match file {
        Some(f) => format!("<tr data-file=\"{}\" data-json=\"{pointer}\">", escape(f)),
        None => format!("<tr data-json=\"{pointer}\">"),
    }
}

/// The header row of `titles`.
pub fn head<'a>(titles: impl IntoIterator<Item = &'a str>) -> String {
    let mut s = String::from("<tr>");
    for t in titles {
        let _ = write!(s, "<th>{}</th>", escape(t));
    }
    s + "</tr>\n"
}

/// A table of the array at `pointer` of `root`, one row per element.
pub fn table(root: &Value, pointer: &str, cols: &[Col]) -> String {
    rows_table(None, root, pointer, cols)
}

/// [`table`] of a value read from `file` (a study's JSON, beside the page).
pub fn rows_table(file: Option<&str>, root: &Value, pointer: &str, cols: &[Col]) -> String {
    let mut s = String::from("<table>\n");
    s += &head(cols.iter().map(|c| c.0));
    if let Some(rows) = root.pointer(pointer).and_then(Value::as_array) {
        for (i, row) in rows.iter().enumerate() {
            s += &tr(file, &format!("{pointer}/{i}"));
            for c in cols {
                s += &td(row, c.1, c.2);
            }
            s += "</tr>\n";
        }
    }
    s + "</table>\n"
}

/// A two-column table of one object's keys.
pub fn kv_table(root: &Value, pointer: &str, cols: &[Col]) -> String {
    let obj = root.pointer(pointer).unwrap_or(&Value::Null);
    let mut s = String::from("<table>\n");
    for c in cols {
        let _ = writeln!(s, "{}<th>{}</th>{}</tr>", tr(None, pointer), escape(c.0), td(obj, c.1, c.2));
    }
    s + "</table>\n"
}

/// A figure from `figures/`, if it was drawn; the caption is HTML.
pub fn figure(s: &mut String, file: Option<&str>, alt: &str, caption: &str) {
    if let Some(f) = file {
        figure_at(s, &format!("figures/{f}"), alt, caption);
    }
}

/// A figure at `src`, relative to the page.
pub fn figure_at(s: &mut String, src: &str, alt: &str, caption: &str) {
    let _ = writeln!(
        s,
        "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>",
        escape(src),
        escape(alt),
        caption
    );
}

/// The string at `pointer`, if there is one.
pub fn str_at<'a>(v: &'a Value, pointer: &str) -> Option<&'a str> {
    v.pointer(pointer).and_then(Value::as_str)
}
