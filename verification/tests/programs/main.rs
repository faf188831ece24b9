//! The verification programs' command lines: `--help` prints the usage,
//! an unknown option and an unknown `FDEM_SIMD` are refused with a message
//! that names them, before anything runs or is written.

use std::process::{Command, Output};

/// Run program `exe` with `args` (and `FDEM_SIMD=simd` if given) in a
/// fresh empty folder; what it printed, and whether the folder stayed
/// empty.
fn run(exe: &str, args: &[&str], simd: Option<&str>) -> (Output, bool) {
    let name = std::path::Path::new(exe).file_name().unwrap().to_string_lossy().into_owned();
    let dir = std::env::temp_dir().join(format!("fdem-programs-{name}-{}-{}", args.join("_"), std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut c = Command::new(exe);
    c.args(args).current_dir(&dir).env_remove("FDEM_SIMD");
    if let Some(s) = simd {
        c.env("FDEM_SIMD", s);
    }
    let out = c.output().expect("the program runs");
    let empty = std::fs::read_dir(&dir).unwrap().next().is_none();
    std::fs::remove_dir_all(&dir).ok();
    (out, empty)
}

const STUDIES: [&str; 2] = [env!("CARGO_BIN_EXE_rate-study"), env!("CARGO_BIN_EXE_mesh-study")];

#[test]
fn help_prints_the_usage() {
    for exe in STUDIES {
        let (out, empty) = run(exe, &["--help"], None);
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success() && text.starts_with("usage: ") && empty, "{exe}: {text}");
    }
}

#[test]
fn an_unknown_option_is_refused() {
    for exe in STUDIES {
        let (out, empty) = run(exe, &["--speed", "1"], None);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{exe}: {err}");
        assert!(err.contains("unknown option `--speed`") && err.contains("usage: ") && empty, "{exe}: {err}");
    }
}

#[test]
fn an_unknown_kernel_set_is_refused() {
    let all = [
        (env!("CARGO_BIN_EXE_rate-study"), vec![]),
        (env!("CARGO_BIN_EXE_mesh-study"), vec![]),
        (env!("CARGO_BIN_EXE_fracture-study"), vec!["griffith"]),
        (env!("CARGO_BIN_EXE_report"), vec!["--quick", "-o", "out"]),
    ];
    for (exe, args) in all {
        let (out, empty) = run(exe, &args, Some("avx-512"));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{exe}: {err}");
        assert!(err.contains("FDEM_SIMD=\"avx-512\" is not one of off, avx2, avx512") && empty, "{exe}: {err}");
    }
}
