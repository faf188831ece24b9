//! Shared set-ups of the fdem benchmarks (the benchmarks themselves are in
//! `benches/`).
//!
//! Every model is the paper's rock (E = 20 GPa, nu = 0.25, plane strain,
//! springs 100 GN/m, local damping 0.8) on a structured mesh of `n x 2n`
//! square cells of a 0.1 m x 0.2 m specimen, two triangles per cell, so
//! `4 n^2` elements: n = 16, 50, 158 and 500 give 1,024, 10,000, 99,856 and
//! 1,000,000, numbered in the Morton order of the solver's own mesher
//! ([`fdem::mesh::generate::morton_ordered`]). The top edge is a platen
//! moving down, the bottom is on rollers.

use fdem::Simulation;
use fdem::contact::edge_of;
use fdem::interface::softening::{History, Softening};
use fdem::mesh::explode::explode;
use fdem::mesh::generate::{morton_ordered, structured};
use fdem::model::SpringState;
use fdem::scene::{Material, Springs};

/// The mesh sizes of the benchmarks: (label, n) with `4 n^2` elements.
pub const SIZES: [(&str, usize); 4] = [("1k", 16), ("10k", 50), ("100k", 158), ("1M", 500)];

/// The sizes to run: [`SIZES`], or those named in `FDEM_BENCH_SIZES`
/// (comma-separated labels, e.g. `10k,100k`).
pub fn sizes() -> Vec<(&'static str, usize)> {
    match std::env::var("FDEM_BENCH_SIZES") {
        Ok(list) => {
            let want: Vec<&str> = list.split(',').map(str::trim).collect();
            for w in &want {
                assert!(
                    SIZES.iter().any(|s| s.0 == *w),
                    "FDEM_BENCH_SIZES: unknown size `{w}` (known: 1k, 10k, 100k, 1M)"
                );
            }
            SIZES.into_iter().filter(|s| want.contains(&s.0)).collect()
        }
        Err(_) => SIZES.to_vec(),
    }
}

/// Platen speed, m/s.
const PLATEN: f64 = -1e-5;

/// The intact specimen with `4 n^2` elements, breaking off (an intact
/// mesh stays intact).
pub fn intact(n: usize) -> Simulation {
    let springs = Springs::paper();
    let mut sim = specimen(n, &springs);
    sim.set_fracture(false);
    sim
}

/// The specimen with `4 n^2` elements and `springs`, its platen and
/// rollers set.
fn specimen(n: usize, springs: &Springs) -> Simulation {
    let mesh = morton_ordered(&structured(0.1, 0.2, n, 2 * n));
    let mat = Material::paper();
    let mut sim = Simulation::from_model(explode(&mesh), &mat, springs, 0.8, 1e6);
    let top = sim.model.group("top").unwrap().nodes.clone();
    for i in top {
        sim.model.nodes.fixed[i as usize] |= 0b10;
        sim.model.nodes.vel_bc[i as usize][1] = PLATEN;
        sim.model.nodes.vel[i as usize][1] = PLATEN;
    }
    let bottom = sim.model.group("bottom").unwrap().nodes.clone();
    for i in bottom {
        sim.model.nodes.fixed[i as usize] |= 0b10;
    }
    sim
}

/// A fixed pseudo-random sequence (xorshift64).
struct Sequence(u64);

impl Sequence {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

/// The specimen with a grown crack network: one interface in `every`
/// (chosen by a fixed pseudo-random sequence) broken in tension with both
/// faces active for contact, and every node displaced by up to 10 nm
/// (1/20,000 of the smallest cell) so that broken faces overlap and press
/// on each other from the first step: contact detection and contact forces
/// are busy everywhere, as in a crushed specimen. `every = 5` breaks about
/// a fifth of the interfaces.
pub fn cracked(n: usize, every: u64) -> Simulation {
    crack(intact(n), every)
}

/// [`cracked`] with breaking on under each law, with strengths no force of
/// the benchmark reaches (so that the state does not drift from one
/// iteration to the next): the brittle law, or (`softening`) the
/// softening law with one intact interface in 25 softening (damage 0.89,
/// both ends; about the share of the coarse single flaw's interfaces that
/// soften at its peak, 3%), so that the law's own path runs every step.
///
/// Under the softening law a spring breaks at a separation, not a force:
/// the final separations `2 G / T` are 1 mm here, beyond any the
/// benchmark reaches, so that its softening springs stay softening (with
/// `G` of 1e3 J/m^2 they were 2 nm, and a few hundred springs broke in
/// the first thousand steps, adding contact pairs the brittle model did
/// not have).
pub fn cracked_law(n: usize, every: u64, softening: bool) -> Simulation {
    let law = softening.then_some(Softening { fracture_energy: 5e8, fracture_energy_shear: 5e8 });
    let springs = Springs {
        kn: 1e11,
        ks: 1e11,
        tensile_strength: 1e12,
        cohesion: 1e12,
        friction: 0.2,
        flaw_friction: 0.2,
        softening: law,
    };
    let mut sim = crack(specimen(n, &springs), every);
    if softening {
        let mut rnd = Sequence(0x2545_f491_4f6c_dd1d);
        let ifs = &mut sim.model.interfaces;
        for i in 0..ifs.len() {
            if ifs.state[i][0].is_intact() && rnd.next().is_multiple_of(25) {
                ifs.softening[i] = [History { kappa: 0.5, onset: 0.1, dissipated: 0.0 }; 2];
            }
        }
        ifs.mark_softening();
    }
    sim
}

fn crack(mut sim: Simulation, every: u64) -> Simulation {
    let mut rnd = Sequence(0x9e37_79b9_7f4a_7c15);
    for i in 0..sim.model.interfaces.len() {
        if rnd.next().is_multiple_of(every) {
            let ifs = &mut sim.model.interfaces;
            ifs.state[i] = [SpringState::Tension; 2];
            let (a, b) = (ifs.a[i], ifs.b[i]);
            sim.contacts.activate_interface(edge_of(a[0], a[1]), edge_of(b[0], b[1]));
        }
    }
    for p in sim.model.nodes.pos.iter_mut() {
        for c in p.iter_mut() {
            *c += 1e-8 * ((rnd.next() >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
        }
    }
    sim
}

/// Broken interfaces of a model.
pub fn broken(sim: &Simulation) -> usize {
    sim.model.interfaces.state.iter().filter(|s| !s[0].is_intact()).count()
}

/// A line of Linux's `/proc/self/status` in bytes (`VmHWM`, `VmRSS`).
fn status_bytes(key: &str) -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with(key))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Peak resident memory of this process so far, bytes.
pub fn peak_memory() -> Option<u64> {
    status_bytes("VmHWM:")
}

/// Resident memory of this process now, bytes.
pub fn memory() -> Option<u64> {
    status_bytes("VmRSS:")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The law benchmark's models keep their state: nothing breaks, under
    /// either law, in as many steps as the benchmark takes.
    #[test]
    fn the_law_models_do_not_drift() {
        for softening in [false, true] {
            let mut sim = cracked_law(16, 5, softening);
            let before = broken(&sim);
            fdem::drive::steps(&mut sim, 3000).expect("stable");
            assert_eq!(broken(&sim), before, "softening: {softening}");
            if softening {
                let damaged = sim.model.interfaces.softening.iter().filter(|h| h[0].damage() > 0.5).count();
                assert!(damaged > 0, "no interface is softening");
            }
        }
    }
}
