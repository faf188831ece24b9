//! Raw scene to typed scene: every range check, every derived value.

use std::path::Path;

use super::raw::{
    RawBoundary, RawBoundaryKind, RawDamping, RawGeometry, RawGmsh, RawInterface, RawMaterial, RawOutput, RawScene,
    RawStiffness, RawTime,
};
use super::typed::{
    Axis, Boundary, BoundaryKind, DampingKind, Flaw, InitialVelocity, Material, MeshSource, OutputControl, Plane,
    Scene, Specimen, Springs, TimeControl, UnstableDt,
};
use crate::dynamics::mass::MassRule;
use crate::dynamics::search::MAX_DEPTH;
use crate::error::SceneError;
use crate::geometry::segment_distance;
use crate::interface::softening::Softening;

/// The most elements the built-in mesher is asked for (about 1.5 GB of
/// state); a larger `element_size` ratio is refused before meshing.
pub const MAX_GENERATED_ELEMENTS: f64 = 5.0e6;

/// The allowed range of the built-in specimen's width and height, m: from a
/// micrometre to a thousand kilometres. Within it every derived length,
/// area and element count is a finite number.
pub const SPECIMEN_SIZE: (f64, f64) = (1e-6, 1e6);

/// The allowed range of Young's modulus (Pa), the spring stiffnesses (N/m)
/// and the density, also once scaled (kg/m^3): thirty decades either side
/// of 1, room for any consistent system of units, and narrow enough that
/// the masses, stiffness sums and the stable time step of any mesh the
/// sizes allow are finite and positive (a stiffness of 1e308 made the
/// stable step 0).
pub const MAGNITUDE: (f64, f64) = (1e-30, 1e30);

/// The allowed range of a fracture energy, J/m^2: from far below any
/// rock's (about 1 to 100 J/m^2 in mode I) to far above any material's.
pub const FRACTURE_ENERGY: (f64, f64) = (1e-12, 1e9);

/// A number as a person reads it: plain in [1e-3, 1e6), else exponential.
fn num(v: f64) -> String {
    if v == 0.0 || (v.abs() >= 1e-3 && v.abs() < 1e6) { format!("{v}") } else { format!("{v:e}") }
}

/// A number as written plainly, unless that takes more than 12 characters
/// (`1e-170` rather than 170 zeros).
fn short(v: f64) -> String {
    let plain = format!("{v}");
    if plain.len() <= 12 { plain } else { format!("{v:e}") }
}

struct Check<'a> {
    origin: &'a str,
}

impl Check<'_> {
    fn err(&self, key: impl Into<String>, reason: impl Into<String>) -> SceneError {
        SceneError::Invalid { file: self.origin.to_string(), key: key.into(), reason: reason.into() }
    }

    fn finite(&self, key: &str, v: f64) -> Result<f64, SceneError> {
        if v.is_finite() { Ok(v) } else { Err(self.err(key, format!("must be a finite number, got {}", num(v)))) }
    }

    fn positive(&self, key: &str, v: f64) -> Result<f64, SceneError> {
        if self.finite(key, v)? > 0.0 { Ok(v) } else { Err(self.err(key, format!("must be > 0, got {}", num(v)))) }
    }

    fn non_negative(&self, key: &str, v: f64) -> Result<f64, SceneError> {
        if self.finite(key, v)? >= 0.0 { Ok(v) } else { Err(self.err(key, format!("must be >= 0, got {}", num(v)))) }
    }

    /// `lo <= v <= hi` for a positive quantity.
    fn in_range(&self, key: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> Result<f64, SceneError> {
        if self.positive(key, v)? >= lo && v <= hi {
            Ok(v)
        } else {
            Err(self.err(key, format!("must lie in [{}, {}]{unit}, got {}", num(lo), num(hi), num(v))))
        }
    }

    /// `lo < v < hi` (open) or `lo < v <= hi` (half-open).
    fn within(&self, key: &str, v: f64, lo: f64, hi: f64, hi_closed: bool) -> Result<f64, SceneError> {
        let ok = self.finite(key, v)? > lo && (v < hi || (hi_closed && v == hi));
        if ok {
            Ok(v)
        } else {
            let close = if hi_closed { ']' } else { ')' };
            Err(self.err(key, format!("must lie in ({lo}, {hi}{close}, got {}", num(v))))
        }
    }
}

/// Validate a raw scene into a typed one. `origin` names the scene in
/// errors; `base` is the folder a relative gmsh path starts from.
pub fn validate(raw: RawScene, origin: &str, base: &Path) -> Result<Scene, SceneError> {
    let c = Check { origin };
    let mesh = mesh(&c, &raw, base)?;
    let material = material(&c, &raw.material)?;
    let springs = springs(&c, &raw.interface, &material)?;
    let unbreakable = unbreakable(&c, &raw.interface.unbreakable)?;
    let boundaries = boundaries(&c, &raw.boundary, &mesh)?;
    let (damping_kind, damping, damping_mean_steps) = damping(&c, raw.damping.as_ref())?;
    let time = time(&c, &raw.time, &material, &boundaries)?;
    let output = output(&c, raw.output.as_ref(), &time)?;
    let damping_search = search(&c, raw.damping.as_ref(), damping_kind)?;

    Ok(Scene {
        name: raw.name.unwrap_or_else(|| "scene".to_string()),
        description: raw.description.unwrap_or_default(),
        origin: origin.to_string(),
        mesh,
        material,
        springs,
        unbreakable,
        boundaries,
        damping_kind,
        damping,
        damping_mean_steps,
        damping_search,
        time,
        output,
    })
}

/// `[geometry]` (the built-in specimen) or `[gmsh]` (a mesh file): exactly
/// one of them.
fn mesh(c: &Check, raw: &RawScene, base: &Path) -> Result<MeshSource, SceneError> {
    match (&raw.geometry, &raw.gmsh) {
        (Some(_), Some(_)) => Err(c.err("geometry / gmsh", "give either [geometry] or [gmsh], not both")),
        (None, None) => Err(c.err(
            "geometry / gmsh",
            "missing: give a [geometry] section (built-in rectangle) or a [gmsh] section (mesh file)",
        )),
        (Some(g), None) => geometry(c, g),
        (None, Some(gm)) => gmsh(c, gm, base),
    }
}

/// `[geometry]`: the built-in specimen's size and element size, and its
/// flaws.
fn geometry(c: &Check, g: &RawGeometry) -> Result<MeshSource, SceneError> {
    let width = c.in_range("geometry.width", g.width, SPECIMEN_SIZE, " m")?;
    let height = c.in_range("geometry.height", g.height, SPECIMEN_SIZE, " m")?;
    let h = c.positive("geometry.element_size", g.element_size)?;
    let estimate = width * height / (3f64.sqrt() / 4.0 * h * h);
    // An infinite estimate (h * h underflows) is refused too.
    if !estimate.is_finite() || estimate > MAX_GENERATED_ELEMENTS || h > width.min(height) {
        return Err(c.err(
            "geometry.element_size",
            format!(
                "must lie in [{:.3e}, {:.3e}] m for this specimen (at most {MAX_GENERATED_ELEMENTS:e} elements, at least one element across), got {}",
                (width * height / (3f64.sqrt() / 4.0 * MAX_GENERATED_ELEMENTS)).sqrt(),
                width.min(height),
                short(h)
            ),
        ));
    }
    let min_angle = c.within("geometry.min_angle", g.min_angle.unwrap_or(25.0), 0.0, 30.0, true)?;
    let flaws = flaws(c, g, width, height, h)?;
    Ok(MeshSource::Generated(Specimen { width, height, element_size: h, min_angle, flaws }))
}

/// `[[geometry.flaw]]`: each flaw inside the specimen (of `width` by
/// `height`, elements of size `h`) and apart from the flaws before it.
fn flaws(c: &Check, g: &RawGeometry, width: f64, height: f64, h: f64) -> Result<Vec<Flaw>, SceneError> {
    let mut flaws = Vec::with_capacity(g.flaw.len());
    for (i, f) in g.flaw.iter().enumerate() {
        let key = |k: &str| format!("geometry.flaw[{i}].{k}");
        let center = [c.finite(&key("center"), f.center[0])?, c.finite(&key("center"), f.center[1])?];
        let length = c.positive(&key("length"), f.length)?;
        if length < h {
            return Err(c.err(
                key("length"),
                format!(
                    "must be at least the element size {} m (a flaw needs one element edge), got {}",
                    num(h),
                    num(length)
                ),
            ));
        }
        let angle = c.finite(&key("angle"), f.angle)?.to_radians();
        let fw = c.non_negative(&key("width"), f.width.unwrap_or(0.0))?;
        if fw >= length {
            return Err(c.err(key("width"), format!("must be below the flaw length {}, got {}", num(length), num(fw))));
        }
        if fw > 0.0 && fw < 0.1 * h {
            return Err(c.err(
                key("width"),
                format!(
                    "a slot must be at least a tenth of the element size ({} m) wide, or 0 for a slit; got {}",
                    num(0.1 * h),
                    num(fw)
                ),
            ));
        }
        let flaw = Flaw { center, length, angle, width: fw };
        for p in flaw.outline() {
            let margin = 0.25 * h;
            if !(p[0] > margin && p[0] < width - margin && p[1] > margin && p[1] < height - margin) {
                return Err(c.err(
                    format!("geometry.flaw[{i}]"),
                    format!(
                        "the flaw reaches ({:.4}, {:.4}), outside the specimen (0, {width}) x (0, {height}) or within a quarter element size ({} m) of its edge",
                        p[0],
                        p[1],
                        num(margin)
                    ),
                ));
            }
        }
        for (j, other) in flaws.iter().enumerate() {
            let o: &Flaw = other;
            let [a, b] = flaw.tips();
            let [p, q] = o.tips();
            let gap = segment_distance(a, b, p, q) - 0.5 * (flaw.width + o.width);
            if gap <= 0.25 * h {
                return Err(c.err(
                    format!("geometry.flaw[{i}]"),
                    format!(
                        "crosses or touches geometry.flaw[{j}] (gap {gap:.3e} m; flaws must be at least a quarter element size, {:.3e} m, apart)",
                        0.25 * h
                    ),
                ));
            }
        }
        flaws.push(flaw);
    }
    Ok(flaws)
}

/// `[gmsh]`: the mesh file, relative to `base` unless absolute.
fn gmsh(c: &Check, gm: &RawGmsh, base: &Path) -> Result<MeshSource, SceneError> {
    if gm.file.trim().is_empty() {
        return Err(c.err("gmsh.file", "must name a gmsh MSH 4.1 file"));
    }
    let p = Path::new(&gm.file);
    Ok(MeshSource::Gmsh(if p.is_absolute() { p.to_path_buf() } else { base.join(p) }))
}

/// `[material]`.
fn material(c: &Check, m: &RawMaterial) -> Result<Material, SceneError> {
    let plane = match m.plane.as_str() {
        "strain" => Plane::Strain,
        "stress" => Plane::Stress,
        other => return Err(c.err("material.plane", format!("must be \"strain\" or \"stress\", got \"{other}\""))),
    };
    Ok(Material {
        youngs_modulus: c.in_range("material.youngs_modulus", m.youngs_modulus, MAGNITUDE, " Pa")?,
        poisson_ratio: c.within("material.poisson_ratio", m.poisson_ratio, -1.0, 0.5, false)?,
        density: c.in_range("material.density", m.density, MAGNITUDE, " kg/m^3")?,
        thickness: c.in_range("material.thickness", m.thickness.unwrap_or(1.0), SPECIMEN_SIZE, " m")?,
        plane,
    })
}

/// `[interface]`: the spring stiffnesses (a `times_e` one relative to the
/// `material`) and strengths.
fn springs(c: &Check, i: &RawInterface, material: &Material) -> Result<Springs, SceneError> {
    let stiffness = |key: &str, s: &RawStiffness| -> Result<f64, SceneError> {
        match (s.value, s.times_e) {
            (Some(v), None) => c.in_range(&format!("{key}.value"), v, MAGNITUDE, " N/m"),
            (None, Some(b)) => {
                let k = c.positive(&format!("{key}.times_e"), b)? * material.youngs_modulus * material.thickness;
                let (lo, hi) = MAGNITUDE;
                if k >= lo && k <= hi {
                    Ok(k)
                } else {
                    Err(c.err(
                        format!("{key}.times_e"),
                        format!(
                            "k = times_e * E * thickness = {} * {} * {} = {} N/m is outside [{lo:e}, {hi:e}] N/m",
                            num(b),
                            num(material.youngs_modulus),
                            num(material.thickness),
                            num(k)
                        ),
                    ))
                }
            }
            _ => Err(c.err(
                key,
                "give exactly one of `value` (N/m per end spring) or `times_e` (k = times_e * E * thickness)",
            )),
        }
    };
    Ok(Springs {
        kn: stiffness("interface.normal_stiffness", &i.normal_stiffness)?,
        ks: stiffness("interface.shear_stiffness", &i.shear_stiffness)?,
        tensile_strength: c.non_negative("interface.tensile_strength", i.tensile_strength)?,
        cohesion: c.non_negative("interface.cohesion", i.cohesion)?,
        friction: c.non_negative("interface.friction", i.friction)?,
        flaw_friction: c.non_negative("interface.flaw_friction", i.flaw_friction.unwrap_or(i.friction))?,
        softening: law(c, i)?,
    })
}

/// `interface.law` and its fracture energies (J/m^2). Whether they are
/// large enough for the mesh's springs to soften is checked when the
/// simulation is built ([`crate::interface::softening::Softening::smallest`]).
fn law(c: &Check, i: &RawInterface) -> Result<Option<Softening>, SceneError> {
    let energies = i.fracture_energy.is_some() || i.fracture_energy_shear.is_some();
    match i.law.as_deref().unwrap_or("brittle") {
        "brittle" => {
            if energies {
                let key = if i.fracture_energy.is_some() {
                    "interface.fracture_energy"
                } else {
                    "interface.fracture_energy_shear"
                };
                return Err(c.err(key, "is for `law = \"softening\"`; the brittle law has no fracture energy"));
            }
            Ok(None)
        }
        "softening" => {
            let g1 = i.fracture_energy.ok_or_else(|| {
                c.err("interface.fracture_energy", "the softening law needs its mode I fracture energy G_I (J/m^2)")
            })?;
            let g1 = c.in_range("interface.fracture_energy", g1, FRACTURE_ENERGY, " J/m^2")?;
            let g2 = c.in_range(
                "interface.fracture_energy_shear",
                i.fracture_energy_shear.unwrap_or(g1),
                FRACTURE_ENERGY,
                " J/m^2",
            )?;
            for (key, v) in [("interface.tensile_strength", i.tensile_strength), ("interface.cohesion", i.cohesion)] {
                if v <= 0.0 {
                    return Err(c.err(key, format!("must be > 0 Pa for the softening law (got {})", num(v))));
                }
            }
            Ok(Some(Softening { fracture_energy: g1, fracture_energy_shear: g2 }))
        }
        other => Err(c.err("interface.law", format!("must be \"brittle\" or \"softening\", got \"{other}\""))),
    }
}

/// `interface.unbreakable`: each box four finite numbers
/// `[x_min, y_min, x_max, y_max]` (m) with `x_min < x_max` and
/// `y_min < y_max`. (Whether a box holds an interface is checked when the
/// simulation is built.)
fn unbreakable(c: &Check, raw: &[Vec<f64>]) -> Result<Vec<[f64; 4]>, SceneError> {
    raw.iter()
        .enumerate()
        .map(|(k, v)| {
            let key = format!("interface.unbreakable[{k}]");
            let b = <[f64; 4]>::try_from(v.as_slice()).map_err(|_| {
                c.err(&key, format!("must be a box [x_min, y_min, x_max, y_max] of four numbers (m), got {} numbers", v.len()))
            })?;
            for x in b {
                c.finite(&key, x)?;
            }
            if b[0] < b[2] && b[1] < b[3] {
                Ok(b)
            } else {
                Err(c.err(
                    &key,
                    format!(
                        "a box [x_min, y_min, x_max, y_max] needs x_min < x_max and y_min < y_max, got [{}, {}, {}, {}]",
                        num(b[0]),
                        num(b[1]),
                        num(b[2]),
                        num(b[3])
                    ),
                ))
            }
        })
        .collect()
}

/// `[[boundary]]`: each boundary's kind and keys (the built-in specimen's
/// edges by name).
fn boundaries(c: &Check, raw: &[RawBoundary], mesh: &MeshSource) -> Result<Vec<Boundary>, SceneError> {
    let mut boundaries = Vec::with_capacity(raw.len());
    for (k, b) in raw.iter().enumerate() {
        let key = |s: &str| format!("boundary[{k}].{s}");
        let given = [
            ("fix", b.fix.is_some()),
            ("vx", b.vx.is_some()),
            ("vy", b.vy.is_some()),
            ("tx", b.tx.is_some()),
            ("ty", b.ty.is_some()),
            ("pressure", b.pressure.is_some()),
        ];
        let (name, allowed): (&str, &[&str]) = match b.kind {
            RawBoundaryKind::Fixed => ("fixed", &[]),
            RawBoundaryKind::Roller => ("roller", &["fix"]),
            RawBoundaryKind::Velocity => ("velocity", &["vx", "vy"]),
            RawBoundaryKind::Traction => ("traction", &["tx", "ty", "pressure"]),
        };
        if let Some((stray, _)) = given.iter().find(|(k, set)| *set && !allowed.contains(k)) {
            let keys: Vec<String> =
                std::iter::once("edge").chain(allowed.iter().copied()).map(|k| format!("`{k}`")).collect();
            return Err(c.err(
                key(stray),
                format!("a `{name}` boundary has no key `{stray}` (its keys are `kind`, {})", keys.join(", ")),
            ));
        }
        let point = match (&b.edge, &b.point) {
            (Some(_), Some(_)) => {
                return Err(c.err(key("point"), "give `edge` (an edge group) or `point` ([x, y], m), not both"));
            }
            (None, None) => {
                return Err(c.err(
                    key("edge"),
                    "missing: give `edge` (an edge group of the mesh) or `point` ([x, y] of one of its nodes, m)",
                ));
            }
            (Some(_), None) => None,
            (None, Some(p)) => {
                let p = <[f64; 2]>::try_from(p.as_slice()).map_err(|_| {
                    c.err(key("point"), format!("must be [x, y], two numbers (m), got {} numbers", p.len()))
                })?;
                for x in p {
                    c.finite(&key("point"), x)?;
                }
                if !matches!(b.kind, RawBoundaryKind::Fixed | RawBoundaryKind::Roller) {
                    return Err(c.err(
                        key("point"),
                        "a boundary at a point is `fixed` or `roller` (a pin or a roller support); \
                         velocities and tractions go on an `edge`",
                    ));
                }
                Some(p)
            }
        };
        let edge = b.edge.clone().unwrap_or_default();
        let kind = match b.kind {
            RawBoundaryKind::Fixed => BoundaryKind::Fixed,
            RawBoundaryKind::Roller => {
                let axis = match b.fix.as_deref() {
                    Some("x") => Axis::X,
                    Some("y") => Axis::Y,
                    Some(other) => return Err(c.err(key("fix"), format!("must be \"x\" or \"y\", got \"{other}\""))),
                    None => return Err(c.err(key("fix"), "a roller boundary needs `fix = \"x\"` or `fix = \"y\"`")),
                };
                BoundaryKind::Roller(axis)
            }
            RawBoundaryKind::Velocity => {
                let (vx, vy) = (b.vx, b.vy);
                if vx.is_none() && vy.is_none() {
                    return Err(c.err(key("vx"), "a velocity boundary needs `vx`, `vy` or both (m/s)"));
                }
                let f = |s: &str, v: Option<f64>| v.map(|v| c.finite(&key(s), v)).transpose();
                BoundaryKind::Velocity([f("vx", vx)?, f("vy", vy)?])
            }
            RawBoundaryKind::Traction => {
                let (tx, ty, pressure) = (b.tx, b.ty, b.pressure);
                if tx.is_none() && ty.is_none() && pressure.is_none() {
                    return Err(c.err(key("tx"), "a traction boundary needs `tx`, `ty` or `pressure` (Pa)"));
                }
                let f = |s: &str, v: Option<f64>| c.finite(&key(s), v.unwrap_or(0.0));
                BoundaryKind::Traction { t: [f("tx", tx)?, f("ty", ty)?], pressure: f("pressure", pressure)? }
            }
        };
        if let MeshSource::Generated(_) = mesh
            && point.is_none()
            && !["bottom", "right", "top", "left"].contains(&edge.as_str())
        {
            return Err(c.err(
                key("edge"),
                format!("the built-in specimen has edges \"bottom\", \"right\", \"top\", \"left\"; got \"{edge}\""),
            ));
        }
        boundaries.push(Boundary { edge, point, kind });
    }
    Ok(boundaries)
}

/// `[damping]`: its `kind`, `alpha` and `mean_steps` (kinetic damping
/// takes neither of the last two).
fn damping(c: &Check, d: Option<&RawDamping>) -> Result<(DampingKind, f64, Option<f64>), SceneError> {
    match d.and_then(|d| d.kind.as_deref()) {
        None | Some("local") => {}
        Some("kinetic") => {
            for (key, given) in
                [("damping.alpha", d.and_then(|d| d.alpha)), ("damping.mean_steps", d.and_then(|d| d.mean_steps))]
            {
                if given.is_some() {
                    return Err(c.err(
                        key,
                        "applies to local damping only; kinetic damping (`damping.kind = \"kinetic\"`) has no coefficient: remove it".to_string(),
                    ));
                }
            }
            return Ok((DampingKind::Kinetic, 0.0, None));
        }
        Some(other) => {
            return Err(c.err("damping.kind", format!("must be \"local\" or \"kinetic\", got \"{other}\"")));
        }
    }
    let damping = match d {
        Some(d) => d.alpha.unwrap_or(0.8),
        None => 0.8,
    };
    let damping = if c.finite("damping.alpha", damping)? >= 0.0 && damping < 1.0 {
        damping
    } else {
        return Err(c.err("damping.alpha", format!("must lie in [0, 1), got {damping}")));
    };
    let damping_mean_steps = match d.and_then(|d| d.mean_steps) {
        Some(tau) if (1.0..=1e9).contains(&c.finite("damping.mean_steps", tau)?) => Some(tau),
        Some(tau) => return Err(c.err("damping.mean_steps", format!("must lie in [1, 1e9] steps, got {tau}"))),
        None => None,
    };
    Ok((DampingKind::Local, damping, damping_mean_steps))
}

/// `[damping] search`: 1 to [`MAX_DEPTH`] motions, under kinetic damping
/// only.
fn search(c: &Check, d: Option<&RawDamping>, kind: DampingKind) -> Result<Option<usize>, SceneError> {
    let Some(depth) = d.and_then(|d| d.search) else {
        return Ok(None);
    };
    if kind != DampingKind::Kinetic {
        return Err(c.err(
            "damping.search",
            "applies to kinetic damping only (`damping.kind = \"kinetic\"`): remove it or use kinetic damping"
                .to_string(),
        ));
    }
    if !(1..=MAX_DEPTH as i64).contains(&depth) {
        return Err(c.err("damping.search", format!("must lie in [1, {MAX_DEPTH}] motions, got {depth}")));
    }
    Ok(Some(depth as usize))
}

/// `[time]` (a `stop_below_peak` needs one of the `boundaries` to be a
/// platen; the density scale is checked against the `material`).
fn time(c: &Check, t: &RawTime, material: &Material, boundaries: &[Boundary]) -> Result<TimeControl, SceneError> {
    if t.steps == 0 || t.steps > 10_000_000_000 {
        return Err(c.err("time.steps", format!("must lie in [1, 1e10], got {}", t.steps)));
    }
    let unstable_dt = match t.unstable_dt.as_deref() {
        None | Some("error") => UnstableDt::Error,
        Some("clamp") => UnstableDt::Clamp,
        Some(other) => {
            return Err(c.err("time.unstable_dt", format!("must be \"error\" or \"clamp\", got \"{other}\"")));
        }
    };
    let initial_velocity = match t.initial_velocity.as_deref() {
        None | Some("rest") => InitialVelocity::Rest,
        Some("uniaxial") => InitialVelocity::Uniaxial,
        Some(other) => {
            return Err(c.err("time.initial_velocity", format!("must be \"rest\" or \"uniaxial\", got \"{other}\"")));
        }
    };
    let mass = match t.mass.as_deref() {
        None | Some("uniform") => MassRule::Uniform,
        Some("nodal") => MassRule::Nodal,
        Some(other) => {
            return Err(c.err("time.mass", format!("must be \"uniform\" or \"nodal\", got \"{other}\"")));
        }
    };
    Ok(TimeControl {
        steps: t.steps,
        mass,
        dt: t.dt.map(|v| c.positive("time.dt", v)).transpose()?,
        unstable_dt,
        // At least 1e-6: a safety of 5e-324 made the step underflow to 0.
        safety: c.in_range("time.safety", t.safety.unwrap_or(0.9), (1e-6, 1.0), "")?,
        density_scale: {
            let scale = c.positive("time.density_scale", t.density_scale.unwrap_or(1.0))?;
            let rho = scale * material.density;
            let (lo, hi) = MAGNITUDE;
            if !(rho >= lo && rho <= hi) {
                return Err(c.err(
                    "time.density_scale",
                    format!(
                        "the scaled density {} * {} kg/m^3 = {} kg/m^3 is outside [{lo:e}, {hi:e}] kg/m^3",
                        num(scale),
                        num(material.density),
                        num(rho)
                    ),
                ));
            }
            scale
        },
        stop_unbalanced_ratio: t
            .stop_unbalanced_ratio
            .map(|v| c.within("time.stop_unbalanced_ratio", v, 0.0, 1.0, false))
            .transpose()?,
        stop_below_peak: match t.stop_below_peak {
            None => None,
            Some(v) => {
                let v = c.within("time.stop_below_peak", v, 0.0, 1.0, false)?;
                if !boundaries.iter().any(|b| matches!(b.kind, BoundaryKind::Velocity(_))) {
                    return Err(c.err(
                        "time.stop_below_peak",
                        "needs a platen, a boundary of kind \"velocity\", whose load it follows; this scene has none",
                    ));
                }
                Some(v)
            }
        },
        initial_velocity,
    })
}

/// `[output]` (the intervals' defaults follow the `time` steps).
fn output(c: &Check, o: Option<&RawOutput>, time: &TimeControl) -> Result<OutputControl, SceneError> {
    let every = o.and_then(|o| o.every).unwrap_or(time.steps.div_ceil(10).max(1));
    let history_every = o.and_then(|o| o.history_every).unwrap_or(time.steps.div_ceil(1000).max(1));
    if every == 0 {
        return Err(c.err("output.every", "must be >= 1 (steps between ParaView frames)"));
    }
    if history_every == 0 {
        return Err(c.err("output.history_every", "must be >= 1 (steps between history rows)"));
    }
    let checkpoint_every = o.and_then(|o| o.checkpoint_every);
    if checkpoint_every == Some(0) {
        return Err(c.err("output.checkpoint_every", "must be >= 1 (steps between checkpoints; leave it out for none)"));
    }
    Ok(OutputControl {
        every,
        history_every,
        vtu: o.and_then(|o| o.vtu).unwrap_or(true),
        compress: o.and_then(|o| o.compress).unwrap_or(true),
        velocity: o.and_then(|o| o.velocity).unwrap_or(time.density_scale == 1.0 && time.mass == MassRule::Uniform),
        checkpoint_every,
    })
}
