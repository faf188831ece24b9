//! The history table: one row per `output.history_every` steps, kept in
//! memory and appended to `history.csv` as it is recorded (flushed at
//! once, so that `tail -f` follows a run; [`HistoryFile`]). A resumed run
//! first writes the file again, atomically, with its checkpoint's rows:
//! rows a run recorded after its last checkpoint are cut off.
//!
//! Columns: `step, time` (s), `kinetic_energy` (J), `unbalanced_ratio`, and
//! per constrained or loaded edge group `G`: `G_ux, G_uy` (mean displacement
//! of its nodes, m) and `G_fx, G_fy` (force of the boundary on the body, N;
//! compression on the top platen is negative `G_fy`). Then the energy
//! balance ([`crate::measure::Energies`], J): `strain_energy`,
//! `spring_energy`, `contact_energy`, `work_in`, `damped`, `friction`,
//! `broken` (and under the softening law `fracture`, the energy its damage
//! dissipated); and the wall time spent so far in each stage of the step
//! ([`crate::timing::StageTimes`], s): `seconds_elements`,
//! `seconds_springs`, `seconds_contact_detection`, `seconds_contact_forces`,
//! `seconds_integration` (the only columns that differ between two runs of
//! one scene).
//!
//! When a run stops, the file's last line says why: `# stop: ...` (see
//! [`crate::run::Stop`]); a file without it is from a run that is still
//! going or was killed.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::atomic::write_atomic;
use crate::error::SolverError;
use crate::pipeline::Simulation;
use crate::timing::StageTimes;

#[derive(Debug, Clone, Default)]
pub struct History {
    /// Indices of the groups recorded.
    pub groups: Vec<usize>,
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
    /// Whether the rows carry the softening law's `fracture` energy.
    pub fracture: bool,
}

impl History {
    /// Record the groups named in `names` (in that order).
    pub fn new(sim: &Simulation, names: &[&str]) -> History {
        let mut header: Vec<String> = ["step", "time", "kinetic_energy", "unbalanced_ratio"].map(String::from).to_vec();
        let mut groups = Vec::new();
        for name in names {
            if let Some(g) = sim.model.groups.iter().position(|g| g.name == *name)
                && !groups.contains(&g)
            {
                groups.push(g);
                for s in ["ux", "uy", "fx", "fy"] {
                    header.push(format!("{name}_{s}"));
                }
            }
        }
        for e in ["strain_energy", "spring_energy", "contact_energy", "work_in", "damped", "friction", "broken"] {
            header.push(e.to_string());
        }
        let fracture = sim.params().springs.softening.is_some();
        if fracture {
            header.push("fracture".to_string());
        }
        for stage in StageTimes::NAMES {
            header.push(format!("seconds_{stage}"));
        }
        History { groups, header, rows: Vec::new(), fracture }
    }

    /// Append the current state.
    pub fn record(&mut self, sim: &Simulation) {
        let mut row = vec![sim.step as f64, sim.time, sim.kinetic, sim.unbalanced_ratio()];
        for &g in &self.groups {
            let (f, u) = sim.group_load(g);
            row.extend_from_slice(&[u[0], u[1], f[0], f[1]]);
        }
        let e = sim.energies();
        row.extend_from_slice(&[e.strain, e.spring, e.contact, e.work_in, e.damped, e.friction, e.broken]);
        if self.fracture {
            row.push(e.fracture);
        }
        row.extend_from_slice(&sim.stage_times.values());
        self.rows.push(row);
    }

    /// The column named `name`, if any.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r[c]).collect())
    }

    pub fn write_csv(&self, path: &Path) -> Result<(), SolverError> {
        self.write_csv_noted(path, None)
    }

    /// [`History::write_csv`], ending with the line `# {note}` when there
    /// is a note (a finished run's `# stop: ...`; CSV readers skip it as a
    /// comment).
    pub fn write_csv_noted(&self, path: &Path, note: Option<&str>) -> Result<(), SolverError> {
        write_atomic(path, |w| {
            writeln!(w, "{}", self.header.join(","))?;
            for r in &self.rows {
                write_row(w, r)?;
            }
            if let Some(note) = note {
                writeln!(w, "# {note}")?;
            }
            Ok(())
        })
    }
}

/// One row: the step as an integer, every other value in `{:e}` form
/// (shortest round trip: exact).
fn write_row(w: &mut impl Write, r: &[f64]) -> std::io::Result<()> {
    for (i, v) in r.iter().enumerate() {
        if i > 0 {
            w.write_all(b",")?;
        }
        if i == 0 {
            write!(w, "{}", *v as u64)?;
        } else {
            write!(w, "{v:e}")?;
        }
    }
    w.write_all(b"\n")
}

/// `history.csv` as a run writes it: the header and the rows so far, then
/// each new row as it is recorded, then the stop line.
pub struct HistoryFile {
    path: PathBuf,
    w: BufWriter<std::fs::File>,
}

impl HistoryFile {
    /// Write `history`'s header and rows to `path` (atomically: a resumed
    /// run's file is cut back to its checkpoint's rows), and keep it open
    /// for appending.
    pub fn start(path: &Path, history: &History) -> Result<HistoryFile, SolverError> {
        history.write_csv(path)?;
        let err = |source| SolverError::Output { file: path.to_path_buf(), source };
        let file = std::fs::OpenOptions::new().append(true).open(path).map_err(err)?;
        Ok(HistoryFile { path: path.to_path_buf(), w: BufWriter::new(file) })
    }

    /// Append a row and flush it to the file.
    pub fn append(&mut self, row: &[f64]) -> Result<(), SolverError> {
        let r = write_row(&mut self.w, row).and_then(|_| self.w.flush());
        r.map_err(|source| SolverError::Output { file: self.path.clone(), source })
    }

    /// Append the line `# {note}` (the stop) and close the file.
    pub fn finish(mut self, note: &str) -> Result<(), SolverError> {
        let r = writeln!(self.w, "# {note}").and_then(|_| self.w.flush());
        r.map_err(|source| SolverError::Output { file: self.path.clone(), source })
    }
}
