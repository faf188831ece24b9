//! The comparison report: runs the elastic reference problems and
//! the paper's scenes and writes `reports/index.html` with its figures and
//! `reports/report.json`; or compares the non-timing numbers of two
//! `report.json` files (what CI checks against the committed report).
//!
//! Usage:
//!
//! ```text
//! cargo run --release -p fdem-verification --bin report                 # writes reports/
//! cargo run --release -p fdem-verification --bin report -- --out DIR --quick
//! cargo run --release -p fdem-verification --bin report -- --compare NEW.json OLD.json
//! cargo run --release -p fdem-verification --bin report -- --page      # index.html from report.json
//! ```

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Parser;
use fdem_verification::report::{Config, Progress, default_out, generate, json};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

#[derive(Parser)]
#[command(name = "report", about = "Write the fdem comparison report (HTML, PNG figures, JSON)")]
struct Cli {
    /// Output folder (default: the workspace's reports/).
    #[arg(short, long)]
    out: Option<PathBuf>,
    /// A tiny report (one small elastic problem, a coarse fast-loaded scene).
    #[arg(long)]
    quick: bool,
    /// Compare the non-timing numbers of two report.json files and exit.
    #[arg(long, num_args = 2, value_names = ["NEW", "OLD"])]
    compare: Option<Vec<PathBuf>>,
    /// Relative tolerance of --compare (0: equal).
    #[arg(long, default_value_t = 0.0)]
    rel_tol: f64,
    /// Write index.html again from the output folder's report.json and the
    /// study results beside it, running nothing.
    #[arg(long, conflicts_with_all = ["quick", "compare"])]
    page: bool,
}

/// Progress bars on a terminal, plain lines otherwise.
struct Bars {
    bar: Mutex<Option<ProgressBar>>,
    tty: bool,
    start: Instant,
}

impl Progress for Bars {
    fn start(&self, what: &str, total: u64) {
        let bar = ProgressBar::new(total);
        if !self.tty {
            bar.set_draw_target(ProgressDrawTarget::hidden());
            eprintln!("[{:6.1} s] {what} ...", self.start.elapsed().as_secs_f64());
        }
        bar.set_style(
            ProgressStyle::with_template("{msg:48} {bar:30} {pos}/{len}  {elapsed} (eta {eta})")
                .expect("valid template"),
        );
        bar.set_message(what.to_string());
        *self.bar.lock().expect("progress lock") = Some(bar);
    }
    fn set(&self, done: u64) {
        if let Some(b) = self.bar.lock().expect("progress lock").as_ref() {
            b.set_position(done);
        }
    }
    fn note(&self, line: &str) {
        let guard = self.bar.lock().expect("progress lock");
        let line = format!("[{:6.1} s]   {line}", self.start.elapsed().as_secs_f64());
        match guard.as_ref() {
            Some(b) if self.tty => b.println(line),
            _ => eprintln!("{line}"),
        }
    }
    fn finish(&self, line: &str) {
        if let Some(b) = self.bar.lock().expect("progress lock").take() {
            b.finish_and_clear();
        }
        eprintln!("[{:6.1} s] {line}", self.start.elapsed().as_secs_f64());
    }
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    fdem::simd::check_setting().map_err(anyhow::Error::msg)?;
    if let Some(files) = cli.compare {
        let read = |p: &PathBuf| -> Result<serde_json::Value> {
            let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            serde_json::from_str(&text).with_context(|| format!("parsing {}", p.display()))
        };
        let (new, old) = (read(&files[0])?, read(&files[1])?);
        let diffs = json::compare(&new, &old, cli.rel_tol);
        for d in &diffs {
            println!("{d}");
        }
        if !diffs.is_empty() {
            bail!("{} non-timing values differ between {} and {}", diffs.len(), files[0].display(), files[1].display());
        }
        println!("the non-timing numbers of {} and {} agree", files[0].display(), files[1].display());
        return Ok(());
    }
    let out = cli.out.unwrap_or_else(default_out);
    if cli.page {
        fdem_verification::report::render_page(&out)
            .with_context(|| format!("writing the page in {} from its report.json", out.display()))?;
        println!("{} written from {}", out.join("index.html").display(), out.join("report.json").display());
        return Ok(());
    }
    let cfg = if cli.quick { Config::quick() } else { Config::full() }?;
    let progress = Bars { bar: Mutex::new(None), tty: std::io::stderr().is_terminal(), start: Instant::now() };
    let report = generate(&cfg, &out, &progress).with_context(|| format!("writing the report to {}", out.display()))?;
    println!(
        "report written to {} (index.html, report.json, figures/) in {:.1} s",
        out.display(),
        report.total_wall_seconds
    );
    Ok(())
}
