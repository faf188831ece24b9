//! The summary at the top of the page: per elastic problem FDEM's most
//! accurate point beside scikit-fem's and dolfinx's P1 on the same mesh,
//! per fracture scene its crack events and peak. Every cell is read from
//! the values the sections below show (its key a pointer below the row's
//! problem or scene), nothing is measured for it.

use std::fmt::Write as _;

use serde_json::Value;

use super::elastic::problems;
use super::scenes::scenes;
use super::table::{Fmt, escape, head, str_at, td, tr};
use crate::report::format::MISSING;

/// The index of the first element of the array at `key` of `v` that
/// `pick` accepts.
fn find(v: &Value, key: &str, pick: impl Fn(&Value) -> bool) -> Option<usize> {
    v.get(key).and_then(Value::as_array)?.iter().position(pick)
}

fn elastic(s: &mut String, v: &Value) {
    const LIBRARIES: [&str; 2] = ["scikit-fem", "dolfinx"];
    *s += "<p>Each elastic problem at FDEM's most accurate point (its smallest displacement error against the fine \
          P2 solution over the levels and spring stiffnesses run), beside P1 of scikit-fem and of dolfinx on the \
          same mesh. Errors are relative L2 norms; FDEM's wall time is measured in this run, the libraries' are \
          the assembly and solve times recorded with the reference data.</p>\n<table>\n";
    let _ = writeln!(
        s,
        "<tr><th></th><th colspan=\"7\">FDEM</th>{}</tr>",
        LIBRARIES.map(|l| format!("<th colspan=\"2\">{l} P1, same mesh</th>")).concat()
    );
    s.push_str(&head([
        "problem",
        "level",
        "elements",
        "beta",
        "u error vs P2",
        "stress error vs P2",
        "u difference from P1",
        "wall time, s",
        "u error vs P2",
        "solve time, s",
        "u error vs P2",
        "solve time, s",
    ]));
    for (i, p) in problems(v).iter().enumerate() {
        s.push_str(&tr(None, &format!("/elastic/problems/{i}")));
        s.push_str(&td(p, "name", Fmt::Text));
        let err = |q: &Value| q.get("u_error_p2").and_then(Value::as_f64).unwrap_or(f64::INFINITY);
        let best = p
            .get("fdem")
            .and_then(Value::as_array)
            .and_then(|pts| (0..pts.len()).min_by(|&a, &b| err(&pts[a]).total_cmp(&err(&pts[b]))));
        let (Some(k), None) = (best, str_at(p, "/skipped")) else {
            let why = str_at(p, "/skipped").unwrap_or("no FDEM point");
            let _ = writeln!(s, "<td colspan=\"11\">FDEM {}</td></tr>", escape(why));
            continue;
        };
        for (key, fmt) in [
            ("level", Fmt::Int),
            ("elements", Fmt::Int),
            ("beta", Fmt::Num(1)),
            ("u_error_p2", Fmt::Num(3)),
            ("stress_error_p2", Fmt::Num(3)),
            ("u_error_p1", Fmt::Num(3)),
            ("wall_seconds", Fmt::Num(3)),
        ] {
            s.push_str(&td(p, &format!("fdem/{k}/{key}"), fmt));
        }
        let level = p.pointer(&format!("/fdem/{k}/level")).cloned().unwrap_or(Value::Null);
        for lib in LIBRARIES {
            let on_level = |l: &Value| l.get("library").and_then(Value::as_str) == Some(lib) && l["level"] == level;
            match find(p, "libraries", on_level) {
                Some(j) => {
                    s.push_str(&td(p, &format!("libraries/{j}/u_error_p2"), Fmt::Num(3)));
                    s.push_str(&td(p, &format!("libraries/{j}/solve_seconds"), Fmt::Num(3)));
                }
                None => {
                    let _ = write!(s, "<td>{MISSING}</td><td>{MISSING}</td>");
                }
            }
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</table>\n");
}

fn fracture(s: &mut String, v: &Value) {
    let list: Vec<(usize, &Value)> = scenes(v)
        .iter()
        .enumerate()
        .filter(|(_, sc)| sc.get("fracture").and_then(Value::as_bool) == Some(true))
        .collect();
    if list.is_empty() {
        return;
    }
    *s += "<p>The paper's cases: wing-crack onset (the first tensile break at a flaw tip), coalescence through the \
          rock bridge where the scene has two flaws, and the peak of the platen stress, each beside what the paper \
          reports (the sections below give the wings and the figures).</p>\n<table>\n";
    s.push_str(
        "<tr><th></th><th colspan=\"4\">wing onset</th><th colspan=\"3\">coalescence</th>\
         <th colspan=\"2\">peak</th><th></th></tr>\n",
    );
    s.push_str(&head([
        "scene",
        "step",
        "platen load, N",
        "paper",
        "agrees",
        "step",
        "paper",
        "agrees",
        "platen stress, kPa",
        "step",
        "wall time, s",
    ]));
    for (i, sc) in list {
        s.push_str(&tr(None, &format!("/scenes/{i}")));
        s.push_str(&td(sc, "name", Fmt::Text));
        let event = |prefix: &str| {
            find(sc, "events", |e| e.get("quantity").and_then(Value::as_str).is_some_and(|q| q.starts_with(prefix)))
        };
        let cells = |s: &mut String, k: Option<usize>, keys: &[(&str, Fmt)]| match k {
            Some(k) => {
                for (key, fmt) in keys {
                    s.push_str(&td(sc, &format!("events/{k}/{key}"), *fmt));
                }
            }
            None => s.push_str(&format!("<td>{MISSING}</td>").repeat(keys.len())),
        };
        cells(s, event("wing onset"), &[("value", Fmt::Int)]);
        cells(s, event("platen load at onset"), &[("value", Fmt::Num(4))]);
        cells(s, event("wing onset"), &[("paper", Fmt::Text), ("agrees", Fmt::Text)]);
        match event("coalescence through") {
            Some(k) => cells(s, Some(k), &[("value", Fmt::Int), ("paper", Fmt::Text), ("agrees", Fmt::Text)]),
            None => s.push_str(&format!("<td colspan=\"3\">{MISSING} (one flaw)</td>")),
        }
        s.push_str(&td(sc, "peak_stress_kpa", Fmt::Num(4)));
        s.push_str(&td(sc, "peak_step", Fmt::Int));
        s.push_str(&td(sc, "wall_seconds", Fmt::Num(3)));
        s.push_str("</tr>\n");
    }
    s.push_str("</table>\n");
}

pub fn section(s: &mut String, v: &Value) {
    *s += "<h2 id=\"summary\">Summary</h2>\n";
    elastic(s, v);
    fracture(s, v);
}
