//! Every kernel set gives the same run, end to end: the `fdem` program on
//! the coarse, fast-loaded single flaw (wings break within a few thousand
//! steps; every stage above its threshold for running in parallel), two
//! threads, with the scalar kernels (`FDEM_SIMD=off`), the AVX2 ones
//! (`FDEM_SIMD=avx2`) and the widest the processor has (the default,
//! AVX-512 where it is there), under both interface laws. The history's
//! every column but the stage timers, the break records and the crack
//! report are compared byte for byte. (The kernels' own tests compare them
//! lane by lane; this holds the stages, their parallel paths and the
//! program's output together.) A setting it does not know is refused.

use std::path::Path;
use std::process::Command;

/// The `history.csv` without its stage timers (`seconds_*` columns).
fn history(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("history.csv")).expect("a history");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let keep: Vec<usize> = (0..header.len()).filter(|&i| !header[i].starts_with("seconds_")).collect();
    assert!(keep.len() < header.len(), "the history has stage timers: {header:?}");
    let row = |l: &str| {
        let v: Vec<&str> = l.split(',').collect();
        if l.starts_with('#') { l.to_string() } else { keep.iter().map(|&i| v[i]).collect::<Vec<_>>().join(",") }
    };
    std::iter::once(header.join(",")).chain(lines.map(row)).collect::<Vec<_>>().join("\n")
}

fn same_run_on_every_kernel_set(name: &str, softening: bool) {
    let dir = super::temp_dir("simd", name);
    let mut text = super::coarse_scene_text();
    if softening {
        text = text.replacen("cohesion = 100e3", super::determinism::SOFTENING, 1);
    }
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, text).expect("the scene written");
    let runs: Vec<(&str, std::path::PathBuf)> = ["off", "avx2", "default"]
        .into_iter()
        .map(|set| {
            let out = dir.join(set);
            let mut command = Command::new(env!("CARGO_BIN_EXE_fdem"));
            command.args(["run", "--steps", "7000", "--threads", "2", "-o"]).arg(&out).arg(&scene);
            command.env_remove("FDEM_SIMD");
            if set != "default" {
                command.env("FDEM_SIMD", set);
            }
            let res = command.output().expect("fdem runs");
            assert!(res.status.success(), "{set}: {}", String::from_utf8_lossy(&res.stderr));
            (set, out)
        })
        .collect();
    let breaks = std::fs::read_to_string(runs[0].1.join("breaks.csv")).expect("breaks");
    assert!(breaks.lines().count() > 10, "springs break by step 7000:\n{breaks}");
    for (set, out) in &runs[1..] {
        assert!(history(out) == history(&runs[0].1), "{set}: the history differs from the scalar kernels'");
        for file in ["breaks.csv", "cracks.json"] {
            let (a, b) = (std::fs::read(runs[0].1.join(file)), std::fs::read(out.join(file)));
            assert!(a.expect(file) == b.expect(file), "{set}: {file} differs from the scalar kernels'");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn every_kernel_set_gives_the_same_run() {
    same_run_on_every_kernel_set("brittle", false);
}

#[test]
fn every_kernel_set_gives_the_same_run_softening() {
    same_run_on_every_kernel_set("softening", true);
}

/// A kernel set the program does not know is refused, naming the value
/// and the known ones; each known one is taken.
#[test]
fn an_unknown_kernel_set_is_refused() {
    let fdem = |set: &str| Command::new(env!("CARGO_BIN_EXE_fdem")).arg("scenes").env("FDEM_SIMD", set).output();
    let res = fdem("avx3").expect("fdem runs");
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(1), "{err}");
    assert!(err.contains("FDEM_SIMD=\"avx3\"") && err.contains("off, avx2, avx512"), "{err}");
    for set in fdem::simd::SETTINGS {
        let res = fdem(set).expect("fdem runs");
        assert!(res.status.success(), "{set}: {}", String::from_utf8_lossy(&res.stderr));
    }
}
