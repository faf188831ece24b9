//! Integration tests of the solver core: one test binary, one module per
//! concern.

mod checkpoint;
mod cli;
mod contact;
mod determinism;
mod energy;
#[path = "../common/errors.rs"]
mod errors;
mod fields;
mod plot;
mod rigid_motion;
mod run_safety;
mod scene_errors;
#[path = "../common/scenes.rs"]
mod scenes;
mod simd;
mod timestep;

/// The embedded single flaw, coarse (4 mm) and loaded eight times faster
/// than its scene, frames every 1,500 steps: a run of the paper's kind that
/// breaks springs within a few thousand steps.
fn coarse_scene_text() -> String {
    let text = fdem::scene::builtin::text("single-flaw").unwrap();
    [("element_size = 0.0026", "element_size = 0.004"), ("vy = -1e-5", "vy = -8e-5"), ("every = 5000", "every = 1500")]
        .iter()
        .fold(text.to_string(), |t, (a, b)| {
            assert!(t.contains(a), "the single-flaw scene has no `{a}`");
            t.replacen(a, b, 1)
        })
}

/// An empty folder of its own for test `name` of suite `suite`.
fn temp_dir(suite: &str, name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("fdem-{suite}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The seed paper's rock specimen, shared by the tests: a 10 cm x 20 cm
/// block with a 3 cm flaw at 45 degrees, E = 20 GPa, springs 100 GN/m.
mod paper {
    use fdem::mesh::ConformingMesh;
    use fdem::mesh::generate::specimen;
    use fdem::scene::{Flaw, Material, Specimen, Springs};

    pub fn mesh(element_size: f64) -> ConformingMesh {
        let flaw = Flaw { center: [0.05, 0.1], length: 0.03, angle: 45f64.to_radians(), width: 0.0 };
        specimen(&Specimen { width: 0.1, height: 0.2, element_size, min_angle: 25.0, flaws: vec![flaw] }).unwrap()
    }

    /// The same specimen without its flaw: all interfaces bonded.
    pub fn intact_mesh(element_size: f64) -> ConformingMesh {
        specimen(&Specimen { width: 0.1, height: 0.2, element_size, min_angle: 25.0, flaws: vec![] }).unwrap()
    }

    pub fn material() -> Material {
        Material::paper()
    }

    pub fn springs() -> Springs {
        Springs::paper()
    }
}
