//! Atomic file writes: write `NAME.tmp`, flush to disk, rename to `NAME`.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use crate::error::SolverError;

/// Write a file atomically through `fill`, which gets a buffered writer.
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), SolverError> {
    let err = |source| SolverError::Output { file: path.to_path_buf(), source };
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = std::path::PathBuf::from(tmp);
    let file = File::create(&tmp).map_err(err)?;
    let mut w = BufWriter::new(file);
    fill(&mut w).map_err(err)?;
    let file = w.into_inner().map_err(|e| err(e.into_error()))?;
    file.sync_all().map_err(err)?;
    drop(file);
    std::fs::rename(&tmp, path).map_err(err)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn failed_fill_keeps_the_old_file() {
        let dir = std::env::temp_dir().join(format!("fdem-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.txt");
        write_atomic(&p, |w| w.write_all(b"old")).unwrap();
        let r = write_atomic(&p, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("interrupted"))
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
