//! Wing tracing: the conforming-mesh graph a wing is traced over, a
//! tip's wing path (the tensile-broken bulk interfaces connected to those
//! near the tip), its spine (the shortest route from the tip through the
//! path) and the principal axis of a set of points (a wing's end
//! orientation). The definitions are the parent module's list.

use super::{Dsu, Tip, dist, ends, tips};
use crate::interface::Break;
use crate::model::{Model, SpringState};

/// The conforming-mesh nodes the wings are traced over.
pub(super) struct Graph {
    /// Reference position of each conforming node, m.
    pub(super) pos: Vec<[f64; 2]>,
    /// The conforming node at each tip.
    pub(super) tip_node: Vec<u32>,
    /// The face interfaces of each flaw.
    pub(super) faces: Vec<Vec<usize>>,
}

/// A wing's spine: its root and its interfaces, from the root outward.
pub(super) struct Spine {
    pub(super) root: [f64; 2],
    /// Its bulk interfaces, from the root outward.
    pub(super) ids: Vec<u32>,
    /// Farthest reach of the spine's nodes from the root, m.
    pub(super) reach: f64,
}

impl Graph {
    pub(super) fn new(m: &Model, tips: &[Tip]) -> Graph {
        let n = m.nodes.parent.iter().map(|&p| p as usize + 1).max().unwrap_or(0);
        let mut pos = vec![[f64::NAN; 2]; n];
        for (i, &p) in m.nodes.parent.iter().enumerate() {
            pos[p as usize] = m.nodes.pos0[i];
        }
        let ifs = &m.interfaces;
        let nflaws = tips.iter().map(|t| t.flaw as usize + 1).max().unwrap_or(0);
        let mut faces = vec![Vec::new(); nflaws];
        for i in 0..ifs.len() {
            if let Some(f) = faces.get_mut(ifs.flaw[i] as usize) {
                f.push(i);
            }
        }
        // The tip is an end of one of its flaw's faces (`tips` took it
        // from their node positions).
        let tip_node = tips
            .iter()
            .map(|t| {
                faces[t.flaw as usize]
                    .iter()
                    .flat_map(|&i| ends(m, i))
                    .min_by(|&p, &q| dist(pos[p as usize], t.pos).total_cmp(&dist(pos[q as usize], t.pos)))
                    .expect("a tip lies on its flaw's faces")
            })
            .collect();
        Graph { pos, tip_node, faces }
    }

    pub(super) fn mid(&self, m: &Model, i: usize) -> [f64; 2] {
        let [p, q] = ends(m, i).map(|v| self.pos[v as usize]);
        [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])]
    }

    /// The spine of wing path `path` (bulk interface ids) at tip `t` of
    /// flaw `flaw`: Dijkstra by reference length from the tip node over
    /// the path and the flaw's faces, to the path node farthest from the
    /// tip (the first such in the path's order). If the path does not
    /// reach the flaw, from its node nearest the tip to the farthest node
    /// that reaches. `None` for an empty path.
    pub(super) fn spine(&self, m: &Model, path: &[usize], t: usize, flaw: u32) -> Option<Spine> {
        use std::cmp::Reverse;
        use std::collections::{BinaryHeap, HashMap};
        let tip = self.pos[self.tip_node[t] as usize];
        // Local node numbers, in the order the interfaces list them.
        let mut local: HashMap<u32, usize> = HashMap::new();
        let mut nodes: Vec<u32> = Vec::new();
        let mut adj: Vec<Vec<(usize, usize)>> = Vec::new();
        let mut add = |i: usize, local: &mut HashMap<u32, usize>, nodes: &mut Vec<u32>| {
            let [p, q] = ends(m, i).map(|v| {
                *local.entry(v).or_insert_with(|| {
                    nodes.push(v);
                    adj.push(Vec::new());
                    nodes.len() - 1
                })
            });
            adj[p].push((q, i));
            adj[q].push((p, i));
        };
        for &i in path {
            add(i, &mut local, &mut nodes);
        }
        let on_path = nodes.len();
        if on_path == 0 {
            return None;
        }
        for &i in &self.faces[flaw as usize] {
            add(i, &mut local, &mut nodes);
        }
        let d = |a: usize| dist(self.pos[nodes[a] as usize], tip);
        let far = (0..on_path).fold(0, |b, a| if d(a) > d(b) { a } else { b });
        let dijkstra = |source: usize| {
            let mut best = vec![f64::INFINITY; nodes.len()];
            let mut prev: Vec<Option<(usize, usize)>> = vec![None; nodes.len()];
            let mut heap = BinaryHeap::new();
            best[source] = 0.0;
            // Non-negative lengths order as their bits do.
            heap.push(Reverse((0.0f64.to_bits(), source)));
            while let Some(Reverse((bits, a))) = heap.pop() {
                let da = f64::from_bits(bits);
                if da > best[a] {
                    continue;
                }
                for &(b, i) in &adj[a] {
                    let db = da + m.interfaces.length[i];
                    if db < best[b] {
                        best[b] = db;
                        prev[b] = Some((a, i));
                        heap.push(Reverse((db.to_bits(), b)));
                    }
                }
            }
            (best, prev)
        };
        let (mut source, (mut best, mut prev)) = match local.get(&self.tip_node[t]) {
            Some(&s) => (s, dijkstra(s)),
            None => (usize::MAX, (Vec::new(), Vec::new())),
        };
        if best.get(far).is_none_or(|b| !b.is_finite()) {
            // The path does not reach the flaw: from its node nearest the
            // tip, to the farthest it then reaches.
            source = (0..on_path).fold(0, |b, a| if d(a) < d(b) { a } else { b });
            (best, prev) = dijkstra(source);
        }
        let far = (0..on_path).filter(|&a| best[a].is_finite()).fold(source, |b, a| if d(a) > d(b) { a } else { b });
        // Back from the far node; the root is where the route last leaves
        // the flaw's faces.
        let mut route: Vec<(usize, usize)> = Vec::new();
        let mut cur = far;
        while let Some((from, i)) = prev[cur] {
            route.push((from, i));
            cur = from;
        }
        route.reverse();
        let last_face = route.iter().rposition(|&(_, i)| m.interfaces.flaw[i] != u32::MAX);
        let bulk = &route[last_face.map_or(0, |k| k + 1)..];
        let root = match bulk.first() {
            Some(&(from, _)) => self.pos[nodes[from] as usize],
            None => self.pos[nodes[source] as usize],
        };
        let reach =
            bulk.iter().flat_map(|&(_, i)| ends(m, i)).map(|v| dist(self.pos[v as usize], root)).fold(0.0, f64::max);
        let ids = bulk.iter().map(|&(_, i)| i as u32).collect();
        Some(Spine { root, ids, reach })
    }
}

/// The spine of the wing at tip `t` (an index into [`tips`]) from
/// `breaks`: its interfaces from the root outward, as [`super::analyse`] traces
/// it (for pictures of what the angles were measured along); empty if the
/// tip has no wing path.
pub fn spine(m: &Model, breaks: &[Break], t: usize) -> Vec<u32> {
    let tips = tips(m);
    let Some(tip) = tips.get(t) else { return Vec::new() };
    let graph = Graph::new(m, &tips);
    let path = wing_path(m, &graph, &tensile_bulk(m, breaks), tip.pos, 2.0 * mean_length(m));
    graph.spine(m, &path, t, tip.flaw).map_or(Vec::new(), |sp| sp.ids)
}

/// The mean reference interface length h, m, the analysis's element size.
pub fn mean_length(m: &Model) -> f64 {
    let l = &m.interfaces.length;
    l.iter().sum::<f64>() / l.len().max(1) as f64
}

/// The tensile breaks of bulk interfaces (not flaw faces), in order.
pub(super) fn tensile_bulk<'a>(m: &Model, breaks: &'a [Break]) -> Vec<&'a Break> {
    let ifs = &m.interfaces;
    breaks.iter().filter(|b| ifs.flaw[b.interface as usize] == u32::MAX && b.mode == SpringState::Tension).collect()
}

/// The tensile-broken bulk interfaces connected, through tensile breaks,
/// to those with an end within `r` of `tip`, in id order.
pub(super) fn wing_path(m: &Model, g: &Graph, tensile: &[&Break], tip: [f64; 2], r: f64) -> Vec<usize> {
    let n = g.pos.len();
    let mut broken = vec![false; m.interfaces.len()];
    for b in tensile {
        broken[b.interface as usize] = true;
    }
    let mut dsu = Dsu((0..n as u32).collect());
    for i in (0..broken.len()).filter(|&i| broken[i]) {
        let [p, q] = ends(m, i);
        dsu.union(p, q);
    }
    let mut roots: Vec<u32> = Vec::new();
    for i in (0..broken.len()).filter(|&i| broken[i]) {
        for p in ends(m, i) {
            if dist(g.pos[p as usize], tip) < r {
                let root = dsu.find(p);
                if !roots.contains(&root) {
                    roots.push(root);
                }
            }
        }
    }
    (0..broken.len()).filter(|&i| broken[i] && roots.contains(&dsu.find(ends(m, i)[0]))).collect()
}

/// The orientation of the major axis of points, degrees from the x axis in
/// [0, 180); `None` for fewer than three.
pub(super) fn principal_axis(points: &[[f64; 2]]) -> Option<f64> {
    if points.len() < 3 {
        return None;
    }
    let k = points.len() as f64;
    let c = points.iter().fold([0.0; 2], |s, p| [s[0] + p[0] / k, s[1] + p[1] / k]);
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in points {
        let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    // The major axis of the scatter: angle 0.5 atan2(2 sxy, sxx - syy).
    let deg = (0.5 * (2.0 * sxy).atan2(sxx - syy)).to_degrees();
    Some(deg.rem_euclid(180.0))
}
