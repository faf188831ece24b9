//! Where the notched beam's fracture energy goes: the beam of
//! `fdem_verification::fracture::beam` on a `notched_beam.py` mesh under
//! the softening law, at FACTOR times the strip's speed, run until the
//! load has fallen below STOP of its peak; the law's dissipation split by
//! the ligament's line and off it, broken and damaged springs
//! (`fracture::Dissipation`), against `G_I` times the area broken.
//!
//! Usage: `cargo run --release -p fdem-verification --example beam_energy --
//! MESH [FACTOR [STOP]]` (defaults 1 and 0.02).
use std::path::Path;

use fdem_verification::fracture::{Law, beam};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    let Some(mesh) = args.get(1) else {
        eprintln!("usage: beam_energy MESH [FACTOR [STOP]]");
        std::process::exit(2);
    };
    let factor: f64 = args.get(2).map_or(Ok(1.0), |s| s.parse()).map_err(|e| format!("FACTOR: {e}"))?;
    let stop: f64 = args.get(3).map_or(Ok(0.02), |s| s.parse()).map_err(|e| format!("STOP: {e}"))?;
    let law = Law::Softening { g_i: beam::G_I, g_ii: beam::G_II };
    let o = beam::run_until(Path::new(mesh), law, beam::SPEED * factor, stop)?;
    let d = o.dissipation;
    let g_area = |a: f64| beam::G_I * a;
    println!(
        "{mesh}: {} elements, {} steps, peak {:.1} N, past {stop} of the peak: {}, {:.0} s",
        o.elements, o.steps, o.peak_load, o.past_peak, o.wall_seconds
    );
    println!(
        "broken area {:.4e} m^2 ({:.4e} on the ligament's line, ligament {:.4e}); fracture energy {:.4e} J = {:.3} G_I x \
         broken area",
        o.crack_area,
        o.crack_area_on_line,
        beam::ligament_area(),
        o.fracture_energy,
        o.fracture_energy / g_area(o.crack_area)
    );
    println!(
        "on the line: broken {:.4e} J ({:.3} G_I x its area), damaged {:.4e} J; off the line: broken {:.4e} J, damaged \
         {:.4e} J; balance residual {:.1e}",
        d.on_line_broken,
        d.on_line_broken / g_area(o.crack_area_on_line),
        d.on_line_damaged,
        d.off_line_broken,
        d.off_line_damaged,
        o.balance_residual
    );
    Ok(())
}
