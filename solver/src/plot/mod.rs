//! Pictures of a run, drawn with plotters into PNG files from plain data:
//! the crack pattern (broken interfaces over the mesh, red in tension and
//! blue in shear, flaw faces black), the platen load against its travel
//! with the breaks marked, the cumulative count of breaks against step,
//! and the displacement magnitude over the mesh. The `fdem plot` program
//! and the verification report draw their figures with these.
//!
//! Text comes from the bundled DejaVu Sans (`solver/assets/DejaVuSans.ttf`,
//! registered by [`register_font`]): nothing depends on the fonts of the
//! machine or of the viewer.

use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::model::SpringState;

/// The bundled font (DejaVu Sans, its licence in `solver/assets`).
pub static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Make the bundled font plotters' `sans-serif` (call once before drawing).
pub fn register_font() -> Result<(), String> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| "the bundled font solver/assets/DejaVuSans.ttf could not be read".to_string())
}

/// Colour of a spring broken in tension.
pub const TENSION: RGBColor = RGBColor(213, 40, 20);
/// Colour of a spring broken in shear.
pub const SHEAR: RGBColor = RGBColor(20, 80, 220);

fn s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// A linear range covering `values` (the finite ones), with 5% padding and
/// zero included when the values are positive.
pub fn lin_range(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.05).max(1e-12);
    (lo - pad).min(0.0)..hi + pad
}

/// The legend of the line charts: upper left, on a white box with a
/// black border.
pub fn series_legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    series_legend_at(chart, SeriesLabelPosition::UpperLeft)
}

/// The legend of the line charts at `position` (for curves that leave the
/// upper left corner no room), styled as [`series_legend`].
pub fn series_legend_at<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
}

/// The geometry a crack pattern is drawn on.
#[derive(Debug, Clone, Default)]
pub struct CrackMesh {
    /// The drawn region: `[x_min, x_max, y_min, y_max]`, m.
    pub bounds: [f64; 4],
    /// The elements' corners, m.
    pub triangles: Vec<[[f64; 2]; 3]>,
    /// Each interface as a segment, m.
    pub interfaces: Vec<[[f64; 2]; 2]>,
    /// Whether each interface is a flaw face.
    pub flaw: Vec<bool>,
}

impl CrackMesh {
    /// From node positions (three nodes per element, in order), the side
    /// `a` node pairs of the interfaces and their flaw flags; the bounds
    /// are those of the positions.
    pub fn from_nodes(pos: &[[f64; 2]], iface_nodes: &[[u32; 2]], flaw: &[bool]) -> CrackMesh {
        let triangles = pos.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
        let interfaces = iface_nodes.iter().map(|&[a, b]| [pos[a as usize], pos[b as usize]]).collect();
        CrackMesh { bounds: bounds(pos.iter().copied()), triangles, interfaces, flaw: flaw.to_vec() }
    }
}

/// `[x_min, x_max, y_min, y_max]` of `points` (a unit square if none).
pub fn bounds(points: impl Iterator<Item = [f64; 2]>) -> [f64; 4] {
    let mut b = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
    for p in points {
        b = [b[0].min(p[0]), b[1].max(p[0]), b[2].min(p[1]), b[3].max(p[1])];
    }
    if b[0].is_finite() { b } else { [0.0, 1.0, 0.0, 1.0] }
}

type Chart2d<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// A specimen panel's chart over `bounds`, padded by `pad` (m).
pub fn specimen_chart<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    bounds: [f64; 4],
    pad: f64,
) -> Result<Chart2d<'a, DB>, String> {
    ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 15))
        .margin(6)
        .build_cartesian_2d(bounds[0] - pad..bounds[1] + pad, bounds[2] - pad..bounds[3] + pad)
        .map_err(s)
}

/// A panel size for a specimen of `bounds`, `height` px tall (the width
/// keeps the aspect ratio, with room for the caption).
pub fn panel_size(bounds: [f64; 4], height: u32) -> (u32, u32) {
    let (w, h) = (bounds[1] - bounds[0], bounds[3] - bounds[2]);
    let aspect = if h > 0.0 && w > 0.0 { w / h } else { 1.0 };
    let width = (aspect * (height as f64 - 60.0) + 30.0).round().clamp(150.0, 1600.0) as u32;
    (width, height)
}

/// One crack-pattern panel: the mesh grey, the flaw faces black, the
/// broken interfaces (`state`, per interface and end) red in tension and
/// blue in shear; the caption counts the broken springs.
pub fn crack_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    mesh: &CrackMesh,
    step: u64,
    state: &[[SpringState; 2]],
) -> Result<(), String> {
    let (tension, shear) = state.iter().fold((0, 0), |(t, sh), st| {
        (
            t + st.iter().filter(|&&x| x == SpringState::Tension).count(),
            sh + st.iter().filter(|&&x| x == SpringState::Shear).count(),
        )
    });
    let mut ch = specimen_chart(area, &format!("step {step}: {tension} T, {shear} S"), mesh.bounds, 0.002)?;
    let grey = RGBColor(205, 205, 205);
    ch.draw_series(mesh.triangles.iter().map(|t| {
        PathElement::new(
            vec![(t[0][0], t[0][1]), (t[1][0], t[1][1]), (t[2][0], t[2][1]), (t[0][0], t[0][1])],
            grey.stroke_width(1),
        )
    }))
    .map_err(s)?;
    let seg = |i: usize| {
        let [a, b] = mesh.interfaces[i];
        vec![(a[0], a[1]), (b[0], b[1])]
    };
    let n = mesh.interfaces.len().min(state.len());
    ch.draw_series((0..n).filter(|&i| mesh.flaw[i]).map(|i| PathElement::new(seg(i), BLACK.stroke_width(3))))
        .map_err(s)?;
    for (mode, colour) in [(SpringState::Shear, SHEAR), (SpringState::Tension, TENSION)] {
        ch.draw_series(
            (0..n)
                .filter(|&i| !mesh.flaw[i] && state[i].contains(&mode))
                .map(|i| PathElement::new(seg(i), colour.stroke_width(2))),
        )
        .map_err(s)?;
    }
    Ok(())
}

/// The crack pattern at each of `frames` (step, interface states), side
/// by side, each panel `panel` px.
pub fn crack_figure(
    path: &Path,
    mesh: &CrackMesh,
    panel: (u32, u32),
    frames: &[(u64, &[[SpringState; 2]])],
) -> Result<(), String> {
    let n = frames.len().max(1) as u32;
    let root = BitMapBackend::new(path, (panel.0 * n, panel.1)).into_drawing_area();
    root.fill(&WHITE).map_err(s)?;
    for (area, (step, state)) in root.split_evenly((1, n as usize)).iter().zip(frames) {
        crack_panel(area, mesh, *step, state)?;
    }
    root.present().map_err(s)
}

/// Axis texts of a load chart.
#[derive(Debug, Clone)]
pub struct LoadLabels {
    pub caption: String,
    pub x: String,
    pub y: String,
    /// The curve's legend entry.
    pub curve: String,
}

/// A load curve (x, y) with the breaks marked as crosses
/// (tensile?, x, y), `size` px.
pub fn load_figure(
    path: &Path,
    size: (u32, u32),
    labels: &LoadLabels,
    curve: &[(f64, f64)],
    breaks: &[(bool, f64, f64)],
) -> Result<(), String> {
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(s)?;
    let xr = lin_range(curve.iter().map(|p| p.0));
    let yr = lin_range(curve.iter().map(|p| p.1).chain(breaks.iter().map(|b| b.2)));
    let mut chart = ChartBuilder::on(&root)
        .caption(&labels.caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(xr, yr)
        .map_err(s)?;
    chart.configure_mesh().x_desc(&labels.x).y_desc(&labels.y).label_style(("sans-serif", 13)).draw().map_err(s)?;
    chart
        .draw_series(LineSeries::new(curve.iter().copied(), BLACK.stroke_width(2)))
        .map_err(s)?
        .label(&labels.curve)
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(2)));
    for (tension, colour, label) in [(true, TENSION, "tensile break"), (false, SHEAR, "shear break")] {
        let pts: Vec<(f64, f64)> = breaks.iter().filter(|b| b.0 == tension).map(|b| (b.1, b.2)).collect();
        if !pts.is_empty() {
            chart
                .draw_series(pts.iter().map(|&p| Cross::new(p, 3, colour.stroke_width(1))))
                .map_err(s)?
                .label(label)
                .legend(move |(x, y)| Cross::new((x + 9, y), 4, colour.stroke_width(2)));
        }
    }
    series_legend(&mut chart).map_err(s)?;
    root.present().map_err(s)
}

/// The cumulative breaks (step, tensile, shear) against step, all, in
/// tension and in shear, up to step `last`; `marks` are labelled dashed
/// verticals (step, label). `size` px.
pub fn breaks_figure(
    path: &Path,
    size: (u32, u32),
    caption: &str,
    counts: &[(u64, usize, usize)],
    last: u64,
    marks: &[(u64, String)],
) -> Result<(), String> {
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(s)?;
    let max = counts.iter().map(|c| c.1 + c.2).max().unwrap_or(0).max(1) as f64;
    let steps = last.max(1) as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..steps, 0.0..max * 1.05)
        .map_err(s)?;
    chart
        .configure_mesh()
        .x_desc("step")
        .y_desc("broken springs")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| if (v - v.round()).abs() < 1e-9 { format!("{v:.0}") } else { String::new() })
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(s)?;
    type Count = fn(&(u64, usize, usize)) -> usize;
    let series: [(&str, RGBColor, Count); 3] =
        [("all", BLACK, |c| c.1 + c.2), ("tension", TENSION, |c| c.1), ("shear", SHEAR, |c| c.2)];
    for (label, colour, f) in series {
        chart
            .draw_series(LineSeries::new(counts.iter().map(|c| (c.0 as f64, f(c) as f64)), colour.stroke_width(2)))
            .map_err(s)?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
    }
    for (i, (step, label)) in marks.iter().enumerate() {
        let x = *step as f64;
        if x <= steps {
            let grey = RGBColor(120, 120, 120);
            chart
                .draw_series(DashedLineSeries::new(vec![(x, 0.0), (x, max * 1.05)], 5, 4, grey.stroke_width(1)))
                .map_err(s)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{label} {step}"),
                    (x, max * (0.7 - 0.08 * i as f64)),
                    ("sans-serif", 12).into_font().color(&grey),
                )))
                .map_err(s)?;
        }
    }
    series_legend(&mut chart).map_err(s)?;
    root.present().map_err(s)
}

/// A sequential colour map, light yellow (0) to dark purple (1).
pub fn sequential(t: f64) -> RGBColor {
    const STOPS: [[f64; 3]; 5] =
        [[252.0, 253.0, 191.0], [252.0, 137.0, 97.0], [183.0, 55.0, 121.0], [81.0, 18.0, 124.0], [0.0, 0.0, 4.0]];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 } * (STOPS.len() - 1) as f64;
    let k = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - k as f64;
    let c = |j: usize| (STOPS[k][j] + (STOPS[k + 1][j] - STOPS[k][j]) * f).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

/// The displacement magnitude, one value per triangle (m), as a colour
/// map over the triangles, with a colour bar in micrometres; `panel` px.
pub fn displacement_figure(
    path: &Path,
    panel: (u32, u32),
    caption: &str,
    bounds: [f64; 4],
    triangles: &[[[f64; 2]; 3]],
    magnitude: &[f64],
) -> Result<(), String> {
    let root = BitMapBackend::new(path, panel).into_drawing_area();
    root.fill(&WHITE).map_err(s)?;
    let (top, bar) = root.split_vertically(panel.1.saturating_sub(50));
    let max = magnitude.iter().copied().filter(|v| v.is_finite()).fold(0.0, f64::max);
    let mut ch = specimen_chart(&top, caption, bounds, 0.002)?;
    ch.draw_series(triangles.iter().zip(magnitude).map(|(t, &m)| {
        let c = sequential(if max > 0.0 { m / max } else { 0.0 });
        Polygon::new(vec![(t[0][0], t[0][1]), (t[1][0], t[1][1]), (t[2][0], t[2][1])], c.filled())
    }))
    .map_err(s)?;
    let (w, _) = bar.dim_in_pixel();
    let (x0, x1) = (20i32, w as i32 - 20);
    for k in x0..x1 {
        let t = (k - x0) as f64 / (x1 - x0).max(1) as f64;
        bar.draw(&Rectangle::new([(k, 4), (k + 1, 18)], sequential(t).filled())).map_err(s)?;
    }
    let style = ("sans-serif", 12).into_font();
    bar.draw(&Text::new("0 um", (x0, 21), style.clone())).map_err(s)?;
    bar.draw(&Text::new(format!("{:.3} um", max * 1e6), (x1 - 70, 21), style)).map_err(s)?;
    root.present().map_err(s)
}
