//! ParaView output: VTK XML unstructured grids (`.vtu`) per frame and
//! `.pvd` collections listing the frames with their times.
//!
//! * `elements_NNNNNN.vtu`: the exploded triangles at their current
//!   positions (so open cracks show as gaps). Point data `displacement`
//!   and, where `output.velocity` asks for it, `velocity` (m, m/s;
//!   z = 0); cell data `stress` and `strain` (`[xx, yy, xy]`, Pa and
//!   tensor strain, tension positive; the components named `xx`, `yy`,
//!   `xy` by `ComponentName0..2`, so ParaView lists them by name), the
//!   stress fields `von_mises`, `principal_max`, `principal_min` derived
//!   from `stress` (below), and `element`.
//! * `interfaces_NNNNNN.vtu`: one line cell per interface, through the
//!   midpoints of its coincident node pairs. Cell data `state` (0 intact,
//!   1 broken in tension, 2 broken in shear, 3 flaw; the larger of the two
//!   end springs), `normal_force` and `shear_force` (N, mean of the two end
//!   springs, tension positive), `flaw` (-1 for bulk interfaces); under the
//!   softening law `damage` (the larger of the two ends' `D`, 1 for a
//!   broken end; [`crate::interface::softening`]).
//!
//! # Derived stress fields
//!
//! Per element, from its in-plane stress `sxx, syy, sxy` (Pa, tension
//! positive), in Pa:
//!
//! ```text
//! principal_max, principal_min = (sxx + syy)/2 +- sqrt(((sxx - syy)/2)^2 + sxy^2)
//! von_mises = sqrt(((sxx - syy)^2 + (syy - szz)^2 + (szz - sxx)^2)/2 + 3 sxy^2)
//! szz = 0                                                 plane stress
//! szz = nu (sxx + syy),  nu = lambda' / (2 (lambda' + mu))   plane strain
//! ```
//!
//! `principal_max >= principal_min` are the in-plane principal stresses
//! ([`principal`]; the out-of-plane `szz` is the third, not among them).
//! The element keeps no `szz` ([`crate::element::cst`] computes the
//! in-plane `sigma = lambda' tr(eps) I + 2 mu eps` only), so
//! [`sigma_zz`] derives it from the same law: in plane strain
//! `eps_zz = 0` and `lambda'` is the 3D Lame lambda, so
//! `szz = lambda' tr(eps)`, and `sxx + syy = 2 (lambda' + mu) tr(eps)`
//! turns it into the line above (`nu` is Poisson's ratio, dimensionless);
//! `(lambda', mu)` (Pa) are the run's [`crate::pipeline::Elastic::lame`],
//! the plane the scene's `material.plane` ([`Options::plane`]). The
//! corotated strain enters through its trace only, which the rotation to
//! the global frame keeps, so the formula holds for the reported stress.
//! There is no out-of-plane shear ([`von_mises`]).
//!
//! # Storage
//!
//! The arrays are little-endian binary in the file's `AppendedData`
//! section (VTK's `format="appended"`, `encoding="raw"`,
//! `header_type="UInt64"`), so every `f64` is written exactly. By default
//! (`output.compress = true`) each array is zlib-compressed
//! (`compressor="vtkZLibDataCompressor"` on the `VTKFile` element): a
//! header of `UInt64` words (number of blocks, uncompressed block size
//! [`ZLIB_BLOCK`], uncompressed size of a partial last block or 0 when it
//! is full, then each block's compressed size), then the blocks, each one
//! zlib stream. With `output.compress = false` each array is a `UInt64`
//! byte count and then the values. zlib runs at its fastest level: about
//! 35 ms of CPU a frame pair of the scene below, against 180 ms at the
//! default level, for 2.6% more bytes. Indices (`connectivity`,
//! `offsets`, `element`) are `Int32`. On the default single-flaw scene
//! (10,526 elements, 15,640 interfaces; measured 2026-12-21 with
//! `fdem run`) the loaded frames take 1.47 to 1.50 MB (elements) and 0.65
//! to 0.66 MB (interfaces) compressed, and the run's 28 frame pairs
//! 57.9 MB; written raw with `Int64` indices and the velocities, as the
//! first writer did, they took 128 MB. The stresses and forces hardly
//! compress (0.95 of their bytes), the positions and displacements to
//! about 0.45, the velocities of a relaxation to 0.63 (which is why a
//! scene with a scaled density leaves them out, `output.velocity`), the
//! integer arrays to under 0.2.
//! [`read_arrays`] reads both forms back.

use std::borrow::Cow;
use std::io::{Read, Write};
use std::path::Path;

use flate2::Compression;
use flate2::read::ZlibDecoder;
use flate2::write::ZlibEncoder;
use rayon::prelude::*;

use super::atomic::write_atomic;
use crate::error::SolverError;
use crate::pipeline::Simulation;
use crate::scene::{Plane, Scene};

/// How frames are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Options {
    /// Compress the appended data with zlib (`output.compress`); raw
    /// otherwise.
    pub compress: bool,
    /// The out-of-plane state the derived stresses take `sigma_zz` from
    /// (see [`sigma_zz`]).
    pub plane: Plane,
    /// Write the nodal `velocity` into the element frames
    /// (`output.velocity`).
    pub velocity: bool,
}

impl Options {
    /// The options a scene asks for: `output.compress` and its
    /// material's plane.
    pub fn of_scene(scene: &Scene) -> Options {
        Options { compress: scene.output.compress, plane: scene.material.plane, velocity: scene.output.velocity }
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

/// Uncompressed bytes per zlib block (the default of VTK's own writer;
/// larger blocks gain under 0.5% on a frame).
pub const ZLIB_BLOCK: usize = 1 << 15;

/// Append `raw` to `out` as VTK's zlib-compressed form of one array: the
/// `UInt64` header (number of blocks, uncompressed block size,
/// uncompressed size of a partial last block or 0 if it is full, each
/// block's compressed size), then the blocks, each a zlib stream of
/// [`ZLIB_BLOCK`] bytes (the last one of what remains). The blocks are
/// compressed in parallel; the bytes do not depend on the thread count.
fn put_zlib(out: &mut Vec<u8>, raw: &[u8]) {
    let blocks: Vec<Vec<u8>> = raw
        .par_chunks(ZLIB_BLOCK)
        .map(|block| {
            let mut z = ZlibEncoder::new(Vec::with_capacity(block.len() / 2), Compression::fast());
            z.write_all(block).expect("writing to memory");
            z.finish().expect("writing to memory")
        })
        .collect();
    let header = [blocks.len(), ZLIB_BLOCK, raw.len() % ZLIB_BLOCK];
    for word in header.into_iter().chain(blocks.iter().map(Vec::len)) {
        out.extend_from_slice(&(word as u64).to_le_bytes());
    }
    for block in &blocks {
        out.extend_from_slice(block);
    }
}

/// One frame being written: the XML of its piece, and the appended
/// binary blocks its `DataArray`s point into by `offset`.
struct Frame {
    xml: String,
    data: Vec<u8>,
    compress: bool,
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
    fn new(points: usize, cells: usize, compress: bool) -> Frame {
        let compressor = if compress { " compressor=\"vtkZLibDataCompressor\"" } else { "" };
        let xml = format!(
            "<?xml version=\"1.0\"?>\n\
             <VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\"{compressor}>\n\
             \x20 <UnstructuredGrid>\n\
             \x20   <Piece NumberOfPoints=\"{points}\" NumberOfCells=\"{cells}\">\n"
        );
        Frame { xml, data: Vec::new(), compress }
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
        if self.compress {
            let mut raw = Vec::new();
            for v in values {
                v.put(&mut raw);
            }
            put_zlib(&mut self.data, &raw);
        } else {
            self.data.extend_from_slice(&[0; 8]);
            for v in values {
                v.put(&mut self.data);
            }
            let bytes = (self.data.len() - offset - 8) as u64;
            self.data[offset..offset + 8].copy_from_slice(&bytes.to_le_bytes());
        }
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

/// The bytes of the array at `offset` in the appended `data`: after its
/// `UInt64` byte count (raw), or inflated from its zlib blocks.
fn payload<'a>(data: &'a [u8], offset: usize, zlib: bool, name: &str) -> Result<Cow<'a, [u8]>, String> {
    let past = || format!("{name}: its header at offset {offset} runs past the data");
    let word = |k: usize| -> Result<usize, String> {
        let at = k.checked_mul(8).and_then(|b| b.checked_add(offset)).ok_or_else(past)?;
        let w = data.get(at..at.checked_add(8).ok_or_else(past)?).ok_or_else(past)?;
        usize::try_from(u64::from_le_bytes(w.try_into().expect("eight bytes")))
            .map_err(|_| format!("{name}: a header word at offset {at} does not fit in memory"))
    };
    if !zlib {
        let n = word(0)?;
        let block = offset.checked_add(8).and_then(|a| Some(a..a.checked_add(n)?)).and_then(|r| data.get(r));
        return block.map(Cow::Borrowed).ok_or_else(|| format!("{name}: {n} bytes past the data"));
    }
    let (blocks, size, last) = (word(0)?, word(1)?, word(2)?);
    // The compressed blocks follow the header's 3 + `blocks` words.
    let mut at = offset + 8 * 3;
    let mut sizes = Vec::new();
    for b in 0..blocks {
        sizes.push(word(3 + b)?);
        at += 8;
    }
    let mut out = Vec::new();
    for (b, n) in sizes.into_iter().enumerate() {
        let z = at.checked_add(n).and_then(|end| data.get(at..end));
        let z = z.ok_or_else(|| format!("{name}: block {b} of {n} compressed bytes past the data"))?;
        let want = if b + 1 == blocks && last != 0 { last } else { size };
        let before = out.len();
        ZlibDecoder::new(z)
            .take(want as u64 + 1)
            .read_to_end(&mut out)
            .map_err(|e| format!("{name}: block {b} does not inflate: {e}"))?;
        if out.len() - before != want {
            return Err(format!("{name}: block {b} inflates to {} bytes, the header says {want}", out.len() - before));
        }
        at += n;
    }
    Ok(Cow::Owned(out))
}

/// Read back the arrays of a frame this module wrote, raw or
/// zlib-compressed, in file order (for tests and tools; not a general VTU
/// reader). Errors say what is malformed.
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
    let root = xml.split("<VTKFile").nth(1).ok_or("no VTKFile element")?;
    let zlib = match attr(root.split('>').next().unwrap_or_default(), "compressor").as_deref() {
        None => false,
        Some("vtkZLibDataCompressor") => true,
        Some(other) => return Err(format!("compressor {other} is not one this module writes")),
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
        let block = payload(data, offset, zlib, &name)?;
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

/// `0..n` as the `Int32` indices the frames store (VTK's own writers'
/// default; half the bytes of `Int64`). A frame has at most three points
/// a cell, and a model's indices are `u32`, so a model that fits in memory
/// stays far below `i32::MAX / 3` cells.
fn indices(n: usize) -> std::ops::Range<i32> {
    0..i32::try_from(n).expect("a frame's point count fits in Int32")
}

/// Write the element frame of the current state.
pub fn write_elements(sim: &Simulation, options: &Options, path: &Path) -> Result<(), SolverError> {
    let m = &sim.model;
    let lame = sim.params().elastic.lame;
    let (np, ne) = (m.nodes.len(), m.elements.len());
    let mut f = Frame::new(np, ne, options.compress);
    f.line("      <Points>");
    f.array("Points", 3, m.nodes.pos.iter().flat_map(|p| [p[0], p[1], 0.0]));
    f.line("      </Points>\n      <Cells>");
    f.array("connectivity", 0, indices(3 * ne));
    f.array("offsets", 0, indices(ne).map(|e| 3 * (e + 1)));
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
    if options.velocity {
        f.array("velocity", 3, m.nodes.vel.iter().flat_map(|v| [v[0], v[1], 0.0]));
    }
    f.line("      </PointData>\n      <CellData>");
    let stress = &m.elements.stress;
    f.named_array("stress", 3, &TENSOR, stress.iter().flatten().copied());
    f.named_array("strain", 3, &TENSOR, m.elements.strain.iter().flatten().copied());
    f.array("von_mises", 0, stress.iter().map(|&s| von_mises(s, sigma_zz(s, lame, options.plane))));
    f.array("principal_max", 0, stress.iter().map(|&s| principal(s)[0]));
    f.array("principal_min", 0, stress.iter().map(|&s| principal(s)[1]));
    f.array("element", 0, indices(ne));
    f.line("      </CellData>");
    write_atomic(path, |w| f.write(w))
}

/// Write the interface frame of the current state.
pub fn write_interfaces(sim: &Simulation, options: &Options, path: &Path) -> Result<(), SolverError> {
    let m = &sim.model;
    let ifs = &m.interfaces;
    let ni = ifs.len();
    let pos = &m.nodes.pos;
    let mid = |a: u32, b: u32| {
        let (p, q) = (pos[a as usize], pos[b as usize]);
        [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.0]
    };
    let mut f = Frame::new(2 * ni, ni, options.compress);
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
    f.array("connectivity", 0, indices(2 * ni));
    f.array("offsets", 0, indices(ni).map(|e| 2 * (e + 1)));
    f.array("types", 0, (0..ni).map(|_| 3u8));
    f.line("      </Cells>\n      <CellData>");
    f.array("state", 0, ifs.state.iter().map(|s| (s[0] as u8).max(s[1] as u8) as i32));
    f.array("normal_force", 1, ifs.normal.iter().map(|f| 0.5 * (f[0] + f[1])));
    f.array("shear_force", 1, ifs.shear.iter().map(|f| 0.5 * (f[0] + f[1])));
    f.array("flaw", 0, ifs.flaw.iter().map(|&f| if f == u32::MAX { -1 } else { f as i32 }));
    if !ifs.softening.is_empty() {
        // The larger damage of the two ends; a broken end counts as 1.
        let end = |i: usize, k: usize| if ifs.state[i][k].is_intact() { ifs.softening[i][k].damage() } else { 1.0 };
        f.array("damage", 0, (0..ni).map(|i| end(i, 0).max(end(i, 1))));
    }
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

    /// Arrays of no, part of one, exactly one, and several zlib blocks
    /// inflate to their bytes; a changed byte or a cut is an error.
    #[test]
    fn zlib_blocks_round_trip() {
        for n in [0, 1, 1000, ZLIB_BLOCK, ZLIB_BLOCK + 1, 3 * ZLIB_BLOCK, 3 * ZLIB_BLOCK + 17] {
            let raw: Vec<u8> = (0..n).map(|i| (i * 7 % 251) as u8 ^ (i / 1000) as u8).collect();
            let mut data = vec![9; 5];
            put_zlib(&mut data, &raw);
            let blocks = n.div_ceil(ZLIB_BLOCK);
            let word = |k: usize| u64::from_le_bytes(data[5 + 8 * k..13 + 8 * k].try_into().unwrap()) as usize;
            assert_eq!([word(0), word(1), word(2)], [blocks, ZLIB_BLOCK, n % ZLIB_BLOCK]);
            assert_eq!(5 + 8 * (3 + blocks) + (0..blocks).map(|b| word(3 + b)).sum::<usize>(), data.len());
            assert_eq!(payload(&data, 5, true, "a").unwrap().as_ref(), raw.as_slice());
            if n > 0 {
                assert!(payload(&data[..data.len() - 1], 5, true, "a").unwrap_err().contains("past the data"));
                let mut bad = data.clone();
                let last = bad.len() - 3;
                bad[last] ^= 0x10;
                assert!(payload(&bad, 5, true, "a").is_err(), "{n} bytes");
            }
        }
    }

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
