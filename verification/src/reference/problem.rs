//! The elastic reference problems, as stated in `verification/data/problems.json`
//! (read by this crate and by the Python scripts in `references/`), and their
//! exact solutions. SI units (m, Pa, N); stresses `[xx, yy, xy]`, tension
//! positive.
//!
//! Boundary conditions, by `kind` (the Python side, `references/fdem_problems.py`,
//! implements the same list):
//!
//! * `uniaxial`: the block `[0, width] x [0, height]`; `bottom` held in y,
//!   the corner node (0, 0) also in x; `top` loaded by the pressure p (the
//!   traction `(0, -p)`). Exact: the uniform stress `sigma_yy = -p`, with
//!   `u = (eps_xx x, eps_yy y)`, `eps_yy = -p / E'`, `eps_xx = nu' p / E'`
//!   (`E' = E`, `nu' = nu` in plane stress; `E / (1 - nu^2)`, `nu / (1 - nu)`
//!   in plane strain). P1 reproduces it exactly (the patch test).
//! * `cantilever`: Timoshenko and Goodier's beam (Theory of Elasticity, 3rd
//!   ed., sec. 21), `[0, L] x [0, D]` with `y = Y - D/2` from the axis,
//!   `I = t D^3 / 12`, plane stress. `left` (x = 0) held at the exact
//!   displacement, `right` (x = L) loaded by the parabolic shear traction
//!   `t_y = -P / (2 I) (D^2/4 - y^2)` (total `-P` over the thickness),
//!   `top` and `bottom` free. Exact:
//!
//!   ```text
//!   sigma_xx = P (L - x) y / I,  sigma_yy = 0,  sigma_xy = -P / (2 I) (D^2/4 - y^2)
//!   u_x = P y / (6 E I) [ (6 L - 3 x) x + (2 + nu) (y^2 - D^2/4) ]
//!   u_y = -P / (6 E I) [ 3 nu y^2 (L - x) + (4 + 5 nu) D^2 x / 4 + (3 L - x) x^2 ]
//!   ```
//!
//!   so the tip deflection is `u_y(L, 0) = -0.008900` m for L = 48, D = 12,
//!   E = 3e7, nu = 0.3, P = 1000 (as in Augarde and Deeks, Finite Elem.
//!   Anal. Des. 44, 2008, with y and the sign of P flipped).
//! * `kirsch`: a quarter of an infinite plate with a hole of radius a under
//!   the remote stress `sigma_xx = S`: the domain `[0, W]^2` less the disc
//!   `r < a`; `left` (x = 0) held in x, `bottom` (y = 0) held in y (the
//!   symmetry lines), `right` and `top` loaded by the exact Kirsch traction
//!   `sigma n`, `hole` free. With the exact traction on the cut the plate's
//!   finite size changes nothing: the solution is Kirsch's (1898),
//!
//!   ```text
//!   sigma_xx = S [1 - a^2/r^2 (3/2 cos 2t + cos 4t) + 3 a^4 / (2 r^4) cos 4t]
//!   sigma_yy = S [-a^2/r^2 (1/2 cos 2t - cos 4t) - 3 a^4 / (2 r^4) cos 4t]
//!   sigma_xy = S [-a^2/r^2 (1/2 sin 2t + sin 4t) + 3 a^4 / (2 r^4) sin 4t]
//!   u_x = S a / (8 mu) [ r/a (k + 1) cos t + 2 a/r ((1 + k) cos t + cos 3t) - 2 a^3/r^3 cos 3t ]
//!   u_y = S a / (8 mu) [ r/a (k - 3) sin t + 2 a/r ((1 - k) sin t + sin 3t) - 2 a^3/r^3 sin 3t ]
//!   ```
//!
//!   with `k = 3 - 4 nu` (plane strain) or `(3 - nu) / (1 + nu)` (plane
//!   stress): the hoop stress is `3 S` at the hole's side (0, a) and `-S` at
//!   its pole (a, 0). The hole is meshed as a polygon with segments
//!   `hole_size * h` long.
//! * `griffith`: a square plate `[0, W]^2` with a central slit of length
//!   2a at `inclination` beta from the load axis y, under the remote
//!   tension `sigma_yy = S` as tractions on `top` and `bottom`; the corner
//!   (0, 0) held in x and y, (W, 0) in y (no reaction: the loads balance).
//!   [`Problem::exact`] gives the uncracked far field (which sets the loads
//!   and supports); the crack's own solution, Westergaard's for the
//!   infinite plate (Tada, Paris and Irwin, The Stress Analysis of Cracks
//!   Handbook, 5.1), is
//!
//!   ```text
//!   opening  [u_n](x) = 4 S sin^2 beta / E' sqrt(a^2 - x^2)
//!   sliding  [u_t](x) = 4 S sin beta cos beta / E' sqrt(a^2 - x^2)
//!   K_I  = S sqrt(pi a) sin^2 beta,   K_II = S sqrt(pi a) sin beta cos beta
//!   ```
//!
//!   with `E' = E / (1 - nu^2)` (plane strain) or E; the plate's finite
//!   width raises K by about `sqrt(sec(pi a / W)) - 1` (Feddersen), 1.1%
//!   for a / W = 0.075.
//! * `flaw`: the paper's single-flaw specimen (the embedded scene
//!   `solver/scenes/single-flaw.toml`: `[0, W] x [0, H]`, one flaw of
//!   length 2a at `angle` from +x centred at `center`) under its platens,
//!   in the linear regime: before any spring breaks and before the flaw
//!   faces touch. So that the faces cannot touch, the flaw is an open
//!   *slot* of width `aperture` (lab flaws are cut about 1 mm wide): the
//!   rectangle `2a x aperture` is removed and its faces form the free
//!   group `flaw0`. The platens as in the scene, frictionless: `bottom`
//!   held in y at 0, `top` held in y at `-d` (`displacement` d, m), x free
//!   on both, the corner (0, 0) also held in x. [`Problem::exact`] gives
//!   the uniform uniaxial field without the flaw, which sets the held
//!   displacements,
//!
//!   ```text
//!   u = (nu' d / H x, -d / H y),   sigma_yy = -E' d / H,   sigma_xx = sigma_xy = 0
//!   ```
//!
//!   (`E' = E / (1 - nu^2)`, `nu' = nu / (1 - nu)` in plane strain). The
//!   flaw makes the specimen more compliant: by Griffith's energy
//!   argument, an open slit of length 2a at beta from the load in a plate
//!   under the remote stress S stores the extra strain energy
//!   `pi a^2 S^2 sin^2(beta) t / E'` (the integral of `(K_I^2 + K_II^2) / E'`
//!   over both tips as the crack grows from 0 to a, with Westergaard's K of
//!   `griffith`), so under the held platens the platen force falls below the
//!   uncracked `E' d W t / H` by the factor `1 / (1 + 2 pi a^2 sin^2(beta) /
//!   (W H))`, 3.4% for the scene's flaw (more in the finite specimen: its
//!   width raises K, see `tests/reference/references.rs`). The slot's four
//!   corners are re-entrant (270 degrees): the stress there is singular as
//!   `r^(lambda - 1)`, lambda = 0.5445 (Williams' mode I exponent).

use std::path::{Path, PathBuf};

use fdem::scene::{Material, Plane};
use serde::Deserialize;

/// The problem file: `verification/data/problems.json`.
pub fn problems_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data").join("problems.json")
}

/// The committed reference data: `verification/data/reference/`.
pub fn reference_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data").join("reference")
}

#[derive(Debug, Clone, Deserialize)]
pub struct ProblemFile {
    #[allow(dead_code)]
    pub about: String,
    pub problems: Vec<Problem>,
}

/// One reference problem.
#[derive(Debug, Clone, Deserialize)]
pub struct Problem {
    pub name: String,
    pub material: MaterialDef,
    /// Minimum inner angle of the generated meshes, degrees.
    pub min_angle: f64,
    /// Element sizes h of the compared meshes, m (coarse to fine).
    pub levels: Vec<f64>,
    /// Element size of the fine P2 reference mesh, m.
    pub fine: f64,
    /// Points where the fine P2 solution is sampled for the analytical
    /// checks, by name.
    #[serde(default)]
    pub probes: std::collections::BTreeMap<String, Probe>,
    #[serde(flatten)]
    pub shape: Shape,
}

/// A sampling point of the fine solution.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Probe {
    /// Position, m.
    pub at: [f64; 2],
    pub field: ProbeField,
    /// 0 = x (xx), 1 = y (yy), 2 = xy.
    pub component: usize,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ProbeField {
    U,
    Stress,
}

impl Probe {
    /// The exact value at the probe.
    pub fn exact(&self, problem: &Problem) -> f64 {
        let (u, s) = problem.exact(self.at);
        match self.field {
            ProbeField::U => u[self.component.min(1)],
            ProbeField::Stress => s[self.component.min(2)],
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Shape {
    Uniaxial { width: f64, height: f64, pressure: f64 },
    Cantilever { length: f64, depth: f64, load: f64 },
    Kirsch { radius: f64, side: f64, stress: f64, hole_size: f64 },
    Griffith { side: f64, half_length: f64, inclination: f64, stress: f64 },
    Flaw { width: f64, height: f64, center: [f64; 2], length: f64, angle: f64, aperture: f64, displacement: f64 },
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialDef {
    pub youngs_modulus: f64,
    pub poisson_ratio: f64,
    pub density: f64,
    pub thickness: f64,
    pub plane: PlaneDef,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum PlaneDef {
    Strain,
    Stress,
}

impl MaterialDef {
    pub fn material(&self) -> Material {
        Material {
            youngs_modulus: self.youngs_modulus,
            poisson_ratio: self.poisson_ratio,
            density: self.density,
            thickness: self.thickness,
            plane: match self.plane {
                PlaneDef::Strain => Plane::Strain,
                PlaneDef::Stress => Plane::Stress,
            },
        }
    }
}

/// Every problem of the problem file.
pub fn load_problems() -> Result<Vec<Problem>, String> {
    let path = problems_path();
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let file: ProblemFile = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    for p in &file.problems {
        let m = &p.material;
        let ok = m.youngs_modulus > 0.0
            && m.poisson_ratio > -1.0
            && m.poisson_ratio < 0.5
            && m.density > 0.0
            && m.thickness > 0.0
            && !p.levels.is_empty()
            && p.levels.iter().all(|&h| h > 0.0)
            && p.fine > 0.0;
        if !ok {
            return Err(format!(
                "{}: problem {}: a material value or element size is out of range",
                path.display(),
                p.name
            ));
        }
    }
    Ok(file.problems)
}

/// The problem of this name.
pub fn problem(name: &str) -> Result<Problem, String> {
    let all = load_problems()?;
    let names: Vec<String> = all.iter().map(|p| p.name.clone()).collect();
    all.into_iter().find(|p| p.name == name).ok_or_else(|| format!("no problem \"{name}\"; there are {names:?}"))
}

/// How a boundary group is held or loaded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Condition {
    /// The listed components (bit 0 x, bit 1 y) are held at the exact
    /// displacement.
    Held(u8),
    /// Loaded by the exact traction `sigma n`.
    Traction,
}

impl Shape {
    /// The flaw of a `flaw` problem, as the scene mesher takes it (angle
    /// in radians, width the slot's aperture).
    pub fn flaw(&self) -> Option<fdem::scene::Flaw> {
        match *self {
            Shape::Flaw { center, length, angle, aperture, .. } => {
                Some(fdem::scene::Flaw { center, length, angle: angle.to_radians(), width: aperture })
            }
            _ => None,
        }
    }
}

/// The boundary groups of a problem and what happens on them.
pub type GroupConditions = Vec<(&'static str, Condition)>;
/// Single points held in x (bit 0) or y (bit 1).
pub type PointConditions = Vec<([f64; 2], u8)>;

impl Problem {
    /// The boundary groups and what happens on them (groups not listed are
    /// free), plus the single points held in x (bit 0) or y (bit 1).
    pub fn conditions(&self) -> (GroupConditions, PointConditions) {
        match self.shape {
            Shape::Uniaxial { .. } => {
                (vec![("bottom", Condition::Held(0b10)), ("top", Condition::Traction)], vec![([0.0, 0.0], 0b01)])
            }
            Shape::Cantilever { .. } => (vec![("left", Condition::Held(0b11)), ("right", Condition::Traction)], vec![]),
            Shape::Griffith { side, .. } => (
                vec![("bottom", Condition::Traction), ("top", Condition::Traction)],
                vec![([0.0, 0.0], 0b11), ([side, 0.0], 0b10)],
            ),
            Shape::Flaw { .. } => {
                (vec![("bottom", Condition::Held(0b10)), ("top", Condition::Held(0b10))], vec![([0.0, 0.0], 0b01)])
            }
            Shape::Kirsch { .. } => (
                vec![
                    ("left", Condition::Held(0b01)),
                    ("bottom", Condition::Held(0b10)),
                    ("right", Condition::Traction),
                    ("top", Condition::Traction),
                ],
                vec![],
            ),
        }
    }

    /// The exact displacement (m) and stress (Pa) at `p` (for `griffith`, the
    /// uncracked far field; for `flaw`, the uniform field without the flaw).
    pub fn exact(&self, p: [f64; 2]) -> ([f64; 2], [f64; 3]) {
        let m = &self.material;
        let (e, nu) = (m.youngs_modulus, m.poisson_ratio);
        match self.shape {
            Shape::Uniaxial { pressure, .. } => {
                let (ep, nup) = match m.plane {
                    PlaneDef::Stress => (e, nu),
                    PlaneDef::Strain => (e / (1.0 - nu * nu), nu / (1.0 - nu)),
                };
                let eyy = -pressure / ep;
                let exx = nup * pressure / ep;
                ([exx * p[0], eyy * p[1]], [0.0, -pressure, 0.0])
            }
            Shape::Cantilever { length: l, depth: d, load } => {
                let i = m.thickness * d.powi(3) / 12.0;
                let (x, y) = (p[0], p[1] - 0.5 * d);
                let c = load / (6.0 * e * i);
                let ux = c * y * ((6.0 * l - 3.0 * x) * x + (2.0 + nu) * (y * y - 0.25 * d * d));
                let uy = -c * (3.0 * nu * y * y * (l - x) + (4.0 + 5.0 * nu) * d * d * x / 4.0 + (3.0 * l - x) * x * x);
                let s = [load * (l - x) * y / i, 0.0, -load / (2.0 * i) * (0.25 * d * d - y * y)];
                ([ux, uy], s)
            }
            Shape::Kirsch { radius: a, stress, .. } => {
                let mu = e / (2.0 * (1.0 + nu));
                let kappa = match m.plane {
                    PlaneDef::Strain => 3.0 - 4.0 * nu,
                    PlaneDef::Stress => (3.0 - nu) / (1.0 + nu),
                };
                let r = p[0].hypot(p[1]);
                let t = p[1].atan2(p[0]);
                let (q2, q4) = ((a / r).powi(2), (a / r).powi(4));
                let s = [
                    stress * (1.0 - q2 * (1.5 * (2.0 * t).cos() + (4.0 * t).cos()) + 1.5 * q4 * (4.0 * t).cos()),
                    stress * (-q2 * (0.5 * (2.0 * t).cos() - (4.0 * t).cos()) - 1.5 * q4 * (4.0 * t).cos()),
                    stress * (-q2 * (0.5 * (2.0 * t).sin() + (4.0 * t).sin()) + 1.5 * q4 * (4.0 * t).sin()),
                ];
                let c = stress * a / (8.0 * mu);
                let (ar, ar3) = (a / r, (a / r).powi(3));
                let ux = c
                    * (r / a * (kappa + 1.0) * t.cos() + 2.0 * ar * ((1.0 + kappa) * t.cos() + (3.0 * t).cos())
                        - 2.0 * ar3 * (3.0 * t).cos());
                let uy = c
                    * (r / a * (kappa - 3.0) * t.sin() + 2.0 * ar * ((1.0 - kappa) * t.sin() + (3.0 * t).sin())
                        - 2.0 * ar3 * (3.0 * t).sin());
                ([ux, uy], s)
            }
            Shape::Griffith { stress, .. } => {
                let (ep, nup) = match m.plane {
                    PlaneDef::Stress => (e, nu),
                    PlaneDef::Strain => (e / (1.0 - nu * nu), nu / (1.0 - nu)),
                };
                ([-nup * stress / ep * p[0], stress / ep * p[1]], [0.0, stress, 0.0])
            }
            Shape::Flaw { height, displacement, .. } => {
                let (ep, nup) = match m.plane {
                    PlaneDef::Stress => (e, nu),
                    PlaneDef::Strain => (e / (1.0 - nu * nu), nu / (1.0 - nu)),
                };
                let eyy = -displacement / height;
                ([-nup * eyy * p[0], eyy * p[1]], [0.0, ep * eyy, 0.0])
            }
        }
    }

    /// The exact traction `sigma n` (Pa) on a boundary with outward unit
    /// normal `n` at `p`.
    pub fn traction(&self, p: [f64; 2], n: [f64; 2]) -> [f64; 2] {
        let s = self.exact(p).1;
        [s[0] * n[0] + s[2] * n[1], s[2] * n[0] + s[1] * n[1]]
    }
}
