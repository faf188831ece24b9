//! No allocation inside a step once the buffers have grown: a counting
//! global allocator (this test binary's own) counts heap allocations
//! across steps.
//!
//! Steps run through the driver (`fdem::drive`), as every run does: on a
//! worker of the thread pool (a parallel stage started from outside the
//! pool injects a job into rayon's queue, which allocates a new block
//! every 63 jobs); what is counted is a step with the driver's own work
//! around it.
//!
//! * An intact mesh under platen loading: not one allocation in 200 steps
//!   after a few warm-up steps (which start the thread pool), or, where a
//!   late-starting worker grew its job queue once in them, in the 200
//!   steps after.
//! * The coarse single-flaw specimen loaded eight times faster than its
//!   scene, through its first few hundred breaks: no allocation in any step
//!   in which no spring broke and the contact candidates were not rebuilt
//!   (those steps may grow a list once).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use fdem::Simulation;

#[path = "../common/scenes.rs"]
mod scenes;
use fdem::drive::{Flow, Rules, drive};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged, only counting.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.load(Ordering::Relaxed)
}

fn scene(element_size: &str, speed: &str, interface: &str) -> Simulation {
    let text = fdem::scene::builtin::text("single-flaw").unwrap();
    let text = text.replacen("element_size = 0.0026", element_size, 1).replacen("vy = -1e-5", speed, 1);
    let text = text.replacen("cohesion = 100e3", interface, 1);
    let scene = fdem::scene::Scene::from_toml(&text, "single-flaw (edited)", std::path::Path::new(".")).unwrap();
    fdem::run::build(&scene).unwrap().1
}

/// Drive `sim` to step `until`, and list the steps after the drive's first
/// `warm` (which start the thread pool's workers on it) that allocated
/// among those `judge(breaks grew, candidates rebuilt)` says must not, with
/// the count; also the number of steps judged. What is counted between two
/// calls of the observer is one step and the driver's own work around it.
fn allocating_steps(
    sim: &mut Simulation,
    warm: u64,
    until: u64,
    judge: fn(bool, bool) -> bool,
) -> (Vec<(u64, usize)>, u64) {
    let first = sim.step + warm;
    let (mut offending, mut judged) = (Vec::with_capacity(100_000), 0u64);
    // Breaks and damage onsets: records that grow a list.
    let events = |sim: &Simulation| sim.breaks.len() + sim.onsets.len();
    let (mut breaks, mut builds, mut last) = (events(sim), sim.contacts.builds, allocations());
    let mut watch = |sim: &mut Simulation, _: &Rules| -> Result<Flow, fdem::SolverError> {
        let now = allocations();
        let grew = now.saturating_sub(last);
        if sim.step > first && judge(events(sim) > breaks, sim.contacts.builds > builds) {
            judged += 1;
            if grew > 0 {
                offending.push((sim.step, grew));
            }
        }
        (breaks, builds) = (events(sim), sim.contacts.builds);
        last = allocations();
        Ok(Flow::Continue)
    };
    drive(sim, &mut Rules::until(until), &mut [&mut watch]).into_result().unwrap();
    (offending, judged)
}

#[test]
fn steps_do_not_allocate() {
    // The intact part of the story: no flaw, so no contact at all.
    let text = fdem::scene::builtin::text("single-flaw").unwrap();
    let start = text.find("[[geometry.flaw]]").unwrap();
    let end = start + text[start..].find("[material]").unwrap();
    let intact_text =
        format!("{}{}", &text[..start], &text[end..]).replacen("element_size = 0.0026", "element_size = 0.004", 1);
    let intact =
        fdem::scene::Scene::from_toml(&intact_text, "single-flaw (no flaw)", std::path::Path::new(".")).unwrap();
    let (_, mut sim) = fdem::run::build(&intact).unwrap();
    let (mut offending, judged) = allocating_steps(&mut sim, 10, 210, |_, _| true);
    assert_eq!(judged, 200, "every step after the first ten of the drive is judged");
    if !offending.is_empty() {
        // On a loaded machine a worker of the pool may first run a job
        // after the warm-up, and its job queue grows once then (seen once
        // in many runs: one allocation in one step). A step that allocates
        // allocates again: the steps after the next drive's first must be clean.
        println!("allocations in the first 200 judged steps (step, allocations): {offending:?}; judging 200 more");
        let until = sim.step + 201;
        offending = allocating_steps(&mut sim, 1, until, |_, _| true).0;
    }
    assert!(offending.is_empty(), "steps of an intact mesh allocated (step, allocations): {offending:?}");

    // A static relaxation under a traction, kinetic damping with a search
    // at its restarts, springs out of reach of breaking: the restarts'
    // moves allocate nothing either.
    let text = scenes::static_search_relaxation(&text.replacen("element_size = 0.0026", "element_size = 0.004", 1));
    let statics = fdem::scene::Scene::from_toml(&text, "single-flaw (no flaw, static)", std::path::Path::new("."));
    let (_, mut sim) = fdem::run::build(&statics.unwrap_or_else(|e| panic!("{e}"))).unwrap();
    // (The first peak of the kinetic energy, a quarter period of the
    // column's axial mode, comes near step 4,600.)
    let (offending, judged) = allocating_steps(&mut sim, 10, 40_010, |_, _| true);
    let searches = sim.search.as_ref().map_or(0, |s| s.searches);
    assert!(sim.breaks.is_empty(), "{} springs broke", sim.breaks.len());
    assert!(judged == 40_000 && searches >= 2, "{judged} steps judged, {searches} searches");
    assert!(offending.is_empty(), "steps with a search allocated (step, allocations): {offending:?}");

    // With fracture and contact: only steps that break a spring (or start
    // its softening) or rebuild the candidate list may allocate (a list
    // grows); under each interface law.
    let softening = "cohesion = 100e3\nlaw = \"softening\"\nfracture_energy = 1.5e-4";
    for interface in ["cohesion = 100e3", softening] {
        let mut sim = scene("element_size = 0.004", "vy = -8e-5", interface);
        let (offending, quiet) = allocating_steps(&mut sim, 10, 12_000, |broke, rebuilt| !broke && !rebuilt);
        assert!(sim.breaks.len() > 50, "the specimen should be cracking: {} breaks", sim.breaks.len());
        assert!(quiet > 8_000, "too few quiet steps to judge: {quiet}");
        let shown = &offending[..offending.len().min(10)];
        assert!(offending.is_empty(), "{} quiet steps allocated (step, allocations): {shown:?}", offending.len());
    }
}
