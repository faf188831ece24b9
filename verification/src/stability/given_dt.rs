//! A given time step: `time.dt` above the stability limit is refused, or
//! clamped to `safety` times the limit.
//!
//! `time.dt` = 1.5 times the limit: refused with an error that states the
//! limit (`{:.4e}`), or with `unstable_dt = "clamp"` run at `safety` times
//! the limit.

use std::time::Instant;

use super::units_scene;

/// What a scene with `time.dt` above the limit does.
#[derive(Debug, Clone, serde::Serialize)]
pub struct GivenDt {
    /// The computed limit of the scene (automatic step), s.
    pub limit: f64,
    /// The step asked for, s (1.5 times the limit).
    pub asked: f64,
    /// The error with `unstable_dt = "error"` (the default), if any.
    pub refused: Option<String>,
    /// The step in use with `unstable_dt = "clamp"`.
    pub clamped: Option<f64>,
    pub safety: f64,
    pub seconds: f64,
}

pub fn given_dt() -> GivenDt {
    use fdem::run::build;
    use fdem::scene::Scene;
    let start = Instant::now();
    let load = |extra: &str| Scene::from_toml(&units_scene(1.0, extra), "given-dt", std::path::Path::new("."));
    let (_, auto) = build(&load("").expect("valid")).expect("builds");
    let limit = auto.params().step.limit;
    let asked = 1.5 * limit;
    let refused = match load(&format!("dt = {asked:e}\n")).map(|s| build(&s)) {
        Ok(Ok(_)) => None,
        Ok(Err(e)) | Err(e) => Some(e.to_string()),
    };
    let clamped = load(&format!("dt = {asked:e}\nunstable_dt = \"clamp\"\n"))
        .ok()
        .and_then(|s| build(&s).ok())
        .map(|(_, sim)| sim.params().step.dt);
    GivenDt { limit, asked, refused, clamped, safety: 0.9, seconds: start.elapsed().as_secs_f64() }
}

impl GivenDt {
    pub fn passed(&self) -> bool {
        let limit = format!("{:.4e}", self.limit);
        self.refused.as_ref().is_some_and(|m| m.contains("stability limit") && m.contains(&limit))
            && self.clamped.is_some_and(|d| (d / (self.safety * self.limit) - 1.0).abs() < 1e-12)
    }
}
