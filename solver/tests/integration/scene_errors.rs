//! Bad scene files: every kind of mistake gives an `Err` (never a panic)
//! whose message names the file, the key and the reason.
//!
//! Each test starts from [`BASE`], a small valid scene modelled on the
//! embedded `single-flaw.toml` (coarser, `element_size = 0.01`, so meshing
//! takes milliseconds), changes one thing, and checks the exact
//! [`SceneError`] variant and the fragments of its message. Mistakes that
//! only show on the mesh (conflicting velocities at a corner, an unstable
//! `time.dt`, a missing or unknown gmsh file or edge group) go through
//! [`fdem::run::build`]; the rest through [`Scene::from_toml`] alone.
//! [`base_scene_validates_and_builds`] makes sure the base is valid, so the
//! other tests fail for the reason they name.

use std::path::{Path, PathBuf};

use super::errors;
use fdem::error::{MeshError, SceneError};
use fdem::run::build;
use fdem::scene::MeshSource;
use fdem::{Scene, Simulation};

/// The name given to every scene text, which every error must repeat.
const ORIGIN: &str = "bad.toml";

/// A small valid scene: `single-flaw.toml` with `element_size = 0.01`
/// (about 700 triangles) and 100 steps; the same base as the bad-input
/// suite's scene cases and scene fuzzing.
const BASE: &str = include_str!("../bad_input/corpus/base.toml");

/// The `[geometry]` section of [`BASE`] with its flaw, to swap for `[gmsh]`.
const GEOMETRY: &str = r#"[geometry]
width = 0.1
height = 0.2
element_size = 0.01
min_angle = 25.0

[[geometry.flaw]]
center = [0.05, 0.1]
length = 0.03
angle = 45.0
"#;

/// The unit square in gmsh MSH 4.1: two counter-clockwise triangles,
/// physical curves `bottom`, `right`, `top`, `left` and the surface `rock`.
const SQUARE_MSH: &str = include_str!("../data/square.msh");

/// Parse and validate scene text, relative paths from the current folder.
fn load(text: &str) -> Result<Scene, SceneError> {
    Scene::from_toml(text, ORIGIN, Path::new("."))
}

/// [`BASE`] with the one occurrence of `from` replaced by `to`.
fn edited(from: &str, to: &str) -> String {
    assert_eq!(BASE.matches(from).count(), 1, "`{from}` must occur exactly once in BASE");
    BASE.replacen(from, to, 1)
}

/// The 1-based number of the first line of `text` that contains `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap_or_else(|| panic!("`{needle}` not in the scene text")) + 1
}

/// The stability limit of the base scene's mesh, s.
fn base_limit() -> f64 {
    let scene = load(BASE).expect("the base scene is valid");
    let (_, sim) = build(&scene).unwrap_or_else(|e| panic!("the base scene builds: {e}"));
    sim.params().step.limit
}

/// Validate and build; the error of whichever stage fails.
fn load_and_build(text: &str) -> Result<Simulation, SceneError> {
    let scene = load(text)?;
    build(&scene).map(|(_, sim)| sim)
}

/// Expect a TOML parser error naming `ORIGIN`, the line `line` and every
/// fragment; returns the message.
fn assert_parse(result: Result<Scene, SceneError>, line: usize, fragments: &[&str]) -> String {
    let err = match result {
        Err(e) => e,
        Ok(s) => panic!("expected a parse error, the scene validated: {s:?}"),
    };
    let shown = err.to_string();
    match &err {
        SceneError::Parse { file, message } => {
            assert_eq!(file, ORIGIN, "{shown}");
            assert!(message.contains(&format!("line {line},")), "no `line {line}` in: {shown}");
            for f in fragments {
                assert!(message.contains(f), "no `{f}` in: {shown}");
            }
        }
        other => panic!("expected SceneError::Parse, got {other:?}"),
    }
    assert!(shown.starts_with(&format!("{ORIGIN}: TOML parse error at line {line},")), "{shown}");
    shown
}

/// Expect a range or consistency error for `key` whose reason holds every
/// fragment; returns the message.
fn assert_invalid<T: std::fmt::Debug>(result: Result<T, SceneError>, key: &str, fragments: &[&str]) -> String {
    errors::assert_invalid(ORIGIN, result, key, fragments)
}

/// Write [`SQUARE_MSH`] into a fresh folder of the test target's scratch
/// space and return the folder.
fn square_mesh_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("scene_errors").join(name);
    std::fs::create_dir_all(&dir).expect("create the scratch folder");
    std::fs::write(dir.join("square.msh"), SQUARE_MSH).expect("write the mesh file");
    dir
}

#[test]
fn base_scene_validates_and_builds() {
    let scene = load(BASE).unwrap_or_else(|e| panic!("the base scene must validate: {e}"));
    assert_eq!(scene.origin, ORIGIN);
    match &scene.mesh {
        MeshSource::Generated(s) => {
            assert_eq!((s.width, s.height, s.element_size), (0.1, 0.2, 0.01));
            assert_eq!(s.flaws.len(), 1);
        }
        other => panic!("expected the built-in specimen, got {other:?}"),
    }
    assert_eq!(scene.boundaries.len(), 2);
    assert_eq!(scene.time.dt, None);

    let (mesh, sim) = build(&scene).unwrap_or_else(|e| panic!("the base scene must build: {e}"));
    assert!(!mesh.triangles.is_empty());
    assert!(mesh.triangles.len() < 5_000, "element_size 0.01 should give a small mesh");
    let names: Vec<&str> = mesh.groups.iter().map(|g| g.name.as_str()).collect();
    for edge in ["bottom", "right", "top", "left"] {
        assert!(names.contains(&edge), "no edge group `{edge}` in {names:?}");
    }
    assert!(sim.params().step.limit.is_finite() && sim.params().step.limit > 0.0);
    assert_eq!(sim.params().step.dt, 0.9 * sim.params().step.limit);
}

#[test]
fn toml_syntax_error_names_the_line() {
    let text = edited("density = 2700.0", "density 2700.0");
    let line = line_of(&text, "density 2700.0");
    assert_parse(load(&text), line, &["density 2700.0", "expected `=`"]);
}

#[test]
fn misspelt_key_is_an_unknown_field() {
    let text = edited("youngs_modulus = 20e9", "youngs_modulos = 20e9");
    let line = line_of(&text, "youngs_modulos");
    assert_parse(load(&text), line, &["unknown field `youngs_modulos`", "expected one of `youngs_modulus`"]);
}

#[test]
fn missing_density_is_a_missing_field() {
    let text = edited("density = 2700.0\n", "");
    // The parser points at the table that lacks the key.
    let line = line_of(&text, "[material]");
    assert_parse(load(&text), line, &["[material]", "missing field `density`"]);
}

#[test]
fn string_for_a_number_is_a_wrong_type() {
    let text = edited("width = 0.1", "width = \"wide\"");
    let line = line_of(&text, "width = \"wide\"");
    assert_parse(load(&text), line, &["width = \"wide\"", "invalid type: string \"wide\", expected f64"]);
}

#[test]
fn zero_youngs_modulus() {
    let text = edited("youngs_modulus = 20e9", "youngs_modulus = 0.0");
    assert_invalid(load(&text), "material.youngs_modulus", &["must be > 0, got 0"]);
}

#[test]
fn negative_youngs_modulus() {
    let text = edited("youngs_modulus = 20e9", "youngs_modulus = -20e9");
    assert_invalid(load(&text), "material.youngs_modulus", &["must be > 0, got -2e10"]);
}

#[test]
fn infinite_youngs_modulus() {
    let text = edited("youngs_modulus = 20e9", "youngs_modulus = inf");
    assert_invalid(load(&text), "material.youngs_modulus", &["must be a finite number, got inf"]);
}

#[test]
fn poisson_ratio_of_one_half() {
    let text = edited("poisson_ratio = 0.25", "poisson_ratio = 0.5");
    assert_invalid(load(&text), "material.poisson_ratio", &["must lie in (-1, 0.5)", "got 0.5"]);
}

#[test]
fn poisson_ratio_below_minus_one() {
    let text = edited("poisson_ratio = 0.25", "poisson_ratio = -1.2");
    assert_invalid(load(&text), "material.poisson_ratio", &["must lie in (-1, 0.5)", "got -1.2"]);
}

#[test]
fn unknown_plane() {
    let text = edited("plane = \"strain\"", "plane = \"3d\"");
    assert_invalid(load(&text), "material.plane", &["must be \"strain\" or \"stress\"", "got \"3d\""]);
}

#[test]
fn flaw_reaching_outside_the_specimen() {
    // A 3 cm flaw at 45 degrees centred 1 cm from the right edge: its upper
    // tip is at (0.1006, 0.1106).
    let text = edited("center = [0.05, 0.1]", "center = [0.09, 0.1]");
    assert_invalid(
        load(&text),
        "geometry.flaw[0]",
        &[
            "reaches (0.1006, 0.1106)",
            "outside the specimen (0, 0.1) x (0, 0.2)",
            "within a quarter element size (0.0025 m) of its edge",
        ],
    );
}

#[test]
fn two_flaws_crossing() {
    let second = "[[geometry.flaw]]\ncenter = [0.05, 0.1]\nlength = 0.03\nangle = -45.0\n\n[material]";
    let text = edited("[material]", second);
    assert_invalid(
        load(&text),
        "geometry.flaw[1]",
        &["crosses or touches geometry.flaw[0]", "quarter element size, 2.500e-3 m"],
    );
}

#[test]
fn element_size_too_small() {
    let text = edited("element_size = 0.01", "element_size = 1e-5");
    assert_invalid(
        load(&text),
        "geometry.element_size",
        &["must lie in [9.611e-5, 1.000e-1] m", "at most 5e6 elements", "got 0.00001"],
    );
}

#[test]
fn both_geometry_and_gmsh() {
    let text = format!("{BASE}\n[gmsh]\nfile = \"specimen.msh\"\n");
    assert_invalid(load(&text), "geometry / gmsh", &["give either [geometry] or [gmsh], not both"]);
}

#[test]
fn neither_geometry_nor_gmsh() {
    let text = edited(GEOMETRY, "");
    assert_invalid(load(&text), "geometry / gmsh", &["missing", "[geometry] section", "[gmsh] section"]);
}

#[test]
fn unknown_boundary_kind() {
    let text = edited("kind = \"roller\"", "kind = \"fixd\"");
    let line = line_of(&text, "kind = \"fixd\"");
    assert_parse(
        load(&text),
        line,
        &["unknown variant `fixd`", "expected one of `fixed`, `roller`, `velocity`, `traction`"],
    );
}

#[test]
fn unknown_roller_axis() {
    let text = edited("fix = \"y\"", "fix = \"z\"");
    assert_invalid(load(&text), "boundary[0].fix", &["must be \"x\" or \"y\"", "got \"z\""]);
}

#[test]
fn boundary_edge_not_on_the_builtin_specimen() {
    let text = edited("edge = \"top\"", "edge = \"side\"");
    assert_invalid(
        load(&text),
        "boundary[1].edge",
        &["edges \"bottom\", \"right\", \"top\", \"left\"", "got \"side\""],
    );
}

#[test]
fn velocity_boundary_without_components() {
    let text = edited("vy = -1e-5\n", "");
    assert_invalid(load(&text), "boundary[1].vx", &["a velocity boundary needs `vx`, `vy` or both"]);
}

#[test]
fn stiffness_with_both_value_and_times_e() {
    let text = edited("normal_stiffness = { value = 100e9 }", "normal_stiffness = { value = 100e9, times_e = 50.0 }");
    assert_invalid(load(&text), "interface.normal_stiffness", &["give exactly one of `value`", "or `times_e`"]);
}

#[test]
fn damping_alpha_above_one() {
    let text = edited("alpha = 0.8", "alpha = 1.5");
    assert_invalid(load(&text), "damping.alpha", &["must lie in [0, 1), got 1.5"]);
}

#[test]
fn damping_mean_below_one_step() {
    let text = edited("alpha = 0.8", "alpha = 0.8\nmean_steps = 0.5");
    assert_invalid(load(&text), "damping.mean_steps", &["must lie in [1, 1e9] steps, got 0.5"]);
}

#[test]
fn damping_mean_not_finite() {
    let text = edited("alpha = 0.8", "alpha = 0.8\nmean_steps = nan");
    assert_invalid(load(&text), "damping.mean_steps", &["finite"]);
}

#[test]
fn damping_kind_unknown() {
    let text = edited("alpha = 0.8", "kind = \"viscous\"");
    assert_invalid(load(&text), "damping.kind", &["must be \"local\" or \"kinetic\", got \"viscous\""]);
}

#[test]
fn kinetic_damping_with_a_coefficient() {
    let text = edited("alpha = 0.8", "kind = \"kinetic\"\nalpha = 0.8");
    assert_invalid(load(&text), "damping.alpha", &["local damping only", "remove it"]);
    let text = edited("alpha = 0.8", "kind = \"kinetic\"\nmean_steps = 1000");
    assert_invalid(load(&text), "damping.mean_steps", &["local damping only"]);
}

#[test]
fn a_search_outside_kinetic_damping_or_out_of_range() {
    let text = edited("alpha = 0.8", "alpha = 0.8\nsearch = 3");
    assert_invalid(load(&text), "damping.search", &["kinetic damping only", "remove it"]);
    for (depth, shown) in [("0", "got 0"), ("9", "got 9"), ("-2", "got -2")] {
        let text = edited("alpha = 0.8", &format!("kind = \"kinetic\"\nsearch = {depth}"));
        assert_invalid(load(&text), "damping.search", &["must lie in [1, 8] motions", shown]);
    }
    let text = edited("alpha = 0.8", "kind = \"kinetic\"\nsearch = 2.5");
    assert!(load(&text).is_err(), "a fractional search depth is refused");
}

#[test]
fn a_search_is_set_from_the_scene_with_or_without_checkpoints() {
    for extra in ["", "\n[output]\ncheckpoint_every = 1000\n"] {
        let text = format!("{}{extra}", edited("alpha = 0.8", "kind = \"kinetic\"\nsearch = 3"));
        let scene = load(&text).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(scene.damping_search, Some(3));
        let sim = load_and_build(&text).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(sim.search.as_ref().map(|s| s.depth()), Some(3));
    }
}

#[test]
fn time_mass_unknown() {
    let text = edited("steps = 100", "steps = 100\nmass = \"lumped\"");
    assert_invalid(load(&text), "time.mass", &["must be \"uniform\" or \"nodal\", got \"lumped\""]);
}

/// Nodal masses and kinetic damping build: the step and its limit are the
/// uniform-mass scene's (the masses are set to it), no node is heavier,
/// and the frames carry no velocity by default (the masses are
/// fictitious).
#[test]
fn nodal_masses_and_kinetic_damping_build() {
    let physical = |text: String| text.replacen("density_scale = 1e6", "density_scale = 1", 1);
    let uniform = load(&physical(edited("alpha = 0.8", "alpha = 0.0"))).unwrap();
    assert!(uniform.output.velocity, "the physical mass: velocities in the frames");
    let (_, uniform) = build(&uniform).unwrap();
    let text = edited("alpha = 0.8", "kind = \"kinetic\"").replacen("steps = 100", "steps = 100\nmass = \"nodal\"", 1);
    let scene = load(&physical(text)).unwrap();
    assert!(!scene.output.velocity, "fictitious masses: no velocities by default");
    let (_, sim) = build(&scene).unwrap();
    assert_eq!(sim.params().damping, fdem::dynamics::damping::Damping::Kinetic);
    assert_eq!(sim.params().step, uniform.params().step);
    let (m, m0) = (&sim.model.nodes.mass, &uniform.model.nodes.mass);
    assert!(m.iter().zip(m0).all(|(a, b)| a <= b), "no node heavier");
    assert!(m.iter().zip(m0).any(|(a, b)| *a < 0.9 * b), "the larger elements' nodes lighter");
}

#[test]
fn zero_time_steps() {
    let text = edited("steps = 100", "steps = 0");
    assert_invalid(load(&text), "time.steps", &["must lie in [1, 1e10], got 0"]);
}

#[test]
fn unknown_unstable_dt_policy() {
    let text = edited("steps = 100", "steps = 100\nunstable_dt = \"ignore\"");
    assert_invalid(load(&text), "time.unstable_dt", &["must be \"error\" or \"clamp\"", "got \"ignore\""]);
}

#[test]
fn unknown_initial_velocity() {
    let text = edited("steps = 100", "steps = 100\ninitial_velocity = \"moving\"");
    assert_invalid(load(&text), "time.initial_velocity", &["must be \"rest\" or \"uniaxial\"", "got \"moving\""]);
}

#[test]
fn uniaxial_start_without_two_platens() {
    // Only the bottom roller prescribes a y velocity once the top platen
    // pushes sideways instead.
    let text =
        edited("steps = 100", "steps = 100\ninitial_velocity = \"uniaxial\"").replacen("vy = -1e-5", "vx = 1e-5", 1);
    let scene = load(&text).unwrap_or_else(|e| panic!("the platens are checked only on the mesh: {e}"));
    assert_invalid(build(&scene).map(|(_, sim)| sim), "time.initial_velocity", &["two heights (two platens)"]);
}

#[test]
fn uniaxial_start_with_platens_that_do_not_strain() {
    let text =
        edited("steps = 100", "steps = 100\ninitial_velocity = \"uniaxial\"").replacen("vy = -1e-5", "vy = 0.0", 1);
    let scene = load(&text).unwrap_or_else(|e| panic!("the platens are checked only on the mesh: {e}"));
    assert_invalid(build(&scene).map(|(_, sim)| sim), "time.initial_velocity", &["prescribe no strain"]);
}

#[test]
fn zero_output_interval() {
    let text = format!("{BASE}\n[output]\nevery = 0\n");
    assert_invalid(load(&text), "output.every", &["must be >= 1"]);
}

#[test]
fn conflicting_velocities_where_two_edges_meet() {
    let right = "[[boundary]]\nedge = \"right\"\nkind = \"velocity\"\nvy = 1e-5\n\n[damping]";
    let text = edited("[damping]", right);
    let scene = load(&text).unwrap_or_else(|e| panic!("the conflict shows only on the mesh: {e}"));
    let shown = assert_invalid(
        build(&scene).map(|(_, sim)| sim),
        "boundary[2]",
        &["prescribes the y velocity 0.00001 m/s", "the two edges meet there"],
    );
    // The right edge meets the bottom roller (vy = 0) at (0.1, 0) and the
    // top platen (vy = -1e-5) at (0.1, 0.2): whichever corner comes first,
    // the message names that boundary, its velocity and the corner.
    let bottom = "boundary[0] already holds at 0 m/s (at (0.1000, 0.0000))";
    let top = "boundary[1] already holds at -0.00001 m/s (at (0.1000, 0.2000))";
    assert!(shown.contains(bottom) || shown.contains(top), "{shown}");
}

#[test]
fn dt_above_the_stability_limit() {
    let limit = base_limit();
    let text = edited("steps = 100", "steps = 100\ndt = 1.0");
    let scene = load(&text).unwrap_or_else(|e| panic!("the step is checked only on the mesh: {e}"));
    assert_eq!(scene.time.dt, Some(1.0));
    let stated = format!("above the stability limit {limit:.4e} s");
    let advice = format!("use at most {limit:.4e} s");
    assert_invalid(build(&scene).map(|(_, sim)| sim), "time.dt", &["time step 1.0000e0 s", &stated, &advice]);

    // A step below the limit is taken as given.
    let half = 0.5 * limit;
    let text = edited("steps = 100", &format!("steps = 100\ndt = {half:e}"));
    let sim = load_and_build(&text).unwrap_or_else(|e| panic!("dt = {half:e} is stable: {e}"));
    assert_eq!(sim.params().step.dt, half);
}

#[test]
fn dt_above_the_stability_limit_clamped() {
    let text = edited("steps = 100", "steps = 100\ndt = 1.0\nunstable_dt = \"clamp\"");
    let sim = load_and_build(&text).unwrap_or_else(|e| panic!("`clamp` must accept the scene: {e}"));
    let p = sim.params().step;
    assert!(p.dt > 0.0 && p.dt <= p.limit, "dt {:e} s, limit {:e} s", p.dt, p.limit);
    assert_eq!(p.limit, base_limit());
}

#[test]
fn gmsh_file_missing() {
    let text = edited(GEOMETRY, "[gmsh]\nfile = \"no-such-mesh.msh\"\n");
    let scene = load(&text).unwrap_or_else(|e| panic!("the file is read only when meshing: {e}"));
    let err = match build(&scene) {
        Err(e) => e,
        Ok(_) => panic!("a missing mesh file must be an error"),
    };
    let shown = err.to_string();
    match &err {
        SceneError::Mesh { file, source: MeshError::Read { file: mesh_file, .. } } => {
            assert_eq!(file, ORIGIN);
            assert_eq!(mesh_file, &Path::new(".").join("no-such-mesh.msh"));
        }
        other => panic!("expected SceneError::Mesh with a read error, got {other:?}"),
    }
    assert!(shown.starts_with(&format!("{ORIGIN}: cannot read mesh file ")), "{shown}");
    assert!(shown.contains("no-such-mesh.msh"), "{shown}");
}

#[test]
fn gmsh_boundary_edge_not_in_the_mesh() {
    let dir = square_mesh_dir("unknown-edge");
    let gmsh = edited(GEOMETRY, "[gmsh]\nfile = \"square.msh\"\n");
    // The same scene with the mesh's own group names builds.
    let scene = Scene::from_toml(&gmsh, ORIGIN, &dir).unwrap_or_else(|e| panic!("gmsh base validates: {e}"));
    build(&scene).unwrap_or_else(|e| panic!("gmsh base builds: {e}"));

    let text = gmsh.replacen("edge = \"top\"", "edge = \"side\"", 1);
    // Only the mesh knows its edge groups: validation passes, building fails.
    let scene = Scene::from_toml(&text, ORIGIN, &dir).unwrap_or_else(|e| panic!("{e}"));
    assert_invalid(
        build(&scene).map(|(_, sim)| sim),
        "boundary[1].edge",
        &["the mesh has no edge group \"side\"", "[\"bottom\", \"right\", \"top\", \"left\"]"],
    );
}

#[test]
fn flaw_shorter_than_an_element() {
    let text = edited("length = 0.03", "length = 1e-9");
    assert_invalid(load(&text), "geometry.flaw[0].length", &["at least the element size 0.01 m", "got 1e-9"]);
}

#[test]
fn slot_thinner_than_a_tenth_of_an_element() {
    let text = edited("angle = 45.0", "angle = 45.0\nwidth = 1e-9");
    assert_invalid(load(&text), "geometry.flaw[0].width", &["at least a tenth of the element size", "got 1e-9"]);
}

#[test]
fn dt_error_names_its_key_once() {
    let text = edited("steps = 100", "steps = 100\ndt = 1.0");
    let msg = build(&load(&text).unwrap()).map(|_| ()).unwrap_err().to_string();
    assert_eq!(msg.matches("key `time.dt`").count(), 1, "{msg}");
}

#[test]
fn unknown_interface_law() {
    let text = edited("cohesion = 100e3", "cohesion = 100e3\nlaw = \"plastic\"");
    assert_invalid(load(&text), "interface.law", &["must be \"brittle\" or \"softening\"", "got \"plastic\""]);
}

#[test]
fn fracture_energy_without_the_softening_law() {
    let text = edited("cohesion = 100e3", "cohesion = 100e3\nfracture_energy = 10.0");
    assert_invalid(load(&text), "interface.fracture_energy", &["is for `law = \"softening\"`"]);
}

#[test]
fn softening_law_without_its_fracture_energy() {
    let text = edited("cohesion = 100e3", "cohesion = 100e3\nlaw = \"softening\"");
    assert_invalid(load(&text), "interface.fracture_energy", &["needs its mode I fracture energy G_I (J/m^2)"]);
}

#[test]
fn softening_fracture_energies_out_of_range() {
    let text = edited("cohesion = 100e3", "cohesion = 100e3\nlaw = \"softening\"\nfracture_energy = -1.0");
    assert_invalid(load(&text), "interface.fracture_energy", &["must be > 0", "got -1"]);
    let text = edited(
        "cohesion = 100e3",
        "cohesion = 100e3\nlaw = \"softening\"\nfracture_energy = 1.0\nfracture_energy_shear = 0.0",
    );
    assert_invalid(load(&text), "interface.fracture_energy_shear", &["must be > 0", "got 0"]);
}

#[test]
fn softening_law_needs_positive_strengths() {
    let text = edited("tensile_strength = 20e3", "tensile_strength = 0.0\nlaw = \"softening\"\nfracture_energy = 1.0");
    assert_invalid(load(&text), "interface.tensile_strength", &["must be > 0 Pa for the softening law"]);
}

/// A fracture energy below the elastic energy a spring stores at its
/// strength (per unit area, on this mesh's longest interface) is refused
/// when the simulation is built, with the smallest value it accepts:
/// T^2 A_s / (2 kn) for T = 20 kPa, kn = 100 GN/m, A_s = t L / 2.
#[test]
fn softening_fracture_energy_below_the_smallest() {
    let text = edited("cohesion = 100e3", "cohesion = 100e3\nlaw = \"softening\"\nfracture_energy = 1e-9");
    let scene = load(&text).unwrap_or_else(|e| panic!("the smallest energy is checked only on the mesh: {e}"));
    let msg = assert_invalid(
        build(&scene).map(|(_, sim)| sim),
        "interface.fracture_energy",
        &["below the smallest the softening law accepts on this mesh", "cannot soften"],
    );
    let (_, sim) = build(&load(&edited("steps = 100", "steps = 100")).unwrap()).unwrap();
    let longest = sim.model.interfaces.length.iter().fold(0.0f64, |m, &l| m.max(l));
    let area = 0.5 * scene.material.thickness * longest;
    let least = 20e3 * 20e3 * area / (2.0 * 100e9);
    assert!(msg.contains(&format!("{least:.4e} J/m^2")), "{msg} (expected {least:.4e})");
    // At that value the scene builds.
    let ok = edited("cohesion = 100e3", &format!("cohesion = 100e3\nlaw = \"softening\"\nfracture_energy = {least:e}"));
    let g2 = 100e3 * 100e3 * area / (2.0 * 100e9);
    let ok =
        ok.replacen("law = \"softening\"", &format!("law = \"softening\"\nfracture_energy_shear = {:e}", g2 * 1.01), 1);
    assert!(build(&load(&ok).unwrap()).is_ok());
}

#[test]
fn unbreakable_boxes_of_the_wrong_shape() {
    let text = edited("friction = 0.2", "friction = 0.2\nunbreakable = [[0.0, 0.0, 0.1, 0.02], [0.0, 0.0, 0.1]]");
    assert_invalid(load(&text), "interface.unbreakable[1]", &["four numbers (m)", "got 3 numbers"]);
    let text = edited("friction = 0.2", "friction = 0.2\nunbreakable = [[0.1, 0.0, 0.0, 0.02]]");
    assert_invalid(
        load(&text),
        "interface.unbreakable[0]",
        &["x_min < x_max and y_min < y_max", "got [0.1, 0, 0, 0.02]"],
    );
    let text = edited("friction = 0.2", "friction = 0.2\nunbreakable = [[0.0, 0.0, inf, 0.02]]");
    assert_invalid(load(&text), "interface.unbreakable[0]", &["must be a finite number"]);
}

/// A box that holds no interface (outside the specimen), or one that holds
/// a flaw's interface, is refused when the simulation is built; a box
/// along the bottom edge builds and marks the interfaces in it, and only
/// those.
#[test]
fn unbreakable_boxes_off_the_mesh_or_on_a_flaw() {
    let text = edited("friction = 0.2", "friction = 0.2\nunbreakable = [[0.0, 0.0, 0.1, 0.02], [0.2, 0.0, 0.3, 0.1]]");
    let scene = load(&text).unwrap_or_else(|e| panic!("a box is checked against the mesh only: {e}"));
    assert_invalid(build(&scene).map(|(_, sim)| sim), "interface.unbreakable[1]", &["holds no interface's midpoint"]);
    let text = edited("friction = 0.2", "friction = 0.2\nunbreakable = [[0.04, 0.09, 0.06, 0.11]]");
    let scene = load(&text).unwrap();
    assert_invalid(
        build(&scene).map(|(_, sim)| sim),
        "interface.unbreakable[0]",
        &["a flaw's interface", "off the flaws"],
    );
    let text = edited("friction = 0.2", "friction = 0.2\nunbreakable = [[0.0, 0.0, 0.1, 0.02]]");
    let (_, sim) = build(&load(&text).unwrap()).unwrap_or_else(|e| panic!("a box along the bottom builds: {e}"));
    let (ifs, pos0) = (&sim.model.interfaces, &sim.model.nodes.pos0);
    let marked = ifs.unbreakable.iter().filter(|&&u| u).count();
    assert!(marked > 10 && marked < ifs.len() / 5, "{marked} of {} interfaces marked", ifs.len());
    for i in 0..ifs.len() {
        let y = 0.5 * (pos0[ifs.a[i][0] as usize][1] + pos0[ifs.a[i][1] as usize][1]);
        assert_eq!(ifs.unbreakable[i], y <= 0.02, "interface {i} at y = {y}");
    }
}

/// A boundary names an edge or a point, not both and not neither; at a
/// point it is fixed or a roller, given as two finite numbers.
#[test]
fn point_boundaries_of_the_wrong_form() {
    let pin = |lines: &str| edited("[damping]", &format!("[[boundary]]\n{lines}\n\n[damping]"));
    let text = pin("edge = \"left\"\npoint = [0.0, 0.0]\nkind = \"fixed\"");
    assert_invalid(load(&text), "boundary[2].point", &["not both"]);
    let text = pin("kind = \"fixed\"");
    assert_invalid(load(&text), "boundary[2].edge", &["missing", "`point`"]);
    let text = pin("point = [0.0]\nkind = \"fixed\"");
    assert_invalid(load(&text), "boundary[2].point", &["must be [x, y]", "got 1 numbers"]);
    let text = pin("point = [0.0, nan]\nkind = \"fixed\"");
    assert_invalid(load(&text), "boundary[2].point", &["must be a finite number"]);
    let text = pin("point = [0.0, 0.0]\nkind = \"velocity\"\nvx = 1.0");
    assert_invalid(load(&text), "boundary[2].point", &["`fixed` or `roller`", "go on an `edge`"]);
}

/// A point that is not a node of the mesh is refused when the simulation
/// is built, with the nearest node; a pin at the specimen's corner holds
/// both components of the corner's nodes and no others.
#[test]
fn point_boundaries_on_and_off_the_nodes() {
    let pin = |at: &str| edited("[damping]", &format!("[[boundary]]\npoint = {at}\nkind = \"fixed\"\n\n[damping]"));
    let scene = load(&pin("[0.0013, 0.0]")).unwrap_or_else(|e| panic!("a point is checked on the mesh only: {e}"));
    assert_invalid(
        build(&scene).map(|(_, sim)| sim),
        "boundary[2].point",
        &["no node of the mesh at", "the nearest is at (0e0, 0e0) m"],
    );
    let (_, sim) = build(&load(&pin("[0.0, 0.0]")).unwrap()).unwrap_or_else(|e| panic!("a pin at the corner: {e}"));
    let n = &sim.model.nodes;
    let at_corner = |i: usize| n.pos0[i] == [0.0, 0.0];
    let corner: Vec<usize> = (0..n.len()).filter(|&i| at_corner(i)).collect();
    assert!(!corner.is_empty(), "a node at the corner");
    for i in 0..n.len() {
        // The bottom edge's roller holds y everywhere on it.
        let on_bottom = n.pos0[i][1] == 0.0;
        let expected = if at_corner(i) {
            0b11
        } else if on_bottom {
            0b10
        } else {
            n.fixed[i] & 0b10
        };
        assert_eq!(n.fixed[i] & 0b11, expected, "node {i} at {:?}", n.pos0[i]);
        if !on_bottom {
            assert_eq!(n.fixed[i] & 0b01, 0, "node {i} at {:?} holds x", n.pos0[i]);
        }
    }
}
