//! `breaks.csv`: every spring break of a run, one row each, appended as
//! the run records them (at each history row, flushed, so that a running
//! run's folder can be read and plotted; [`BreaksFile`]). A resumed run
//! first writes the file again, atomically, with its checkpoint's breaks:
//! breaks after the checkpoint are cut off, as in `history.csv`.
//!
//! Columns: `step` (the step count after the step in which the spring
//! broke), `time` (s), `interface`, `end` (0 or 1), `mode` (`tension` or
//! `shear`; under the softening law also `damage_onset`, the step an end
//! spring first reached its strength envelope and began to soften, with
//! its forces then: the rows between an end's onset and its break are its
//! process zone), `x, y` (m, the reference position of the end),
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
    let mode = match b.mode {
        SpringState::Tension => "tension",
        SpringState::Intact => "damage_onset",
        _ => "shear",
    };
    writeln!(
        w,
        "{},{:e},{},{},{mode},{:e},{:e},{:e},{:e},{:e}",
        b.step, b.time, b.interface, b.end, b.pos[0], b.pos[1], b.normal, b.shear, b.platen_load
    )
}

/// The rows of `breaks` and `onsets` (each in step order) merged in step
/// order, an onset before a break of the same step.
fn merged<'a>(breaks: &'a [Break], onsets: &'a [Break]) -> impl Iterator<Item = &'a Break> {
    let (mut b, mut o) = (breaks.iter().peekable(), onsets.iter().peekable());
    std::iter::from_fn(move || match (b.peek(), o.peek()) {
        (Some(x), Some(y)) if y.step <= x.step => o.next(),
        (Some(_), _) => b.next(),
        (None, _) => o.next(),
    })
}

/// Write `breaks` and the damage `onsets` to `path` whole (atomically).
pub fn write_csv(breaks: &[Break], onsets: &[Break], path: &Path) -> Result<(), SolverError> {
    write_atomic(path, |w| {
        writeln!(w, "{HEADER}")?;
        merged(breaks, onsets).try_for_each(|b| write_row(w, b))
    })
}

/// `breaks.csv` as a run writes it: the breaks so far, then each new one.
pub struct BreaksFile {
    path: PathBuf,
    w: BufWriter<std::fs::File>,
    /// How many of the run's breaks and onsets are in the file.
    written: [usize; 2],
}

impl BreaksFile {
    /// Write `breaks` to `path` (atomically: a resumed run's file is cut
    /// back to its checkpoint's breaks) and keep it open for appending.
    pub fn start(path: &Path, breaks: &[Break], onsets: &[Break]) -> Result<BreaksFile, SolverError> {
        write_csv(breaks, onsets, path)?;
        let err = |source| SolverError::Output { file: path.to_path_buf(), source };
        let file = std::fs::OpenOptions::new().append(true).open(path).map_err(err)?;
        Ok(BreaksFile { path: path.to_path_buf(), w: BufWriter::new(file), written: [breaks.len(), onsets.len()] })
    }

    /// Append the breaks and onsets not yet written, and flush them.
    pub fn append(&mut self, breaks: &[Break], onsets: &[Break]) -> Result<(), SolverError> {
        let b = breaks.get(self.written[0]..).unwrap_or_default();
        let o = onsets.get(self.written[1]..).unwrap_or_default();
        if b.is_empty() && o.is_empty() {
            return Ok(());
        }
        let r = merged(b, o).try_for_each(|x| write_row(&mut self.w, x)).and_then(|_| self.w.flush());
        self.written = [breaks.len(), onsets.len()];
        r.map_err(|source| SolverError::Output { file: self.path.clone(), source })
    }
}
