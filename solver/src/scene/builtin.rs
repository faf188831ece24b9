//! Scenes embedded in the binary, so that a new user can run one with no
//! file of their own: `builtin:NAME`.

use std::path::Path;

use super::Scene;
use crate::error::SceneError;

/// `(name, TOML text)` of every embedded scene; the first is the default.
pub const SCENES: &[(&str, &str)] = &[
    ("single-flaw", include_str!("../../scenes/single-flaw.toml")),
    ("en-echelon", include_str!("../../scenes/en-echelon.toml")),
];

/// The default scene's name.
pub const DEFAULT: &str = "single-flaw";

/// The TOML text of an embedded scene.
pub fn text(name: &str) -> Option<&'static str> {
    SCENES.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Load an embedded scene by name.
pub fn load(name: &str) -> Result<Scene, SceneError> {
    let Some(t) = text(name) else {
        let names: Vec<&str> = SCENES.iter().map(|(n, _)| *n).collect();
        return Err(SceneError::Invalid {
            file: format!("builtin:{name}"),
            key: "(scene name)".into(),
            reason: format!("no embedded scene of that name; there are {names:?}"),
        });
    };
    Scene::from_toml(t, &format!("builtin:{name}"), Path::new("."))
}
