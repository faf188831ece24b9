//! Bad input: every way a user is likely to get a scene file or a
//! gmsh file wrong gives an `Err`, never a panic or a hang, and its message
//! names the file, the line or the key, and the reason.
//!
//! - [`scene_files`]: TOML syntax, wrong types, unknown and missing keys and
//!   sections, out-of-range and overflowing values, flaws outside or
//!   overlapping, unreadable scene files.
//! - [`mesh_files`]: gmsh files given through a scene (so that the message
//!   names the scene and the mesh file): inverted, degenerate and duplicate
//!   triangles, missing or unreferenced physical groups, other versions,
//!   binary and empty files, absurd headers.
//! - [`gmsh_reader`]: the gmsh reader called directly on variants of the
//!   corpus meshes: what it builds from them (node order, orientation, edge
//!   groups, flaw edges, the surfaces taken) and the cases it refuses that
//!   [`mesh_files`] does not read through a scene.
//! - [`truncated`]: the valid files of [`corpus`](self) cut at every byte.
//! - [`fuzz`]: proptest over mutated copies of the corpus files (byte flips,
//!   deletions, insertions, truncations, duplicated lines, numbers replaced
//!   by extremes) for the scene parser, the mesher and the gmsh reader: no
//!   panic, no hang, and every error names its file.
//!
//! The cases of `tests/integration/scene_errors.rs` are not repeated here.
//! The files in `corpus/` are valid inputs: the start of every case and the
//! seeds of the fuzzing.

#[path = "../common/errors.rs"]
mod errors;
mod fuzz;
mod gmsh_reader;
mod mesh_files;
mod scene_files;
#[path = "../common/seed.rs"]
mod seed;
mod truncated;

use std::path::{Path, PathBuf};

use fdem::error::{MeshError, SceneError};
use fdem::{Scene, Simulation};

/// The name given to every scene text, which every error must repeat.
pub const ORIGIN: &str = "bad.toml";

/// A small valid scene with the built-in mesher (about 700 triangles).
pub const BASE: &str = include_str!("corpus/base.toml");
/// A valid scene that uses every key of the format once.
pub const FEATURES: &str = include_str!("corpus/features.toml");
/// A valid scene on the gmsh file `mesh.msh` next to it.
pub const GMSH_SCENE: &str = include_str!("corpus/gmsh.toml");
/// The unit square in gmsh MSH 4.1 (ASCII): two counter-clockwise
/// triangles, elements 5 (nodes 1 2 3) and 6 (nodes 1 3 4); lines 1..4 in
/// the physical curves `bottom`, `right`, `top`, `left`; surface `rock`.
pub const SQUARE: &str = include_str!("../data/square.msh");
/// `SQUARE` in the binary encoding (little-endian, 8-byte size_t).
pub const SQUARE_BINARY: &[u8] = include_bytes!("corpus/square-binary.msh");
/// Written by gmsh 4.15: the unit square with an embedded slit `flaw_slit`.
pub const SLIT: &str = include_str!("corpus/slit.msh");

/// Parse and validate scene text, relative paths from the current folder.
pub fn load(text: &str) -> Result<Scene, SceneError> {
    Scene::from_toml(text, ORIGIN, Path::new("."))
}

/// `text` with the one occurrence of `from` replaced by `to`.
pub fn edited(text: &str, from: &str, to: &str) -> String {
    assert_eq!(text.matches(from).count(), 1, "`{from}` must occur exactly once");
    text.replacen(from, to, 1)
}

/// The 1-based number of the first line of `text` that contains `needle`.
pub fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap_or_else(|| panic!("`{needle}` not in the text")) + 1
}

/// Expect a TOML parser error naming [`ORIGIN`], the line `line` and every
/// fragment; returns the message.
pub fn assert_parse<T: std::fmt::Debug>(result: Result<T, SceneError>, line: usize, fragments: &[&str]) -> String {
    let err = match result {
        Err(e) => e,
        Ok(v) => panic!("expected a parse error, got Ok: {v:?}"),
    };
    let shown = err.to_string();
    match &err {
        SceneError::Parse { file, message } => {
            assert_eq!(file, ORIGIN, "{shown}");
            for f in fragments {
                assert!(message.contains(f), "no `{f}` in: {shown}");
            }
        }
        other => panic!("expected SceneError::Parse, got {other:?}"),
    }
    assert!(shown.starts_with(&format!("{ORIGIN}: TOML parse error at line {line}, column ")), "{shown}");
    shown
}

/// Expect a range or consistency error for `key` whose reason holds every
/// fragment; returns the message.
pub fn assert_invalid<T: std::fmt::Debug>(result: Result<T, SceneError>, key: &str, fragments: &[&str]) -> String {
    errors::assert_invalid(ORIGIN, result, key, fragments)
}

/// A fresh scratch folder of this test target.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bad_input").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create the scratch folder");
    dir
}

/// Write `mesh` as `mesh.msh` into the scratch folder `name`, validate
/// [`GMSH_SCENE`] there (as if it were a file in that folder) and build it.
/// Returns the mesh file's path and the result.
pub fn build_on_mesh(name: &str, mesh: &[u8]) -> (PathBuf, Result<Simulation, SceneError>) {
    build_scene_on_mesh(name, GMSH_SCENE, mesh)
}

/// [`build_on_mesh`] with another scene text.
pub fn build_scene_on_mesh(name: &str, scene: &str, mesh: &[u8]) -> (PathBuf, Result<Simulation, SceneError>) {
    let dir = scratch(name);
    let path = dir.join("mesh.msh");
    std::fs::write(&path, mesh).expect("write the mesh file");
    let scene = Scene::from_toml(scene, ORIGIN, &dir).unwrap_or_else(|e| panic!("the scene must validate: {e}"));
    (path, fdem::run::build(&scene).map(|(_, sim)| sim))
}

/// Expect a mesh read error for the scene [`ORIGIN`] and the mesh file
/// `mesh` whose reason holds every fragment; returns the reason.
pub fn assert_mesh_read<T>(result: Result<T, SceneError>, mesh: &Path, fragments: &[&str]) -> String {
    let err = match result {
        Err(e) => e,
        Ok(_) => panic!("expected a mesh read error for {}, got Ok", mesh.display()),
    };
    let shown = err.to_string();
    let reason = match &err {
        SceneError::Mesh { file, source: MeshError::Read { file: mesh_file, reason } } => {
            assert_eq!(file, ORIGIN, "{shown}");
            assert_eq!(mesh_file, mesh, "{shown}");
            reason.clone()
        }
        other => panic!("expected SceneError::Mesh with a read error, got {other:?}"),
    };
    assert!(shown.starts_with(&format!("{ORIGIN}: cannot read mesh file {}: ", mesh.display())), "{shown}");
    for f in fragments {
        assert!(reason.contains(f), "no `{f}` in: {shown}");
    }
    reason
}

/// The corpus files are valid: the cases fail for the reason they name.
#[test]
fn corpus_is_valid() {
    for (name, text) in [("base", BASE), ("features", FEATURES)] {
        let scene = load(text).unwrap_or_else(|e| panic!("corpus/{name}.toml must validate: {e}"));
        let (mesh, _) = fdem::run::build(&scene).unwrap_or_else(|e| panic!("corpus/{name}.toml must build: {e}"));
        assert!(mesh.triangles.len() < 2_000, "corpus/{name}.toml: {} triangles", mesh.triangles.len());
    }
    for (name, bytes) in [("square", SQUARE.as_bytes()), ("binary", SQUARE_BINARY), ("slit", SLIT.as_bytes())] {
        let (_, built) = build_on_mesh(&format!("corpus-{name}"), bytes);
        built.unwrap_or_else(|e| panic!("the gmsh scene on {name} must build: {e}"));
    }
    assert_eq!(
        fdem::mesh::gmsh::parse(SQUARE_BINARY, Path::new("b.msh")).unwrap(),
        fdem::mesh::gmsh::parse(SQUARE.as_bytes(), Path::new("a.msh")).unwrap()
    );
}
