//! One full time step (element forces, springs, damping, integration) on a
//! 10,000-element intact mesh: 50 x 100 cells of 2 mm, two triangles each,
//! the paper's material and springs, top platen moving, bottom on rollers.
//! Element-steps per second = 10,000 / (time per step).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fdem::Simulation;
use fdem::mesh::explode::explode;
use fdem::mesh::generate::structured;
use fdem::scene::{Material, Plane, Springs};

fn setup() -> Simulation {
    let mesh = structured(0.1, 0.2, 50, 100);
    let mat =
        Material { youngs_modulus: 20e9, poisson_ratio: 0.25, density: 2700.0, thickness: 0.1, plane: Plane::Strain };
    let springs =
        Springs { kn: 1e11, ks: 1e11, tensile_strength: 2e4, cohesion: 1e5, friction: 0.2, flaw_friction: 0.2 };
    let mut sim = Simulation::from_model(explode(&mesh), &mat, &springs, 0.8, 1e6);
    sim.params.fracture = false;
    let top = sim.model.group("top").unwrap().nodes.clone();
    for i in top {
        sim.model.nodes.fixed[i as usize] |= 0b10;
        sim.model.nodes.vel_bc[i as usize][1] = -1e-5;
    }
    let bottom = sim.model.group("bottom").unwrap().nodes.clone();
    for i in bottom {
        sim.model.nodes.fixed[i as usize] |= 0b10;
    }
    sim
}

fn step(c: &mut Criterion) {
    let mut sim = setup();
    assert_eq!(sim.model.elements.len(), 10_000);
    let mut g = c.benchmark_group("step");
    g.throughput(Throughput::Elements(sim.model.elements.len() as u64));
    g.bench_function("intact_10k", |b| b.iter(|| sim.step().expect("stable")));
    g.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
