//! The comparison report: every figure the page links exists
//! and is a non-empty PNG, and every number in the page's tables is the
//! number `report.json` holds at the row's JSON pointer and the cell's key
//! (to the digits shown). Checked on a quick report written to a temporary
//! folder, and on the committed `reports/`.

use std::path::{Path, PathBuf};

use fdem_verification::report::elastic::Damping;
use fdem_verification::report::{Config, Silent, generate, json};
use serde_json::Value;

/// The local links of a page: `src` and `href` values that are not
/// anchors, data or absolute URLs.
fn links(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for attr in ["src=\"", "href=\""] {
        let mut rest = html;
        while let Some(i) = rest.find(attr) {
            rest = &rest[i + attr.len()..];
            let end = rest.find('"').expect("closed attribute");
            let link = &rest[..end];
            if !(link.starts_with('#') || link.starts_with("data:") || link.contains("://")) {
                out.push(link.to_string());
            }
        }
    }
    out
}

/// Every table cell of the page: (row pointer, key, shown text).
fn cells(html: &str) -> Vec<(String, String, String)> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(i) = rest.find("<tr data-json=\"") {
        rest = &rest[i + 15..];
        let end = rest.find('"').expect("closed pointer");
        let pointer = rest[..end].to_string();
        let row_end = rest.find("</tr>").expect("closed row");
        let mut row = &rest[..row_end];
        while let Some(j) = row.find("<td data-key=\"") {
            row = &row[j + 14..];
            let k = row.find('"').expect("closed key");
            let key = row[..k].to_string();
            let open = row.find('>').expect("cell opens") + 1;
            let close = row.find("</td>").expect("cell closes");
            out.push((pointer.clone(), key, row[open..close].to_string()));
            row = &row[close..];
        }
        rest = &rest[row_end..];
    }
    out
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<").replace("&gt;", ">").replace("&quot;", "\"").replace("&amp;", "&")
}

/// Half a unit in the last digit shown by `text` (a plain or scientific
/// number).
fn half_unit(text: &str) -> f64 {
    let (mantissa, exp) = match text.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().expect("exponent")),
        None => (text, 0),
    };
    let decimals = mantissa.split_once('.').map(|(_, d)| d.len() as i32).unwrap_or(0);
    0.5 * 10f64.powi(exp - decimals)
}

/// Whether the shown `text` is the JSON value `v`.
fn agrees(v: Option<&Value>, text: &str) -> Result<(), String> {
    let text = unescape(text);
    match v {
        None | Some(Value::Null) => (text == "-").then_some(()).ok_or(format!("shows {text:?} for a null")),
        Some(Value::Bool(b)) => {
            (text == if *b { "yes" } else { "no" }).then_some(()).ok_or(format!("shows {text:?} for {b}"))
        }
        Some(Value::String(s)) => (*s == text).then_some(()).ok_or(format!("shows {text:?} for {s:?}")),
        Some(Value::Number(n)) => {
            let want = n.as_f64().expect("a number");
            let got: f64 = text.parse().map_err(|_| format!("shows {text:?} for the number {want}"))?;
            let tol = half_unit(&text) * (1.0 + 1e-9) + 1e-12 * want.abs();
            ((got - want).abs() <= tol).then_some(()).ok_or(format!("shows {text} for {want:e} (tolerance {tol:e})"))
        }
        Some(other) => Err(format!("a table shows the JSON value {other}, which is neither number nor string")),
    }
}

/// The mismatches between the page's tables and the JSON; panics if the
/// page has no table cells at all.
fn mismatches(html: &str, report: &Value) -> Vec<String> {
    let cells = cells(html);
    assert!(cells.len() > 20, "the page has only {} table cells", cells.len());
    let mut bad = Vec::new();
    for (pointer, key, text) in cells {
        match report.pointer(&pointer) {
            None => bad.push(format!("{pointer}: no such JSON value")),
            Some(row) => {
                if let Err(e) = agrees(row.get(&key), &text) {
                    bad.push(format!("{pointer}/{key}: {e}"));
                }
            }
        }
    }
    bad
}

/// Read a report folder, check its links and its numbers.
fn check(dir: &Path) -> (String, Value) {
    let html = std::fs::read_to_string(dir.join("index.html")).expect("index.html");
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).expect("report.json")).expect("JSON");
    let links = links(&html);
    let figures: Vec<&String> = links.iter().filter(|l| l.starts_with("figures/")).collect();
    assert!(figures.len() >= 5, "the page links only {} figures", figures.len());
    for l in &links {
        let p = dir.join(l);
        let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: linked from index.html: {e}", p.display()));
        assert!(!bytes.is_empty(), "{} is empty", p.display());
        if l.ends_with(".png") {
            assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "{} is not a PNG", p.display());
            assert!(bytes.len() > 2000, "{} holds only {} bytes", p.display(), bytes.len());
        }
    }
    let bad = mismatches(&html, &report);
    assert!(bad.is_empty(), "{} table cells differ from report.json:\n{}", bad.len(), bad.join("\n"));
    (html, report)
}

fn quick_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-quick")
}

#[test]
fn quick_report_links_existing_figures_and_shows_the_json_numbers() {
    let dir = quick_dir();
    let _ = std::fs::remove_dir_all(&dir);
    let report =
        generate(&Config::quick().unwrap_or_else(|e| panic!("{e}")), &dir, &Silent).unwrap_or_else(|e| panic!("{e}"));
    let (html, json) = check(&dir);
    // The cantilever, relaxed by kinetic damping, is FDEM on P1's
    // triangles plus the spring compliance C / beta (C about 1, at beta =
    // 1e3): within 2e-3 of P1 on the same mesh, as
    // `tests/reference/cantilever.rs` asserts on every level.
    let cantilever = report.elastic.problems.iter().find(|p| p.name == "cantilever").expect("the cantilever");
    let point = cantilever.fdem.first().expect("the cantilever was relaxed");
    assert_eq!(point.damping, Damping::Kinetic);
    assert!(point.u_error_p1 < 2e-3, "the cantilever's FDEM field is {:.3e} from P1", point.u_error_p1);
    assert!(html.contains("cantilever-error-time.png"), "the cantilever has no error plot");
    // The scene with breaks has its crack section.
    assert!(html.contains("single-flaw-cracks.png") && html.contains("single-flaw-breaks.png"));
    let scene = &report.scenes[0];
    assert!(scene.breaks_tension + scene.breaks_shear > 0, "the quick scene broke no spring");
    assert_eq!(json.pointer("/scenes/0/breaks_tension").and_then(Value::as_u64), Some(scene.breaks_tension as u64));
    // A report drawn again over an old one removes the old report's
    // figures but keeps the study programs' (a report that deleted them
    // once lost `mesh-sample-wings.png`).
    let again_figures = dir.join("again").join("figures");
    std::fs::create_dir_all(&again_figures).unwrap();
    let png = std::fs::read(dir.join("figures").join("single-flaw-cracks.png")).unwrap();
    let (study, stale) = (again_figures.join("mesh-sample-wings.png"), again_figures.join("gone-wings.png"));
    std::fs::write(&study, &png).unwrap();
    std::fs::write(&stale, &png).unwrap();
    // The report's numbers that are not timings repeat exactly.
    let again = generate(&Config::quick().unwrap_or_else(|e| panic!("{e}")), &dir.join("again"), &Silent)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(study.is_file(), "the report deleted a study program's figure");
    assert!(!stale.exists(), "the report kept a figure of an earlier report");
    let (a, b) = (serde_json::to_value(&report).unwrap(), serde_json::to_value(&again).unwrap());
    let diffs = json::compare(&a, &b, 0.0);
    assert!(diffs.is_empty(), "two quick reports differ:\n{}", diffs.join("\n"));
}

#[test]
fn committed_report_links_existing_figures_and_shows_the_json_numbers() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("reports");
    let (_, json) = check(&dir);
    assert_eq!(json["mode"], "full", "the committed report is not a full one");
}

/// The table check and the comparison can fail: a changed digit in the
/// page, or a changed non-timing number in the JSON, is found; a changed
/// timing is not.
#[test]
fn the_checks_catch_a_changed_number() {
    let json: Value = serde_json::json!({
        "rows": [{ "steps": 4400, "u_error_p2": 2.476e-2, "wall_seconds": 1.25, "name": "a<b" }],
        "performance": { "rows": [1.0] }
    });
    let row = |steps: &str, err: &str| {
        format!(
            "<tr data-json=\"/rows/0\"><td data-key=\"steps\">{steps}</td><td data-key=\"u_error_p2\">{err}</td>\
             <td data-key=\"wall_seconds\">1.250</td><td data-key=\"name\">a&lt;b</td></tr>"
        )
    };
    let page = |steps: &str, err: &str| row(steps, err).repeat(6);
    assert!(mismatches(&page("4400", "2.476e-2"), &json).is_empty());
    assert_eq!(mismatches(&page("4401", "2.476e-2"), &json).len(), 6);
    assert_eq!(mismatches(&page("4400", "2.477e-2"), &json).len(), 6);
    assert!(mismatches(&page("4400", "2.48e-2"), &json).is_empty(), "a value shown with fewer digits is the same");

    let mut other = json.clone();
    other["rows"][0]["wall_seconds"] = 9.0.into();
    other["performance"]["rows"][0] = 2.0.into();
    assert!(json::compare(&json, &other, 0.0).is_empty(), "timings are compared");
    other["rows"][0]["steps"] = 4401.into();
    assert_eq!(json::compare(&json, &other, 0.0).len(), 1);
}
