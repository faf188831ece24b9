//! Meshes: the conforming triangulation of the specimen, and its exploded
//! FDEM form.
//!
//! A [`ConformingMesh`] is an ordinary finite-element mesh (shared nodes),
//! made by [`generate`] (constrained Delaunay refinement with `spade`) or
//! read from gmsh by [`gmsh`]. [`explode`] turns it into the FDEM mesh in
//! which every triangle owns its three nodes and each interior edge is an
//! interface. Coordinates are metres.

pub mod explode;
pub mod generate;
pub mod gmsh;

use std::collections::HashMap;

use crate::error::MeshError;
use crate::geometry::signed_area;

/// A named set of edges of the conforming mesh (a boundary, or the faces of
/// a flaw).
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeGroup {
    pub name: String,
    /// Node pairs of the conforming mesh.
    pub edges: Vec<[u32; 2]>,
}

/// A conforming triangle mesh with named edge groups.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ConformingMesh {
    pub points: Vec<[f64; 2]>,
    /// Counter-clockwise node triples.
    pub triangles: Vec<[u32; 3]>,
    /// Named boundary edge groups (each edge lies on one triangle only).
    pub groups: Vec<EdgeGroup>,
    /// Interior edges that start broken: the faces of zero-width flaws
    /// (slits), with the index of their flaw.
    pub flaw_edges: Vec<([u32; 2], u32)>,
}

/// Size and quality figures of a mesh.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct MeshStats {
    pub nodes: usize,
    pub triangles: usize,
    pub min_angle_deg: f64,
    pub min_edge: f64,
    pub max_edge: f64,
    pub area: f64,
}

impl ConformingMesh {
    /// Check that every triangle refers to existing nodes, has a positive
    /// area (counter-clockwise) above `1e-12` of the mean, and is unique,
    /// and that every group edge is an edge of a triangle. The error names
    /// the first offending element.
    pub fn check(&self) -> Result<(), MeshError> {
        if self.triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        let n = self.points.len();
        let mut total = 0.0;
        for (e, t) in self.triangles.iter().enumerate() {
            for &v in t {
                if v as usize >= n {
                    return Err(MeshError::MissingNode { element: e, node: v as usize, nodes: n });
                }
            }
            total += self.area(e).abs();
        }
        let tiny = 1e-12 * total / self.triangles.len() as f64;
        let mut seen: HashMap<[u32; 3], usize> = HashMap::with_capacity(self.triangles.len());
        for (e, t) in self.triangles.iter().enumerate() {
            let a = self.area(e);
            if a.abs() <= tiny || !a.is_finite() {
                return Err(MeshError::Degenerate { element: e, area: a });
            }
            if a < 0.0 {
                return Err(MeshError::Inverted { element: e, area: a });
            }
            let mut key = *t;
            key.sort_unstable();
            if let Some(&other) = seen.get(&key) {
                return Err(MeshError::Duplicate { element: e, other });
            }
            seen.insert(key, e);
        }
        let edges = self.edge_map();
        if let Some((&[a, b], on)) = edges.iter().filter(|(_, on)| on.len() > 2).min_by_key(|(k, _)| **k) {
            return Err(MeshError::NonManifoldEdge { a: a as usize, b: b as usize, triangles: on.len() });
        }
        for g in &self.groups {
            for &[a, b] in &g.edges {
                if !edges.contains_key(&edge_key(a, b)) {
                    return Err(MeshError::StrayBoundaryEdge { group: g.name.clone(), a: a as usize, b: b as usize });
                }
            }
        }
        for &([a, b], _) in &self.flaw_edges {
            if edges.get(&edge_key(a, b)).map(|v| v.len()) != Some(2) {
                return Err(MeshError::StrayBoundaryEdge { group: "flaw".into(), a: a as usize, b: b as usize });
            }
        }
        Ok(())
    }

    /// Signed area of triangle `e`.
    pub fn area(&self, e: usize) -> f64 {
        let [a, b, c] = self.triangles[e].map(|v| self.points[v as usize]);
        signed_area(a, b, c)
    }

    /// Every edge (sorted node pair) with the triangles and local edge
    /// indices (edge k runs from vertex k to vertex k+1) that contain it.
    pub fn edge_map(&self) -> HashMap<[u32; 2], Vec<(u32, u8)>> {
        let mut map: HashMap<[u32; 2], Vec<(u32, u8)>> = HashMap::with_capacity(self.triangles.len() * 2);
        for (e, t) in self.triangles.iter().enumerate() {
            for k in 0..3 {
                map.entry(edge_key(t[k], t[(k + 1) % 3])).or_default().push((e as u32, k as u8));
            }
        }
        map
    }

    /// Add another mesh (a separate body) shifted by `offset`, its groups
    /// renamed `PREFIX/NAME`. The bodies share no node: they meet, if at
    /// all, only through contact.
    pub fn append(&mut self, other: &ConformingMesh, offset: [f64; 2], prefix: &str) {
        let base = self.points.len() as u32;
        self.points.extend(other.points.iter().map(|p| [p[0] + offset[0], p[1] + offset[1]]));
        self.triangles.extend(other.triangles.iter().map(|t| t.map(|v| v + base)));
        for g in &other.groups {
            self.groups.push(EdgeGroup {
                name: format!("{prefix}/{}", g.name),
                edges: g.edges.iter().map(|e| e.map(|v| v + base)).collect(),
            });
        }
        let flaws = self.flaw_edges.iter().map(|f| f.1 + 1).max().unwrap_or(0);
        self.flaw_edges.extend(other.flaw_edges.iter().map(|&(e, f)| (e.map(|v| v + base), f + flaws)));
    }

    /// The group with this name.
    pub fn group(&self, name: &str) -> Option<&EdgeGroup> {
        self.groups.iter().find(|g| g.name == name)
    }

    pub fn stats(&self) -> MeshStats {
        let mut min_angle = f64::INFINITY;
        let (mut min_edge, mut max_edge, mut area) = (f64::INFINITY, 0.0f64, 0.0);
        for (e, t) in self.triangles.iter().enumerate() {
            let p = t.map(|v| self.points[v as usize]);
            min_angle = min_angle.min(crate::geometry::min_angle_deg(p[0], p[1], p[2]));
            for k in 0..3 {
                let (a, b) = (p[k], p[(k + 1) % 3]);
                let l = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
                min_edge = min_edge.min(l);
                max_edge = max_edge.max(l);
            }
            area += self.area(e);
        }
        MeshStats {
            nodes: self.points.len(),
            triangles: self.triangles.len(),
            min_angle_deg: min_angle,
            min_edge,
            max_edge,
            area,
        }
    }
}

/// The sorted form of an edge, as used for lookups.
#[inline]
pub fn edge_key(a: u32, b: u32) -> [u32; 2] {
    if a < b { [a, b] } else { [b, a] }
}
