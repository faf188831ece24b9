//! Central differences (seed eqs. 10-11) with boundary conditions.
//!
//! ```text
//! v(t + dt/2) = v(t - dt/2) + (F(t) + F_d(t)) / m * dt
//! x(t + dt)   = x(t) + v(t + dt/2) * dt
//! ```
//!
//! A constrained component takes its prescribed velocity instead (zero for
//! fixed and roller conditions, the platen speed for a velocity boundary);
//! the force it would have felt is the boundary's reaction. The loop also
//! returns the kinetic energy at time t, `sum m |v(t)|^2 / 2` with the
//! central `v(t) = (v(t - dt/2) + v(t + dt/2)) / 2` (so that it sums with
//! the potential energy of x(t) to a conserved total), and the
//! first node whose state is not finite or has moved more than
//! `max_travel` metres, which marks a diverged run.
//!
//! It also returns the step's energy flows, with the central velocity
//! `v(t)` and `dx = v(t) dt` (the trapezoidal work of a force over the
//! step, so that the sums telescope against the potential energy):
//!
//! ```text
//! damped  = - sum_free F_d . v(t) dt          (J, local damping)
//! work_in =   sum_free F_ext . v(t) dt
//!           - sum_constrained (F - F_ext) . v(t) dt   (J, boundaries)
//! ```
//!
//! A constrained component moves at its prescribed velocity whatever
//! acts on it: the boundary supplies the reaction `-(F - F_ext)` to the
//! internal force there, and that reaction's work enters the body. With
//! them the balance `work_in = d(kinetic + potential) + damped` holds
//! step by step up to `O(dt^2)` (issue 8's energy balance).

use super::damping::{DampingFrame, local_damping};
use crate::model::Nodes;

/// What one integration pass saw.
#[derive(Debug, Clone, Copy, Default)]
pub struct IntegrateOut {
    /// Kinetic energy at `t`, from the central velocity, J.
    pub kinetic: f64,
    /// Energy dissipated by local damping in this step, J.
    pub damped: f64,
    /// Work done on the body by boundaries and external forces in this
    /// step, J.
    pub work_in: f64,
    /// The first node found non-finite or beyond `max_travel`.
    pub diverged: Option<u32>,
}

/// One chunk's share of an integration pass.
#[derive(Debug, Clone, Copy, Default)]
pub struct Partial {
    /// Twice the kinetic energy, J.
    pub kinetic: f64,
    pub damped: f64,
    pub work_in: f64,
    /// A node is non-finite or too far.
    pub bad: bool,
}

/// Nodes per parallel task. Fixed, not derived from the thread count, so
/// that the kinetic energy (summed per chunk, then over the chunks in
/// order) is the same bit for bit on any number of threads.
pub const CHUNK: usize = 2048;

/// Advance every node by one step, in parallel over fixed chunks of nodes;
/// `partials` holds one [`Partial`] per chunk
/// (`nodes.len().div_ceil(CHUNK)` of them).
pub fn integrate(
    nodes: &mut Nodes,
    dt: f64,
    alpha: f64,
    frame: &DampingFrame,
    max_travel: f64,
    partials: &mut [Partial],
) -> IntegrateOut {
    use rayon::prelude::*;
    let max2 = max_travel * max_travel;
    let (mass, fixed, vel_bc, force, ext, pos0) =
        (&nodes.mass, &nodes.fixed, &nodes.vel_bc, &nodes.force, &nodes.ext, &nodes.pos0);
    assert_eq!(partials.len(), nodes.pos.len().div_ceil(CHUNK), "one partial per chunk of nodes");
    let kernel = |chunk: usize, pos: &mut [[f64; 2]], vel: &mut [[f64; 2]]| {
        let (mut kinetic, mut damped, mut work_in) = (0.0, 0.0, 0.0);
        // Whether any node is non-finite or too far: a flag the loop
        // carries without a branch; the node is looked for only then.
        let mut bad = false;
        // The chunk's own rows of every field, all of one length: the loop
        // then needs no bounds checks, and the fields' addresses stay in
        // registers.
        let rows = chunk * CHUNK..chunk * CHUNK + pos.len();
        let (mass, fixed, vel_bc) = (&mass[rows.clone()], &fixed[rows.clone()], &vel_bc[rows.clone()]);
        let (force, ext, pos0) = (&force[rows.clone()], &ext[rows.clone()], &pos0[rows]);
        let frame = *frame;
        for (j, (p, vel)) in pos.iter_mut().zip(vel.iter_mut()).enumerate() {
            let m = mass[j];
            let old = *vel;
            let mut v = old;
            let x0 = pos0[j];
            let rel = frame.velocity(x0);
            for c in 0..2 {
                let f = force[j][c];
                if fixed[j] & (1 << c) != 0 {
                    v[c] = vel_bc[j][c];
                    work_in -= (f - ext[j][c]) * (0.5 * (old[c] + v[c]));
                } else {
                    let fd = local_damping(f, v[c] - rel[c], alpha);
                    v[c] += (f + fd) * (dt / m);
                    let central = 0.5 * (old[c] + v[c]);
                    damped -= fd * central;
                    work_in += ext[j][c] * central;
                }
            }
            p[0] += v[0] * dt;
            p[1] += v[1] * dt;
            let (cx, cy) = (0.5 * (old[0] + v[0]), 0.5 * (old[1] + v[1]));
            *vel = v;
            kinetic += m * (cx * cx + cy * cy);
            let (ux, uy) = (p[0] - x0[0], p[1] - x0[1]);
            let d2 = ux * ux + uy * uy;
            bad |= d2.is_nan() | (d2 > max2);
        }
        Partial { kinetic, damped: damped * dt, work_in: work_in * dt, bad }
    };
    if partials.len() == 1 || rayon::current_num_threads() == 1 {
        // One chunk or one thread: no parallel work to start; the chunks
        // in order, so the same sums.
        let chunks = nodes.pos.chunks_mut(CHUNK).zip(nodes.vel.chunks_mut(CHUNK));
        for (chunk, ((pos, vel), part)) in chunks.zip(partials.iter_mut()).enumerate() {
            *part = kernel(chunk, pos, vel);
        }
    } else {
        (nodes.pos.par_chunks_mut(CHUNK), nodes.vel.par_chunks_mut(CHUNK), partials.par_iter_mut())
            .into_par_iter()
            .enumerate()
            .for_each(|(chunk, (pos, vel, part))| *part = kernel(chunk, pos, vel));
    }
    let kinetic: f64 = partials.iter().map(|p| p.kinetic).sum();
    let damped: f64 = partials.iter().map(|p| p.damped).sum();
    let work_in: f64 = partials.iter().map(|p| p.work_in).sum();
    let diverged = partials
        .iter()
        .any(|p| p.bad)
        .then(|| {
            nodes.pos.iter().zip(&nodes.pos0).position(|(p, p0)| {
                let d2 = (p[0] - p0[0]).powi(2) + (p[1] - p0[1]).powi(2);
                d2.is_nan() || d2 > max2
            })
        })
        .flatten()
        .map(|i| i as u32);
    IntegrateOut { kinetic: 0.5 * kinetic, damped, work_in, diverged }
}
