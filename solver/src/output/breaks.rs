//! `breaks.csv`: every spring break of a run, one row each, appended as
//! the run records them (at each history row, flushed, so that a running
//! run's folder can be read and plotted; [`BreaksFile`]). A resumed run
//! first writes the file again, atomically, with its checkpoint's breaks:
//! breaks after the checkpoint are cut off, as in `history.csv`.
//!
//! Columns: `step` (the step count after the step in which the spring
//! broke), `time` (s), `interface`, `end` (0 or 1), `mode` (`tension` or
//! `shear`), `x, y` (m, the reference position of the end),
//! `normal_force, shear_force` (N, just before the break, tension
//! positive), `platen_load` (N, the y load on the first velocity boundary
//! at that step, compression negative; NaN without one). Floats are in
//! `{:e}` form (shortest round trip: exact).

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::atomic::write_atomic;
use crate::error::SolverError;
use crate::interface::Break;
use crate::model::SpringState;

const HEADER: &str = "step,time,interface,end,mode,x,y,normal_force,shear_force,platen_load";

fn write_row(w: &mut impl Write, b: &Break) -> std::io::Result<()> {
    let mode = if b.mode == SpringState::Tension { "tension" } else { "shear" };
    writeln!(
        w,
        "{},{:e},{},{},{mode},{:e},{:e},{:e},{:e},{:e}",
        b.step, b.time, b.interface, b.end, b.pos[0], b.pos[1], b.normal, b.shear, b.platen_load
    )
}

/// Write `breaks` to `path` whole (atomically).
pub fn write_csv(breaks: &[Break], path: &Path) -> Result<(), SolverError> {
    write_atomic(path, |w| {
        writeln!(w, "{HEADER}")?;
        breaks.iter().try_for_each(|b| write_row(w, b))
    })
}

/// `breaks.csv` as a run writes it: the breaks so far, then each new one.
pub struct BreaksFile {
    path: PathBuf,
    w: BufWriter<std::fs::File>,
    /// How many of the run's breaks are in the file.
    written: usize,
}

impl BreaksFile {
    /// Write `breaks` to `path` (atomically: a resumed run's file is cut
    /// back to its checkpoint's breaks) and keep it open for appending.
    pub fn start(path: &Path, breaks: &[Break]) -> Result<BreaksFile, SolverError> {
        write_csv(breaks, path)?;
        let err = |source| SolverError::Output { file: path.to_path_buf(), source };
        let file = std::fs::OpenOptions::new().append(true).open(path).map_err(err)?;
        Ok(BreaksFile { path: path.to_path_buf(), w: BufWriter::new(file), written: breaks.len() })
    }

    /// Append the breaks of `all` not yet written and flush them.
    pub fn append(&mut self, all: &[Break]) -> Result<(), SolverError> {
        let new = all.get(self.written..).unwrap_or_default();
        if new.is_empty() {
            return Ok(());
        }
        let r = new.iter().try_for_each(|b| write_row(&mut self.w, b)).and_then(|_| self.w.flush());
        self.written = all.len();
        r.map_err(|source| SolverError::Output { file: self.path.clone(), source })
    }
}
