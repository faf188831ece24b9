//! `beam`: the half-notched concrete beam in three-point bending
//! ([`fdem_verification::fracture::beam`]) on ligament elements of 4, 2, 1
//! and 0.5 mm (`references/notched_beam.py`), each run until the load has
//! fallen to half its peak, against the experiment's load and CMOD.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow};
use fdem_verification::fracture::beam::{self, G_I, G_II, PUBLISHED_PEAK};
use fdem_verification::fracture::{Law, Outcome};
use fdem_verification::reference::data::fitted_slope;

/// The far-field element edge of the beam meshes, m.
const H_FAR: f64 = 0.0025;

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct Run {
    /// Target edge on the ligament, m.
    h: f64,
    /// `"softening"` or `"brittle"` ([`Law::name`]).
    law_name: String,
    #[serde(flatten)]
    outcome: Outcome,
    /// The peak load against the middle of the experiment's range,
    /// `peak / mean(PUBLISHED_PEAK) - 1`.
    error: f64,
    /// The strip's deflection and the CMOD at the peak load, m.
    cmod_at_peak: f64,
    /// `fracture_energy / (G_I crack_area)` (softening law only).
    energy_ratio: Option<f64>,
}

/// The trend of one law over the levels (coarsest first).
#[derive(Debug, Clone, serde::Serialize)]
struct Trend {
    law: &'static str,
    /// The peak's change at each refinement, N.
    changes: Vec<f64>,
    /// Whether each refinement changes the peak less than the one before.
    changes_shrink: bool,
    /// `|P_finest / P_next - 1|`.
    finest_two: Option<f64>,
    /// The exponent `m` of a fitted `P = c h^m`.
    load_exponent: Option<f64>,
}

fn mesh(dir: &Path, h: f64) -> Result<PathBuf> {
    let name = format!("beam-h{:.2}.msh", h * 1e3);
    super::mesh(dir, &name, "notched_beam.py", &[h.to_string(), H_FAR.max(h).to_string()], &[])
}

fn trend(runs: &[&Run], law: &'static str) -> Trend {
    let p: Vec<f64> = runs.iter().map(|r| r.outcome.peak_load).collect();
    let changes: Vec<f64> = p.windows(2).map(|w| w[1] - w[0]).collect();
    let (h, positive): (Vec<f64>, Vec<f64>) =
        runs.iter().filter(|r| r.outcome.peak_load > 0.0).map(|r| (r.h, r.outcome.peak_load)).unzip();
    Trend {
        law,
        changes_shrink: changes.windows(2).all(|c| c[1].abs() < c[0].abs()),
        changes,
        finest_two: (p.len() >= 2).then(|| (p[p.len() - 1] / p[p.len() - 2] - 1.0).abs()),
        load_exponent: (h.len() >= 2).then(|| fitted_slope(&h, &positive)),
    }
}

/// The CMOD at the reading of the highest load, m.
fn cmod_at_peak(o: &Outcome) -> f64 {
    let k = (0..o.curve.len()).max_by(|&i, &j| o.curve[i][1].total_cmp(&o.curve[j][1])).unwrap_or(0);
    o.opening.get(k).copied().unwrap_or(0.0)
}

fn figure(runs: &[Run], published: &[[f64; 3]], path: &Path) -> Result<()> {
    use plotters::prelude::*;
    let err = |e: &dyn std::fmt::Display| anyhow!("{}: {e}", path.display());
    fdem_verification::report::plots::register_font().map_err(|e| err(&e))?;
    let root = BitMapBackend::new(path, (1500, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let panels = root.split_evenly((1, 3));
    let colours = &fdem_verification::report::plots::COLOURS;
    let grey = RGBColor(200, 200, 200);
    let pmax = runs.iter().map(|r| r.outcome.peak_load).fold(PUBLISHED_PEAK[1], f64::max) * 1.2;
    // Left: the peak load against h.
    let hhi = runs.iter().map(|r| r.h * 1e3).fold(0.0, f64::max) * 1.15;
    let mut ch = ChartBuilder::on(&panels[0])
        .caption("peak load against element size", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..hhi, 0.0..pmax)
        .map_err(|e| err(&e))?;
    ch.configure_mesh()
        .x_desc("element edge on the ligament h, mm")
        .y_desc("peak load, N")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(&e))?;
    ch.draw_series(std::iter::once(Rectangle::new(
        [(0.0, PUBLISHED_PEAK[0]), (hhi, PUBLISHED_PEAK[1])],
        grey.filled(),
    )))
    .map_err(|e| err(&e))?
    .label("experiment (range over tests)")
    .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], grey.filled()));
    for (k, law) in ["softening", "brittle"].into_iter().enumerate() {
        let pts: Vec<(f64, f64)> =
            runs.iter().filter(|r| r.law_name == law).map(|r| (r.h * 1e3, r.outcome.peak_load)).collect();
        if pts.is_empty() {
            continue;
        }
        let c = colours[k % colours.len()];
        ch.draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(format!("{law} law"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
        ch.draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled()))).map_err(|e| err(&e))?;
    }
    fdem_verification::report::plots::series_legend(&mut ch).map_err(|e| err(&e))?;
    // Middle: load against CMOD, every level, with the experiment's envelope.
    let cmax = published
        .iter()
        .map(|p| p[0])
        .fold(0.0, f64::max)
        .max(runs.iter().flat_map(|r| r.outcome.opening.iter().copied()).fold(0.0, f64::max))
        * 1e3;
    let mut ch = ChartBuilder::on(&panels[1])
        .caption("load against crack-mouth opening", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..cmax * 1.02, 0.0..pmax)
        .map_err(|e| err(&e))?;
    ch.configure_mesh()
        .x_desc("CMOD, mm")
        .y_desc("load, N")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(&e))?;
    let mut band: Vec<(f64, f64)> = published.iter().map(|p| (p[0] * 1e3, p[2])).collect();
    band.extend(published.iter().rev().map(|p| (p[0] * 1e3, p[1])));
    ch.draw_series(std::iter::once(Polygon::new(band, grey.filled())))
        .map_err(|e| err(&e))?
        .label("experiment (range over tests)")
        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], grey.filled()));
    let curves = |law: &'static str| runs.iter().filter(move |r| r.law_name == law).enumerate();
    for law in ["softening", "brittle"] {
        for (k, r) in curves(law) {
            let c = colours[k % colours.len()];
            let w = if law == "softening" { 2 } else { 1 };
            let pts = r.outcome.opening.iter().zip(&r.outcome.curve).map(|(o, p)| (o * 1e3, p[1]));
            let s = ch.draw_series(LineSeries::new(pts, c.stroke_width(w))).map_err(|e| err(&e))?;
            if law == "softening" {
                s.label(format!("h = {:.2} mm", r.h * 1e3))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
            }
        }
    }
    // Upper right, where the load curves, falling past their peaks, leave
    // room.
    fdem::plot::series_legend_at(&mut ch, SeriesLabelPosition::UpperRight).map_err(|e| err(&e))?;
    // Right: load against the strip's deflection, every level.
    let dmax = runs.iter().flat_map(|r| r.outcome.curve.iter().map(|c| c[0])).fold(0.0, f64::max) * 1e3;
    let mut ch = ChartBuilder::on(&panels[2])
        .caption("load against mid-span deflection", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..dmax.max(1e-6) * 1.02, 0.0..pmax)
        .map_err(|e| err(&e))?;
    ch.configure_mesh()
        .x_desc("deflection of the loading strip, mm")
        .y_desc("load, N")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(&e))?;
    for law in ["softening", "brittle"] {
        for (k, r) in curves(law) {
            let c = colours[k % colours.len()];
            let w = if law == "softening" { 2 } else { 1 };
            let pts = r.outcome.curve.iter().map(|p| (p[0] * 1e3, p[1]));
            let s = ch.draw_series(LineSeries::new(pts, c.stroke_width(w))).map_err(|e| err(&e))?;
            s.label(format!("h = {:.2} mm, {law}", r.h * 1e3))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(w)));
        }
    }
    // Upper right, where the load curves, falling past their peaks, leave
    // room.
    fdem::plot::series_legend_at(&mut ch, SeriesLabelPosition::UpperRight).map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

fn markdown(runs: &[Run], trends: &[Trend], speed: f64, window: f64, stop: f64) -> Result<String> {
    let mut md = String::new();
    writeln!(md, "# Fracture convergence: a notched beam against an experiment\n")?;
    writeln!(
        md,
        "Generated by `cargo run --release -p fdem-verification --bin fracture-study -- beam`. The half-notched \
         beam of depth 50 mm of Grégoire, Rojas-Solano & Pijaudier-Cabot (Int. J. Numer. Anal. Meth. Geomech. 37, \
         2013, 1434): 175 x 50 mm, 50 mm thick, on a pin and a roller 125 mm apart (a node of the mesh each), a \
         central notch 25 mm deep (a slit), \
         loaded at mid-span through a 5 mm strip; plane stress, E = 37 GPa, nu = 0.21, tensile strength 3.9 MPa, \
         G_I = {G_I} J/m^2 (l_ch = E G_I / f_t^2 = {:.0} mm), G_II = {G_II} J/m^2, cohesion 10 MPa; springs \
         100 E t. The mesh has edge h in a band of +-8h about the ligament, which it meshes on, and 2.5 mm away \
         (`references/notched_beam.py`); the interfaces within 10 mm of each support and of the strip (off the \
         ligament's line) are unbreakable, for the bearing plates. Nodal masses; the beam starts on the elastic \
         motion, the strip moves at {:.3e} m/s, local damping 0.8 against each node's mean motion over {} us; \
         each run goes on until the \
         load has fallen below {} of its peak. The experiment's peak load lies between {:.0} and {:.0} N over \
         its tests (the envelope of load against CMOD distributed with the pypd code, \
         `verification/data/beam-gregoire-2013.csv`).\n",
        beam::characteristic_length() * 1e3,
        speed,
        window * 1e6,
        stop,
        PUBLISHED_PEAK[0],
        PUBLISHED_PEAK[1],
    )?;
    writeln!(
        md,
        "| law | h (mm) | elements | steps | peak load (N) | against the experiment's mid-range | deflection at \
         peak (um) | CMOD at peak (um) | broken on the ligament / its area | broken off it / ligament | fracture \
         energy / (G_I broken area) | energy residual | wall (s) |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|---|")?;
    for r in runs {
        let o = &r.outcome;
        writeln!(
            md,
            "| {} | {:.2} | {} | {} | {:.1} | {:+.1}% | {:.1} | {:.1} | {:.3} | {:.3} | {} | {:.1e} | {:.0} |",
            r.law_name,
            r.h * 1e3,
            o.elements,
            o.steps,
            o.peak_load,
            100.0 * r.error,
            o.peak_travel * 1e6,
            r.cmod_at_peak * 1e6,
            o.crack_area_on_line / beam::ligament_area(),
            (o.crack_area - o.crack_area_on_line) / beam::ligament_area(),
            r.energy_ratio.map_or("-".into(), |x| format!("{x:.4}")),
            o.balance_residual,
            o.wall_seconds
        )?;
    }
    writeln!(md)?;
    for t in trends {
        let changes = t.changes.iter().map(|c| format!("{c:+.1}")).collect::<Vec<_>>().join(", ");
        writeln!(
            md,
            "- {}: the peak changes at each refinement by {changes} N ({}); the two finest levels differ by {}; \
             fitted P = c h^m with m = {}.",
            t.law,
            if t.changes_shrink { "shrinking" } else { "not shrinking" },
            t.finest_two.map_or("-".into(), |x| format!("{:.2}%", 100.0 * x)),
            t.load_exponent.map_or("-".into(), |m| format!("{m:.3}")),
        )?;
    }
    writeln!(
        md,
        "\n![Peak load against element size, load against CMOD and against deflection](figures/fracture-beam.png)\n\n\
         Left: the peak load against h under each law, with the experiment's range in grey. Middle: the load \
         against the crack-mouth opening on every level (softening law thick, brittle thin), over the \
         experiment's envelope. Right: the load against the loading strip's deflection."
    )?;
    Ok(md)
}

/// The platen speed, stop and damping window an earlier study's JSON was
/// run with (its `speed` and the JSON).
fn settings_of(speed: f64, v: &serde_json::Value) -> [(&'static str, f64); 3] {
    [
        ("speed", speed),
        ("stop_below_peak", v["stop_below_peak"].as_f64().unwrap_or(beam::STOP_BELOW_PEAK)),
        // Runs written before the window was an option used 20 us.
        ("mean_window", v["mean_window"].as_f64().unwrap_or(2e-5)),
    ]
}

pub fn study(o: super::Options) -> Result<()> {
    let mut levels = o.levels.unwrap_or_else(|| vec![0.004, 0.002, 0.001, 0.0005]);
    levels.sort_by(|x, y| y.total_cmp(x));
    let names = o.laws.unwrap_or_else(|| vec!["softening".into(), "brittle".into()]);
    let laws = super::laws(&names, G_I, G_II)?;
    let mut speed = beam::SPEED * o.speed;
    let mut stop = o.stop.unwrap_or(beam::STOP_BELOW_PEAK);
    let mut window = o.window.unwrap_or(beam::MEAN_WINDOW);
    // An earlier study to merge, read (and its settings checked) first.
    let earlier =
        o.merge.as_deref().map(|path| super::earlier_runs::<Run, 3>(path, settings_of, [speed, stop, window]));
    let earlier = earlier.transpose()?;
    let mut runs: Vec<Run> = match &o.render {
        Some(path) => {
            let (runs, s, v) = super::read_render::<Run>(path)?;
            [(_, speed), (_, stop), (_, window)] = settings_of(s, &v);
            runs
        }
        None => {
            let mut todo = Vec::new();
            for &h in &levels {
                let path = mesh(&o.meshes, h)?;
                for &law in &laws {
                    todo.push((h, law, path.clone()));
                }
            }
            // The longest runs (finest levels) are taken first.
            todo.sort_by(|x, y| y.0.total_cmp(&x.0));
            super::in_parallel(o.jobs, todo, |(h, law, path): (f64, Law, PathBuf)| -> Result<Run> {
                eprintln!("fracture-study: beam, h = {:.2} mm, {} ...", h * 1e3, law.name());
                let outcome = beam::run_with(&path, law, speed, window, stop).map_err(|e| anyhow!(e))?;
                let error = outcome.peak_load / (0.5 * (PUBLISHED_PEAK[0] + PUBLISHED_PEAK[1])) - 1.0;
                let energy_ratio = matches!(law, Law::Softening { .. })
                    .then(|| outcome.fracture_energy / (G_I * outcome.crack_area.max(f64::MIN_POSITIVE)));
                let cmod = cmod_at_peak(&outcome);
                eprintln!(
                    "  beam, h = {:.2} mm, {}: peak {:.1} N at {:.1} um ({:+.1}% of the experiment's mid-range), \
                     {} steps, residual {:.1e}, {:.0} s",
                    h * 1e3,
                    law.name(),
                    outcome.peak_load,
                    outcome.peak_travel * 1e6,
                    100.0 * error,
                    outcome.steps,
                    outcome.balance_residual,
                    outcome.wall_seconds
                );
                Ok(Run { h, law_name: law.name().into(), outcome, error, cmod_at_peak: cmod, energy_ratio })
            })?
        }
    };
    if let Some(earlier) = earlier {
        let kept = super::merge(&mut runs, earlier, |r: &Run| (r.h, r.law_name.clone()));
        eprintln!("fracture-study: {kept} runs kept from the merged study");
    }
    runs.sort_by(|x, y| x.law_name.cmp(&y.law_name).reverse().then(y.h.total_cmp(&x.h)));
    let trends: Vec<Trend> = ["softening", "brittle"]
        .into_iter()
        .filter_map(|law| {
            let of: Vec<&Run> = runs.iter().filter(|r| r.law_name == law).collect();
            (!of.is_empty()).then(|| trend(&of, law))
        })
        .collect();
    let published = beam::published_curve().map_err(|e| anyhow!(e))?;
    std::fs::create_dir_all(o.out.join("figures"))?;
    figure(&runs, &published, &o.out.join("figures/fracture-beam.png"))?;
    let md = markdown(&runs, &trends, speed, window, stop)?;
    std::fs::write(o.out.join("fracture-beam.md"), &md)?;
    let json = serde_json::json!({
        "case": "beam",
        "g_i": G_I,
        "g_ii": G_II,
        "characteristic_length": beam::characteristic_length(),
        "speed": speed,
        "mean_window": window,
        "stop_below_peak": stop,
        "published_peak": PUBLISHED_PEAK,
        "ligament_area": beam::ligament_area(),
        "runs": runs,
        "trends": trends,
    });
    std::fs::write(o.out.join("fracture-beam.json"), serde_json::to_string_pretty(&json)? + "\n")?;
    print!("{md}");
    Ok(())
}
