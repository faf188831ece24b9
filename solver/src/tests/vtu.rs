//! ParaView frames read back exactly.

use std::path::Path;

use crate::output::vtu::*;
use crate::pipeline::Simulation;
use crate::scene::Scene;

/// Both frames of a loaded, coarse single flaw, zlib-compressed (the
/// default) and raw, read back to the model's own values bit for bit,
/// every array of the expected length, and the file ends as an XML
/// document must.
#[test]
fn frames_read_back_exactly() {
    let text = crate::scene::builtin::text("single-flaw").unwrap().replacen(
        "element_size = 0.0026",
        "element_size = 0.008",
        1,
    );
    let scene = Scene::from_toml(&text, "single-flaw (coarse)", Path::new(".")).unwrap();
    let (_, mut sim) = crate::run::build(&scene).unwrap();
    for _ in 0..300 {
        sim.step().unwrap();
    }
    let dir = std::env::temp_dir().join(format!("fdem-vtu-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let options = Options::of_scene(&scene);
    // The scene scales its density, so its velocities are fictitious and
    // left out by default.
    assert_eq!(options, Options { compress: true, plane: crate::scene::Plane::Strain, velocity: false });
    let mut sizes = Vec::new();
    for (compress, velocity) in [(true, false), (false, false), (true, true)] {
        let options = Options { compress, velocity, ..options };
        let (pe, pi) =
            (dir.join(format!("e-{compress}-{velocity}.vtu")), dir.join(format!("i-{compress}-{velocity}.vtu")));
        write_elements(&sim, &options, &pe).unwrap();
        write_interfaces(&sim, &options, &pi).unwrap();
        check(&sim, &options, &pe, &pi);
        sizes.push(std::fs::metadata(&pe).unwrap().len());
    }
    assert!(sizes[0] < sizes[1] * 3 / 4, "compressed {} bytes, raw {}", sizes[0], sizes[1]);
    assert!(sizes[2] > sizes[0] * 5 / 4, "with velocity {} bytes, without {}", sizes[2], sizes[0]);
    // With the physical mass the velocities are real, and written.
    let physical =
        Scene::from_toml(&text.replacen("density_scale = 2500", "density_scale = 1", 1), "physical", Path::new("."));
    assert!(Options::of_scene(&physical.unwrap()).velocity);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The element frame `pe` and interface frame `pi` written with
/// `options` hold `sim`'s values.
fn check(sim: &Simulation, options: &Options, pe: &Path, pi: &Path) {
    let m = &sim.model;
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let get = |arrays: &[Array], name: &str| arrays.iter().find(|a| a.name == name).unwrap().values.clone();

    let bytes = std::fs::read(pe).unwrap();
    assert!(bytes.ends_with(b"</AppendedData>\n</VTKFile>\n"));
    let compressor = b" compressor=\"vtkZLibDataCompressor\"";
    assert_eq!(bytes.windows(compressor.len()).any(|w| w == compressor), options.compress);
    let a = read_arrays(&bytes).unwrap();
    let names: Vec<&str> = a.iter().map(|x| x.name.as_str()).collect();
    let mut want = vec!["Points", "connectivity", "offsets", "types", "displacement", "stress", "strain", "von_mises"];
    want.extend(["principal_max", "principal_min", "element"]);
    if options.velocity {
        want.insert(5, "velocity");
    }
    assert_eq!(names, want);
    for x in &a {
        let int = ["connectivity", "offsets", "element"].contains(&x.name.as_str());
        assert_eq!(x.vtk_type == "Int32", int, "{} is {}", x.name, x.vtk_type);
    }
    for x in &a {
        let named = x.name == "stress" || x.name == "strain";
        assert_eq!(x.component_names, if named { vec!["xx", "yy", "xy"] } else { vec![] }, "{}", x.name);
    }
    let (np, ne) = (m.nodes.len(), m.elements.len());
    let xyz = |v: &[[f64; 2]]| v.iter().flat_map(|p| [p[0], p[1], 0.0]).collect::<Vec<_>>();
    assert_eq!(bits(&get(&a, "Points")), bits(&xyz(&m.nodes.pos)));
    let disp: Vec<[f64; 2]> = (0..np).map(|i| m.nodes.displacement(i)).collect();
    assert!(disp.iter().any(|d| d[1] != 0.0), "the frame is of a loaded body");
    assert_eq!(bits(&get(&a, "displacement")), bits(&xyz(&disp)));
    if options.velocity {
        assert_eq!(bits(&get(&a, "velocity")), bits(&xyz(&m.nodes.vel)));
    }
    let flat = |v: &[[f64; 3]]| v.iter().flatten().copied().collect::<Vec<_>>();
    assert_eq!(bits(&get(&a, "stress")), bits(&flat(&m.elements.stress)));
    assert_eq!(bits(&get(&a, "strain")), bits(&flat(&m.elements.strain)));
    let lame = sim.params().elastic.lame;
    let stress = &m.elements.stress;
    let vm: Vec<f64> = stress.iter().map(|&s| von_mises(s, sigma_zz(s, lame, options.plane))).collect();
    assert_eq!(bits(&get(&a, "von_mises")), bits(&vm));
    assert_eq!(bits(&get(&a, "principal_max")), bits(&stress.iter().map(|&s| principal(s)[0]).collect::<Vec<_>>()));
    assert_eq!(bits(&get(&a, "principal_min")), bits(&stress.iter().map(|&s| principal(s)[1]).collect::<Vec<_>>()));
    assert_eq!(get(&a, "connectivity"), (0..3 * ne).map(|k| k as f64).collect::<Vec<_>>());
    assert_eq!(get(&a, "offsets"), (1..=ne).map(|e| (3 * e) as f64).collect::<Vec<_>>());
    assert_eq!(get(&a, "types"), vec![5.0; ne]);
    assert!(72 * ne > 2 << 15, "the points span several zlib blocks");

    let bytes = std::fs::read(pi).unwrap();
    let a = read_arrays(&bytes).unwrap();
    let ifs = &m.interfaces;
    assert_eq!(get(&a, "Points").len(), 6 * ifs.len());
    let normal: Vec<f64> = ifs.normal.iter().map(|f| 0.5 * (f[0] + f[1])).collect();
    assert!(normal.iter().any(|&f| f != 0.0), "loaded springs");
    assert_eq!(bits(&get(&a, "normal_force")), bits(&normal));
    let flaws = get(&a, "flaw");
    assert_eq!(flaws.iter().filter(|&&f| f == 0.0).count(), ifs.flaw.iter().filter(|&&f| f == 0).count());
    assert_eq!(flaws.iter().filter(|&&f| f == -1.0).count(), ifs.flaw.iter().filter(|&&f| f == u32::MAX).count());
    assert_eq!(get(&a, "state"), ifs.state.iter().map(|s| (s[0] as u8).max(s[1] as u8) as f64).collect::<Vec<_>>());

    // A cut-off file is an error, not a short array.
    let cut = &bytes[..bytes.len() - 100];
    assert!(read_arrays(cut).unwrap_err().contains("past the data"));
}
