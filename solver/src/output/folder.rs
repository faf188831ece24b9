//! An output folder belongs to one run.
//!
//! The files a run writes are [`RUN_FILES`] and its frames
//! (`elements_NNNNNN.vtu`, `interfaces_NNNNNN.vtu`). A new run goes into a
//! folder that holds none of them ([`claim`]); with `overwrite` those files
//! (and only those) are removed first. A run that is already there is
//! continued only by resuming it from its checkpoint. On resume, frames
//! written after the checkpoint's step (the last frame of an interrupted
//! run) are removed ([`drop_frames_after`] the checkpoint's last listed
//! frame), so that the folder ends as
//! the uninterrupted run's would.

use std::path::{Path, PathBuf};

use crate::error::SolverError;

/// The files of a run other than its frames.
pub const RUN_FILES: [&str; 7] = [
    "elements.pvd",
    "interfaces.pvd",
    "history.csv",
    "breaks.csv",
    "cracks.json",
    "summary.json",
    crate::checkpoint::FILE_NAME,
];

/// The step of a frame file's name (`elements_000500.vtu` -> 500).
fn frame_step(name: &str) -> Option<u64> {
    let rest = name.strip_prefix("elements_").or_else(|| name.strip_prefix("interfaces_"))?;
    let digits = rest.strip_suffix(".vtu")?;
    (!digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit())).then(|| digits.parse().ok())?
}

/// The run files in `dir` (names), sorted.
pub fn run_files(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Vec::new() };
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| RUN_FILES.contains(&n.as_str()) || frame_step(n).is_some())
        .collect();
    names.sort();
    names
}

/// The scene a run in `dir` was made from, as its summary or checkpoint
/// records it, if either can be read.
fn owner(dir: &Path) -> Option<String> {
    if let Ok(text) = std::fs::read_to_string(dir.join("summary.json"))
        && let Ok(v) = serde_json::from_str::<serde_json::Value>(&text)
        && let Some(o) = v["scene"]["origin"].as_str()
    {
        return Some(o.to_string());
    }
    crate::checkpoint::origin(&dir.join(crate::checkpoint::FILE_NAME)).ok()
}

fn folder_error(dir: &Path, reason: String) -> SolverError {
    SolverError::Folder { dir: dir.to_path_buf(), reason }
}

/// Make `dir` the folder of a new run: refuse a path that is a file, and a
/// folder that holds another run's files unless `overwrite`, in which case
/// those files are removed. Creates the folder.
pub fn claim(dir: &Path, overwrite: bool) -> Result<(), SolverError> {
    if dir.exists() && !dir.is_dir() {
        return Err(folder_error(dir, "is a file, not a folder; give the run a folder of its own with -o".into()));
    }
    let files = run_files(dir);
    if !files.is_empty() {
        if !overwrite {
            let whose = owner(dir).map_or_else(|| "another run".to_string(), |o| format!("a run of `{o}`"));
            let shown = files.iter().take(4).cloned().collect::<Vec<_>>().join(", ");
            let more = if files.len() > 4 { format!(" and {} more", files.len() - 4) } else { String::new() };
            return Err(folder_error(
                dir,
                format!(
                    "holds the files of {whose} ({shown}{more}); continue it with `fdem run --resume {}`, replace it with --overwrite, or give another folder with -o",
                    dir.display()
                ),
            ));
        }
        for name in &files {
            let path = dir.join(name);
            std::fs::remove_file(&path).map_err(|source| SolverError::Output { file: path.clone(), source })?;
        }
    }
    std::fs::create_dir_all(dir).map_err(|source| SolverError::Output { file: dir.to_path_buf(), source })
}

/// Remove the frame files in `dir` of steps after `step` (written by a run
/// after its checkpoint's last listed frame, such as the last frame of an
/// interrupted run).
pub fn drop_frames_after(dir: &Path, step: u64) -> Result<(), SolverError> {
    for name in run_files(dir) {
        if frame_step(&name).is_some_and(|s| s > step) {
            let path: PathBuf = dir.join(&name);
            std::fs::remove_file(&path).map_err(|source| SolverError::Output { file: path.clone(), source })?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::frame_step;

    #[test]
    fn frame_names_give_their_steps() {
        assert_eq!(frame_step("elements_000500.vtu"), Some(500));
        assert_eq!(frame_step("interfaces_131400.vtu"), Some(131400));
        assert_eq!(frame_step("elements_.vtu"), None);
        assert_eq!(frame_step("elements_12a.vtu"), None);
        assert_eq!(frame_step("notes.vtu"), None);
    }
}
