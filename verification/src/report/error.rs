//! Errors of the report: each names what it was doing and where.

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{file}: {source}")]
    Io { file: PathBuf, source: std::io::Error },
    /// A reference problem could not be set up or solved.
    #[error("elastic problem {problem}: {reason}")]
    Elastic { problem: String, reason: String },
    /// A scene could not be loaded, meshed or run.
    #[error("scene {scene}: {reason}")]
    Scene { scene: String, reason: String },
    /// The report's plan is not TOML of the plan's keys.
    #[error("report plan {origin}: {reason}")]
    PlanSyntax { origin: String, reason: String },
    /// A key of the report's plan has a value the report cannot run.
    #[error("report plan {origin}: {key}: {reason}")]
    Plan { origin: String, key: String, reason: String },
    #[error("figure {file}: {reason}")]
    Figure { file: PathBuf, reason: String },
    #[error("the bundled font solver/assets/DejaVuSans.ttf could not be read")]
    Font,
    #[error("JSON: {0}")]
    Json(serde_json::Error),
}

impl ReportError {
    pub fn io(file: &Path, source: std::io::Error) -> ReportError {
        ReportError::Io { file: file.to_path_buf(), source }
    }

    pub fn figure(file: &Path, reason: impl std::fmt::Display) -> ReportError {
        ReportError::Figure { file: file.to_path_buf(), reason: reason.to_string() }
    }
}
