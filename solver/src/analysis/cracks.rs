//! Cracks from the break records.
//!
//! * **Paths**: broken interfaces (and the faces of flaws) join the
//!   conforming-mesh nodes at their ends; a crack is a connected set of
//!   broken interfaces, attached to the flaws it touches.
//! * **Wing onset**: the first tensile break of a bulk interface (not a
//!   flaw face) within `3 h` of a flaw tip (h the mean interface length):
//!   its step, time, platen load and tip.
//! * **Wing angle**, per tip: from the tip to the mean midpoint of the
//!   wing path's interfaces (below) within `2 h` of it, measured from the
//!   flaw plane continued outward from that tip, in degrees (0 = the crack
//!   runs straight on, 90 = square to the flaw). Two element sizes rather
//!   than the first broken edge, whose direction is one of the few the
//!   mesh offers at the tip node. Before a path has formed, the first
//!   `WING_SAMPLE` tensile breaks within `4 h` stand in. The maximum
//!   tangential stress prediction for a closed sliding flaw is 70.5. It is
//!   the initiation angle: taken from the breaks up to the step at which
//!   the wing path first reaches `2 h` from the tip (what it averages over
//!   is then all there), so that later cracking about the tip (a specimen
//!   that goes on to fail) does not change it.
//! * **Wing path**, per tip: the tensile-broken bulk interfaces connected
//!   (through tensile breaks) to those within `2 h` of the tip; its length
//!   (the farthest interface midpoint from the tip, m) and the orientation
//!   of its far half (the principal axis of the midpoints farther than
//!   half that length, in degrees from the x axis, in [0, 180)): a wing
//!   that has turned toward a vertical loading axis ends near 90. The
//!   orientation is taken when the wing first reaches the length of its
//!   flaw (the breaks up to that step), for the same reason; before that,
//!   from the path as it is.
//! * Those steps are found by bisection over the breaks in order, whole
//!   steps at a time: a wing only grows as breaks are added (breaks never
//!   heal).
//! * **Coalescence**: the first step at which broken interfaces connect two
//!   different flaws, and the break modes along the shortest linking path
//!   (tensile, shear or mixed: mixed when neither mode has three quarters).

use std::collections::VecDeque;

use crate::interface::Break;
use crate::model::{Model, SpringState};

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
    /// Farthest reach of the path from the tip, m.
    pub length: f64,
    /// Orientation of the path's far half, degrees from the x axis in
    /// [0, 180); `None` with fewer than three interfaces there. Taken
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

struct Dsu(Vec<u32>);

impl Dsu {
    fn find(&mut self, mut a: u32) -> u32 {
        while self.0[a as usize] != a {
            let p = self.0[self.0[a as usize] as usize];
            self.0[a as usize] = p;
            a = p;
        }
        a
    }
    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.0[ra.max(rb) as usize] = ra.min(rb);
        }
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// The conforming-mesh end nodes of interface `i`.
fn ends(m: &Model, i: usize) -> [u32; 2] {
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
    let h = ifs.length.iter().sum::<f64>() / ifs.len().max(1) as f64;
    let bulk = |b: &&Break| ifs.flaw[b.interface as usize] == u32::MAX;
    let tensile: Vec<&Break> = breaks.iter().filter(bulk).filter(|b| b.mode == SpringState::Tension).collect();

    let near = |b: &Break, r: f64| -> Option<usize> {
        (0..tips.len())
            .filter(|&t| dist(b.pos, tips[t].pos) < r)
            .min_by(|&x, &y| dist(b.pos, tips[x].pos).total_cmp(&dist(b.pos, tips[y].pos)))
    };
    let onset = tensile.iter().find_map(|b| {
        near(b, 3.0 * h).map(|t| Onset { step: b.step, time: b.time, platen_load: b.platen_load, tip: t, pos: b.pos })
    });

    // The wing of tip `t` from the first `k` tensile breaks.
    let wing_at = |t: usize, k: usize| -> Option<Wing> {
        let tip = &tips[t];
        let tensile = &tensile[..k];
        let path = wing_path(m, tensile, tip.pos, 2.0 * h);
        // The start of the path, its first two element sizes; before a
        // path has formed, the first tensile breaks near the tip.
        let mut sample: Vec<[f64; 2]> = path.iter().copied().filter(|&p| dist(p, tip.pos) < 2.0 * h).collect();
        if sample.is_empty() {
            sample = tensile.iter().filter(|b| near(b, 4.0 * h) == Some(t)).take(WING_SAMPLE).map(|b| b.pos).collect();
        }
        if sample.is_empty() {
            return None;
        }
        let c = sample.iter().fold([0.0; 2], |s, p| [s[0] + p[0], s[1] + p[1]]);
        let d = [c[0] / sample.len() as f64 - tip.pos[0], c[1] / sample.len() as f64 - tip.pos[1]];
        let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
        if len == 0.0 {
            return None;
        }
        let cos = (d[0] * tip.outward[0] + d[1] * tip.outward[1]) / len;
        let (length, end_orientation) = path_shape(&path, tip.pos);
        let step = tensile.last().map_or(0, |b| b.step);
        Some(Wing {
            tip: t,
            angle: cos.clamp(-1.0, 1.0).acos().to_degrees(),
            breaks: sample.len(),
            angle_step: step,
            path_interfaces: path.len(),
            length,
            end_orientation,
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
        // The initiation angle: when the wing's path first reaches past
        // the two element sizes its direction is averaged over.
        let grown = |w: &Wing| w.path_interfaces > 0 && w.length >= 2.0 * h;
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

/// Reference midpoints of the tensile-broken bulk interfaces connected,
/// through tensile breaks, to those with an end within `r` of `tip`.
fn wing_path(m: &Model, tensile: &[&Break], tip: [f64; 2], r: f64) -> Vec<[f64; 2]> {
    let n = m.nodes.parent.iter().map(|&p| p as usize + 1).max().unwrap_or(0);
    let mut broken = vec![false; m.interfaces.len()];
    for b in tensile {
        broken[b.interface as usize] = true;
    }
    let mut node_pos = vec![[f64::NAN; 2]; n];
    for (i, &p) in m.nodes.parent.iter().enumerate() {
        node_pos[p as usize] = m.nodes.pos0[i];
    }
    let mut dsu = Dsu((0..n as u32).collect());
    for i in (0..broken.len()).filter(|&i| broken[i]) {
        let [p, q] = ends(m, i);
        dsu.union(p, q);
    }
    let mut roots: Vec<u32> = Vec::new();
    for i in (0..broken.len()).filter(|&i| broken[i]) {
        for p in ends(m, i) {
            if dist(node_pos[p as usize], tip) < r {
                let root = dsu.find(p);
                if !roots.contains(&root) {
                    roots.push(root);
                }
            }
        }
    }
    (0..broken.len())
        .filter(|&i| broken[i] && roots.contains(&dsu.find(ends(m, i)[0])))
        .map(|i| {
            let [p, q] = ends(m, i).map(|v| node_pos[v as usize]);
            [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])]
        })
        .collect()
}

/// Length (farthest point from `tip`) of a wing path and the orientation
/// of its far half, degrees from the x axis in [0, 180).
fn path_shape(path: &[[f64; 2]], tip: [f64; 2]) -> (f64, Option<f64>) {
    let length = path.iter().map(|&p| dist(p, tip)).fold(0.0, f64::max);
    let far: Vec<[f64; 2]> = path.iter().copied().filter(|&p| dist(p, tip) > 0.5 * length).collect();
    if far.len() < 3 {
        return (length, None);
    }
    let k = far.len() as f64;
    let c = far.iter().fold([0.0; 2], |s, p| [s[0] + p[0] / k, s[1] + p[1] / k]);
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in &far {
        let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    // The major axis of the scatter: angle 0.5 atan2(2 sxy, sxx - syy).
    let deg = (0.5 * (2.0 * sxy).atan2(sxx - syy)).to_degrees();
    (length, Some(deg.rem_euclid(180.0)))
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
