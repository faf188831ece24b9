//! A checkpoint restores every field of a simulation.

use std::path::Path;

use crate::checkpoint::*;
use crate::drive::PeakWatch;
use crate::dynamics::integrate::Partial;
use crate::interface::spring::SpringStage;
use crate::pipeline::Simulation;
use crate::scene::Scene;
use crate::timing::StageTimes;

#[path = "../../tests/common/scenes.rs"]
mod scenes;

/// The whole simulation as text, scratch buffers reset (and the wall
/// times per stage, unless `wall_clock`): Rust prints
/// every float exactly (shortest round-trip form), so two equal strings
/// are two states equal bit for bit, in every field, new ones included.
fn state(sim: &Simulation, wall_clock: bool) -> String {
    let mut s = sim.clone();
    if !wall_clock {
        s.stage_times = StageTimes::default();
    }
    s.springs = SpringStage::new(&s.model.interfaces, s.model.nodes.len());
    s.partials.iter_mut().for_each(|p| *p = Partial::default());
    s.contact_stage = Default::default();
    s.drift = f64::INFINITY;
    s.contacts.built_drift = f64::INFINITY;
    s.contacts.scratch = Default::default();
    s.contacts.carried.clear();
    // The contact list in one run (a restored list is one).
    s.contacts.lists = vec![s.contacts.list().copied().collect()];
    if let Some(search) = &mut s.search {
        search.clear_scratch();
    }
    format!("{s:?}")
}

/// Panic with the first difference of two states (they are megabytes).
fn assert_same(a: &str, b: &str, what: &str) {
    if let Some(i) =
        a.bytes().zip(b.bytes()).position(|(x, y)| x != y).or((a.len() != b.len()).then_some(a.len().min(b.len())))
    {
        let at = |s: &str| s[i.saturating_sub(200)..(i + 80).min(s.len())].to_string();
        panic!("{what}: the states differ at byte {i}:\n  {}\n  {}", at(a), at(b));
    }
}

/// The embedded single flaw, coarse and fast: damped against each
/// node's mean motion, as the scene is.
fn scene() -> Scene {
    let text = crate::scene::builtin::text("single-flaw").unwrap();
    let text =
        text.replacen("element_size = 0.0026", "element_size = 0.008", 1).replacen("vy = -1e-5", "vy = -1e-4", 1);
    Scene::from_toml(&text, "single-flaw (coarse, fast)", Path::new(".")).unwrap()
}

/// [`scene`] under the softening law (whose memory and damage onsets the
/// checkpoint then holds).
fn scene_softening() -> Scene {
    let text = crate::scene::builtin::text("single-flaw").unwrap();
    let text = text
        .replacen("element_size = 0.0026", "element_size = 0.008", 1)
        .replacen("vy = -1e-5", "vy = -1e-4", 1)
        .replacen("cohesion = 100e3", "cohesion = 100e3\nlaw = \"softening\"\nfracture_energy = 1.5e-4", 1);
    let scene = Scene::from_toml(&text, "single-flaw (coarse, fast, softening)", Path::new(".")).unwrap();
    assert!(scene.springs.softening.is_some());
    scene
}

/// [`scene`] with local damping against the uniaxial frame instead.
fn scene_damped_against_the_frame() -> Scene {
    let mut scene = scene();
    assert!(scene.damping_mean_steps.is_some(), "the single-flaw scene damps against the mean motion");
    scene.damping_mean_steps = None;
    scene
}

/// A state with breaks and contacts, checkpointed and restored into a
/// freshly built simulation, is the same state in every field (the
/// scratch buffers aside), and the two step on identically; with local
/// damping against the uniaxial frame and against each node's mean
/// motion (whose mean velocities the checkpoint then holds).
#[test]
fn restore_gives_back_every_field() {
    for scene in [scene_damped_against_the_frame(), scene(), scene_softening()] {
        restores(&scene);
    }
}

/// The single flaw without its flaw, coarse, under a dead load, relaxed
/// by kinetic damping with a search over three motions at its restarts
/// (springs out of reach of breaking).
fn scene_search() -> Scene {
    let text = crate::scene::builtin::text("single-flaw").unwrap().replacen(
        "element_size = 0.0026",
        "element_size = 0.008",
        1,
    );
    let text = scenes::static_search_relaxation(&text);
    let scene = Scene::from_toml(&text, "single-flaw (no flaw, static, search)", Path::new(".")).unwrap();
    assert_eq!(scene.damping_search, Some(3));
    scene
}

/// A relaxation with a search, checkpointed after its second move (the
/// ring holding three points, one step after a move), restored into a
/// fresh simulation: the same state in every field, and the two step on
/// identically through further restarts and moves.
#[test]
fn restore_gives_back_a_search() {
    let scene = scene_search();
    let (_, mut sim) = crate::run::build(&scene).unwrap();
    let searches = |sim: &Simulation| sim.search.as_ref().map_or(0, |s| s.searches);
    while searches(&sim) < 2 {
        sim.step().unwrap();
        assert!(sim.step < 40_000, "no second search by step 40,000");
    }
    let fp = Fingerprint::of(&scene, &sim);
    let bytes = encode(&sim, &fp, &RunState::default());
    let (_, mut back) = crate::run::build(&scene).unwrap();
    decode(&bytes, Path::new("mem"), &scene, &mut back).unwrap();
    assert_same(&state(&back, true), &state(&sim, true), "a field of the search is not in the checkpoint");
    let at = searches(&sim);
    while searches(&sim) < at + 2 {
        sim.step().unwrap();
        back.step().unwrap();
        assert!(sim.step < 80_000, "no two more searches by step 80,000");
    }
    assert_eq!(searches(&back), searches(&sim));
    assert_same(&state(&back, false), &state(&sim, false), "two searches after the restore");
    // A checkpoint of a search is refused by a scene without one.
    let mut plain = scene.clone();
    plain.damping_search = None;
    let (_, mut other) = crate::run::build(&plain).unwrap();
    assert!(other.restore(sim.state()).unwrap_err().contains("a search state, the scene has no search"));
}

fn restores(scene: &Scene) {
    let (_, mut sim) = crate::run::build(scene).unwrap();
    assert_eq!(sim.vel_mean.is_empty(), scene.damping_mean_steps.is_none());
    let softening = |sim: &Simulation| sim.model.interfaces.soft.iter().any(|&s| s != 0);
    while sim.breaks.len() < 2
        || sim.contacts.contact_count() == 0
        || (scene.springs.softening.is_some() && !softening(&sim))
    {
        sim.step().unwrap();
        assert!(sim.step < 20_000, "no break and contact by step 20,000");
    }
    for _ in 0..3 {
        sim.step().unwrap();
    }
    let fp = Fingerprint::of(scene, &sim);
    let run = RunState {
        steps: 9,
        checkpoint_every: Some(3),
        history: vec![vec![1.0, -0.0, f64::MIN_POSITIVE]],
        frames: vec![(0.5, "x".into())],
        wall_seconds: 2.0,
        peak: Some(PeakWatch { fraction: 0.5, peak: 3.5, peak_step: 7 }),
        complete: Some("stop: Steps at step 9: all steps taken".into()),
    };
    let bytes = encode(&sim, &fp, &run);
    if scene.springs.softening.is_some() {
        let softening = sim.model.interfaces.soft.iter().filter(|&&s| s != 0).count();
        assert!(
            !sim.onsets.is_empty() && softening > 0,
            "{} onsets, {softening} softening at step {}",
            sim.onsets.len(),
            sim.step
        );
    }
    let (_, mut back) = crate::run::build(scene).unwrap();
    assert_ne!(state(&back, true), state(&sim, true));
    let got = decode(&bytes, Path::new("mem"), scene, &mut back).unwrap();
    assert_eq!(got, run);
    assert_same(&state(&back, true), &state(&sim, true), "a field of the simulation is not in the checkpoint");
    for _ in 0..100 {
        sim.step().unwrap();
        back.step().unwrap();
    }
    assert_same(&state(&back, false), &state(&sim, false), "100 steps after the restore");
}
