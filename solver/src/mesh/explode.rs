//! Exploding a conforming mesh into the FDEM mesh (seed section 1.1,
//! fig. 1): every triangle gets its own three nodes; every interior edge
//! becomes an interface with a spring pair at each end; edges of slit flaws
//! start broken ([`SpringState::Flaw`]).
//!
//! Interfaces are listed in the order their edges are first met walking
//! the triangles in order, so the same mesh always gives the same model.

use std::collections::HashMap;

use super::{ConformingMesh, edge_key};
use crate::model::{Elements, Interfaces, Model, NodeGroup, Nodes, SpringState};

/// Explode `mesh`. Masses, gradients and boundary conditions are filled in
/// later ([`crate::pipeline::Simulation::new`]); here only geometry and
/// topology.
pub fn explode(mesh: &ConformingMesh) -> Model {
    let ne = mesh.triangles.len();
    let mut pos = Vec::with_capacity(3 * ne);
    let mut parent = Vec::with_capacity(3 * ne);
    for t in &mesh.triangles {
        for &v in t {
            pos.push(mesh.points[v as usize]);
            parent.push(v);
        }
    }
    let flaw_of: HashMap<[u32; 2], u32> = mesh.flaw_edges.iter().map(|&([a, b], f)| (edge_key(a, b), f)).collect();

    // First owner of each edge, then interfaces in triangle order.
    let mut first: HashMap<[u32; 2], (u32, u8)> = HashMap::with_capacity(ne * 2);
    let mut ifs = Interfaces::default();
    for (e, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3u8 {
            let (p, q) = (t[k as usize], t[(k as usize + 1) % 3]);
            let key = edge_key(p, q);
            match first.get(&key) {
                None => {
                    first.insert(key, (e as u32, k));
                }
                Some(&(f, kf)) => {
                    // Side a: the first owner f, edge kf from vertex kf to kf+1.
                    let a0 = 3 * f + kf as u32;
                    let a1 = 3 * f + (kf as u32 + 1) % 3;
                    // In e the edge runs q -> p: node of e at the location of a0
                    // (vertex p of f's edge is q of e's edge) is e's vertex k+1.
                    let fp = mesh.triangles[f as usize][kf as usize];
                    let (b0, b1) = if fp == q {
                        (3 * e as u32 + (k as u32 + 1) % 3, 3 * e as u32 + k as u32)
                    } else {
                        (3 * e as u32 + k as u32, 3 * e as u32 + (k as u32 + 1) % 3)
                    };
                    let (xa, xb) = (mesh.points[p as usize], mesh.points[q as usize]);
                    let flaw = flaw_of.get(&key).copied().unwrap_or(u32::MAX);
                    let s = if flaw == u32::MAX { SpringState::Intact } else { SpringState::Flaw };
                    ifs.a.push([a0, a1]);
                    ifs.b.push([b0, b1]);
                    ifs.length.push(((xa[0] - xb[0]).powi(2) + (xa[1] - xb[1]).powi(2)).sqrt());
                    ifs.state.push([s, s]);
                    ifs.flaw.push(flaw);
                    ifs.normal.push([0.0; 2]);
                    ifs.shear.push([0.0; 2]);
                }
            }
        }
    }

    // Copies of each conforming node, for the node groups.
    let mut copies: Vec<Vec<u32>> = vec![Vec::new(); mesh.points.len()];
    for (i, &p) in parent.iter().enumerate() {
        copies[p as usize].push(i as u32);
    }
    let groups = mesh
        .groups
        .iter()
        .map(|g| {
            let mut nodes: Vec<u32> =
                g.edges.iter().flatten().flat_map(|&v| copies[v as usize].iter().copied()).collect();
            nodes.sort_unstable();
            nodes.dedup();
            let edges = g
                .edges
                .iter()
                .filter_map(|&[p, q]| {
                    let &(f, k) = first.get(&edge_key(p, q))?;
                    Some([3 * f + k as u32, 3 * f + (k as u32 + 1) % 3])
                })
                .collect();
            NodeGroup { name: g.name.clone(), nodes, edges }
        })
        .collect();

    let n = pos.len();
    Model {
        nodes: Nodes {
            pos0: pos.clone(),
            pos,
            vel: vec![[0.0; 2]; n],
            force: vec![[0.0; 2]; n],
            ext: vec![[0.0; 2]; n],
            mass: vec![0.0; n],
            parent,
            fixed: vec![0; n],
            vel_bc: vec![[0.0; 2]; n],
        },
        elements: Elements {
            grad: vec![[[0.0; 2]; 3]; ne],
            area: vec![0.0; ne],
            stress: vec![[0.0; 3]; ne],
            strain: vec![[0.0; 3]; ne],
        },
        interfaces: ifs,
        groups,
    }
}
