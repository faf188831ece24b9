//! The elastic sections of the page: error against run time (with where
//! FDEM stands against P1 at equal error) and convergence, per problem.

use std::fmt::Write as _;

use serde_json::Value;

use super::table::{Col, Fmt, escape, figure, str_at, table};
use crate::report::format::{int, num};

/// The problems of the report, in order.
pub fn problems(v: &Value) -> &[Value] {
    v.pointer("/elastic/problems").and_then(Value::as_array).map_or(&[], Vec::as_slice)
}

fn f(p: &Value, key: &str) -> f64 {
    p.get(key).and_then(Value::as_f64).unwrap_or(f64::NAN)
}

/// A sentence on where FDEM stands: its smallest displacement error, and
/// for each FDEM point the fastest P1 solution of either library with an
/// error at most as large (the libraries' recorded solve times).
pub fn standing(p: &Value) -> String {
    let empty = Vec::new();
    let fdem = p.get("fdem").and_then(Value::as_array).unwrap_or(&empty);
    let libraries = p.get("libraries").and_then(Value::as_array).unwrap_or(&empty);
    let Some(best) = fdem.iter().min_by(|a, b| f(a, "u_error_p2").total_cmp(&f(b, "u_error_p2"))) else {
        return String::new();
    };
    let mut ratios = Vec::new();
    let mut unmatched = 0;
    for q in fdem {
        let t = libraries
            .iter()
            .filter(|l| f(l, "u_error_p2") <= f(q, "u_error_p2"))
            .map(|l| f(l, "solve_seconds"))
            .min_by(f64::total_cmp);
        match t {
            Some(t) => ratios.push(f(q, "wall_seconds") / t),
            None => unmatched += 1,
        }
    }
    let mut s = format!(
        "FDEM's smallest displacement error is {} (level {}, beta = {}, {} steps, {} s).",
        num(f(best, "u_error_p2"), 3),
        num(f(best, "level"), 1),
        num(f(best, "beta"), 4),
        int(f(best, "steps") as i64),
        num(f(best, "wall_seconds"), 3)
    );
    if !ratios.is_empty() {
        ratios.sort_by(f64::total_cmp);
        let _ = write!(
            s,
            " For {} of its {} points a P1 solve on one of the same meshes reaches an error at least as small, \
             {} to {} times faster (the libraries' recorded solve times).",
            ratios.len(),
            fdem.len(),
            num(ratios[0], 2),
            num(ratios[ratios.len() - 1], 2)
        );
    }
    if unmatched > 0 {
        let _ = write!(s, " For {unmatched} points no P1 level of the data is as accurate.");
    }
    s
}

/// A sentence on the dashed lines: the same relaxations before nodal
/// masses, their steps and wall time in all against this run's.
pub fn before(p: &Value) -> String {
    let empty = Vec::new();
    let now = p.get("fdem").and_then(Value::as_array).unwrap_or(&empty);
    let then = p.get("fdem_before").and_then(Value::as_array).unwrap_or(&empty);
    if then.is_empty() || now.is_empty() {
        return String::new();
    }
    let sum = |pts: &[Value], key: &str| pts.iter().map(|q| f(q, key)).sum::<f64>();
    let nodal = now.iter().any(|q| q.get("damping").and_then(Value::as_str) == Some("nodal"));
    format!(
        "The dashed FDEM lines are the relaxations recorded before nodal masses (physical masses, local damping; \
         kinetic damping for the cantilever; verification/data/fdem-before.json): {} points, {} steps and {} s in \
         all, against {} steps and {} s for this run's {} points{}.",
        then.len(),
        int(sum(then, "steps") as i64),
        num(sum(then, "wall_seconds"), 3),
        int(sum(now, "steps") as i64),
        num(sum(now, "wall_seconds"), 3),
        now.len(),
        if nodal { " with nodal masses and kinetic damping" } else { "" }
    )
}

/// Error against run time, per problem.
pub fn time_section(s: &mut String, v: &Value) {
    *s += "<h2 id=\"time\">Error against run time</h2>\n<p>For each elastic reference problem \
          (<code>verification/data/problems.json</code>): FDEM relaxed with intact springs of stiffness \
          <code>k = beta E t</code> on each mesh level, its error against the fine P2 solution (sampled on the \
          level's mesh) plotted against its wall time, beside scikit-fem's and dolfinx's P1 on the same meshes. \
          FDEM's times are measured in this run; the libraries' are their assembly and solve times recorded in the \
          committed reference data, so the time axis compares orders of magnitude, not percentages. The P2 \
          solution is the reference itself (error zero by definition): its solve time is a vertical line.</p>\n";
    for (i, p) in problems(v).iter().enumerate() {
        let name = str_at(p, "/name").unwrap_or("?");
        let _ = writeln!(s, "<h3>{}</h3>", escape(name));
        let base = format!("/elastic/problems/{i}");
        if let Some(why) = str_at(p, "/skipped") {
            let _ = writeln!(s, "<p class=\"note\">FDEM {}. No error plot.</p>", escape(why));
            continue;
        }
        figure(
            s,
            str_at(p, "/figure_time"),
            &format!("{name} error against wall time"),
            "Relative L2 displacement error against the fine P2 solution, against wall time.",
        );
        let standing = standing(p);
        if !standing.is_empty() {
            let _ = writeln!(s, "<p>{}</p>", escape(&standing));
        }
        let before = before(p);
        if !before.is_empty() {
            let _ = writeln!(s, "<p>{}</p>", escape(&before));
        }
        let kinetic = p
            .get("fdem")
            .and_then(Value::as_array)
            .is_some_and(|pts| pts.iter().any(|q| q.get("damping").and_then(Value::as_str) == Some("kinetic")));
        if kinetic {
            *s += "<p class=\"note\">Relaxed by kinetic damping (every velocity zeroed at each peak of the kinetic \
                  energy): local damping does not relax this slender beam in a report's time. Where the ratio \
                  stops falling (by less than 5% over 100,000 steps) the relaxation ends above its tolerance, \
                  and its difference from P1 on the same mesh shows what that leaves.</p>\n";
        }
        *s += "<p>FDEM points:</p>\n";
        *s += &table(
            v,
            &format!("{base}/fdem"),
            &[
                Col("level", "level", Fmt::Int),
                Col("h, m", "h", Fmt::Num(3)),
                Col("elements", "elements", Fmt::Int),
                Col("beta", "beta", Fmt::Num(1)),
                Col("damping", "damping", Fmt::Text),
                Col("tolerance", "tol", Fmt::Num(1)),
                Col("ratio reached", "ratio", Fmt::Num(2)),
                Col("steps", "steps", Fmt::Int),
                Col("u error vs P2", "u_error_p2", Fmt::Num(4)),
                Col("stress error vs P2", "stress_error_p2", Fmt::Num(4)),
                Col("u difference from P1", "u_error_p1", Fmt::Num(4)),
                Col("stress difference from P1", "stress_error_p1", Fmt::Num(4)),
                Col("wall time, s", "wall_seconds", Fmt::Num(3)),
            ],
        );
        for fail in p.get("failures").and_then(Value::as_array).into_iter().flatten().filter_map(Value::as_str) {
            let _ = writeln!(s, "<p class=\"note\">Not converged: {}</p>", escape(&crate::report::format::text(fail)));
        }
        *s += "<p>P1 on the same meshes, and the fine P2 reference:</p>\n";
        *s += &table(
            v,
            &format!("{base}/libraries"),
            &[
                Col("library", "library", Fmt::Text),
                Col("version", "version", Fmt::Text),
                Col("level", "level", Fmt::Int),
                Col("h, m", "h", Fmt::Num(3)),
                Col("elements", "elements", Fmt::Int),
                Col("dofs", "dofs", Fmt::Int),
                Col("u error vs P2", "u_error_p2", Fmt::Num(4)),
                Col("stress error vs P2", "stress_error_p2", Fmt::Num(4)),
                Col("solve time, s", "solve_seconds", Fmt::Num(3)),
            ],
        );
        *s += &table(
            v,
            &format!("{base}/fine"),
            &[
                Col("library", "library", Fmt::Text),
                Col("version", "version", Fmt::Text),
                Col("element", "element", Fmt::Text),
                Col("h, m", "h", Fmt::Num(3)),
                Col("dofs", "dofs", Fmt::Int),
                Col("solve time, s", "solve_seconds", Fmt::Num(3)),
            ],
        );
    }
}

/// Convergence in h and in beta, per problem FDEM was run on.
pub fn convergence_section(s: &mut String, v: &Value) {
    *s += "<h2 id=\"convergence\">Convergence</h2>\n<p>Left: the error against the element size, for FDEM at each \
          spring stiffness and for P1. Right: FDEM's difference from P1 on the same (first) mesh against the spring \
          stiffness, which the spring compliance makes <code>C / beta</code>. Slopes are least-squares fits of \
          log(error) against log(h) or log(beta).</p>\n";
    for (i, p) in problems(v).iter().enumerate() {
        if str_at(p, "/skipped").is_some() {
            continue;
        }
        let name = str_at(p, "/name").unwrap_or("?");
        let _ = writeln!(s, "<h3>{}</h3>", escape(name));
        figure(
            s,
            str_at(p, "/figure_convergence"),
            &format!("{name} convergence"),
            "Error against element size (left) and spring stiffness (right).",
        );
        *s += &table(
            v,
            &format!("/elastic/problems/{i}/slopes"),
            &[
                Col("in", "variable", Fmt::Text),
                Col("held", "fixed", Fmt::Text),
                Col("code", "code", Fmt::Text),
                Col("against", "against", Fmt::Text),
                Col("points", "points", Fmt::Int),
                Col("u slope", "u_slope", Fmt::Num(3)),
                Col("stress slope", "stress_slope", Fmt::Num(3)),
                Col("expected", "expected", Fmt::Text),
            ],
        );
    }
}
