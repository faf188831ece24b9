//! Reader of gmsh MSH 4.1 meshes (ASCII and binary) into a
//! [`ConformingMesh`].
//!
//! The file is parsed with the `mshio` crate (sections `$MeshFormat`,
//! `$Entities`, `$Nodes`, `$Elements`); `$PhysicalNames` is read here, and
//! every other section is skipped. Only format version 4.1 is read; any other
//! version is refused with an error that names it.
//!
//! Conventions:
//! - **Triangles** are the 3-node triangles (gmsh element type 2) of the
//!   surface entities. When the file defines physical groups of dimension 2,
//!   only the triangles of surfaces that belong to some physical surface are
//!   taken; otherwise all of them. Any other 2D element type (quadrangles,
//!   6-node triangles, ...) in a surface that is taken, and any 3D element,
//!   is refused: only linear triangle meshes are supported.
//! - **Nodes** are the nodes used by the triangles, numbered 0.. in the order
//!   in which the triangles first use them (nodes used by no triangle are
//!   dropped). The mesh must be planar: every node has the same z (to
//!   `1e-9` of the mesh size), and x, y are kept, in metres.
//! - **Orientation**: when every triangle is clockwise the whole mesh is
//!   flipped (node order `[a, c, b]`); a mesh of mixed orientation is left as
//!   it is, so that [`ConformingMesh::check`] reports the first inverted
//!   triangle.
//! - **Edge groups**: each physical group of dimension 1 becomes an
//!   [`EdgeGroup`] named by its `$PhysicalNames` entry, or `physical<tag>`
//!   when it has none, holding the 2-node lines (element type 1) of its curves
//!   as node pairs. Groups come in the order of their physical tags (groups
//!   sharing a name are merged). A physical curve with no line elements, a
//!   line that is not an edge of a taken triangle, or a line of a group not
//!   named `flaw...` that lies inside the mesh (shared by two triangles), is
//!   an error.
//! - **Flaws**: in a group whose name starts with `flaw`, the interior edges
//!   (shared by two triangles) go into [`ConformingMesh::flaw_edges`] with
//!   the flaw index being the rank of that group among the flaw groups (0, 1,
//!   ... in physical-tag order), and not into `groups`; its boundary edges
//!   (the faces of a slot) stay in a group of that name.
//! - **Errors**: every error of this reader is a [`MeshError::Read`] that
//!   names the file, and the element by its gmsh element tag and its nodes by
//!   their gmsh node tags (never by the compact indices of the result). A
//!   truncated or malformed file gives the parser's message, never a panic (a
//!   panic inside `mshio` is caught and reported as a read error too). The
//!   finished mesh is checked with [`ConformingMesh::check`] (degenerate,
//!   inverted and duplicate triangles), whose findings are restated in gmsh
//!   tags. Every node of a triangle must have finite coordinates, at most
//!   [`MAX_COORDINATE`] m in magnitude; the mesh must span [`MESH_SPAN`] and
//!   may hold at most [`MAX_TRIANGLES`] triangles.

use std::collections::{BTreeSet, HashMap, HashSet};
use std::io::Read;
use std::panic;
use std::path::Path;

use mshio::{ElementType, MshFile};

use super::{ConformingMesh, EdgeGroup, edge_key};
use crate::error::MeshError;

type Msh = MshFile<u64, i32, f64>;

/// The most triangles a gmsh mesh may hold: the same limit as the built-in
/// mesher's (`MAX_GENERATED_ELEMENTS` of the scene validation), about 1.5 GB
/// of solver state.
pub const MAX_TRIANGLES: usize = 5_000_000;

/// The largest coordinate magnitude, m: far beyond any specimen, and small
/// enough that areas and squared lengths stay finite.
pub const MAX_COORDINATE: f64 = 1e100;

/// The allowed span of a mesh (the larger side of its bounding box), m: the
/// range of the built-in specimen's width and height. Within it the masses
/// and the stable time step of any material the scene validation allows
/// are finite and positive.
pub const MESH_SPAN: (f64, f64) = (1e-6, 1e6);

/// The largest mesh file read, bytes (512 MiB: about twice the size of a
/// mesh of [`MAX_TRIANGLES`] triangles in ASCII). `mshio` holds about three
/// times the file's size while it parses, so this bounds the memory too.
pub const MAX_FILE_BYTES: u64 = 1 << 29;

/// The most nodes, and the most elements of all types, that the `$Nodes`
/// and `$Elements` headers may announce: twice [`MAX_TRIANGLES`] (a triangle
/// mesh has about half as many nodes as triangles, and few line elements).
pub const MAX_ENTRIES: u64 = 2 * MAX_TRIANGLES as u64;

/// Read and parse the gmsh MSH 4.1 file at `path`. It must be a regular
/// file (not a folder, a pipe or a device, which could block or never end)
/// of at most [`MAX_FILE_BYTES`].
pub fn read(path: &Path) -> Result<ConformingMesh, MeshError> {
    let read_err = |reason: String| MeshError::Read { file: path.to_path_buf(), reason };
    let meta = std::fs::metadata(path).map_err(|e| read_err(e.to_string()))?;
    if !meta.is_file() {
        let what = if meta.is_dir() { "a folder" } else { "not a regular file" };
        return Err(read_err(format!("it is {what}; a gmsh mesh file is expected")));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(read_err(format!(
            "the file has {} bytes, more than the {MAX_FILE_BYTES} bytes (512 MiB) a mesh file may have",
            meta.len()
        )));
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| read_err(e.to_string()))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(read_err(format!("the file grew beyond {MAX_FILE_BYTES} bytes (512 MiB) while it was read")));
    }
    parse(&bytes, path)
}

/// Parse the content of a gmsh MSH 4.1 file (ASCII or binary); `file` only
/// names the file in errors.
pub fn parse(bytes: &[u8], file: &Path) -> Result<ConformingMesh, MeshError> {
    let read_err = |reason: String| MeshError::Read { file: file.to_path_buf(), reason };
    let header = sniff_header(bytes).map_err(read_err)?;
    precheck_counts(bytes, header).map_err(read_err)?;
    let msh = parse_with_mshio(bytes, header).map_err(read_err)?;
    let names = physical_names(bytes).map_err(read_err)?;
    let nodes = node_table(bytes, header, &msh).map_err(read_err)?;
    build(&msh, &names, &nodes, file)
}

/// What the `$MeshFormat` header says about the encoding of the file.
#[derive(Debug, Clone, Copy)]
struct Header {
    binary: bool,
    /// Size of `size_t` in bytes (binary files only).
    size_t: usize,
    little_endian: bool,
}

/// Read the `$MeshFormat` header ourselves: to name an unsupported version,
/// and to refuse the header values on which `mshio` would panic.
fn sniff_header(bytes: &[u8]) -> Result<Header, String> {
    let not_msh = || "not a gmsh MSH file: it does not start with `$MeshFormat`".to_string();
    let rest = bytes.strip_prefix(b"$MeshFormat").ok_or_else(not_msh)?;
    let rest = rest.strip_prefix(b"\r\n").or_else(|| rest.strip_prefix(b"\n")).ok_or_else(not_msh)?;
    let end = rest.iter().position(|&b| b == b'\n').ok_or("truncated `$MeshFormat` header")?;
    let line = std::str::from_utf8(&rest[..end]).map_err(|_| "malformed `$MeshFormat` header (not text)")?;
    let mut tokens = line.split_whitespace();
    let version = tokens.next().ok_or("malformed `$MeshFormat` header: no version")?;
    if version.parse::<f64>().ok() != Some(4.1) {
        return Err(format!(
            "gmsh MSH format version {version} is not supported: only version 4.1 is read (save the mesh as \
             `Version 4.1` in gmsh, or mesh with `-format msh41`)"
        ));
    }
    let binary = match tokens.next() {
        Some("0") => false,
        Some("1") => true,
        other => {
            return Err(format!(
                "malformed `$MeshFormat` header: file type `{}` (expected 0 for ASCII or 1 for binary)",
                other.unwrap_or("")
            ));
        }
    };
    let size_t = tokens.next().and_then(|t| t.parse::<usize>().ok());
    // (`mshio` panics on an ASCII data size beyond `i32`.)
    let size_t = match size_t {
        Some(s) if (!binary && s <= 255) || [1, 2, 4, 8, 16].contains(&s) => s,
        _ => return Err(format!("malformed `$MeshFormat` header `{}`: bad data size", line.trim())),
    };
    let mut little_endian = true;
    if binary {
        let one = rest.get(end + 1..end + 5).ok_or("truncated binary `$MeshFormat` header")?;
        let one: [u8; 4] = [one[0], one[1], one[2], one[3]];
        if i32::from_le_bytes(one) == 1 {
            little_endian = true;
        } else if i32::from_be_bytes(one) == 1 {
            little_endian = false;
        } else {
            return Err("malformed binary `$MeshFormat` header: no endianness mark".into());
        }
    }
    Ok(Header { binary, size_t, little_endian })
}

/// Refuse a `$Nodes` or `$Elements` section that announces no entries, on
/// which `mshio` computes `0 - 1` in unsigned arithmetic (a panic with
/// overflow checks, a wrong answer without), or more than [`MAX_ENTRIES`].
fn precheck_counts(bytes: &[u8], header: Header) -> Result<(), String> {
    for (name, what) in [("$Nodes", "nodes"), ("$Elements", "elements")] {
        let Some(start) = find_section(bytes, name.as_bytes()) else { continue };
        let mut scan = Scan { bytes, pos: start, header };
        let _blocks = scan.size_t();
        let line = || bytes[..start].iter().filter(|&&b| b == b'\n').count() + 1;
        match scan.size_t() {
            Some(0) => {
                return Err(format!(
                    "the `{name}` section (line {}) announces 0 {what}: leave the section out, or give a mesh",
                    line()
                ));
            }
            Some(n) if n > MAX_ENTRIES => {
                return Err(format!(
                    "the `{name}` section (line {}) announces {n} {what}, more than the {MAX_ENTRIES} this reader \
                     takes (at most {MAX_TRIANGLES} triangles)",
                    line()
                ));
            }
            _ => {}
        }
    }
    Ok(())
}

/// Run `mshio`, turning its errors, and any panic in it, into a message.
fn parse_with_mshio(bytes: &[u8], header: Header) -> Result<Msh, String> {
    let run = || mshio::parse_msh_bytes(bytes).map_err(|e| describe_mshio_error(&e, bytes, header));
    match panic::catch_unwind(run) {
        Ok(result) => result,
        Err(payload) => {
            let why = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown reason".into());
            Err(format!("malformed MSH file (the MSH parser gave up: {why})"))
        }
    }
}

/// A short form of an `mshio` error: what went wrong, in which section, and
/// where (line for ASCII files, byte offset for binary ones). `mshio`'s own
/// `Display` appends a hex dump of the whole rest of the file.
fn describe_mshio_error(e: &mshio::MshParserError<&[u8]>, bytes: &[u8], header: Header) -> String {
    let trace = e.filtered_backtrace();
    // The innermost entry says what failed; without one (only low-level
    // parser errors, e.g. a missing `$End...` line) the location still helps.
    let at = trace.first().map(|(at, _)| *at).or_else(|| e.backtrace.first().map(|(at, _)| *at));
    let offset = at.map(|at| (at.as_ptr() as usize).wrapping_sub(bytes.as_ptr() as usize));
    let at_end = offset == Some(bytes.len());
    let what = match trace.first() {
        Some((_, kind)) => match kind.context() {
            Some(ctx) => format!("cannot read the {ctx}"),
            None => kind.to_string(),
        },
        None if at_end => "unexpected end of file".to_string(),
        None => "unexpected content (a missing or misplaced `$End...` line?)".to_string(),
    };
    let within: Vec<String> = trace.iter().skip(1).rev().map(|(_, k)| k.to_string()).collect();
    let within = if within.is_empty() { String::new() } else { format!(" (in {})", within.join(" > ")) };
    let place = match offset.and_then(|o| bytes.get(..o)) {
        Some(before) if before.len() == bytes.len() => " at its end".to_string(),
        Some(before) if !header.binary => {
            format!(" at line {}", before.iter().filter(|&&b| b == b'\n').count() + 1)
        }
        Some(before) => format!(" at byte {}", before.len()),
        None => String::new(),
    };
    // No `$` after the error: not even the `$End...` line of the section.
    let no_end = offset.and_then(|o| bytes.get(o..)).is_some_and(|rest| !rest.contains(&b'$'));
    let truncated = if at_end || no_end { " (is the file truncated?)" } else { "" };
    format!("malformed MSH file{place}{within}: {what}{truncated}")
}

/// Where the content of section `$name` starts: after the first line that
/// holds `$name` alone (after white space, as `mshio` accepts it).
fn find_section(bytes: &[u8], name: &[u8]) -> Option<usize> {
    let mut from = 0;
    while let Some(i) = bytes.get(from..)?.iter().position(|&b| b == b'$') {
        let i = from + i;
        if (i == 0 || bytes[i - 1].is_ascii_whitespace()) && bytes[i..].starts_with(name) {
            let after = &bytes[i + name.len()..];
            if after.starts_with(b"\n") {
                return Some(i + name.len() + 1);
            }
            if after.starts_with(b"\r\n") {
                return Some(i + name.len() + 2);
            }
        }
        from = i + 1;
    }
    None
}

/// The `$PhysicalNames` section (always ASCII, also in binary files; `mshio`
/// skips it): (dimension, physical tag) -> name.
fn physical_names(bytes: &[u8]) -> Result<HashMap<(i32, i32), String>, String> {
    let mut names = HashMap::new();
    let Some(start) = find_section(bytes, b"$PhysicalNames") else {
        return Ok(names);
    };
    let end_tag = b"$EndPhysicalNames";
    let len = bytes[start..]
        .windows(end_tag.len())
        .position(|w| w == end_tag)
        .ok_or("the `$PhysicalNames` section has no `$EndPhysicalNames`")?;
    let text = String::from_utf8_lossy(&bytes[start..start + len]);
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let bad = |l: &str| format!("`$PhysicalNames`: malformed entry `{l}` (expected `dimension tag \"name\"`)");
    let count_line = lines.next().unwrap_or("");
    let count: usize = count_line.parse().map_err(|_| bad(count_line))?;
    let mut found = 0;
    for line in lines {
        let (dim, rest) = line.split_once(char::is_whitespace).ok_or_else(|| bad(line))?;
        let (tag, name) = rest.trim_start().split_once(char::is_whitespace).ok_or_else(|| bad(line))?;
        let name = name.trim();
        let (Ok(dim), Ok(tag)) = (dim.parse::<i32>(), tag.parse::<i32>()) else {
            return Err(bad(line));
        };
        let name = name.strip_prefix('"').and_then(|n| n.strip_suffix('"')).ok_or_else(|| bad(line))?;
        names.entry((dim, tag)).or_insert_with(|| name.to_string());
        found += 1;
    }
    if found != count {
        return Err(format!("`$PhysicalNames` announces {count} names but holds {found}"));
    }
    Ok(names)
}

/// Node tag -> coordinates.
///
/// `mshio` keeps the node tags only when they are sparse; when they form a
/// contiguous range it drops them, although they may still come in any
/// order. So the tags are read here again from the `$Nodes` section (whose
/// layout `mshio` has already checked) and paired with `mshio`'s
/// coordinates.
fn node_table(bytes: &[u8], header: Header, msh: &Msh) -> Result<HashMap<u64, [f64; 3]>, String> {
    let Some(nodes) = &msh.data.nodes else {
        return Ok(HashMap::new());
    };
    let garbled = || "cannot read the node tags of the `$Nodes` section".to_string();
    let start = find_section(bytes, b"$Nodes").ok_or_else(garbled)?;
    let mut scan = Scan { bytes, pos: start, header };
    let n_blocks = scan.size_t().ok_or_else(garbled)?;
    for _ in 0..3 {
        scan.size_t().ok_or_else(garbled)?;
    }
    if n_blocks != nodes.node_blocks.len() as u64 {
        return Err(garbled());
    }
    let mut table = HashMap::new();
    for block in &nodes.node_blocks {
        for _ in 0..3 {
            scan.int().ok_or_else(garbled)?;
        }
        let n = scan.size_t().ok_or_else(garbled)?;
        if n != block.nodes.len() as u64 {
            return Err(garbled());
        }
        let mut tags = Vec::with_capacity(block.nodes.len());
        for _ in 0..n {
            tags.push(scan.size_t().ok_or_else(garbled)?);
        }
        scan.skip_floats(3 * block.nodes.len()).ok_or_else(garbled)?;
        for (tag, node) in tags.into_iter().zip(&block.nodes) {
            if table.insert(tag, [node.x, node.y, node.z]).is_some() {
                return Err(format!("node tag {tag} appears twice in the `$Nodes` section"));
            }
        }
    }
    Ok(table)
}

/// A cursor over numbers of an MSH section, in the file's encoding.
struct Scan<'a> {
    bytes: &'a [u8],
    pos: usize,
    header: Header,
}

impl Scan<'_> {
    fn token(&mut self) -> Option<&[u8]> {
        let rest = self.bytes.get(self.pos..)?;
        let skip = rest.iter().position(|b| !b.is_ascii_whitespace())?;
        let len = rest[skip..].iter().position(|b| b.is_ascii_whitespace()).unwrap_or(rest.len() - skip);
        self.pos += skip + len;
        Some(&rest[skip..skip + len])
    }

    fn take(&mut self, n: usize) -> Option<&[u8]> {
        let s = self.bytes.get(self.pos..self.pos.checked_add(n)?)?;
        self.pos += n;
        Some(s)
    }

    fn binary_uint(&mut self, n: usize) -> Option<u128> {
        let little = self.header.little_endian;
        let s = self.take(n)?;
        let fold = |acc: u128, &b: &u8| (acc << 8) | u128::from(b);
        Some(if little { s.iter().rev().fold(0, fold) } else { s.iter().fold(0, fold) })
    }

    fn size_t(&mut self) -> Option<u64> {
        if self.header.binary {
            u64::try_from(self.binary_uint(self.header.size_t)?).ok()
        } else {
            std::str::from_utf8(self.token()?).ok()?.parse().ok()
        }
    }

    fn int(&mut self) -> Option<i64> {
        if self.header.binary {
            Some(i64::from(self.binary_uint(4)? as u32 as i32))
        } else {
            std::str::from_utf8(self.token()?).ok()?.parse().ok()
        }
    }

    fn skip_floats(&mut self, n: usize) -> Option<()> {
        if self.header.binary {
            self.take(n.checked_mul(8)?).map(|_| ())
        } else {
            (0..n).try_for_each(|_| self.token().map(|_| ()))
        }
    }
}

/// The gmsh element type as "number (name)".
fn type_name(t: ElementType) -> String {
    format!("{} ({t:?})", t as i32)
}

fn build(
    msh: &Msh,
    names: &HashMap<(i32, i32), String>,
    nodes: &HashMap<u64, [f64; 3]>,
    file: &Path,
) -> Result<ConformingMesh, MeshError> {
    let read_err = |reason: String| MeshError::Read { file: file.to_path_buf(), reason };
    let Some(elements) = msh.data.elements.as_ref() else {
        return Err(read_err("the file has no `$Elements` section (is the file truncated?)".into()));
    };
    let blocks: &[mshio::ElementBlock<u64, i32>] = elements.element_blocks.as_slice();
    let (curves, surfaces) = match &msh.data.entities {
        Some(e) => (e.curves.as_slice(), e.surfaces.as_slice()),
        None => (&[][..], &[][..]),
    };

    // Triangles, from the surfaces that are taken.
    let has_physical_surfaces =
        surfaces.iter().any(|s| !s.physical_tags.is_empty()) || names.keys().any(|&(dim, _)| dim == 2);
    let physical_surfaces: HashSet<i32> =
        surfaces.iter().filter(|s| !s.physical_tags.is_empty()).map(|s| s.tag).collect();
    let mut compact: HashMap<u64, u32> = HashMap::new();
    let mut used: Vec<(u64, [f64; 3])> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    // The gmsh element tag of each triangle, for errors.
    let mut element_tags: Vec<u64> = Vec::new();
    for block in blocks {
        let Some(first) = block.elements.first() else { continue };
        match block.entity_dim {
            2 => {}
            3 => {
                return Err(read_err(format!(
                    "element {} is a 3D element of gmsh type {}: only 2D meshes of 3-node triangles are read",
                    first.element_tag,
                    type_name(block.element_type)
                )));
            }
            _ => continue,
        }
        if has_physical_surfaces && !physical_surfaces.contains(&block.entity_tag) {
            continue;
        }
        if block.element_type != ElementType::Tri3 {
            return Err(read_err(format!(
                "only 3-node triangles (gmsh element type 2) are supported, but element {} of surface {} \
                 has gmsh element type {}",
                first.element_tag,
                block.entity_tag,
                type_name(block.element_type)
            )));
        }
        for element in &block.elements {
            let mut t = [0u32; 3];
            for (k, &tag) in element.nodes.iter().enumerate().take(3) {
                t[k] = match compact.get(&tag) {
                    Some(&i) => i,
                    None => {
                        let &p = nodes.get(&tag).ok_or_else(|| {
                            read_err(format!(
                                "triangle element {} refers to node {tag}, which is not in the `$Nodes` section",
                                element.element_tag
                            ))
                        })?;
                        let i = u32::try_from(used.len()).map_err(|_| read_err("too many nodes".into()))?;
                        compact.insert(tag, i);
                        used.push((tag, p));
                        i
                    }
                };
            }
            if triangles.len() == MAX_TRIANGLES {
                return Err(read_err(format!(
                    "the mesh has more than {MAX_TRIANGLES} triangles, the most this solver takes (about 1.5 GB of \
                     solver state); use a coarser mesh"
                )));
            }
            triangles.push(t);
            element_tags.push(element.element_tag);
        }
    }
    if triangles.is_empty() {
        return Err(read_err(
            "the mesh has no triangles: no 3-node triangle (gmsh element type 2) in a surface that is taken (with \
             physical surfaces defined, only the surfaces in one of them are)"
                .into(),
        ));
    }

    // Points: the mesh must lie in a plane z = const.
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for (_, p) in &used {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let size = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let tolerance = if size.is_finite() { 1e-9 * size } else { 0.0 };
    for &(tag, p) in &used {
        if !p.iter().all(|c| c.abs() <= MAX_COORDINATE) {
            return Err(read_err(format!(
                "node {tag} has the coordinates ({:?}, {:?}, {:?}): every coordinate must be a finite number of at \
                 most {MAX_COORDINATE:e} m in magnitude",
                p[0], p[1], p[2]
            )));
        }
    }
    if !(size >= MESH_SPAN.0 && size <= MESH_SPAN.1) {
        return Err(read_err(format!(
            "the mesh spans {size:e} m (the larger side of its bounding box); it must span {:e} to {:e} m (are the \
             coordinates in metres?)",
            MESH_SPAN.0, MESH_SPAN.1
        )));
    }
    let (tag0, p0) = used[0];
    for &(tag, p) in &used {
        let dz = (p[2] - p0[2]).abs();
        if dz > tolerance || dz.is_nan() {
            return Err(read_err(format!(
                "the mesh is not planar: node {tag} has z = {}, but node {tag0} has z = {}; only flat 2D meshes \
                 (all nodes at one z) are read",
                p[2], p0[2]
            )));
        }
    }
    let points = used.iter().map(|&(_, p)| [p[0], p[1]]).collect();
    let mut mesh = ConformingMesh { points, triangles, groups: Vec::new(), flaw_edges: Vec::new() };

    // Orientation: flip an all-clockwise mesh.
    let areas: Vec<f64> = (0..mesh.triangles.len()).map(|e| mesh.area(e)).collect();
    if areas.iter().any(|&a| a < 0.0) && !areas.iter().any(|&a| a > 0.0) {
        for t in &mut mesh.triangles {
            t.swap(1, 2);
        }
    }

    // Edge groups: physical groups of dimension 1, in tag order, merged by
    // name. Their faults are reported only once the triangles have passed
    // `check`: a fault of the triangles (say a duplicate) can make a sound
    // line look wrong.
    let physical_curves: BTreeSet<i32> = curves
        .iter()
        .flat_map(|c| c.physical_tags.iter().copied())
        .chain(names.keys().filter(|&&(dim, _)| dim == 1).map(|&(_, tag)| tag))
        .collect();
    let mut named: Vec<(String, Vec<i32>)> = Vec::new();
    for tag in physical_curves {
        let name = names.get(&(1, tag)).cloned().unwrap_or_else(|| format!("physical{tag}"));
        match named.iter_mut().find(|(n, _)| *n == name) {
            Some((_, tags)) => tags.push(tag),
            None => named.push((name, vec![tag])),
        }
    }
    let groups: Vec<(String, HashSet<i32>)> = named
        .into_iter()
        .map(|(name, tags)| {
            let entities =
                curves.iter().filter(|c| c.physical_tags.iter().any(|t| tags.contains(t))).map(|c| c.tag).collect();
            (name, entities)
        })
        .collect();
    let grouped = edge_groups(&mut mesh, &groups, blocks, &compact, &read_err);
    slivers(&mesh, &element_tags, &used, &read_err)?;
    mesh.check().map_err(|e| restate_in_gmsh_tags(e, &mesh, &element_tags, &used, &read_err))?;
    grouped?;
    Ok(mesh)
}

/// The smallest ratio of a triangle's area to its longest edge squared: a
/// smallest angle of about 1e-10 degrees. [`ConformingMesh::check`] compares
/// areas with the mean area only, so a mesh of nothing but slivers (a
/// garbled file) would pass it, and give masses and a stable time step of 0.
pub const MIN_AREA_RATIO: f64 = 1e-12;

/// Refuse the first triangle flatter than [`MIN_AREA_RATIO`].
fn slivers(
    mesh: &ConformingMesh,
    element_tags: &[u64],
    used: &[(u64, [f64; 3])],
    read_err: &impl Fn(String) -> MeshError,
) -> Result<(), MeshError> {
    for (e, t) in mesh.triangles.iter().enumerate() {
        let p = t.map(|v| mesh.points[v as usize]);
        let longest = (0..3)
            .map(|k| (p[k][0] - p[(k + 1) % 3][0]).powi(2) + (p[k][1] - p[(k + 1) % 3][1]).powi(2))
            .fold(0.0, f64::max);
        let area = mesh.area(e);
        if area.abs() <= MIN_AREA_RATIO * longest {
            let nodes = t.map(|v| used[v as usize].0);
            return Err(read_err(format!(
                "triangle element {} (nodes {} {} {}) is degenerate (area {area:e} m^2, below {MIN_AREA_RATIO:e} of \
                 its longest edge squared, {longest:e} m^2): its nodes coincide or (nearly) lie on one line",
                element_tags[e], nodes[0], nodes[1], nodes[2]
            )));
        }
    }
    Ok(())
}

/// A finding of [`ConformingMesh::check`] on a mesh read from gmsh, restated
/// with the gmsh element and node tags (the compact indices mean nothing to
/// whoever wrote the file), as a read error naming the file.
fn restate_in_gmsh_tags(
    e: MeshError,
    mesh: &ConformingMesh,
    element_tags: &[u64],
    used: &[(u64, [f64; 3])],
    read_err: &impl Fn(String) -> MeshError,
) -> MeshError {
    let element = |i: usize| {
        let nodes = mesh.triangles[i].map(|v| used[v as usize].0);
        format!("triangle element {} (nodes {} {} {})", element_tags[i], nodes[0], nodes[1], nodes[2])
    };
    read_err(match e {
        MeshError::Degenerate { element: i, area } => {
            format!("{} is degenerate (area {area:e} m^2): its nodes coincide or lie on one line", element(i))
        }
        MeshError::Inverted { element: i, area } => format!(
            "{} is inverted: its nodes run clockwise (signed area {area:e} m^2) while other triangles run \
             counter-clockwise; all triangles of a mesh must have one orientation",
            element(i)
        ),
        MeshError::Duplicate { element: i, other } => {
            format!("{} duplicates {} (the same three nodes)", element(i), element(other))
        }
        MeshError::NonManifoldEdge { a, b, triangles } => format!(
            "the edge between nodes {} and {} is shared by {triangles} triangles; a mesh of a 2D body shares an \
             edge between at most two",
            used[a].0, used[b].0
        ),
        other => other.to_string(),
    })
}

/// Fill `mesh.groups` and `mesh.flaw_edges` from the line elements of the
/// physical curves `groups` (name, curve entity tags); `compact` maps gmsh
/// node tags to mesh nodes.
fn edge_groups(
    mesh: &mut ConformingMesh,
    groups: &[(String, HashSet<i32>)],
    blocks: &[mshio::ElementBlock<u64, i32>],
    compact: &HashMap<u64, u32>,
    read_err: &impl Fn(String) -> MeshError,
) -> Result<(), MeshError> {
    let lines_of = |entities: &HashSet<i32>| {
        blocks.iter().filter(move |b| b.entity_dim == 1 && entities.contains(&b.entity_tag)).collect::<Vec<_>>()
    };
    // How many triangles hold each edge that some line lies on.
    let mut holders: HashMap<[u32; 2], usize> = HashMap::new();
    for (_, entities) in groups {
        for block in lines_of(entities) {
            for element in block.elements.iter().filter(|e| e.nodes.len() == 2) {
                if let (Some(&a), Some(&b)) = (compact.get(&element.nodes[0]), compact.get(&element.nodes[1])) {
                    holders.insert(edge_key(a, b), 0);
                }
            }
        }
    }
    for t in &mesh.triangles {
        for k in 0..3 {
            if let Some(n) = holders.get_mut(&edge_key(t[k], t[(k + 1) % 3])) {
                *n += 1;
            }
        }
    }

    let mut flaw_seen: HashSet<[u32; 2]> = HashSet::new();
    let mut flaw_index = 0u32;
    for (name, entities) in groups {
        let is_flaw = name.starts_with("flaw");
        let mut edges = Vec::new();
        let mut seen: HashSet<[u32; 2]> = HashSet::new();
        let mut lines = 0usize;
        for block in lines_of(entities) {
            if let Some(first) = block.elements.first()
                && block.element_type != ElementType::Lin2
            {
                return Err(read_err(format!(
                    "physical group `{name}`: only 2-node lines (gmsh element type 1) are supported, but element \
                     {} of curve {} has gmsh element type {}",
                    first.element_tag,
                    block.entity_tag,
                    type_name(block.element_type)
                )));
            }
            for element in &block.elements {
                lines += 1;
                let [ta, tb] = [element.nodes[0], element.nodes[1]];
                let stray = || {
                    read_err(format!(
                        "physical group `{name}`: line element {} (nodes {ta}-{tb}) is not an edge of any triangle",
                        element.element_tag
                    ))
                };
                let (Some(&a), Some(&b)) = (compact.get(&ta), compact.get(&tb)) else {
                    return Err(stray());
                };
                let key = edge_key(a, b);
                match holders.get(&key).copied().unwrap_or(0) {
                    1 => {
                        if seen.insert(key) {
                            edges.push([a, b]);
                        }
                    }
                    2 if is_flaw => {
                        if flaw_seen.insert(key) {
                            mesh.flaw_edges.push(([a, b], flaw_index));
                        }
                    }
                    2 => {
                        return Err(read_err(format!(
                            "physical group `{name}`: line element {} (nodes {ta}-{tb}) lies inside the mesh \
                             (shared by two triangles); only groups named `flaw...` may hold interior edges",
                            element.element_tag
                        )));
                    }
                    0 => return Err(stray()),
                    n => {
                        return Err(read_err(format!(
                            "physical group `{name}`: line element {} (nodes {ta}-{tb}) is an edge of {n} triangles",
                            element.element_tag
                        )));
                    }
                }
            }
        }
        if lines == 0 {
            return Err(read_err(format!("physical group `{name}` has no line elements")));
        }
        if is_flaw {
            flaw_index += 1;
        }
        if !edges.is_empty() {
            mesh.groups.push(EdgeGroup { name: name.clone(), edges });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = "test.msh";

    /// Unit square, nodes 1 (0,0), 2 (1,0), 3 (1,1), 4 (0,1), split along
    /// 1-3 into two counter-clockwise triangles; physical curves bottom (1),
    /// right (2), top (3), left (4) and physical surface rock (5).
    const SQUARE: &str = include_str!("../../tests/data/square.msh");

    fn parse_str(s: &str) -> Result<ConformingMesh, MeshError> {
        parse(s.as_bytes(), Path::new(FILE))
    }

    /// `SQUARE` with `from` replaced by `to` (which must occur).
    fn variant(from: &str, to: &str) -> String {
        assert!(SQUARE.contains(from), "`{from}` not in the test file");
        SQUARE.replacen(from, to, 1)
    }

    fn read_reason(r: Result<ConformingMesh, MeshError>) -> String {
        match r {
            Err(MeshError::Read { file, reason }) => {
                assert_eq!(file, Path::new(FILE));
                reason
            }
            other => panic!("expected a read error, got {other:?}"),
        }
    }

    fn group_names(m: &ConformingMesh) -> Vec<&str> {
        m.groups.iter().map(|g| g.name.as_str()).collect()
    }

    /// Written by gmsh 4.15 (`gmsh.model.geo`, `Mesh.MshFileVersion = 4.1`):
    /// the unit square with a slit from (0.3, 0.5) to (0.7, 0.5) embedded in
    /// the surface as the physical curve "flaw_slit"; nodes in one block per
    /// entity, trailing blanks on the lines as gmsh writes them.
    const GMSH_SLIT: &str = r#"$MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
6
1 1 "bottom"
1 2 "right"
1 3 "top"
1 4 "left"
1 5 "flaw_slit"
2 6 "rock"
$EndPhysicalNames
$Entities
6 5 1 0
1 0 0 0 0 
2 1 0 0 0 
3 1 1 0 0 
4 0 1 0 0 
5 0.3 0.5 0 0 
6 0.7 0.5 0 0 
1 0 0 0 1 0 0 1 1 2 1 -2 
2 1 0 0 1 1 0 1 2 2 2 -3 
3 0 1 0 1 1 0 1 3 2 3 -4 
4 0 0 0 0 1 0 1 4 2 4 -1 
5 0.3 0.5 0 0.7 0.5 0 1 5 2 5 -6 
1 0 0 0 1 1 0 1 6 5 1 2 3 4 10 
$EndEntities
$Nodes
12 16 1 16
0 1 0 1
1
0 0 0
0 2 0 1
2
1 0 0
0 3 0 1
3
1 1 0
0 4 0 1
4
0 1 0
0 5 0 1
5
0.3 0.5 0
0 6 0 1
6
0.7 0.5 0
1 1 0 1
7
0.4999999999986942 0 0
1 2 0 1
8
1 0.4999999999986942 0
1 3 0 1
9
0.500000000002059 1 0
1 4 0 1
10
0 0.500000000002059 0
1 5 0 0
2 1 0 6
11
12
13
14
15
16
0.2571428571434454 0.7587557603690493 0
0.5084202540187009 0.7095561425200498 0
0.4999999999997387 0.2856073619631902 0
0.7540481542738229 0.7553722924258777 0
0.2457055214721687 0.2448063102544572 0
0.7542944785273835 0.2448063102539765 0
$EndNodes
$Elements
6 31 1 31
1 1 1 2
1 1 7 
2 7 2 
1 2 1 2
3 2 8 
4 8 3 
1 3 1 2
5 3 9 
6 9 4 
1 4 1 2
7 4 10 
8 10 1 
1 5 1 1
9 5 6 
2 1 2 22
10 10 1 15 
11 2 8 16 
12 8 3 14 
13 5 6 12 
14 4 10 11 
15 6 5 13 
16 10 5 11 
17 6 8 14 
18 5 10 15 
19 8 6 16 
20 9 4 11 
21 3 9 14 
22 7 2 16 
23 1 7 15 
24 13 5 15 
25 6 13 16 
26 12 6 14 
27 11 5 12 
28 9 12 14 
29 13 7 16 
30 7 13 15 
31 9 11 12 
$EndElements
"#;

    #[test]
    fn gmsh_output_with_an_embedded_slit() {
        let m = parse_str(GMSH_SLIT).unwrap();
        assert_eq!((m.points.len(), m.triangles.len()), (16, 22));
        assert_eq!(group_names(&m), ["bottom", "right", "top", "left"]);
        assert!(m.groups.iter().all(|g| g.edges.len() == 2));
        assert_eq!(m.flaw_edges.len(), 1);
        let ([a, b], flaw) = m.flaw_edges[0];
        assert_eq!((m.points[a as usize], m.points[b as usize], flaw), ([0.3, 0.5], [0.7, 0.5], 0));
        assert!((m.stats().area - 1.0).abs() < 1e-12);
    }

    #[test]
    fn square_parses() {
        let m = parse_str(SQUARE).unwrap();
        assert_eq!(m.points, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(group_names(&m), ["bottom", "right", "top", "left"]);
        assert_eq!(m.group("bottom").unwrap().edges, vec![[0, 1]]);
        assert_eq!(m.group("left").unwrap().edges, vec![[3, 0]]);
        assert!(m.groups.iter().all(|g| g.edges.len() == 1));
        assert!(m.flaw_edges.is_empty());
        assert!((m.stats().area - 1.0).abs() < 1e-12);
    }

    #[test]
    fn nodes_are_compacted_in_order_of_first_use() {
        // Sparse tags, an unused node, and triangles that start at node 30.
        let s = SQUARE
            .replace("1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n", "1 5 10 50\n2 1 0 5\n10\n20\n30\n40\n50\n")
            .replace("0 1 0\n$EndNodes", "0 1 0\n7 7 0\n$EndNodes")
            .replace("1 1 2\n", "1 10 20\n")
            .replace("2 2 3\n", "2 20 30\n")
            .replace("3 3 4\n", "3 30 40\n")
            .replace("4 4 1\n", "4 40 10\n")
            .replace("5 1 2 3\n6 1 3 4\n", "5 30 10 20\n6 10 30 40\n");
        let m = parse_str(&s).unwrap();
        assert_eq!(m.points, vec![[1.0, 1.0], [0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
        assert_eq!(m.triangles, vec![[0, 1, 2], [1, 0, 3]]);
        assert_eq!(m.group("bottom").unwrap().edges, vec![[1, 2]]);
    }

    #[test]
    fn contiguous_tags_in_any_order_are_honoured() {
        // mshio drops contiguous node tags; they are listed here as 3 1 4 2.
        let s = variant("1\n2\n3\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n", "3\n1\n4\n2\n1 1 0\n0 0 0\n0 1 0\n1 0 0\n");
        assert_eq!(parse_str(&s).unwrap(), parse_str(SQUARE).unwrap());
    }

    #[test]
    fn binary_file_reads_like_ascii() {
        assert_eq!(parse(&binary_square(), Path::new(FILE)).unwrap(), parse_str(SQUARE).unwrap());
    }

    #[test]
    fn clockwise_mesh_is_flipped() {
        let s = variant("5 1 2 3\n6 1 3 4\n", "5 1 3 2\n6 1 4 3\n");
        let m = parse_str(&s).unwrap();
        // Nodes in order of first use (tags 1 3 2 4), triangles [a, c, b].
        assert_eq!(m.points, vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]);
        assert_eq!(m.triangles, vec![[0, 2, 1], [0, 1, 3]]);
        assert!((0..2).all(|e| m.area(e) > 0.0));
        assert_eq!(group_names(&m), ["bottom", "right", "top", "left"]);
    }

    #[test]
    fn mixed_orientation_is_inverted() {
        let s = variant("6 1 3 4\n", "6 1 4 3\n");
        let reason = read_reason(parse_str(&s));
        assert!(reason.starts_with("triangle element 6 (nodes 1 4 3) is inverted"), "{reason}");
        assert!(reason.contains("signed area -5e-1 m^2"), "{reason}");
    }

    #[test]
    fn duplicate_triangle_is_refused() {
        let s = variant("2 1 2 2\n5 1 2 3\n6 1 3 4\n", "2 1 2 3\n5 1 2 3\n6 1 3 4\n7 2 3 1\n")
            .replace("5 6 1 6", "5 7 1 7");
        let reason = read_reason(parse_str(&s));
        assert_eq!(
            reason,
            "triangle element 7 (nodes 2 3 1) duplicates triangle element 5 (nodes 1 2 3) (the same three nodes)"
        );
    }

    #[test]
    fn edge_of_three_triangles_is_refused() {
        // Node 5 at (2, -1) and triangle 7 on edge 1-3, which triangles 5
        // and 6 share already.
        let s = variant("1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n", "1 5 1 5\n2 1 0 5\n1\n2\n3\n4\n5\n")
            .replacen("0 1 0\n$EndNodes", "0 1 0\n2 -1 0\n$EndNodes", 1)
            .replacen("5 6 1 6", "5 7 1 7", 1)
            .replacen("2 1 2 2\n5 1 2 3\n6 1 3 4\n", "2 1 2 3\n5 1 2 3\n6 1 3 4\n7 1 5 3\n", 1);
        let reason = read_reason(parse_str(&s));
        assert_eq!(
            reason,
            "the edge between nodes 1 and 3 is shared by 3 triangles; a mesh of a 2D body shares an edge between \
             at most two"
        );
    }

    #[test]
    fn degenerate_triangle_is_refused() {
        // Node 4 moved onto the diagonal 1-3: triangle 1 3 4 has no area.
        let s = variant("1 1 0\n0 1 0\n", "1 1 0\n0.5 0.5 0\n");
        let reason = read_reason(parse_str(&s));
        assert!(reason.starts_with("triangle element 6 (nodes 1 3 4) is degenerate (area 0e0 m^2, "), "{reason}");
    }

    #[test]
    fn truncated_file_is_a_read_error() {
        let cut = SQUARE.find("5 1 2 3").unwrap();
        let reason = read_reason(parse_str(&SQUARE[..cut]));
        assert!(reason.contains("malformed MSH file"), "{reason}");
        assert!(reason.contains("element"), "{reason}");
    }

    #[test]
    fn no_prefix_of_a_file_panics() {
        // Every truncation of the ASCII and the binary file is a clean error.
        for bytes in [SQUARE.as_bytes().to_vec(), binary_square()] {
            for n in 0..bytes.len() - 1 {
                if let Ok(m) = parse(&bytes[..n], Path::new(FILE)) {
                    // Only a cut in the trailing newline of `$EndElements` may parse.
                    assert_eq!(m.triangles.len(), 2, "prefix of {n} bytes");
                }
            }
        }
    }

    #[test]
    fn garbage_is_a_read_error() {
        read_reason(parse(b"", Path::new(FILE)));
        read_reason(parse(b"\x00\xff garbage", Path::new(FILE)));
        read_reason(parse_str(&variant("4.1 0 8", "4.1 0 99999999999999999999999999")));
        read_reason(parse_str(&variant("4.1 0 8", "4.1 1 3")));
        read_reason(parse_str(&variant("1 4 1 4\n", "1 4 1 x\n")));
    }

    #[test]
    fn empty_node_section_is_a_read_error() {
        // An empty `$Nodes` with min tag 1 made mshio compute `0 - 1` in u64
        // (a panic with overflow checks, caught but printed): now refused
        // before mshio sees it. The same for `$Elements`.
        let s = variant("1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n", "0 0 1 1\n");
        let reason = read_reason(parse_str(&s));
        assert_eq!(reason, "the `$Nodes` section (line 25) announces 0 nodes: leave the section out, or give a mesh");
        let s = variant("5 6 1 6\n", "0 0 1 1\n");
        let reason = read_reason(parse_str(&s));
        assert!(reason.starts_with("the `$Elements` section (line 37) announces 0 elements"), "{reason}");
    }

    #[test]
    fn other_versions_are_named() {
        let reason = read_reason(parse_str(&variant("4.1 0 8", "2.2 0 8")));
        assert!(reason.contains("version 2.2"), "{reason}");
        let reason = read_reason(parse_str(&variant("4.1 0 8", "4 0 8")));
        assert!(reason.contains("version 4 "), "{reason}");
    }

    #[test]
    fn interior_flaw_line_goes_to_flaw_edges() {
        // Curve 5 along the diagonal 1-3, in physical group 6 "flaw0".
        let s = variant("4 4 1 0\n", "4 5 1 0\n")
            .replace("1 0 0 0 1 1 0 1 5 4", "5 0 0 0 1 1 0 1 6 2 1 -3\n1 0 0 0 1 1 0 1 5 4")
            .replace("2 5 \"rock\"\n", "2 5 \"rock\"\n1 6 \"flaw0\"\n")
            .replace("5\n1 1 \"bottom\"", "6\n1 1 \"bottom\"")
            .replace("5 6 1 6\n", "6 7 1 7\n")
            .replace("$EndElements", "1 5 1 1\n7 3 1\n$EndElements");
        let m = parse_str(&s).unwrap();
        assert_eq!(m.flaw_edges, vec![([2, 0], 0)]);
        assert_eq!(group_names(&m), ["bottom", "right", "top", "left"]);
    }

    #[test]
    fn flaw_groups_keep_their_boundary_edges_and_are_numbered() {
        // Curve 5 (diagonal) in "flaw_a" (6); the bottom curve is also in
        // "flaw_b" (7): a boundary edge, so "flaw_b" stays a group.
        let s = variant("4 4 1 0\n", "4 5 1 0\n")
            .replace("1 0 0 0 1 0 0 1 1 2 1 -2", "1 0 0 0 1 0 0 2 1 7 2 1 -2")
            .replace("1 0 0 0 1 1 0 1 5 4", "5 0 0 0 1 1 0 1 6 2 1 -3\n1 0 0 0 1 1 0 1 5 4")
            .replace("2 5 \"rock\"\n", "2 5 \"rock\"\n1 6 \"flaw_a\"\n1 7 \"flaw_b\"\n")
            .replace("5\n1 1 \"bottom\"", "7\n1 1 \"bottom\"")
            .replace("5 6 1 6\n", "6 7 1 7\n")
            .replace("$EndElements", "1 5 1 1\n7 3 1\n$EndElements");
        let m = parse_str(&s).unwrap();
        assert_eq!(m.flaw_edges, vec![([2, 0], 0)]);
        assert_eq!(group_names(&m), ["bottom", "right", "top", "left", "flaw_b"]);
        assert_eq!(m.group("flaw_b").unwrap().edges, vec![[0, 1]]);
    }

    #[test]
    fn interior_line_outside_a_flaw_group_is_refused() {
        let s = variant("4 4 1 0\n", "4 5 1 0\n")
            .replace("1 0 0 0 1 1 0 1 5 4", "5 0 0 0 1 1 0 1 6 2 1 -3\n1 0 0 0 1 1 0 1 5 4")
            .replace("2 5 \"rock\"\n", "2 5 \"rock\"\n1 6 \"joint\"\n")
            .replace("5\n1 1 \"bottom\"", "6\n1 1 \"bottom\"")
            .replace("5 6 1 6\n", "6 7 1 7\n")
            .replace("$EndElements", "1 5 1 1\n7 3 1\n$EndElements");
        let reason = read_reason(parse_str(&s));
        assert!(reason.contains("`joint`") && reason.contains("element 7"), "{reason}");
    }

    #[test]
    fn quads_are_refused() {
        let s = variant("2 1 2 2\n5 1 2 3\n6 1 3 4\n", "2 1 3 1\n5 1 2 3 4\n").replace("5 6 1 6", "5 5 1 5");
        let reason = read_reason(parse_str(&s));
        assert!(reason.contains("only 3-node triangles"), "{reason}");
        assert!(reason.contains("element 5") && reason.contains("type 3"), "{reason}");
    }

    #[test]
    fn second_order_triangles_are_refused() {
        // Extra nodes 5 (mid 1-2) .. 7 (mid 3-1): one 6-node triangle.
        let s = variant(
            "1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n",
            "1 7 1 7\n2 1 0 7\n1\n2\n3\n4\n5\n6\n7\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0 0\n1 0.5 0\n0.5 0.5 0\n",
        )
        .replace("2 1 2 2\n5 1 2 3\n6 1 3 4\n", "2 1 9 1\n5 1 2 3 5 6 7\n")
        .replace("5 6 1 6", "5 5 1 5");
        let reason = read_reason(parse_str(&s));
        assert!(reason.contains("only 3-node triangles") && reason.contains("type 9"), "{reason}");
    }

    #[test]
    fn without_physical_groups_all_triangles_are_taken() {
        let s = variant(
            "$PhysicalNames\n5\n1 1 \"bottom\"\n1 2 \"right\"\n1 3 \"top\"\n1 4 \"left\"\n2 5 \"rock\"\n$EndPhysicalNames\n",
            "",
        )
        .replace(" 1 1 2 1 -2", " 0 2 1 -2")
        .replace(" 1 2 2 2 -3", " 0 2 2 -3")
        .replace(" 1 3 2 3 -4", " 0 2 3 -4")
        .replace(" 1 4 2 4 -1", " 0 2 4 -1")
        .replace(" 1 5 4 1 2 3 4", " 0 4 1 2 3 4");
        let m = parse_str(&s).unwrap();
        assert_eq!(m.triangles.len(), 2);
        assert!(m.groups.is_empty());
    }

    #[test]
    fn only_physical_surfaces_are_taken() {
        // A second surface 2, in no physical group, with a stray triangle.
        let s = variant("4 4 1 0\n", "4 4 2 0\n")
            .replace("$EndEntities", "2 5 5 0 6 6 0 0 0\n$EndEntities")
            .replace(
                "1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n",
                "2 7 1 7\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 2 0 3\n5\n6\n7\n5 5 0\n6 5 0\n6 6 0\n",
            )
            .replace("5 6 1 6\n", "6 7 1 7\n")
            .replace("$EndElements", "2 2 2 1\n7 5 6 7\n$EndElements");
        let m = parse_str(&s).unwrap();
        assert_eq!(m.triangles.len(), 2);
        assert_eq!(m.points.len(), 4);
    }

    #[test]
    fn unnamed_physical_curve_is_named_by_its_tag() {
        let s = variant("1 3 \"top\"\n", "").replace("5\n1 1 \"bottom\"", "4\n1 1 \"bottom\"");
        let m = parse_str(&s).unwrap();
        assert_eq!(group_names(&m), ["bottom", "right", "physical3", "left"]);
    }

    #[test]
    fn named_physical_curve_without_lines_is_refused() {
        let s = variant("2 5 \"rock\"\n", "2 5 \"rock\"\n1 9 \"notch\"\n")
            .replace("5\n1 1 \"bottom\"", "6\n1 1 \"bottom\"");
        let reason = read_reason(parse_str(&s));
        assert!(reason.contains("physical group `notch` has no line elements"), "{reason}");
    }

    #[test]
    fn line_off_the_triangles_is_stray() {
        // The bottom line now ends at node 5, which no triangle uses.
        let s = variant(
            "1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n",
            "1 5 1 5\n2 1 0 5\n1\n2\n3\n4\n5\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n",
        )
        .replace("1 1 2\n", "1 1 5\n");
        let reason = read_reason(parse_str(&s));
        assert_eq!(reason, "physical group `bottom`: line element 1 (nodes 1-5) is not an edge of any triangle");
        // Both nodes used, but 2-4 is no edge of a triangle.
        let reason = read_reason(parse_str(&variant("1 1 2\n", "1 2 4\n")));
        assert_eq!(reason, "physical group `bottom`: line element 1 (nodes 2-4) is not an edge of any triangle");
    }

    #[test]
    fn non_planar_mesh_is_refused() {
        let s = variant("1 1 0\n0 1 0\n", "1 1 0\n0 1 0.25\n");
        let reason = read_reason(parse_str(&s));
        assert!(reason.contains("not planar") && reason.contains("node 4"), "{reason}");
        // A flat mesh at another height is fine.
        let s = variant("0 0 0\n1 0 0\n1 1 0\n0 1 0\n", "0 0 2.5\n1 0 2.5\n1 1 2.5\n0 1 2.5\n");
        assert_eq!(parse_str(&s).unwrap().points.len(), 4);
    }

    #[test]
    fn no_triangles_is_empty() {
        let s = variant("2 1 2 2\n5 1 2 3\n6 1 3 4\n", "").replace("5 6 1 6", "4 4 1 4");
        let reason = read_reason(parse_str(&s));
        assert!(reason.starts_with("the mesh has no triangles"), "{reason}");
    }

    #[test]
    fn missing_file_is_a_read_error() {
        let path = Path::new("/nonexistent/dir/mesh.msh");
        match read(path) {
            Err(MeshError::Read { file, .. }) => assert_eq!(file, path),
            other => panic!("expected a read error, got {other:?}"),
        }
    }

    /// `SQUARE` in the binary encoding (little-endian, 8-byte size_t).
    fn binary_square() -> Vec<u8> {
        fn st(v: &mut Vec<u8>, xs: &[u64]) {
            xs.iter().for_each(|x| v.extend_from_slice(&x.to_le_bytes()));
        }
        fn int(v: &mut Vec<u8>, xs: &[i32]) {
            xs.iter().for_each(|x| v.extend_from_slice(&x.to_le_bytes()));
        }
        fn f(v: &mut Vec<u8>, xs: &[f64]) {
            xs.iter().for_each(|x| v.extend_from_slice(&x.to_le_bytes()));
        }
        let mut v = b"$MeshFormat\n4.1 1 8\n".to_vec();
        int(&mut v, &[1]);
        v.extend_from_slice(b"\n$EndMeshFormat\n");
        let names = SQUARE.find("$PhysicalNames").unwrap();
        let entities = SQUARE.find("$Entities").unwrap();
        v.extend_from_slice(&SQUARE.as_bytes()[names..entities]);
        v.extend_from_slice(b"$Entities\n");
        st(&mut v, &[4, 4, 1, 0]);
        let corners = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        for (i, p) in corners.iter().enumerate() {
            int(&mut v, &[i as i32 + 1]);
            f(&mut v, &[p[0], p[1], 0.0]);
            st(&mut v, &[0]);
        }
        for i in 0..4 {
            let (a, b) = (corners[i], corners[(i + 1) % 4]);
            int(&mut v, &[i as i32 + 1]);
            f(&mut v, &[a[0].min(b[0]), a[1].min(b[1]), 0.0, a[0].max(b[0]), a[1].max(b[1]), 0.0]);
            st(&mut v, &[1]);
            int(&mut v, &[i as i32 + 1]);
            st(&mut v, &[2]);
            int(&mut v, &[i as i32 + 1, -((i as i32 + 1) % 4 + 1)]);
        }
        int(&mut v, &[1]);
        f(&mut v, &[0.0, 0.0, 0.0, 1.0, 1.0, 0.0]);
        st(&mut v, &[1]);
        int(&mut v, &[5]);
        st(&mut v, &[4]);
        int(&mut v, &[1, 2, 3, 4]);
        v.extend_from_slice(b"\n$EndEntities\n$Nodes\n");
        st(&mut v, &[1, 4, 1, 4]);
        int(&mut v, &[2, 1, 0]);
        st(&mut v, &[4, 1, 2, 3, 4]);
        for p in corners {
            f(&mut v, &[p[0], p[1], 0.0]);
        }
        v.extend_from_slice(b"\n$EndNodes\n$Elements\n");
        st(&mut v, &[5, 6, 1, 6]);
        for i in 0..4u64 {
            int(&mut v, &[1, i as i32 + 1, 1]);
            st(&mut v, &[1, i + 1, i + 1, (i + 1) % 4 + 1]);
        }
        int(&mut v, &[2, 1, 2]);
        st(&mut v, &[2, 5, 1, 2, 3, 6, 1, 3, 4]);
        v.extend_from_slice(b"\n$EndElements\n");
        v
    }
}
