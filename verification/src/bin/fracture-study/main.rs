//! The fracture convergence suite's runs: each case on several mesh levels
//! under the softening interface law and the seed's brittle springs, with
//! the results in `reports/fracture-CASE.json` and `.md` and the figure
//! `reports/figures/fracture-CASE.png`.
//!
//! - `griffith`: the plate with a central crack under tension against
//!   LEFM (`griffith.rs`).
//! - `beam`: the half-notched concrete beam in three-point bending against
//!   the experiment (`beam.rs`).
//!
//! The meshes are made with gmsh (`references/*.py`, `pip install
//! gmsh==4.13.1`) into `--meshes` (default `target/fracture-meshes`),
//! once. Runs go `--jobs` at a time (default 2), each on one thread.
//!
//! Usage: `cargo run --release -p fdem-verification --bin fracture-study -- CASE [--out reports] [--levels H,...] [--laws softening,brittle] [--meshes DIR] [--jobs 2] [--speed FACTOR] [--stop FRACTION] [--window SECONDS] [--render FILE.json] [--merge FILE.json]`
//!
//! `--speed` runs the platen at that factor of its default speed (a
//! loading-rate check). `beam` also takes `--stop FRACTION`: each run stops
//! once the load has fallen below that fraction of its peak (default 0.5;
//! 0.9 is enough to find the peak in about half the steps). `--render FILE.json` writes the markdown, the JSON
//! and the figure again from an earlier run's JSON without running.
//! `--merge FILE.json` runs what the other options ask and keeps beside
//! it the runs of an earlier study's JSON that it does not run again (a
//! level, law or crack length of its own), so that a study can grow a
//! level at a time; the earlier study must have the same platen speed,
//! damping window and (`beam`) stop, or it is refused.
//! `griffith` also takes `--lengths A,...` (crack half-lengths, m).
//! `--window SECONDS` is the time local damping averages each node's
//! motion over (default `griffith::MEAN_WINDOW`, 0.244 ms, and
//! `beam::MEAN_WINDOW`, 1.25 us).

mod beam;
mod griffith;

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, anyhow, bail, ensure};
use fdem_verification::fracture::Law;

/// The options every case takes.
pub struct Options {
    pub out: PathBuf,
    pub meshes: PathBuf,
    pub levels: Option<Vec<f64>>,
    pub laws: Option<Vec<String>>,
    pub jobs: usize,
    pub speed: f64,
    pub render: Option<PathBuf>,
    /// `griffith` only.
    pub lengths: Option<Vec<f64>>,
    /// `beam` only: stop a run once the load is below this fraction of
    /// its peak.
    pub stop: Option<f64>,
    /// Local damping's mean-motion window, s.
    pub window: Option<f64>,
    /// An earlier study's JSON whose other runs join this one's.
    pub merge: Option<PathBuf>,
}

pub fn parse_list(s: &str, what: &str) -> Result<Vec<f64>> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>().with_context(|| format!("{what}: `{x}` is not a number")))
        .collect::<Result<_>>()?;
    ensure!(v.iter().all(|x| x.is_finite() && *x > 0.0), "{what}: every value must be positive");
    Ok(v)
}

/// The laws named in `names` with the case's fracture energies.
pub fn laws(names: &[String], g_i: f64, g_ii: f64) -> Result<Vec<Law>> {
    names
        .iter()
        .map(|l| match l.as_str() {
            "softening" => Ok(Law::Softening { g_i, g_ii }),
            "brittle" => Ok(Law::Brittle),
            other => Err(anyhow!("--laws: `{other}` is not `softening` or `brittle`")),
        })
        .collect()
}

/// The mesh `name` in `dir`, made by `references/SCRIPT BEFORE... OUT
/// AFTER...` unless it is there.
pub fn mesh(dir: &Path, name: &str, script: &str, before: &[String], after: &[String]) -> Result<PathBuf> {
    let path = dir.join(name);
    if path.is_file() {
        return Ok(path);
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../references").join(script);
    let partial = path.with_extension("partial.msh");
    let mut command = Command::new("python3");
    command.arg(&script).args(before).arg(&partial).args(after);
    let out = command.output().with_context(|| format!("running python3 {}", script.display()))?;
    if !out.status.success() {
        bail!(
            "{} {} failed ({}): {}\n(it needs gmsh: pip install gmsh==4.13.1)",
            script.display(),
            [before, after].concat().join(" "),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    std::fs::rename(&partial, &path).with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}

/// The settings an earlier study's JSON was run with, by name, from its
/// `speed` and the whole JSON (the case's own reading, shared by
/// `--render` and `--merge`).
pub type SettingsOf<const N: usize> = fn(f64, &serde_json::Value) -> [(&'static str, f64); N];

/// The runs of the earlier study at `path`, for [`merge`], read before
/// anything is run. Its settings (`settings_of`) must be this study's
/// (`ours`, in the same order); a difference is refused with both values.
pub fn earlier_runs<R: serde::de::DeserializeOwned, const N: usize>(
    path: &Path,
    settings_of: SettingsOf<N>,
    ours: [f64; N],
) -> Result<Vec<R>> {
    let (earlier, speed, v) = read_render::<R>(path)?;
    for ((name, theirs), ours) in settings_of(speed, &v).into_iter().zip(ours) {
        ensure!(
            (theirs - ours).abs() <= 1e-12 * ours.abs(),
            "--merge {}: its runs have {name} = {theirs:e}, this study {ours:e}; only runs of the same settings merge",
            path.display()
        );
    }
    Ok(earlier)
}

/// The `earlier` runs that `runs` does not have (by `key`), appended to
/// `runs`; how many.
pub fn merge<R, K: PartialEq>(runs: &mut Vec<R>, earlier: Vec<R>, key: impl Fn(&R) -> K) -> usize {
    let kept: Vec<R> = earlier.into_iter().filter(|e| !runs.iter().any(|r| key(r) == key(e))).collect();
    let n = kept.len();
    runs.extend(kept);
    n
}

/// `one` over every job of `todo`, `jobs` at a time, each on a pool of one
/// thread (a run's results do not depend on its thread count); the jobs
/// are taken from the end of `todo`.
pub fn in_parallel<T: Send, R: Send>(jobs: usize, todo: Vec<T>, one: impl Fn(T) -> Result<R> + Sync) -> Result<Vec<R>> {
    let queue = std::sync::Mutex::new(todo);
    let results: Vec<Result<R>> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..jobs.max(1))
            .map(|_| {
                scope.spawn(|| {
                    let single = rayon::ThreadPoolBuilder::new().num_threads(1).build();
                    let mut done = Vec::new();
                    loop {
                        let next = queue.lock().expect("no worker panicked holding the queue").pop();
                        match (next, &single) {
                            (Some(job), Ok(pool)) => done.push(pool.install(|| one(job))),
                            (Some(_), Err(e)) => return vec![Err(anyhow!("a one-thread pool: {e}"))],
                            (None, _) => return done,
                        }
                    }
                })
            })
            .collect();
        workers.into_iter().flat_map(|w| w.join().expect("a worker panicked")).collect()
    });
    results.into_iter().collect()
}

/// The `runs` list of an earlier run's JSON, its `speed`, and the whole
/// JSON (for a case's other keys).
pub fn read_render<R: serde::de::DeserializeOwned>(path: &Path) -> Result<(Vec<R>, f64, serde_json::Value)> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let v: serde_json::Value = serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))?;
    let speed = v["speed"].as_f64().ok_or_else(|| anyhow!("{}: no number `speed`", path.display()))?;
    let runs: Vec<R> = serde_json::from_value(v["runs"].clone())
        .with_context(|| format!("{}: `runs` is not a list of runs", path.display()))?;
    Ok((runs, speed, v))
}

fn main() -> Result<()> {
    fdem::simd::check_setting().map_err(anyhow::Error::msg)?;
    let mut args = std::env::args().skip(1);
    let case = args.next().ok_or_else(|| anyhow!("usage: fracture-study griffith|beam [options]"))?;
    ensure!(case == "griffith" || case == "beam", "unknown case `{case}`: the cases are `griffith` and `beam`");
    let mut o = Options {
        out: PathBuf::from("reports"),
        meshes: PathBuf::from("target/fracture-meshes"),
        levels: None,
        laws: None,
        jobs: 2,
        speed: 1.0,
        render: None,
        lengths: None,
        stop: None,
        window: None,
        merge: None,
    };
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or_else(|| anyhow!("{a} needs a value"));
        match a.as_str() {
            "--out" => o.out = PathBuf::from(value()?),
            "--meshes" => o.meshes = PathBuf::from(value()?),
            "--levels" => o.levels = Some(parse_list(&value()?, "--levels")?),
            "--lengths" if case == "griffith" => o.lengths = Some(parse_list(&value()?, "--lengths")?),
            "--stop" if case == "beam" => o.stop = Some(value()?.parse().context("--stop")?),
            "--window" => o.window = Some(parse_list(&value()?, "--window")?[0]),
            "--jobs" => o.jobs = value()?.parse().context("--jobs")?,
            "--speed" => o.speed = parse_list(&value()?, "--speed")?[0],
            "--render" => o.render = Some(PathBuf::from(value()?)),
            "--merge" => o.merge = Some(PathBuf::from(value()?)),
            "--laws" => o.laws = Some(value()?.split(',').map(|l| l.trim().to_string()).collect()),
            other => bail!("unknown option `{other}` for `{case}`"),
        }
    }
    ensure!(o.render.is_none() || o.merge.is_none(), "--render and --merge: one or the other (--render runs nothing)");
    match case.as_str() {
        "griffith" => griffith::study(o),
        _ => beam::study(o),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize, PartialEq)]
    struct R {
        h: f64,
        law_name: String,
        peak: f64,
    }

    fn study(dir: &Path, speed: f64, window: Option<f64>) -> PathBuf {
        let mut v = serde_json::json!({
            "speed": speed,
            "runs": [
                {"h": 0.004, "law_name": "softening", "peak": 1.0},
                {"h": 0.002, "law_name": "softening", "peak": 2.0},
                {"h": 0.002, "law_name": "brittle", "peak": 3.0},
            ],
        });
        if let Some(w) = window {
            v["mean_window"] = w.into();
        }
        let path = dir.join(format!("study-{speed}-{window:?}.json"));
        std::fs::write(&path, v.to_string()).expect("a temporary file");
        path
    }

    /// A merged study keeps the earlier runs it does not run again and
    /// its own in their place; an earlier study of another speed or
    /// window is refused with both values, a missing window read as the
    /// default given.
    fn settings(speed: f64, v: &serde_json::Value) -> [(&'static str, f64); 2] {
        [("speed", speed), ("mean_window", v["mean_window"].as_f64().unwrap_or(2e-5))]
    }

    #[test]
    fn merge_keeps_the_runs_not_run_again_and_refuses_other_settings() {
        let dir = std::env::temp_dir().join(format!("fracture-study-merge-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a temporary folder");
        let key = |r: &R| (r.h, r.law_name.clone());
        let path = study(&dir, 1e-3, Some(2e-5));
        let earlier = earlier_runs::<R, 2>(&path, settings, [1e-3, 2e-5]).expect("read");
        let mut runs = vec![R { h: 0.002, law_name: "softening".into(), peak: 9.0 }];
        assert_eq!(merge(&mut runs, earlier, key), 2);
        let peaks: Vec<(f64, &str, f64)> = runs.iter().map(|r| (r.h, r.law_name.as_str(), r.peak)).collect();
        assert_eq!(peaks, [(0.002, "softening", 9.0), (0.004, "softening", 1.0), (0.002, "brittle", 3.0)]);

        let e = earlier_runs::<R, 2>(&path, settings, [2e-3, 2e-5]).expect_err("another speed");
        assert!(e.to_string().contains("speed = 1e-3, this study 2e-3"), "{e}");
        let e = earlier_runs::<R, 2>(&path, settings, [1e-3, 4e-5]).expect_err("another window");
        assert!(e.to_string().contains("mean_window = 2e-5, this study 4e-5"), "{e}");

        let without = study(&dir, 1e-3, None);
        let earlier = earlier_runs::<R, 2>(&without, settings, [1e-3, 2e-5]).expect("the default window");
        assert_eq!(earlier.len(), 3);
        std::fs::remove_dir_all(&dir).ok();
    }
}
