//! Loading-rate sensitivity of the single-flaw case past wing onset: the
//! embedded `single-flaw` scene, unchanged but for its platen speed (the
//! paper's 0.001 cm/s times each factor), each run until the platen load
//! has passed its peak and fallen to half of it (the scene's own stop) or
//! `400,000 / factor` steps.
//!
//! For each speed it records the load against the platen's travel (read
//! every 50 steps, the scene's history rows), the wing-onset load, the
//! peak load and the travel at it, and the wings' initiation angles and
//! end orientations (`fdem::analysis::cracks`), and writes them to
//! `reports/rate-sensitivity.json` and `.md` with the figure
//! `reports/figures/rate-sensitivity.png`. The fracture tests' quasi-static
//! check is on the onset load (`verification/tests/fracture`);
//! this shows what happens after it. The five default speeds take about
//! 13 minutes on two cores.
//!
//! With `--nodal` the scene runs with nodal masses (`[time] mass =
//! "nodal"`, every node at the stability limit of the scene's step) and
//! the files are `rate-nodal.*` (figure `rate-nodal.png`).
//!
//! Usage: `cargo run --release -p fdem-verification --bin rate-study [-- OUT_DIR] [--speeds 1,0.5,0.25] [--nodal]`

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use fdem::analysis::cracks::analyse;
use fdem::drive::{Flow, Rules, Stop, drive};
use fdem::run::build;
use fdem::{Simulation, SolverError};
use fdem_verification::study::{edited_builtin, range, step_bar};

/// The scene's platen speed line and its speed, m/s.
const SPEED_LINE: &str = "vy = -1e-5";
const SPEED: f64 = 1e-5;
/// Steps between load readings (the scene's history rows).
const LOAD_EVERY: u64 = 50;
/// Platen travels at which the table compares the loads, m.
const COMPARE_AT: [f64; 2] = [0.3e-6, 0.5e-6];
/// Readings of each load curve kept in the JSON file.
const CURVE_POINTS: usize = 400;

#[derive(Debug, serde::Serialize)]
struct Speed {
    factor: f64,
    steps: u64,
    /// Platen travel (m) and load (N, compressive positive) every
    /// `LOAD_EVERY` steps (for the figure and the table).
    #[serde(skip)]
    travel: Vec<f64>,
    #[serde(skip)]
    load: Vec<f64>,
    /// The same curve at no more than `CURVE_POINTS` evenly spaced
    /// readings, `[travel m, load N]` (for the JSON file).
    curve: Vec<[f64; 2]>,
    onset_load: Option<f64>,
    peak_load: f64,
    peak_travel: f64,
    half_peak: bool,
    wing_angles: Vec<f64>,
    end_orientations: Vec<Option<f64>>,
    wall_seconds: f64,
}

impl Speed {
    /// The load at travel `t`, linearly between readings; `None` past the
    /// run's end.
    fn load_at(&self, t: f64) -> Option<f64> {
        let k = self.travel.iter().position(|&x| x >= t)?;
        if k == 0 {
            return Some(self.load[0]);
        }
        let (x0, x1) = (self.travel[k - 1], self.travel[k]);
        Some(self.load[k - 1] + (self.load[k] - self.load[k - 1]) * (t - x0) / (x1 - x0))
    }
}

fn run(factor: f64, nodal: bool) -> Result<Speed, Box<dyn std::error::Error>> {
    let start = std::time::Instant::now();
    let cap = (400_000.0 / factor).ceil() as u64;
    let mut edits = vec![(SPEED_LINE, format!("vy = {:e}", -SPEED * factor))];
    if nodal {
        edits.push(("density_scale = 2500", "density_scale = 2500\nmass = \"nodal\"".to_string()));
    }
    let scene = edited_builtin("single-flaw", &edits)?;
    let (_, mut sim) = build(&scene)?;
    let platen = sim.platen.ok_or("the single-flaw scene has no platen")?;
    if scene.output.history_every != LOAD_EVERY {
        return Err(format!(
            "the scene's history rows are every {} steps, the study's readings every {LOAD_EVERY}",
            scene.output.history_every
        )
        .into());
    }
    let fraction = scene.time.stop_below_peak.ok_or("the single-flaw scene has no stop_below_peak")?;
    // The scene's own stop past the peak, its load read at each history row.
    let mut rules = Rules::until(cap).past_peak(platen, fraction, scene.output.history_every);
    let (mut travel, mut load, mut peak_travel) = (vec![0.0], vec![0.0], 0.0);
    let bar = step_bar(cap);
    let mut curve = |sim: &mut Simulation, rules: &Rules| -> Result<Flow, SolverError> {
        if rules.readings.load_now {
            let (f, u) = sim.group_load(platen);
            let (t, l) = (-u[1], -f[1]);
            if rules.watch().is_some_and(|w| w.peak_step == sim.step) {
                peak_travel = t;
            }
            travel.push(t);
            load.push(l);
        }
        if sim.step.is_multiple_of(1000) {
            bar.set_position(sim.step);
            bar.set_message(format!(
                "load {:.0} N, peak {:.0} N",
                load.last().unwrap_or(&0.0),
                rules.watch().map_or(0.0, |w| w.peak)
            ));
        }
        Ok(Flow::Continue)
    };
    let half_peak = matches!(drive(&mut sim, &mut rules, &mut [&mut curve]).into_result()?, Stop::PastPeak { .. });
    let watch = *rules.watch().expect("a peak rule");
    bar.finish_and_clear();
    let every = travel.len().div_ceil(CURVE_POINTS).max(1);
    let curve = travel.iter().zip(&load).step_by(every).map(|(&t, &l)| [t, l]).collect();
    let report = analyse(&sim.model, &sim.breaks);
    let mut wings = report.wings.clone();
    wings.sort_by_key(|w| w.tip);
    Ok(Speed {
        factor,
        steps: sim.step,
        travel,
        load,
        curve,
        onset_load: report.onset.map(|o| -o.platen_load),
        peak_load: watch.peak,
        peak_travel,
        half_peak,
        wing_angles: wings.iter().map(|w| w.angle).collect(),
        end_orientations: wings.iter().map(|w| w.end_orientation).collect(),
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

/// Load against platen travel, a line per speed, each peak marked.
fn figure(runs: &[Speed], path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    fdem_verification::report::plots::register_font().map_err(|e| err(&e))?;
    let root = BitMapBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let tmax = runs.iter().flat_map(|r| r.travel.last().copied()).fold(0.0, f64::max) * 1e6;
    let lmax = runs.iter().map(|r| r.peak_load).fold(0.0, f64::max);
    let mut ch = ChartBuilder::on(&root)
        .caption("single flaw: platen load against travel at each platen speed", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..tmax * 1.02, 0.0..lmax * 1.08)
        .map_err(|e| err(&e))?;
    ch.configure_mesh()
        .x_desc("platen travel, um")
        .y_desc("platen load (compressive), N")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(&e))?;
    let colours = &fdem_verification::report::plots::COLOURS;
    for (k, r) in runs.iter().enumerate() {
        let c = colours[k % colours.len()];
        let pts = r.travel.iter().zip(&r.load).map(|(&t, &l)| (t * 1e6, l));
        ch.draw_series(LineSeries::new(pts, c.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(format!("{} x the paper's speed: peak {:.0} N", r.factor, r.peak_load))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
        ch.draw_series(std::iter::once(Circle::new((r.peak_travel * 1e6, r.peak_load), 4, c.filled())))
            .map_err(|e| err(&e))?;
    }
    fdem_verification::report::plots::series_legend(&mut ch).map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

const USAGE: &str = "usage: rate-study [OUT_DIR] [--speeds 1,0.5,0.25] [--nodal]";

fn main() -> std::process::ExitCode {
    fdem_verification::study::main_of(study)
}

fn study() -> Result<(), Box<dyn std::error::Error>> {
    let mut out = PathBuf::from("reports");
    let mut factors = vec![1.0, 0.5, 0.25, 0.125, 0.0625];
    let mut nodal = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--nodal" {
            nodal = true;
        } else if a == "--speeds" {
            let list = args.next().ok_or("--speeds needs a comma-separated list of factors of the paper's speed")?;
            factors = list.split(',').map(|s| s.trim().parse::<f64>()).collect::<Result<_, _>>()?;
            if let Some(bad) = factors.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
                return Err(format!("--speeds: {bad} is not a positive factor").into());
            }
        } else if a == "--help" || a == "-h" {
            println!("{USAGE}");
            return Ok(());
        } else if a.starts_with('-') {
            return Err(format!("unknown option `{a}`\n{USAGE}").into());
        } else {
            out = PathBuf::from(a);
        }
    }
    std::fs::create_dir_all(out.join("figures"))?;
    let mut runs = Vec::new();
    for &f in &factors {
        eprintln!("rate-study: {f} x the paper's speed ...");
        let r = run(f, nodal)?;
        eprintln!(
            "  {} steps: onset {:.2?} N, peak {:.1} N at {:.3} um, wings {:.1?}, ends {:.1?} ({:.0} s)",
            r.steps,
            r.onset_load,
            r.peak_load,
            r.peak_travel * 1e6,
            r.wing_angles,
            r.end_orientations,
            r.wall_seconds
        );
        runs.push(r);
    }
    let stem = if nodal { "rate-nodal" } else { "rate-sensitivity" };
    figure(&runs, &out.join("figures").join(format!("{stem}.png")))?;

    let mut md = String::new();
    let (title, flag, masses) = if nodal {
        (" with nodal masses", " -- --nodal", ", with nodal masses (`[time] mass = \"nodal\"`)")
    } else {
        ("", "", "")
    };
    writeln!(md, "# Loading-rate sensitivity of the single-flaw case{title}\n")?;
    writeln!(
        md,
        "Generated by `cargo run --release -p fdem-verification --bin rate-study{flag}`. The embedded `single-flaw` \
         scene (its own 2.6 mm mesh){masses} at fractions of the paper's platen speed (0.001 cm/s), each run until its \
         platen load has fallen to half its peak. Loads in N (compressive), platen travel in um, angles in degrees \
         as the crack analysis takes them (initiation from the flaw plane, end orientation from horizontal where \
         the wing reaches the flaw's length; the lower tip first).\n"
    )?;
    let cols: Vec<String> = runs.iter().map(|r| format!("{}", r.factor)).collect();
    writeln!(md, "| speed (x the paper's) | {} |", cols.join(" | "))?;
    writeln!(md, "|---|{}", "---|".repeat(runs.len()))?;
    let row = |name: &str, f: &dyn Fn(&Speed) -> String| -> String {
        format!("| {name} | {} |", runs.iter().map(f).collect::<Vec<_>>().join(" | "))
    };
    let list = |v: &[f64]| v.iter().map(|a| format!("{a:.1}")).collect::<Vec<_>>().join(", ");
    writeln!(md, "{}", row("steps", &|r| r.steps.to_string()))?;
    writeln!(md, "{}", row("wing-onset load", &|r| r.onset_load.map_or("-".into(), |l| format!("{l:.2}"))))?;
    for t in COMPARE_AT {
        let name = format!("load at {:.1} um", t * 1e6);
        writeln!(md, "{}", row(&name, &|r| r.load_at(t).map_or("-".into(), |l| format!("{l:.1}"))))?;
    }
    writeln!(md, "{}", row("peak load", &|r| format!("{:.0}", r.peak_load)))?;
    writeln!(md, "{}", row("travel at the peak", &|r| format!("{:.2}", r.peak_travel * 1e6)))?;
    writeln!(md, "{}", row("fell to half the peak", &|r| (if r.half_peak { "yes" } else { "no" }).into()))?;
    writeln!(md, "{}", row("initiation angles", &|r| list(&r.wing_angles)))?;
    let ends = |r: &Speed| list(&r.end_orientations.iter().map(|e| e.unwrap_or(f64::NAN)).collect::<Vec<_>>());
    writeln!(md, "{}", row("end orientations", &ends))?;
    let onset: Vec<f64> = runs.iter().filter_map(|r| r.onset_load).collect();
    let halvings = onset.windows(2).map(|w| 100.0 * (w[1] - w[0]).abs() / w[0]).fold(0.0, f64::max);
    let (lo, hi) = range(runs.iter().map(|r| r.peak_load)).ok_or("no speed to report")?;
    writeln!(
        md,
        "\nThe onset load moves by at most {halvings:.2}% from one speed to the next; the peak load ranges from \
         {lo:.0} to {hi:.0} N ({:.0}% of the highest).\n",
        100.0 * (hi - lo) / hi
    )?;
    writeln!(
        md,
        "![Platen load against travel at each speed](figures/{stem}.png)\n\nEach line: the platen load \
         against its travel at one speed, read every {LOAD_EVERY} steps; the dot marks its peak."
    )?;
    std::fs::write(out.join(format!("{stem}.md")), &md)?;
    let json = serde_json::json!({ "load_every_steps": LOAD_EVERY, "nodal_masses": nodal, "speeds": runs });
    std::fs::write(out.join(format!("{stem}.json")), serde_json::to_string_pretty(&json)? + "\n")?;
    print!("{md}");
    Ok(())
}
