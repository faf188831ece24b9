//! A user's own run through the `fdem` program: an output folder belongs
//! to one run, a finished run is not rewound, a physically bad run warns,
//! a running run can be watched, and errors say what they mean once.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant, SystemTime};

fn scene_text() -> String {
    super::coarse_scene_text()
}

fn temp(name: &str) -> PathBuf {
    super::temp_dir("safety", name)
}

fn fdem(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fdem")).args(args).current_dir(dir).output().expect("fdem runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Every file under `dir`: its bytes and modification time.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, (Vec<u8>, SystemTime)> {
    let mut out = BTreeMap::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_file() {
            let modified = std::fs::metadata(&p).unwrap().modified().unwrap();
            out.insert(p.clone(), (std::fs::read(&p).unwrap(), modified));
        }
    }
    out
}

/// A run interrupted part-way and resumed to its end leaves a checkpoint
/// marked complete; resuming it again, with a step count below it or not,
/// is refused with a clear error and changes no file.
#[test]
fn a_finished_run_is_not_rewound() {
    let dir = temp("rewind");
    std::fs::write(dir.join("coarse.toml"), scene_text()).unwrap();
    let out = fdem(&["run", "coarse.toml", "--steps", "3000", "--checkpoint-every", "500", "-o", "r"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let before = snapshot(&dir.join("r"));
    for extra in [&["--steps", "100"][..], &[]] {
        let again = fdem(&[&["run", "--resume", "r"][..], extra].concat(), &dir);
        assert!(!again.status.success(), "resuming a finished run must be refused");
        let msg = stderr(&again);
        assert!(msg.contains("complete") && msg.contains("nothing to resume"), "{msg}");
        assert_eq!(msg.matches("error:").count(), 1, "one error line: {msg}");
        assert!(snapshot(&dir.join("r")) == before, "a refused resume changed the folder");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--steps` below the checkpoint's step is refused, and changes nothing.
#[test]
fn resume_below_the_checkpoint_step_is_refused() {
    let dir = temp("below");
    let scene = fdem::Scene::from_toml(&scene_text(), "coarse.toml", &dir).unwrap();
    std::fs::write(dir.join("coarse.toml"), scene_text()).unwrap();
    let (mesh, sim) = fdem::run::build(&scene).unwrap();
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let opts = fdem::run::RunOptions {
        checkpoint_every: Some(500),
        interrupt: Some(flag.clone()),
        ..fdem::run::RunOptions::new(dir.join("r"))
    };
    let set = |p: &fdem::run::Progress| flag.store(p.step >= 1200, std::sync::atomic::Ordering::Relaxed);
    let (summary, _) = fdem::run::run(&scene, &mesh, sim, &opts, &mut { set }).unwrap();
    assert_eq!(summary.stop, fdem::run::Stop::Interrupted);
    // The interrupted run's last frame shows where it stopped.
    let last = format!("elements_{:06}.vtu", summary.steps);
    assert!(dir.join("r").join(&last).exists(), "no last frame {last}");
    let before = snapshot(&dir.join("r"));
    let refused = fdem(&["run", "--resume", "r", "--steps", "100"], &dir);
    assert!(!refused.status.success());
    let msg = stderr(&refused);
    assert!(msg.contains("--steps 100 is below the step"), "{msg}");
    assert!(snapshot(&dir.join("r")) == before, "a refused resume changed the folder");
    // Resumed for real: the frame past the checkpoint is gone unless the
    // run writes it again.
    let ok = fdem(&["run", "--resume", "r", "--steps", "1400"], &dir);
    assert!(ok.status.success(), "{}", stderr(&ok));
    let frames: Vec<String> = std::fs::read_dir(dir.join("r"))
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.starts_with("elements_"))
        .collect();
    assert!(!frames.contains(&last) || last == "elements_001400.vtu", "stray frame {last} in {frames:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A run into another run's folder is refused without `--overwrite`, and
/// with it no frame of the old run is left; `-o` on a file is refused
/// before anything runs.
#[test]
fn an_output_folder_belongs_to_one_run() {
    let dir = temp("folder");
    let first = fdem(&["run", "builtin:en-echelon", "--steps", "300", "-o", "shared"], &dir);
    assert!(first.status.success(), "{}", stderr(&first));
    let old = snapshot(&dir.join("shared"));
    let second = fdem(&["run", "builtin:single-flaw", "--steps", "10", "-o", "shared"], &dir);
    assert!(!second.status.success());
    let msg = stderr(&second);
    assert!(msg.contains("holds the files of a run of `builtin:en-echelon`") && msg.contains("--overwrite"), "{msg}");
    assert!(snapshot(&dir.join("shared")) == old, "a refused run changed the folder");
    std::fs::write(dir.join("shared").join("notes.txt"), "mine").unwrap();
    let third = fdem(&["run", "builtin:single-flaw", "--steps", "10", "-o", "shared", "--overwrite"], &dir);
    assert!(third.status.success(), "{}", stderr(&third));
    let names: Vec<String> =
        std::fs::read_dir(dir.join("shared")).unwrap().filter_map(|e| e.ok()?.file_name().into_string().ok()).collect();
    let frames: Vec<&String> = names.iter().filter(|n| n.ends_with(".vtu")).collect();
    assert!(frames.iter().all(|n| n.ends_with("_000000.vtu") || n.ends_with("_000010.vtu")), "{frames:?}");
    assert!(names.contains(&"notes.txt".to_string()), "--overwrite removed a file the run did not write");
    let summary = std::fs::read_to_string(dir.join("shared").join("summary.json")).unwrap();
    assert!(summary.contains("builtin:single-flaw"));

    std::fs::write(dir.join("a-file"), "x").unwrap();
    let on_file = fdem(&["run", "builtin:single-flaw", "--steps", "10", "-o", "a-file"], &dir);
    assert!(!on_file.status.success());
    let msg = stderr(&on_file);
    assert!(msg.contains("is a file, not a folder") && !msg.contains("run stopped"), "{msg}");
    assert_eq!(std::fs::read_to_string(dir.join("a-file")).unwrap(), "x");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The platen at 50 m/s shatters the specimen: the run warns about its
/// energy balance on stderr and in `summary.json`, and exits with 3 under
/// `--strict`; the same scene at its own speed does not warn.
#[test]
fn a_violent_run_warns() {
    let dir = temp("violent");
    let text = scene_text().replacen("vy = -8e-5", "vy = -50", 1);
    std::fs::write(dir.join("violent.toml"), text).unwrap();
    let out = fdem(&["run", "violent.toml", "--steps", "1000", "--strict"], &dir);
    let msg = stderr(&out);
    assert_eq!(out.status.code(), Some(3), "{msg}");
    assert!(msg.contains("warning: the energy balance misses by"), "{msg}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/violent/summary.json")).unwrap()).unwrap();
    let kinds: Vec<&str> = summary["warnings"].as_array().unwrap().iter().filter_map(|w| w["kind"].as_str()).collect();
    assert!(kinds.contains(&"energy_balance"), "{kinds:?}");
    assert!(summary["threads"].as_u64().unwrap() >= 1 && summary["version"].is_string());

    let calm =
        fdem::scene::builtin::text("single-flaw").unwrap().replacen("element_size = 0.0026", "element_size = 0.004", 1);
    std::fs::write(dir.join("calm.toml"), calm).unwrap();
    let calm = fdem(&["run", "calm.toml", "--steps", "3000", "--strict"], &dir);
    assert!(calm.status.success(), "{}", stderr(&calm));
    assert!(!stderr(&calm).contains("warning:"), "{}", stderr(&calm));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A running run can be watched: `history.csv` has rows long before the
/// run ends, and with stderr not a terminal a progress line comes at the
/// stated interval.
#[test]
fn a_running_run_can_be_watched() {
    let dir = temp("watch");
    std::fs::write(dir.join("coarse.toml"), scene_text()).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_fdem"))
        .args(["run", "coarse.toml", "--steps", "200000"])
        .env("FDEM_PROGRESS_SECONDS", "0.5")
        .current_dir(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let history = dir.join("out/coarse/history.csv");
    let start = Instant::now();
    let rows = loop {
        let rows = std::fs::read_to_string(&history).map_or(0, |t| t.lines().count().saturating_sub(1));
        if rows >= 3 || start.elapsed() > Duration::from_secs(10) {
            break rows;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    // Progress lines come every 0.5 s once a thousand steps or so have
    // been timed: read stderr as it comes, for up to 10 s (a loaded host
    // runs the test build a few times slower).
    let err = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        use std::io::BufRead;
        for line in std::io::BufReader::new(err).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let mut log = String::new();
    let progress = loop {
        match rx.recv_timeout(Duration::from_secs(10).saturating_sub(start.elapsed())) {
            Ok(line) if line.starts_with("step ") && line.contains("element-steps/s") => break true,
            Ok(line) => log += &(line + "\n"),
            Err(_) => break false,
        }
    };
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(rows >= 3, "history.csv had {rows} rows after {:?}", start.elapsed());
    assert!(progress, "no progress line in {:?}; stderr:\n{log}", start.elapsed());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An input error prints its message once and no backtrace, whatever
/// `RUST_BACKTRACE` says.
#[test]
fn input_errors_are_one_message_without_a_backtrace() {
    let dir = temp("errors");
    std::fs::write(dir.join("bad.toml"), scene_text().replacen("poisson_ratio = 0.25", "poisson_ratio = 0.7", 1))
        .unwrap();
    let text = scene_text();
    let (a, b) = (text.find("[geometry]").unwrap(), text.find("[material]").unwrap());
    let mesh = format!("{}[gmsh]\nfile = \"missing.msh\"\n\n{}", &text[..a], &text[b..]);
    std::fs::write(dir.join("mesh.toml"), mesh).unwrap();
    for (file, what) in [("bad.toml", "poisson_ratio"), ("missing.toml", "missing.toml"), ("mesh.toml", "missing.msh")]
    {
        let out = Command::new(env!("CARGO_BIN_EXE_fdem"))
            .args(["run", file])
            .env("RUST_BACKTRACE", "1")
            .current_dir(&dir)
            .output()
            .unwrap();
        let msg = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{msg}");
        assert!(msg.contains(what), "{msg}");
        assert!(!msg.contains("backtrace") && !msg.contains("Caused by"), "{msg}");
        let first = msg.lines().find(|l| l.starts_with("error:")).unwrap();
        let body = first.trim_start_matches("error: ");
        let half = &body[..body.len() / 2];
        assert_eq!(body.matches(half).count(), 1, "the message repeats itself: {first}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
