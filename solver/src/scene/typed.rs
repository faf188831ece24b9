//! The typed scene that validation derives from the raw one: material,
//! springs, mesh source, boundaries, time and output control, every value
//! checked.

use std::path::PathBuf;

use crate::dynamics::mass::MassRule;

/// Plane strain (`eps_zz = 0`) or plane stress (`sigma_zz = 0`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Plane {
    Strain,
    Stress,
}

/// Linear elastic isotropic material.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Material {
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Poisson's ratio, in (-1, 0.5).
    pub poisson_ratio: f64,
    /// Density, kg/m^3 (before any mass scaling).
    pub density: f64,
    /// Out-of-plane thickness t, m.
    pub thickness: f64,
    pub plane: Plane,
}

impl Material {
    /// The seed paper's rock specimen: E = 20 GPa, nu = 0.25, 2,700 kg/m^3,
    /// 0.1 m thick, plane strain (the embedded scenes' material).
    pub const fn paper() -> Material {
        Material { youngs_modulus: 20e9, poisson_ratio: 0.25, density: 2700.0, thickness: 0.1, plane: Plane::Strain }
    }

    /// The in-plane Lame constants `(lambda', mu)` that give
    /// `sigma = lambda' tr(eps) I + 2 mu eps` for the in-plane components:
    /// plane strain uses lambda; plane stress uses `2 lambda mu / (lambda + 2 mu)`.
    pub fn plane_lame(&self) -> (f64, f64) {
        let (e, nu) = (self.youngs_modulus, self.poisson_ratio);
        let mu = e / (2.0 * (1.0 + nu));
        let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
        match self.plane {
            Plane::Strain => (lambda, mu),
            Plane::Stress => (2.0 * lambda * mu / (lambda + 2.0 * mu), mu),
        }
    }

    /// The uniaxial-stress modulus of the in-plane problem: E for plane
    /// stress, E / (1 - nu^2) for plane strain.
    pub fn plane_modulus(&self) -> f64 {
        let (e, nu) = (self.youngs_modulus, self.poisson_ratio);
        match self.plane {
            Plane::Strain => e / (1.0 - nu * nu),
            Plane::Stress => e,
        }
    }
}

/// Interface springs and their strengths.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Springs {
    /// Normal stiffness of one end spring, N/m.
    pub kn: f64,
    /// Shear stiffness of one end spring, N/m.
    pub ks: f64,
    /// Tensile strength T, Pa.
    pub tensile_strength: f64,
    /// Cohesion C, Pa.
    pub cohesion: f64,
    /// Friction coefficient mu = tan(phi).
    pub friction: f64,
    /// Friction coefficient of the faces of pre-existing flaws (which have
    /// no cohesion).
    pub flaw_friction: f64,
    /// The softening law's fracture energies; `None` for the seed's
    /// brittle springs (`interface.law`, [`crate::interface::softening`]).
    pub softening: Option<crate::interface::softening::Softening>,
}

impl Springs {
    /// The seed paper's springs: 100 GN/m per end spring in both
    /// directions, T = 20 kPa, C = 100 kPa, mu = 0.2 (also on the flaw
    /// faces), brittle (the embedded scenes' interface).
    pub const fn paper() -> Springs {
        Springs {
            kn: 1e11,
            ks: 1e11,
            tensile_strength: 2e4,
            cohesion: 1e5,
            friction: 0.2,
            flaw_friction: 0.2,
            softening: None,
        }
    }
}

/// A straight pre-existing flaw.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Flaw {
    pub center: [f64; 2],
    pub length: f64,
    /// Radians, counter-clockwise from +x.
    pub angle: f64,
    /// Opening of a slot (0 for a slit), m.
    pub width: f64,
}

impl Flaw {
    /// The two tips.
    pub fn tips(&self) -> [[f64; 2]; 2] {
        let (s, c) = self.angle.sin_cos();
        let h = 0.5 * self.length;
        [[self.center[0] - h * c, self.center[1] - h * s], [self.center[0] + h * c, self.center[1] + h * s]]
    }

    /// The outline: the segment for a slit, the four corners (counter-
    /// clockwise) of the rectangle for a slot.
    pub fn outline(&self) -> Vec<[f64; 2]> {
        let [a, b] = self.tips();
        if self.width == 0.0 {
            return vec![a, b];
        }
        let (s, c) = self.angle.sin_cos();
        let (nx, ny) = (-s * 0.5 * self.width, c * 0.5 * self.width);
        vec![[a[0] - nx, a[1] - ny], [b[0] - nx, b[1] - ny], [b[0] + nx, b[1] + ny], [a[0] + nx, a[1] + ny]]
    }
}

/// The built-in rectangular specimen `[0, width] x [0, height]`, meshed by
/// constrained Delaunay refinement. Its boundary edges are named
/// `bottom`, `right`, `top`, `left`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Specimen {
    pub width: f64,
    pub height: f64,
    /// Target edge length h, m: the mesher bounds triangle areas by
    /// `sqrt(3)/4 h^2` and places boundary and flaw points about h apart.
    pub element_size: f64,
    /// Minimum inner angle the refinement aims for, degrees.
    pub min_angle: f64,
    pub flaws: Vec<Flaw>,
}

/// Where the mesh comes from.
#[derive(Debug, Clone, serde::Serialize)]
pub enum MeshSource {
    Generated(Specimen),
    Gmsh(PathBuf),
}

/// A displacement component.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Axis {
    X,
    Y,
}

/// What a boundary does to the nodes on its edge.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub enum BoundaryKind {
    Fixed,
    Roller(Axis),
    /// Prescribed velocity components (m/s), `None` for free.
    Velocity([Option<f64>; 2]),
    /// Traction vector (Pa) plus a pressure along the inward normal (Pa).
    Traction {
        t: [f64; 2],
        pressure: f64,
    },
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct Boundary {
    /// The named edge group of the mesh; empty for a boundary at a point.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub edge: String,
    /// A `fixed` or `roller` boundary at the node of the mesh at this
    /// point (m), instead of an edge: a pin or a roller that leaves the
    /// body free to rotate about it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub point: Option<[f64; 2]>,
    pub kind: BoundaryKind,
}

/// `[damping] kind`: how a scene's motion is damped
/// ([`crate::dynamics::damping::Damping`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum DampingKind {
    /// Local non-viscous damping of coefficient `[damping] alpha` (the
    /// default).
    Local,
    /// Kinetic damping: every free velocity set to zero at each peak of
    /// the kinetic energy; for static relaxation.
    Kinetic,
}

/// What a user-given step above the stability limit does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum UnstableDt {
    Error,
    Clamp,
}

#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct TimeControl {
    /// The largest number of steps.
    pub steps: u64,
    /// A user-given step, s; `None` for the automatic one.
    pub dt: Option<f64>,
    pub unstable_dt: UnstableDt,
    /// Fraction of the computed stability limit used as the step.
    pub safety: f64,
    /// Density multiplier for quasi-static dynamic relaxation.
    pub density_scale: f64,
    /// How the nodal masses are set ([`crate::dynamics::mass`]).
    pub mass: MassRule,
    /// Stop when the unbalanced-force ratio falls below this.
    pub stop_unbalanced_ratio: Option<f64>,
    /// Stop once the platen load (read at every history row) has fallen
    /// below this fraction of its highest value so far: a run to failure
    /// that ends once the specimen has lost its strength.
    pub stop_below_peak: Option<f64>,
    /// The velocity field the body starts with.
    pub initial_velocity: InitialVelocity,
}

/// The velocity field a run starts from.
///
/// A body at rest whose platens start to move is hit by a loading wave:
/// for the first few transit times `L / c` the far platen feels less than
/// the near one and the load at any point depends on the loading rate.
/// `Uniaxial` starts every free node on the quasi-static motion of a
/// homogeneous specimen under uniaxial stress between its platens instead,
///
/// ```text
/// v_y = a + b y,    v_x = -nu' b (x - x_c),    nu' = nu / (1 - nu) (plane strain), nu (plane stress)
/// ```
///
/// with `a + b y` the straight line through the prescribed y velocities
/// (least squares over the constrained nodes: exact for two platens) and
/// `x_c` the specimen's centre of mass. That field has zero acceleration
/// and zero stress at the start, so the body strains uniformly from the
/// first step and only the flaws' local disturbance has to relax.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum InitialVelocity {
    Rest,
    Uniaxial,
}

#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct OutputControl {
    /// Steps between ParaView frames.
    pub every: u64,
    /// Steps between history rows.
    pub history_every: u64,
    /// Whether to write ParaView files at all.
    pub vtu: bool,
    /// Whether the frames' appended data is zlib-compressed (otherwise
    /// raw; [`crate::output::vtu`]).
    pub compress: bool,
    /// Whether the element frames carry the nodal `velocity`. By default
    /// only when the mass is the physical one (`time.density_scale = 1`):
    /// with a scaled density the velocities are those of the fictitious
    /// relaxation dynamics, and they are the least compressible array of
    /// a frame (a quarter of its bytes).
    pub velocity: bool,
    /// Steps between checkpoints ([`crate::checkpoint`]), `None` for none.
    pub checkpoint_every: Option<u64>,
}

/// A validated scene.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Scene {
    pub name: String,
    pub description: String,
    /// Where the scene came from (file path or `builtin:NAME`), for errors.
    pub origin: String,
    pub mesh: MeshSource,
    pub material: Material,
    pub springs: Springs,
    /// `interface.unbreakable`: boxes `[x_min, y_min, x_max, y_max]` (m) in
    /// which every interface whose midpoint lies (in the reference
    /// configuration) stays elastic: it never softens or breaks. Elastic
    /// zones at supports and platens, where a concentrated reaction would
    /// otherwise crack the model.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub unbreakable: Vec<[f64; 4]>,
    pub boundaries: Vec<Boundary>,
    /// How motion is damped: local damping (of coefficient `damping`) or
    /// kinetic damping.
    pub damping_kind: DampingKind,
    /// Local non-viscous damping coefficient alpha (seed eq. 9); 0 under
    /// kinetic damping.
    pub damping: f64,
    /// `[damping] mean_steps`: damp each node's motion against its own
    /// mean velocity over about this many steps instead of the frame of
    /// the initial motion ([`crate::dynamics::integrate::integrate`]).
    pub damping_mean_steps: Option<f64>,
    /// `[damping] search`: under kinetic damping, move the body at each
    /// restart to the energy's minimum over its last this many motions
    /// ([`crate::dynamics::search`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping_search: Option<usize>,
    pub time: TimeControl,
    pub output: OutputControl,
}
