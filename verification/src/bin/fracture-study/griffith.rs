//! `griffith`: the plate with a central crack of half-length 12.5 and
//! 17.5 mm under tension ([`fdem_verification::fracture::griffith`]) on
//! ligament elements of 0.8, 0.4 and 0.2 mm, each run until the plate is
//! split (`references/griffith_plate.py`); the twelve runs take about 40
//! minutes on two cores.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow, bail, ensure};
use fdem_verification::fracture::griffith::{self, G_I, G_II};
use fdem_verification::fracture::{Law, Outcome};
use fdem_verification::reference::data::fitted_slope;

/// The far-field element edge of the Griffith meshes, m.
const H_FAR: f64 = 0.004;

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct Run {
    /// Crack half-length, m.
    a: f64,
    /// Target edge on the crack's line, m.
    h: f64,
    /// `"softening"` or `"brittle"` ([`Law::name`]).
    law_name: String,
    #[serde(flatten)]
    outcome: Outcome,
    /// `section_peak / critical_load - 1`: the remote load at which the
    /// crack runs against LEFM.
    error: f64,
    /// `peak_load / critical_load - 1`: the platen's own peak.
    platen_error: f64,
    /// `section_peak / cohesive_load - 1`: against the continuum cohesive
    /// crack the softening law discretises ([`griffith::cohesive_load`];
    /// worked out again on every render).
    #[serde(default)]
    cohesive_error: Option<f64>,
    /// `fracture_energy / (G_I crack_area)` (softening law only).
    energy_ratio: Option<f64>,
}

/// The trend of one crack length and law over the levels (coarsest
/// first), from the peak force across the crack's line.
#[derive(Debug, Clone, serde::Serialize)]
struct Trend {
    a: f64,
    law: &'static str,
    /// The change at each refinement, N.
    changes: Vec<f64>,
    /// Whether each refinement changes the load less than the one before.
    changes_shrink: bool,
    /// The observed order of convergence from the three finest levels,
    /// `log2((P1 - P2) / (P2 - P3))` (levels halving `h`), the limit it
    /// extrapolates to, `P3 - (P2 - P3) / (2^p - 1)`, and that limit's
    /// error against the critical load: for the softening law, where the
    /// changes shrink in one direction; `None` otherwise.
    order: Option<f64>,
    extrapolated: Option<f64>,
    extrapolated_error: Option<f64>,
    /// The exponent `m` of a fitted `P = c h^m` (least squares in logs): a
    /// strength at a singular tip gives `m = 1/2`, a converged load `0`.
    load_exponent: Option<f64>,
    /// Whether |error| falls at every refinement.
    error_falls: bool,
    /// Whether |error against the cohesive crack| falls at every
    /// refinement (softening law, where that solution exists).
    cohesive_error_falls: Option<bool>,
}

/// The gmsh mesh of crack half-length `a` and ligament edge `h` in `dir`.
fn mesh(dir: &Path, a: f64, h: f64) -> Result<PathBuf> {
    let name = format!("griffith-a{:.1}-h{:.2}.msh", a * 1e3, h * 1e3);
    let args = [a.to_string(), h.to_string(), H_FAR.to_string()];
    super::mesh(dir, &name, "griffith_plate.py", &args, &["straight".into()])
}

fn trend(runs: &[&Run], a: f64, law: &'static str) -> Trend {
    let p: Vec<f64> = runs.iter().map(|r| r.outcome.section_peak).collect();
    let pc = griffith::critical_load(a);
    let changes: Vec<f64> = p.windows(2).map(|w| w[1] - w[0]).collect();
    let (mut order, mut extrapolated) = (None, None);
    if p.len() >= 3 && law == "softening" {
        let (p1, p2, p3) = (p[p.len() - 3], p[p.len() - 2], p[p.len() - 1]);
        let (d1, d2) = (p1 - p2, p2 - p3);
        if d1 * d2 > 0.0 && d2.abs() < d1.abs() {
            let q = (d1 / d2).log2();
            order = Some(q);
            extrapolated = Some(p3 - d2 / (q.exp2() - 1.0));
        }
    }
    let (h, positive): (Vec<f64>, Vec<f64>) =
        runs.iter().filter(|r| r.outcome.section_peak > 0.0).map(|r| (r.h, r.outcome.section_peak)).unzip();
    let load_exponent = (h.len() >= 2).then(|| fitted_slope(&h, &positive));
    Trend {
        a,
        law,
        changes_shrink: changes.windows(2).all(|c| c[1].abs() < c[0].abs()),
        changes,
        order,
        extrapolated,
        extrapolated_error: extrapolated.map(|x| x / pc - 1.0),
        load_exponent,
        error_falls: runs.windows(2).all(|w| w[1].error.abs() < w[0].error.abs()),
        cohesive_error_falls: (law == "softening" && runs.iter().all(|r| r.cohesive_error.is_some()))
            .then(|| runs.windows(2).all(|w| w[1].cohesive_error.unwrap().abs() < w[0].cohesive_error.unwrap().abs())),
    }
}

fn figure(runs: &[Run], lengths: &[f64], path: &Path) -> Result<()> {
    use plotters::prelude::*;
    let err = |e: &dyn std::fmt::Display| anyhow!("{}: {e}", path.display());
    fdem_verification::report::plots::register_font().map_err(|e| err(&e))?;
    let root = BitMapBackend::new(path, (1200, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (left, right) = root.split_horizontally(560);
    let colours = &fdem_verification::report::plots::COLOURS;
    // Left: peak load over the critical load against h.
    let hs: Vec<f64> = runs.iter().map(|r| r.h * 1e3).collect();
    let hhi = hs.iter().copied().fold(0.0, f64::max);
    let ratios: Vec<f64> = runs.iter().map(|r| 1.0 + r.error).collect();
    let (rlo, rhi) =
        (ratios.iter().copied().fold(1.0, f64::min).min(0.9), ratios.iter().copied().fold(1.0, f64::max).max(1.1));
    let mut ch = ChartBuilder::on(&left)
        .caption("peak force across the crack's line / LEFM critical load", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..hhi * 1.15, rlo - 0.02..rhi + 0.02)
        .map_err(|e| err(&e))?;
    ch.configure_mesh()
        .x_desc("element edge on the crack's line h, mm")
        .y_desc("P / P_c")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(&e))?;
    for band in [0.9, 1.0, 1.1] {
        let style = if band == 1.0 { BLACK.stroke_width(1) } else { RGBColor(150, 150, 150).stroke_width(1) };
        ch.draw_series(LineSeries::new([(0.0, band), (hhi * 1.15, band)], style)).map_err(|e| err(&e))?;
    }
    let mut k = 0;
    for &a in lengths {
        if let Some(p) = griffith::cohesive_load(a) {
            // The cohesive crack's load, dashed in the softening law's colour.
            let (c, y) = (colours[k % colours.len()], p / griffith::critical_load(a));
            ch.draw_series(DashedLineSeries::new([(0.0, y), (hhi * 1.15, y)], 6, 4, c.stroke_width(1)))
                .map_err(|e| err(&e))?;
        }
        for law in ["softening", "brittle"] {
            let pts: Vec<(f64, f64)> =
                runs.iter().filter(|r| r.a == a && r.law_name == law).map(|r| (r.h * 1e3, 1.0 + r.error)).collect();
            if pts.is_empty() {
                continue;
            }
            let c = colours[k % colours.len()];
            k += 1;
            let dashed = law == "brittle";
            ch.draw_series(LineSeries::new(pts.clone(), c.stroke_width(if dashed { 1 } else { 2 })))
                .map_err(|e| err(&e))?
                .label(format!("a = {:.1} mm, {law}", a * 1e3))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
            ch.draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled()))).map_err(|e| err(&e))?;
        }
    }
    fdem_verification::report::plots::series_legend(&mut ch).map_err(|e| err(&e))?;
    // Right: load against travel, the softening law, every level.
    let soft: Vec<&Run> = runs.iter().filter(|r| r.law_name == "softening").collect();
    let tmax = soft.iter().flat_map(|r| r.outcome.curve.iter().map(|c| c[0])).fold(0.0, f64::max) * 1e6;
    let lmax = soft.iter().map(|r| r.outcome.peak_load).fold(0.0, f64::max);
    let mut ch = ChartBuilder::on(&right)
        .caption("platen load against travel, softening law", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..tmax.max(1e-3) * 1.02, 0.0..lmax.max(1.0) * 1.1)
        .map_err(|e| err(&e))?;
    ch.configure_mesh()
        .x_desc("platen travel, um")
        .y_desc("platen load, N")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(&e))?;
    for (k, r) in soft.iter().enumerate() {
        let c = colours[k % colours.len()];
        ch.draw_series(LineSeries::new(r.outcome.curve.iter().map(|p| (p[0] * 1e6, p[1])), c.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(format!("a = {:.1} mm, h = {:.1} mm", r.a * 1e3, r.h * 1e3))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    for &a in lengths {
        let pc = griffith::critical_load(a);
        ch.draw_series(LineSeries::new([(0.0, pc), (tmax * 1.02, pc)], BLACK.stroke_width(1))).map_err(|e| err(&e))?;
    }
    fdem_verification::report::plots::series_legend(&mut ch).map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

fn markdown(runs: &[Run], trends: &[Trend], lengths: &[f64], speed: f64, window: f64) -> Result<String> {
    let mut md = String::new();
    writeln!(md, "# Fracture convergence: mode I growth against Griffith\n")?;
    writeln!(
        md,
        "Generated by `cargo run --release -p fdem-verification --bin fracture-study -- griffith`. A 50 x 100 mm \
         plate, 0.1 m thick, plane strain (E = 20 GPa, nu = 0.25), with a central crack of half-length a pulled \
         apart by a frictionless top platen over a roller bottom edge; tensile strength 1 MPa, G_I = {G_I} J/m^2 \
         (l_ch = E' G_I / T^2 = {:.2} mm), G_II = {G_II} J/m^2; springs 100 E t. The mesh has edge h in a band \
         of +-8h about the crack's line and meshes that line on to the plate's edges, so the crack can run \
         straight (`references/griffith_plate.py ... straight`). Nodal masses, local damping 0.8 against each \
         node's mean motion over {:.3} ms, the platen at {:.3e} m/s on every level; each run goes on until the \
         load has fallen below {} of its peak. P_c is the LEFM critical load, sqrt(E' G_I / (pi a)) W t / F(2a/W) \
         with Tada's width factor F. P_coh is the peak load of the same plate with a continuum crack whose tips \
         carry the softening law's linear cohesive zone (scikit-fem, `references/griffith_cohesive.py`): the \
         limit the softening law should converge to, below P_c because l_ch / a is not zero.\n",
        griffith::characteristic_length() * 1e3,
        window * 1e3,
        speed,
        griffith::STOP_BELOW_PEAK
    )?;
    for &a in lengths {
        let coh = griffith::cohesive_load(a);
        writeln!(
            md,
            "## a = {:.1} mm: P_c = {:.1} N, P_coh = {} (l_ch / a = {:.3})\n",
            a * 1e3,
            griffith::critical_load(a),
            coh.map_or("-".into(), |p| format!(
                "{p:.1} N ({:+.2}% of P_c)",
                100.0 * (p / griffith::critical_load(a) - 1.0)
            )),
            griffith::characteristic_length() / a
        )?;
        writeln!(
            md,
            "| law | h (mm) | elements | steps | peak across the line (N) | its error | against P_coh | platen peak (N) \
             | its error | crack area / ligament | fracture energy / (G_I area) | energy residual | wall (s) |"
        )?;
        writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|---|")?;
        for r in runs.iter().filter(|r| r.a == a) {
            let o = &r.outcome;
            writeln!(
                md,
                "| {} | {:.2} | {} | {} | {:.1} | {:+.2}% | {} | {:.1} | {:+.2}% | {:.3} | {} | {:.1e} | {:.0} |",
                r.law_name,
                r.h * 1e3,
                o.elements,
                o.steps,
                o.section_peak,
                100.0 * r.error,
                r.cohesive_error.map_or("-".into(), |e| format!("{:+.2}%", 100.0 * e)),
                o.peak_load,
                100.0 * r.platen_error,
                o.crack_area / griffith::ligament_area(a),
                r.energy_ratio.map_or("-".into(), |x| format!("{x:.4}")),
                o.balance_residual,
                o.wall_seconds
            )?;
        }
        writeln!(md)?;
        for t in trends.iter().filter(|t| t.a == a) {
            let changes = t.changes.iter().map(|c| format!("{c:+.1}")).collect::<Vec<_>>().join(", ");
            let order = match (t.order, t.extrapolated, t.extrapolated_error) {
                (Some(q), Some(x), Some(e)) => {
                    format!("; observed order {q:.2}, extrapolated limit {x:.1} N ({:+.2}% of P_c)", 100.0 * e)
                }
                _ => String::new(),
            };
            let cohesive = match t.cohesive_error_falls {
                Some(true) => "; |error against P_coh| falls at every refinement",
                Some(false) => "; |error against P_coh| does not fall at every refinement",
                None => "",
            };
            writeln!(
                md,
                "- {}: changes at each refinement {changes} N ({}){order}; fitted P = c h^m with m = {}; |error| {} \
                 at every refinement{cohesive}.",
                t.law,
                if t.changes_shrink { "shrinking" } else { "not shrinking" },
                t.load_exponent.map_or("-".into(), |m| format!("{m:.2}")),
                if t.error_falls { "falls" } else { "does not fall" }
            )?;
        }
        writeln!(md)?;
    }
    writeln!(
        md,
        "![Peak load against element size, and the load curves](figures/fracture-griffith.png)\n\nLeft: the peak \
         force across the crack's line over P_c against h, the softening law in thick lines, the brittle law in thin \
         ones; the grey lines are 10% either side, the dashed ones P_coh / P_c in the softening law's colour. \
         Right: the platen load against its travel under the softening law on every level, with P_c of each \
         crack length in black (the platen's peak overshoots the force across the line once the crack runs)."
    )?;
    Ok(md)
}

/// Every run of `lengths` x `levels` x `laws`, `jobs` at a time, with
/// local damping's mean motion over `window` seconds.
fn run_all(
    levels: &[f64],
    lengths: &[f64],
    laws: &[Law],
    meshes: &Path,
    jobs: usize,
    speed: f64,
    window: f64,
) -> Result<Vec<Run>> {
    let mut levels = levels.to_vec();
    levels.sort_by(|x, y| y.total_cmp(x));
    let mut todo = Vec::new();
    for &a in lengths {
        for &h in &levels {
            let path = mesh(meshes, a, h)?;
            for &law in laws {
                todo.push((a, h, law, path.clone()));
            }
        }
    }
    // The longest runs first, so that the two jobs end together.
    todo.sort_by(|x, y| x.1.total_cmp(&y.1));
    todo.reverse();
    super::in_parallel(jobs, todo, |(a, h, law, path): (f64, f64, Law, PathBuf)| -> Result<Run> {
        eprintln!("fracture-study: a = {:.1} mm, h = {:.2} mm, {} ...", a * 1e3, h * 1e3, law.name());
        let outcome = griffith::run_with_window(&path, a, law, speed, window).map_err(|e| anyhow!(e))?;
        let error = outcome.section_peak / griffith::critical_load(a) - 1.0;
        let platen_error = outcome.peak_load / griffith::critical_load(a) - 1.0;
        let energy_ratio = matches!(law, Law::Softening { .. })
            .then(|| outcome.fracture_energy / (G_I * outcome.crack_area.max(f64::MIN_POSITIVE)));
        eprintln!(
            "  a = {:.1} mm, h = {:.2} mm, {}: across the line {:.1} N ({:+.2}%), platen {:.1} N ({:+.2}%), \
             {} steps, {:.0} s",
            a * 1e3,
            h * 1e3,
            law.name(),
            outcome.section_peak,
            100.0 * error,
            outcome.peak_load,
            100.0 * platen_error,
            outcome.steps,
            outcome.wall_seconds
        );
        Ok(Run { a, h, law_name: law.name().into(), outcome, error, platen_error, cohesive_error: None, energy_ratio })
    })
}

/// The platen speed and damping window an earlier study's JSON was run
/// with (its `speed` and the JSON).
fn settings_of(speed: f64, v: &serde_json::Value) -> [(&'static str, f64); 2] {
    // Runs written before the window was an option used the default.
    [("speed", speed), ("mean_window", v["mean_window"].as_f64().unwrap_or(griffith::MEAN_WINDOW))]
}

pub fn study(o: super::Options) -> Result<()> {
    let levels = o.levels.unwrap_or_else(|| vec![0.0008, 0.0004, 0.0002]);
    let mut lengths = o.lengths.unwrap_or_else(|| vec![0.0125, 0.0175]);
    let names = o.laws.unwrap_or_else(|| vec!["softening".into(), "brittle".into()]);
    let laws = super::laws(&names, G_I, G_II)?;
    let mut speed = griffith::SPEED * o.speed;
    let mut window = o.window.unwrap_or(griffith::MEAN_WINDOW);
    let (out, meshes, jobs, render) = (o.out, o.meshes, o.jobs, o.render);
    ensure!(lengths.iter().all(|&a| 2.0 * a < griffith::W), "--lengths: a crack must be shorter than the plate");
    // An earlier study to merge, read (and its settings checked) first.
    let earlier = o.merge.as_deref().map(|path| super::earlier_runs::<Run, 2>(path, settings_of, [speed, window]));
    let earlier = earlier.transpose()?;
    let mut runs = match &render {
        Some(path) => {
            let (runs, s, v) = super::read_render::<Run>(path)?;
            [(_, speed), (_, window)] = settings_of(s, &v);
            if let Some(r) = runs.iter().find(|r| r.law_name != "softening" && r.law_name != "brittle") {
                bail!("{}: a run of law `{}`", path.display(), r.law_name);
            }
            lengths = runs.iter().map(|r| r.a).collect();
            lengths.sort_by(f64::total_cmp);
            lengths.dedup();
            runs
        }
        None => run_all(&levels, &lengths, &laws, &meshes, jobs, speed, window)?,
    };
    if let Some(earlier) = earlier {
        let kept = super::merge(&mut runs, earlier, |r: &Run| (r.a, r.h, r.law_name.clone()));
        eprintln!("fracture-study: {kept} runs kept from the merged study");
        lengths.extend(runs.iter().map(|r| r.a));
        lengths.sort_by(f64::total_cmp);
        lengths.dedup();
    }
    runs.sort_by(|x, y| x.a.total_cmp(&y.a).then(x.law_name.cmp(&y.law_name).reverse()).then(y.h.total_cmp(&x.h)));
    for r in &mut runs {
        r.cohesive_error = (r.law_name == "softening")
            .then(|| griffith::cohesive_load(r.a))
            .flatten()
            .map(|p| r.outcome.section_peak / p - 1.0);
    }
    let mut trends = Vec::new();
    for &a in &lengths {
        for law in ["softening", "brittle"] {
            let of: Vec<&Run> = runs.iter().filter(|r| r.a == a && r.law_name == law).collect();
            if !of.is_empty() {
                trends.push(trend(&of, a, law));
            }
        }
    }
    std::fs::create_dir_all(out.join("figures"))?;
    figure(&runs, &lengths, &out.join("figures/fracture-griffith.png"))?;
    let md = markdown(&runs, &trends, &lengths, speed, window)?;
    std::fs::write(out.join("fracture-griffith.md"), &md)?;
    let refs: Vec<_> = lengths
        .iter()
        .map(|&a| {
            serde_json::json!({
                "a": a,
                "critical_load": griffith::critical_load(a),
                "cohesive_load": griffith::cohesive_load(a),
                "griffith_stress": griffith::griffith_stress(a),
                "width_factor": griffith::width_factor(a),
                "ligament_area": griffith::ligament_area(a),
            })
        })
        .collect();
    let json = serde_json::json!({
        "case": "griffith",
        "g_i": G_I,
        "g_ii": G_II,
        "characteristic_length": griffith::characteristic_length(),
        "speed": speed,
        "mean_window": window,
        "references": refs,
        "runs": runs,
        "trends": trends,
    });
    std::fs::write(out.join("fracture-griffith.json"), serde_json::to_string_pretty(&json)? + "\n")?;
    print!("{md}");
    Ok(())
}
