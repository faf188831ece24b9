//! `fdem plot`: a run's four figures from its output folder, as PNG files
//! of the sizes it states, and a clear error for a folder with no run.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scene_text() -> String {
    super::coarse_scene_text()
}

fn temp(name: &str) -> PathBuf {
    super::temp_dir("plot", name)
}

fn fdem(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fdem")).args(args).current_dir(dir).output().expect("fdem runs")
}

/// A PNG's width and height from its IHDR chunk (bytes 16..24).
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert!(bytes.len() > 24 && bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |r: std::ops::Range<usize>| u32::from_be_bytes(bytes[r].try_into().unwrap());
    (be(16..20), be(20..24))
}

/// The stated size of each figure in the program's output.
fn stated(stdout: &str, name: &str) -> (u32, u32) {
    let line = stdout.lines().find(|l| l.contains(name)).unwrap_or_else(|| panic!("no {name} in {stdout}"));
    let inner = line.rsplit('(').next().unwrap().trim_end_matches(')');
    let mut it = inner.split(" x ").map(|v| v.trim().parse::<u32>().unwrap());
    (it.next().unwrap(), it.next().unwrap())
}

#[test]
fn a_run_is_plotted_into_four_pngs() {
    let dir = temp("run");
    std::fs::write(dir.join("coarse.toml"), scene_text()).unwrap();
    let out = fdem(&["run", "coarse.toml", "--steps", "3000", "-o", "r"], &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for args in [&["plot", "r"][..], &["plot", "r", "--steps", "1000,3000"]] {
        let out = fdem(args, &dir);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
        let mut sizes = Vec::new();
        for name in ["cracks.png", "load.png", "breaks.png", "displacement.png"] {
            let bytes = std::fs::read(dir.join("r/figures").join(name)).unwrap();
            let size = png_size(&bytes);
            assert_eq!(size, stated(&stdout, name), "{name}");
            assert!(size.0 > 0 && size.1 > 0, "{name}");
            // Not a blank canvas: more than one colour in the file's data.
            assert!(bytes.len() > 2000, "{name}: {} bytes", bytes.len());
            sizes.push(size);
        }
        assert_eq!(sizes[1], (900, 520));
        assert_eq!(sizes[2], (900, 480));
        let panels = if args.len() == 2 { 4 } else { 2 };
        assert_eq!(sizes[0], (panels * sizes[3].0, sizes[3].1), "one crack panel per step");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A run can be plotted while it runs: `breaks.csv` grows with the
/// history, and without `summary.json` the platen is the group that has
/// moved furthest.
#[test]
fn a_running_run_is_plotted() {
    let dir = temp("running");
    std::fs::write(dir.join("coarse.toml"), scene_text()).unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_fdem"))
        .args(["run", "coarse.toml", "--steps", "400000"])
        .current_dir(&dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let run = dir.join("out/coarse");
    let start = std::time::Instant::now();
    let breaks =
        |run: &Path| std::fs::read_to_string(run.join("breaks.csv")).map_or(0, |t| t.lines().count().saturating_sub(1));
    let frames = |run: &Path| {
        std::fs::read_dir(run).map_or(0, |d| {
            d.filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with("interfaces_")).count()
        })
    };
    while (breaks(&run) == 0 || frames(&run) < 3) && start.elapsed() < std::time::Duration::from_secs(120) {
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let (seen_breaks, seen_frames) = (breaks(&run), frames(&run));
    let running = !run.join("summary.json").exists();
    let out = fdem(&["plot", "out/coarse"], &dir);
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        seen_breaks > 0 && seen_frames >= 3,
        "{seen_breaks} breaks, {seen_frames} frames after {:?}",
        start.elapsed()
    );
    assert!(running, "the run had ended before it was plotted");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for name in ["cracks.png", "load.png", "breaks.png", "displacement.png"] {
        let bytes = std::fs::read(run.join("figures").join(name)).unwrap();
        assert!(png_size(&bytes).0 > 0 && bytes.len() > 2000, "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_folder_with_no_run_is_refused_by_name() {
    let dir = temp("empty");
    let out = fdem(&["plot", "."], &dir);
    assert!(!out.status.success());
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(msg.contains("history.csv"), "{msg}");
    assert_eq!(msg.matches("error:").count(), 1, "{msg}");
    let out = fdem(&["plot", "missing"], &dir);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing"));
    assert!(!dir.join("figures").exists(), "nothing is written for a folder with no run");
    std::fs::remove_dir_all(&dir).unwrap();
}
