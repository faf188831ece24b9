//! Cracks from the break records.
//!
//! * **Paths**: broken interfaces (and the faces of flaws) join the
//!   conforming-mesh nodes at their ends; a crack is a connected set of
//!   broken interfaces, attached to the flaws it touches.
//! * **Wing onset**: the first tensile break of a bulk interface (not a
//!   flaw face) within `3 h` of a flaw tip (h the mean interface length):
//!   its step, time, platen load and tip.
//! * **Wing path**, per tip: the tensile-broken bulk interfaces connected
//!   (through tensile breaks) to those with an end within `2 h` of the tip;
//!   its length is the farthest interface midpoint from the tip, m.
//! * **Wing spine**, per tip: the shortest route (by reference length)
//!   from the tip node to the path's node farthest from the tip, through
//!   the path's interfaces and the faces of the tip's flaw. It leaves out
//!   the spurs a path picks up (one-element side branches, a second crack
//!   start at the tip), which are not the wing's direction. Its **root**
//!   is the node where it leaves the flaw: the tip, or a face node near it
//!   where the wing started one element in (on coarse meshes). A path not
//!   joined to the flaw (a crack beside the tip) is traced from its node
//!   nearest the tip, which is then the root.
//! * **Wing angle**, per tip: from the root to the mean midpoint of the
//!   spine's interfaces within `2 h` of the root, measured from the flaw
//!   plane continued outward from that tip, in degrees (0 = the crack runs
//!   straight on, 90 = square to the flaw). Two element sizes rather than
//!   the first broken edge, whose direction is one of the few the mesh
//!   offers at the tip node. Before a path has formed, the first
//!   `WING_SAMPLE` tensile breaks within `4 h` stand in, from the tip. The
//!   maximum tangential stress prediction for a closed sliding flaw is
//!   70.5. It is the initiation angle: taken from the breaks up to the step
//!   at which the spine first reaches `2 h` from its root (what it averages
//!   over is then all there), so that later cracking about the tip (a
//!   specimen that goes on to fail) does not change it.
//! * **End orientation**, per tip: the principal axis of the midpoints of
//!   the spine's interfaces farther from the tip than half the path's
//!   length, in degrees from the x axis, in [0, 180): a wing that has
//!   turned toward a vertical loading axis ends near 90. It is taken when
//!   the wing first reaches the length of its flaw (the breaks up to that
//!   step), for the same reason; before that, from the path as it is.
//! * Those steps are found by bisection over the breaks in order, whole
//!   steps at a time: a wing only grows as breaks are added (breaks never
//!   heal).
//! * **Coalescence**: the first step at which broken interfaces connect two
//!   different flaws, and the break modes along the shortest linking path
//!   (tensile, shear or mixed: mixed when neither mode has three quarters).

use std::collections::VecDeque;

use crate::interface::Break;
use crate::model::{Model, SpringState};

mod wing;

use wing::{Graph, principal_axis, tensile_bulk, wing_path};
pub use wing::{mean_length, spine};

/// Breaks averaged for a wing direction.
pub const WING_SAMPLE: usize = 6;

/// A flaw tip.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Tip {
    pub flaw: u32,
    pub pos: [f64; 2],
    /// Unit vector along the flaw, pointing out of it at this tip.
    pub outward: [f64; 2],
}

#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Onset {
    pub step: u64,
    pub time: f64,
    pub platen_load: f64,
    pub tip: usize,
    pub pos: [f64; 2],
}

#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Wing {
    pub tip: usize,
    /// Degrees from the outward flaw plane.
    pub angle: f64,
    /// Interfaces (or breaks) the direction was averaged over.
    pub breaks: usize,
    /// The step the angle was measured at: that of the last break it saw.
    pub angle_step: u64,
    /// Interfaces of the wing's path (tensile, connected to the tip).
    pub path_interfaces: usize,
    /// Interfaces of its spine (the route from the root to the path's
    /// farthest node), and where the spine leaves the flaw, m.
    pub spine_interfaces: usize,
    pub root: [f64; 2],
    /// How far the root lies from the tip, m (0 when the wing starts at
    /// the tip).
    pub root_from_tip: f64,
    /// Farthest reach of the spine from its root, m.
    pub spine_reach: f64,
    /// Farthest reach of the path from the tip, m.
    pub length: f64,
    /// Orientation of the spine's far half (beyond half the path's
    /// length from the tip), degrees from the x axis in [0, 180); `None`
    /// with fewer than three interfaces there. Taken
    /// when the wing first reached the length of its flaw, if it has.
    pub end_orientation: Option<f64>,
    /// The step the end orientation was taken at, if the wing has reached
    /// its flaw's length (else it is that of the path as it is).
    pub end_step: Option<u64>,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct Coalescence {
    pub step: u64,
    pub flaws: [u32; 2],
    pub tension: usize,
    pub shear: usize,
    /// "tensile", "shear" or "mixed".
    pub mode: String,
}

/// One crack: a connected set of broken bulk interfaces.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Crack {
    /// Sorted interface ids with their first break step and mode.
    pub interfaces: Vec<(u32, u64, SpringState)>,
    /// The flaws it touches.
    pub flaws: Vec<u32>,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct CrackReport {
    pub tips: Vec<Tip>,
    pub onset: Option<Onset>,
    pub wings: Vec<Wing>,
    pub coalescence: Option<Coalescence>,
    pub cracks: Vec<Crack>,
}

pub(super) struct Dsu(Vec<u32>);

impl Dsu {
    pub(super) fn find(&mut self, mut a: u32) -> u32 {
        while self.0[a as usize] != a {
            let p = self.0[self.0[a as usize] as usize];
            self.0[a as usize] = p;
            a = p;
        }
        a
    }
    pub(super) fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.0[ra.max(rb) as usize] = ra.min(rb);
        }
    }
}

pub(super) fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// The conforming-mesh end nodes of interface `i`.
pub(super) fn ends(m: &Model, i: usize) -> [u32; 2] {
    let [a0, a1] = m.interfaces.a[i];
    [m.nodes.parent[a0 as usize], m.nodes.parent[a1 as usize]]
}

/// Tips of each flaw: the two ends of its faces farthest apart.
pub fn tips(m: &Model) -> Vec<Tip> {
    let ifs = &m.interfaces;
    let nflaws = ifs.flaw.iter().filter(|&&f| f != u32::MAX).map(|&f| f + 1).max().unwrap_or(0);
    let mut out = Vec::new();
    for f in 0..nflaws {
        let pts: Vec<[f64; 2]> = (0..ifs.len())
            .filter(|&i| ifs.flaw[i] == f)
            .flat_map(|i| ifs.a[i].map(|n| m.nodes.pos0[n as usize]))
            .collect();
        let mut best = (0.0, [0.0; 2], [0.0; 2]);
        for &p in &pts {
            for &q in &pts {
                let d = dist(p, q);
                if d > best.0 {
                    best = (d, p, q);
                }
            }
        }
        let (l, p, q) = best;
        if l == 0.0 {
            continue;
        }
        let u = [(q[0] - p[0]) / l, (q[1] - p[1]) / l];
        out.push(Tip { flaw: f, pos: p, outward: [-u[0], -u[1]] });
        out.push(Tip { flaw: f, pos: q, outward: u });
    }
    out
}

/// Analyse the breaks of a run on model `m` (its interfaces' states are
/// the final ones; `breaks` in the order they happened).
pub fn analyse(m: &Model, breaks: &[Break]) -> CrackReport {
    let ifs = &m.interfaces;
    let tips = tips(m);
    let h = mean_length(m);
    let bulk = |b: &&Break| ifs.flaw[b.interface as usize] == u32::MAX;
    let tensile = tensile_bulk(m, breaks);

    let near = |b: &Break, r: f64| -> Option<usize> {
        (0..tips.len())
            .filter(|&t| dist(b.pos, tips[t].pos) < r)
            .min_by(|&x, &y| dist(b.pos, tips[x].pos).total_cmp(&dist(b.pos, tips[y].pos)))
    };
    let onset = tensile.iter().find_map(|b| {
        near(b, 3.0 * h).map(|t| Onset { step: b.step, time: b.time, platen_load: b.platen_load, tip: t, pos: b.pos })
    });

    let graph = Graph::new(m, &tips);
    // The wing of tip `t` from the first `k` tensile breaks.
    let wing_at = |t: usize, k: usize| -> Option<Wing> {
        let tip = &tips[t];
        let tensile = &tensile[..k];
        let path = wing_path(m, &graph, tensile, tip.pos, 2.0 * h);
        let spine = graph.spine(m, &path, t, tip.flaw);
        let mids: Vec<[f64; 2]> =
            spine.as_ref().map_or(Vec::new(), |sp| sp.ids.iter().map(|&i| graph.mid(m, i as usize)).collect());
        // The start of the spine, its first two element sizes from the
        // root; before a path has formed, the first tensile breaks near
        // the tip, from the tip.
        let (mut from, mut sample) = (tip.pos, Vec::new());
        if let Some(sp) = &spine {
            from = sp.root;
            sample = mids.iter().copied().filter(|&p| dist(p, sp.root) < 2.0 * h).collect();
        }
        if sample.is_empty() {
            from = tip.pos;
            sample = tensile.iter().filter(|b| near(b, 4.0 * h) == Some(t)).take(WING_SAMPLE).map(|b| b.pos).collect();
        }
        if sample.is_empty() {
            return None;
        }
        let c = sample.iter().fold([0.0; 2], |s, p| [s[0] + p[0], s[1] + p[1]]);
        let d = [c[0] / sample.len() as f64 - from[0], c[1] / sample.len() as f64 - from[1]];
        let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
        if len == 0.0 {
            return None;
        }
        let cos = (d[0] * tip.outward[0] + d[1] * tip.outward[1]) / len;
        let length = path.iter().map(|&i| dist(graph.mid(m, i), tip.pos)).fold(0.0, f64::max);
        let far: Vec<[f64; 2]> = mids.iter().copied().filter(|&p| dist(p, tip.pos) > 0.5 * length).collect();
        let step = tensile.last().map_or(0, |b| b.step);
        Some(Wing {
            tip: t,
            angle: cos.clamp(-1.0, 1.0).acos().to_degrees(),
            breaks: sample.len(),
            angle_step: step,
            path_interfaces: path.len(),
            spine_interfaces: mids.len(),
            root: from,
            root_from_tip: dist(from, tip.pos),
            spine_reach: spine.as_ref().map_or(0.0, |sp| sp.reach),
            length,
            end_orientation: principal_axis(&far),
            end_step: None,
        })
    };
    // The fewest tensile breaks, whole steps at a time, for which the
    // wing of tip `t` satisfies `ok` (which it does with all of them):
    // bisection, since a wing only grows as breaks are added.
    let first = |t: usize, ok: &dyn Fn(&Wing) -> bool| -> Option<Wing> {
        let (mut lo, mut hi) = (0, tensile.len());
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if wing_at(t, mid).is_some_and(|w| ok(&w)) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        while hi < tensile.len() && tensile[hi].step == tensile[hi - 1].step {
            hi += 1;
        }
        wing_at(t, hi).filter(|w| ok(w))
    };

    let mut wings = Vec::new();
    for (t, tip) in tips.iter().enumerate() {
        let Some(mut wing) = wing_at(t, tensile.len()) else { continue };
        // The initiation angle: when the wing's spine first reaches past
        // the two element sizes from its root its direction is averaged
        // over.
        let grown = |w: &Wing| w.spine_interfaces > 0 && w.spine_reach >= 2.0 * h;
        if grown(&wing)
            && let Some(at) = first(t, &grown)
        {
            (wing.angle, wing.breaks, wing.angle_step) = (at.angle, at.breaks, at.angle_step);
        }
        // The end orientation: when the wing first reaches its flaw's length.
        let flaw_length = tips.iter().filter(|o| o.flaw == tip.flaw).map(|o| dist(o.pos, tip.pos)).fold(0.0, f64::max);
        let reached = |w: &Wing| w.length >= flaw_length && w.end_orientation.is_some();
        if flaw_length > 0.0
            && reached(&wing)
            && let Some(at) = first(t, &reached)
        {
            (wing.end_orientation, wing.end_step) = (at.end_orientation, Some(at.angle_step));
        }
        wings.push(wing);
    }

    // Coalescence: join flaw faces first, then breaks in order.
    let n = m.nodes.parent.iter().map(|&p| p + 1).max().unwrap_or(0);
    let mut dsu = Dsu((0..n).collect());
    let mut flaw_node: Vec<u32> = Vec::new();
    for i in 0..ifs.len() {
        let f = ifs.flaw[i];
        if f != u32::MAX {
            let [p, q] = ends(m, i);
            dsu.union(p, q);
            if flaw_node.len() <= f as usize {
                flaw_node.resize(f as usize + 1, u32::MAX);
            }
            flaw_node[f as usize] = p;
        }
    }
    let mut coalescence = None;
    if flaw_node.len() >= 2 {
        'outer: for b in breaks.iter().filter(bulk) {
            let [p, q] = ends(m, b.interface as usize);
            dsu.union(p, q);
            for f in 0..flaw_node.len() {
                for g in f + 1..flaw_node.len() {
                    if dsu.find(flaw_node[f]) == dsu.find(flaw_node[g]) {
                        let upto: Vec<&Break> = breaks.iter().filter(|x| x.step <= b.step).collect();
                        let (tension, shear) = linking_modes(m, &upto, f as u32, g as u32);
                        let mode = if 4 * tension >= 3 * (tension + shear) {
                            "tensile"
                        } else if 4 * shear >= 3 * (tension + shear) {
                            "shear"
                        } else {
                            "mixed"
                        };
                        coalescence = Some(Coalescence {
                            step: b.step,
                            flaws: [f as u32, g as u32],
                            tension,
                            shear,
                            mode: mode.to_string(),
                        });
                        break 'outer;
                    }
                }
            }
        }
    }

    // Cracks: components of broken bulk interfaces.
    let mut first: Vec<Option<(u64, SpringState)>> = vec![None; ifs.len()];
    for b in breaks.iter().filter(bulk) {
        first[b.interface as usize].get_or_insert((b.step, b.mode));
    }
    let mut dsu = Dsu((0..n).collect());
    for (i, f) in first.iter().enumerate() {
        if f.is_some() {
            let [p, q] = ends(m, i);
            dsu.union(p, q);
        }
    }
    let mut roots: Vec<(u32, usize)> = Vec::new();
    let mut cracks: Vec<Crack> = Vec::new();
    for (i, f) in first.iter().enumerate() {
        let Some((step, mode)) = *f else { continue };
        let r = dsu.find(ends(m, i)[0]);
        let k = match roots.iter().find(|x| x.0 == r) {
            Some(&(_, k)) => k,
            None => {
                roots.push((r, cracks.len()));
                cracks.push(Crack { interfaces: Vec::new(), flaws: Vec::new() });
                cracks.len() - 1
            }
        };
        cracks[k].interfaces.push((i as u32, step, mode));
    }
    for i in 0..ifs.len() {
        let f = ifs.flaw[i];
        if f == u32::MAX {
            continue;
        }
        for p in ends(m, i) {
            let r = dsu.find(p);
            if let Some(&(_, k)) = roots.iter().find(|x| x.0 == r)
                && !cracks[k].flaws.contains(&f)
            {
                cracks[k].flaws.push(f);
            }
        }
    }
    CrackReport { tips, onset, wings, coalescence, cracks }
}

/// Tension and shear breaks along the shortest chain of broken bulk
/// interfaces (through flaw faces for free) linking flaws `f` and `g`.
fn linking_modes(m: &Model, breaks: &[&Break], f: u32, g: u32) -> (usize, usize) {
    let ifs = &m.interfaces;
    let n = m.nodes.parent.iter().map(|&p| p as usize + 1).max().unwrap_or(0);
    let mut mode: Vec<Option<SpringState>> = vec![None; ifs.len()];
    for b in breaks {
        mode[b.interface as usize].get_or_insert(b.mode);
    }
    let mut adj: Vec<Vec<(u32, usize)>> = vec![Vec::new(); n];
    for i in 0..ifs.len() {
        if mode[i].is_some() && ifs.flaw[i] == u32::MAX || ifs.flaw[i] == f || ifs.flaw[i] == g {
            let [p, q] = ends(m, i);
            adj[p as usize].push((q, i));
            adj[q as usize].push((p, i));
        }
    }
    let mut prev: Vec<Option<(u32, usize)>> = vec![None; n];
    let mut seen = vec![false; n];
    let mut queue = VecDeque::new();
    for i in 0..ifs.len() {
        if ifs.flaw[i] == f {
            for p in ends(m, i) {
                if !seen[p as usize] {
                    seen[p as usize] = true;
                    queue.push_back(p);
                }
            }
        }
    }
    let target: Vec<bool> = {
        let mut t = vec![false; n];
        for i in 0..ifs.len() {
            if ifs.flaw[i] == g {
                for p in ends(m, i) {
                    t[p as usize] = true;
                }
            }
        }
        t
    };
    while let Some(p) = queue.pop_front() {
        if target[p as usize] {
            let (mut t, mut s) = (0, 0);
            let mut cur = p;
            while let Some((from, i)) = prev[cur as usize] {
                match mode[i] {
                    Some(SpringState::Tension) if ifs.flaw[i] == u32::MAX => t += 1,
                    Some(SpringState::Shear) if ifs.flaw[i] == u32::MAX => s += 1,
                    _ => {}
                }
                cur = from;
            }
            return (t, s);
        }
        for &(q, i) in &adj[p as usize] {
            if !seen[q as usize] {
                seen[q as usize] = true;
                prev[q as usize] = Some((p, i));
                queue.push_back(q);
            }
        }
    }
    (0, 0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::explode::explode;
    use crate::mesh::generate::structured;

    /// Conforming node (i, j) of the 20 x 20 unit-square mesh.
    fn id(i: u32, j: u32) -> u32 {
        j * 21 + i
    }

    /// The unit square in 20 x 20 cells (edges 0.05 m; h, the mean
    /// interface length, 0.057 m) with one flaw along y = 0.5 from x = 0.3
    /// to x = 0.5.
    fn model() -> Model {
        let mut mesh = structured(1.0, 1.0, 20, 20);
        mesh.flaw_edges = (6..10).map(|i| ([id(i, 10), id(i + 1, 10)], 0)).collect();
        let m = explode(&mesh);
        assert_eq!(m.interfaces.flaw.iter().filter(|&&f| f == 0).count(), 4, "the flaw's four faces");
        m
    }

    /// Tensile breaks of the interfaces along conforming nodes `chain`
    /// (consecutive pairs), steps from `step` on.
    fn breaks(m: &Model, chain: &[(u32, u32)], step: u64) -> Vec<Break> {
        chain
            .windows(2)
            .enumerate()
            .map(|(k, w)| {
                let (a, b) = (id(w[0].0, w[0].1), id(w[1].0, w[1].1));
                let i = (0..m.interfaces.len())
                    .find(|&i| {
                        let e = ends(m, i);
                        e == [a, b] || e == [b, a]
                    })
                    .unwrap_or_else(|| panic!("no interface between {:?} and {:?}", w[0], w[1]));
                let [p, q] = ends(m, i).map(|v| {
                    let n = m.nodes.parent.iter().position(|&x| x == v).unwrap();
                    m.nodes.pos0[n]
                });
                Break {
                    step: step + k as u64,
                    time: 0.0,
                    interface: i as u32,
                    end: 0,
                    mode: SpringState::Tension,
                    pos: [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])],
                    normal: 0.0,
                    shear: 0.0,
                    platen_load: f64::NAN,
                }
            })
            .collect()
    }

    /// The wing of the right-hand tip, (0.5, 0.5), whose flaw plane runs
    /// outward along +x.
    fn right_wing(m: &Model, b: &[Break]) -> Wing {
        let r = analyse(m, b);
        let t = r.tips.iter().position(|t| (t.pos[0] - 0.5).abs() < 1e-12).expect("a tip at x = 0.5");
        assert!((r.tips[t].outward[0] - 1.0).abs() < 1e-12, "outward along +x: {:?}", r.tips[t].outward);
        *r.wings.iter().find(|w| w.tip == t).expect("a wing at the right tip")
    }

    /// A straight wing square to the flaw, with one-element spurs broken
    /// before it (at its first node) and along its far half: the angle is
    /// the wing's, 90 degrees, and so is the end orientation (vertical),
    /// though the spurs are on its path and within two element sizes of
    /// the tip. (The path's mean midpoint there, spur included, lies at
    /// 80 degrees.)
    #[test]
    fn spurs_do_not_turn_the_wing() {
        let m = model();
        let mut b = breaks(&m, &[(10, 11), (11, 11)], 1);
        b.extend(breaks(&m, &(10..=16).map(|j| (10, j)).collect::<Vec<_>>(), 10));
        b.extend(breaks(&m, &[(10, 14), (11, 14)], 20));
        b.extend(breaks(&m, &[(10, 15), (9, 15)], 21));
        let w = right_wing(&m, &b);
        assert_eq!(w.path_interfaces, 9, "the wing and its three spurs");
        assert_eq!(w.spine_interfaces, 6, "the wing alone");
        let ids = spine(&m, &b, w.tip);
        let wing: Vec<u32> = b[1..7].iter().map(|x| x.interface).collect();
        assert_eq!(ids, wing, "the spine is the wing's interfaces, from the root out");
        assert_eq!(w.root, [0.5, 0.5]);
        assert!((w.angle - 90.0).abs() < 1e-9, "angle {}", w.angle);
        assert_eq!(w.breaks, 2, "the two wing interfaces within 2 h of the root");
        // Initiation: the spine first reaches 2 h (0.114 m) from the root
        // with its third interface, at step 12.
        assert_eq!(w.angle_step, 12);
        assert!((w.length - 0.275).abs() < 1e-12, "length {}", w.length);
        let end = w.end_orientation.expect("three spine interfaces in the far half");
        assert!((end - 90.0).abs() < 1e-9, "end orientation {end}");
    }

    /// A wing that starts one element in from the tip, on the flaw's face
    /// at (0.45, 0.5), and runs straight down, with a one-element break
    /// down from the tip itself: the spine runs along the face to the
    /// wing's start, its root, and the angle is the wing's own, 90
    /// degrees. (From the tip, the mean midpoint within 2 h lies at 128.)
    #[test]
    fn a_wing_started_on_the_face_is_measured_from_its_root() {
        let m = model();
        let mut b = breaks(&m, &[(10, 10), (10, 9)], 1);
        b.extend(breaks(&m, &(6..=10).rev().map(|j| (9, j)).collect::<Vec<_>>(), 5));
        let w = right_wing(&m, &b);
        assert_eq!(w.path_interfaces, 5);
        assert_eq!(w.spine_interfaces, 4);
        assert_eq!(w.root, [0.45, 0.5]);
        assert!((w.root_from_tip - 0.05).abs() < 1e-12, "root {} m from the tip", w.root_from_tip);
        assert!((w.angle - 90.0).abs() < 1e-9, "angle {}", w.angle);
    }

    /// A crack beside the tip that does not touch the flaw is traced from
    /// its node nearest the tip.
    #[test]
    fn a_crack_beside_the_tip_is_traced_from_its_nearest_node() {
        let m = model();
        let b = breaks(&m, &(11..=14).map(|j| (11, j)).collect::<Vec<_>>(), 1);
        let w = right_wing(&m, &b);
        assert_eq!(w.root, [0.55, 0.55]);
        assert_eq!(w.spine_interfaces, 3);
        assert!((w.angle - 90.0).abs() < 1e-9, "angle {}", w.angle);
    }
}
