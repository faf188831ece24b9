//! The driver: the one loop that steps a [`Simulation`].
//!
//! Every run in the workspace (the `fdem` program's [`crate::run::run`],
//! the comparison report, the studies, the relaxations of the reference
//! problems, the stability suites and the benchmarks) is [`drive`] with a
//! set of [`Rules`] that say when to stop and a list of [`Observer`]s that
//! see every step. One step of the loop is:
//!
//! 1. [`Simulation::step`]; an error (divergence, an inverted element)
//!    stops the drive with [`Stop::Error`]; with [`Rules::fields_every`],
//!    [`Simulation::step_storing`], which stores the fields for output
//!    (stresses, strains, spring forces) only at the steps it names;
//! 2. the rules take their readings of the new state, each at its own
//!    stated interval of the step count `n` (counted from step 0, so that
//!    a resumed run reads at the same steps as an uninterrupted one, or
//!    from the step a relaxation started at, [`Rules::counted_from`]):
//!    * the load of a named boundary, `|F_y|` in N ([`PeakRule`]), when
//!      `n % every == 0`, into a [`PeakWatch`];
//!    * the unbalanced-force ratio ([`Simulation::unbalanced_ratio`]),
//!      when `n % every == 0` ([`Converged`]; with a search at
//!      kinetic-damping restarts, on each step after a move instead) or
//!      `n % window == 0` ([`Stall`]);
//! 3. every observer in order, with the rules and their readings
//!    ([`Observer::after_step`]); an observer may adjust the simulation
//!    (a constraint the solver does not know), fail (an output error:
//!    [`Stop::Error`]) or ask to stop ([`Flow::Stop`]);
//! 4. the first stop that holds, in this order: an observer's, past the
//!    peak (the load read this step below `fraction` of the highest one
//!    read before it), converged (the ratio read this step below `tol`),
//!    stalled (the ratio read this step above `factor` times the one read a
//!    window earlier), the step count reached (`n >= until`), interrupted
//!    (the flag set).
//!
//! With a fields schedule, a stop an observer asks for or an interrupt
//! after a step that did not store the fields takes one more step, which
//! does, and stops there; the rules' own stops fall on steps that store
//! them (their reading steps, and the step count's last).
//!
//! The rules only read the state, so a drive gives the same bits as the
//! same number of bare steps. The loop runs on a worker of the thread
//! pool, so that each step's parallel stages start from inside it (a stage
//! started from outside costs a hand-over of about 10 us on a VM), and it
//! allocates nothing per step.
//!
//! ```
//! use fdem::drive::{Flow, Rules, Stop, drive};
//! use fdem::{Scene, Simulation, SolverError};
//!
//! let text = fdem::scene::builtin::text("single-flaw").unwrap().replace("element_size = 0.0026", "element_size = 0.01");
//! let scene = Scene::from_toml(&text, "coarse single flaw", ".".as_ref()).unwrap();
//! let (_mesh, mut sim) = fdem::run::build(&scene).unwrap();
//! // The scene's own stops, but at most 200 steps.
//! let mut rules = Rules::of_scene(&scene, &sim, Some(200));
//! let mut loads = Vec::new();
//! let mut record = |_: &mut Simulation, rules: &Rules| -> Result<Flow, SolverError> {
//!     if rules.readings.load_now {
//!         loads.push(rules.readings.load);
//!     }
//!     Ok(Flow::Continue)
//! };
//! let out = drive(&mut sim, &mut rules, &mut [&mut record]);
//! assert_eq!((out.stop, sim.step), (Stop::Steps, 200));
//! // The platen load, read every `output.history_every` = 50 steps.
//! assert_eq!(loads.len(), 4);
//! ```

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::dynamics::damping::Damping;
use crate::error::SolverError;
use crate::pipeline::Simulation;
use crate::scene::Scene;

/// Steps between the unbalanced-force readings of a scene's
/// `time.stop_unbalanced_ratio`.
pub const SCENE_CONVERGED_EVERY: u64 = 10;

/// Why a drive stopped.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum Stop {
    /// The step count reached [`Rules::until`] (a scene's `time.steps`).
    Steps,
    /// The unbalanced-force ratio fell below [`Converged::tol`] (a scene's
    /// `time.stop_unbalanced_ratio`).
    Converged,
    /// The boundary's load fell below `fraction` (a scene's
    /// `time.stop_below_peak`) of its highest value so far, `peak`:
    /// magnitudes in N, read every [`PeakRule::every`] steps.
    PastPeak { load: f64, peak: f64, fraction: f64 },
    /// The unbalanced-force ratio fell by less than [`Stall::factor`] over
    /// a window: `ratio` now, `earlier` a window before.
    Stalled { ratio: f64, earlier: f64 },
    /// An observer asked to stop, for this reason.
    Observer(String),
    /// The solver or an observer stopped with this error.
    Error(String),
    /// [`Rules::interrupt`] was set (a signal).
    Interrupted,
}

impl Stop {
    /// The variant's name, as `history.csv`'s stop line gives it.
    pub fn name(&self) -> &'static str {
        match self {
            Stop::Steps => "Steps",
            Stop::Converged => "Converged",
            Stop::PastPeak { .. } => "PastPeak",
            Stop::Stalled { .. } => "Stalled",
            Stop::Observer(_) => "Observer",
            Stop::Error(_) => "Error",
            Stop::Interrupted => "Interrupted",
        }
    }
}

/// The highest load magnitude read so far and the step it was read at,
/// and whether a reading has fallen below `fraction` of it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PeakWatch {
    pub fraction: f64,
    /// The highest |load| read so far, N (0 before the first).
    pub peak: f64,
    /// The step of that reading (0 before the first).
    pub peak_step: u64,
}

impl PeakWatch {
    pub fn new(fraction: f64) -> PeakWatch {
        PeakWatch { fraction, peak: 0.0, peak_step: 0 }
    }

    /// Take a reading of the load (N, either sign) at `step`; true when its
    /// magnitude is below `fraction` of the highest one before it.
    pub fn past_peak(&mut self, step: u64, load: f64) -> bool {
        let load = load.abs();
        if load > self.peak {
            (self.peak, self.peak_step) = (load, step);
            false
        } else {
            load < self.fraction * self.peak
        }
    }
}

/// Stop when the unbalanced-force ratio, read every `every` steps, is
/// below `tol`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Converged {
    pub tol: f64,
    pub every: u64,
}

/// Watch the y load of boundary group `group` (the force the boundary
/// exerts on the body, [`Simulation::group_load`]), read every `every`
/// steps; with `stop`, stop when it is past the peak.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakRule {
    pub group: usize,
    pub every: u64,
    pub watch: PeakWatch,
    /// Stop past the peak (else only watch: [`Readings::past_peak`] says
    /// when it is).
    pub stop: bool,
}

/// Stop when the unbalanced-force ratio, read every `window` steps, is
/// above `factor` times the reading a window before (it fell by less than
/// `1 - factor`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stall {
    pub window: u64,
    pub factor: f64,
}

/// What the rules read at the last step they read something.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Readings {
    /// The last unbalanced-force ratio read (infinite before the first).
    pub ratio: f64,
    /// Whether the ratio was read at the current step.
    pub ratio_now: bool,
    /// The ratio the stall rule read a window before the last (infinite
    /// before).
    pub stall_earlier: f64,
    /// The last load read by the peak rule (N, signed), and whether it was
    /// read at the current step.
    pub load: f64,
    pub load_now: bool,
    /// Whether the load read at the current step was past the peak.
    pub past_peak: bool,
}

/// When a drive stops, and the running state of its readings.
#[derive(Debug, Clone)]
pub struct Rules {
    /// Stop when the step count reaches this (absolute) step.
    pub until: u64,
    pub converged: Option<Converged>,
    pub peak: Option<PeakRule>,
    pub stall: Option<Stall>,
    /// Stop at the end of the step in which this becomes true (before
    /// [`Rules::until`] only: a run that has taken all its steps is done;
    /// with [`Rules::fields_every`], at the end of the first step from
    /// then on that stores the fields).
    pub interrupt: Option<Arc<AtomicBool>>,
    /// The step the reading intervals count from: 0 (absolute, the default;
    /// a resumed run reads where the uninterrupted one did) or the step a
    /// relaxation started at ([`Rules::counted_from`]).
    pub origin: u64,
    /// The steps at which the observers read the stored fields
    /// ([`Rules::fields_every`]); `None`: every step stores them.
    pub fields_every: Option<u64>,
    pub readings: Readings,
}

impl Rules {
    /// Stop at step `until`, no other rule.
    pub fn until(until: u64) -> Rules {
        Rules {
            until,
            converged: None,
            peak: None,
            stall: None,
            interrupt: None,
            origin: 0,
            fields_every: None,
            readings: Readings { ratio: f64::INFINITY, stall_earlier: f64::INFINITY, ..Readings::default() },
        }
    }

    /// `n` steps from the simulation's current step, the reading
    /// intervals counted from there ([`Rules::counted_from`]).
    pub fn steps_from(sim: &Simulation, n: u64) -> Rules {
        Rules::until(sim.step + n).counted_from(sim)
    }

    /// Also stop when the unbalanced-force ratio, read every `every` steps,
    /// is below `tol`.
    pub fn converged(mut self, tol: f64, every: u64) -> Rules {
        assert!(every > 0, "a reading every 0 steps");
        self.converged = Some(Converged { tol, every });
        self
    }

    /// Also stop when the y load of group `group`, read every `every`
    /// steps, falls below `fraction` of its highest value so far.
    pub fn past_peak(mut self, group: usize, fraction: f64, every: u64) -> Rules {
        assert!(every > 0, "a reading every 0 steps");
        self.peak = Some(PeakRule { group, every, watch: PeakWatch::new(fraction), stop: true });
        self
    }

    /// Watch the y load of group `group` every `every` steps without
    /// stopping on it.
    pub fn watch_peak(mut self, group: usize, fraction: f64, every: u64) -> Rules {
        self = self.past_peak(group, fraction, every);
        self.peak.as_mut().expect("just set").stop = false;
        self
    }

    /// Also stop when the unbalanced-force ratio, read every `window`
    /// steps, falls by less than `1 - factor` over a window.
    pub fn stall(mut self, window: u64, factor: f64) -> Rules {
        assert!(window > 0, "a window of 0 steps");
        self.stall = Some(Stall { window, factor });
        self
    }

    /// Count the reading intervals from `sim`'s current step instead of
    /// from step 0.
    pub fn counted_from(mut self, sim: &Simulation) -> Rules {
        self.origin = sim.step;
        self
    }

    /// Store the fields a step leaves for output (element stresses and
    /// strains, spring forces: [`Simulation::step_storing`]) only every
    /// `every` steps (counted as the readings are), at the rules' reading
    /// steps and at the last step: for a drive whose observers read them
    /// only there (history rows, frames, checkpoints every `every` steps
    /// or a multiple of it). The state the steps leave is otherwise the
    /// same bits. Skipping them took the single flaw's run to half its
    /// peak from 21.9 to 20.3 s (`benches/README.md`).
    pub fn fields_every(mut self, every: u64) -> Rules {
        assert!(every > 0, "fields every 0 steps");
        self.fields_every = Some(every);
        self
    }

    /// Whether the next step stores the fields: on the schedule of
    /// [`Rules::fields_every`], at each step a rule reads or stops at, and
    /// at every step without a schedule.
    fn fields_next(&self, sim: &Simulation) -> bool {
        let Some(every) = self.fields_every else { return true };
        let n = sim.step + 1 - self.origin;
        n.is_multiple_of(every)
            || sim.step + 1 >= self.until
            || self.peak.is_some_and(|p| n.is_multiple_of(p.every))
            || self.converged.is_some_and(|c| {
                // (A search decides during the step whether the ratio is
                // read after it.)
                n.is_multiple_of(c.every) || (sim.search.is_some() && sim.params().damping == Damping::Kinetic)
            })
            || self.stall.is_some_and(|s| n.is_multiple_of(s.window))
    }

    /// Also stop when `flag` becomes true.
    pub fn interrupt(mut self, flag: Option<Arc<AtomicBool>>) -> Rules {
        self.interrupt = flag;
        self
    }

    /// A scene's own rules: its `time.steps` (or `steps`), its
    /// `time.stop_unbalanced_ratio` read every [`SCENE_CONVERGED_EVERY`]
    /// steps, and its `time.stop_below_peak` on the platen (the first
    /// velocity boundary, [`Simulation::platen`]) read every
    /// `output.history_every` steps.
    pub fn of_scene(scene: &Scene, sim: &Simulation, steps: Option<u64>) -> Rules {
        let mut rules = Rules::until(steps.unwrap_or(scene.time.steps));
        if let Some(tol) = scene.time.stop_unbalanced_ratio {
            rules = rules.converged(tol, SCENE_CONVERGED_EVERY);
        }
        if let (Some(fraction), Some(g)) = (scene.time.stop_below_peak, sim.platen) {
            rules = rules.past_peak(g, fraction, scene.output.history_every);
        }
        rules
    }

    /// The peak watch, if there is a peak rule.
    pub fn watch(&self) -> Option<&PeakWatch> {
        self.peak.as_ref().map(|p| &p.watch)
    }

    /// Take this step's readings.
    fn read(&mut self, sim: &Simulation) {
        let n = sim.step - self.origin;
        let r = &mut self.readings;
        r.ratio_now = false;
        r.load_now = false;
        r.past_peak = false;
        if let Some(p) = &mut self.peak
            && n.is_multiple_of(p.every)
        {
            r.load = sim.group_load(p.group).0[1];
            r.load_now = true;
            r.past_peak = p.watch.past_peak(sim.step, r.load);
        }
        let want_ratio = self.converged.is_some_and(|c| converged_reads(c, n, sim))
            || self.stall.is_some_and(|s| n.is_multiple_of(s.window));
        if want_ratio {
            r.ratio = sim.unbalanced_ratio();
            r.ratio_now = true;
        }
    }

    /// The rules' stop after this step's readings, if any.
    fn decide(&mut self, sim: &Simulation) -> Option<Stop> {
        let n = sim.step - self.origin;
        let r = &mut self.readings;
        if let Some(p) = &self.peak
            && p.stop
            && r.past_peak
        {
            return Some(Stop::PastPeak { load: r.load.abs(), peak: p.watch.peak, fraction: p.watch.fraction });
        }
        if let Some(c) = self.converged
            && r.ratio_now
            && converged_reads(c, n, sim)
            && r.ratio < c.tol
        {
            return Some(Stop::Converged);
        }
        if let Some(s) = self.stall
            && r.ratio_now
            && n.is_multiple_of(s.window)
        {
            let earlier = r.stall_earlier;
            if r.ratio > s.factor * earlier {
                return Some(Stop::Stalled { ratio: r.ratio, earlier });
            }
            r.stall_earlier = r.ratio;
        }
        if sim.step >= self.until {
            return Some(Stop::Steps);
        }
        if self.interrupt.as_ref().is_some_and(|f| f.load(Ordering::Relaxed)) {
            return Some(Stop::Interrupted);
        }
        None
    }
}

/// What an observer tells the driver after a step.
#[derive(Debug, Clone, PartialEq)]
pub enum Flow {
    Continue,
    /// Stop after this step, for this reason ([`Stop::Observer`]).
    Stop(String),
}

/// Something that sees every step of a drive: history rows, frames,
/// checkpoints, progress, a study's probe.
pub trait Observer: Send {
    /// Called after every step, with the rules and their readings of this
    /// step. It may change the simulation (the drive's later observers and
    /// its rules see the change; the rules have read it already).
    fn after_step(&mut self, sim: &mut Simulation, rules: &Rules) -> Result<Flow, SolverError>;
}

impl<F> Observer for F
where
    F: FnMut(&mut Simulation, &Rules) -> Result<Flow, SolverError> + Send,
{
    fn after_step(&mut self, sim: &mut Simulation, rules: &Rules) -> Result<Flow, SolverError> {
        self(sim, rules)
    }
}

/// How a drive ended.
#[derive(Debug)]
pub struct Outcome {
    pub stop: Stop,
    /// The error behind [`Stop::Error`].
    pub error: Option<SolverError>,
    /// Steps taken by this drive.
    pub steps: u64,
}

impl Outcome {
    /// The stop, or the error that stopped the drive.
    pub fn into_result(self) -> Result<Stop, SolverError> {
        match self.error {
            Some(e) => Err(e),
            None => Ok(self.stop),
        }
    }
}

/// Whether the convergence rule `c` reads the ratio at step `n` of the
/// drive: every `c.every` steps, or, under kinetic damping with a search
/// at its restarts ([`Simulation::set_search`]), on each step after a
/// move, when the slowest modes have just been taken out
/// ([`crate::dynamics::search`]).
fn converged_reads(c: Converged, n: u64, sim: &Simulation) -> bool {
    if sim.search.is_some() && sim.params().damping == Damping::Kinetic {
        sim.searched
    } else {
        n.is_multiple_of(c.every)
    }
}

/// Step `sim` until one of `rules` stops it, calling every observer after
/// every step (the module's list). A drive whose rules already hold
/// (`sim.step >= rules.until`) takes no step and stops with
/// [`Stop::Steps`].
pub fn drive(sim: &mut Simulation, rules: &mut Rules, observers: &mut [&mut dyn Observer]) -> Outcome {
    let start = sim.step;
    if sim.step >= rules.until {
        return Outcome { stop: Stop::Steps, error: None, steps: 0 };
    }
    let (stop, error) = rayon::scope(|_| {
        // A stop asked after a step that did not store the fields, for the
        // next step, which does.
        let mut pending = None;
        loop {
            let fields = pending.is_some() || rules.fields_next(sim);
            if let Err(e) = sim.step_storing(fields) {
                return (Stop::Error(e.to_string()), Some(e));
            }
            rules.read(sim);
            let mut asked = None;
            for o in observers.iter_mut() {
                match o.after_step(sim, rules) {
                    Ok(Flow::Continue) => {}
                    Ok(Flow::Stop(why)) => {
                        asked.get_or_insert(why);
                    }
                    Err(e) => return (Stop::Error(e.to_string()), Some(e)),
                }
            }
            let stop = asked.map(Stop::Observer).or_else(|| rules.decide(sim));
            match pending.take().or(stop) {
                Some(stop) if fields => return (stop, None),
                later => pending = later,
            }
        }
    });
    Outcome { stop, error, steps: sim.step - start }
}

/// [`drive`] with no observer.
pub fn drive_bare(sim: &mut Simulation, rules: &mut Rules) -> Outcome {
    drive(sim, rules, &mut [])
}

/// Take `n` steps (or fewer, on an error).
pub fn steps(sim: &mut Simulation, n: u64) -> Result<(), SolverError> {
    drive_bare(sim, &mut Rules::steps_from(sim, n)).into_result().map(|_| ())
}

/// An observer called every `every` steps with the step.
pub struct Every<F> {
    pub every: u64,
    pub f: F,
}

impl<F: FnMut(&Simulation) + Send> Observer for Every<F> {
    fn after_step(&mut self, sim: &mut Simulation, _: &Rules) -> Result<Flow, SolverError> {
        if sim.step.is_multiple_of(self.every) {
            (self.f)(sim);
        }
        Ok(Flow::Continue)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_watch_stops_below_its_fraction() {
        let mut w = PeakWatch::new(0.5);
        assert!(!w.past_peak(10, -4.0));
        assert!(!w.past_peak(20, 3.0));
        assert!(w.past_peak(30, 1.9));
        assert_eq!((w.peak, w.peak_step), (4.0, 10));
    }
}
