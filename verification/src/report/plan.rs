//! The report's plan: which elastic problems FDEM relaxes at which
//! `(level, beta)` pairs and how they are damped, and which scenes are
//! stepped with what edits, for the full report and the quick one. Data,
//! not code: `verification/data/report-plan.toml`, embedded when the crate
//! is built ([`EMBEDDED`]; the file's comments say what each key means),
//! validated here into the typed [`Mode`] with errors that name the key.

use std::collections::BTreeMap;

use serde::Deserialize;

use super::ReportError;
use super::elastic::{Damping, Sweep};
use super::scenes::{Paper, SceneRun};

/// The plan the report is built with.
pub const EMBEDDED: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/data/report-plan.toml"));

/// Where the embedded plan comes from, for messages.
pub const PATH: &str = "verification/data/report-plan.toml";

/// What one mode of the report runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    pub elastic: Vec<Sweep>,
    pub scenes: Vec<SceneRun>,
}

/// Both modes of a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub full: Mode,
    pub quick: Mode,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlan {
    problem: BTreeMap<String, RawProblem>,
    full: RawMode,
    quick: RawMode,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProblem {
    damping: RawDamping,
    alpha: Option<f64>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum RawDamping {
    Local,
    Kinetic,
    Nodal,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMode {
    #[serde(default)]
    elastic: Vec<RawSweep>,
    #[serde(default)]
    scene: Vec<RawScene>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSweep {
    problem: String,
    #[serde(default)]
    levels: Vec<usize>,
    #[serde(default)]
    betas: Vec<f64>,
    #[serde(default)]
    extra: Vec<(usize, f64)>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScene {
    builtin: String,
    #[serde(default)]
    edit: Vec<RawEdit>,
    steps: Option<u64>,
    #[serde(default)]
    crack_steps: Vec<u64>,
    #[serde(default)]
    field_steps: Vec<u64>,
    paper: RawPaper,
    note: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEdit {
    from: String,
    to: String,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum RawPaper {
    SingleFlaw,
    EnEchelon,
    None,
}

impl Plan {
    /// The embedded plan.
    pub fn embedded() -> Result<Plan, ReportError> {
        Plan::parse(EMBEDDED, PATH)
    }

    /// Parse and check the plan `text` (from `origin`, for messages).
    pub fn parse(text: &str, origin: &str) -> Result<Plan, ReportError> {
        let fail = |key: &str, reason: String| ReportError::Plan { origin: origin.into(), key: key.into(), reason };
        let raw: RawPlan = toml::from_str(text)
            .map_err(|e| ReportError::PlanSyntax { origin: origin.into(), reason: e.to_string().trim_end().into() })?;
        let mut damping = BTreeMap::new();
        for (name, p) in &raw.problem {
            let key = format!("problem.{name}");
            let d = match (p.damping, p.alpha) {
                (RawDamping::Local, Some(alpha)) if alpha > 0.0 && alpha < 1.0 => Damping::Local { alpha },
                (RawDamping::Local, Some(alpha)) => {
                    return Err(fail(&format!("{key}.alpha"), format!("{alpha} is not between 0 and 1")));
                }
                (RawDamping::Local, None) => {
                    return Err(fail(&format!("{key}.alpha"), "local damping needs its alpha".into()));
                }
                (RawDamping::Kinetic, Some(_)) => {
                    return Err(fail(&format!("{key}.alpha"), "kinetic damping has no alpha".into()));
                }
                (RawDamping::Kinetic, None) => Damping::Kinetic,
                (RawDamping::Nodal, Some(_)) => {
                    return Err(fail(
                        &format!("{key}.alpha"),
                        "nodal masses relax by kinetic damping: no alpha".into(),
                    ));
                }
                (RawDamping::Nodal, None) => Damping::Nodal,
            };
            damping.insert(name.as_str(), d);
        }
        let mode = |mode: &str, m: &RawMode| -> Result<Mode, ReportError> {
            let mut elastic: Vec<Sweep> = Vec::new();
            for (i, s) in m.elastic.iter().enumerate() {
                let key = format!("{mode}.elastic[{i}]");
                let d = *damping.get(s.problem.as_str()).ok_or_else(|| {
                    fail(&format!("{key}.problem"), format!("no [problem.{}] says how it is relaxed", s.problem))
                })?;
                if elastic.iter().any(|e| e.problem == s.problem) {
                    return Err(fail(&format!("{key}.problem"), format!("{} has a sweep already", s.problem)));
                }
                if s.levels.is_empty() != s.betas.is_empty() {
                    let (has, lacks) = if s.levels.is_empty() { ("betas", "levels") } else { ("levels", "betas") };
                    return Err(fail(&format!("{key}.{lacks}"), format!("`{has}` are given but no `{lacks}`")));
                }
                let mut runs: Vec<(usize, f64)> =
                    s.levels.iter().flat_map(|&l| s.betas.iter().map(move |&b| (l, b))).collect();
                runs.extend_from_slice(&s.extra);
                for (k, &(level, beta)) in runs.iter().enumerate() {
                    if !(beta.is_finite() && beta > 0.0) {
                        return Err(fail(&key, format!("beta {beta} (level {level}) is not a positive number")));
                    }
                    if runs[..k].contains(&(level, beta)) {
                        return Err(fail(&key, format!("level {level} at beta {beta:e} is asked twice")));
                    }
                }
                elastic.push(Sweep { problem: s.problem.clone(), runs, damping: d });
            }
            let mut scenes = Vec::new();
            for (i, s) in m.scene.iter().enumerate() {
                let key = format!("{mode}.scene[{i}]");
                if fdem::scene::builtin::text(&s.builtin).is_none() {
                    return Err(fail(&format!("{key}.builtin"), format!("no embedded scene {:?}", s.builtin)));
                }
                if s.steps == Some(0) {
                    return Err(fail(&format!("{key}.steps"), "no steps to run".into()));
                }
                scenes.push(SceneRun {
                    builtin: s.builtin.clone(),
                    edits: s.edit.iter().map(|e| (e.from.clone(), e.to.clone())).collect(),
                    steps: s.steps,
                    crack_steps: s.crack_steps.clone(),
                    field_steps: s.field_steps.clone(),
                    paper: match s.paper {
                        RawPaper::SingleFlaw => Paper::SingleFlaw,
                        RawPaper::EnEchelon => Paper::EnEchelon,
                        RawPaper::None => Paper::None,
                    },
                    note: s.note.clone(),
                });
            }
            Ok(Mode { elastic, scenes })
        };
        Ok(Plan { full: mode("full", &raw.full)?, quick: mode("quick", &raw.quick)? })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error(text: &str) -> String {
        Plan::parse(text, "test.toml").expect_err("an invalid plan").to_string()
    }

    const PROBLEMS: &str = "[problem.kirsch]\ndamping = \"local\"\nalpha = 0.2\n\
                            [problem.cantilever]\ndamping = \"kinetic\"\n";

    #[test]
    fn the_embedded_plan_is_valid() {
        let plan = Plan::embedded().unwrap_or_else(|e| panic!("{e}"));
        assert!(!plan.full.elastic.is_empty() && !plan.full.scenes.is_empty());
        assert!(!plan.quick.elastic.is_empty() && !plan.quick.scenes.is_empty());
    }

    #[test]
    fn errors_name_the_key() {
        let e = error(&format!("{PROBLEMS}[full]\n[quick]\n[[quick.elastic]]\nproblem = \"griffith\"\n"));
        assert!(e.contains("quick.elastic[0].problem") && e.contains("[problem.griffith]"), "{e}");
        let e = error("[problem.kirsch]\ndamping = \"local\"\n[full]\n[quick]\n");
        assert!(e.contains("problem.kirsch.alpha"), "{e}");
        let e = error("[problem.cantilever]\ndamping = \"kinetic\"\nalpha = 0.1\n[full]\n[quick]\n");
        assert!(e.contains("problem.cantilever.alpha"), "{e}");
        let e = error(&format!("{PROBLEMS}[full]\n[[full.elastic]]\nproblem = \"kirsch\"\nlevels = [0]\n[quick]\n"));
        assert!(e.contains("full.elastic[0].betas"), "{e}");
        let e = error(&format!("{PROBLEMS}[full]\n[[full.elastic]]\nproblem = \"kirsch\"\nbeta = [10]\n[quick]\n"));
        assert!(e.contains("beta"), "{e}");
        let e = error(&format!(
            "{PROBLEMS}[full]\n[quick]\n[[quick.scene]]\nbuiltin = \"nowhere\"\npaper = \"none\"\nnote = \"\"\n"
        ));
        assert!(e.contains("quick.scene[0].builtin"), "{e}");
        let e = error(&format!("{PROBLEMS}[quick]\n"));
        assert!(e.contains("full"), "{e}");
    }

    #[test]
    fn a_grid_is_levels_by_betas_then_the_extra_pairs() {
        let plan = Plan::parse(
            &format!(
                "{PROBLEMS}[full]\n[[full.elastic]]\nproblem = \"kirsch\"\nlevels = [0, 1]\nbetas = [10, 1e2]\n\
                 extra = [[2, 1e3]]\n[quick]\n"
            ),
            "test.toml",
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let s = &plan.full.elastic[0];
        assert_eq!(s.runs, vec![(0, 10.0), (0, 100.0), (1, 10.0), (1, 100.0), (2, 1000.0)]);
        assert_eq!(s.damping, Damping::Local { alpha: 0.2 });
    }
}
