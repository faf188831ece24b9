//! The limits of what the gmsh reader takes: file size, entry counts,
//! triangles, coordinates and the span of the mesh.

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
