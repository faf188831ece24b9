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
//!   [`EdgeGroup`](super::EdgeGroup) named by its `$PhysicalNames` entry, or
//!   `physical<tag>` when it has none, holding the 2-node lines (element
//!   type 1) of its curves as node pairs. Groups come in the order of their
//!   physical tags (groups sharing a name are merged). A physical curve with
//!   no line elements, a line that is not an edge of a taken triangle, or a
//!   line of a group not named `flaw...` that lies inside the mesh (shared by
//!   two triangles), is an error.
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
//!
//! The reader in parts: `header` reads `$MeshFormat` (version and
//! encoding); `scan` finds a section and reads its numbers in the file's
//! encoding; `sections` reads what `mshio` skips or drops (the entry counts,
//! `$PhysicalNames`, the node tags); `mshio_parser` runs `mshio` on the
//! rest; `build` makes the mesh from the parsed sections and `groups` its
//! edge groups and flaw edges; `limits` holds the bounds on what is read.

mod build;
mod groups;
mod header;
mod limits;
mod mshio_parser;
mod scan;
mod sections;

use std::io::Read;
use std::path::Path;

pub use self::build::MIN_AREA_RATIO;
use self::build::build;
use self::header::sniff_header;
pub use self::limits::{MAX_COORDINATE, MAX_ENTRIES, MAX_FILE_BYTES, MAX_TRIANGLES, MESH_SPAN};
use self::mshio_parser::parse_with_mshio;
use self::sections::{node_table, physical_names, precheck_counts};
use super::ConformingMesh;
use crate::error::MeshError;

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
