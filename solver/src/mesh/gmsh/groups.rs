//! The edge groups and flaw edges of a mesh read from gmsh: the 2-node
//! lines of the physical curves, as boundary groups or, for groups named
//! `flaw...`, as interior flaw edges.

use std::collections::{HashMap, HashSet};

use mshio::ElementType;

use super::mshio_parser::type_name;
use crate::error::MeshError;
use crate::mesh::{ConformingMesh, EdgeGroup, edge_key};

/// Fill `mesh.groups` and `mesh.flaw_edges` from the line elements of the
/// physical curves `groups` (name, curve entity tags); `compact` maps gmsh
/// node tags to mesh nodes.
pub(super) fn edge_groups(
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
