//! ParaView output: VTK XML unstructured grids (`.vtu`) per frame and
//! `.pvd` collections listing the frames with their times.
//!
//! * `elements_NNNNNN.vtu`: the exploded triangles at their current
//!   positions (so open cracks show as gaps). Point data `displacement`,
//!   `velocity` (m, m/s; z = 0); cell data `stress` and `strain`
//!   (`[xx, yy, xy]`, Pa and tensor strain, tension positive; the
//!   components named `xx`, `yy`, `xy` by `ComponentName0..2`), the stress
//!   fields derived from `stress` below, and `element`.
//!
//! The derived fields (Pa, tension positive), per element from its
//! in-plane stress `sxx, syy, sxy`:
//!
//! ```text
//! principal_max, principal_min = (sxx + syy)/2 +- sqrt(((sxx - syy)/2)^2 + sxy^2)
//! von_mises = sqrt(((sxx - syy)^2 + (syy - szz)^2 + (szz - sxx)^2)/2 + 3 sxy^2)
//! szz       = 0                                        plane stress
//!           = nu (sxx + syy),  nu = lambda'/(2 (lambda' + mu))   plane strain
//! ```
//!
//! `principal_max >= principal_min` are the in-plane principal stresses
//! (the out-of-plane `szz` is a principal stress too, not among them).
//! `szz` is not stored by the element ([`crate::element::cst`] computes
//! only the in-plane `sigma = lambda' tr(eps) I + 2 mu eps`): in plane
//! strain `eps_zz = 0` and `lambda'` is the 3D lambda, so
//! `szz = lambda' tr(eps)` and `sxx + syy = 2 (lambda' + mu) tr(eps)` give
//! the line above, with `(lambda', mu)` the run's
//! [`crate::pipeline::Elastic::lame`] (Pa) and the plane the scene's
//! `material.plane` ([`Options::plane`]). The corotated strain `U - I`
//! enters only through its trace, which the rotation to the global frame
//! keeps, so the formula holds for the reported global-frame stress.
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
use crate::scene::{Plane, Scene};

/// How frames are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Options {
    /// The out-of-plane state the derived stresses take `sigma_zz` from
    /// (see [`sigma_zz`]).
    pub plane: Plane,
}

impl Options {
    /// The options a scene asks for: its material's plane.
    pub fn of_scene(scene: &Scene) -> Options {
        Options { plane: scene.material.plane }
    }
}

/// Names of the components of the `[xx, yy, xy]` tensor arrays.
const TENSOR: [&str; 3] = ["xx", "yy", "xy"];

/// The out-of-plane stress of an element (Pa) from its in-plane stress
/// `[xx, yy, xy]` (Pa) and the plane Lame constants `(lambda', mu)` (Pa)
/// its stress was computed with: zero in plane stress; in plane strain
/// (`eps_zz = 0`, so `lambda' = lambda`) `sigma_zz = lambda tr(eps)` with
/// `sxx + syy = 2 (lambda + mu) tr(eps)`, that is
/// `sigma_zz = nu (sxx + syy)`, `nu = lambda' / (2 (lambda' + mu))`.
pub fn sigma_zz(stress: [f64; 3], lame: (f64, f64), plane: Plane) -> f64 {
    match plane {
        Plane::Stress => 0.0,
        Plane::Strain => {
            let (lambda, mu) = lame;
            lambda / (2.0 * (lambda + mu)) * (stress[0] + stress[1])
        }
    }
}

/// The von Mises stress (Pa) of the in-plane stress `[xx, yy, xy]` (Pa)
/// with the out-of-plane normal stress `szz` (Pa; no out-of-plane shear):
/// `sqrt(((sxx - syy)^2 + (syy - szz)^2 + (szz - sxx)^2) / 2 + 3 sxy^2)`.
pub fn von_mises(stress: [f64; 3], szz: f64) -> f64 {
    let [sxx, syy, sxy] = stress;
    (0.5 * ((sxx - syy).powi(2) + (syy - szz).powi(2) + (szz - sxx).powi(2)) + 3.0 * sxy * sxy).sqrt()
}

/// The in-plane principal stresses `[sigma_1, sigma_2]` (Pa,
/// `sigma_1 >= sigma_2`, tension positive) of `[xx, yy, xy]` (Pa):
/// `(sxx + syy) / 2 +- sqrt(((sxx - syy) / 2)^2 + sxy^2)`.
pub fn principal(stress: [f64; 3]) -> [f64; 2] {
    let [sxx, syy, sxy] = stress;
    let (mean, radius) = (0.5 * (sxx + syy), (0.5 * (sxx - syy)).hypot(sxy));
    [mean + radius, mean - radius]
}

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
        self.named_array(name, ncomp, &[], values);
    }

    /// A `DataArray` of `ncomp` components named `names` (ParaView shows
    /// them by name; empty: by number).
    fn named_array<T: Value>(&mut self, name: &str, ncomp: usize, names: &[&str], values: impl Iterator<Item = T>) {
        let mut comps = if ncomp > 0 { format!(" NumberOfComponents=\"{ncomp}\"") } else { String::new() };
        for (k, n) in names.iter().enumerate() {
            comps.push_str(&format!(" ComponentName{k}=\"{n}\""));
        }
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

/// An array read back by [`read_arrays`]: its name, VTK type, the names
/// of its components (empty where they have none) and values (integers
/// converted to `f64`).
#[derive(Debug, Clone, PartialEq)]
pub struct Array {
    pub name: String,
    pub vtk_type: String,
    pub component_names: Vec<String>,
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
        let component_names = (0..).map_while(|k| attr(tag, &format!("ComponentName{k}"))).collect();
        out.push(Array { name, vtk_type: ty, component_names, values });
    }
    Ok(out)
}

/// Write the element frame of the current state.
pub fn write_elements(sim: &Simulation, options: &Options, path: &Path) -> Result<(), SolverError> {
    let m = &sim.model;
    let lame = sim.params().elastic.lame;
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
    let stress = &m.elements.stress;
    f.named_array("stress", 3, &TENSOR, stress.iter().flatten().copied());
    f.named_array("strain", 3, &TENSOR, m.elements.strain.iter().flatten().copied());
    f.array("von_mises", 0, stress.iter().map(|&s| von_mises(s, sigma_zz(s, lame, options.plane))));
    f.array("principal_max", 0, stress.iter().map(|&s| principal(s)[0]));
    f.array("principal_min", 0, stress.iter().map(|&s| principal(s)[1]));
    f.array("element", 0, 0..ne as i64);
    f.line("      </CellData>");
    write_atomic(path, |w| f.write(w))
}

/// Write the interface frame of the current state.
pub fn write_interfaces(sim: &Simulation, _options: &Options, path: &Path) -> Result<(), SolverError> {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1.0)
    }

    /// Lame constants of E = 1 Pa, nu = 1/4 in plane strain: lambda = mu = 0.4 Pa.
    const LAME: (f64, f64) = (0.4, 0.4);

    #[test]
    fn uniaxial_stress() {
        let s = 12e6;
        for stress in [[s, 0.0, 0.0], [0.0, s, 0.0]] {
            assert_eq!(principal(stress), [s, 0.0]);
            assert_eq!(sigma_zz(stress, LAME, Plane::Stress), 0.0);
            assert!(close(von_mises(stress, 0.0), s));
            // Plane strain: sigma_zz = nu s, von Mises s sqrt(1 - nu + nu^2).
            let szz = sigma_zz(stress, LAME, Plane::Strain);
            assert!(close(szz, 0.25 * s), "{szz}");
            assert!(close(von_mises(stress, szz), s * 0.8125f64.sqrt()));
        }
        // Compression: sigma_2 = -s.
        assert_eq!(principal([0.0, -s, 0.0]), [0.0, -s]);
        assert!(close(von_mises([0.0, -s, 0.0], 0.0), s));
        // The same uniaxial stress along 30 degrees from x.
        let (c, n) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let [p1, p2] = principal([s * c * c, s * n * n, s * c * n]);
        assert!(close(p1, s) && p2.abs() < 1e-9 * s, "{p1} {p2}");
    }

    #[test]
    fn pure_shear() {
        let t = -3e6;
        let stress = [0.0, 0.0, t];
        assert_eq!(principal(stress), [t.abs(), -t.abs()]);
        for plane in [Plane::Stress, Plane::Strain] {
            let szz = sigma_zz(stress, LAME, plane);
            assert_eq!(szz, 0.0);
            assert!(close(von_mises(stress, szz), 3f64.sqrt() * t.abs()));
        }
        // The same state as equal tension and compression along the axes.
        let s = [2e6, -2e6, 0.0];
        assert_eq!(principal(s), [2e6, -2e6]);
        assert!(close(von_mises(s, sigma_zz(s, LAME, Plane::Strain)), 3f64.sqrt() * 2e6));
    }

    #[test]
    fn equibiaxial_plane_strain() {
        // sigma_zz = 2 nu s: von Mises |s - 2 nu s| = s (1 - 2 nu).
        let s = 5e6;
        let stress = [s, s, 0.0];
        assert_eq!(principal(stress), [s, s]);
        let szz = sigma_zz(stress, LAME, Plane::Strain);
        assert!(close(szz, 0.5 * s));
        assert!(close(von_mises(stress, szz), 0.5 * s));
        assert!(close(von_mises(stress, 0.0), s));
    }
}
