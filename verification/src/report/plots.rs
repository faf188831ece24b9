//! The report's charts, drawn with plotters into PNG files: error against
//! wall time and the convergence plots of the elastic problems, platen
//! stress against strain and the cumulative break count of the scenes,
//! the benchmark throughputs, and the mesh studies' loads and angles
//! against element size. The scene charts are drawn by the solver's
//! own [`fdem::plot`], as `fdem plot` draws them for a user's run. Text
//! comes from the font bundled with the solver
//! (`solver/assets/DejaVuSans.ttf`, registered by [`register_font`]):
//! nothing depends on the fonts of the machine or of the viewer.

use std::ops::Range;
use std::path::Path;

pub use fdem::plot::{SHEAR, TENSION, series_legend};
use plotters::coord::combinators::IntoLogRange;
use plotters::prelude::*;
use serde_json::Value;

use super::ReportError;
use super::bench::Performance;
use super::elastic::ElasticResult;
use super::scenes::{MTS_WING_ANGLE, SceneData, SceneResult};
use super::studies::{FIGURE, Kind, Studies};

/// Make the bundled font plotters' `sans-serif`.
pub fn register_font() -> Result<(), ReportError> {
    fdem::plot::register_font().map_err(|_| ReportError::Font)
}

/// Series colours (colour-blind safe, after Okabe and Ito).
pub const COLOURS: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

pub(super) fn fig_err<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> ReportError + '_ {
    move |e| ReportError::figure(path, e)
}

/// A log range covering `values` (the positive ones), out to whole
/// decades so that every axis has at least two labelled decades.
fn log_range(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| *v > 0.0 && v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return 0.1..10.0;
    }
    let (a, b) = ((lo / 1.3).log10().floor(), (hi * 1.3).log10().ceil());
    // A hair wider, so that rounding in powf never drops the end labels.
    0.999 * 10f64.powf(a)..1.001 * 10f64.powf(b.max(a + 1.0))
}

/// One series of a log-log chart.
struct Series {
    label: String,
    points: Vec<(f64, f64)>,
    colour: RGBColor,
    /// Draw the line through the points (else markers only).
    line: bool,
    dashed: bool,
}

/// Labels of a log axis: the 1, 2 and 5 of each decade (the others blank).
fn log_label(v: &f64) -> String {
    let m = v / 10f64.powf(v.log10().floor());
    if [1.0, 2.0, 5.0, 10.0].iter().any(|k| (m - k).abs() < 1e-6 * k) { format!("{v:.0e}") } else { String::new() }
}

/// Width of the legend column right of a chart, px.
const LEGEND: u32 = 250;

/// A legend in its own column: a marker or a line, then the label.
fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[(String, RGBColor, bool)],
) -> Result<(), String> {
    let style = ("sans-serif", 13).into_font();
    for (i, (label, colour, line)) in entries.iter().enumerate() {
        let y = 50 + 22 * i as i32;
        if *line {
            area.draw(&PathElement::new(vec![(4, y), (22, y)], colour.stroke_width(2))).map_err(|e| e.to_string())?;
        } else {
            area.draw(&Circle::new((13, y), 4, colour.filled())).map_err(|e| e.to_string())?;
        }
        area.draw(&Text::new(label.clone(), (28, y - 7), style.clone())).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// A log-log chart of `series` in `area`, its legend in a column on the
/// right; `verticals` are labelled vertical lines (x, label).
fn loglog<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    caption: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[Series],
    verticals: &[(f64, String, RGBColor)],
) -> Result<(), String> {
    let (w, _) = area.dim_in_pixel();
    let (area, side) = area.split_horizontally(w.saturating_sub(LEGEND));
    let xr = log_range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)).chain(verticals.iter().map(|v| v.0)));
    let yr = log_range(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
    let mut chart = ChartBuilder::on(&area)
        .caption(caption, ("sans-serif", 17))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(xr.clone().log_scale(), yr.clone().log_scale())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&log_label)
        .y_label_formatter(&log_label)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())?;
    let mut entries = Vec::new();
    for (x, label, colour) in verticals {
        chart
            .draw_series(DashedLineSeries::new(vec![(*x, yr.start), (*x, yr.end)], 6, 4, colour.stroke_width(1)))
            .map_err(|e| e.to_string())?;
        entries.push((label.clone(), *colour, true));
    }
    for s in series {
        let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(|p| p.0 > 0.0 && p.1 > 0.0).collect();
        if pts.is_empty() {
            continue;
        }
        let c = s.colour;
        if s.line && pts.len() > 1 {
            if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts.clone(), 5, 3, c.stroke_width(2)))
                    .map_err(|e| e.to_string())?;
            } else {
                chart.draw_series(LineSeries::new(pts.clone(), c.stroke_width(2))).map_err(|e| e.to_string())?;
            }
        }
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled()))).map_err(|e| e.to_string())?;
        entries.push((s.label.clone(), c, false));
    }
    legend(&side, &entries)
}

/// The error-against-time and convergence figures of each problem FDEM
/// was run on.
pub fn elastic_figures(e: &mut ElasticResult, dir: &Path) -> Result<(), ReportError> {
    for p in &mut e.problems {
        if p.fdem.is_empty() {
            continue;
        }
        let mut betas: Vec<f64> = p.fdem.iter().map(|q| q.beta).collect();
        betas.sort_by(f64::total_cmp);
        betas.dedup();
        let libs = ["scikit-fem", "dolfinx"];
        // Error against wall time.
        let mut series = Vec::new();
        for (i, &b) in betas.iter().enumerate() {
            series.push(Series {
                label: format!("FDEM, beta = {b:e}"),
                points: p.fdem.iter().filter(|q| q.beta == b).map(|q| (q.wall_seconds, q.u_error_p2)).collect(),
                colour: COLOURS[i % 4],
                line: true,
                dashed: false,
            });
            let before: Vec<(f64, f64)> =
                p.fdem_before.iter().filter(|q| q.beta == b).map(|q| (q.wall_seconds, q.u_error_p2)).collect();
            if !before.is_empty() {
                series.push(Series {
                    label: format!("FDEM before nodal masses, beta = {b:e}"),
                    points: before,
                    colour: COLOURS[i % 4],
                    line: true,
                    dashed: true,
                });
            }
        }
        for (i, lib) in libs.iter().enumerate() {
            series.push(Series {
                label: format!("{lib} P1"),
                points: p
                    .libraries
                    .iter()
                    .filter(|l| l.library == *lib)
                    .map(|l| (l.solve_seconds, l.u_error_p2))
                    .collect(),
                colour: COLOURS[4 + i],
                line: true,
                dashed: true,
            });
        }
        let verticals: Vec<(f64, String, RGBColor)> = p
            .fine
            .iter()
            .enumerate()
            .map(|(i, f)| (f.solve_seconds, format!("{} {} reference solve", f.library, f.element), COLOURS[4 + i]))
            .collect();
        let name = format!("{}-error-time.png", p.name);
        let path = dir.join(&name);
        {
            let root = BitMapBackend::new(&path, (1000, 560)).into_drawing_area();
            root.fill(&WHITE).map_err(fig_err(&path))?;
            loglog(
                &root,
                &format!("{}: displacement error against wall time", p.name),
                "wall time, s",
                "relative L2 displacement error vs fine P2",
                &series,
                &verticals,
            )
            .map_err(fig_err(&path))?;
            root.present().map_err(fig_err(&path))?;
        }
        p.figure_time = Some(name);

        // Convergence: in h (left), in beta (right).
        let mut in_h = Vec::new();
        for (i, &b) in betas.iter().enumerate() {
            let pts: Vec<(f64, f64)> = p.fdem.iter().filter(|q| q.beta == b).map(|q| (q.h, q.u_error_p2)).collect();
            if pts.len() > 1 {
                in_h.push(Series {
                    label: format!("FDEM, beta = {b:e}"),
                    points: pts,
                    colour: COLOURS[i % 4],
                    line: true,
                    dashed: false,
                });
            }
        }
        for (i, lib) in libs.iter().enumerate() {
            in_h.push(Series {
                label: format!("{lib} P1"),
                points: p.libraries.iter().filter(|l| l.library == *lib).map(|l| (l.h, l.u_error_p2)).collect(),
                colour: COLOURS[4 + i],
                line: true,
                dashed: true,
            });
        }
        let first = p.fdem[0].level;
        let lv: Vec<_> = p.fdem.iter().filter(|q| q.level == first).collect();
        let in_beta = vec![
            Series {
                label: "displacement".into(),
                points: lv.iter().map(|q| (q.beta, q.u_error_p1)).collect(),
                colour: COLOURS[0],
                line: true,
                dashed: false,
            },
            Series {
                label: "stress".into(),
                points: lv.iter().map(|q| (q.beta, q.stress_error_p1)).collect(),
                colour: COLOURS[1],
                line: true,
                dashed: false,
            },
        ];
        let name = format!("{}-convergence.png", p.name);
        let path = dir.join(&name);
        {
            let root = BitMapBackend::new(&path, (1300, 500)).into_drawing_area();
            root.fill(&WHITE).map_err(fig_err(&path))?;
            let (l, r) = root.split_horizontally(650);
            loglog(
                &l,
                &format!("{}: error against element size", p.name),
                "element size h, m",
                "relative L2 displacement error vs fine P2",
                &in_h,
                &[],
            )
            .map_err(fig_err(&path))?;
            loglog(
                &r,
                &format!("{}: FDEM against P1, level {first}", p.name),
                "spring stiffness beta = k / (E t)",
                "relative L2 difference from P1",
                &in_beta,
                &[],
            )
            .map_err(fig_err(&path))?;
            root.present().map_err(fig_err(&path))?;
        }
        p.figure_convergence = Some(name);
    }
    Ok(())
}

/// Platen stress against strain with the breaks marked, and the
/// cumulative count of breaks against step ([`fdem::plot`]).
pub fn scene_figures(r: &mut SceneResult, d: &SceneData, dir: &Path) -> Result<(), ReportError> {
    let name = format!("{}-stress-strain.png", r.name);
    let path = dir.join(&name);
    let xs = |s: f64| s * 1e6;
    let labels = fdem::plot::LoadLabels {
        caption: format!("{}: platen stress against strain", r.name),
        x: "axial strain (compressive), 1e-6".into(),
        y: "platen stress (compressive), kPa".into(),
        curve: "platen stress".into(),
    };
    let curve: Vec<(f64, f64)> = d.history.iter().map(|h| (xs(h.strain), h.stress_kpa)).collect();
    let breaks: Vec<(bool, f64, f64)> = d.breaks.iter().map(|b| (b.1, xs(b.2), b.3)).collect();
    fdem::plot::load_figure(&path, (900, 520), &labels, &curve, &breaks).map_err(fig_err(&path))?;
    r.figures.stress_strain = Some(name);

    if !r.fracture {
        return Ok(());
    }
    let name = format!("{}-breaks.png", r.name);
    let path = dir.join(&name);
    let counts: Vec<(u64, usize, usize)> =
        d.history.iter().map(|h| (h.step, h.breaks_tension, h.breaks_shear)).collect();
    let last = d.history.last().map(|h| h.step).unwrap_or(1);
    fdem::plot::breaks_figure(
        &path,
        (900, 480),
        &format!("{}: cumulative spring breaks (acoustic-emission-like)", r.name),
        &counts,
        last,
        &d.paper_marks,
    )
    .map_err(fig_err(&path))?;
    r.figures.breaks = Some(name);
    Ok(())
}

/// Element-steps per second of each benchmark that states its elements
/// and was not skipped, as bars on a log axis (the rates span decades),
/// with the machine, the threads and the version in the title.
pub fn performance_figure(p: &mut Performance, version: &str, dir: &Path) -> Result<(), ReportError> {
    let rows: Vec<(String, f64)> = p
        .rows
        .iter()
        .filter(|r| !r.skipped)
        .filter_map(|r| r.element_steps_per_second.map(|v| (r.id.clone(), v)))
        .filter(|r| r.1 > 0.0 && r.1.is_finite())
        .collect();
    if rows.is_empty() {
        return Ok(());
    }
    let name = "performance.png".to_string();
    let path = dir.join(&name);
    {
        let height = 140 + 40 * rows.len() as u32;
        let root = BitMapBackend::new(&path, (900, height)).into_drawing_area();
        root.fill(&WHITE).map_err(fig_err(&path))?;
        let range = log_range(rows.iter().map(|r| r.1));
        let n = rows.len() as f64;
        let caption = format!(
            "element-steps per second: {}, {} thread{}, fdem {version}",
            p.machine,
            p.threads,
            if p.threads == 1 { "" } else { "s" }
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(10)
            .build_cartesian_2d(range.clone().log_scale(), 0.0..n)
            .map_err(fig_err(&path))?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .disable_y_axis()
            .x_desc("element-steps per second (log axis; skipped stages left out)")
            .x_label_formatter(&log_label)
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(fig_err(&path))?;
        for (i, (id, v)) in rows.iter().enumerate() {
            let y = n - 1.0 - i as f64;
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(range.start, y + 0.2), (*v, y + 0.75)],
                    COLOURS[0].filled(),
                )))
                .map_err(fig_err(&path))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{id}: {}", super::format::num(*v, 3)),
                    (range.start * 1.1, y + 0.97),
                    ("sans-serif", 13).into_font(),
                )))
                .map_err(fig_err(&path))?;
        }
        root.present().map_err(fig_err(&path))?;
    }
    p.figure = Some(name);
    Ok(())
}

/// One study's points in a panel of [`study_figure`].
type Points = (String, RGBColor, Vec<(f64, f64)>);

/// A scatter of `series` against element size in `area`; `band` is a
/// centre line and its half-width, dashed; the legend in the upper left.
fn size_scatter<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    caption: &str,
    y_desc: &str,
    series: &[Points],
    y: Range<f64>,
    band: Option<(f64, f64)>,
    legend: bool,
) -> Result<(), String> {
    let xs = || series.iter().flat_map(|s| s.2.iter().map(|p| p.0));
    let (lo, hi) = (xs().fold(f64::INFINITY, f64::min), xs().fold(f64::NEG_INFINITY, f64::max));
    let pad = ((hi - lo) * 0.08).max(1e-6);
    let x = lo - pad..hi + pad;
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(56)
        .build_cartesian_2d(x.clone(), y)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("element size h, m")
        .y_desc(y_desc)
        .x_labels(6)
        .x_label_formatter(&|v| super::format::num(*v, 2))
        .y_label_formatter(&|v| super::format::num(*v, 3))
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())?;
    if let Some((centre, half)) = band {
        for (v, w) in [(centre, 2), (centre - half, 1), (centre + half, 1)] {
            chart
                .draw_series(DashedLineSeries::new(vec![(x.start, v), (x.end, v)], 6, 4, BLACK.stroke_width(w)))
                .map_err(|e| e.to_string())?;
        }
    }
    for (label, colour, points) in series {
        let c = *colour;
        let drawn =
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, c.filled()))).map_err(|e| e.to_string())?;
        if legend {
            drawn.label(label.as_str()).legend(move |(x, y)| Circle::new((x + 9, y), 4, c.filled()));
        }
    }
    if legend {
        series_legend(&mut chart).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Every run of the mesh studies against its element size: the load at
/// wing onset, the peak load (of the runs whose load fell to half of it)
/// and the initiation angles (with the maximum tangential stress
/// prediction and its 15-degree band), one colour per study (a study
/// `NAME-more`, further meshes of the sizes of `NAME`, in `NAME`'s colour
/// and under one label with it); `None` when there is no mesh study.
pub fn study_figure(studies: &Studies, dir: &Path) -> Result<Option<String>, ReportError> {
    let mesh: Vec<_> = studies.list.iter().filter(|s| s.known.kind == Kind::Mesh).collect();
    if mesh.is_empty() {
        return Ok(None);
    }
    let get = |c: &Value, k: &str| c.get(k).and_then(Value::as_f64);
    let (mut onset, mut peak, mut angles): (Vec<Points>, Vec<Points>, Vec<Points>) =
        (Vec::new(), Vec::new(), Vec::new());
    for st in &mesh {
        let cases = st.json.get("cases").and_then(Value::as_array).map_or(&[][..], Vec::as_slice);
        let of = |k: &str| -> Vec<(f64, f64)> {
            cases.iter().filter_map(|c| Some((get(c, "element_size")?, get(c, k)?))).collect()
        };
        let wings: Vec<(f64, f64)> = cases
            .iter()
            .filter_map(|c| Some((get(c, "element_size")?, c.get("wing_angles")?.as_array()?)))
            .flat_map(|(h, a)| a.iter().filter_map(Value::as_f64).map(move |a| (h, a)))
            .collect();
        // A peak only where the load fell to half of it: a run capped
        // while still loading has not reached its peak.
        let peaks: Vec<(f64, f64)> = cases
            .iter()
            .filter(|c| c.get("half_peak_step").is_some_and(|s| !s.is_null()))
            .filter_map(|c| Some((get(c, "element_size")?, get(c, "peak_load")?)))
            .collect();
        let name = st.known.name;
        let base = name.strip_suffix("-more").and_then(|b| onset.iter().position(|s| s.0 == b));
        if let Some(k) = base {
            for (series, points) in [(&mut onset, of("onset_load")), (&mut peak, peaks), (&mut angles, wings)] {
                series[k].0 = format!("{} (+more)", series[k].0);
                series[k].2.extend(points);
            }
        } else {
            let colour = COLOURS[onset.len() % COLOURS.len()];
            onset.push((name.to_string(), colour, of("onset_load")));
            peak.push((name.to_string(), colour, peaks));
            angles.push((name.to_string(), colour, wings));
        }
    }
    let top = |s: &[Points]| s.iter().flat_map(|s| s.2.iter().map(|p| p.1)).fold(0.0, f64::max);
    let (alo, ahi) = angles
        .iter()
        .flat_map(|s| s.2.iter().map(|p| p.1))
        .fold((MTS_WING_ANGLE - 15.0, MTS_WING_ANGLE + 15.0), |(lo, hi), a| (lo.min(a), hi.max(a)));
    let name = FIGURE.to_string();
    let path = dir.join(&name);
    {
        let root = BitMapBackend::new(&path, (1500, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(fig_err(&path))?;
        let panels = root.split_evenly((1, 3));
        size_scatter(&panels[0], "platen load at wing onset", "load, N", &onset, 0.0..top(&onset) * 1.35, None, true)
            .map_err(fig_err(&path))?;
        size_scatter(&panels[1], "peak platen load", "load, N", &peak, 0.0..top(&peak) * 1.15, None, false)
            .map_err(fig_err(&path))?;
        size_scatter(
            &panels[2],
            "initiation angles (MTS 70.5 \u{b1} 15 dashed)",
            "angle from the flaw plane, deg",
            &angles,
            alo - 5.0..ahi + 5.0,
            Some((MTS_WING_ANGLE, 15.0)),
            false,
        )
        .map_err(fig_err(&path))?;
        root.present().map_err(fig_err(&path))?;
    }
    Ok(Some(name))
}
