//! Mesh sensitivity of the single-flaw case:
//! the embedded `single-flaw` scene, unchanged but for its mesh, on four
//! element sizes (4.0, 3.2, 2.6 and 2.1 mm, each about 1.24 times the
//! next; the scene's own is 2.6 mm) and three meshes per size (the nominal
//! size and 2% either side, which the generator triangulates
//! differently), each run until both
//! wings are as long as the flaw (30 mm) and the platen load has passed its
//! peak and fallen to half of it, or 250,000 steps.
//!
//! For each run it records the order of events (wing onset at one tip, the
//! first break at the other, the first bulk shear break, the wings reaching
//! their length), the load at onset, the wing initiation angles, the
//! orientation the wings end at when they reach their length, the peak
//! load and when the load fell to half of it, and writes them with the
//! spread per size and over all runs to `reports/mesh-sensitivity.json` and
//! `.md`.
//!
//! Usage: `cargo run --release -p fdem-verification --bin mesh-study [-- OUT_DIR] [--sizes 0.004,0.0032,0.0026,0.0021] [--factors 0.98,1,1.02] [--name mesh-sensitivity] [--softening G_I[,G_II]] [--max-steps 250000]`
//!
//! `--max-steps` caps each run (default 250,000): finer meshes take more
//! steps to the same platen travel (the step is proportional to the
//! element size), and under the softening law the peak comes later.
//!
//! `--factors` sets the meshes of each size: the nominal size times each
//! factor (default 0.98, 1 and 1.02). Other factors give further meshes
//! of the same sizes, to add to a study's sample.
//!
//! `--softening` runs the scene under the softening interface law with
//! those fracture energies (J/m^2) instead of its brittle springs.
//!
//! While it runs, `NAME.partial.json` holds the results of every run
//! finished so far (removed once the study is written), so that a study
//! stopped part-way keeps them.
//!
//! `--name` names the files written (`NAME.md`, `NAME.json`,
//! `figures/NAME-wings.png`); `reports/mesh-sample.*` is the study on nine
//! meshes of about 10,000 elements (`--sizes 0.00245,0.0026,0.00275 --name
//! mesh-sample`): how often one mesh of the scene's size puts a wing angle
//! outside its band; `reports/mesh-fine.*` the study on 1.7 and 1.4 mm
//! (`--sizes 0.0017,0.0014 --name mesh-fine`, about 21 minutes): whether
//! refinement narrows that scatter.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use fdem::analysis::cracks::{CrackReport, analyse, mean_length, spine};
use fdem::drive::{Flow, Rules, drive};
use fdem::interface::Break;
use fdem::model::SpringState;
use fdem::run::build;
use fdem::scene::Scene;
use fdem::{Simulation, SolverError};
use fdem_verification::study::{edited_builtin, range, step_bar, within_band};

/// Wing length at which the wings are measured, m (the 3 cm flaw's).
const REACH: f64 = 0.03;
/// The default cap of a run's steps.
const MAX_STEPS: u64 = 250_000;
/// The meshes of each size: the nominal size times these.
const DEFAULT_FACTORS: [f64; 3] = [0.98, 1.0, 1.02];
/// The band of the fracture tests' angle checks, degrees.
const BAND: f64 = 15.0;
/// Steps between crack analyses (and the checks of both stops).
const CHECK_EVERY: u64 = 1000;

#[derive(Debug, serde::Serialize)]
struct Case {
    nominal_size: f64,
    element_size: f64,
    elements: usize,
    onset_step: Option<u64>,
    onset_load: Option<f64>,
    onset_tip: Option<usize>,
    /// First tensile break near the other tip.
    second_tip_step: Option<u64>,
    first_shear_step: Option<u64>,
    reach_step: Option<u64>,
    /// The highest platen load (N, read at the scene's history rows), its
    /// step, and the first step after it with the load under half of it.
    peak_load: f64,
    peak_step: u64,
    half_peak_step: Option<u64>,
    /// Initiation angle from the flaw plane per tip, degrees, as the crack
    /// analysis takes it: along the wing's spine, when it first reaches two
    /// element sizes from its root.
    wing_angles: Vec<f64>,
    /// Orientation of each wing's far half, degrees from horizontal, when
    /// it first reached the flaw's length.
    end_orientations: Vec<Option<f64>>,
    wing_lengths: Vec<f64>,
    breaks_tension: usize,
    breaks_shear: usize,
    /// The order of events matches the expected one: onset, then the other
    /// tip, then the wings' reach, with any bulk shear break after onset.
    order_ok: bool,
    wall_seconds: f64,
    #[serde(skip)]
    picture: Picture,
}

/// A segment between two reference positions, m.
type Segment = [[f64; 2]; 2];

/// What the figure shows of a run, at the step the later wing reached the
/// flaw's length: the flaw's faces, the broken bulk interfaces by mode,
/// and each wing's spine as it was when its end orientation was taken.
#[derive(Debug, Default)]
struct Picture {
    flaw: Vec<Segment>,
    tension: Vec<Segment>,
    shear: Vec<Segment>,
    spines: Vec<Vec<Segment>>,
    tips: Vec<[f64; 2]>,
}

fn picture(m: &fdem::model::Model, breaks: &[Break], report: &CrackReport) -> Picture {
    let ifs = &m.interfaces;
    let seg = |i: usize| ifs.a[i].map(|n| m.nodes.pos0[n as usize]);
    let upto = report.wings.iter().filter_map(|w| w.end_step).max().unwrap_or(u64::MAX);
    let shown: Vec<Break> = breaks.iter().filter(|b| b.step <= upto).copied().collect();
    let bulk = |b: &&Break| ifs.flaw[b.interface as usize] == u32::MAX;
    let of = |mode: SpringState| -> Vec<Segment> {
        shown.iter().filter(bulk).filter(|b| b.mode == mode).map(|b| seg(b.interface as usize)).collect()
    };
    let spines = report
        .wings
        .iter()
        .map(|w| {
            let at: Vec<Break> = breaks.iter().filter(|b| w.end_step.is_none_or(|s| b.step <= s)).copied().collect();
            spine(m, &at, w.tip).into_iter().map(|i| seg(i as usize)).collect()
        })
        .collect();
    Picture {
        flaw: (0..ifs.len()).filter(|&i| ifs.flaw[i] != u32::MAX).map(seg).collect(),
        tension: of(SpringState::Tension),
        shear: of(SpringState::Shear),
        spines,
        tips: report.tips.iter().map(|t| t.pos).collect(),
    }
}

/// Nine panels, a row per element size: the cracks about the flaw when
/// both wings had reached its length, each wing's spine in black, and the
/// circles at that length about the tips.
fn figure(cases: &[Case], path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    fdem_verification::report::plots::register_font().map_err(|e| err(&e))?;
    let cols = 3;
    let rows = cases.len().div_ceil(cols);
    let (w, h) = (300u32, 400u32);
    let root = BitMapBackend::new(path, (w * cols as u32, h * rows as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (tension, shear) = (fdem_verification::report::plots::TENSION, fdem_verification::report::plots::SHEAR);
    let mm = |p: [f64; 2]| (1e3 * p[0], 1e3 * p[1]);
    for (area, c) in root.split_evenly((rows, cols)).iter().zip(cases) {
        let fmt = |v: &[f64]| v.iter().map(|a| format!("{a:.1}")).collect::<Vec<_>>().join("/");
        let ends: Vec<f64> = c.end_orientations.iter().map(|e| e.unwrap_or(f64::NAN)).collect();
        let caption = format!("h {:.2} mm: {} | end {}", 1e3 * c.element_size, fmt(&c.wing_angles), fmt(&ends));
        let mut ch = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 14))
            .margin(6)
            .x_label_area_size(20)
            .y_label_area_size(28)
            .build_cartesian_2d(10.0..90.0, 50.0..150.0)
            .map_err(|e| err(&e))?;
        ch.configure_mesh().disable_mesh().label_style(("sans-serif", 10)).draw().map_err(|e| err(&e))?;
        let p = &c.picture;
        for t in &p.tips {
            let circle: Vec<(f64, f64)> = (0..=72)
                .map(|k| {
                    let a = k as f64 * std::f64::consts::PI / 36.0;
                    mm([t[0] + REACH * a.cos(), t[1] + REACH * a.sin()])
                })
                .collect();
            ch.draw_series(std::iter::once(PathElement::new(circle, RGBColor(190, 190, 190).stroke_width(1))))
                .map_err(|e| err(&e))?;
        }
        for (segs, style) in [
            (&p.tension, tension.mix(0.5).stroke_width(2)),
            (&p.shear, shear.mix(0.7).stroke_width(2)),
            (&p.flaw, RGBColor(110, 110, 110).stroke_width(3)),
        ] {
            ch.draw_series(segs.iter().map(|s| PathElement::new(vec![mm(s[0]), mm(s[1])], style)))
                .map_err(|e| err(&e))?;
        }
        for sp in &p.spines {
            ch.draw_series(sp.iter().map(|s| PathElement::new(vec![mm(s[0]), mm(s[1])], BLACK.stroke_width(2))))
                .map_err(|e| err(&e))?;
        }
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// The mean of `v` and its sample standard deviation (`n - 1` in the
/// denominator; 0 for fewer than two values).
fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = if v.len() > 1 { v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
    (mean, var.sqrt())
}

/// A nominal size in mm as the per-size table names it: one decimal, or
/// two where one would round it (2.45 mm is not 2.4).
fn size_label(size: f64) -> String {
    let mm = 1e3 * size;
    if ((mm * 10.0).round() - mm * 10.0).abs() < 1e-6 { format!("{mm:.1}") } else { format!("{mm:.2}") }
}

/// The scene on `size`, under the softening law with `(G_I, G_II)` (J/m^2)
/// where given.
fn scene(size: f64, softening: Option<(f64, f64)>) -> Result<Scene, String> {
    let mut edits = vec![("element_size = 0.0026", format!("element_size = {size}"))];
    if let Some((g1, g2)) = softening {
        let law =
            format!("cohesion = 100e3\nlaw = \"softening\"\nfracture_energy = {g1:e}\nfracture_energy_shear = {g2:e}");
        edits.push(("cohesion = 100e3", law));
    }
    edited_builtin("single-flaw", &edits)
}

fn run(
    nominal: f64,
    size: f64,
    softening: Option<(f64, f64)>,
    max_steps: u64,
    out: &Path,
) -> Result<Case, Box<dyn std::error::Error>> {
    let start = std::time::Instant::now();
    let scene = scene(size, softening)?;
    let (_, mut sim) = build(&scene)?;
    let platen = sim.platen.ok_or("the single-flaw scene has no platen")?;
    let mut report: CrackReport = analyse(&sim.model, &sim.breaks);
    let (mut reach_step, mut half_step) = (None, None);
    // The scene's peak rule (its platen load at each history row), watched
    // without stopping: the run goes on until the wings reach their length.
    let fraction = scene.time.stop_below_peak.ok_or("the single-flaw scene has no stop_below_peak")?;
    let mut rules = Rules::until(max_steps).watch_peak(platen, fraction, scene.output.history_every);
    let bar = step_bar(max_steps);
    let mut probe = |sim: &mut Simulation, rules: &Rules| -> Result<Flow, SolverError> {
        if rules.readings.past_peak {
            half_step = half_step.or(Some(sim.step));
        }
        if !sim.step.is_multiple_of(CHECK_EVERY) {
            return Ok(Flow::Continue);
        }
        bar.set_position(sim.step);
        bar.set_message(format!("peak {:.0} N", rules.watch().map_or(0.0, |w| w.peak)));
        if reach_step.is_none() {
            report = analyse(&sim.model, &sim.breaks);
            if report.wings.len() == 2 && report.wings.iter().all(|w| w.length >= REACH) {
                reach_step = Some(sim.step);
            }
        }
        Ok(if reach_step.is_some() && half_step.is_some() {
            Flow::Stop("both wings at their length and the load past half its peak".into())
        } else {
            Flow::Continue
        })
    };
    drive(&mut sim, &mut rules, &mut [&mut probe]).into_result()?;
    let watch = *rules.watch().expect("a peak rule");
    bar.finish_and_clear();
    let onset = report.onset;
    let h = mean_length(&sim.model);
    let bulk = |b: &&fdem::interface::Break| sim.model.interfaces.flaw[b.interface as usize] == u32::MAX;
    let second_tip_step = onset.and_then(|o| {
        let other = &report.tips[o.tip ^ 1];
        sim.breaks
            .iter()
            .filter(bulk)
            .find(|b| {
                b.mode == SpringState::Tension
                    && ((b.pos[0] - other.pos[0]).powi(2) + (b.pos[1] - other.pos[1]).powi(2)).sqrt() < 3.0 * h
            })
            .map(|b| b.step)
    });
    let first_shear_step = sim.breaks.iter().filter(bulk).find(|b| b.mode == SpringState::Shear).map(|b| b.step);
    let order_ok = match (onset, second_tip_step, reach_step) {
        (Some(o), Some(s), Some(r)) => {
            sim.breaks[0].mode == SpringState::Tension
                && o.step == sim.breaks[0].step
                && o.step <= s
                && s <= r
                && first_shear_step.is_none_or(|f| f > o.step)
        }
        _ => false,
    };
    let mut csv = String::from("step,mode,x,y\n");
    for b in &sim.breaks {
        writeln!(csv, "{},{:?},{:e},{:e}", b.step, b.mode, b.pos[0], b.pos[1])?;
    }
    std::fs::write(out.join(format!("breaks-{:.0}um.csv", size * 1e6)), csv)?;
    let picture = picture(&sim.model, &sim.breaks, &report);
    let mut wings = report.wings.clone();
    wings.sort_by_key(|w| w.tip);
    Ok(Case {
        nominal_size: nominal,
        element_size: size,
        elements: sim.model.elements.len(),
        onset_step: onset.map(|o| o.step),
        onset_load: onset.map(|o| -o.platen_load),
        onset_tip: onset.map(|o| o.tip),
        second_tip_step,
        first_shear_step,
        reach_step,
        peak_load: watch.peak,
        peak_step: watch.peak_step,
        half_peak_step: half_step,
        wing_angles: wings.iter().map(|w| w.angle).collect(),
        end_orientations: wings.iter().map(|w| w.end_orientation).collect(),
        wing_lengths: wings.iter().map(|w| w.length).collect(),
        breaks_tension: sim.breaks.iter().filter(|b| b.mode == SpringState::Tension).count(),
        breaks_shear: sim.breaks.iter().filter(|b| b.mode == SpringState::Shear).count(),
        order_ok,
        wall_seconds: start.elapsed().as_secs_f64(),
        picture,
    })
}

/// `n` in words up to six.
fn count_word(n: usize) -> String {
    ["no", "one", "two", "three", "four", "five", "six"].get(n).map_or(n.to_string(), |w| w.to_string())
}

fn fmt_range(r: Option<(f64, f64)>, digits: usize) -> String {
    r.map_or("-".into(), |(lo, hi)| format!("{lo:.digits$} .. {hi:.digits$} (spread {:.digits$})", hi - lo))
}

const USAGE: &str = "usage: mesh-study [OUT_DIR] [--sizes 0.004,0.0032,0.0026,0.0021] [--factors 0.98,1,1.02] \
                     [--name mesh-sensitivity] [--softening G_I[,G_II]] [--max-steps 250000]";

fn main() -> std::process::ExitCode {
    fdem_verification::study::main_of(study)
}

fn study() -> Result<(), Box<dyn std::error::Error>> {
    let mut out = PathBuf::from("reports");
    let mut sizes = vec![0.004, 0.0032, 0.0026, 0.0021];
    let mut name = "mesh-sensitivity".to_string();
    let mut softening = None;
    let mut max_steps = MAX_STEPS;
    let mut factors = DEFAULT_FACTORS.to_vec();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--sizes" {
            let list = args.next().ok_or("--sizes needs a comma-separated list of element sizes in m")?;
            sizes = list.split(',').map(|s| s.trim().parse::<f64>()).collect::<Result<_, _>>()?;
        } else if a == "--factors" {
            let list = args.next().ok_or("--factors needs a comma-separated list of factors on each size")?;
            factors = list.split(',').map(|s| s.trim().parse::<f64>()).collect::<Result<_, _>>()?;
            if factors.is_empty() || factors.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
                return Err(format!("--factors: `{list}` must be positive numbers").into());
            }
        } else if a == "--name" {
            name = args.next().ok_or("--name needs the base name of the files to write")?;
        } else if a == "--max-steps" {
            let n = args.next().ok_or("--max-steps needs a step count")?;
            max_steps = n.parse().map_err(|_| format!("--max-steps: `{n}` is not a step count"))?;
        } else if a == "--softening" {
            let list = args.next().ok_or("--softening needs G_I[,G_II] in J/m^2")?;
            let g: Vec<f64> = list.split(',').map(|s| s.trim().parse::<f64>()).collect::<Result<_, _>>()?;
            softening = match g[..] {
                [g1] => Some((g1, g1)),
                [g1, g2] => Some((g1, g2)),
                _ => return Err("--softening needs G_I[,G_II] in J/m^2".into()),
            };
        } else if a == "--help" || a == "-h" {
            println!("{USAGE}");
            return Ok(());
        } else if a.starts_with('-') {
            return Err(format!("unknown option `{a}`\n{USAGE}").into());
        } else {
            out = PathBuf::from(a);
        }
    }
    std::fs::create_dir_all(&out)?;
    // Each finished run's results, kept as the study goes (a study of
    // fine meshes takes hours): a stopped study leaves them here.
    let partial = out.join(format!("{name}.partial.json"));
    let mut cases = Vec::new();
    for &nominal in &sizes {
        for &f in &factors {
            let size = (nominal * f * 1e6).round() / 1e6;
            eprintln!("mesh-study: h = {size} m ...");
            let c = run(nominal, size, softening, max_steps, &out)?;
            eprintln!(
                "  {} elements: onset step {:?} at {:.1?} N, wings {:.1?} deg, end {:.1?} deg, reach step {:?}, order ok {} ({:.0} s)",
                c.elements,
                c.onset_step,
                c.onset_load,
                c.wing_angles,
                c.end_orientations,
                c.reach_step,
                c.order_ok,
                c.wall_seconds
            );
            cases.push(c);
            std::fs::write(&partial, serde_json::to_string_pretty(&cases)?)
                .map_err(|e| format!("{}: {e}", partial.display()))?;
        }
    }
    let mut md = String::new();
    writeln!(md, "# Mesh sensitivity of the single-flaw case\n")?;
    writeln!(
        md,
        "Generated by `cargo run --release -p fdem-verification --bin mesh-study`. The embedded `single-flaw` scene{} \
         (quasi-static rate, uniaxial start, damping against each node's mean motion) on {}, {}; each run goes on until both wings are {:.0} mm long (the \
         flaw's length) and the platen load has fallen to half its peak. Angles in degrees: initiation from the \
         flaw plane (maximum tangential stress: 70.5), end orientation from horizontal (loading axis: 90) when the \
         wings reach their length, both along each wing's spine (its route from where it leaves the flaw to its \
         farthest point, side branches left out; `fdem::analysis::cracks`).\n",
        match softening {
            Some((g1, g2)) => format!(
                " under the softening interface law (`--softening {g1:e},{g2:e}`: G_I = {g1:e} J/m^2, \
                 G_II = {g2:e} J/m^2; the wing onset is then the first interface fully broken at a tip)"
            ),
            None => String::new(),
        },
        {
            let n = sizes.len();
            format!("{} element size{}", count_word(n), if n == 1 { "" } else { "s" })
        },
        if factors == DEFAULT_FACTORS {
            "three meshes each (the size and 2% either side)".to_string()
        } else {
            let list = factors.iter().map(|f| f.to_string()).collect::<Vec<_>>().join(", ");
            format!("{} meshes each (the size times {list})", count_word(factors.len()))
        },
        1e3 * REACH
    )?;
    writeln!(
        md,
        "| h (mm) | elements | onset step | onset load (N) | other tip | first shear | reach step | initiation angles \
         | end orientations | peak load (N) | peak step | half-peak step | order |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|---|")?;
    let opt = |v: Option<u64>| v.map_or("-".to_string(), |s| s.to_string());
    for c in &cases {
        writeln!(
            md,
            "| {:.2} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0} | {} | {} | {} |",
            1e3 * c.element_size,
            c.elements,
            opt(c.onset_step),
            c.onset_load.map_or("-".into(), |l| format!("{l:.1}")),
            opt(c.second_tip_step),
            opt(c.first_shear_step),
            opt(c.reach_step),
            c.wing_angles.iter().map(|a| format!("{a:.1}")).collect::<Vec<_>>().join(", "),
            c.end_orientations
                .iter()
                .map(|a| a.map_or("-".into(), |a| format!("{a:.1}")))
                .collect::<Vec<_>>()
                .join(", "),
            c.peak_load,
            c.peak_step,
            opt(c.half_peak_step),
            if c.order_ok { "as expected" } else { "DIFFERENT" }
        )?;
    }
    writeln!(
        md,
        "\n| h (mm) | onset load range (N) | initiation angle range | initiation mean (sd) | end orientation range \
         | end mean (sd) | within {BAND} degrees (initiation, end) | peak load range (N) |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|---|")?;
    let within = |v: &[f64], centre: f64| v.iter().filter(|a| (*a - centre).abs() < BAND).count();
    let groups: Vec<(String, Vec<&Case>)> = sizes
        .iter()
        .map(|&n| (size_label(n), cases.iter().filter(|c| c.nominal_size == n).collect()))
        .chain(std::iter::once(("all".to_string(), cases.iter().collect())))
        .collect();
    let mut summary = Vec::new();
    for (name, g) in &groups {
        let load = range(g.iter().filter_map(|c| c.onset_load));
        let angles: Vec<f64> = g.iter().flat_map(|c| c.wing_angles.iter().copied()).collect();
        let ends: Vec<f64> = g.iter().flat_map(|c| c.end_orientations.iter().flatten().copied()).collect();
        let (angle, end) = (range(angles.iter().copied()), range(ends.iter().copied()));
        let (mean_angle, sd_angle) = mean_sd(&angles);
        let (mean_end, sd_end) = mean_sd(&ends);
        let peak = range(g.iter().map(|c| c.peak_load));
        writeln!(
            md,
            "| {name} | {} | {} | {mean_angle:.1} ({sd_angle:.1}) | {} | {mean_end:.1} ({sd_end:.1}) | {} of {}, {} of {} | {} |",
            fmt_range(load, 1),
            fmt_range(angle, 1),
            fmt_range(end, 1),
            within(&angles, 70.5),
            angles.len(),
            within(&ends, 90.0),
            ends.len(),
            fmt_range(peak, 0)
        )?;
        summary.push(serde_json::json!({
            "size_mm": name, "onset_load": load, "initiation_angle": angle, "end_orientation": end,
            "mean_initiation_angle": mean_angle, "sd_initiation_angle": sd_angle,
            "mean_end_orientation": mean_end, "sd_end_orientation": sd_end, "peak_load": peak,
            "initiation_within_band": within(&angles, 70.5), "ends_within_band": within(&ends, 90.0)
        }));
    }
    let angles: Vec<f64> = cases.iter().flat_map(|c| c.wing_angles.iter().copied()).collect();
    let ends: Vec<f64> = cases.iter().flat_map(|c| c.end_orientations.iter().flatten().copied()).collect();
    writeln!(
        md,
        "\nThe wings start at about 115 degrees from horizontal (70.5 from a flaw at 45 degrees, leaning toward the \
         specimen's vertical centre line) and turn toward 90: a mean end orientation above 90 is a turn not yet \
         complete when the wing reaches the flaw's length."
    )?;
    writeln!(
        md,
        "\nWithin {BAND} degrees: {} of {} initiation angles of 70.5, {} of {} end orientations of 90.",
        within(&angles, 70.5),
        angles.len(),
        within(&ends, 90.0),
        ends.len()
    )?;
    let ((ma, sa), (me, se)) = (mean_sd(&angles), mean_sd(&ends));
    writeln!(
        md,
        "Over all runs the initiation angle averages {ma:.1} (sd {sa:.1}, standard error of the mean {:.1}) and \
         the end orientation {me:.1} (sd {se:.1}, standard error {:.1}): the sd is what one mesh scatters a single \
         wing by about the mean.",
        sa / (angles.len() as f64).sqrt(),
        se / (ends.len() as f64).sqrt()
    )?;
    // What "every wing in its band" asks of a scatter this size: with each
    // wing's angle an independent normal draw of this mean and sd.
    let (pa, pe) = (within_band(ma, sa, 70.5, BAND), within_band(me, se, 90.0, BAND));
    let all = pa.powi(angles.len() as i32) * pe.powi(ends.len() as i32);
    writeln!(
        md,
        "Were each wing's angles independent normal draws with these means and sds, a wing would start within \
         {BAND} degrees of 70.5 with probability {:.1}% and end within {BAND} of 90 with probability {:.1}%, so \
         all {} angles of a study this size would lie in their bands with probability {:.0}%.",
        100.0 * pa,
        100.0 * pe,
        angles.len() + ends.len(),
        100.0 * all
    )?;
    writeln!(
        md,
        "Load fell to half its peak in {} of {} runs.",
        cases.iter().filter(|c| c.half_peak_step.is_some()).count(),
        cases.len()
    )?;
    let all_ok = cases.iter().all(|c| c.order_ok);
    writeln!(md, "\nOrder of events the same in every run: {}.", if all_ok { "yes" } else { "no" })?;
    let figures = out.join("figures");
    std::fs::create_dir_all(&figures)?;
    figure(&cases, &figures.join(format!("{name}-wings.png")))?;
    writeln!(
        md,
        "\n![The cracks of each run when both wings had reached {:.0} mm](figures/{name}-wings.png)\n\n\
         Each panel: the broken bulk interfaces (red in tension, blue in shear) about the flaw (grey) when both \
         wings had reached the flaw's length (the grey circles about the tips), with each wing's spine, along \
         which its angles were taken, in black; the caption gives the initiation angles and the end orientations, \
         the lower tip's first. Axes in mm.",
        1e3 * REACH
    )?;
    std::fs::write(out.join(format!("{name}.md")), &md)?;
    let json = serde_json::json!({
        "reach_m": REACH, "cases": cases, "ranges": summary, "order_same_everywhere": all_ok,
        "softening": softening.map(|(g1, g2)| serde_json::json!({ "fracture_energy": g1, "fracture_energy_shear": g2 })),
        "normal_model": { "p_initiation_in_band": pa, "p_end_in_band": pe, "p_all_in_band": all },
    });
    std::fs::write(out.join(format!("{name}.json")), serde_json::to_string_pretty(&json)? + "\n")?;
    // The whole study is written: its runs are in NAME.json now.
    std::fs::remove_file(&partial).map_err(|e| format!("{}: {e}", partial.display()))?;
    print!("{md}");
    Ok(())
}
