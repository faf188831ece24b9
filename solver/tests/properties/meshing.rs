//! Scenes and meshing: any valid specimen with flaws, written as a scene
//! file, passes validation and meshes ([`fdem::mesh::generate`]) into
//! counter-clockwise triangles that keep the minimum angle asked for,
//! cover the specimen less its slots, and whose flaw edges are exactly the
//! mesh edges on the slits. Above 20.7 degrees, where refinement cannot
//! promise the angle, the mesher may instead report the angle it reached
//! (a case in `meshing.proptest-regressions` does: 25.07 degrees against
//! 28.5, two slits 0.3 element sizes from the specimen's edges).
//!
//! Specimens are valid by construction: up to three flaws, each in its own
//! column of the specimen (at least four element sizes wide), inside it by
//! at least 0.3 element sizes, so flaws are at least 0.6 element sizes
//! apart and 0.3 from the edges (the rules ask for a quarter); lengths
//! from one element size to what fits at their angle; slots 0.1 to 0.5
//! element sizes wide.

use std::collections::HashMap;
use std::path::Path;

use fdem::MeshError;
use fdem::geometry::point_segment_distance;
use fdem::mesh::explode::explode;
use fdem::mesh::generate::specimen;
use fdem::mesh::{ConformingMesh, edge_key};
use fdem::model::SpringState;
use fdem::scene::{MeshSource, Scene};
use proptest::prelude::*;

use crate::{config, log_uniform};

#[derive(Debug, Clone)]
struct FlawSpec {
    center: [f64; 2],
    length: f64,
    angle_deg: f64,
    width: f64,
}

impl FlawSpec {
    fn tips(&self) -> [[f64; 2]; 2] {
        let (s, c) = self.angle_deg.to_radians().sin_cos();
        let h = 0.5 * self.length;
        [[self.center[0] - h * c, self.center[1] - h * s], [self.center[0] + h * c, self.center[1] + h * s]]
    }
}

#[derive(Debug, Clone)]
struct SpecimenSpec {
    width: f64,
    height: f64,
    h: f64,
    min_angle: f64,
    flaws: Vec<FlawSpec>,
}

impl SpecimenSpec {
    fn toml(&self) -> String {
        let mut s = format!(
            "[geometry]\nwidth = {:?}\nheight = {:?}\nelement_size = {:?}\nmin_angle = {:?}\n",
            self.width, self.height, self.h, self.min_angle
        );
        for f in &self.flaws {
            s += &format!(
                "[[geometry.flaw]]\ncenter = [{:?}, {:?}]\nlength = {:?}\nangle = {:?}\nwidth = {:?}\n",
                f.center[0], f.center[1], f.length, f.angle_deg, f.width
            );
        }
        s + "[material]\nyoungs_modulus = 20e9\npoisson_ratio = 0.25\ndensity = 2700.0\nplane = \"strain\"\n\
             [interface]\nnormal_stiffness = { times_e = 5.0 }\nshear_stiffness = { times_e = 5.0 }\n\
             tensile_strength = 2e4\ncohesion = 1e5\nfriction = 0.2\n[time]\nsteps = 1\n"
    }
}

/// One flaw in the column `[x0, x1] x [0, height]`, from fractions in
/// [0, 1]: its angle, length, width (0 for a slit) and place.
fn flaw_in(
    x0: f64,
    x1: f64,
    height: f64,
    h: f64,
    (angle, len, slot, px, py): (f64, f64, Option<f64>, f64, f64),
) -> FlawSpec {
    let m = 0.3 * h;
    let (cw, ch) = (x1 - x0 - 2.0 * m, height - 2.0 * m);
    let angle_deg = 180.0 * angle;
    let (s, c) = angle_deg.to_radians().sin_cos();
    let (s, c) = (s.abs(), c.abs());
    let width = slot.map_or(0.0, |u| h * (0.1 + 0.4 * u));
    // The slot's box: (length |cos| + width |sin|) by (length |sin| + width |cos|).
    let fit_x = if c > 0.0 { (cw - width * s) / c } else { f64::INFINITY };
    let fit_y = if s > 0.0 { (ch - width * c) / s } else { f64::INFINITY };
    let longest = fit_x.min(fit_y);
    let length = h + len * (longest - h);
    let (ex, ey) = (0.5 * (length * c + width * s), 0.5 * (length * s + width * c));
    let center = [x0 + m + ex + px * (cw - 2.0 * ex), m + ey + py * (ch - 2.0 * ey)];
    FlawSpec { center, length, angle_deg, width }
}

fn specimen_spec() -> impl Strategy<Value = SpecimenSpec> {
    let flaw =
        (0.0..1.0f64, 0.0..=1.0f64, prop_oneof![Just(None), (0.0..=1.0f64).prop_map(Some)], 0.0..=1.0f64, 0.0..=1.0f64);
    (
        log_uniform(0.05, 1.0),
        log_uniform(0.5, 2.0),
        log_uniform(60.0, 500.0),
        prop_oneof![Just(30.0), Just(25.0), 5.0..=30.0f64],
        prop::collection::vec(flaw, 0..=3),
    )
        .prop_map(|(width, aspect, elements, min_angle, flaws)| {
            let height = aspect * width;
            let k = flaws.len().max(1) as f64;
            // Elements of about `elements` equilateral triangles, but at least
            // four element sizes across each column and the height.
            let h = (width * height / (elements * 3f64.sqrt() / 4.0)).sqrt().min(width / (4.0 * k)).min(height / 4.0);
            let col = width / k;
            let flaws = flaws
                .into_iter()
                .enumerate()
                .map(|(i, f)| flaw_in(i as f64 * col, (i + 1) as f64 * col, height, h, f))
                .collect();
            SpecimenSpec { width, height, h, min_angle, flaws }
        })
}

fn length(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[0] - a[0]).hypot(b[1] - a[1])
}

/// Inner angles of a triangle, degrees.
fn min_angle(p: [[f64; 2]; 3]) -> f64 {
    (0..3)
        .map(|k| {
            let (a, b, c) = (p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
            let (u, v) = ([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
            (u[0] * v[1] - u[1] * v[0]).abs().atan2(u[0] * v[0] + u[1] * v[1]).to_degrees()
        })
        .fold(180.0, f64::min)
}

/// The summed length of `edges` of `mesh`.
fn total_length(mesh: &ConformingMesh, edges: &[[u32; 2]]) -> f64 {
    edges.iter().map(|&[a, b]| length(mesh.points[a as usize], mesh.points[b as usize])).sum()
}

/// Every edge of the mesh with the number of triangles that have it.
fn edges(mesh: &ConformingMesh) -> HashMap<[u32; 2], usize> {
    let mut map = HashMap::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            *map.entry(edge_key(t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    map
}

/// Ruppert refinement provably reaches minimum angles up to about 20.7
/// degrees (with no small input angles, which these specimens have not);
/// above that the mesher may end short of the angle and says so.
const GUARANTEED_ANGLE: f64 = 20.7;

/// The mesh of a valid specimen; `None` when the mesher reports that it did
/// not reach a minimum angle above [`GUARANTEED_ANGLE`] (checked to be a
/// true report: the angle it names is below the one asked).
fn mesh_of(spec: &SpecimenSpec) -> Result<Option<ConformingMesh>, TestCaseError> {
    let scene = Scene::from_toml(&spec.toml(), "generated", Path::new("."))
        .map_err(|e| TestCaseError::fail(format!("a valid specimen was refused: {e}\n{}", spec.toml())))?;
    let MeshSource::Generated(s) = &scene.mesh else {
        return Err(TestCaseError::fail("not a generated mesh"));
    };
    prop_assert_eq!(s.flaws.len(), spec.flaws.len());
    match specimen(s) {
        Ok(mesh) => Ok(Some(mesh)),
        Err(MeshError::AngleNotReached { reached, asked }) if spec.min_angle > GUARANTEED_ANGLE => {
            prop_assert!(reached < asked && asked == spec.min_angle, "{} against {}", reached, asked);
            Ok(None)
        }
        Err(e) => Err(TestCaseError::fail(format!("meshing failed: {e}"))),
    }
}

proptest! {
    #![proptest_config(config(192))]

    /// Every valid specimen meshes; every triangle is counter-clockwise
    /// with a positive area and at least the minimum angle asked for
    /// (angles computed here to 1e-12 degrees); together they cover the
    /// specimen less its slots (to the round-off of a sum of areas), and
    /// the four sides carry groups of their full lengths.
    #[test]
    fn every_valid_specimen_meshes_into_good_triangles(spec in specimen_spec()) {
        let Some(mesh) = mesh_of(&spec)? else { return Ok(()) };
        let mut area = 0.0;
        let mut worst = 180.0f64;
        for t in &mesh.triangles {
            let p = t.map(|v| mesh.points[v as usize]);
            let a2 = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]);
            prop_assert!(a2 > 0.0, "triangle {:?} has area {:e}", t, 0.5 * a2);
            area += 0.5 * a2;
            worst = worst.min(min_angle(p));
        }
        prop_assert!(worst >= spec.min_angle - 1e-9, "smallest angle {} deg, asked for {} deg ({} triangles)",
            worst, spec.min_angle, mesh.triangles.len());
        let holes: f64 = spec.flaws.iter().map(|f| f.length * f.width).sum();
        let expected = spec.width * spec.height - holes;
        prop_assert!((area - expected).abs() <= 1e-12 * mesh.triangles.len() as f64 * expected,
            "area {} vs {}", area, expected);
        let sides = [("bottom", spec.width), ("right", spec.height), ("top", spec.width), ("left", spec.height)];
        for (name, side) in sides {
            let g = mesh.group(name).expect("the four sides");
            let l = total_length(&mesh, &g.edges);
            prop_assert!(
                (l - side).abs() <= 1e-12 * side * g.edges.len() as f64,
                "{} is {} long, not {}", name, l, side
            );
        }
    }

    /// The flaw edges are exactly the constrained ones: for a slit, the
    /// interior mesh edges with both ends on its segment (to 1e-9 of the
    /// specimen size) are the mesh's flaw edges of that flaw, they run from
    /// tip to tip (the tips are nodes and the lengths add up to the flaw's),
    /// and they, and nothing else, start broken in the exploded model. For a
    /// slot, the outline's edges are its group, one triangle each, of the
    /// slot's perimeter, and no triangle lies inside it.
    #[test]
    fn flaw_edges_are_exactly_the_constrained_ones(spec in specimen_spec()) {
        let Some(mesh) = mesh_of(&spec)? else { return Ok(()) };
        let near = 1e-9 * spec.width.max(spec.height);
        let on = |p: [f64; 2], a: [f64; 2], b: [f64; 2]| point_segment_distance(p, a, b) <= near;
        let all = edges(&mesh);
        let mut listed: HashMap<[u32; 2], u32> = HashMap::new();
        for &([a, b], f) in &mesh.flaw_edges {
            prop_assert!(listed.insert(edge_key(a, b), f).is_none(), "flaw edge {:?} listed twice", [a, b]);
        }
        for (i, f) in spec.flaws.iter().enumerate() {
            let [ta, tb] = f.tips();
            if f.width == 0.0 {
                let mut found: Vec<[u32; 2]> = all
                    .keys()
                    .filter(|&&[a, b]| on(mesh.points[a as usize], ta, tb) && on(mesh.points[b as usize], ta, tb))
                    .copied()
                    .collect();
                found.sort_unstable();
                let mut mine: Vec<[u32; 2]> = listed.iter().filter(|&(_, &g)| g == i as u32).map(|(&e, _)| e).collect();
                mine.sort_unstable();
                prop_assert_eq!(&found, &mine, "flaw {}: edges on the slit vs flaw edges", i);
                for e in &found {
                    prop_assert_eq!(all[e], 2, "slit edge {:?} is not interior", e);
                }
                let total = total_length(&mesh, &found);
                prop_assert!(
                    (total - f.length).abs() <= 1e-9 * f.length,
                    "flaw {}: edges {} long, flaw {}", i, total, f.length
                );
                for tip in [ta, tb] {
                    let node = mesh.points.iter().any(|&p| length(p, tip) <= 1e-9 * f.length);
                    prop_assert!(node, "flaw {}: no node at tip {:?}", i, tip);
                }
            } else {
                let name = format!("flaw{i}");
                let g = mesh.group(&name).ok_or_else(|| TestCaseError::fail(format!("no group {name}")))?;
                let perimeter = total_length(&mesh, &g.edges);
                let expected = 2.0 * (f.length + f.width);
                prop_assert!(
                    (perimeter - expected).abs() <= 1e-9 * expected,
                    "slot {}: outline {} long, not {}", i, perimeter, expected
                );
                for &[a, b] in &g.edges {
                    prop_assert_eq!(all[&edge_key(a, b)], 1, "slot edge {:?} has a triangle on both sides", [a, b]);
                }
                prop_assert!(listed.values().all(|&g| g != i as u32), "slot {} has slit edges", i);
                let (s, c) = f.angle_deg.to_radians().sin_cos();
                for t in &mesh.triangles {
                    let p = t.map(|v| mesh.points[v as usize]);
                    let cen = [
                        (p[0][0] + p[1][0] + p[2][0]) / 3.0 - f.center[0],
                        (p[0][1] + p[1][1] + p[2][1]) / 3.0 - f.center[1],
                    ];
                    let (along, across) = (cen[0] * c + cen[1] * s, -cen[0] * s + cen[1] * c);
                    let inside = along.abs() < 0.5 * f.length && across.abs() < 0.5 * f.width;
                    prop_assert!(!inside, "triangle {:?} inside slot {}", t, i);
                }
            }
        }
        let model = explode(&mesh);
        let ifs = &model.interfaces;
        let flawed = (0..ifs.len()).filter(|&i| ifs.state[i] == [SpringState::Flaw; 2]).count();
        prop_assert_eq!(flawed, mesh.flaw_edges.len());
        for i in 0..ifs.len() {
            let is_flaw = ifs.flaw[i] != u32::MAX;
            prop_assert_eq!(is_flaw, ifs.state[i] == [SpringState::Flaw; 2]);
            let key = edge_key(model.nodes.parent[ifs.a[i][0] as usize], model.nodes.parent[ifs.a[i][1] as usize]);
            prop_assert_eq!(listed.get(&key).copied(), is_flaw.then_some(ifs.flaw[i]), "interface {}", i);
        }
    }
}
