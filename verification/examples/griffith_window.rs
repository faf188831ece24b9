//! The Griffith plate's softening peak under another damping window: the
//! plate of `fdem_verification::fracture::griffith` on a
//! `griffith_plate.py` mesh, with the platen at FACTOR times its speed and
//! local damping 0.8 against each node's mean motion over WINDOW seconds
//! (the study's is `griffith::MEAN_WINDOW`, 2.44e-4 s); the run goes on as
//! the study's do, until the load has fallen below 0.02 of its peak.
//!
//! Usage: `cargo run --release -p fdem-verification --example
//! griffith_window -- MESH A FACTOR WINDOW`
use std::path::Path;

use fdem_verification::fracture::{Law, griffith};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 5 {
        return Err("usage: griffith_window MESH A FACTOR WINDOW".into());
    }
    let number = |i: usize, what: &str| args[i].parse::<f64>().map_err(|e| format!("{what} `{}`: {e}", args[i]));
    let (a, factor, window) = (number(2, "A")?, number(3, "FACTOR")?, number(4, "WINDOW")?);
    let law = Law::Softening { g_i: griffith::G_I, g_ii: griffith::G_II };
    let start = std::time::Instant::now();
    let o = griffith::run_with_window(Path::new(&args[1]), a, law, griffith::SPEED * factor, window)?;
    let pc = griffith::critical_load(a);
    println!(
        "{} (a = {a}, {} elements) speed x{factor} window {window:.3e} s: peak across the line {:.1} N ({:+.2}% of \
         P_c), platen peak {:.1} N, {} steps, {:.0} s",
        args[1],
        o.elements,
        o.section_peak,
        100.0 * (o.section_peak / pc - 1.0),
        o.peak_load,
        o.steps,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
