//! Local non-viscous damping (seed eq. 9; Cundall's local damping).
//!
//! Per node and per component,
//!
//! ```text
//! F_d = -alpha |F| sign(v(t - dt/2))
//! ```
//!
//! with `F` the unbalanced force (N) and `alpha` in [0, 1) (0.8 by default).
//! It always opposes the velocity half a step back, so its power against
//! that velocity is never positive. It damps each node in proportion to how
//! far it is from equilibrium, so it vanishes at the quasi-static solution
//! and does not change it.
//!
//! The velocity it opposes is half a step old. For the highest modes at
//! the full stable step the phase advances by up to about 120 degrees a
//! step (`2 asin(omega dt / 2)`, `omega dt` up to `0.9 * 2 / sqrt(1 +
//! alpha)`), and that old sign is often not the sign of the motion the
//! force acts on. With a small alpha those modes may then hardly be damped.
//! Measured on a static relaxation (the verification harness's single-flaw
//! specimen, 856 elements, masses equalised, alpha = 0.1): at the full step
//! the unbalanced-force ratio stayed near 1e-3 for 200,000 steps; at half
//! the step it fell to 4e-6. At the default alpha = 0.8, `omega dt` stays
//! at 1.34 or below. A static relaxation at small alpha that stalls may do
//! better at a smaller `[time] safety`.

/// How a simulation is damped: one of three kinds.
///
/// * `Off`: undamped central differences (they conserve energy up to
///   `O(dt^2)`).
/// * `Local`: the local non-viscous damping above, with coefficient
///   `alpha` in [0, 1), of each node's motion relative to a reference
///   ([`Against`]). It lowers the stable step by `1 / sqrt(1 + alpha)`
///   ([`crate::dynamics::timestep`]).
/// * `Kinetic`: for static relaxation (Cundall's kinetic damping of
///   dynamic relaxation; Underwood 1983): each time the kinetic energy
///   falls from one step to the next, a peak has been passed, and every
///   free velocity is set to zero. It takes the whole body to rest near
///   each maximum of its kinetic energy, which removes the slow modes that
///   local damping leaves ringing (the bending of a slender beam); the
///   static solution is the same. No local damping acts with it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum Damping {
    Off,
    Local { alpha: f64, against: Against },
    Kinetic,
}

/// The motion local damping measures each node's velocity against.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum Against {
    /// An affine velocity field of the reference position (at rest by
    /// default; the uniaxial motion between two platens when a scene
    /// starts on it).
    Frame(DampingFrame),
    /// Each node's own mean velocity, a moving average over about `steps`
    /// steps ([`crate::dynamics::integrate::integrate`]'s equation).
    MeanMotion { steps: f64 },
}

impl Damping {
    /// Local damping with coefficient `alpha` against the frame at rest.
    pub fn local(alpha: f64) -> Damping {
        Damping::Local { alpha, against: Against::Frame(DampingFrame::default()) }
    }

    /// The local damping coefficient (0 when there is no local damping).
    pub fn alpha(&self) -> f64 {
        match self {
            Damping::Local { alpha, .. } => *alpha,
            _ => 0.0,
        }
    }

    /// The frame local damping measures against (at rest unless it is one).
    pub fn frame(&self) -> DampingFrame {
        match self {
            Damping::Local { against: Against::Frame(f), .. } => *f,
            _ => DampingFrame::default(),
        }
    }

    /// The averaging length of the mean motion local damping measures
    /// against, steps; 0 when it measures against a frame or is off.
    pub fn mean_steps(&self) -> f64 {
        match self {
            Damping::Local { against: Against::MeanMotion { steps }, .. } => *steps,
            _ => 0.0,
        }
    }
}

/// The velocity local damping measures motion against, m/s: an affine
/// field of the reference position, `v_ref(X) = [x0 + xx X_x, y0 + yy X_y]`.
///
/// Local damping brakes every node that moves while it is unbalanced. In a
/// specimen strained steadily between platens, every node moves, and the
/// small unbalanced forces of the stress waves then add up to a drag
/// against the loading itself: the far platen feels less than the near
/// one. Measured against the homogeneous quasi-static motion of the
/// specimen instead ([`crate::scene::InitialVelocity::Uniaxial`]), the
/// damping acts only on departures from it, and still vanishes at the
/// quasi-static state. The default frame is at rest: plain local damping.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct DampingFrame {
    pub x0: f64,
    pub xx: f64,
    pub y0: f64,
    pub yy: f64,
}

impl DampingFrame {
    #[inline(always)]
    pub fn velocity(&self, x: [f64; 2]) -> [f64; 2] {
        [self.x0 + self.xx * x[0], self.y0 + self.yy * x[1]]
    }
}

/// The damping force for unbalanced force `f` and half-step velocity `v`.
/// Branch-free: near equilibrium the sign of `v` is noise, and a branch
/// on it would be mispredicted half the time.
#[inline(always)]
pub fn local_damping(f: f64, v: f64, alpha: f64) -> f64 {
    let sign = (v > 0.0) as u8 as f64 - (v < 0.0) as u8 as f64;
    -alpha * f.abs() * sign
}

#[cfg(test)]
mod tests {
    use super::local_damping;

    #[test]
    fn opposes_motion_and_is_bounded() {
        for &f in &[-3.0, 0.0, 2.5] {
            for &v in &[-1.0, 0.0, 1e-30, 4.0] {
                let d = local_damping(f, v, 0.8);
                assert!(d * v <= 0.0);
                assert!(d.abs() <= 0.8 * f64::abs(f));
            }
        }
        assert_eq!(local_damping(2.0, 0.0, 0.8), 0.0);
    }
}
