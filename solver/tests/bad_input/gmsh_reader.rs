//! The gmsh reader called directly (`fdem::mesh::gmsh::parse` on variants
//! of [`SQUARE`] and on [`SLIT`], `read` on a missing file): what it builds
//! (nodes compacted in order of first use, orientation, edge groups, flaw
//! edges, which surfaces are taken) and what it refuses, with the reason,
//! for the cases that [`mesh_files`](crate::mesh_files) does not read
//! through a scene.

use std::path::Path;

use fdem::error::MeshError;
use fdem::mesh::ConformingMesh;
use fdem::mesh::gmsh::{parse, read};

use crate::{SLIT, SQUARE};

const FILE: &str = "test.msh";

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

#[test]
fn gmsh_output_with_an_embedded_slit() {
    let m = parse_str(SLIT).unwrap();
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
fn duplicate_triangle_is_refused() {
    let s =
        variant("2 1 2 2\n5 1 2 3\n6 1 3 4\n", "2 1 2 3\n5 1 2 3\n6 1 3 4\n7 2 3 1\n").replace("5 6 1 6", "5 7 1 7");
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
fn garbage_is_a_read_error() {
    // (An empty file: `mesh_files::empty_mesh_file`.)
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
    // (Versions 2.2 and 4.0: `mesh_files::msh_version_2`, `msh_version_4_0`.)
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
