//! Bonded interface springs (seed eq. 6, fig. 1).
//!
//! An interface joins edge `a0 a1` of one element with the coincident edge
//! `b0 b1` of its neighbour. In the current configuration its unit tangent
//! and normal are
//!
//! ```text
//! tau = normalise((x_a1 - x_a0) + (x_b1 - x_b0))
//! n   = (tau_y, -tau_x)          (outward from element a, towards b)
//! ```
//!
//! and at each end k the relative displacement `d = x_bk - x_ak` (m) of the
//! two coincident nodes splits into `dn = d.n` and `ds = d.tau`. The end
//! spring carries
//!
//! ```text
//! Fn = kn dn        (N, tension positive: dn > 0 opens the interface)
//! Fs = ks ds        (N)
//! ```
//!
//! and pulls the nodes together: `+(Fn n + Fs tau)` on `a_k`, the opposite
//! on `b_k` (the seed's `F = -K dd` as the restoring force on `b_k`): equal
//! and opposite, so momentum is conserved. A rigid motion keeps the node
//! pairs coincident and gives no force. Springs that are not intact carry
//! no spring force.
//!
//! With `fracture` given, each intact end spring is then checked against
//! its Mohr-Coulomb envelope ([`super::mohr_coulomb`], area `t L / 2`); one
//! that breaks carries only what the criterion leaves it this step, turns
//! into [`SpringState::Tension`] or [`SpringState::Shear`] for good, and is
//! reported in `breaks`.

use super::Break;
use super::mohr_coulomb::{Envelope, Outcome, check};
use crate::model::{Interfaces, SpringState};

/// Strengths for breaking: tensile strength and cohesion in Pa, friction
/// coefficient, thickness in m.
#[derive(Debug, Clone, Copy)]
pub struct Fracture {
    pub tensile_strength: f64,
    pub cohesion: f64,
    pub friction: f64,
    pub thickness: f64,
}

/// What one interface's springs did this step.
#[derive(Debug, Clone, Copy, Default)]
struct Ends {
    /// Force on the side-a node of each end, N (its opposite acts on the
    /// side-b node).
    force: [[f64; 2]; 2],
    /// Bit k set: end k broke this step.
    broke: u8,
    /// Normal and shear force of each end just before it broke, N.
    before: [[f64; 2]; 2],
}

/// The current unit normal and tangent of an interface, and the spring
/// forces `[Fn, Fs]` its two ends would carry if intact, N.
#[inline(always)]
fn trial_forces(a: [u32; 2], b: [u32; 2], pos: &[[f64; 2]], kn: f64, ks: f64) -> ([f64; 2], [f64; 2], [[f64; 2]; 2]) {
    let [a0, a1] = a;
    let [b0, b1] = b;
    let (xa0, xa1, xb0, xb1) = (pos[a0 as usize], pos[a1 as usize], pos[b0 as usize], pos[b1 as usize]);
    let tx = (xa1[0] - xa0[0]) + (xb1[0] - xb0[0]);
    let ty = (xa1[1] - xa0[1]) + (xb1[1] - xb0[1]);
    let inv = 1.0 / (tx * tx + ty * ty).sqrt();
    let (tx, ty) = (tx * inv, ty * inv);
    let (nx, ny) = (ty, -tx);
    let mut trial = [[0.0; 2]; 2];
    for (k, (xa, xb)) in [(xa0, xb0), (xa1, xb1)].into_iter().enumerate() {
        let (dx, dy) = (xb[0] - xa[0], xb[1] - xa[1]);
        trial[k] = [kn * (dx * nx + dy * ny), ks * (dx * tx + dy * ty)];
    }
    ([nx, ny], [tx, ty], trial)
}

/// Both end springs of interface `i`: their forces, breaking, and the
/// stored `normal`, `shear` and `state`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn interface_ends(
    a: [u32; 2],
    b: [u32; 2],
    length: f64,
    state: &mut [SpringState; 2],
    normal: &mut [f64; 2],
    shear: &mut [f64; 2],
    pos: &[[f64; 2]],
    kn: f64,
    ks: f64,
    fracture: Option<&Fracture>,
) -> Ends {
    let mut out = Ends::default();
    if !state[0].is_intact() && !state[1].is_intact() {
        *normal = [0.0; 2];
        *shear = [0.0; 2];
        return out;
    }
    let ([nx, ny], [tx, ty], trial) = trial_forces(a, b, pos, kn, ks);
    for k in 0..2 {
        if state[k] != SpringState::Intact {
            normal[k] = 0.0;
            shear[k] = 0.0;
            continue;
        }
        let [mut fnor, mut fsh] = trial[k];
        if let Some(fr) = fracture {
            let env = Envelope::new(fr.tensile_strength, fr.cohesion, fr.friction, 0.5 * fr.thickness * length);
            if let Outcome::Breaks { mode, normal, shear } = check(&env, fnor, fsh) {
                state[k] = mode;
                out.broke |= 1 << k;
                out.before[k] = [fnor, fsh];
                fnor = normal;
                fsh = shear;
            }
        }
        out.force[k] = [fnor * nx + fsh * tx, fnor * ny + fsh * ty];
        normal[k] = fnor;
        shear[k] = fsh;
    }
    out
}

/// The record of end `k` of interface `i` breaking (step, time, position
/// and platen load are the caller's).
fn record(i: usize, k: usize, mode: SpringState, before: [f64; 2]) -> Break {
    Break {
        step: 0,
        time: 0.0,
        interface: i as u32,
        end: k as u8,
        mode,
        pos: [0.0; 2],
        normal: before[0],
        shear: before[1],
        platen_load: f64::NAN,
    }
}

/// Add the forces of all intact springs to `force`, and store each end
/// spring's normal and shear force in `ifs.normal`, `ifs.shear`. With
/// `fracture`, break the springs outside their envelope and append a
/// [`Break`] for each (step, time and platen load left for the caller).
/// Interfaces are visited in order, so the sum is deterministic. The step
/// itself runs the parallel [`SpringStage`], which gives the same result
/// bit for bit.
pub fn add_spring_forces(
    ifs: &mut Interfaces,
    pos: &[[f64; 2]],
    kn: f64,
    ks: f64,
    fracture: Option<&Fracture>,
    force: &mut [[f64; 2]],
    breaks: &mut Vec<Break>,
) {
    #[cfg(target_arch = "x86_64")]
    if crate::simd::avx2() {
        // SAFETY: the processor has AVX2.
        unsafe { super::spring_avx2::add_spring_forces(ifs, pos, kn, ks, fracture, force, breaks) };
        return;
    }
    add_spring_forces_from(0, ifs, pos, kn, ks, fracture, force, breaks);
}

/// [`add_spring_forces`] for interfaces `from..`, one at a time (the
/// reference loop).
#[allow(clippy::too_many_arguments)]
pub(super) fn add_spring_forces_from(
    from: usize,
    ifs: &mut Interfaces,
    pos: &[[f64; 2]],
    kn: f64,
    ks: f64,
    fracture: Option<&Fracture>,
    force: &mut [[f64; 2]],
    breaks: &mut Vec<Break>,
) {
    // Zipped rows rather than indexed fields: no bounds checks, and the
    // fields' addresses stay in registers.
    let rows = ifs.a[from..].iter().zip(&ifs.b[from..]).zip(&ifs.length[from..]);
    let state = ifs.state[from..].iter_mut().zip(ifs.normal[from..].iter_mut()).zip(ifs.shear[from..].iter_mut());
    for (i, (((&a, &b), &length), ((state, normal), shear))) in rows.zip(state).enumerate() {
        one_interface(from + i, a, b, length, state, normal, shear, pos, kn, ks, fracture, force, breaks);
    }
}

/// Interface `i` of [`add_spring_forces`]: its end forces, breaking, and
/// the forces added to its four nodes.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn one_interface(
    i: usize,
    a: [u32; 2],
    b: [u32; 2],
    length: f64,
    state: &mut [SpringState; 2],
    normal: &mut [f64; 2],
    shear: &mut [f64; 2],
    pos: &[[f64; 2]],
    kn: f64,
    ks: f64,
    fracture: Option<&Fracture>,
    force: &mut [[f64; 2]],
    breaks: &mut Vec<Break>,
) {
    let e = interface_ends(a, b, length, state, normal, shear, pos, kn, ks, fracture);
    for k in 0..2 {
        if e.broke & (1 << k) != 0 {
            breaks.push(record(i, k, state[k], e.before[k]));
        }
        if state[k].is_intact() || e.broke & (1 << k) != 0 {
            let f = e.force[k];
            let (na, nb) = (a[k] as usize, b[k] as usize);
            force[na][0] += f[0];
            force[na][1] += f[1];
            force[nb][0] -= f[0];
            force[nb][1] -= f[1];
        }
    }
}

/// Interfaces per parallel task.
const CHUNK: usize = 512;

/// The spring stage of a step, in parallel and bit-identical to
/// [`add_spring_forces`] for any number of threads: each interface's end
/// forces are computed on their own (in parallel), then every node gathers
/// the forces of the interface ends it belongs to, in interface order (the
/// order the serial loop adds them in), and the breaks are recorded in
/// interface order.
#[derive(Debug, Clone, Default)]
pub struct SpringStage {
    /// Per interface, the force on the side-a node of each end, N (the
    /// side-b node takes the opposite).
    force: Vec<[[f64; 2]; 2]>,
    /// Per interface, bit k set: end k broke this step. (The forces just
    /// before a break are not stored: the rare break records recompute
    /// them from the positions, which the stage does not change.)
    broke: Vec<u8>,
    /// Per exploded node, the interface ends acting on it: rows
    /// `start[n]..start[n + 1]` of `entry`, each `4 i + 2 k + side` (side 1
    /// for the b node, which takes the opposite force), sorted.
    start: Vec<u32>,
    entry: Vec<u32>,
}

impl SpringStage {
    /// For the interfaces of a model with `nodes` exploded nodes.
    pub fn new(ifs: &Interfaces, nodes: usize) -> SpringStage {
        let mut count = vec![0u32; nodes + 1];
        for i in 0..ifs.len() {
            for k in 0..2 {
                count[ifs.a[i][k] as usize + 1] += 1;
                count[ifs.b[i][k] as usize + 1] += 1;
            }
        }
        for n in 0..nodes {
            count[n + 1] += count[n];
        }
        let mut fill = count.clone();
        let mut entry = vec![0u32; count[nodes] as usize];
        // Interfaces in order, so each row comes out sorted.
        for i in 0..ifs.len() {
            for k in 0..2 {
                for (side, n) in [(0, ifs.a[i][k]), (1, ifs.b[i][k])] {
                    entry[fill[n as usize] as usize] = (4 * i + 2 * k + side) as u32;
                    fill[n as usize] += 1;
                }
            }
        }
        SpringStage { force: vec![[[0.0; 2]; 2]; ifs.len()], broke: vec![0; ifs.len()], start: count, entry }
    }

    /// [`add_spring_forces`], in parallel.
    #[allow(clippy::too_many_arguments)]
    pub fn run(
        &mut self,
        ifs: &mut Interfaces,
        pos: &[[f64; 2]],
        kn: f64,
        ks: f64,
        fracture: Option<&Fracture>,
        force: &mut [[f64; 2]],
        breaks: &mut Vec<Break>,
    ) {
        use rayon::prelude::*;
        if ifs.len() < 2 * CHUNK || rayon::current_num_threads() == 1 {
            // Too few, or one thread: not worth starting parallel work (nor
            // the gather's extra pass); the same bits.
            add_spring_forces(ifs, pos, kn, ks, fracture, force, breaks);
            return;
        }
        let (a, b, length) = (&ifs.a, &ifs.b, &ifs.length);
        let any_break = (
            self.force.par_iter_mut(),
            self.broke.par_iter_mut(),
            ifs.state.par_iter_mut(),
            ifs.normal.par_iter_mut(),
            ifs.shear.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .with_min_len(CHUNK)
            .map(|(i, (g, broke, st, nor, sh))| {
                let e = interface_ends(a[i], b[i], length[i], st, nor, sh, pos, kn, ks, fracture);
                *g = e.force;
                *broke = e.broke;
                e.broke != 0
            })
            .reduce(|| false, |x, y| x | y);
        let (ends, broke, start, entry) = (&self.force, &self.broke, &self.start, &self.entry);
        let state = &ifs.state;
        force.par_iter_mut().enumerate().with_min_len(4 * CHUNK).for_each(|(n, f)| {
            for &code in &entry[start[n] as usize..start[n + 1] as usize] {
                let (i, k, side) = ((code >> 2) as usize, ((code >> 1) & 1) as usize, code & 1);
                if state[i][k].is_intact() || broke[i] & (1 << k) != 0 {
                    let g = ends[i][k];
                    if side == 0 {
                        f[0] += g[0];
                        f[1] += g[1];
                    } else {
                        f[0] -= g[0];
                        f[1] -= g[1];
                    }
                }
            }
        });
        if any_break {
            for (i, &bits) in self.broke.iter().enumerate() {
                for k in 0..2 {
                    if bits & (1 << k) != 0 {
                        let before = trial_forces(a[i], b[i], pos, kn, ks).2[k];
                        breaks.push(record(i, k, ifs.state[i][k], before));
                    }
                }
            }
        }
    }
}

/// Elastic energy `(Fn^2/kn + Fs^2/ks) / 2` stored in the intact springs, J.
pub fn spring_energy(ifs: &Interfaces, kn: f64, ks: f64) -> f64 {
    let mut e = 0.0;
    for i in 0..ifs.len() {
        for k in 0..2 {
            if ifs.state[i][k].is_intact() {
                e += 0.5 * (ifs.normal[i][k].powi(2) / kn + ifs.shear[i][k].powi(2) / ks);
            }
        }
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::explode::explode;
    use crate::mesh::generate::structured;

    /// The parallel stage gives the serial loop's forces, states, stored
    /// forces and break records bit for bit, on a jumbled mesh where many
    /// springs break in both modes.
    #[test]
    fn parallel_stage_matches_the_serial_loop() {
        let model = explode(&structured(0.1, 0.1, 30, 30));
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let pos: Vec<[f64; 2]> = model.nodes.pos0.iter().map(|p| [p[0] + 5e-8 * rnd(), p[1] + 5e-8 * rnd()]).collect();
        let fr = Fracture { tensile_strength: 2e4, cohesion: 1e5, friction: 0.2, thickness: 0.1 };
        let (mut s_ifs, mut p_ifs) = (model.interfaces.clone(), model.interfaces.clone());
        let n = model.nodes.len();
        let (mut s_force, mut p_force) = (vec![[0.5, -0.25]; n], vec![[0.5, -0.25]; n]);
        let (mut s_breaks, mut p_breaks) = (Vec::new(), Vec::new());
        let mut stage = SpringStage::new(&model.interfaces, n);
        for _ in 0..2 {
            add_spring_forces(&mut s_ifs, &pos, 1e11, 1e11, Some(&fr), &mut s_force, &mut s_breaks);
            stage.run(&mut p_ifs, &pos, 1e11, 1e11, Some(&fr), &mut p_force, &mut p_breaks);
        }
        let tension = s_breaks.iter().filter(|b| b.mode == SpringState::Tension).count();
        assert!(tension > 10 && s_breaks.len() - tension > 10, "both modes: {tension} of {}", s_breaks.len());
        let bits = |v: &[[f64; 2]]| v.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect::<Vec<_>>();
        assert!(bits(&s_force) == bits(&p_force), "forces differ");
        assert!(bits(&s_ifs.normal) == bits(&p_ifs.normal) && bits(&s_ifs.shear) == bits(&p_ifs.shear));
        assert_eq!(s_ifs.state, p_ifs.state);
        // (Not `==` on the records: their platen load is NaN here.)
        let key = |b: &Break| (b.interface, b.end, b.mode, b.normal.to_bits(), b.shear.to_bits());
        assert!(s_breaks.iter().map(key).eq(p_breaks.iter().map(key)), "break records differ");
    }
    /// The AVX2 loop gives the scalar loop's forces, stored forces, states
    /// and break records bit for bit: intact blocks, blocks with broken
    /// ends, a few breaks, with and without fracture, and an interface
    /// count that leaves a scalar tail.
    #[test]
    fn avx2_loop_matches_the_scalar_loop() {
        #[cfg(target_arch = "x86_64")]
        {
            if !std::arch::is_x86_feature_detected!("avx2") {
                return;
            }
            let model = explode(&structured(0.1, 0.1, 21, 17));
            let mut state = 0x9e37_79b9_7f4a_7c15u64;
            let mut rnd = || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            };
            let pos: Vec<[f64; 2]> =
                model.nodes.pos0.iter().map(|p| [p[0] + 8e-11 * rnd(), p[1] + 8e-11 * rnd()]).collect();
            let fr = Fracture { tensile_strength: 2e4, cohesion: 1e5, friction: 0.2, thickness: 0.1 };
            let mut ifs = model.interfaces.clone();
            for i in (0..ifs.len()).step_by(37) {
                ifs.state[i][i % 2] = SpringState::Flaw;
            }
            assert!(!ifs.len().is_multiple_of(4), "a scalar tail");
            let n = model.nodes.len();
            for fracture in [None, Some(&fr)] {
                let (mut s_ifs, mut v_ifs) = (ifs.clone(), ifs.clone());
                let (mut s_force, mut v_force) = (vec![[0.5, -0.25]; n], vec![[0.5, -0.25]; n]);
                let (mut s_breaks, mut v_breaks) = (Vec::new(), Vec::new());
                add_spring_forces_from(0, &mut s_ifs, &pos, 1e11, 1e11, fracture, &mut s_force, &mut s_breaks);
                // SAFETY: AVX2 is present (checked above).
                unsafe {
                    super::super::spring_avx2::add_spring_forces(
                        &mut v_ifs,
                        &pos,
                        1e11,
                        1e11,
                        fracture,
                        &mut v_force,
                        &mut v_breaks,
                    )
                };
                if fracture.is_some() {
                    assert!(!s_breaks.is_empty() && s_breaks.len() < ifs.len() / 8, "{} breaks", s_breaks.len());
                }
                let bits = |v: &[[f64; 2]]| v.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect::<Vec<_>>();
                assert!(bits(&s_force) == bits(&v_force), "forces differ");
                assert!(bits(&s_ifs.normal) == bits(&v_ifs.normal) && bits(&s_ifs.shear) == bits(&v_ifs.shear));
                assert_eq!(s_ifs.state, v_ifs.state);
                let key = |b: &Break| (b.interface, b.end, b.mode, b.normal.to_bits(), b.shear.to_bits());
                assert!(s_breaks.iter().map(key).eq(v_breaks.iter().map(key)), "break records differ");
            }
        }
    }
}
