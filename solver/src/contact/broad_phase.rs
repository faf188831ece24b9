//! Broad phase: which active edges may touch.
//!
//! [`Method::Grid`] is a uniform cell grid in the spirit of Munjiza's NBS
//! search: each edge's box, grown by a margin, is entered into the cells it
//! overlaps (cell size: the longest active edge plus twice the margin, so a
//! box spans at most 2 x 2 cells); two edges are candidates when they share
//! a cell and their boxes overlap. Sorting the (cell, edge) entries instead
//! of hashing keeps it deterministic and allocation-free once the buffers
//! have grown; its cost is `O(n log n)` in the number of active edges.
//! [`Method::AllPairs`] tests every pair, `O(n^2)`: the oracle the grid is
//! tested against. [`Method::Neighbours`] is the seed paper's acceleration
//! (section 2.3): while the elements have not separated, an edge can only
//! touch the edges of the elements that share one of its element's mesh
//! nodes (which includes the walls of its own crack and of a flaw), so
//! only those are tested, `O(n)` with no sort of the whole set. All three
//! return sorted, de-duplicated pairs, and the same ones wherever no edge
//! has come within the margin of a non-neighbour (tested).
//! [`Method::Auto`], the default, uses the neighbour list until some broken
//! interface has opened or slid by more than a tenth of the shortest
//! interface, and the grid from then on.

/// Broad-phase method.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Method {
    #[default]
    Auto,
    Grid,
    AllPairs,
    Neighbours,
}

/// For each element, the elements that share a mesh node with it (itself
/// excluded), in compressed rows: `start[e]..start[e + 1]` into `list`.
#[derive(Debug, Clone, Default)]
pub struct Neighbours {
    pub start: Vec<u32>,
    pub list: Vec<u32>,
}

impl Neighbours {
    /// From the conforming-mesh node each element node copies
    /// (`parent[3e + k]`), for `elements` triangles.
    pub fn new(parent: &[u32], elements: usize) -> Neighbours {
        let nodes = parent.iter().map(|&p| p as usize + 1).max().unwrap_or(0);
        // Elements round each mesh node, in compressed rows.
        let mut count = vec![0u32; nodes + 1];
        for &p in parent {
            count[p as usize + 1] += 1;
        }
        for v in 0..nodes {
            count[v + 1] += count[v];
        }
        let mut fill = count.clone();
        let mut round = vec![0u32; parent.len()];
        for (i, &p) in parent.iter().enumerate() {
            round[fill[p as usize] as usize] = (i / 3) as u32;
            fill[p as usize] += 1;
        }
        let (mut start, mut list) = (Vec::with_capacity(elements + 1), Vec::new());
        start.push(0);
        let mut row = Vec::new();
        for e in 0..elements {
            row.clear();
            for k in 0..3 {
                let p = parent[3 * e + k] as usize;
                row.extend(round[count[p] as usize..count[p + 1] as usize].iter().filter(|&&f| f as usize != e));
            }
            row.sort_unstable();
            row.dedup();
            list.extend_from_slice(&row);
            start.push(list.len() as u32);
        }
        Neighbours { start, list }
    }

    /// The neighbours of element `e`.
    #[inline]
    pub fn of(&self, e: u32) -> &[u32] {
        &self.list[self.start[e as usize] as usize..self.start[e as usize + 1] as usize]
    }
}

/// Reused buffers of the grid.
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    boxes: Vec<[f64; 4]>,
    entries: Vec<(u64, u32)>,
}

/// The box of edge `e` (nodes `3e/3*3 + k`, `+ (k+1)%3`) grown by `margin`.
#[inline]
fn edge_box(pos: &[[f64; 2]], edge: u32, margin: f64) -> [f64; 4] {
    let (a, b) = super::pair::edge_nodes(edge);
    let (p, q) = (pos[a as usize], pos[b as usize]);
    [p[0].min(q[0]) - margin, p[1].min(q[1]) - margin, p[0].max(q[0]) + margin, p[1].max(q[1]) + margin]
}

#[inline]
fn overlap(a: &[f64; 4], b: &[f64; 4]) -> bool {
    a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3]
}

/// Whether two edges can be in contact at all: of different elements, and
/// facing each other (outward normals more than 60 degrees from parallel,
/// generous, since the list outlives the step that made it).
#[inline]
fn facing(pos: &[[f64; 2]], e1: u32, e2: u32) -> bool {
    if e1 / 3 == e2 / 3 {
        return false;
    }
    let dir = |e: u32| {
        let (a, b) = super::pair::edge_nodes(e);
        let (p, q) = (pos[a as usize], pos[b as usize]);
        [q[0] - p[0], q[1] - p[1]]
    };
    let (d1, d2) = (dir(e1), dir(e2));
    let dot = d1[0] * d2[0] + d1[1] * d2[1];
    let len = ((d1[0] * d1[0] + d1[1] * d1[1]) * (d2[0] * d2[0] + d2[1] * d2[1])).sqrt();
    dot < 0.5 * len
}

/// Candidate pairs among the edges of neighbouring elements only
/// ([`Method::Neighbours`]): like [`candidates`], for the pairs whose
/// elements share a mesh node. `active_index[edge]` is the edge's index in
/// `active` (`u32::MAX` if it is not active).
pub fn neighbour_candidates(
    pos: &[[f64; 2]],
    active: &[u32],
    active_index: &[u32],
    neighbours: &Neighbours,
    margin: f64,
    pairs: &mut Vec<[u32; 2]>,
) {
    pairs.clear();
    for (i, &e1) in active.iter().enumerate() {
        let b1 = edge_box(pos, e1, margin);
        for &f in neighbours.of(e1 / 3) {
            for k in 0..3 {
                let j = active_index[(3 * f + k) as usize];
                // Each pair once, from its lower index.
                if j == u32::MAX || (j as usize) <= i {
                    continue;
                }
                let e2 = active[j as usize];
                if overlap(&b1, &edge_box(pos, e2, margin)) && facing(pos, e1, e2) {
                    pairs.push([i as u32, j]);
                }
            }
        }
    }
    pairs.sort_unstable();
}

/// Candidate pairs `[i, j]` (indices into `active`, `i < j`) of active
/// edges of different elements, facing each other, whose grown boxes
/// overlap; sorted. `Auto` and `Neighbours` are not handled here (they need
/// the mesh's neighbours: see [`neighbour_candidates`]); given them, this
/// uses the grid.
pub fn candidates(
    method: Method,
    pos: &[[f64; 2]],
    active: &[u32],
    margin: f64,
    scratch: &mut Scratch,
    pairs: &mut Vec<[u32; 2]>,
) {
    pairs.clear();
    let boxes = &mut scratch.boxes;
    boxes.clear();
    boxes.extend(active.iter().map(|&e| edge_box(pos, e, margin)));
    match method {
        Method::AllPairs => {
            for i in 0..boxes.len() {
                for j in i + 1..boxes.len() {
                    if overlap(&boxes[i], &boxes[j]) && facing(pos, active[i], active[j]) {
                        pairs.push([i as u32, j as u32]);
                    }
                }
            }
        }
        Method::Grid | Method::Auto | Method::Neighbours => {
            let size = boxes.iter().map(|b| (b[2] - b[0]).max(b[3] - b[1])).fold(0.0f64, f64::max);
            if size <= 0.0 || !size.is_finite() {
                return;
            }
            let inv = 1.0 / size;
            let entries = &mut scratch.entries;
            entries.clear();
            for (i, b) in boxes.iter().enumerate() {
                let (x0, y0) = ((b[0] * inv).floor() as i64, (b[1] * inv).floor() as i64);
                let (x1, y1) = ((b[2] * inv).floor() as i64, (b[3] * inv).floor() as i64);
                for x in x0..=x1 {
                    for y in y0..=y1 {
                        let key = ((x as u64) << 32) ^ (y as u32 as u64);
                        entries.push((key, i as u32));
                    }
                }
            }
            entries.sort_unstable();
            let mut start = 0;
            while start < entries.len() {
                let mut end = start + 1;
                while end < entries.len() && entries[end].0 == entries[start].0 {
                    end += 1;
                }
                for a in start..end {
                    for b in a + 1..end {
                        let (i, j) = (entries[a].1, entries[b].1);
                        if overlap(&boxes[i as usize], &boxes[j as usize])
                            && facing(pos, active[i as usize], active[j as usize])
                        {
                            pairs.push([i.min(j), i.max(j)]);
                        }
                    }
                }
                start = end;
            }
            pairs.sort_unstable();
            pairs.dedup();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::generate::structured;

    /// The grid finds exactly the pairs the all-pairs scan finds, on a
    /// jumbled exploded mesh with every edge active, for several margins.
    #[test]
    fn grid_matches_all_pairs() {
        let mesh = structured(1.0, 0.6, 20, 12);
        let mut pos = Vec::new();
        let mut rnd = crate::testing::uniform(0x9e37_79b9_7f4a_7c15u64);
        for t in &mesh.triangles {
            // Each element shifted and turned a little, as fragments would be.
            let (dx, dy, a) = (0.02 * rnd(), 0.02 * rnd(), 0.2 * rnd());
            let c = t.iter().fold([0.0; 2], |s, &v| {
                [s[0] + mesh.points[v as usize][0] / 3.0, s[1] + mesh.points[v as usize][1] / 3.0]
            });
            for &v in t {
                let p = mesh.points[v as usize];
                let (rx, ry) = (p[0] - c[0], p[1] - c[1]);
                pos.push([c[0] + a.cos() * rx - a.sin() * ry + dx, c[1] + a.sin() * rx + a.cos() * ry + dy]);
            }
        }
        let active: Vec<u32> = (0..3 * mesh.triangles.len() as u32).collect();
        let mut scratch = Scratch::default();
        for margin in [0.0, 0.005, 0.02] {
            let (mut grid, mut all) = (Vec::new(), Vec::new());
            candidates(Method::Grid, &pos, &active, margin, &mut scratch, &mut grid);
            candidates(Method::AllPairs, &pos, &active, margin, &mut scratch, &mut all);
            assert!(!all.is_empty());
            assert_eq!(grid, all, "margin {margin}: grid {} pairs, all-pairs {}", grid.len(), all.len());
        }
    }
}
