//! ParaView output: VTK XML unstructured grids (`.vtu`) per frame and
//! `.pvd` collections listing the frames with their times.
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
//!
//! The arrays are stored as raw little-endian binary in the file's
//! `AppendedData` section, each a `UInt64` byte count and then the values
//! (VTK's `format="appended"`, `encoding="raw"`, `header_type="UInt64"`),
//! so every `f64` is written exactly, and a frame takes about 45% of the
//! bytes of the ASCII form that shortest round-trip decimals would need.
//! [`read_arrays`] reads them back.

use std::io::Write;
use std::path::Path;

use super::atomic::write_atomic;
use crate::error::SolverError;
use crate::pipeline::Simulation;

/// One frame being written: the XML of its piece, and the appended
/// binary blocks its `DataArray`s point into by `offset`.
struct Frame {
    xml: String,
    data: Vec<u8>,
}

/// A value stored in a binary `DataArray`.
trait Value: Copy {
    const TYPE: &'static str;
    fn put(self, out: &mut Vec<u8>);
}

/// Little-endian bytes, as the file's `byte_order` says.
macro_rules! value {
    ($($t:ty => $name:literal),*) => {$(
        impl Value for $t {
            const TYPE: &'static str = $name;
            fn put(self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
        }
    )*};
}

value!(f64 => "Float64", i64 => "Int64", i32 => "Int32", u8 => "UInt8");

impl Frame {
    /// The XML prologue of an unstructured grid with one piece.
    fn new(points: usize, cells: usize) -> Frame {
        let xml = format!(
            "<?xml version=\"1.0\"?>\n\
             <VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n\
             \x20 <UnstructuredGrid>\n\
             \x20   <Piece NumberOfPoints=\"{points}\" NumberOfCells=\"{cells}\">\n"
        );
        Frame { xml, data: Vec::new() }
    }

    fn line(&mut self, text: &str) {
        self.xml.push_str(text);
        self.xml.push('\n');
    }

    /// A `DataArray` of `ncomp` components (0: a plain list).
    fn array<T: Value>(&mut self, name: &str, ncomp: usize, values: impl Iterator<Item = T>) {
        let comps = if ncomp > 0 { format!(" NumberOfComponents=\"{ncomp}\"") } else { String::new() };
        let offset = self.data.len();
        self.line(&format!(
            "        <DataArray type=\"{}\" Name=\"{name}\"{comps} format=\"appended\" offset=\"{offset}\"/>",
            T::TYPE
        ));
        self.data.extend_from_slice(&[0; 8]);
        for v in values {
            v.put(&mut self.data);
        }
        let bytes = (self.data.len() - offset - 8) as u64;
        self.data[offset..offset + 8].copy_from_slice(&bytes.to_le_bytes());
    }

    fn write<W: Write>(mut self, w: &mut W) -> std::io::Result<()> {
        self.line("    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">");
        w.write_all(self.xml.as_bytes())?;
        w.write_all(b"_")?;
        w.write_all(&self.data)?;
        w.write_all(b"\n  </AppendedData>\n</VTKFile>\n")
    }
}

/// An array read back by [`read_arrays`]: its name, VTK type and values
/// (integers converted to `f64`).
#[derive(Debug, Clone, PartialEq)]
pub struct Array {
    pub name: String,
    pub vtk_type: String,
    pub values: Vec<f64>,
}

/// Read back the arrays of a frame this module wrote, in file order
/// (for tests and tools; not a general VTU reader). Errors say what is
/// malformed.
pub fn read_arrays(bytes: &[u8]) -> Result<Vec<Array>, String> {
    let marker = b"<AppendedData encoding=\"raw\">";
    let at = bytes.windows(marker.len()).position(|w| w == marker).ok_or("no raw AppendedData section")?;
    let xml = std::str::from_utf8(&bytes[..at]).map_err(|e| format!("the XML part is not UTF-8: {e}"))?;
    let start = bytes[at..].iter().position(|&b| b == b'_').ok_or("no '_' opening the appended data")? + at + 1;
    let data = &bytes[start..];
    let attr = |tag: &str, key: &str| -> Option<String> {
        let k = format!(" {key}=\"");
        let i = tag.find(&k)? + k.len();
        Some(tag[i..].split('"').next()?.to_string())
    };
    let mut out = Vec::new();
    for tag in xml.split("<DataArray").skip(1) {
        let tag = tag.split('>').next().unwrap_or_default();
        let name = attr(tag, "Name").ok_or("a DataArray without a Name")?;
        let ty = attr(tag, "type").ok_or_else(|| format!("{name}: no type"))?;
        let offset: usize = attr(tag, "offset")
            .ok_or_else(|| format!("{name}: no offset"))?
            .parse()
            .map_err(|e| format!("{name}: offset: {e}"))?;
        let head = data.get(offset..offset + 8).ok_or_else(|| format!("{name}: offset {offset} past the data"))?;
        let n = u64::from_le_bytes(head.try_into().expect("eight bytes")) as usize;
        let block = data.get(offset + 8..offset + 8 + n).ok_or_else(|| format!("{name}: {n} bytes past the data"))?;
        let values: Vec<f64> = match ty.as_str() {
            "Float64" => block.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8"))).collect(),
            "Int64" => block.chunks_exact(8).map(|c| i64::from_le_bytes(c.try_into().expect("8")) as f64).collect(),
            "Int32" => block.chunks_exact(4).map(|c| i32::from_le_bytes(c.try_into().expect("4")) as f64).collect(),
            "UInt8" => block.iter().map(|&b| b as f64).collect(),
            other => return Err(format!("{name}: type {other} is not one this module writes")),
        };
        out.push(Array { name, vtk_type: ty, values });
    }
    Ok(out)
}

/// Write the element frame of the current state.
pub fn write_elements(sim: &Simulation, path: &Path) -> Result<(), SolverError> {
    let m = &sim.model;
    let (np, ne) = (m.nodes.len(), m.elements.len());
    let mut f = Frame::new(np, ne);
    f.line("      <Points>");
    f.array("Points", 3, m.nodes.pos.iter().flat_map(|p| [p[0], p[1], 0.0]));
    f.line("      </Points>\n      <Cells>");
    f.array("connectivity", 0, 0..3 * ne as i64);
    f.array("offsets", 0, (1..=ne as i64).map(|e| 3 * e));
    f.array("types", 0, (0..ne).map(|_| 5u8));
    f.line("      </Cells>\n      <PointData Vectors=\"displacement\">");
    f.array(
        "displacement",
        3,
        (0..np).flat_map(|i| {
            let d = m.nodes.displacement(i);
            [d[0], d[1], 0.0]
        }),
    );
    f.array("velocity", 3, m.nodes.vel.iter().flat_map(|v| [v[0], v[1], 0.0]));
    f.line("      </PointData>\n      <CellData>");
    f.array("stress", 3, m.elements.stress.iter().flatten().copied());
    f.array("strain", 3, m.elements.strain.iter().flatten().copied());
    f.array("element", 0, 0..ne as i64);
    f.line("      </CellData>");
    write_atomic(path, |w| f.write(w))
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
    let mut f = Frame::new(2 * ni, ni);
    f.line("      <Points>");
    f.array(
        "Points",
        3,
        (0..ni).flat_map(|i| {
            let [a0, a1] = ifs.a[i];
            let [b0, b1] = ifs.b[i];
            let (p, q) = (mid(a0, b0), mid(a1, b1));
            [p[0], p[1], p[2], q[0], q[1], q[2]]
        }),
    );
    f.line("      </Points>\n      <Cells>");
    f.array("connectivity", 0, 0..2 * ni as i64);
    f.array("offsets", 0, (1..=ni as i64).map(|e| 2 * e));
    f.array("types", 0, (0..ni).map(|_| 3u8));
    f.line("      </Cells>\n      <CellData>");
    f.array("state", 0, ifs.state.iter().map(|s| (s[0] as u8).max(s[1] as u8) as i32));
    f.array("normal_force", 1, ifs.normal.iter().map(|f| 0.5 * (f[0] + f[1])));
    f.array("shear_force", 1, ifs.shear.iter().map(|f| 0.5 * (f[0] + f[1])));
    f.array("flaw", 0, ifs.flaw.iter().map(|&f| if f == u32::MAX { -1 } else { f as i32 }));
    f.line("      </CellData>");
    write_atomic(path, |w| f.write(w))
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
