//! The comparison report: every figure the page links exists
//! and is a non-empty PNG, every number in the page's tables is the
//! number `report.json` (or the study file the row names) holds at the
//! row's JSON pointer and the cell's key (to the digits shown), and the
//! page's text is for people (no `Some(`, `None`, `true`, `false`, no
//! float of seven or more significant digits). Checked on a quick report
//! written to a temporary folder, and on the committed `reports/`.

use std::path::{Path, PathBuf};

use fdem_verification::report::elastic::Damping;
use fdem_verification::report::format::{MISSING, text, unreadable};
use fdem_verification::report::html::table::{RANGE, at};
use fdem_verification::report::html::{render, visible_text};
use fdem_verification::report::{Config, Silent, generate, json, studies};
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

/// One table cell of the page: the file its row shows (`None` for
/// `report.json`), the row's pointer, the cell's key, the text shown.
struct Cell {
    file: Option<String>,
    pointer: String,
    key: String,
    text: String,
}

/// The value of attribute `name` in the tag text `tag`.
fn attr(tag: &str, name: &str) -> Option<String> {
    let at = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    let end = tag[at..].find('"').expect("closed attribute");
    Some(tag[at..at + end].to_string())
}

/// Every keyed table cell of the page.
fn cells(html: &str) -> Vec<Cell> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(i) = rest.find("<tr ") {
        rest = &rest[i..];
        let tag_end = rest.find('>').expect("closed row tag");
        let tag = &rest[..tag_end];
        let row_end = rest.find("</tr>").expect("closed row");
        if let Some(pointer) = attr(tag, "data-json") {
            let file = attr(tag, "data-file");
            let mut row = &rest[tag_end..row_end];
            while let Some(j) = row.find("<td data-key=\"") {
                row = &row[j + 14..];
                let k = row.find('"').expect("closed key");
                let key = row[..k].to_string();
                let open = row.find('>').expect("cell opens") + 1;
                let close = row.find("</td>").expect("cell closes");
                out.push(Cell {
                    file: file.clone(),
                    pointer: pointer.clone(),
                    key,
                    text: row[open..close].to_string(),
                });
                row = &row[close..];
            }
        }
        rest = &rest[row_end..];
    }
    out
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<").replace("&gt;", ">").replace("&quot;", "\"").replace("&amp;", "&")
}

/// Half a unit in the last digit shown by `text` (a plain or scientific
/// number, thousands separators removed).
fn half_unit(text: &str) -> f64 {
    let (mantissa, exp) = match text.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().expect("exponent")),
        None => (text, 0),
    };
    let decimals = mantissa.split_once('.').map(|(_, d)| d.len() as i32).unwrap_or(0);
    0.5 * 10f64.powi(exp - decimals)
}

/// Whether the shown `text` is the JSON value `v`: a number to the digits
/// shown, a string as the page's text shows it, a list or a range item by
/// item.
fn agrees(v: Option<&Value>, text_shown: &str) -> Result<(), String> {
    let shown = unescape(text_shown);
    match v {
        None | Some(Value::Null) => (shown == MISSING).then_some(()).ok_or(format!("shows {shown:?} for a null")),
        Some(Value::Bool(b)) => {
            (shown == if *b { "yes" } else { "no" }).then_some(()).ok_or(format!("shows {shown:?} for {b}"))
        }
        Some(Value::String(s)) => (text(s) == shown).then_some(()).ok_or(format!("shows {shown:?} for {s:?}")),
        Some(Value::Number(n)) => {
            let want = n.as_f64().expect("a number");
            let plain = shown.replace(',', "");
            let got: f64 = plain.parse().map_err(|_| format!("shows {shown:?} for the number {want}"))?;
            let tol = half_unit(&plain) * (1.0 + 1e-9) + 1e-12 * want.abs();
            ((got - want).abs() <= tol).then_some(()).ok_or(format!("shows {shown} for {want:e} (tolerance {tol:e})"))
        }
        Some(Value::Array(items)) => {
            let parts: Vec<&str> =
                if shown.contains(RANGE) { shown.split(RANGE).collect() } else { shown.split(", ").collect() };
            if parts.len() != items.len() {
                return Err(format!("shows {shown:?} for {} items", items.len()));
            }
            items.iter().zip(parts).try_for_each(|(x, t)| agrees(Some(x), t))
        }
        Some(other) => Err(format!("a table shows the JSON value {other}, which is neither number nor string")),
    }
}

/// The mismatches between the page's tables and the JSON (`report`, and
/// the files of `dir` that rows name); panics if the page has no table
/// cells at all.
fn mismatches(html: &str, report: &Value, dir: Option<&Path>) -> Vec<String> {
    let cells = cells(html);
    assert!(cells.len() > 20, "the page has only {} table cells", cells.len());
    let mut files: Vec<(String, Value)> = Vec::new();
    let mut bad = Vec::new();
    for c in cells {
        let root = match (&c.file, dir) {
            (None, _) => report,
            (Some(f), Some(d)) => {
                if !files.iter().any(|(n, _)| n == f) {
                    let text = std::fs::read_to_string(d.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
                    files.push((f.clone(), serde_json::from_str(&text).unwrap_or_else(|e| panic!("{f}: {e}"))));
                }
                &files.iter().find(|(n, _)| n == f).expect("just read").1
            }
            (Some(f), None) => {
                bad.push(format!("{f}{}: a row of a file with no folder to read it from", c.pointer));
                continue;
            }
        };
        let name = c.file.as_deref().unwrap_or("report.json");
        match root.pointer(&c.pointer) {
            None => bad.push(format!("{name}{}: no such JSON value", c.pointer)),
            Some(row) => {
                if let Err(e) = agrees(at(row, &c.key), &c.text) {
                    bad.push(format!("{name}{}/{}: {e}", c.pointer, c.key));
                }
            }
        }
    }
    bad
}

/// What of the page's text a person should not have to read.
fn unreadable_text(html: &str) -> Vec<String> {
    unreadable(&visible_text(html))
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
    let bad = mismatches(&html, &report, Some(dir));
    assert!(bad.is_empty(), "{} table cells differ from report.json:\n{}", bad.len(), bad.join("\n"));
    let bad = unreadable_text(&html);
    assert!(bad.is_empty(), "the page shows {} raw values:\n{}", bad.len(), bad.join("\n"));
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
    // The cantilever, relaxed with nodal masses and kinetic damping, is
    // FDEM on P1's triangles plus the spring compliance C / beta (C about
    // 1, at beta = 1e3): within 2e-3 of P1 on the same mesh, as
    // `tests/reference/cantilever.rs` asserts on every level; its
    // relaxations before nodal masses stand beside it.
    let cantilever = report.elastic.problems.iter().find(|p| p.name == "cantilever").expect("the cantilever");
    let point = cantilever.fdem.first().expect("the cantilever was relaxed");
    assert_eq!(point.damping, Damping::Nodal);
    assert!(!cantilever.fdem_before.is_empty(), "no recorded relaxations before nodal masses");
    assert!(html.contains("before nodal masses"), "the page does not say what the dashed lines are");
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

fn committed_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("reports")
}

#[test]
fn committed_report_links_existing_figures_and_shows_the_json_numbers() {
    let dir = committed_dir();
    let (html, json) = check(&dir);
    assert_eq!(json["mode"], "full", "the committed report is not a full one");
    // The summary, the studies and the performance section are there.
    for part in
        ["id=\"summary\"", "mesh-sensitivity-wings.png", "data-file=\"rate-sensitivity.json\"", "performance.png"]
    {
        assert!(html.contains(part), "the committed page has no {part}");
    }
}

/// The page the committed `report.json` renders to (with the committed
/// studies) is for people, and its tables show the JSON's numbers.
#[test]
fn the_committed_report_renders_for_people() {
    let dir = committed_dir();
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).expect("report.json")).expect("JSON");
    let page = render(&report, &studies::read(&dir));
    let bad = unreadable_text(&page);
    assert!(bad.is_empty(), "the page shows {} raw values:\n{}", bad.len(), bad.join("\n"));
    let bad = mismatches(&page, &report, Some(&dir));
    assert!(bad.is_empty(), "{} table cells differ from the JSON:\n{}", bad.len(), bad.join("\n"));
    // A page that showed the JSON's own forms would be caught.
    assert_eq!(unreadable_text("<p>step Some(244), finite: true, ratio 2.255973186038317e2</p>").len(), 3);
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
    assert!(mismatches(&page("4400", "2.476e-2"), &json, None).is_empty());
    assert!(mismatches(&page("4,400", "2.476e-2"), &json, None).is_empty());
    assert_eq!(mismatches(&page("4401", "2.476e-2"), &json, None).len(), 6);
    assert_eq!(mismatches(&page("4400", "2.477e-2"), &json, None).len(), 6);
    assert!(
        mismatches(&page("4400", "2.48e-2"), &json, None).is_empty(),
        "a value shown with fewer digits is the same"
    );

    // A row of a study's file is read from that file.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-cells");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("study.json"), r#"{"cases": [{"angles": [84.43, null], "load": [60.4, 101.4]}]}"#).unwrap();
    let study = |angles: &str, load: &str| {
        format!(
            "<tr data-file=\"study.json\" data-json=\"/cases/0\"><td data-key=\"angles\">{angles}</td>\
             <td data-key=\"load\">{load}</td></tr>"
        )
        .repeat(11)
    };
    let (dash, range) = (MISSING, RANGE);
    assert!(mismatches(&study(&format!("84.4, {dash}"), &format!("60.4{range}101.4")), &json, Some(&dir)).is_empty());
    assert_eq!(mismatches(&study(&format!("84.5, {dash}"), &format!("60.4{range}101.4")), &json, Some(&dir)).len(), 11);
    assert_eq!(mismatches(&study("84.4", &format!("60.4{range}101.4")), &json, Some(&dir)).len(), 11);

    let mut other = json.clone();
    other["rows"][0]["wall_seconds"] = 9.0.into();
    other["performance"]["rows"][0] = 2.0.into();
    assert!(json::compare(&json, &other, 0.0).is_empty(), "timings are compared");
    other["rows"][0]["steps"] = 4401.into();
    assert_eq!(json::compare(&json, &other, 0.0).len(), 1);
}

/// The scenes run side by side give, in the order asked, every number
/// but the timings that each gives alone: two quick single-flaw runs of
/// different lengths, on a pool of two threads (each scene steps on one
/// thread while the other runs, then on both). A scene whose edit does
/// not apply is refused, by name, before any scene runs.
#[test]
fn scenes_side_by_side_give_what_each_gives_alone() {
    use fdem_verification::report::scenes::{load, run, run_all};
    let quick = Config::quick().unwrap_or_else(|e| panic!("{e}"));
    let long = quick.scenes[0].clone();
    let short = fdem_verification::report::scenes::SceneRun { steps: Some(700), ..long.clone() };
    let runs = [long, short];
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().expect("a pool");
    let together = pool.install(|| run_all(&runs, &Silent)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(together.len(), 2);
    for (r, (result, data)) in runs.iter().zip(&together) {
        let scene = load(r).unwrap_or_else(|e| panic!("{e}"));
        let (alone, alone_data) = run(r, &scene, &Silent, &|_| {}).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(result.steps, r.steps.expect("steps"), "a result out of order");
        let (a, b) = (serde_json::to_value(result).unwrap(), serde_json::to_value(&alone).unwrap());
        let diffs = json::compare(&a, &b, 0.0);
        assert!(diffs.is_empty(), "side by side against alone:\n{}", diffs.join("\n"));
        let bits = |d: &fdem_verification::report::scenes::SceneData| {
            d.snapshots.iter().flat_map(|s| s.pos.iter().flatten().map(|x| x.to_bits())).collect::<Vec<_>>()
        };
        assert!(!data.snapshots.is_empty() && bits(data) == bits(&alone_data), "snapshots differ");
    }
    let mut bad = runs.clone();
    bad[1].edits.push(("no such text".into(), "x".into()));
    let Err(err) = pool.install(|| run_all(&bad, &Silent)) else { panic!("a bad edit was not refused") };
    let err = err.to_string();
    assert!(err.contains("single-flaw") && err.contains("no such text"), "{err}");
}
