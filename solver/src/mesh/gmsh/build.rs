//! The [`ConformingMesh`] built from the parsed sections: the triangles of
//! the surfaces taken, their nodes compacted in order of first use, the
//! planarity and size checks, the orientation, and the findings of
//! [`ConformingMesh::check`] restated in gmsh tags. The edge groups are
//! filled by [`super::groups`].

use std::collections::{BTreeSet, HashMap, HashSet};
use std::path::Path;

use mshio::ElementType;

use super::groups::edge_groups;
use super::limits::{MAX_COORDINATE, MAX_TRIANGLES, MESH_SPAN};
use super::mshio_parser::{Msh, type_name};
use crate::error::MeshError;
use crate::mesh::ConformingMesh;

pub(super) fn build(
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
