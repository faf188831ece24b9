//! Adaptive viscous damping for static relaxation (Underwood's adaptive
//! dynamic relaxation).
//!
//! A viscous force `-c m v` on every free component makes the central
//! differences
//!
//! ```text
//! v(t + dt/2) = [(1 - c dt / 2) v(t - dt/2) + dt F(t) / m] / (1 + c dt / 2)
//! ```
//!
//! (the damping force taken at the central velocity, so the scheme keeps
//! its stable step `omega dt <= 2` for any `c >= 0`). A static relaxation
//! is fastest when `c` critically damps the lowest mode of the body,
//! `c = 2 omega_0` (1/s): the slowest error then decays as
//! `exp(-omega_0 t)`, in a number of steps proportional to
//! `omega_max / omega_0`, which for a mesh is its size in elements across
//! once the masses even out the nodes' own frequencies
//! ([`crate::dynamics::mass`]). Local damping at a fixed coefficient
//! instead damps every mode by about the same fraction per cycle, so its
//! steps scale with the slowest mode's period and, on a graded mesh, with
//! the ratio of its largest to smallest element.
//!
//! `omega_0` is not known in advance. It is estimated each step from the
//! Rayleigh quotient of the last step's motion `dx = v(t - dt/2) dt`,
//! whose stiffness product is the change of force it caused,
//! `K dx = -(F(t) - F(t - dt))`, so no stiffness is assembled:
//!
//! ```text
//! omega^2 = -sum_i dx_i (F_i(t) - F_i(t - dt)) / sum_i m_i dx_i^2     (1/s^2)
//! c = min(2 omega, 2 / dt)
//! ```
//!
//! over the free components `i`. For a linear body this is exactly the
//! quotient `dx^T K dx / dx^T M dx`, which is never below `omega_0^2`: the
//! damping errs on the side of overdamping the slowest mode, and falls
//! towards critical as the fast motion dies out and the slow modes are
//! what is left. The estimate follows a stiffness that changes (contact,
//! softening); where it is not positive (no motion) the step is undamped.
//! The static solution is the same as under any other damping: the force
//! vanishes there whatever `c` is.
//!
//! Underwood's own estimate is the quotient of the displacement `u = x - X`
//! with a diagonal stiffness `k_i = -(F_i(t) - F_i(t - dt)) / dx_i`.
//! Measured on the Griffith reference plate (365 elements, nodal masses,
//! 2026-12-24), it gave `c dt` between 3e-3 and 1.7e-2 where the quotient
//! above settles at 7e-4, and relaxed to an unbalanced-force ratio of 1e-5
//! in 1,725,300 steps against 26,900: where `dx_i` passes through zero at
//! a node, `k_i` is a ratio of two small numbers.
//!
//! Sources: P. Underwood, "Dynamic relaxation", in T. Belytschko and
//! T. J. R. Hughes (eds.), *Computational Methods for Transient Analysis*,
//! North-Holland, 1983, pp. 245-265 (the scheme, critical damping of the
//! lowest mode, the adaptive coefficient); with
//! fictitious masses also M. Papadrakakis, "A method for the automatic
//! evaluation of the dynamic relaxation parameters", *Comput. Methods
//! Appl. Mech. Engrg.* 25 (1981) 35-48.

use crate::model::Nodes;

/// The damping rate `c` (1/s) for the step from the nodes' current state,
/// with `force_prev` the unbalanced force of the step before (N, one per
/// node) and `dt` the step (s); 0 when nothing moved. Summed node by node
/// in order: the same bits on any thread count.
pub fn rate(nodes: &Nodes, force_prev: &[[f64; 2]], dt: f64) -> f64 {
    assert_eq!(force_prev.len(), nodes.len(), "a previous force per node");
    let (mut kxx, mut mxx) = (0.0f64, 0.0f64);
    for i in 0..nodes.len() {
        let m = nodes.mass[i];
        for c in 0..2 {
            if nodes.fixed[i] & (1 << c) == 0 {
                let dx = dt * nodes.vel[i][c];
                kxx -= dx * (nodes.force[i][c] - force_prev[i][c]);
                mxx += m * dx * dx;
            }
        }
    }
    if kxx > 0.0 && mxx > 0.0 { (2.0 * (kxx / mxx).sqrt()).min(2.0 / dt) } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::rate;
    use crate::model::Nodes;

    /// Two free components on springs `k` (N/m) to the ground, masses `m`,
    /// at displacement `u` and velocity `v` each: their forces now and a
    /// step ago.
    fn pair(k: [f64; 2], m: f64, u: [f64; 2], v: [f64; 2], dt: f64) -> (Nodes, Vec<[f64; 2]>) {
        let nodes = Nodes {
            pos: vec![[u[0], 0.0], [u[1], 0.0]],
            pos0: vec![[0.0; 2]; 2],
            vel: vec![[v[0], 0.0], [v[1], 0.0]],
            force: vec![[-k[0] * u[0], 0.0], [-k[1] * u[1], 0.0]],
            ext: vec![[0.0; 2]; 2],
            mass: vec![m; 2],
            parent: vec![0, 1],
            fixed: vec![2, 2],
            vel_bc: vec![[0.0; 2]; 2],
        };
        let prev = (0..2).map(|i| [-k[i] * (u[i] - v[i] * dt), 0.0]).collect();
        (nodes, prev)
    }

    /// One oscillator: exactly `2 sqrt(k / m)`; two, the quotient of their
    /// motion, between the two frequencies and weighted by it.
    #[test]
    fn the_rate_is_the_rayleigh_quotient_of_the_motion() {
        let (m, dt) = (2.5, 1e-5);
        let (nodes, prev) = pair([4e6, 4e6], m, [1e-3, -2e-4], [3.0, 0.5], dt);
        let exact = 2.0 * (4e6f64 / m).sqrt();
        assert!((rate(&nodes, &prev, dt) - exact).abs() < 1e-9 * exact);
        let (nodes, prev) = pair([1e6, 9e6], m, [1e-3, 1e-3], [1.0, 2.0], dt);
        // (1e6 * 1 + 9e6 * 4) / (m * 5)
        let exact = 2.0 * ((1e6 + 9e6 * 4.0) / (5.0 * m)).sqrt();
        assert!((rate(&nodes, &prev, dt) - exact).abs() < 1e-9 * exact);
    }

    /// No motion: no damping; a stiffness above the step's limit is
    /// capped at `2 / dt`; constrained components do not count.
    #[test]
    fn degenerate_states_give_no_or_capped_damping() {
        let dt = 1e-5;
        let (nodes, prev) = pair([4e6, 4e6], 2.5, [1e-3, 1e-3], [0.0, 0.0], dt);
        assert_eq!(rate(&nodes, &prev, dt), 0.0);
        let (nodes, prev) = pair([1e14, 1e14], 1.0, [1e-3, 1e-3], [1.0, 1.0], dt);
        assert_eq!(rate(&nodes, &prev, dt), 2.0 / dt);
        let (mut nodes, prev) = pair([1e6, 9e6], 2.5, [1e-3, 1e-3], [1.0, 2.0], dt);
        nodes.fixed[1] = 3;
        let exact = 2.0 * (1e6f64 / 2.5).sqrt();
        assert!((rate(&nodes, &prev, dt) - exact).abs() < 1e-9 * exact);
    }
}
