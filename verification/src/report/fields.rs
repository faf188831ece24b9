//! Pictures of the specimen: the crack pattern (broken interfaces over the
//! mesh, red in tension and blue in shear, flaw faces black) on the
//! undeformed mesh, and the horizontal displacement `u_x` as a colour map
//! (blue negative, white zero, red positive, symmetric about zero) on the
//! deformed mesh, its displacements magnified so that the largest is 3% of
//! the specimen's width (the factor is printed under each panel).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::ReportError;
use super::plots::fig_err;
use super::scenes::{SceneData, SceneResult, Snapshot};

/// Panel size of one specimen picture, px (the specimens are 1 x 2).
const PANEL: (u32, u32) = (270, 600);

/// Blue-white-red, `t` in [-1, 1].
fn diverging(t: f64) -> RGBColor {
    let t = t.clamp(-1.0, 1.0);
    let (end, white) = if t < 0.0 {
        ([59.0, 76.0, 192.0], [245.0, 245.0, 245.0])
    } else {
        ([180.0, 4.0, 38.0], [245.0, 245.0, 245.0])
    };
    let a = t.abs();
    let c = |k: usize| (white[k] + (end[k] - white[k]) * a).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

fn chart<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    r: &SceneResult,
    pad: f64,
) -> Result<
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>,
    String,
> {
    ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 15))
        .margin(6)
        .build_cartesian_2d(-pad..r.width_m + pad, -pad..r.height_m + pad)
        .map_err(|e| e.to_string())
}

/// Returns the magnification used and the largest |u_x|.
fn field_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    r: &SceneResult,
    d: &SceneData,
    s: &Snapshot,
) -> Result<(f64, f64), String> {
    let (top, bar) = area.split_vertically(PANEL.1 - 50);
    let p0 = &d.pos0;
    let u = |i: usize| [s.pos[i][0] - p0[i][0], s.pos[i][1] - p0[i][1]];
    let umax = (0..p0.len()).map(|i| u(i)[0].hypot(u(i)[1])).fold(0.0, f64::max);
    let uxmax = (0..p0.len()).map(|i| u(i)[0].abs()).fold(0.0, f64::max);
    let mag = if umax > 0.0 { 0.03 * r.width_m / umax } else { 1.0 };
    let mut ch = chart(&top, &format!("step {}: u_x", s.step), r, 0.004)?;
    let elements = p0.len() / 3;
    let x = |i: usize| {
        let d = u(i);
        (p0[i][0] + mag * d[0], p0[i][1] + mag * d[1])
    };
    ch.draw_series((0..elements).map(|e| {
        let ux = (u(3 * e)[0] + u(3 * e + 1)[0] + u(3 * e + 2)[0]) / 3.0;
        let c = diverging(if uxmax > 0.0 { ux / uxmax } else { 0.0 });
        Polygon::new(vec![x(3 * e), x(3 * e + 1), x(3 * e + 2)], c.filled())
    }))
    .map_err(|e| e.to_string())?;
    ch.draw_series((0..d.iface_nodes.len()).filter(|&i| d.iface_flaw[i]).map(|i| {
        let [a, b] = d.iface_nodes[i];
        PathElement::new(vec![x(a as usize), x(b as usize)], BLACK.stroke_width(2))
    }))
    .map_err(|e| e.to_string())?;
    // Colour bar with its range, then the magnification.
    let (w, _) = bar.dim_in_pixel();
    let (x0, x1) = (20i32, w as i32 - 20);
    for k in x0..x1 {
        let t = 2.0 * (k - x0) as f64 / (x1 - x0) as f64 - 1.0;
        bar.draw(&Rectangle::new([(k, 4), (k + 1, 18)], diverging(t).filled())).map_err(|e| e.to_string())?;
    }
    let um = uxmax * 1e6;
    let style = ("sans-serif", 12).into_font();
    bar.draw(&Text::new(format!("-{um:.3} um"), (x0, 21), style.clone())).map_err(|e| e.to_string())?;
    bar.draw(&Text::new(format!("+{um:.3} um"), (x1 - 70, 21), style.clone())).map_err(|e| e.to_string())?;
    bar.draw(&Text::new(format!("shape x {mag:.3e}"), (x0, 35), style)).map_err(|e| e.to_string())?;
    Ok((mag, uxmax))
}

/// The crack-pattern and displacement figures of a scene.
pub fn scene_figures(r: &mut SceneResult, d: &SceneData, dir: &Path) -> Result<(), ReportError> {
    let pick = |steps: &[u64]| -> Vec<&Snapshot> {
        steps.iter().filter_map(|s| d.snapshots.iter().find(|x| x.step == *s)).collect()
    };
    if r.fracture {
        let snaps = pick(&r.crack_steps);
        if !snaps.is_empty() {
            let name = format!("{}-cracks.png", r.name);
            let path = dir.join(&name);
            let mut mesh = fdem::plot::CrackMesh::from_nodes(&d.pos0, &d.iface_nodes, &d.iface_flaw);
            mesh.bounds = [0.0, r.width_m, 0.0, r.height_m];
            let frames: Vec<(u64, &[[fdem::model::SpringState; 2]])> =
                snaps.iter().map(|s| (s.step, s.state.as_slice())).collect();
            fdem::plot::crack_figure(&path, &mesh, PANEL, &frames).map_err(fig_err(&path))?;
            r.figures.cracks = Some(name);
        }
    }
    let snaps = pick(&r.field_steps);
    if !snaps.is_empty() {
        let name = format!("{}-ux.png", r.name);
        let path = dir.join(&name);
        {
            let root = BitMapBackend::new(&path, (PANEL.0 * snaps.len() as u32, PANEL.1)).into_drawing_area();
            root.fill(&WHITE).map_err(fig_err(&path))?;
            for (area, s) in root.split_evenly((1, snaps.len())).iter().zip(&snaps) {
                field_panel(area, r, d, s).map_err(fig_err(&path))?;
            }
            root.present().map_err(fig_err(&path))?;
        }
        r.figures.fields = Some(name);
    }
    Ok(())
}
