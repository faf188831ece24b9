//! The scene file as written: a serde mirror of the TOML, with no derived
//! values and no checks beyond types. Unknown keys are errors
//! (`deny_unknown_fields` everywhere), so a misspelt key is never ignored.
//! [`super::validate`] turns it into the typed [`super::Scene`].

use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScene {
    pub name: Option<String>,
    pub description: Option<String>,
    pub geometry: Option<RawGeometry>,
    pub gmsh: Option<RawGmsh>,
    pub material: RawMaterial,
    pub interface: RawInterface,
    #[serde(default)]
    pub boundary: Vec<RawBoundary>,
    pub damping: Option<RawDamping>,
    pub time: RawTime,
    pub output: Option<RawOutput>,
}

/// The built-in specimen: an axis-aligned rectangle `[0, width] x [0, height]`
/// with straight flaws inside it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawGeometry {
    pub width: f64,
    pub height: f64,
    pub element_size: f64,
    pub min_angle: Option<f64>,
    #[serde(default)]
    pub flaw: Vec<RawFlaw>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFlaw {
    #[serde(deserialize_with = "point")]
    pub center: [f64; 2],
    pub length: f64,
    /// Degrees, counter-clockwise from the +x axis.
    pub angle: f64,
    /// Opening of a slot; 0 or absent for a zero-width slit.
    pub width: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawGmsh {
    /// Path to a gmsh MSH 4.1 file, relative to the scene file.
    pub file: String,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMaterial {
    pub youngs_modulus: f64,
    pub poisson_ratio: f64,
    pub density: f64,
    pub thickness: Option<f64>,
    /// `"strain"` or `"stress"`.
    pub plane: String,
}

/// A spring stiffness: exactly one of `value` (N/m, per end spring) or
/// `times_e` (k = times_e * E * thickness, N/m per end spring).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawStiffness {
    pub value: Option<f64>,
    pub times_e: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawInterface {
    pub normal_stiffness: RawStiffness,
    pub shear_stiffness: RawStiffness,
    pub tensile_strength: f64,
    pub cohesion: f64,
    /// Friction coefficient mu = tan(phi).
    pub friction: f64,
    /// Friction coefficient of the flaw faces (default: `friction`).
    pub flaw_friction: Option<f64>,
    /// `"brittle"` (default) or `"softening"`.
    pub law: Option<String>,
    /// `G_I`, J/m^2 (softening law).
    pub fracture_energy: Option<f64>,
    /// `G_II`, J/m^2 (softening law; default `fracture_energy`).
    pub fracture_energy_shear: Option<f64>,
    /// Boxes `[x_min, y_min, x_max, y_max]`, m, whose interfaces never
    /// break.
    #[serde(default)]
    pub unbreakable: Vec<Vec<f64>>,
}

/// A point `[x, y]`: exactly two numbers (serde's `[f64; 2]` alone would
/// silently drop a third).
fn point<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    <[f64; 2]>::try_from(v.as_slice())
        .map_err(|_| serde::de::Error::invalid_length(v.len(), &"an array of two numbers [x, y]"))
}

/// One `[[boundary]]` entry. A flat table rather than an enum tagged by
/// `kind`: serde reads a tagged enum through a buffer that loses the
/// positions in the file, so that its errors would all point at the first
/// `[[boundary]]`. [`super::validate`] checks that only the keys of the
/// kind are given.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBoundary {
    /// The named edge group (or `point`).
    pub edge: Option<String>,
    /// `fixed` or `roller` at one node of the mesh: `[x, y]`, m.
    pub point: Option<Vec<f64>>,
    pub kind: RawBoundaryKind,
    /// `roller`: `"x"` or `"y"`, the component held at zero.
    pub fix: Option<String>,
    /// `velocity`: prescribed velocity components, m/s.
    pub vx: Option<f64>,
    pub vy: Option<f64>,
    /// `traction`: traction components and inward pressure, Pa.
    pub tx: Option<f64>,
    pub ty: Option<f64>,
    pub pressure: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RawBoundaryKind {
    /// Both displacement components held at zero.
    Fixed,
    /// One displacement component held at zero: `fix = "x"` or `"y"`.
    Roller,
    /// Prescribed velocity (m/s) of the given components (`vx`, `vy`); an
    /// absent component is free. A loading platen.
    Velocity,
    /// A traction (Pa) on the edge: components `tx`, `ty`, and/or a
    /// `pressure` along the inward normal (positive pushes in).
    Traction,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDamping {
    /// `"local"` (default) or `"kinetic"`.
    pub kind: Option<String>,
    pub alpha: Option<f64>,
    /// Steps of each node's mean velocity that damping measures motion
    /// against; absent for the damping frame.
    pub mean_steps: Option<f64>,
    /// Kinetic damping only: the motions searched over at each restart.
    pub search: Option<i64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTime {
    pub steps: u64,
    pub dt: Option<f64>,
    /// `"error"` (default) or `"clamp"`: what a `dt` above the limit does.
    pub unstable_dt: Option<String>,
    pub safety: Option<f64>,
    pub density_scale: Option<f64>,
    /// `"uniform"` (default) or `"nodal"`: how the nodal masses are set.
    pub mass: Option<String>,
    pub stop_unbalanced_ratio: Option<f64>,
    pub stop_below_peak: Option<f64>,
    /// `"rest"` (default) or `"uniaxial"`: the velocity the body starts with.
    pub initial_velocity: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOutput {
    pub every: Option<u64>,
    pub history_every: Option<u64>,
    pub vtu: Option<bool>,
    /// Whether ParaView frames are zlib-compressed (default true).
    pub compress: Option<bool>,
    /// Whether the element frames carry the nodal `velocity` (default:
    /// only when the mass is physical, `time.density_scale = 1`).
    pub velocity: Option<bool>,
    /// Steps between checkpoints (`checkpoint.bin`); absent for none.
    pub checkpoint_every: Option<u64>,
}
