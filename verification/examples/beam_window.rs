//! The notched beam's softening peak under another damping window (or
//! uniform masses): the beam of `fdem_verification::fracture::beam` on a
//! `notched_beam.py` mesh, started on its elastic motion, with the strip at
//! FACTOR times its speed and local damping 0.8 against each node's mean
//! motion over WINDOW seconds; the run stops once the load is below 0.9
//! of its peak.
//!
//! Usage: `cargo run --release -p fdem-verification --example beam_window --
//! MESH FACTOR WINDOW [uniform]`
use std::path::Path;

use fdem::drive::{Flow, Rules, drive};
use fdem::scene::Scene;
use fdem_verification::fracture::{Law, beam};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 4 {
        eprintln!("usage: beam_window MESH FACTOR WINDOW [uniform]");
        std::process::exit(2);
    }
    let mesh = Path::new(&args[1]);
    let speed = beam::SPEED * args[2].parse::<f64>().expect("FACTOR: a number");
    let window: f64 = args[3].parse().expect("WINDOW: a number of seconds");
    let uniform = args.get(4).is_some_and(|s| s == "uniform");
    let law = Law::Softening { g_i: beam::G_I, g_ii: beam::G_II };
    let (u, deflection) = beam::elastic_field(mesh, law)?;
    let mut text = beam::scene_text(mesh, law, speed, 1, None);
    if uniform {
        text = text.replace("mass = \"nodal\"", "mass = \"uniform\"");
    }
    let scene = Scene::from_toml(&text, "beam", Path::new(".")).map_err(|e| e.to_string())?;
    let (_, mut sim) = fdem::run::build(&scene).map_err(|e| e.to_string())?;
    let dt = sim.params().step.dt;
    beam::start_on_elastic_motion(&mut sim, &u, deflection, speed);
    sim.damp_against_mean_motion((window / dt).round().max(1.0));
    let platen = sim.platen.ok_or("the beam has no loading strip")?;
    let mut rules = Rules::until(20_000_000);
    let (mut peak, mut at) = (0.0f64, 0.0);
    let start = std::time::Instant::now();
    let mut obs = |sim: &mut fdem::Simulation, _r: &Rules| -> Result<Flow, fdem::SolverError> {
        if sim.step.is_multiple_of(100) {
            let (f, d) = sim.group_load(platen);
            let load = f[1].abs();
            if load > peak {
                (peak, at) = (load, d[1].abs());
            }
            if load < 0.9 * peak && peak > 100.0 {
                return Ok(Flow::Stop("past".into()));
            }
        }
        Ok(Flow::Continue)
    };
    drive(&mut sim, &mut rules, &mut [&mut obs]).into_result().map_err(|e| e.to_string())?;
    let e = sim.energies();
    println!(
        "speed {:.3e} window {:.1e} uniform {} dt {:.3e}: peak {:.1} N at {:.2} um, {} steps, residual {:.1e}, {:.0} s",
        speed,
        window,
        uniform,
        dt,
        peak,
        at * 1e6,
        sim.step,
        e.balance_residual() / (e.work_in + e.initial),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
