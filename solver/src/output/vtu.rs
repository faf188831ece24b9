//! ParaView output: VTK XML unstructured grids (`.vtu`, ASCII) per frame
//! and `.pvd` collections listing the frames with their times.
//!
//! * `elements_NNNNNN.vtu`: the exploded triangles at their current
//!   positions (so open cracks show as gaps). Point data `displacement`,
//!   `velocity` (m, m/s; z = 0); cell data `stress` and `strain`
//!   (`[xx, yy, xy]`, Pa and tensor strain, tension positive) and `element`.
//! * `interfaces_NNNNNN.vtu`: one line cell per interface, through the
//!   midpoints of its coincident node pairs. Cell data `state` (0 intact,
//!   1 broken in tension, 2 broken in shear, 3 flaw; the larger of the two
//!   end springs), `normal_force` and `shear_force` (N, mean of the two end
//!   springs, tension positive), `flaw` (-1 for bulk interfaces).

use std::io::Write;
use std::path::Path;

use super::atomic::write_atomic;
use crate::error::SolverError;
use crate::pipeline::Simulation;

fn data_array<W: Write, T: std::fmt::LowerExp>(
    w: &mut W,
    name: &str,
    ncomp: usize,
    values: impl Iterator<Item = T>,
) -> std::io::Result<()> {
    writeln!(w, r#"        <DataArray type="Float64" Name="{name}" NumberOfComponents="{ncomp}" format="ascii">"#)?;
    let mut k = 0;
    for v in values {
        write!(w, "{v:e}")?;
        k += 1;
        w.write_all(if k % (3 * ncomp.max(1)) == 0 { b"\n" } else { b" " })?;
    }
    writeln!(w, "\n        </DataArray>")
}

fn int_array<W: Write>(w: &mut W, name: &str, ty: &str, values: impl Iterator<Item = i64>) -> std::io::Result<()> {
    writeln!(w, r#"        <DataArray type="{ty}" Name="{name}" format="ascii">"#)?;
    let mut k = 0;
    for v in values {
        write!(w, "{v}")?;
        k += 1;
        w.write_all(if k % 12 == 0 { b"\n" } else { b" " })?;
    }
    writeln!(w, "\n        </DataArray>")
}

/// The XML prologue of an unstructured grid with one piece.
fn begin_piece<W: Write>(w: &mut W, points: usize, cells: usize) -> std::io::Result<()> {
    writeln!(w, r#"<?xml version="1.0"?>"#)?;
    writeln!(w, r#"<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">"#)?;
    writeln!(w, "  <UnstructuredGrid>")?;
    writeln!(w, r#"    <Piece NumberOfPoints="{points}" NumberOfCells="{cells}">"#)
}

/// Write the element frame of the current state.
pub fn write_elements(sim: &Simulation, path: &Path) -> Result<(), SolverError> {
    let m = &sim.model;
    let (np, ne) = (m.nodes.len(), m.elements.len());
    write_atomic(path, |w| {
        begin_piece(w, np, ne)?;
        writeln!(w, "      <Points>")?;
        data_array(w, "Points", 3, m.nodes.pos.iter().flat_map(|p| [p[0], p[1], 0.0]))?;
        writeln!(w, "      </Points>")?;
        writeln!(w, "      <Cells>")?;
        int_array(w, "connectivity", "Int64", 0..3 * ne as i64)?;
        int_array(w, "offsets", "Int64", (1..=ne as i64).map(|e| 3 * e))?;
        int_array(w, "types", "UInt8", (0..ne).map(|_| 5))?;
        writeln!(w, "      </Cells>")?;
        writeln!(w, r#"      <PointData Vectors="displacement">"#)?;
        data_array(
            w,
            "displacement",
            3,
            (0..np).flat_map(|i| {
                let d = m.nodes.displacement(i);
                [d[0], d[1], 0.0]
            }),
        )?;
        data_array(w, "velocity", 3, m.nodes.vel.iter().flat_map(|v| [v[0], v[1], 0.0]))?;
        writeln!(w, "      </PointData>")?;
        writeln!(w, "      <CellData>")?;
        data_array(w, "stress", 3, m.elements.stress.iter().flatten().copied())?;
        data_array(w, "strain", 3, m.elements.strain.iter().flatten().copied())?;
        int_array(w, "element", "Int64", 0..ne as i64)?;
        writeln!(w, "      </CellData>")?;
        writeln!(w, "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>")
    })
}

/// Write the interface frame of the current state.
pub fn write_interfaces(sim: &Simulation, path: &Path) -> Result<(), SolverError> {
    let m = &sim.model;
    let ifs = &m.interfaces;
    let ni = ifs.len();
    let pos = &m.nodes.pos;
    let mid = |a: u32, b: u32| {
        let (p, q) = (pos[a as usize], pos[b as usize]);
        [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.0]
    };
    write_atomic(path, |w| {
        begin_piece(w, 2 * ni, ni)?;
        writeln!(w, "      <Points>")?;
        data_array(
            w,
            "Points",
            3,
            (0..ni).flat_map(|i| {
                let [a0, a1] = ifs.a[i];
                let [b0, b1] = ifs.b[i];
                let (p, q) = (mid(a0, b0), mid(a1, b1));
                [p[0], p[1], p[2], q[0], q[1], q[2]]
            }),
        )?;
        writeln!(w, "      </Points>")?;
        writeln!(w, "      <Cells>")?;
        int_array(w, "connectivity", "Int64", 0..2 * ni as i64)?;
        int_array(w, "offsets", "Int64", (1..=ni as i64).map(|e| 2 * e))?;
        int_array(w, "types", "UInt8", (0..ni).map(|_| 3))?;
        writeln!(w, "      </Cells>")?;
        writeln!(w, "      <CellData>")?;
        int_array(w, "state", "Int32", ifs.state.iter().map(|s| (s[0] as u8).max(s[1] as u8) as i64))?;
        data_array(w, "normal_force", 1, ifs.normal.iter().map(|f| 0.5 * (f[0] + f[1])))?;
        data_array(w, "shear_force", 1, ifs.shear.iter().map(|f| 0.5 * (f[0] + f[1])))?;
        int_array(w, "flaw", "Int32", ifs.flaw.iter().map(|&f| if f == u32::MAX { -1 } else { f as i64 }))?;
        writeln!(w, "      </CellData>")?;
        writeln!(w, "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>")
    })
}

/// Write a `.pvd` collection of `(time, file name)` frames.
pub fn write_pvd(path: &Path, frames: &[(f64, String)]) -> Result<(), SolverError> {
    write_atomic(path, |w| {
        writeln!(w, r#"<?xml version="1.0"?>"#)?;
        writeln!(w, r#"<VTKFile type="Collection" version="1.0" byte_order="LittleEndian">"#)?;
        writeln!(w, "  <Collection>")?;
        for (t, f) in frames {
            writeln!(w, r#"    <DataSet timestep="{t:e}" group="" part="0" file="{f}"/>"#)?;
        }
        writeln!(w, "  </Collection>\n</VTKFile>")
    })
}
