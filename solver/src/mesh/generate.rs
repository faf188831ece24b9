//! The built-in mesher: the rectangular specimen with its flaws, by
//! constrained Delaunay triangulation and Ruppert-style refinement
//! (`spade`), plus a structured grid for tests and benchmarks.
//!
//! Boundary and flaw outlines are first split into segments of about the
//! target size h and inserted as constraint edges; refinement then bounds
//! each triangle's area by `sqrt(3)/4 h^2` (an equilateral triangle of side
//! h) and aims for the minimum inner angle asked for. A slit flaw stays a
//! chain of interior constraint edges (listed in
//! [`ConformingMesh::flaw_edges`]); the inside of a slot flaw is removed and
//! its faces form the edge group `flaw<i>`. The outer edges are the groups
//! `bottom` (y = 0), `right` (x = width), `top` (y = height), `left` (x = 0).
//! The result is deterministic: the same specimen gives the same mesh.

use std::collections::HashMap;

use spade::{AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation};

use super::{ConformingMesh, EdgeGroup, edge_key};
use crate::error::MeshError;
use crate::geometry::{point_in_polygon, point_segment_distance, signed_area};
use crate::scene::Specimen;

/// Mesh the specimen.
pub fn specimen(s: &Specimen) -> Result<ConformingMesh, MeshError> {
    let (w, ht, h) = (s.width, s.height, s.element_size);
    let mut cdt: ConstrainedDelaunayTriangulation<Point2<f64>> = ConstrainedDelaunayTriangulation::new();
    let add_chain = |cdt: &mut ConstrainedDelaunayTriangulation<Point2<f64>>,
                     pts: &[[f64; 2]],
                     closed: bool|
     -> Result<(), MeshError> {
        let n = pts.len();
        let segs = if closed { n } else { n - 1 };
        let mut prev = None;
        let mut first = None;
        for i in 0..segs {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            let m = (len / h).ceil().max(1.0) as usize;
            for j in 0..m {
                let t = j as f64 / m as f64;
                let p = Point2::new(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
                let v = cdt.insert(p).map_err(|e| MeshError::Generate(format!("{e:?}")))?;
                if let Some(u) = prev {
                    cdt.add_constraint(u, v);
                }
                if first.is_none() {
                    first = Some(v);
                }
                prev = Some(v);
            }
        }
        let last = if closed {
            first
        } else {
            let b = pts[n - 1];
            Some(cdt.insert(Point2::new(b[0], b[1])).map_err(|e| MeshError::Generate(format!("{e:?}")))?)
        };
        if let (Some(u), Some(v)) = (prev, last) {
            cdt.add_constraint(u, v);
        }
        Ok(())
    };
    add_chain(&mut cdt, &[[0.0, 0.0], [w, 0.0], [w, ht], [0.0, ht]], true)?;
    let outlines: Vec<Vec<[f64; 2]>> = s.flaws.iter().map(|f| f.outline()).collect();
    for o in &outlines {
        add_chain(&mut cdt, o, o.len() > 2)?;
    }
    let max_area = 3f64.sqrt() / 4.0 * h * h;
    let estimate = (w * ht / max_area) as usize;
    let result = cdt.refine(
        RefinementParameters::<f64>::new()
            .with_max_allowed_area(max_area)
            .with_min_required_area(max_area * 1e-4)
            .with_angle_limit(AngleLimit::from_deg(s.min_angle))
            .with_max_additional_vertices(estimate * 8 + 1000),
    );
    if !result.refinement_complete {
        return Err(MeshError::Generate(format!(
            "refinement stopped at its vertex budget ({} vertices); try a smaller geometry.min_angle",
            cdt.num_vertices()
        )));
    }

    // Triangles in Morton (Z-curve) order of their centroids, nodes in
    // order of first use: neighbours in space are neighbours in memory,
    // which keeps the interface and contact loops cache-friendly.
    let mut faces: Vec<(u64, [usize; 3], [[f64; 2]; 3])> = Vec::with_capacity(cdt.num_inner_faces());
    for face in cdt.inner_faces() {
        let vs = face.vertices();
        let p = vs.map(|v| {
            let q = v.position();
            [q.x, q.y]
        });
        let centroid = [(p[0][0] + p[1][0] + p[2][0]) / 3.0, (p[0][1] + p[1][1] + p[2][1]) / 3.0];
        if outlines.iter().any(|o| o.len() > 2 && point_in_polygon(centroid, o)) {
            continue;
        }
        let scale = 65535.0 / w.max(ht);
        let code = morton((centroid[0] * scale) as u32, (centroid[1] * scale) as u32);
        faces.push((code, vs.map(|v| v.fix().index()), p));
    }
    faces.sort_by_key(|f| (f.0, f.1));
    let (points, triangles) = numbered(faces.into_iter().map(|(_, vs, p)| (vs, p)), cdt.num_vertices());
    // The refinement aims for the angle but does not promise it (spade:
    // above about 20.7 degrees Ruppert refinement may not terminate, and
    // features closer than an element size pin some triangles), so check.
    let worst = triangles.iter().map(|t| smallest_angle(t.map(|v| points[v as usize]))).fold(180.0, f64::min);
    if worst < s.min_angle - 1e-9 {
        return Err(MeshError::AngleNotReached { reached: worst, asked: s.min_angle });
    }
    let eps = 1e-9 * w.max(ht);
    let mut mesh = ConformingMesh { points, triangles, groups: Vec::new(), flaw_edges: Vec::new() };
    classify_edges(&mut mesh, eps, &outlines, Some((w, ht)));
    mesh.check()?;
    Ok(mesh)
}

/// Triangles of a triangulation, given in order as their vertices' indices
/// there (below `vertices`) and positions, as a mesh's points and
/// triangles: the points numbered in order of first use, every triangle
/// counter-clockwise.
pub fn numbered(
    faces: impl IntoIterator<Item = ([usize; 3], [[f64; 2]; 3])>,
    vertices: usize,
) -> (Vec<[f64; 2]>, Vec<[u32; 3]>) {
    let mut index = vec![u32::MAX; vertices];
    let (mut points, mut triangles) = (Vec::with_capacity(vertices), Vec::new());
    for (vs, p) in faces {
        let mut t = [0u32; 3];
        for k in 0..3 {
            let vi = vs[k];
            if index[vi] == u32::MAX {
                index[vi] = points.len() as u32;
                points.push(p[k]);
            }
            t[k] = index[vi];
        }
        if signed_area(p[0], p[1], p[2]) < 0.0 {
            t.swap(1, 2);
        }
        triangles.push(t);
    }
    (points, triangles)
}

/// The smallest inner angle of a triangle, degrees.
fn smallest_angle(p: [[f64; 2]; 3]) -> f64 {
    (0..3)
        .map(|k| {
            let (a, b, c) = (p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
            let (u, v) = ([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
            (u[0] * v[1] - u[1] * v[0]).abs().atan2(u[0] * v[0] + u[1] * v[1]).to_degrees()
        })
        .fold(180.0, f64::min)
}

/// `mesh` with its triangles in Morton (Z-curve) order of their centroids
/// on a 65,536-cell grid over its bounding box, and its nodes in order of
/// first use, the order [`specimen`] gives its meshes (neighbours in space
/// are then neighbours in memory, which the interface and contact loops and
/// their parallel ranges depend on). The triangles keep their vertex order;
/// groups and flaw edges follow the new node numbers.
pub fn morton_ordered(mesh: &ConformingMesh) -> ConformingMesh {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &mesh.points {
        for c in 0..2 {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    let scale = 65535.0 / (hi[0] - lo[0]).max(hi[1] - lo[1]).max(f64::MIN_POSITIVE);
    let mut order: Vec<(u64, usize)> = (0..mesh.triangles.len())
        .map(|e| {
            let p = mesh.triangles[e].map(|v| mesh.points[v as usize]);
            let c = |k: usize| ((p[0][k] + p[1][k] + p[2][k]) / 3.0 - lo[k]) * scale;
            (morton(c(0) as u32, c(1) as u32), e)
        })
        .collect();
    order.sort_unstable();
    let mut index = vec![u32::MAX; mesh.points.len()];
    let mut points = Vec::with_capacity(mesh.points.len());
    let triangles = order
        .iter()
        .map(|&(_, e)| {
            mesh.triangles[e].map(|v| {
                if index[v as usize] == u32::MAX {
                    index[v as usize] = points.len() as u32;
                    points.push(mesh.points[v as usize]);
                }
                index[v as usize]
            })
        })
        .collect();
    let renumber = |[a, b]: [u32; 2]| [index[a as usize], index[b as usize]];
    ConformingMesh {
        points,
        triangles,
        groups: mesh
            .groups
            .iter()
            .map(|g| EdgeGroup { name: g.name.clone(), edges: g.edges.iter().map(|&e| renumber(e)).collect() })
            .collect(),
        flaw_edges: mesh.flaw_edges.iter().map(|&(e, f)| (renumber(e), f)).collect(),
    }
}

/// Interleave the bits of two 16-bit coordinates.
fn morton(x: u32, y: u32) -> u64 {
    let spread = |v: u32| {
        let mut v = (v & 0xffff) as u64;
        v = (v | (v << 8)) & 0x00ff_00ff;
        v = (v | (v << 4)) & 0x0f0f_0f0f;
        v = (v | (v << 2)) & 0x3333_3333;
        (v | (v << 1)) & 0x5555_5555
    };
    spread(x) | (spread(y) << 1)
}

/// Sort every edge into the boundary groups and the slit flaw edges, in
/// triangle order (deterministic).
fn classify_edges(mesh: &mut ConformingMesh, eps: f64, outlines: &[Vec<[f64; 2]>], rect: Option<(f64, f64)>) {
    let map = mesh.edge_map();
    let mut groups: Vec<EdgeGroup> = ["bottom", "right", "top", "left"]
        .iter()
        .map(|n| EdgeGroup { name: n.to_string(), edges: Vec::new() })
        .collect();
    for i in 0..outlines.len() {
        if outlines[i].len() > 2 {
            groups.push(EdgeGroup { name: format!("flaw{i}"), edges: Vec::new() });
        }
    }
    let mut done: HashMap<[u32; 2], ()> = HashMap::with_capacity(map.len());
    let on_outline = |p: [f64; 2], o: &[[f64; 2]]| -> bool {
        let n = o.len();
        let segs = if n > 2 { n } else { 1 };
        (0..segs).any(|k| point_segment_distance(p, o[k], o[(k + 1) % n]) < eps)
    };
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let key = edge_key(a, b);
            if done.insert(key, ()).is_some() {
                continue;
            }
            let (pa, pb) = (mesh.points[a as usize], mesh.points[b as usize]);
            let owners = map[&key].len();
            if owners == 1 {
                let name = match rect {
                    Some(_) if pa[1].abs() < eps && pb[1].abs() < eps => Some("bottom".to_string()),
                    Some((w, _)) if (pa[0] - w).abs() < eps && (pb[0] - w).abs() < eps => Some("right".to_string()),
                    Some((_, h)) if (pa[1] - h).abs() < eps && (pb[1] - h).abs() < eps => Some("top".to_string()),
                    Some(_) if pa[0].abs() < eps && pb[0].abs() < eps => Some("left".to_string()),
                    _ => (0..outlines.len())
                        .find(|&i| {
                            outlines[i].len() > 2 && on_outline(pa, &outlines[i]) && on_outline(pb, &outlines[i])
                        })
                        .map(|i| format!("flaw{i}")),
                };
                if let Some(name) = name
                    && let Some(g) = groups.iter_mut().find(|g| g.name == name)
                {
                    g.edges.push([a, b]);
                }
            } else if let Some(i) = (0..outlines.len())
                .find(|&i| outlines[i].len() == 2 && on_outline(pa, &outlines[i]) && on_outline(pb, &outlines[i]))
            {
                mesh.flaw_edges.push(([a, b], i as u32));
            }
        }
    }
    groups.retain(|g| !g.edges.is_empty());
    mesh.groups = groups;
}

/// A structured mesh of `[0, width] x [0, height]`: `nx * ny` cells, each
/// split into two triangles by a diagonal, lower left to upper right in
/// cells with `i + j` even and lower right to upper left in the others (a
/// "union jack" pattern, with no preferred diagonal direction).
/// Groups `bottom`, `right`, `top`, `left`.
pub fn structured(width: f64, height: f64, nx: usize, ny: usize) -> ConformingMesh {
    let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut points = Vec::with_capacity((nx + 1) * (ny + 1));
    for j in 0..=ny {
        for i in 0..=nx {
            points.push([width * i as f64 / nx as f64, height * j as f64 / ny as f64]);
        }
    }
    let mut triangles = Vec::with_capacity(2 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            if (i + j) % 2 == 0 {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            } else {
                triangles.push([id(i, j), id(i + 1, j), id(i, j + 1)]);
                triangles.push([id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
    }
    let groups = vec![
        EdgeGroup { name: "bottom".into(), edges: (0..nx).map(|i| [id(i, 0), id(i + 1, 0)]).collect() },
        EdgeGroup { name: "right".into(), edges: (0..ny).map(|j| [id(nx, j), id(nx, j + 1)]).collect() },
        EdgeGroup { name: "top".into(), edges: (0..nx).map(|i| [id(i + 1, ny), id(i, ny)]).collect() },
        EdgeGroup { name: "left".into(), edges: (0..ny).map(|j| [id(0, j + 1), id(0, j)]).collect() },
    ];
    ConformingMesh { points, triangles, groups, flaw_edges: Vec::new() }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row-by-row mesh reordered: a valid mesh of the same triangles and
    /// groups (as point sets), and one in which runs of 1,000 consecutive
    /// triangles are compact patches: fewer than half as many edges join
    /// two runs as in the row-by-row order (whose runs span whole rows).
    #[test]
    fn morton_order_keeps_the_mesh_and_makes_runs_compact() {
        let rows = structured(1.0, 1.0, 60, 60);
        let z = morton_ordered(&rows);
        z.check().expect("a valid mesh");
        assert_eq!((z.points.len(), z.triangles.len()), (rows.points.len(), rows.triangles.len()));
        let key = |m: &ConformingMesh, t: [u32; 3]| {
            let mut p = t.map(|v| m.points[v as usize].map(f64::to_bits));
            p.sort_unstable();
            p
        };
        let set = |m: &ConformingMesh| {
            let mut v: Vec<_> = m.triangles.iter().map(|&t| key(m, t)).collect();
            v.sort_unstable();
            v
        };
        assert_eq!(set(&z), set(&rows), "the same triangles");
        for (g, h) in z.groups.iter().zip(&rows.groups) {
            let pts = |m: &ConformingMesh, e: &[[u32; 2]]| {
                e.iter().map(|&[a, b]| [m.points[a as usize], m.points[b as usize]]).collect::<Vec<_>>()
            };
            assert_eq!((g.name.as_str(), pts(&z, &g.edges)), (h.name.as_str(), pts(&rows, &h.edges)));
        }
        assert!((0..z.triangles.len()).all(|e| z.area(e) > 0.0), "counter-clockwise as before");
        // Edges between triangles of different runs of 1,000: what the
        // parallel ranges share.
        let cut = |m: &ConformingMesh| {
            m.edge_map().values().filter(|on| on.len() == 2 && on[0].0 / 1000 != on[1].0 / 1000).count()
        };
        let wide = structured(1.0, 1.0, 150, 150);
        let (zc, rc) = (cut(&morton_ordered(&wide)), cut(&wide));
        println!("edges between runs: {zc} in the Morton order, {rc} row by row");
        assert!(zc < rc / 2, "edges between runs: {zc} in the Morton order, {rc} row by row");
    }
}
