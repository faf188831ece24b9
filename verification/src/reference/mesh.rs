//! The meshes of the reference problems, and their export for the Python
//! reference scripts.
//!
//! Rectangles (`uniaxial`, `cantilever`), the plate with a slit
//! (`griffith`) and the specimen with a slot (`flaw`: the slot's inside
//! removed, its faces the group `flaw0`, as for the scene's flaws of
//! nonzero width) come from the solver's own mesher,
//! [`fdem::mesh::generate::specimen`]. The Kirsch quarter plate, which that
//! mesher cannot make, is meshed here the same way: its boundary loop
//! (`bottom`, `right`, `top`, `left`, then the quarter-circle `hole` as a
//! polygon) is split into segments of the target size and inserted as
//! constraint edges of a `spade` constrained Delaunay triangulation, which
//! is refined to triangles of area at most `sqrt(3)/4 h^2` with the
//! minimum angle asked for; the triangles inside the hole are dropped.
//! Deterministic: the same problem and h give the same mesh.
//!
//! The export ([`MeshFile`]) is plain JSON: `points` (m), counter-clockwise
//! `triangles`, named boundary `groups` of node pairs (with the two faces
//! of each slit flaw, whose inner nodes [`cracked`] duplicates), and a
//! [`Fingerprint`] that the committed reference data repeat, so that a
//! test notices when the mesh it regenerates is no longer the one the
//! references were computed on.

use std::collections::BTreeMap;

use fdem::geometry::{point_in_polygon, point_segment_distance};
use fdem::mesh::generate::{numbered, specimen};
use fdem::mesh::{ConformingMesh, EdgeGroup, edge_key};
use fdem::scene::{Flaw, Specimen};
use serde::{Deserialize, Serialize};
use spade::{AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation};

use super::problem::{Problem, Shape};

/// The mesh of `problem` at element size `h`.
pub fn mesh(problem: &Problem, h: f64) -> Result<ConformingMesh, String> {
    let rect = |width: f64, height: f64| {
        specimen(&Specimen { width, height, element_size: h, min_angle: problem.min_angle, flaws: vec![] })
            .map_err(|e| format!("{}: {e}", problem.name))
    };
    match problem.shape {
        Shape::Uniaxial { width, height, .. } => rect(width, height),
        Shape::Flaw { width, height, .. } => specimen(&Specimen {
            width,
            height,
            element_size: h,
            min_angle: problem.min_angle,
            flaws: problem.shape.flaw().into_iter().collect(),
        })
        .map_err(|e| format!("{}: {e}", problem.name)),
        Shape::Cantilever { length, depth, .. } => rect(length, depth),
        Shape::Griffith { side, half_length, inclination, .. } => specimen(&Specimen {
            width: side,
            height: side,
            element_size: h,
            min_angle: problem.min_angle,
            flaws: vec![Flaw {
                center: [0.5 * side, 0.5 * side],
                length: 2.0 * half_length,
                angle: (90.0 - inclination).to_radians(),
                width: 0.0,
            }],
        })
        .map_err(|e| format!("{}: {e}", problem.name)),
        Shape::Kirsch { radius, side, hole_size, .. } => {
            let arc = (0.5 * std::f64::consts::PI * radius / (hole_size * h)).ceil().max(2.0) as usize;
            let hole: Vec<[f64; 2]> = (0..=arc)
                .map(|k| {
                    let t = 0.5 * std::f64::consts::PI * (1.0 - k as f64 / arc as f64);
                    [radius * t.cos(), radius * t.sin()]
                })
                .collect();
            // hole[0] = (0, a), hole[arc] = (a, 0).
            let parts = vec![
                Part { name: "bottom", points: vec![[radius, 0.0], [side, 0.0]], size: h },
                Part { name: "right", points: vec![[side, 0.0], [side, side]], size: h },
                Part { name: "top", points: vec![[side, side], [0.0, side]], size: h },
                Part { name: "left", points: vec![[0.0, side], [0.0, radius]], size: h },
                Part { name: "hole", points: hole, size: hole_size * h },
            ];
            polygon(&parts, h, problem.min_angle).map_err(|e| format!("{}: {e}", problem.name))
        }
    }
}

/// One named piece of a closed boundary loop: a polyline whose last point
/// is the next part's first, split into segments of about `size`.
pub struct Part {
    pub name: &'static str,
    pub points: Vec<[f64; 2]>,
    pub size: f64,
}

/// Mesh the inside of the closed loop made of `parts` (counter-clockwise).
pub fn polygon(parts: &[Part], h: f64, min_angle: f64) -> Result<ConformingMesh, String> {
    let mut cdt: ConstrainedDelaunayTriangulation<Point2<f64>> = ConstrainedDelaunayTriangulation::new();
    let mut loop_pts: Vec<[f64; 2]> = Vec::new();
    for part in parts {
        let pts = &part.points;
        for s in 0..pts.len() - 1 {
            let (a, b) = (pts[s], pts[s + 1]);
            let len = (b[0] - a[0]).hypot(b[1] - a[1]);
            let m = (len / part.size).ceil().max(1.0) as usize;
            for j in 0..m {
                let t = j as f64 / m as f64;
                loop_pts.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
            }
        }
    }
    let mut handles = Vec::with_capacity(loop_pts.len());
    for p in &loop_pts {
        handles.push(cdt.insert(Point2::new(p[0], p[1])).map_err(|e| format!("{e:?}"))?);
    }
    for k in 0..handles.len() {
        cdt.add_constraint(handles[k], handles[(k + 1) % handles.len()]);
    }
    let max_area = 3f64.sqrt() / 4.0 * h * h;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &loop_pts {
        for c in 0..2 {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    let estimate = ((hi[0] - lo[0]) * (hi[1] - lo[1]) / max_area) as usize;
    let result = cdt.refine(
        RefinementParameters::<f64>::new()
            .with_max_allowed_area(max_area)
            .with_min_required_area(max_area * 1e-4)
            .with_angle_limit(AngleLimit::from_deg(min_angle))
            .exclude_outer_faces(true)
            .with_max_additional_vertices(estimate * 8 + 1000),
    );
    if !result.refinement_complete {
        return Err(format!("refinement stopped at its vertex budget ({} vertices)", cdt.num_vertices()));
    }
    let inside = cdt.inner_faces().filter_map(|face| {
        let vs = face.vertices();
        let p = vs.map(|v| [v.position().x, v.position().y]);
        let c = [(p[0][0] + p[1][0] + p[2][0]) / 3.0, (p[0][1] + p[1][1] + p[2][1]) / 3.0];
        point_in_polygon(c, &loop_pts).then(|| (vs.map(|v| v.fix().index()), p))
    });
    let (points, triangles) = numbered(inside, cdt.num_vertices());
    let mut mesh = ConformingMesh { points, triangles, groups: Vec::new(), flaw_edges: Vec::new() };
    let eps = 1e-9 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let on = |p: [f64; 2], part: &Part| part.points.windows(2).any(|w| point_segment_distance(p, w[0], w[1]) < eps);
    let map = mesh.edge_map();
    let mut groups: Vec<EdgeGroup> =
        parts.iter().map(|p| EdgeGroup { name: p.name.to_string(), edges: Vec::new() }).collect();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if map[&edge_key(a, b)].len() != 1 {
                continue;
            }
            let (pa, pb) = (mesh.points[a as usize], mesh.points[b as usize]);
            match parts.iter().position(|part| on(pa, part) && on(pb, part)) {
                Some(g) => groups[g].edges.push([a, b]),
                None => return Err(format!("boundary edge ({pa:?}, {pb:?}) lies on no named part")),
            }
        }
    }
    mesh.groups = groups;
    mesh.check().map_err(|e| e.to_string())?;
    Ok(mesh)
}

/// The mesh a finite-element code needs for a mesh with slit flaws: every
/// node inside a flaw (on two of its edges, so not a tip) is duplicated,
/// and the triangles on the left of the flaw's direction (tip 0 to tip 1)
/// take the copy, so that the flaw's two faces can open. The triangle and
/// vertex order is unchanged (element e, vertex k is still the exploded
/// FDEM node `3 e + k`); the copies are appended after the original nodes;
/// the faces become the groups `flaw<i>-right` (original nodes) and
/// `flaw<i>-left` (copies), and no flaw edge is left. A mesh without flaws
/// is returned as it is. Straight flaws only (as the scene's are).
pub fn cracked(mesh: &ConformingMesh) -> ConformingMesh {
    let mut out = mesh.clone();
    if mesh.flaw_edges.is_empty() {
        return out;
    }
    let flaws = mesh.flaw_edges.iter().map(|f| f.1).max().unwrap_or(0) + 1;
    for f in 0..flaws {
        let edges: Vec<[u32; 2]> = mesh.flaw_edges.iter().filter(|e| e.1 == f).map(|e| e.0).collect();
        let mut count: BTreeMap<u32, usize> = BTreeMap::new();
        for e in &edges {
            for &v in e {
                *count.entry(v).or_default() += 1;
            }
        }
        let tips: Vec<u32> = count.iter().filter(|(_, n)| **n == 1).map(|(v, _)| *v).collect();
        if tips.len() != 2 {
            continue;
        }
        let (p0, p1) = (mesh.points[tips[0] as usize], mesh.points[tips[1] as usize]);
        let dir = [p1[0] - p0[0], p1[1] - p0[1]];
        let mut copy: BTreeMap<u32, u32> = BTreeMap::new();
        for (&v, &n) in &count {
            if n == 2 {
                copy.insert(v, out.points.len() as u32);
                out.points.push(mesh.points[v as usize]);
            }
        }
        let left_of = |t: &[u32; 3]| {
            let c = [0, 1, 2].map(|k| mesh.points[t[k] as usize]);
            let cen = [(c[0][0] + c[1][0] + c[2][0]) / 3.0, (c[0][1] + c[1][1] + c[2][1]) / 3.0];
            dir[0] * (cen[1] - p0[1]) - dir[1] * (cen[0] - p0[0]) > 0.0
        };
        for t in out.triangles.iter_mut() {
            if t.iter().any(|v| copy.contains_key(v)) && left_of(t) {
                for v in t.iter_mut() {
                    if let Some(&c) = copy.get(v) {
                        *v = c;
                    }
                }
            }
        }
        let map = mesh.edge_map();
        let (mut right, mut left) = (Vec::new(), Vec::new());
        for &[a, b] in &edges {
            for &(e, k) in &map[&edge_key(a, b)] {
                let t = out.triangles[e as usize];
                let edge = [t[k as usize], t[(k as usize + 1) % 3]];
                if left_of(&mesh.triangles[e as usize]) { left.push(edge) } else { right.push(edge) }
            }
        }
        out.groups.push(EdgeGroup { name: format!("flaw{f}-right"), edges: right });
        out.groups.push(EdgeGroup { name: format!("flaw{f}-left"), edges: left });
    }
    out.flaw_edges.clear();
    out
}

/// A cheap identity of a mesh: counts and two weighted sums, one of the
/// coordinates and one of the connectivity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Fingerprint {
    pub nodes: usize,
    pub triangles: usize,
    /// `sum_i (i + 1) (x_i + pi y_i)`, m.
    pub coordinates: f64,
    /// `sum_e (e + 1) (a + 2 b + 3 c)` over the triangles `(a, b, c)`.
    pub connectivity: u64,
}

impl Fingerprint {
    pub fn of(mesh: &ConformingMesh) -> Fingerprint {
        let coordinates =
            mesh.points.iter().enumerate().map(|(i, p)| (i + 1) as f64 * (p[0] + std::f64::consts::PI * p[1])).sum();
        let connectivity = mesh
            .triangles
            .iter()
            .enumerate()
            .map(|(e, t)| (e as u64 + 1) * (t[0] as u64 + 2 * t[1] as u64 + 3 * t[2] as u64))
            .sum();
        Fingerprint { nodes: mesh.points.len(), triangles: mesh.triangles.len(), coordinates, connectivity }
    }

    /// Whether `other` is the same mesh (coordinates to 1e-12 relative).
    pub fn matches(&self, other: &Fingerprint) -> bool {
        self.nodes == other.nodes
            && self.triangles == other.triangles
            && self.connectivity == other.connectivity
            && (self.coordinates - other.coordinates).abs() <= 1e-12 * self.coordinates.abs().max(1e-300)
    }
}

/// The exported mesh: what the Python scripts read.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MeshFile {
    pub problem: String,
    /// Index into the problem's `levels`, or `None` for the fine mesh.
    pub level: Option<usize>,
    /// Target element size, m.
    pub h: f64,
    pub points: Vec<[f64; 2]>,
    pub triangles: Vec<[u32; 3]>,
    pub groups: BTreeMap<String, Vec<[u32; 2]>>,
    /// For each node after the solver's own (the copies made along
    /// flaws), the node it copies.
    pub copies: Vec<u32>,
    pub fingerprint: Fingerprint,
}

impl MeshFile {
    /// The export of `mesh`, as [`cracked`]: flaw nodes duplicated.
    pub fn new(problem: &Problem, level: Option<usize>, h: f64, original: &ConformingMesh) -> MeshFile {
        let mesh = &cracked(original);
        let n = original.points.len();
        let copies = (n..mesh.points.len())
            .map(|i| original.points.iter().position(|p| *p == mesh.points[i]).expect("a copy of a node") as u32)
            .collect();
        MeshFile {
            problem: problem.name.clone(),
            level,
            h,
            points: mesh.points.clone(),
            triangles: mesh.triangles.clone(),
            groups: mesh.groups.iter().map(|g| (g.name.clone(), g.edges.clone())).collect(),
            copies,
            fingerprint: Fingerprint::of(mesh),
        }
    }
}
