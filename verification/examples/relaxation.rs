//! Steps to a static state: one reference problem's level relaxed to the
//! unbalanced-force ratio 1e-5 (springs `1e3 E t`) by each way of
//! relaxing it, with the steps and wall time of each.
//!
//! ```text
//! cargo run --release -p fdem-verification --example relaxation -- kirsch 1
//! cargo run --release -p fdem-verification --example relaxation -- single-flaw 0 local,nodal-kinetic-ls
//! ```
//!
//! Ways (comma-separated; all five by default): `local` (the physical
//! masses, local damping at the problem's tuned `fdem_run::alpha`),
//! `kinetic` (the physical masses, kinetic damping), `nodal-kinetic`
//! (nodal masses, kinetic damping, the held points released for a first
//! stage: `fdem_run::release_points`), `nodal-kinetic-held` (the same with
//! the points held throughout), `nodal-local` (nodal masses, local
//! damping). Every way runs the same setup (boundary conditions and load
//! scale of `fdem_run::setup`) and stops at 1e-5 or after the step cap
//! (third argument, default 2,000,000), reading the ratio every 50 steps.
//! A way written `WAY@TOL` stops at the ratio `TOL` instead. `WAY-rest`
//! reads the ratio only at the steps where kinetic damping has just
//! stopped every node (the peaks of the kinetic energy, where the slowest
//! mode left passes through its equilibrium). `WAY-lsN` (a kinetic way)
//! searches over the last N motions at each restart and reads the ratio
//! only after a search (`fdem::dynamics::search`; N defaults to
//! `fdem_run::SEARCH_DEPTH`): `nodal-kinetic-ls` is the references' way
//! (`fdem_run::relax_nodal`). After every way, the
//! relative L2 difference of its displacements (every node copy) from each
//! earlier way's is printed: a first way taken to a tight ratio
//! (`local@1e-8`) is then the converged field the others are measured
//! against.

use std::time::Instant;

use anyhow::{Context, bail};
use fdem::drive::{Flow, Rules, drive, drive_bare};
use fdem::dynamics::damping::Damping;
use fdem_verification::reference::case::Case;
use fdem_verification::reference::fdem_run::{SEARCH_DEPTH, alpha, relative_difference, release_points, setup};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(name), Some(level)) = (args.first(), args.get(1)) else {
        bail!("usage: relaxation PROBLEM LEVEL [WAYS [MAX_STEPS]]");
    };
    let level: usize = level.parse().context("LEVEL")?;
    let ways = args.get(2).map(String::as_str).unwrap_or("local,kinetic,nodal-kinetic,nodal-kinetic-held,nodal-local");
    let max: u64 = args.get(3).map(|s| s.parse()).transpose().context("MAX_STEPS")?.unwrap_or(2_000_000);
    let case = Case::load(name).map_err(anyhow::Error::msg)?;
    let mesh = case.meshes(level).map_err(anyhow::Error::msg)?.0;
    let mut earlier: Vec<(&str, Vec<[f64; 2]>)> = Vec::new();
    for spec in ways.split(',') {
        let (way, tol) = match spec.split_once('@') {
            Some((w, t)) => (w, t.parse::<f64>().with_context(|| format!("the ratio of {spec:?}"))?),
            None => (spec, 1e-5),
        };
        let start = Instant::now();
        // `WAY-rest`: the ratio read only at kinetic-damping restarts.
        let (way, at_rest) = match way.strip_suffix("-rest") {
            Some(w) => (w, true),
            None => (way, false),
        };
        // `WAY-lsN`: a search over the last N motions at each restart.
        let (way, depth) = match way.rsplit_once("-ls") {
            Some((w, "")) => (w, SEARCH_DEPTH),
            Some((w, d)) => (w, d.parse().with_context(|| format!("the depth of {spec:?}"))?),
            None => (way, 0),
        };
        if depth > 0 && !way.contains("kinetic") {
            bail!("{spec:?}: a search needs kinetic damping's restarts");
        }
        let a = if way.ends_with("local") { alpha(name) } else { 0.0 };
        let mut sim = setup(&case.problem, &mesh, 1e3, a).map_err(anyhow::Error::msg)?;
        match way {
            "local" => {}
            "kinetic" => {
                sim.set_damping(Damping::Kinetic);
                sim.set_search(depth);
            }
            "nodal-kinetic" => {
                sim.use_nodal_masses();
                sim.set_damping(Damping::Kinetic);
                // (`release_points` sets it again where there are points.)
                sim.set_search(depth);
                release_points(&mut sim, &case.problem, tol, max, depth).map_err(anyhow::Error::msg)?;
            }
            "nodal-kinetic-held" => {
                sim.use_nodal_masses();
                sim.set_damping(Damping::Kinetic);
                sim.set_search(depth);
            }
            "nodal-local" => sim.use_nodal_masses(),
            other => bail!("unknown way {other:?}: local, kinetic, nodal-kinetic, nodal-kinetic-held or nodal-local"),
        }
        let (rules, out) = if at_rest {
            let mut rules = Rules::until(max);
            let mut at_restart = |sim: &mut fdem::Simulation, _: &Rules| -> Result<Flow, fdem::SolverError> {
                Ok(if sim.kinetic == 0.0 && sim.unbalanced_ratio() < tol {
                    Flow::Stop("at rest".into())
                } else {
                    Flow::Continue
                })
            };
            let out = drive(&mut sim, &mut rules, &mut [&mut at_restart]);
            rules.readings.ratio = sim.unbalanced_ratio();
            (rules, out)
        } else {
            let mut rules = Rules::until(max).converged(tol, 50);
            let out = drive_bare(&mut sim, &mut rules);
            (rules, out)
        };
        let u: Vec<[f64; 2]> = (0..sim.model.nodes.len()).map(|i| sim.model.nodes.displacement(i)).collect();
        let off: String =
            earlier.iter().map(|(w, f)| format!(", {:.2e} from {w}'s field", relative_difference(&u, f))).collect();
        println!(
            "{name} level {level} ({} elements) {spec}: {} after {} steps, ratio {:.2e}, {:.2} s{off}",
            mesh.triangles.len(),
            out.stop.name(),
            sim.step,
            rules.readings.ratio,
            start.elapsed().as_secs_f64()
        );
        earlier.push((spec, u));
    }
    Ok(())
}
