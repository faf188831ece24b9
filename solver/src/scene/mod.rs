//! Scenes: what to simulate.
//!
//! A scene is read in two stages (after ripgrep's low/high arguments):
//! [`raw::RawScene`] mirrors the TOML file, [`validate`] checks every value
//! and derives the typed [`Scene`]. Every error names the file and the key
//! and states the allowed range. Units are SI throughout (m, Pa, kg/m^3,
//! s, N/m); stresses and normal forces are positive in tension.
//!
//! # Spring stiffness, exactly
//!
//! `interface.normal_stiffness` and `interface.shear_stiffness` are the
//! stiffness `k` of **one end spring** (seed eq. 6): two coincident nodes
//! separated by `d` metres pull on each other with `k * d` newtons. Each
//! interface edge has one normal and one shear spring at each of its two
//! ends. Given as `{ value = k }` in N/m, or as `{ times_e = beta }`, meaning
//! `k = beta * E * t` (E Young's modulus, t thickness). With `k = beta E t`
//! the added compliance of a family of interfaces of length L and spacing s
//! under a traction T is a jump `T L / (2 beta E)`, a strain
//! `T L / (2 beta E s)`; see `element` docs and the uniaxial test for the
//! exact apparent modulus of a structured mesh, `E_app = E' / (1 + E'/(beta E))`.

pub mod builtin;
pub mod raw;
mod typed;
mod validate;

use std::path::Path;

pub use typed::{
    Axis, Boundary, BoundaryKind, DampingKind, Flaw, InitialVelocity, Material, MeshSource, OutputControl, Plane,
    Scene, Specimen, Springs, TimeControl, UnstableDt,
};
pub use validate::validate;

use crate::error::SceneError;

impl Scene {
    /// Read and validate a scene file. A relative `gmsh.file` is taken
    /// relative to the scene file's folder.
    pub fn from_file(path: &Path) -> Result<Scene, SceneError> {
        let text =
            std::fs::read_to_string(path).map_err(|source| SceneError::Io { file: path.to_path_buf(), source })?;
        let base = path.parent().unwrap_or(Path::new("."));
        Scene::from_toml(&text, &path.display().to_string(), base)
    }

    /// Parse and validate scene text; `origin` names it in errors, `base` is
    /// the folder relative paths start from.
    pub fn from_toml(text: &str, origin: &str, base: &Path) -> Result<Scene, SceneError> {
        let raw: raw::RawScene = toml::from_str(text).map_err(|e| SceneError::Parse {
            file: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        validate(raw, origin, base)
    }
}
