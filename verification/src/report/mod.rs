//! The comparison report: runs the elastic reference problems
//! and the paper's scenes and writes `reports/` as one HTML page with PNG
//! figures, plus the same numbers as JSON.
//!
//! * [`plan`]: what the full and the quick report run, read from
//!   `verification/data/report-plan.toml`;
//! * [`elastic`]: FDEM against the committed fine P2 reference over a sweep
//!   of mesh sizes and spring stiffnesses, beside scikit-fem's and
//!   dolfinx's P1 (error against wall time; convergence slopes);
//! * [`scenes`]: the paper's two crack cases, stepped by hand with
//!   snapshots of the crack pattern and the displacement field, side by
//!   side on the thread pool;
//! * [`stability`]: the stiff and extreme cases of the stability suite, where present;
//! * [`bench`](mod@bench): the latest criterion results, where present;
//! * [`studies`]: the mesh and loading-rate studies' results beside the
//!   page (their programs write them; the report shows them);
//! * [`plots`] and [`fields`] draw the figures (plotters, text from the
//!   font bundled in `solver/assets/`, so nothing depends on the
//!   machine's fonts); [`html`] writes the page from the JSON value,
//!   [`format`](mod@format) how it shows numbers, [`json`] writes the
//!   numbers.
//!
//! Every number in a table of the page is read from the JSON value it is
//! written from: each table row names its JSON pointer and each cell its
//! key (`data-json`, `data-key`; a study's rows also name its file,
//! `data-file`), which `tests/report` checks. Timings are
//! the only numbers that differ between runs; their keys end in `_seconds`
//! or `_per_second` (and the `performance` section is all timings), so
//! [`json::compare`] can check everything else. The solver is bit-identical
//! on any number of threads, so all other numbers are reproducible.

pub mod bench;
pub mod elastic;
pub mod error;
pub mod fields;
pub mod format;
pub mod html;
pub mod json;
pub mod plan;
pub mod plots;
pub mod scenes;
pub mod stability;
pub mod studies;

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

pub use error::ReportError;

/// Reports progress of the long stages (the binary draws bars; tests
/// ignore it).
pub trait Progress: Sync {
    /// A new stage of `total` units (steps or runs).
    fn start(&self, what: &str, total: u64);
    /// `done` units of the current stage are done.
    fn set(&self, done: u64);
    /// The current stage is over; `line` says what it gave.
    fn finish(&self, line: &str);
    /// A line about one unit of the current stage.
    fn note(&self, line: &str);
}

/// Progress that shows nothing.
pub struct Silent;

impl Progress for Silent {
    fn start(&self, _: &str, _: u64) {}
    fn set(&self, _: u64) {}
    fn finish(&self, _: &str) {}
    fn note(&self, _: &str) {}
}

/// What the report runs.
#[derive(Debug, Clone)]
pub struct Config {
    /// `"full"` (the committed report) or `"quick"` (the tests' tiny one).
    pub mode: String,
    pub elastic: Vec<elastic::Sweep>,
    pub scenes: Vec<scenes::SceneRun>,
    /// Folders searched for criterion results (`<dir>/criterion/...`).
    pub bench_dirs: Vec<PathBuf>,
}

impl Config {
    /// The committed report: the plan's `[full]` runs.
    pub fn full() -> Result<Config, ReportError> {
        Ok(Config::of("full", plan::Plan::embedded()?.full))
    }

    /// A tiny report for the tests: the plan's `[quick]` runs.
    pub fn quick() -> Result<Config, ReportError> {
        Ok(Config::of("quick", plan::Plan::embedded()?.quick))
    }

    fn of(mode: &str, runs: plan::Mode) -> Config {
        Config { mode: mode.into(), elastic: runs.elastic, scenes: runs.scenes, bench_dirs: bench::default_dirs() }
    }
}

/// Everything the page shows, as written to `report.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub mode: String,
    /// `fdem` crate version.
    pub fdem_version: String,
    pub elastic: elastic::ElasticResult,
    pub stability: stability::StabilityResult,
    pub scenes: Vec<scenes::SceneResult>,
    pub performance: Option<bench::Performance>,
    /// Wall time of the whole report, s.
    pub total_wall_seconds: f64,
}

/// How the names of the study programs' figures begin: `mesh-study`
/// writes `mesh-sensitivity-wings.png` and `mesh-sample-wings.png`,
/// `rate-study` writes `rate-sensitivity.png`, `fracture-study` writes
/// `fracture-griffith.png` and `fracture-beam.png`. No figure of the
/// report's own begins so (checked by `every_study_figure_is_kept`).
pub const STUDY_FIGURES: [&str; 3] = ["mesh-", "rate-", "fracture-"];

/// The default output folder: `reports/` at the workspace root.
pub fn default_out() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("reports")
}

/// Run everything `cfg` asks and write `out/index.html`,
/// `out/report.json` and `out/figures/*.png`.
pub fn generate(cfg: &Config, out: &Path, progress: &dyn Progress) -> Result<Report, ReportError> {
    let start = Instant::now();
    let figures = out.join("figures");
    std::fs::create_dir_all(&figures).map_err(|e| ReportError::io(&figures, e))?;
    // Read before anything is written: the benchmarks of the report this
    // one replaces, kept if no criterion results are found this time.
    let earlier = bench::carried_over(&out.join("report.json"));
    // Figures of an earlier report that this one may not draw again; the
    // study programs' figures (`mesh-study`, `rate-study`) are theirs and
    // stay.
    for entry in std::fs::read_dir(&figures).map_err(|e| ReportError::io(&figures, e))? {
        let path = entry.map_err(|e| ReportError::io(&figures, e))?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let of_a_study = STUDY_FIGURES.iter().any(|p| name.starts_with(p));
        if path.extension().is_some_and(|x| x == "png") && !of_a_study {
            std::fs::remove_file(&path).map_err(|e| ReportError::io(&path, e))?;
        }
    }
    plots::register_font()?;

    // The elastic relaxations and the stability cases are small models,
    // each stepped on one core: the cases run beside the relaxations, on
    // the other core (their wall times are each run's own).
    let quick = cfg.mode == "quick";
    let (elastic, stability) = std::thread::scope(|s| {
        let cases = s.spawn(move || stability::collect(quick));
        let elastic = elastic::run_all(&cfg.elastic, progress);
        progress.start("stability cases", 1);
        (elastic, cases.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
    });
    let elastic = elastic?;
    progress.finish(&format!("stability: {} cases", stability.rows.len()));
    let (scene_results, scene_data): (Vec<_>, Vec<_>) = scenes::run_all(&cfg.scenes, progress)?.into_iter().unzip();
    let performance = bench::collect(&cfg.bench_dirs).or(earlier);

    progress.start("figures", 1);
    let mut report = Report {
        mode: cfg.mode.clone(),
        fdem_version: fdem_version(),
        elastic,
        stability,
        scenes: scene_results,
        performance,
        total_wall_seconds: 0.0,
    };
    plots::elastic_figures(&mut report.elastic, &figures)?;
    for (r, d) in report.scenes.iter_mut().zip(&scene_data) {
        fields::scene_figures(r, d, &figures)?;
        plots::scene_figures(r, d, &figures)?;
    }
    if let Some(p) = &mut report.performance {
        let version = p.carried_from.clone().unwrap_or_else(|| report.fdem_version.clone());
        plots::performance_figure(p, &version, &figures)?;
    }
    let found = studies_beside(out, &figures)?;
    progress.finish("figures drawn");
    report.total_wall_seconds = start.elapsed().as_secs_f64();
    let value = serde_json::to_value(&report).map_err(ReportError::Json)?;
    json::write(&value, &out.join("report.json"))?;
    html::write(&value, &found, &out.join("index.html"))?;
    Ok(report)
}

/// The studies' results for the page in `out`: those beside it, else the
/// committed ones copied beside it, with the mesh studies' figure drawn
/// into `figures`.
fn studies_beside(out: &Path, figures: &Path) -> Result<studies::Studies, ReportError> {
    studies::copy_missing(&default_out(), out)?;
    let mut found = studies::read(out);
    found.figure = plots::study_figure(&found, figures)?;
    Ok(found)
}

/// Write `out/index.html` again from `out/report.json` and the studies
/// beside it (redrawing the mesh studies' figure), without running
/// anything: for a page after new study results.
pub fn render_page(out: &Path) -> Result<(), ReportError> {
    let path = out.join("report.json");
    let text = std::fs::read_to_string(&path).map_err(|e| ReportError::io(&path, e))?;
    let value: serde_json::Value = serde_json::from_str(&text).map_err(ReportError::Json)?;
    let figures = out.join("figures");
    std::fs::create_dir_all(&figures).map_err(|e| ReportError::io(&figures, e))?;
    plots::register_font()?;
    let found = studies_beside(out, &figures)?;
    html::write(&value, &found, &out.join("index.html"))
}

fn fdem_version() -> String {
    // The solver and this crate share the workspace version.
    env!("CARGO_PKG_VERSION").to_string()
}

#[cfg(test)]
mod tests {
    use super::STUDY_FIGURES;
    use super::studies::{FIGURE, KNOWN};

    /// A report written into the folder of the studies keeps each study's
    /// figure (their names begin with a study prefix) and draws its own
    /// again (its mesh-study figure's does not).
    #[test]
    fn every_study_figure_is_kept() {
        // (A study in a folder of its own keeps its figures there, where
        // the report removes nothing.)
        for k in KNOWN.iter().filter(|k| k.dir.is_empty()) {
            let name = k.figure();
            assert!(STUDY_FIGURES.iter().any(|p| name.starts_with(p)), "{name} would be removed by a new report");
        }
        assert!(!STUDY_FIGURES.iter().any(|p| FIGURE.starts_with(p)), "{FIGURE} would never be removed");
    }
}
