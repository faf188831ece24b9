//! Nothing lost: checkpoints and resuming, and what a run that
//! stops leaves on disk.
//!
//! The scene is the built-in single flaw on a coarse mesh (4 mm, about
//! 4,500 elements) loaded eight times faster than its scene file, so that
//! springs break within the first few thousand steps (the first near step
//! 1,330) and the flaw faces are in contact throughout.
//!
//! * A run interrupted at step 2,000 (between breaks) and resumed from its
//!   checkpoint in a fresh simulation ends in the state of the straight
//!   run, bit for bit in every node, interface, break and contact, with the
//!   same history rows and frames.
//! * The `fdem` program, killed with SIGKILL after its first checkpoint,
//!   resumed, stopped with SIGTERM, resumed again, writes the files of the
//!   uninterrupted run byte for byte (but the wall times in summary.json).
//! * A missing, foreign, truncated, corrupt, other-version or other-scene
//!   checkpoint is refused with the typed error naming the file and why.
//! * A diverging run leaves readable files saying why it stopped.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use fdem::checkpoint::{self, Fingerprint, RunState};
use fdem::error::CheckpointError;
use fdem::run::{RunOptions, Stop, build, run};
use fdem::{Scene, Simulation, SolverError};

const STEPS: u64 = 5000;

fn scene_text() -> String {
    super::coarse_scene_text()
}

fn scene() -> Scene {
    Scene::from_toml(&scene_text(), "single-flaw (coarse, fast)", Path::new(".")).unwrap()
}

fn temp(name: &str) -> PathBuf {
    super::temp_dir("checkpoint", name)
}

fn bits(v: &[[f64; 2]]) -> Vec<[u64; 2]> {
    v.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect()
}

/// Every field the future of a run depends on, compared bit for bit.
fn assert_same_state(a: &Simulation, b: &Simulation) {
    assert_eq!(a.step, b.step);
    assert_eq!(a.time.to_bits(), b.time.to_bits());
    let (na, nb) = (&a.model.nodes, &b.model.nodes);
    assert!(bits(&na.pos) == bits(&nb.pos), "positions differ");
    assert!(bits(&na.vel) == bits(&nb.vel), "velocities differ");
    assert!(bits(&na.force) == bits(&nb.force), "forces differ");
    let (ia, ib) = (&a.model.interfaces, &b.model.interfaces);
    assert_eq!(ia.state, ib.state, "spring states differ");
    assert!(bits(&ia.normal) == bits(&ib.normal) && bits(&ia.shear) == bits(&ib.shear), "spring forces differ");
    assert_eq!(format!("{:?}", a.breaks), format!("{:?}", b.breaks), "breaks differ");
    let (ca, cb) = (&a.contacts, &b.contacts);
    assert_eq!(ca.active, cb.active);
    assert_eq!(ca.pairs, cb.pairs);
    assert_eq!(format!("{:?}", ca.pair_shear), format!("{:?}", cb.pair_shear));
    let list = |c: &fdem::contact::Contacts| format!("{:?}", c.list().collect::<Vec<_>>());
    assert_eq!(list(ca), list(cb), "contacts differ");
    assert_eq!(
        (ca.builds, ca.since_build, ca.stale, ca.separated),
        (cb.builds, cb.since_build, cb.stale, cb.separated)
    );
    for (x, y) in [
        (a.kinetic, b.kinetic),
        (a.friction_work, b.friction_work),
        (a.damping_work, b.damping_work),
        (a.external_work, b.external_work),
        (a.breaking_energy, b.breaking_energy),
    ] {
        assert_eq!(x.to_bits(), y.to_bits(), "an energy account differs");
    }
}

/// Whether a summary key is a wall time (the run's, or the stages':
/// [`fdem::timing`]), which a resumed run need not repeat.
fn is_wall_time(name: &str) -> bool {
    name.contains("wall") || name == "element_steps_per_second" || name == "stage_times"
}

/// Whether a history column is a wall time: the run's, or a stage's.
fn is_wall_column(name: &str) -> bool {
    is_wall_time(name) || fdem::timing::StageTimes::NAMES.iter().any(|stage| name.contains(stage))
}

/// `history.csv` without its wall-time columns.
fn without_wall_times(csv: &[u8]) -> Vec<String> {
    let text = std::str::from_utf8(csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let keep: Vec<bool> = header.iter().map(|h| !is_wall_column(h)).collect();
    text.lines()
        .map(|l| {
            if l.starts_with('#') {
                return l.to_string();
            }
            l.split(',').zip(&keep).filter(|(_, k)| **k).map(|(v, _)| v).collect::<Vec<_>>().join(",")
        })
        .collect()
}

/// The output files of two runs, the same but for the checkpoint (whose
/// wall time differs) and the wall times in `summary.json` and
/// `history.csv`.
fn assert_same_files(a: &Path, b: &Path) {
    let names = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n != checkpoint::FILE_NAME)
            .collect();
        v.sort();
        v
    };
    let (na, nb) = (names(a), names(b));
    assert_eq!(na, nb, "different files in {} and {}", a.display(), b.display());
    for n in &na {
        let (x, y) = (std::fs::read(a.join(n)).unwrap(), std::fs::read(b.join(n)).unwrap());
        if n == "summary.json" {
            let strip = |bytes: &[u8]| {
                let mut v: serde_json::Value = serde_json::from_slice(bytes).unwrap();
                let o = v.as_object_mut().unwrap();
                assert!(o.contains_key("wall_seconds"), "summary.json has no wall time");
                o.retain(|k, _| !is_wall_time(k));
                v
            };
            assert_eq!(strip(&x), strip(&y), "summary.json differs beyond its wall times");
        } else if n == "history.csv" {
            assert_eq!(without_wall_times(&x), without_wall_times(&y), "history.csv differs beyond its wall times");
        } else {
            assert!(x == y, "{n} differs between {} and {}", a.display(), b.display());
        }
    }
}

#[test]
fn resumed_run_is_bit_identical_to_a_straight_run() {
    let scene = scene();
    let (mesh, sim) = build(&scene).unwrap();
    let (straight_dir, resumed_dir) = (temp("straight"), temp("resumed"));
    let opts = RunOptions { steps: Some(STEPS), ..RunOptions::new(&straight_dir) };
    let (straight_summary, straight) = run(&scene, &mesh, sim, &opts, &mut |_: &fdem::run::Progress| ()).unwrap();
    assert_eq!(straight_summary.stop, Stop::Steps);

    // Stop part-way as a signal would: the flag is set at step 2,000.
    let flag = Arc::new(AtomicBool::new(false));
    let opts = RunOptions {
        steps: Some(STEPS),
        checkpoint_every: Some(700),
        interrupt: Some(Arc::clone(&flag)),
        ..RunOptions::new(&resumed_dir)
    };
    let (_, sim) = build(&scene).unwrap();
    let (summary, part) =
        run(&scene, &mesh, sim, &opts, &mut |p: &fdem::run::Progress| flag.store(p.step >= 2000, Ordering::Relaxed))
            .unwrap();
    assert_eq!((summary.stop, part.step), (Stop::Interrupted, 2000));
    let (before, after): (Vec<&fdem::interface::Break>, Vec<_>) = straight.breaks.iter().partition(|b| b.step <= 2000);
    assert!(
        !before.is_empty() && !after.is_empty(),
        "the test needs breaks before and after the checkpoint: {} before, {} after",
        before.len(),
        after.len()
    );
    assert!(part.contacts.contact_count() > 0, "no contact at the checkpoint");
    let history = std::fs::read_to_string(resumed_dir.join("history.csv")).unwrap();
    let last = history.lines().last().unwrap();
    assert!(last.starts_with("# stop: Interrupted at step 2000: interrupted; resume with"), "{last}");
    drop(part);

    // Resume in a fresh simulation.
    let (_, fresh) = build(&scene).unwrap();
    let opts = RunOptions { resume: Some(resumed_dir.join(checkpoint::FILE_NAME)), ..RunOptions::new(&resumed_dir) };
    let (summary, resumed) = run(&scene, &mesh, fresh, &opts, &mut |_: &fdem::run::Progress| ()).unwrap();
    assert_eq!((summary.stop, resumed.step), (Stop::Steps, STEPS), "the step target comes from the checkpoint");
    // So does the checkpoint interval; at the end the checkpoint is brought
    // up to the final state and marked complete.
    let (_, mut last) = build(&scene).unwrap();
    let state = checkpoint::read(&resumed_dir.join(checkpoint::FILE_NAME), &scene, &mut last).unwrap();
    assert_eq!((last.step, state.checkpoint_every), (STEPS, Some(700)));
    assert!(state.complete.as_deref().is_some_and(|c| c.starts_with("stop: Steps at step 5000")), "{state:?}");
    assert_same_state(&straight, &resumed);
    assert_same_files(&straight_dir, &resumed_dir);
    for d in [straight_dir, resumed_dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// The coarse single flaw without its flaw, under a dead load of 0.1 MPa
/// on its top, springs out of reach of breaking, relaxed with nodal masses
/// and kinetic damping with a search over three motions at its restarts,
/// to the unbalanced-force ratio 1e-5 (about 9,300 steps, 31 searches).
fn scene_search() -> Scene {
    let text = super::scenes::static_search_relaxation(&scene_text()).replacen(
        "\nsafety = 0.9",
        "\nstop_unbalanced_ratio = 1e-5\nmass = \"nodal\"\nsafety = 0.9",
        1,
    );
    Scene::from_toml(&text, "single-flaw (no flaw, static, search)", Path::new(".")).unwrap()
}

/// A relaxation with a search, interrupted between its searches and
/// resumed from its checkpoint in a fresh simulation, converges at the
/// straight run's step, after as many searches, in its state bit for bit
/// and with its files.
#[test]
fn resumed_relaxation_with_a_search_is_bit_identical_to_a_straight_run() {
    let scene = scene_search();
    let (mesh, sim) = build(&scene).unwrap();
    let (straight_dir, resumed_dir) = (temp("search-straight"), temp("search-resumed"));
    let (straight_summary, straight) =
        run(&scene, &mesh, sim, &RunOptions::new(&straight_dir), &mut |_: &fdem::run::Progress| ()).unwrap();
    assert_eq!(straight_summary.stop, Stop::Converged);
    let searches = |s: &Simulation| s.search.as_ref().map_or(0, |s| s.searches);
    let flag = Arc::new(AtomicBool::new(false));
    let opts =
        RunOptions { checkpoint_every: Some(700), interrupt: Some(Arc::clone(&flag)), ..RunOptions::new(&resumed_dir) };
    let (_, sim) = build(&scene).unwrap();
    let (summary, part) =
        run(&scene, &mesh, sim, &opts, &mut |p: &fdem::run::Progress| flag.store(p.step >= 4000, Ordering::Relaxed))
            .unwrap();
    assert_eq!(summary.stop, Stop::Interrupted);
    assert!(
        searches(&part) >= 3 && searches(&part) + 3 <= searches(&straight),
        "the test needs searches before and after the checkpoint: {} of {}",
        searches(&part),
        searches(&straight)
    );
    drop(part);
    let (_, fresh) = build(&scene).unwrap();
    let opts = RunOptions { resume: Some(resumed_dir.join(checkpoint::FILE_NAME)), ..RunOptions::new(&resumed_dir) };
    let (summary, resumed) = run(&scene, &mesh, fresh, &opts, &mut |_: &fdem::run::Progress| ()).unwrap();
    assert_eq!((summary.stop, resumed.step), (Stop::Converged, straight.step));
    assert_eq!(searches(&resumed), searches(&straight));
    assert_same_state(&straight, &resumed);
    assert_same_files(&straight_dir, &resumed_dir);
    for d in [straight_dir, resumed_dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// The `top_fy` column of a run's history.csv, by step.
fn platen_loads(dir: &Path) -> Vec<(u64, f64)> {
    let text = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "top_fy").expect("a top_fy column");
    lines
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            (v[0].parse::<f64>().unwrap() as u64, v[col].parse::<f64>().unwrap())
        })
        .collect()
}

/// `time.stop_below_peak` (the scene's 0.5): the run stops at the first
/// history row whose platen load is under half the highest before it, and
/// a run interrupted between the peak and that row and resumed stops at
/// the same row with the same files (the peak is taken again from the
/// checkpoint's history rows).
#[test]
fn run_stops_once_the_load_has_fallen_to_half_its_peak_also_when_resumed() {
    let scene = scene();
    assert_eq!(scene.time.stop_below_peak, Some(0.5), "the single-flaw scene stops at half its peak");
    let (mesh, sim) = build(&scene).unwrap();
    let (straight_dir, resumed_dir) = (temp("peak-straight"), temp("peak-resumed"));
    let opts = RunOptions { steps: Some(60_000), ..RunOptions::new(&straight_dir) };
    let (summary, straight) = run(&scene, &mesh, sim, &opts, &mut |_: &fdem::run::Progress| ()).unwrap();
    let loads = platen_loads(&straight_dir);
    let (&(last_step, last), before) = loads.split_last().unwrap();
    let (peak_step, peak) = before.iter().fold((0, 0.0f64), |m, &(s, f)| if f.abs() > m.1 { (s, f.abs()) } else { m });
    println!("peak {peak:.1} N at step {peak_step}; stopped at step {last_step} with {:.1} N", last.abs());
    assert_eq!(summary.stop, Stop::PastPeak { load: last.abs(), peak, fraction: 0.5 });
    assert_eq!(straight.step, last_step);
    assert!(last.abs() < 0.5 * peak, "stopped at {:.1} N, not under half of {peak:.1} N", last.abs());
    // No earlier row was under half the highest before it.
    let mut high = 0.0f64;
    for &(s, f) in before {
        assert!(f.abs() >= 0.5 * high, "step {s}: {:.1} N is under half of {high:.1} N, yet the run went on", f.abs());
        high = high.max(f.abs());
    }
    let history = std::fs::read_to_string(straight_dir.join("history.csv")).unwrap();
    let note = history.lines().last().unwrap();
    assert!(note.starts_with(&format!("# stop: PastPeak at step {last_step}: past the peak")), "{note}");

    // Interrupted half-way from the peak to the stop, then resumed.
    let every = scene.output.history_every;
    let middle = (peak_step + last_step) / 2 / every * every;
    assert!(
        peak_step < middle && middle < last_step,
        "no room between the peak ({peak_step}) and the stop ({last_step})"
    );
    let flag = Arc::new(AtomicBool::new(false));
    let opts = RunOptions { steps: Some(60_000), interrupt: Some(Arc::clone(&flag)), ..RunOptions::new(&resumed_dir) };
    let (_, sim) = build(&scene).unwrap();
    let (summary, part) =
        run(&scene, &mesh, sim, &opts, &mut |p: &fdem::run::Progress| flag.store(p.step >= middle, Ordering::Relaxed))
            .unwrap();
    assert_eq!(summary.stop, Stop::Interrupted);
    assert!(part.step > peak_step && part.step < last_step, "interrupted at {}", part.step);
    drop(part);
    let (_, fresh) = build(&scene).unwrap();
    let opts = RunOptions { resume: Some(resumed_dir.join(checkpoint::FILE_NAME)), ..RunOptions::new(&resumed_dir) };
    let (summary, resumed) = run(&scene, &mesh, fresh, &opts, &mut |_: &fdem::run::Progress| ()).unwrap();
    assert_eq!((&summary.stop, resumed.step), (&Stop::PastPeak { load: last.abs(), peak, fraction: 0.5 }, last_step));
    assert_same_files(&straight_dir, &resumed_dir);
    for d in [straight_dir, resumed_dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

fn fdem(args: &[&str], dir: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_fdem"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("fdem starts")
}

/// Wait until the checkpoint in `out` differs from `old` (or appears), and
/// return it.
fn wait_for_checkpoint(out: &Path, old: Option<&[u8]>, child: &mut Child) -> Vec<u8> {
    let file = out.join(checkpoint::FILE_NAME);
    let start = Instant::now();
    loop {
        if let Ok(bytes) = std::fs::read(&file)
            && Some(bytes.as_slice()) != old
        {
            return bytes;
        }
        assert!(child.try_wait().unwrap().is_none(), "fdem ended before writing a new checkpoint");
        assert!(start.elapsed() < Duration::from_secs(120), "no checkpoint within two minutes");
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// The step a checkpoint was written at.
fn step_of(bytes: &[u8]) -> u64 {
    let scene = scene();
    let (_, mut sim) = build(&scene).unwrap();
    checkpoint::decode(bytes, Path::new("checkpoint"), &scene, &mut sim).unwrap();
    sim.step
}

#[test]
fn killed_and_resumed_program_writes_the_uninterrupted_files() {
    let dir = temp("cli");
    std::fs::write(dir.join("coarse.toml"), scene_text()).unwrap();
    let steps = STEPS.to_string();
    let base = ["run", "coarse.toml", "--steps", &steps, "--checkpoint-every", "500"];
    let status = fdem(&[&base[..], &["-o", "straight"]].concat(), &dir).wait().unwrap();
    assert!(status.success());

    // SIGKILL just after the first checkpoint: nothing is finished.
    let out = dir.join("resumed");
    let mut child = fdem(&[&base[..], &["-o", "resumed"]].concat(), &dir);
    let first = wait_for_checkpoint(&out, None, &mut child);
    child.kill().unwrap();
    assert!(!child.wait().unwrap().success());
    let at = step_of(&first);
    assert!(at < STEPS && !out.join("summary.json").exists(), "the run was not killed part-way (checkpoint at {at})");

    // Resume (the scene and the step target come from the checkpoint) and
    // stop with SIGTERM after the next checkpoint.
    let mut child = fdem(&["run", "--resume", "resumed"], &dir);
    let second = wait_for_checkpoint(&out, Some(&first), &mut child);
    let term = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(term.success());
    let later = step_of(&second);
    assert!(later > at, "the resumed run wrote a checkpoint at step {later}, after {at}");
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "an interrupted run exits with 130");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["stop"], "Interrupted");
    let stopped = summary["steps"].as_u64().unwrap();
    assert!(stopped >= later && stopped < STEPS, "stopped at step {stopped}, after the checkpoint of step {later}");
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let last = history.lines().last().unwrap();
    assert!(last.starts_with(&format!("# stop: Interrupted at step {stopped}")), "history ends with: {last}");

    let status = fdem(&["run", "--resume", "resumed/checkpoint.bin"], &dir).wait().unwrap();
    assert!(status.success());
    assert_same_files(&dir.join("straight"), &out);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_checkpoints_give_typed_errors_naming_the_file() {
    let dir = temp("bad");
    let scene = scene();
    let (_, mut sim) = build(&scene).unwrap();
    fdem::drive::steps(&mut sim, 20).unwrap();
    let good = dir.join("good.bin");
    let state = RunState { steps: 40, ..Default::default() };
    checkpoint::write(&good, &sim, &Fingerprint::of(&scene, &sim), &state).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let size = bytes.len();
    let read = |name: &str, content: Option<&[u8]>, scene: &Scene| {
        let path = dir.join(name);
        if let Some(c) = content {
            std::fs::write(&path, c).unwrap();
        }
        let (_, mut fresh) = build(scene).unwrap();
        let before = format!("{:?}", fresh.model.nodes.pos);
        let r = checkpoint::read(&path, scene, &mut fresh);
        let e = r.expect_err(name);
        assert_eq!(format!("{:?}", fresh.model.nodes.pos), before, "{name}: a failed read changed the simulation");
        let msg = e.to_string();
        assert!(msg.starts_with(&path.display().to_string()), "{name}: the error does not name the file: {msg}");
        println!("{name}: {msg}");
        (e, msg)
    };

    let (_, mut fresh) = build(&scene).unwrap();
    assert_eq!(checkpoint::read(&good, &scene, &mut fresh).unwrap(), state);
    assert_eq!(checkpoint::origin(&good).unwrap(), scene.origin);

    let (e, _) = read("missing.bin", None, &scene);
    assert!(matches!(e, CheckpointError::Io { .. }));
    let (e, _) = read("text.bin", Some(b"step,time\n0,0\n"), &scene);
    assert!(matches!(e, CheckpointError::NotACheckpoint { .. }));
    let (e, msg) = read("half.bin", Some(&bytes[..size / 2]), &scene);
    assert!(matches!(e, CheckpointError::Truncated { .. }) && msg.contains("truncated"), "{msg}");
    let (e, _) = read("header.bin", Some(&bytes[..20]), &scene);
    assert!(matches!(e, CheckpointError::Truncated { .. }));
    let mut v1 = bytes.clone();
    v1[8] = 1;
    let (e, msg) = read("version.bin", Some(&v1), &scene);
    assert!(matches!(e, CheckpointError::Version { found: 1, supported: checkpoint::VERSION, .. }));
    assert!(msg.contains("older fdem"), "{msg}");
    let mut flipped = bytes.clone();
    flipped[size / 2] ^= 0x10;
    let (e, msg) = read("flipped.bin", Some(&flipped), &scene);
    assert!(matches!(e, CheckpointError::Corrupt { .. }) && msg.contains("checksum"), "{msg}");
    let mut longer = bytes.clone();
    longer.push(0);
    let (e, _) = read("longer.bin", Some(&longer), &scene);
    assert!(matches!(e, CheckpointError::Corrupt { .. }));
    // Inconsistent fields under a valid checksum: an active edge beyond
    // the mesh's, and one array too short.
    let mut payload = checkpoint::unseal(&bytes, &good).unwrap();
    payload.state.contact.active.push(u32::MAX);
    let (e, msg) = read("edge.bin", Some(&checkpoint::seal(&payload)), &scene);
    assert!(matches!(e, CheckpointError::Corrupt { .. }) && msg.contains("active edge 4294967295"), "{msg}");
    let mut payload = checkpoint::unseal(&bytes, &good).unwrap();
    payload.state.vel.pop();
    let (e, msg) = read("short.bin", Some(&checkpoint::seal(&payload)), &scene);
    assert!(matches!(e, CheckpointError::Corrupt { .. }) && msg.contains("velocities"), "{msg}");
    // A payload that does not decode as a checkpoint, under a valid checksum.
    let mut junk = bytes[..checkpoint::HEADER].to_vec();
    junk.extend_from_slice(&[0xff; 8]);
    junk[12..20].copy_from_slice(&8u64.to_le_bytes());
    junk[20..24].copy_from_slice(&crc32fast::hash(&[0xff; 8]).to_le_bytes());
    let (e, msg) = read("junk.bin", Some(&junk), &scene);
    assert!(matches!(e, CheckpointError::Corrupt { .. }) && msg.contains("does not decode"), "{msg}");

    // Another scene: a different cohesion.
    let text = scene_text();
    let line = text.lines().find(|l| l.starts_with("cohesion")).expect("a cohesion line").to_string();
    let other_text = text.replacen(&line, "cohesion = 1.2345e6", 1);
    let other_scene = Scene::from_toml(&other_text, "other.toml", Path::new(".")).unwrap();
    let (e, msg) = read("good.bin", None, &other_scene);
    assert!(matches!(&e, CheckpointError::Mismatch { what, .. } if what == "scene"), "{msg}");
    assert!(msg.contains("single-flaw (coarse, fast)") && msg.contains("other.toml"), "{msg}");
    // The same scene, run longer and named differently, is accepted.
    let longer_text = text.replacen("steps = 40000", "steps = 90000", 1);
    let renamed = Scene::from_toml(&longer_text, "elsewhere.toml", Path::new(".")).unwrap();
    let (_, mut fresh) = build(&renamed).unwrap();
    checkpoint::read(&good, &renamed, &mut fresh).expect("time.steps and the origin are not part of the scene");

    // Through `run`: a resume with another scene stops before any output.
    let (mesh, fresh) = build(&other_scene).unwrap();
    let out = dir.join("out");
    let opts = RunOptions { resume: Some(good.clone()), ..RunOptions::new(&out) };
    match run(&other_scene, &mesh, fresh, &opts, &mut |_: &fdem::run::Progress| ()) {
        Err(SolverError::Checkpoint(CheckpointError::Mismatch { .. })) => {}
        other => panic!("resumed from another scene's checkpoint: {:?}", other.map(|r| r.0.stop)),
    }
    assert!(!out.join("history.csv").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A run whose step is far above the stable one stops with the divergence
/// error; the files written until then are complete and say why.
#[test]
fn diverged_run_leaves_readable_files_that_say_why() {
    let text = scene_text().replacen("element_size = 0.004", "element_size = 0.008", 1);
    let text = text.replacen("every = 1500", "every = 20", 1).replacen("history_every = 50", "history_every = 5", 1);
    // Without the stop past the peak, which a diverging load passes first.
    assert!(text.contains("stop_below_peak = 0.5\n"));
    let text = text.replacen("stop_below_peak = 0.5\n", "", 1);
    let scene = Scene::from_toml(&text, "diverging", Path::new(".")).unwrap();
    let (mesh, mut sim) = build(&scene).unwrap();
    sim.set_dt(3.0 * sim.params().step.limit);
    let out = temp("diverged");
    let err = run(&scene, &mesh, sim, &RunOptions::new(&out), &mut |_: &fdem::run::Progress| ()).expect_err("diverges");
    assert!(matches!(err, SolverError::Diverged { .. } | SolverError::InvertedElement { .. }), "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["stop"]["Error"], err.to_string());
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let mut lines: Vec<&str> = history.lines().collect();
    let last = lines.pop().unwrap();
    assert_eq!(last, format!("# stop: Error at step {}: {err}", summary["steps"]));
    let columns = lines[0].split(',').count();
    assert!(lines.len() > 2, "history rows before the divergence");
    for row in &lines[1..] {
        let values: Vec<f64> = row.split(',').map(|v| v.parse().expect("a number")).collect();
        assert!(values.len() == columns && values.iter().all(|v| v.is_finite()), "bad history row: {row}");
    }
    let pvd = std::fs::read_to_string(out.join("elements.pvd")).unwrap();
    let frames: Vec<&str> = pvd.lines().filter_map(|l| l.split("file=\"").nth(1)?.split('"').next()).collect();
    assert!(frames.len() >= 2, "frames before the divergence: {pvd}");
    for f in frames {
        let vtu = std::fs::read(out.join(f)).unwrap();
        let arrays = fdem::output::vtu::read_arrays(&vtu).unwrap_or_else(|e| panic!("{f}: {e}"));
        let finite = arrays.iter().all(|a| a.values.iter().all(|v| v.is_finite()));
        assert!(vtu.ends_with(b"</VTKFile>\n") && finite, "{f} is not a complete frame of finite values");
    }
    std::fs::remove_dir_all(&out).unwrap();
}
