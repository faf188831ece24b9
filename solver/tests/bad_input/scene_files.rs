//! Bad scene files. Each case changes one thing in [`BASE`] (or
//! [`FEATURES`]) and checks the variant and the parts of its message: the
//! file, the line (TOML errors) or the key (range errors), and the reason.

use std::path::Path;

use fdem::Scene;
use fdem::error::SceneError;

use crate::{BASE, FEATURES, ORIGIN, assert_invalid, assert_parse, edited, line_of, load};

// --- TOML syntax -----------------------------------------------------------

#[test]
fn unterminated_string() {
    let text = edited(BASE, "plane = \"strain\"", "plane = \"strain");
    let line = line_of(&text, "plane = \"strain");
    assert_parse(load(&text), line, &["plane = \"strain", "invalid basic string"]);
}

#[test]
fn unclosed_table_header() {
    let text = edited(BASE, "[material]", "[material");
    let line = line_of(&text, "[material");
    assert_parse(load(&text), line, &["[material", "unclosed table, expected `]`"]);
}

#[test]
fn duplicate_key() {
    let text = edited(BASE, "density = 2700.0", "density = 2700.0\ndensity = 2600.0");
    let line = line_of(&text, "density = 2600.0");
    assert_parse(load(&text), line, &["duplicate key"]);
}

#[test]
fn duplicate_section() {
    let text = format!("{BASE}\n[damping]\nalpha = 0.5\n");
    let line = text.lines().collect::<Vec<_>>().iter().rposition(|l| *l == "[damping]").unwrap() + 1;
    assert_parse(load(&text), line, &["[damping]", "duplicate key"]);
}

#[test]
fn unquoted_string_value() {
    let text = edited(BASE, "plane = \"strain\"", "plane = strain");
    let line = line_of(&text, "plane = strain");
    assert_parse(load(&text), line, &["plane = strain", "string values must be quoted"]);
}

// --- wrong types -----------------------------------------------------------

#[test]
fn boolean_for_a_number() {
    let text = edited(BASE, "poisson_ratio = 0.25", "poisson_ratio = true");
    let line = line_of(&text, "poisson_ratio = true");
    assert_parse(load(&text), line, &["invalid type: boolean `true`, expected f64"]);
}

#[test]
fn negative_step_count() {
    let text = edited(BASE, "steps = 100", "steps = -5");
    let line = line_of(&text, "steps = -5");
    assert_parse(load(&text), line, &["steps = -5", "invalid value: integer `-5`, expected u64"]);
}

#[test]
fn fractional_step_count() {
    let text = edited(BASE, "steps = 100", "steps = 1.5e4");
    let line = line_of(&text, "steps = 1.5e4");
    assert_parse(load(&text), line, &["invalid type: floating point `15000.0`, expected u64"]);
}

#[test]
fn step_count_beyond_64_bits() {
    let text = edited(BASE, "steps = 100", "steps = 99999999999999999999");
    let line = line_of(&text, "steps = 9999");
    assert_parse(
        load(&text),
        line,
        &["steps = 99999999999999999999", "invalid type: integer `99999999999999999999` as i128, expected u64"],
    );
}

#[test]
fn flaw_center_with_three_components() {
    let text = edited(BASE, "center = [0.05, 0.1]", "center = [0.05, 0.1, 0.0]");
    let line = line_of(&text, "center = [");
    assert_parse(
        load(&text),
        line,
        &["center = [0.05, 0.1, 0.0]", "invalid length 3, expected an array of two numbers [x, y]"],
    );
}

#[test]
fn flaw_center_as_a_number() {
    let text = edited(BASE, "center = [0.05, 0.1]", "center = 0.05");
    let line = line_of(&text, "center = 0.05");
    assert_parse(load(&text), line, &["center = 0.05", "invalid type: floating point `0.05`, expected a sequence"]);
}

#[test]
fn stiffness_as_a_bare_number() {
    let text = edited(BASE, "normal_stiffness = { value = 100e9 }", "normal_stiffness = 100e9");
    let line = line_of(&text, "normal_stiffness = 100e9");
    assert_parse(load(&text), line, &["normal_stiffness = 100e9", "invalid type: floating point", "expected struct"]);
}

#[test]
fn boolean_flag_as_a_string() {
    for key in ["vtu", "compress"] {
        let text = edited(FEATURES, &format!("{key} = false"), &format!("{key} = \"no\""));
        let line = line_of(&text, &format!("{key} = \"no\""));
        assert_parse(load(&text), line, &["invalid type: string \"no\", expected a boolean"]);
    }
}

#[test]
fn boundaries_as_a_table_instead_of_an_array() {
    // `[boundary]` where `[[boundary]]` is meant: after a `[[boundary]]`,
    // the name is taken.
    let text = edited(BASE, "[[boundary]]\nedge = \"top\"", "[boundary]\nedge = \"top\"");
    let line = text.lines().position(|l| l == "[boundary]").unwrap() + 1;
    assert_parse(load(&text), line, &["[boundary]", "duplicate key"]);
    // Alone, it is the wrong type.
    let text = BASE.replacen("[[boundary]]\nedge = \"bottom\"\nkind = \"roller\"\nfix = \"y\"\n", "", 1);
    let text = edited(&text, "[[boundary]]\nedge = \"top\"", "[boundary]\nedge = \"top\"");
    let line = text.lines().position(|l| l == "[boundary]").unwrap() + 1;
    assert_parse(load(&text), line, &["invalid type: map, expected a sequence"]);
}

#[test]
fn wrong_type_in_the_second_boundary_names_its_line() {
    let text = edited(BASE, "vy = -1e-5", "vy = \"fast\"");
    let line = line_of(&text, "vy = \"fast\"");
    assert_parse(load(&text), line, &["vy = \"fast\"", "invalid type: string \"fast\", expected f64"]);
}

#[test]
fn key_of_another_boundary_kind() {
    // `fix` belongs to rollers, not to velocity boundaries.
    let text = edited(BASE, "vy = -1e-5", "vy = -1e-5\nfix = \"x\"");
    assert_invalid(
        load(&text),
        "boundary[1].fix",
        &["a `velocity` boundary has no key `fix` (its keys are `kind`, `edge`, `vx`, `vy`)"],
    );
}

#[test]
fn roller_without_its_axis() {
    let text = edited(BASE, "fix = \"y\"\n", "");
    assert_invalid(load(&text), "boundary[0].fix", &["a roller boundary needs `fix = \"x\"` or `fix = \"y\"`"]);
}

// --- unknown and missing keys and sections ---------------------------------

#[test]
fn unknown_section() {
    let text = format!("{BASE}\n[solver]\nthreads = 4\n");
    let line = line_of(&text, "[solver]");
    assert_parse(load(&text), line, &["unknown field `solver`", "expected one of `name`"]);
}

#[test]
fn unknown_key_in_a_flaw() {
    let text = edited(BASE, "angle = 45.0", "angle = 45.0\nradius = 0.01");
    let line = line_of(&text, "radius = 0.01");
    assert_parse(load(&text), line, &["unknown field `radius`", "expected one of `center`, `length`, `angle`"]);
}

#[test]
fn unknown_key_in_a_boundary() {
    let text = edited(BASE, "vy = -1e-5", "vy = -1e-5\nvz = 0.0");
    let line = line_of(&text, "vz = 0.0");
    assert_parse(
        load(&text),
        line,
        &["vz = 0.0", "unknown field `vz`", "expected one of `edge`, `point`, `kind`, `fix`, `vx`, `vy`"],
    );
}

#[test]
fn missing_time_section() {
    let text = edited(BASE, "[time]\nsteps = 100\nsafety = 0.9\ndensity_scale = 1e6\n", "");
    assert_parse(load(&text), 1, &["missing field `time`"]);
}

#[test]
fn missing_interface_section() {
    let section = "[interface]\nnormal_stiffness = { value = 100e9 }\nshear_stiffness = { value = 100e9 }\n\
                   tensile_strength = 20e3\ncohesion = 100e3\nfriction = 0.2\n";
    let text = edited(BASE, section, "");
    assert_parse(load(&text), 1, &["missing field `interface`"]);
}

#[test]
fn missing_strength() {
    let text = edited(BASE, "tensile_strength = 20e3\n", "");
    let line = line_of(&text, "[interface]");
    assert_parse(load(&text), line, &["missing field `tensile_strength`"]);
}

#[test]
fn boundary_without_kind() {
    let text = edited(BASE, "kind = \"roller\"\nfix = \"y\"\n", "");
    let line = line_of(&text, "edge = \"bottom\"") - 1;
    assert_parse(load(&text), line, &["[[boundary]]", "missing field `kind`"]);
}

#[test]
fn boundary_without_edge() {
    let text = edited(BASE, "edge = \"top\"\n", "");
    // The second `[[boundary]]`, which names neither an edge nor a point.
    assert_invalid(load(&text), "boundary[1].edge", &["missing", "an edge group of the mesh", "`point`"]);
}

#[test]
fn stiffness_with_neither_value_nor_times_e() {
    let text = edited(BASE, "shear_stiffness = { value = 100e9 }", "shear_stiffness = {}");
    assert_invalid(load(&text), "interface.shear_stiffness", &["give exactly one of `value`", "or `times_e`"]);
}

#[test]
fn empty_file() {
    assert_parse(load(""), 1, &["missing field `material`"]);
    assert_parse(load("\n# only a comment\n"), 1, &["missing field `material`"]);
}

#[test]
fn empty_gmsh_file_name() {
    let text = edited(BASE, GEOMETRY_AND_FLAW, "[gmsh]\nfile = \" \"\n");
    assert_invalid(load(&text), "gmsh.file", &["must name a gmsh MSH 4.1 file"]);
}

const GEOMETRY_AND_FLAW: &str = "[geometry]\nwidth = 0.1\nheight = 0.2\nelement_size = 0.01\nmin_angle = 25.0\n\n\
                                 [[geometry.flaw]]\ncenter = [0.05, 0.1]\nlength = 0.03\nangle = 45.0\n";

// --- out-of-range values ---------------------------------------------------

#[test]
fn nan_youngs_modulus() {
    let text = edited(BASE, "youngs_modulus = 20e9", "youngs_modulus = nan");
    assert_invalid(load(&text), "material.youngs_modulus", &["must be a finite number, got NaN"]);
}

#[test]
fn negative_density() {
    let text = edited(BASE, "density = 2700.0", "density = -2700.0");
    assert_invalid(load(&text), "material.density", &["must be > 0, got -2700"]);
}

#[test]
fn zero_thickness() {
    let text = edited(BASE, "thickness = 0.1", "thickness = 0.0");
    assert_invalid(load(&text), "material.thickness", &["must be > 0, got 0"]);
}

#[test]
fn negative_tensile_strength() {
    let text = edited(BASE, "tensile_strength = 20e3", "tensile_strength = -20e3");
    assert_invalid(load(&text), "interface.tensile_strength", &["must be >= 0, got -20000"]);
}

#[test]
fn infinite_friction() {
    let text = edited(BASE, "friction = 0.2", "friction = +inf");
    assert_invalid(load(&text), "interface.friction", &["must be a finite number, got inf"]);
}

#[test]
fn min_angle_above_thirty_degrees() {
    let text = edited(BASE, "min_angle = 25.0", "min_angle = 35.0");
    assert_invalid(load(&text), "geometry.min_angle", &["must lie in (0, 30]", "got 35"]);
}

#[test]
fn element_size_above_the_specimen() {
    let text = edited(BASE, "element_size = 0.01", "element_size = 0.5");
    assert_invalid(load(&text), "geometry.element_size", &["at least one element across", "got 0.5"]);
}

#[test]
fn specimen_below_a_micrometre() {
    // Sizes this small underflowed the element estimate to 0/0 = NaN, which
    // passed the element-count check and went to the mesher.
    let text = edited(BASE, "width = 0.1", "width = 1e-200").replacen("height = 0.2", "height = 1e-200", 1).replacen(
        "element_size = 0.01",
        "element_size = 1e-200",
        1,
    );
    assert_invalid(load(&text), "geometry.width", &["must lie in [1e-6, 1e6] m", "got 1e-200"]);
}

#[test]
fn specimen_beyond_a_thousand_kilometres() {
    // The estimate overflowed to inf / inf = NaN here.
    let text = edited(BASE, "width = 0.1", "width = 1e200").replacen("height = 0.2", "height = 1e200", 1).replacen(
        "element_size = 0.01",
        "element_size = 1e200",
        1,
    );
    assert_invalid(load(&text), "geometry.width", &["must lie in [1e-6, 1e6] m", "got 1e200"]);
    let text = edited(BASE, "height = 0.2", "height = 1e300");
    assert_invalid(load(&text), "geometry.height", &["must lie in [1e-6, 1e6] m", "got 1e300"]);
}

#[test]
fn element_size_that_underflows() {
    // h * h underflows to 0: an infinite element estimate, refused.
    let text = edited(BASE, "element_size = 0.01", "element_size = 1e-170");
    assert_invalid(load(&text), "geometry.element_size", &["at most 5e6 elements", "got 1e-170"]);
}

#[test]
fn stiffness_that_overflows() {
    // 1e300 * E * t overflows: an infinite stiffness.
    let text = edited(BASE, "normal_stiffness = { value = 100e9 }", "normal_stiffness = { times_e = 1e300 }");
    assert_invalid(
        load(&text),
        "interface.normal_stiffness.times_e",
        &["k = times_e * E * thickness = 1e300 * 2e10 * 0.1 = inf N/m is outside [1e-30, 1e30] N/m"],
    );
}

#[test]
fn stiffness_of_f64_max() {
    // Found by the fuzzing: a stiffness of 1.8e308 N/m built a simulation
    // whose stable time step was 0 s.
    let text = edited(FEATURES, "value = 5e10", "value = 1.7976931348623157e308");
    assert_invalid(
        load(&text),
        "interface.shear_stiffness.value",
        &["must lie in [1e-30, 1e30] N/m, got 1.7976931348623157e308"],
    );
}

#[test]
fn density_scale_that_overflows() {
    let text = edited(BASE, "density_scale = 1e6", "density_scale = 1e306");
    assert_invalid(
        load(&text),
        "time.density_scale",
        &["the scaled density 1e306 * 2700 kg/m^3 = inf kg/m^3 is outside [1e-30, 1e30] kg/m^3"],
    );
}

#[test]
fn youngs_modulus_beyond_any_material() {
    let text = edited(BASE, "youngs_modulus = 20e9", "youngs_modulus = 1e308");
    assert_invalid(load(&text), "material.youngs_modulus", &["must lie in [1e-30, 1e30] Pa, got 1e308"]);
}

#[test]
fn thickness_of_a_light_year() {
    let text = edited(BASE, "thickness = 0.1", "thickness = 9.46e15");
    assert_invalid(load(&text), "material.thickness", &["must lie in [1e-6, 1e6] m, got 9.46e15"]);
}

#[test]
fn slot_as_wide_as_it_is_long() {
    let text = edited(BASE, "angle = 45.0", "angle = 45.0\nwidth = 0.03");
    assert_invalid(load(&text), "geometry.flaw[0].width", &["must be below the flaw length 0.03, got 0.03"]);
}

#[test]
fn infinite_flaw_angle() {
    let text = edited(BASE, "angle = 45.0", "angle = -inf");
    assert_invalid(load(&text), "geometry.flaw[0].angle", &["must be a finite number, got -inf"]);
}

#[test]
fn flaw_entirely_outside() {
    let text = edited(BASE, "center = [0.05, 0.1]", "center = [0.5, -0.3]");
    assert_invalid(load(&text), "geometry.flaw[0]", &["outside the specimen (0, 0.1) x (0, 0.2)"]);
}

#[test]
fn parallel_flaws_overlapping() {
    // The same flaw twice, shifted along itself by a third of its length:
    // they overlap without crossing.
    let second = "[[geometry.flaw]]\ncenter = [0.0571, 0.1071]\nlength = 0.03\nangle = 45.0\n\n[material]";
    let text = edited(BASE, "[material]", second);
    assert_invalid(load(&text), "geometry.flaw[1]", &["crosses or touches geometry.flaw[0]", "(gap 0.000e0 m;"]);
}

#[test]
fn safety_above_one() {
    let text = edited(BASE, "safety = 0.9", "safety = 1.5");
    assert_invalid(load(&text), "time.safety", &["must lie in [1e-6, 1], got 1.5"]);
}

#[test]
fn safety_that_underflows_the_step() {
    // Found by the fuzzing: 5e-324 times the limit is a time step of 0 s.
    let text = edited(BASE, "safety = 0.9", "safety = 5e-324");
    assert_invalid(load(&text), "time.safety", &["must lie in [1e-6, 1], got 5e-324"]);
}

#[test]
fn negative_density_scale() {
    let text = edited(BASE, "density_scale = 1e6", "density_scale = -1e6");
    assert_invalid(load(&text), "time.density_scale", &["must be > 0, got -1e6"]);
}

#[test]
fn stop_ratio_of_one() {
    let text = edited(FEATURES, "stop_unbalanced_ratio = 1e-4", "stop_unbalanced_ratio = 1.0");
    assert_invalid(load(&text), "time.stop_unbalanced_ratio", &["must lie in (0, 1)", "got 1"]);
}

#[test]
fn stop_below_peak_of_zero() {
    let text = edited(FEATURES, "stop_below_peak = 0.5", "stop_below_peak = 0.0");
    assert_invalid(load(&text), "time.stop_below_peak", &["must lie in (0, 1)", "got 0"]);
}

#[test]
fn stop_below_peak_without_a_platen() {
    let text = edited(BASE, "kind = \"velocity\"\nvy = -1e-5", "kind = \"fixed\"");
    let text = edited(&text, "[time]\n", "[time]\nstop_below_peak = 0.5\n");
    assert_invalid(load(&text), "time.stop_below_peak", &["needs a platen", "kind \"velocity\""]);
}

#[test]
fn negative_time_step() {
    let text = edited(FEATURES, "dt = 1e-9", "dt = -1e-9");
    assert_invalid(load(&text), "time.dt", &["must be > 0, got -1e-9"]);
}

#[test]
fn zero_history_interval() {
    let text = edited(FEATURES, "history_every = 5", "history_every = 0");
    assert_invalid(load(&text), "output.history_every", &["must be >= 1"]);
}

#[test]
fn zero_checkpoint_interval() {
    let text = edited(FEATURES, "checkpoint_every = 20", "checkpoint_every = 0");
    assert_invalid(load(&text), "output.checkpoint_every", &["must be >= 1"]);
}

#[test]
fn nan_platen_velocity() {
    let text = edited(BASE, "vy = -1e-5", "vy = nan");
    assert_invalid(load(&text), "boundary[1].vy", &["must be a finite number, got NaN"]);
}

#[test]
fn traction_without_components() {
    let text = edited(FEATURES, "tx = 1e5\nty = 0.0\npressure = 2e5\n", "");
    assert_invalid(load(&text), "boundary[2].tx", &["a traction boundary needs `tx`, `ty` or `pressure`"]);
}

#[test]
fn infinite_pressure() {
    let text = edited(FEATURES, "pressure = 2e5", "pressure = inf");
    assert_invalid(load(&text), "boundary[2].pressure", &["must be a finite number, got inf"]);
}

// --- unreadable scene files ------------------------------------------------

#[test]
fn scene_file_that_is_binary() {
    let dir = crate::scratch("binary-scene");
    let path = dir.join("scene.toml");
    std::fs::write(&path, b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xfe").unwrap();
    let err = Scene::from_file(&path).unwrap_err();
    let shown = err.to_string();
    assert!(matches!(err, SceneError::Io { .. }), "{err:?}");
    assert!(shown.starts_with(&format!("{}: cannot read the scene file: ", path.display())), "{shown}");
    assert!(shown.contains("valid UTF-8"), "{shown}");
}

#[test]
fn scene_file_missing() {
    let path = Path::new("/nonexistent/folder/scene.toml");
    let shown = Scene::from_file(path).unwrap_err().to_string();
    assert!(shown.starts_with("/nonexistent/folder/scene.toml: cannot read the scene file: "), "{shown}");
    assert!(shown.contains("No such file or directory"), "{shown}");
}

#[test]
fn scene_file_with_a_syntax_error_names_its_path() {
    let dir = crate::scratch("file-syntax");
    let path = dir.join("my scene.toml");
    let text = edited(BASE, "cohesion = 100e3", "cohesion = 100e3 Pa");
    std::fs::write(&path, &text).unwrap();
    let shown = Scene::from_file(&path).unwrap_err().to_string();
    let line = line_of(&text, "cohesion = 100e3 Pa");
    assert!(shown.starts_with(&format!("{}: TOML parse error at line {line}, ", path.display())), "{shown}");
    assert!(shown.contains("cohesion = 100e3 Pa"), "{shown}");
    assert_eq!(ORIGIN, "bad.toml");
}
