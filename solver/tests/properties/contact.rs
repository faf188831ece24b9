//! Semi-spring contact (seed eq. 8, `docs/method.md` section 5), on the kernels
//! [`detect`] and [`apply`], for two triangles.
//!
//! Element 0 (nodes 0, 1, 2) and element 1 (nodes 3, 4, 5); every edge is
//! active and every edge of one is a candidate against every edge of the
//! other. Two kinds of configuration:
//!
//! * generic: two triangles of any shape, size and orientation, placed so
//!   that they overlap or not, with any velocities and any shear carried
//!   over from the last step;
//! * face to face: the first triangle's edge 0 pressed a known depth into
//!   the second's edge 0 (its semi-springs placed first, the edge through
//!   them), with margins that keep every other semi-spring clear, so that
//!   exactly two contacts exist whose gaps are known.
//!
//! And whole steps of [`fdem::Simulation`] on a small free block with
//! flaws, jolted so that springs break and faces touch, for momentum.

use fdem::Simulation;
use fdem::contact::semi_spring::{Contact, ContactParams, INDENT, apply, detect, detect_and_apply};
use fdem::drive::{Flow, Rules, drive};
use proptest::prelude::*;

use crate::{EPS, angles, config, log_uniform, norm, rotate, triangle};

const ALL_EDGES: [u32; 6] = [0, 1, 2, 3, 4, 5];

/// Every edge of element 0 against every edge of element 1 (indices into
/// [`ALL_EDGES`]).
fn pairs() -> Vec<[u32; 2]> {
    (0..3).flat_map(|i| (3..6).map(move |j| [i, j])).collect()
}

/// Contact constants: stiffnesses, friction coefficients and a step.
fn params() -> impl Strategy<Value = ContactParams> {
    (log_uniform(1e6, 1e12), log_uniform(0.1, 10.0), 0.0..=1.5f64, 0.0..=1.5f64, log_uniform(1e-8, 1e-3)).prop_map(
        |(kn, ratio, friction, flaw_friction, dt)| ContactParams { kn, ks: ratio * kn, friction, flaw_friction, dt },
    )
}

#[derive(Debug, Clone)]
struct Scene {
    pos: Vec<[f64; 2]>,
    vel: Vec<[f64; 2]>,
    flaw_edge: Vec<bool>,
    /// Shear carried over, per (semi-spring, target) found in contact, as a
    /// multiple of its normal force `kn |g|` (beyond the friction limit
    /// where the multiple is above mu: a normal force that fell).
    carried: Vec<f64>,
    /// Size of the first triangle, m.
    size: f64,
}

/// Two triangles of any shape: the first from a centre (within ten sizes
/// of the origin), a size and two angles; the second as big as a third to
/// three times it, its centre up to one and a half sizes away: they overlap
/// or not, any way.
fn generic() -> impl Strategy<Value = Scene> {
    (
        (log_uniform(1e-3, 1.0), (-10.0..=10.0f64, -10.0..=10.0f64), -4.0..4.0f64, angles(5.0)),
        (log_uniform(0.3, 3.0), 0.0..=1.5f64, -4.0..4.0f64, -4.0..4.0f64, angles(5.0)),
        prop::collection::vec((-1.0..=1.0f64, -1.0..=1.0f64), 6),
        log_uniform(1e-3, 1e3),
        prop::collection::vec(any::<bool>(), 6),
        prop::collection::vec(-2.0..=2.0f64, 36),
    )
        .prop_map(
            |((l1, (cx, cy), th1, (a1, b1)), (ratio, dist, dir, th2, (a2, b2)), v, speed, flaw_edge, carried)| {
                let c1 = [cx * l1, cy * l1];
                let c2 = [c1[0] + dist * l1 * dir.cos(), c1[1] + dist * l1 * dir.sin()];
                let mut pos = triangle(c1, l1, th1, a1, b1).to_vec();
                pos.extend(triangle(c2, ratio * l1, th2, a2, b2));
                // Velocities up to `speed` sizes per second: with steps of 1e-8
                // to 1e-3 s, slips from nothing to far beyond a penetration.
                let vel = v.into_iter().map(|(x, y)| [x * speed * l1, y * speed * l1]).collect();
                Scene { pos, vel, flaw_edge, carried, size: l1 }
            },
        )
}

/// The contacts of a scene with the carried-over shear of `prev` made up:
/// detection first, then each contact's previous shear a multiple of its
/// normal force.
fn run(s: &Scene, p: &ContactParams) -> (Vec<Contact>, Vec<[f64; 2]>, f64, Vec<Contact>) {
    let mut prev = Vec::new();
    detect(&s.pos, &ALL_EDGES, &pairs(), &mut prev);
    for (c, &u) in prev.iter_mut().zip(s.carried.iter().cycle()) {
        c.shear = u * p.kn * c.gap.abs();
    }
    let mut list = Vec::new();
    detect(&s.pos, &ALL_EDGES, &pairs(), &mut list);
    let mut force = vec![[0.0; 2]; 6];
    let dissipated = apply(&s.pos, &s.vel, &mut list, &prev, p, &s.flaw_edge, &mut force);
    (list, force, dissipated, prev)
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Net force and moment about the origin of the node forces, and the sums
/// of `|f|` and `|x| |f|` that bound their round-off.
fn resultant(pos: &[[f64; 2]], force: &[[f64; 2]]) -> ([f64; 2], f64, f64, f64) {
    let (mut f, mut m, mut fs, mut ms) = ([0.0; 2], 0.0, 0.0, 0.0);
    for (x, g) in pos.iter().zip(force) {
        f[0] += g[0];
        f[1] += g[1];
        m += cross(*x, *g);
        fs += norm(*g);
        ms += norm(*x) * norm(*g);
    }
    (f, m, fs, ms)
}

/// The friction coefficient of a contact: the flaw's where either face is
/// a flaw face.
fn mu_of(c: &Contact, p: &ContactParams, flaw_edge: &[bool]) -> f64 {
    if flaw_edge[(c.spring / 2) as usize] || flaw_edge[c.target as usize] { p.flaw_friction } else { p.friction }
}

/// The point of semi-spring `spring` and the point of the target edge
/// under it, with their velocities: the relative tangential motion they
/// make over a step is the contact's slip.
fn slip(pos: &[[f64; 2]], vel: &[[f64; 2]], c: &Contact, dt: f64) -> f64 {
    let (e, end) = (c.spring / 2, c.spring % 2);
    let (i, j) = (3 * (e / 3) + e % 3, 3 * (e / 3) + (e % 3 + 1) % 3);
    let (a, b) = (3 * (c.target / 3) + c.target % 3, 3 * (c.target / 3) + (c.target % 3 + 1) % 3);
    let xi = if end == 0 { INDENT } else { 1.0 - INDENT };
    let lerp = |u: [f64; 2], v: [f64; 2], w: f64| [(1.0 - w) * u[0] + w * v[0], (1.0 - w) * u[1] + w * v[1]];
    let (i, j, a, b) = (i as usize, j as usize, a as usize, b as usize);
    let vp = lerp(vel[i], vel[j], xi);
    let vq = lerp(vel[a], vel[b], c.s);
    let d = [pos[b][0] - pos[a][0], pos[b][1] - pos[a][1]];
    let l = norm(d);
    ((vp[0] - vq[0]) * d[0] + (vp[1] - vq[1]) * d[1]) / l * dt
}

proptest! {
    #![proptest_config(config(1024))]

    /// The fused kernel a step runs, [`detect_and_apply`] (shear carried
    /// per candidate pair), finds the same contacts with the same forces,
    /// friction work and carried shear as [`detect`] then [`apply`], on
    /// which the other properties are checked; only the order of the sums
    /// differs (a few eps of the sizes).
    #[test]
    fn the_fused_kernel_matches_detect_then_apply(s in generic(), p in params()) {
        let (list, force, dissipated, prev) = run(&s, &p);
        let pairs = pairs();
        let mut shear: Vec<[f64; 4]> = pairs
            .iter()
            .map(|&[i, j]| {
                let (e1, e2) = (ALL_EDGES[i as usize], ALL_EDGES[j as usize]);
                let mut slots = [0.0; 4];
                for (slot, value) in slots.iter_mut().enumerate() {
                    let (src, tgt) = if slot < 2 { (e1, e2) } else { (e2, e1) };
                    let key = (2 * src + slot as u32 % 2, tgt);
                    *value = prev.iter().find(|c| (c.spring, c.target) == key).map_or(0.0, |c| c.shear);
                }
                slots
            })
            .collect();
        let (mut fused, mut fforce) = (Vec::new(), vec![[0.0; 2]; 6]);
        let fdiss = detect_and_apply(
            &s.pos, &s.vel, &ALL_EDGES, &pairs, &mut shear, &p, &s.flaw_edge, &mut fforce, &mut fused,
        );
        fused.sort_by_key(|c| (c.spring, c.target));
        prop_assert_eq!(&fused, &list);
        let size: f64 = force.iter().map(|f| norm(*f)).sum();
        for (a, b) in force.iter().zip(&fforce) {
            prop_assert!(norm([a[0] - b[0], a[1] - b[1]]) <= 8.0 * EPS * size, "{:?} vs {:?}", a, b);
        }
        prop_assert!((fdiss - dissipated).abs() <= 8.0 * EPS * dissipated, "friction work {} vs {}", fdiss, dissipated);
        for c in &list {
            let half = usize::from(c.spring / 2 >= 3);
            let k = pairs
                .iter()
                .position(|&pair| pair[half] == c.spring / 2 && pair[1 - half] == c.target)
                .unwrap();
            prop_assert_eq!(shear[k][2 * half + (c.spring % 2) as usize], c.shear, "carried shear of {:?}", c);
        }
    }

    /// A contact pushes, never pulls: every normal force is compressive
    /// (tension positive, so `<= 0`), whatever the configuration.
    #[test]
    fn the_normal_force_is_never_tensile(s in generic(), p in params()) {
        let (list, ..) = run(&s, &p);
        for c in &list {
            prop_assert!(c.normal <= 0.0, "tensile contact force {} ({:?})", c.normal, c);
            prop_assert!(c.gap < 0.0, "contact with an open gap {}", c.gap);
        }
    }

    /// Coulomb: the friction force never exceeds mu times the normal force
    /// (up to the one rounding of `mu Fn`), with the flaw's mu on a flaw
    /// face.
    #[test]
    fn friction_never_exceeds_mu_times_the_normal_force(s in generic(), p in params()) {
        let (list, ..) = run(&s, &p);
        for c in &list {
            let limit = mu_of(c, &p, &s.flaw_edge) * -c.normal;
            prop_assert!(c.shear.abs() <= limit * (1.0 + 2.0 * EPS), "|Fs| = {} > mu |Fn| = {}", c.shear.abs(), limit);
        }
    }

    /// Newton's third law: what the contacts do to one triangle, they undo
    /// on the other; the node forces sum to zero (to the round-off of the
    /// sum of their sizes), so momentum is conserved.
    #[test]
    fn contact_forces_are_equal_and_opposite(s in generic(), p in params()) {
        let (_, force, ..) = run(&s, &p);
        let (f, _, fs, _) = resultant(&s.pos, &force);
        // Each force is spread over four nodes with weights that sum to
        // zero, each product rounded once: a few eps of the sizes.
        prop_assert!(norm(f) <= 8.0 * EPS * fs, "net force {:?} of forces summing to {:e} N", f, fs);
        let (f0, f1) = (
            [force[0][0] + force[1][0] + force[2][0], force[0][1] + force[1][1] + force[2][1]],
            [force[3][0] + force[4][0] + force[5][0], force[3][1] + force[4][1] + force[5][1]],
        );
        prop_assert!(norm([f0[0] + f1[0], f0[1] + f1[1]]) <= 8.0 * EPS * fs, "{:?} on one, {:?} on the other", f0, f1);
    }

    /// Without friction the contact forces have no net moment: each normal
    /// force acts along the target's normal on both sides, through the
    /// semi-spring's point and the target point under it, so the pair is
    /// collinear (to round-off of the moments, `eps |x| |f|`).
    #[test]
    fn frictionless_contact_forces_have_no_net_moment(s in generic(), p in params()) {
        let p = ContactParams { friction: 0.0, flaw_friction: 0.0, ..p };
        let (_, force, ..) = run(&s, &p);
        let (_, m, _, ms) = resultant(&s.pos, &force);
        prop_assert!(m.abs() <= 32.0 * EPS * ms, "net moment {:e} N m (scale {:e})", m, ms);
    }

    /// Separated faces exert no force: two triangles on either side of a
    /// line, any gap apart (from a part in 1e9 of their size up), find no
    /// contact and push nothing.
    #[test]
    fn separated_faces_exert_no_force(
        s in generic(), p in params(), dir in -4.0..4.0f64, gap in log_uniform(1e-9, 1.0)
    ) {
        // Slide the second triangle along u until it clears the first.
        let u = [dir.cos(), dir.sin()];
        let along = |x: &[f64; 2]| x[0] * u[0] + x[1] * u[1];
        let top = s.pos[..3].iter().map(along).fold(f64::NEG_INFINITY, f64::max);
        let bottom = s.pos[3..].iter().map(along).fold(f64::INFINITY, f64::min);
        let shift = top - bottom + gap * s.size;
        let mut s = s;
        for x in &mut s.pos[3..] {
            *x = [x[0] + shift * u[0], x[1] + shift * u[1]];
        }
        let (list, force, dissipated, _) = run(&s, &p);
        prop_assert!(list.is_empty(), "contacts across a gap of {:e} m: {:?}", gap * s.size, list);
        prop_assert!(force.iter().all(|f| *f == [0.0; 2]) && dissipated == 0.0);
    }

    /// Friction never makes energy. Over a step each contact's friction
    /// spring takes the work `-w Fs slip` of the forces on the relative
    /// motion and stores `w Fs^2 / (2 ks)`; what it dissipates, the work
    /// in minus the change of what it stores, is never negative, and
    /// neither is the friction work the kernel reports.
    #[test]
    fn friction_work_is_never_negative(s in generic(), p in params()) {
        let (list, _, dissipated, prev) = run(&s, &p);
        prop_assert!(dissipated >= 0.0, "reported friction work {}", dissipated);
        for c in &list {
            let before = prev.iter().find(|q| (q.spring, q.target) == (c.spring, c.target)).map_or(0.0, |q| q.shear);
            let sl = slip(&s.pos, &s.vel, c, p.dt);
            let work = -c.weight * c.shear * sl;
            let stored = c.weight * (c.shear * c.shear - before * before) / (2.0 * p.ks);
            // Round-off: a few eps of each term.
            let tol = 16.0 * EPS * (work.abs() + c.weight * (c.shear * c.shear + before * before) / p.ks);
            prop_assert!(work - stored >= -tol, "contact {:?}: work in {:e} J, stored {:e} J", c, work, stored);
        }
    }
}

// ---------------------------------------------------------------------------
// Face to face.

/// The first triangle's edge 0 pressed into the second's edge 0, in a
/// local frame where the target edge runs from (0, 0) to (L, 0) with the
/// target above it: the semi-springs of the source edge are placed at
/// `(s_k L, depth_k)` (inside the target, `s_k` in [0.15, 0.85] with
/// `s_0 - s_1 >= 0.2`, depths 1e-4 L to 1e-2 L) and the edge drawn
/// through them; both apexes stand at least L / 2 off the edge, base
/// angles of the target 45 to 80 degrees. No other semi-spring is within a
/// hundredth of L of a triangle it could enter.
#[derive(Debug, Clone, Copy)]
struct Face {
    size: f64,
    s: [f64; 2],
    depth: [f64; 2],
    target_angles: (f64, f64),
    source_height: f64,
    source_apex_shift: f64,
}

fn face() -> impl Strategy<Value = Face> {
    (
        log_uniform(1e-3, 1.0),
        0.2..=0.7f64,
        0.0..=1.0f64,
        [log_uniform(1e-4, 1e-2), log_uniform(1e-4, 1e-2)],
        (45f64.to_radians()..=80f64.to_radians(), 45f64.to_radians()..=80f64.to_radians()),
        0.5..=2.0f64,
        -0.2..=0.2f64,
    )
        .prop_map(|(size, width, at, depth, target_angles, source_height, source_apex_shift)| {
            // s_1 = start, s_0 = start + width, both in [0.15, 0.85].
            let start = 0.15 + at * (0.7 - width);
            Face { size, s: [start + width, start], depth, target_angles, source_height, source_apex_shift }
        })
}

impl Face {
    /// Node positions in the local frame (target edge on the x axis).
    fn local(&self) -> Vec<[f64; 2]> {
        let l = self.size;
        let p = [0, 1].map(|k| [self.s[k] * l, self.depth[k] * l]);
        let r = INDENT / (1.0 - 2.0 * INDENT);
        let d = [p[1][0] - p[0][0], p[1][1] - p[0][1]];
        let i = [p[0][0] - r * d[0], p[0][1] - r * d[1]];
        let j = [p[1][0] + r * d[0], p[1][1] + r * d[1]];
        let mid = [0.5 * (i[0] + j[0]), 0.5 * (i[1] + j[1])];
        let k = [mid[0] + self.source_apex_shift * l, mid[1] - self.source_height * l];
        let (alpha, beta) = self.target_angles;
        let apex = l * beta.sin() / (alpha + beta).sin();
        let c = [apex * alpha.cos(), apex * alpha.sin()];
        vec![i, j, k, [0.0, 0.0], [l, 0.0], c]
    }

    /// Positions turned by `theta` and moved by `shift`.
    fn placed(&self, theta: f64, shift: [f64; 2]) -> Vec<[f64; 2]> {
        let sc = theta.sin_cos();
        self.local()
            .into_iter()
            .map(|x| {
                let q = rotate(x, sc);
                [q[0] + shift[0], q[1] + shift[1]]
            })
            .collect()
    }
}

fn shift() -> impl Strategy<Value = [f64; 2]> {
    (-10.0..=10.0f64, -10.0..=10.0f64).prop_map(|(x, y)| [x, y])
}

proptest! {
    #![proptest_config(config(1024))]

    /// Pressed face to face, exactly the two semi-springs of the source
    /// edge are in contact, each on the target edge at the foot point and
    /// depth it was placed at, pushing with `kn` times its penetration.
    #[test]
    fn the_normal_force_is_kn_times_the_penetration(
        f in face(), p in params(), theta in -4.0..4.0f64, at in shift()
    ) {
        let pos = f.placed(theta, [at[0] * f.size, at[1] * f.size]);
        let mut list = Vec::new();
        detect(&pos, &ALL_EDGES, &pairs(), &mut list);
        let found: Vec<_> = list.iter().map(|c| (c.spring, c.target)).collect();
        prop_assert_eq!(found, vec![(0, 3), (1, 3)]);
        let vel = vec![[0.0; 2]; 6];
        let mut force = vec![[0.0; 2]; 6];
        apply(&pos, &vel, &mut list, &[], &p, &[false; 6], &mut force);
        // Coordinates up to 16 L from the origin (shift and triangles)
        // carry round-off of eps 16 L, against depths of 1e-4 L at least.
        let x = 16.0 * f.size;
        for (k, c) in list.iter().enumerate() {
            let depth = f.depth[k] * f.size;
            let tol = 16.0 * EPS * x;
            prop_assert!((c.gap + depth).abs() <= tol, "gap {:e}, placed at depth {:e}", c.gap, depth);
            prop_assert!((c.s - f.s[k]).abs() <= tol / f.size, "foot at {}, placed at {}", c.s, f.s[k]);
            prop_assert!(
                (-c.normal - p.kn * depth).abs() <= p.kn * tol,
                "Fn = {:e}, kn d = {:e}", c.normal, p.kn * depth
            );
        }
    }

    /// Moving and turning the whole configuration rigidly (velocities
    /// turned with it) finds the same contacts with the same force sizes,
    /// and turns the node forces with it.
    #[test]
    fn a_rigid_motion_turns_the_forces_and_keeps_their_sizes(
        f in face(),
        p in params(),
        (t1, t2) in (-4.0..4.0f64, -4.0..4.0f64),
        (s1, s2) in (shift(), shift()),
        v in prop::collection::vec((-1.0..=1.0f64, -1.0..=1.0f64), 6),
        speed in log_uniform(1e-3, 1e3),
        carried in [-2.0..=2.0f64, -2.0..=2.0f64],
    ) {
        let l = f.size;
        let vel_local: Vec<[f64; 2]> = v.iter().map(|&(x, y)| [x * speed * l, y * speed * l]).collect();
        let mut out = Vec::new();
        for (theta, at) in [(t1, s1), (t2, s2)] {
            let pos = f.placed(theta, [at[0] * l, at[1] * l]);
            let sc = theta.sin_cos();
            let vel: Vec<_> = vel_local.iter().map(|&w| rotate(w, sc)).collect();
            let mut prev = Vec::new();
            detect(&pos, &ALL_EDGES, &pairs(), &mut prev);
            for (c, u) in prev.iter_mut().zip(carried) {
                c.shear = u * p.kn * f.depth[0] * l;
            }
            let mut list = Vec::new();
            detect(&pos, &ALL_EDGES, &pairs(), &mut list);
            let mut force = vec![[0.0; 2]; 6];
            let dissipated = apply(&pos, &vel, &mut list, &prev, &p, &[false; 6], &mut force);
            // Back to the local frame.
            let back = (-theta).sin_cos();
            out.push((list, force.into_iter().map(|g| rotate(g, back)).collect::<Vec<_>>(), dissipated));
        }
        let ((l1, f1, d1), (l2, f2, d2)) = (&out[0], &out[1]);
        prop_assert_eq!(l1.len(), 2);
        prop_assert_eq!(l2.len(), 2);
        // The gap is the difference of coordinates up to 16 L from the
        // origin, known to eps 16 L, against depths of 1e-4 L at least; the
        // shear adds the carried force and the slip, each known to a few eps.
        let rel = 64.0 * EPS * 16.0 / 1e-4;
        let fmax = p.kn * 1e-2 * l * (1.0 + 2.0 * p.friction.max(p.flaw_friction)) + 2.0 * p.kn * f.depth[0] * l;
        let slip_force = p.ks * 2.0 * speed * l * p.dt;
        let tol = rel * (fmax + slip_force);
        for (a, b) in l1.iter().zip(l2) {
            prop_assert_eq!((a.spring, a.target), (b.spring, b.target));
            prop_assert!((a.normal - b.normal).abs() <= tol, "normal {:e} vs {:e}", a.normal, b.normal);
            prop_assert!((a.shear - b.shear).abs() <= tol, "shear {:e} vs {:e}", a.shear, b.shear);
        }
        for (a, b) in f1.iter().zip(f2) {
            prop_assert!(norm([a[0] - b[0], a[1] - b[1]]) <= 2.0 * tol, "node force {:?} vs {:?}", a, b);
        }
        // Friction work, `(Fs_prev + Fs) (trial - Fs) / (2 ks)`: forces up
        // to `fmax` each known to `tol`, so a force difference over `ks`
        // known to `2 tol / ks`, against a sum up to `2 fmax`, and the slip,
        // at most 2 sqrt(2) speed L dt, times a force known to `tol`.
        let work_tol = tol * (4.0 * speed * l * p.dt + 4.0 * fmax / p.ks);
        prop_assert!((d1 - d2).abs() <= work_tol, "friction work {} vs {}", d1, d2);
    }

    /// Sticking and sliding by Coulomb's law, face to face: the faces move
    /// relative to each other along the target edge by `sigma` times the
    /// elastic slip `mu Fn / ks`, from a carried shear `beta mu Fn`. A
    /// contact whose elastic trial `beta - sigma` (in units of `mu Fn`)
    /// stays within 1 sticks and dissipates nothing; one that goes beyond
    /// slides at `mu Fn` against the slip; one already sliding
    /// (`beta = -sign(sigma)`) dissipates exactly Coulomb's `mu Fn |slip|`
    /// of its weight.
    #[test]
    fn friction_sticks_then_slides_by_coulombs_law(
        f in face(),
        p in params(),
        mu in 0.05..=1.5f64,
        sigma in -3.0..=3.0f64,
        beta in prop_oneof![Just(None), (-1.0..=1.0f64).prop_map(Some)],
    ) {
        let p = ContactParams { friction: mu, ..p };
        let l = f.size;
        // The target edge is the x axis: a uniform velocity of the source
        // slips both its semi-springs equally; each gets its own cap.
        let pos = f.local();
        let fn0 = p.kn * f.depth[0] * l;
        let fn1 = p.kn * f.depth[1] * l;
        // Slip the first contact by sigma elastic slips; the second slips
        // as much, which is sigma * fn0 / fn1 of its own.
        let slip0 = sigma * mu * fn0 / p.ks;
        let v = slip0 / p.dt;
        let vel = vec![[v, 0.0], [v, 0.0], [v, 0.0], [0.0; 2], [0.0; 2], [0.0; 2]];
        let mut prev = Vec::new();
        detect(&pos, &ALL_EDGES, &pairs(), &mut prev);
        let beta = beta.unwrap_or(-sigma.signum());
        for (c, fnor) in prev.iter_mut().zip([fn0, fn1]) {
            c.shear = beta * mu * fnor;
        }
        let mut list = Vec::new();
        detect(&pos, &ALL_EDGES, &pairs(), &mut list);
        let mut force = vec![[0.0; 2]; 6];
        let dissipated = apply(&pos, &vel, &mut list, &prev, &p, &[false; 6], &mut force);
        let mut expected_work = 0.0;
        // Relative round-off of the slip and the caps, a few eps of the
        // coordinates over the depth (at least 1e-4 L).
        let rel = 64.0 * EPS * 12.0 / 1e-4;
        for (c, fnor) in list.iter().zip([fn0, fn1]) {
            let cap = mu * fnor;
            let trial = beta * cap - p.ks * slip0;
            let sliding = trial.abs() > cap;
            let fs = if sliding { cap.copysign(trial) } else { trial };
            prop_assert!(
                (c.shear - fs).abs() <= rel * (cap + p.ks * slip0.abs()),
                "Fs = {:e}, expected {:e}", c.shear, fs
            );
            if sliding {
                expected_work += c.weight * cap * slip0.abs();
            }
        }
        let margin = |t: f64| (t.abs() - 1.0).abs();
        let trials = [fn0, fn1].map(|fnor| (beta * mu * fnor - p.ks * slip0) / (mu * fnor));
        if trials.iter().all(|&t| t.abs() < 1.0 && margin(t) > 1e-6) {
            prop_assert_eq!(dissipated, 0.0, "sticking contacts dissipated");
        }
        if beta == -sigma.signum() {
            prop_assert!((dissipated - expected_work).abs() <= rel * expected_work + f64::MIN_POSITIVE,
                "sliding work {:e}, Coulomb says {:e}", dissipated, expected_work);
        }
        prop_assert!(dissipated >= 0.0);
    }

    /// Friction's book over many steps is the work its forces take out of
    /// the motion, as central differences see it, less what the contacts
    /// store. Face to face, the source slides along the target edge by a
    /// slip per step drawn from `-3` to `3` elastic slips `mu Fn / ks`,
    /// steady or flipping sign every step (a chattering contact). A node
    /// moves by `v(t + dt/2) dt` under the force of `t`, so the kinetic
    /// energy loses that force against the mean of the two half-step
    /// velocities around it; over the steps `1..N` that is
    ///
    /// ```text
    /// W = - w Fs_0 slip_1 / 2 - sum_(k=1..N-1) w Fs_k (slip_k + slip_(k+1)) / 2
    ///     - w Fs_N slip_N / 2
    /// ```
    ///
    /// (the carried force `Fs_0` and the last `Fs_N` against the half-steps
    /// inside the run),
    ///
    /// and the book must equal `W - w (Fs_N^2 - Fs_0^2) / (2 ks)` summed
    /// over the contacts. Booking `mu Fn |slip|` in each sliding step fails
    /// this on a chattering contact by orders of magnitude.
    #[test]
    fn friction_books_the_work_against_the_mean_motion(
        f in face(),
        p in params(),
        mu in 0.05..=1.5f64,
        slips in prop::collection::vec(-3.0..=3.0f64, 2..40),
        chatter in prop::bool::ANY,
        beta in -1.0..=1.0f64,
    ) {
        let p = ContactParams { friction: mu, ..p };
        let l = f.size;
        let pos = f.local();
        let fn0 = p.kn * f.depth[0] * l;
        let mut prev = Vec::new();
        detect(&pos, &ALL_EDGES, &pairs(), &mut prev);
        let fns: Vec<f64> = prev.iter().map(|c| -c.gap * p.kn).collect();
        for (c, fnor) in prev.iter_mut().zip(&fns) {
            c.shear = beta * mu * fnor;
        }
        let start: Vec<f64> = prev.iter().map(|c| c.shear).collect();
        // The slip of step k, m, and each contact's shear after it.
        let slip_of = |k: usize| {
            let s = slips[k] * mu * fn0 / p.ks;
            if chatter { s.abs() * if k.is_multiple_of(2) { 1.0 } else { -1.0 } } else { s }
        };
        let (mut booked, mut shears) = (0.0, Vec::new());
        for k in 0..slips.len() {
            let v = slip_of(k) / p.dt;
            let vel = vec![[v, 0.0], [v, 0.0], [v, 0.0], [0.0; 2], [0.0; 2], [0.0; 2]];
            let mut list = Vec::new();
            detect(&pos, &ALL_EDGES, &pairs(), &mut list);
            let mut force = vec![[0.0; 2]; 6];
            booked += apply(&pos, &vel, &mut list, &prev, &p, &[false; 6], &mut force);
            shears.push(list.iter().map(|c| c.shear).collect::<Vec<f64>>());
            prev = list;
        }
        prop_assert!(prev.len() == start.len() && shears.iter().all(|s| s.len() == start.len()));
        let n = slips.len();
        let (mut expected, mut scale) = (0.0, 0.0);
        for c in 0..start.len() {
            let w = prev[c].weight;
            let fs = |k: usize| if k == 0 { start[c] } else { shears[k - 1][c] };
            // Trapezoids of each step's force over its slip, regrouped:
            // the force of step k against the mean slip around it.
            let mut work = -0.5 * w * fs(0) * slip_of(0) - 0.5 * w * fs(n) * slip_of(n - 1);
            for k in 1..n {
                work -= 0.5 * w * fs(k) * (slip_of(k - 1) + slip_of(k));
            }
            let stored = w * (fs(n) * fs(n) - fs(0) * fs(0)) / (2.0 * p.ks);
            expected += work - stored;
            scale += (1..=n).map(|k| w * fs(k).abs() * slip_of(k - 1).abs()).sum::<f64>();
        }
        // Each term is known to a few eps of itself; the caps and slips to
        // the round-off of the depth (at least 1e-4 L) in the coordinates.
        let rel = 64.0 * EPS * 12.0 / 1e-4;
        prop_assert!((booked - expected).abs() <= rel * scale + f64::MIN_POSITIVE,
            "booked {:e} J, the forces took out {:e} J (scale {:e})", booked, expected, scale);
        prop_assert!(booked >= -rel * scale);
    }

    /// Angular momentum: the contact forces on the two triangles have no
    /// net moment, with friction too. (They once had one: the reaction of
    /// each contact acted at the foot q = p - g n, leaving a couple
    /// `w g Fs`, which the failure message compares the net moment with;
    /// it now acts where the force's line through p crosses the target
    /// edge.)
    #[test]
    fn contact_forces_have_no_net_moment(s in generic(), p in params()) {
        let (list, force, ..) = run(&s, &p);
        let (_, m, _, ms) = resultant(&s.pos, &force);
        let couple: f64 = list.iter().map(|c| c.weight * c.gap * c.shear).sum();
        prop_assert!(
            m.abs() <= 32.0 * EPS * ms,
            "net moment {:e} N m (scale {:e}); sum of w g Fs = {:e}", m, ms, couple
        );
    }
}

/// The generic configurations are worth testing on: many have contacts,
/// and among those some stick, some slide, some on flaw faces.
#[test]
fn generic_configurations_make_contacts_that_stick_and_slide() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let (mut with, mut stick, mut slide, mut flaw, n) = (0, 0, 0, 0, 2000);
    for _ in 0..n {
        let s = generic().new_tree(&mut runner).unwrap().current();
        let p = params().new_tree(&mut runner).unwrap().current();
        let (list, ..) = run(&s, &p);
        with += usize::from(!list.is_empty());
        for c in &list {
            let mu = mu_of(c, &p, &s.flaw_edge);
            if c.shear.abs() == mu * -c.normal {
                slide += 1;
            } else {
                stick += 1;
            }
            flaw += usize::from(mu == p.flaw_friction);
        }
    }
    println!("{with} of {n} configurations in contact; {stick} contacts stick, {slide} slide, {flaw} on flaw faces");
    assert!(with * 5 > n, "only {with} of {n} configurations are in contact");
    assert!(stick > n / 10 && slide > n / 10 && flaw > n / 10, "{stick} stick, {slide} slide, {flaw} on flaws");
}

// ---------------------------------------------------------------------------
// Whole steps of a free assembly.

/// A free block of 2 to 4 by 2 to 4 structured cells, some interior edges
/// flaws (in contact from the start), every exploded node displaced at
/// random by `amp` cell sizes (1e-9 to 1e-5: from far inside the springs'
/// strength to well beyond it) and moving at random.
#[derive(Debug, Clone)]
struct Assembly {
    nx: usize,
    ny: usize,
    flaws: Vec<bool>,
    amp: f64,
    jolt: Vec<(f64, f64, f64, f64)>,
    speed: f64,
}

fn assembly() -> impl Strategy<Value = Assembly> {
    (
        2usize..=4,
        2usize..=4,
        prop::collection::vec(prop::bool::weighted(0.3), 60),
        log_uniform(1e-9, 1e-5),
        prop::collection::vec((-1.0..=1.0f64, -1.0..=1.0f64, -1.0..=1.0f64, -1.0..=1.0f64), 96),
        log_uniform(1e-6, 1e-2),
    )
        .prop_map(|(nx, ny, flaws, amp, jolt, speed)| Assembly { nx, ny, flaws, amp, jolt, speed })
}

fn simulation_of(a: &Assembly) -> fdem::Simulation {
    use fdem::mesh::generate::structured;
    use fdem::scene::{Material, Plane, Springs};
    let cell = 0.01;
    let mut mesh = structured(cell * a.nx as f64, cell * a.ny as f64, a.nx, a.ny);
    let mut shared: Vec<[u32; 2]> = {
        let mut count = std::collections::HashMap::new();
        for t in &mesh.triangles {
            for k in 0..3 {
                *count.entry(fdem::mesh::edge_key(t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        count.into_iter().filter(|&(_, n)| n == 2).map(|(e, _)| e).collect()
    };
    shared.sort_unstable();
    mesh.flaw_edges = shared.into_iter().zip(&a.flaws).filter(|&(_, &f)| f).map(|(e, _)| (e, 0)).collect();
    let material =
        Material { youngs_modulus: 2e10, poisson_ratio: 0.25, density: 2700.0, thickness: 0.1, plane: Plane::Strain };
    let springs = Springs {
        kn: 1e11,
        ks: 1e11,
        tensile_strength: 2e4,
        cohesion: 1e5,
        friction: 0.6,
        flaw_friction: 0.3,
        softening: None,
    };
    let mut sim = fdem::Simulation::from_model(fdem::mesh::explode::explode(&mesh), &material, &springs, 0.0, 1.0);
    let n = &mut sim.model.nodes;
    for i in 0..n.len() {
        let (dx, dy, vx, vy) = a.jolt[i % a.jolt.len()];
        n.pos[i] = [n.pos[i][0] + a.amp * cell * dx, n.pos[i][1] + a.amp * cell * dy];
        n.vel[i] = [a.speed * vx, a.speed * vy];
    }
    sim
}

proptest! {
    #![proptest_config(config(64))]

    /// Newton's third law over whole steps: with no boundary, no external
    /// force and no damping, the elements, the springs (breaking as they
    /// will) and the contacts only exchange forces, so the momentum of the
    /// assembly stays what it was (to the round-off of the forces summed
    /// over the step, `eps sum |f| dt`, and of the momenta), and no spring
    /// that broke comes back.
    #[test]
    fn a_step_conserves_the_momentum_of_a_free_assembly(a in assembly()) {
        let mut sim = simulation_of(&a);
        let momentum = |sim: &fdem::Simulation| {
            let n = &sim.model.nodes;
            let (mut p, mut size) = ([0.0; 2], 0.0);
            for i in 0..n.len() {
                p[0] += n.mass[i] * n.vel[i][0];
                p[1] += n.mass[i] * n.vel[i][1];
                size += n.mass[i] * norm(n.vel[i]);
            }
            (p, size)
        };
        let (p0, _) = momentum(&sim);
        let mut drift = 0.0;
        let mut states = sim.model.interfaces.state.clone();
        for step in 0..20 {
            let (before, _) = momentum(&sim);
            sim.step().map_err(|e| TestCaseError::fail(format!("step {step}: {e}")))?;
            let (after, size) = momentum(&sim);
            let forces: f64 = sim.model.nodes.force.iter().map(|f| norm(*f)).sum();
            let round = 64.0 * EPS * (forces * sim.params().step.dt + size);
            drift += round;
            let change = norm([after[0] - before[0], after[1] - before[1]]);
            prop_assert!(
                change <= round,
                "step {}: momentum changed by {:e} kg m/s (round-off {:e})", step, change, round
            );
            for (old, new) in states.iter().zip(&sim.model.interfaces.state) {
                for k in 0..2 {
                    let kept = old[k] == fdem::model::SpringState::Intact || old[k] == new[k];
                    prop_assert!(kept, "a spring went from {:?} to {:?}", old[k], new[k]);
                }
            }
            states.clone_from(&sim.model.interfaces.state);
        }
        let (p1, _) = momentum(&sim);
        prop_assert!(norm([p1[0] - p0[0], p1[1] - p0[1]]) <= drift);
    }
}

/// The assemblies are worth stepping: in most, springs break or faces
/// touch within the 20 steps.
#[test]
fn assemblies_break_and_touch() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let (mut broke, mut touched, n) = (0, 0, 64);
    for _ in 0..n {
        let a = assembly().new_tree(&mut runner).unwrap().current();
        let mut sim = simulation_of(&a);
        let mut contact = false;
        let mut watch = |sim: &mut Simulation, _: &Rules| -> Result<Flow, fdem::SolverError> {
            contact |= sim.contacts.contact_count() > 0;
            Ok(Flow::Continue)
        };
        drive(&mut sim, &mut Rules::until(20), &mut [&mut watch]).into_result().unwrap();
        broke += usize::from(!sim.breaks.is_empty());
        touched += usize::from(contact);
    }
    println!("of {n} assemblies, {broke} broke springs and {touched} had contacts");
    assert!(broke * 3 > n && touched * 3 > n, "{broke} broke, {touched} touched");
}
