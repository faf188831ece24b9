//! The command-line program on the embedded default scene: it runs, writes
//! a complete ParaView series, history and summary, and says what it did.
//! (`.ci/run` also reads the files back with Python's meshio.)

use std::process::Command;

#[test]
fn default_scene_writes_paraview_history_and_summary() {
    let out = std::env::temp_dir().join(format!("fdem-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let res = Command::new(env!("CARGO_BIN_EXE_fdem"))
        .args(["run", "--steps", "200", "-o"])
        .arg(&out)
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&res.stdout);
    assert!(res.status.success(), "failed: {}\n{stdout}", String::from_utf8_lossy(&res.stderr));
    assert!(stdout.contains("single-flaw") && stdout.contains("element-steps/s"), "summary line missing: {stdout}");
    let pvd = std::fs::read_to_string(out.join("elements.pvd")).unwrap();
    let frames: Vec<&str> = pvd.lines().filter(|l| l.contains("<DataSet")).collect();
    assert_eq!(frames.len(), 2, "frames at step 0 and 200: {pvd}");
    for f in ["elements_000000.vtu", "elements_000200.vtu", "interfaces_000200.vtu", "history.csv", "summary.json"] {
        let meta = std::fs::metadata(out.join(f)).unwrap_or_else(|_| panic!("{f} missing"));
        assert!(meta.len() > 100, "{f} is nearly empty");
    }
    let vtu = std::fs::read(out.join("elements_000200.vtu")).unwrap();
    let arrays = fdem::output::vtu::read_arrays(&vtu).unwrap();
    assert!(arrays.iter().any(|a| a.name == "stress") && vtu.ends_with(b"</VTKFile>\n"));
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let header = history.lines().next().unwrap();
    assert!(header.starts_with("step,time,kinetic_energy,unbalanced_ratio,bottom_ux"), "{header}");
    assert_eq!(history.lines().count(), 1 + 5 + 1, "rows at steps 0, 50, ..., 200 and the stop line");
    assert_eq!(history.lines().last(), Some("# stop: Steps at step 200: all steps taken"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"], 200);
    assert_eq!(summary["stop"], "Steps");
    std::fs::remove_dir_all(&out).unwrap();
}
