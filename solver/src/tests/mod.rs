//! Unit tests of whole simulations: they build and step a `Simulation`,
//! so they live apart from the modules a step is made of (which the
//! simulation imports).

mod checkpoint;
mod contact;
mod drive;
mod vtu;

/// The coarse single flaw (8 mm elements), built and not yet stepped: a
/// loaded body of the paper's kind for tests that step a few hundred times.
pub fn loaded_block() -> crate::Simulation {
    let text = crate::scene::builtin::text("single-flaw").unwrap().replacen(
        "element_size = 0.0026",
        "element_size = 0.008",
        1,
    );
    let scene = crate::Scene::from_toml(&text, "single-flaw (coarse)", std::path::Path::new(".")).unwrap();
    let mesh = crate::mesh::generate::specimen(match &scene.mesh {
        crate::scene::MeshSource::Generated(s) => s,
        crate::scene::MeshSource::Gmsh(_) => unreachable!("a generated specimen"),
    })
    .unwrap();
    crate::Simulation::new(&scene, &mesh).unwrap()
}
