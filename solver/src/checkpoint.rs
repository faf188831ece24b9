//! Checkpoints: everything the rest of a run depends on, in one file, so
//! that a run stopped part-way (a signal, a killed process, a lost
//! machine) resumes and produces the results of an uninterrupted run bit
//! for bit.
//!
//! ## What is stored
//!
//! A run's future is a function of the scene, the mesh and the dynamic
//! state. The scene and the mesh are not stored: a resumed run rebuilds the
//! simulation from them ([`crate::run::build`], deterministic) and the
//! checkpoint holds two fingerprints that must match the rebuilt one:
//!
//! * the **scene fingerprint**: the validated scene as JSON without
//!   `origin`, `time.steps`, `output.checkpoint_every` and a gmsh file's
//!   path (so the scene may be named differently, run longer or
//!   checkpointed at another interval, and the mesh file may move);
//! * the **model fingerprint**: every array and constant a step reads but
//!   never writes: reference positions, masses, external forces,
//!   constraints, parents, element gradients and areas, interface nodes,
//!   lengths and flaws, the edge groups, the flaw faces, the platen group
//!   and [`crate::pipeline::Params`] (time step, stiffnesses, strengths,
//!   damping frame, margins).
//!
//! Both are FNV-1a 64 hashes of the little-endian bytes (floats as their
//! bits). The dynamic state is stored whole:
//!
//! * step count, time, the kinetic energy of the last step, and the energy
//!   accounts: friction work, damping work, external work, breaking energy
//!   and the initial energy; the wall time spent in each stage so far
//!   ([`crate::timing`]: not part of the results, but summed across a
//!   resume like the run's wall time);
//! * per node: position, velocity, the mean velocity local damping
//!   measures against where the scene asks for it (`[damping] mean_steps`;
//!   none otherwise: added in version 2), the unbalanced force of the last
//!   step;
//! * per element: stress and strain of the last step;
//! * per interface: the state of both end springs and their forces;
//! * every break so far;
//! * the contact state: the active edges (in activation order), the broad
//!   phase in use and whether it switched to the grid, the candidate pairs
//!   with the elastic shear they carry, the contacts of the last step, the
//!   positions the candidate (Verlet) list was made at, the steps since,
//!   whether edges became active since, and the count of rebuilds;
//! * the run loop's state ([`RunState`]): the step target, the checkpoint
//!   interval, the history rows so far, the ParaView frames written so far
//!   and the wall time used.
//!
//! Left out are pure scratch buffers, which every step overwrites before it
//! reads them: the spring stage's end forces and node rows, the per-chunk
//! partial sums of the integration, the broad phase's boxes and entries,
//! the shear carried across a rebuild, the mesh-neighbour lists (derived
//! from the mesh) and the index of each active edge (derived from the
//! active list).
//!
//! ## Format (version 2)
//!
//! All integers and floats little-endian; a float is its IEEE-754 bits, so
//! every value comes back exactly.
//!
//! ```text
//! offset  size  field
//! 0       8     magic "FDEMCKPT"
//! 8       4     format version (u32), 2
//! 12      8     payload length in bytes (u64)
//! 20      8     FNV-1a 64 checksum of the payload (u64)
//! 28      ...   payload
//! ```
//!
//! The payload is a sequence of fields in the order of the list above
//! (fingerprints, the scene's origin, node/element/interface counts, run
//! state, scalars, arrays); an array is its length (u64) then its items, a
//! string its length then UTF-8 bytes. A change of the payload's layout
//! changes the version; a file of another version is refused, as are a
//! truncated file, a checksum mismatch and any inconsistency found while
//! reading (an index out of range, a wrong array length), each with a
//! [`CheckpointError`] naming the file and the reason. A failed read leaves
//! the simulation untouched.
//!
//! A checkpoint is written with [`crate::output::atomic::write_atomic`]:
//! the file on disk is always a whole checkpoint, the last one or the one
//! before. On the single-flaw scene's own mesh (10,526 elements) one is
//! 2.6 MB and takes 20-30 ms to write (about 10 ms to encode, the rest the
//! flush to disk), about five steps' worth, on the shared 2-core machine.
//!
//! ## Keeping it complete
//!
//! The fields are written by hand, one by one, so that this file names
//! each. A field added to [`Simulation`] must be added here too (and the
//! version raised): the unit test `restore_gives_back_every_field` restores
//! a mid-run checkpoint into a fresh simulation and compares the two whole
//! simulations as printed by `Debug` (every float exactly), scratch
//! buffers reset, so a field left out fails it.

use std::path::Path;

use crate::contact::Contact;
use crate::contact::broad_phase::Method;
use crate::error::{CheckpointError, SolverError};
use crate::interface::Break;
use crate::model::SpringState;
use crate::output::atomic::write_atomic;
use crate::pipeline::Simulation;
use crate::scene::{MeshSource, Scene};
use crate::timing::StageTimes;

/// The file name of a run's checkpoint in its output folder.
pub const FILE_NAME: &str = "checkpoint.bin";
/// The first eight bytes of a checkpoint.
pub const MAGIC: [u8; 8] = *b"FDEMCKPT";
/// The format version this build writes and reads.
pub const VERSION: u32 = 2;
/// Bytes before the payload.
const HEADER: usize = 28;

/// The run loop's state beside the simulation's.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunState {
    /// The step the run goes to.
    pub steps: u64,
    /// Steps between checkpoints, if any (a resumed run keeps them).
    pub checkpoint_every: Option<u64>,
    /// The history rows recorded so far ([`crate::output::history`]).
    pub history: Vec<Vec<f64>>,
    /// The ParaView frames written so far: time and frame name.
    pub frames: Vec<(f64, String)>,
    /// Wall time used so far, s (not part of the results).
    pub wall_seconds: f64,
}

/// What a checkpoint must agree with: see the module doc.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fingerprint {
    pub scene: u64,
    pub model: u64,
    /// The scene's origin (file path or `builtin:NAME`, as the run was
    /// given it), for messages and to find the scene of a resumed run.
    pub origin: String,
}

/// FNV-1a, 64 bits.
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl Fingerprint {
    /// The fingerprint of a scene and the simulation built from it.
    pub fn of(scene: &Scene, sim: &Simulation) -> Fingerprint {
        let mut v = serde_json::to_value(scene).expect("a scene serialises");
        if let Some(o) = v.as_object_mut() {
            o.remove("origin");
            if let Some(t) = o.get_mut("time").and_then(|t| t.as_object_mut()) {
                t.remove("steps");
            }
            if let Some(t) = o.get_mut("output").and_then(|t| t.as_object_mut()) {
                t.remove("checkpoint_every");
            }
            if matches!(scene.mesh, MeshSource::Gmsh(_)) {
                o.remove("mesh");
            }
        }
        let scene_hash = fnv1a(v.to_string().as_bytes());

        let m = &sim.model;
        let mut w = Writer::default();
        let n = &m.nodes;
        w.pairs(&n.pos0);
        w.f64s(&n.mass);
        w.pairs(&n.ext);
        w.u32s(&n.parent);
        w.bytes(&n.fixed);
        w.pairs(&n.vel_bc);
        w.u64(m.elements.len() as u64);
        for g in &m.elements.grad {
            for r in g {
                w.f64(r[0]);
                w.f64(r[1]);
            }
        }
        w.f64s(&m.elements.area);
        let ifs = &m.interfaces;
        w.u64(ifs.len() as u64);
        for i in 0..ifs.len() {
            w.u32(ifs.a[i][0]);
            w.u32(ifs.a[i][1]);
            w.u32(ifs.b[i][0]);
            w.u32(ifs.b[i][1]);
            w.f64(ifs.length[i]);
            w.u32(ifs.flaw[i]);
        }
        w.u64(m.groups.len() as u64);
        for g in &m.groups {
            w.str(&g.name);
            w.u32s(&g.nodes);
            w.u64(g.edges.len() as u64);
            for e in &g.edges {
                w.u32(e[0]);
                w.u32(e[1]);
            }
        }
        w.bools(&sim.contacts.flaw_edge);
        w.u64(sim.platen.map_or(u64::MAX, |g| g as u64));
        // Every constant of the run, new ones included, through their JSON
        // (exact: shortest round-trip decimal of each float).
        w.str(&serde_json::to_string(&sim.params).expect("params serialise"));
        Fingerprint { scene: scene_hash, model: fnv1a(&w.buf), origin: scene.origin.clone() }
    }
}

/// A checkpoint of `sim` and the run state, as bytes.
pub fn encode(sim: &Simulation, fp: &Fingerprint, run: &RunState) -> Vec<u8> {
    let mut w = Writer::default();
    w.u64(fp.scene);
    w.u64(fp.model);
    w.str(&fp.origin);
    let m = &sim.model;
    w.u64(m.nodes.len() as u64);
    w.u64(m.elements.len() as u64);
    w.u64(m.interfaces.len() as u64);

    w.u64(run.steps);
    w.u64(run.checkpoint_every.unwrap_or(0));
    w.f64(run.wall_seconds);
    w.u64(run.history.len() as u64);
    for r in &run.history {
        w.f64s(r);
    }
    w.u64(run.frames.len() as u64);
    for (t, name) in &run.frames {
        w.f64(*t);
        w.str(name);
    }

    w.u64(sim.step);
    w.f64(sim.time);
    w.f64(sim.kinetic);
    w.f64(sim.friction_work);
    w.f64(sim.damping_work);
    w.f64(sim.external_work);
    w.f64(sim.breaking_energy);
    w.f64(sim.initial_energy);
    let t = &sim.stage_times;
    for v in [t.elements, t.springs, t.contact_detection, t.contact_forces, t.integration] {
        w.f64(v);
    }

    w.pairs(&m.nodes.pos);
    w.pairs(&m.nodes.vel);
    w.pairs(&sim.vel_mean);
    w.pairs(&m.nodes.force);
    for s in m.elements.stress.iter().chain(&m.elements.strain) {
        for &v in s {
            w.f64(v);
        }
    }
    let ifs = &m.interfaces;
    for i in 0..ifs.len() {
        w.u8(ifs.state[i][0] as u8);
        w.u8(ifs.state[i][1] as u8);
        for k in 0..2 {
            w.f64(ifs.normal[i][k]);
            w.f64(ifs.shear[i][k]);
        }
    }

    w.u64(sim.breaks.len() as u64);
    for b in &sim.breaks {
        w.u64(b.step);
        w.f64(b.time);
        w.u32(b.interface);
        w.u8(b.end);
        w.u8(b.mode as u8);
        w.f64(b.pos[0]);
        w.f64(b.pos[1]);
        w.f64(b.normal);
        w.f64(b.shear);
        w.f64(b.platen_load);
    }

    let c = &sim.contacts;
    w.u32s(&c.active);
    w.u8(match c.broad {
        Method::Auto => 0,
        Method::Grid => 1,
        Method::AllPairs => 2,
        Method::Neighbours => 3,
    });
    w.u8(u8::from(c.separated));
    w.u64(c.pairs.len() as u64);
    for (p, s) in c.pairs.iter().zip(&c.pair_shear) {
        w.u32(p[0]);
        w.u32(p[1]);
        for &v in s {
            w.f64(v);
        }
    }
    w.u64(c.contact_count() as u64);
    for k in c.list() {
        w.u32(k.spring);
        w.u32(k.target);
        for v in [k.gap, k.s, k.weight, k.normal, k.shear] {
            w.f64(v);
        }
    }
    w.u64(c.built_at.len() as u64);
    for b in &c.built_at {
        for p in b {
            w.f64(p[0]);
            w.f64(p[1]);
        }
    }
    w.u64(c.since_build);
    w.u8(u8::from(c.stale));
    w.u64(c.builds);

    let payload = w.buf;
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    out
}

/// Write a checkpoint of `sim` to `path`, atomically.
pub fn write(path: &Path, sim: &Simulation, fp: &Fingerprint, run: &RunState) -> Result<(), SolverError> {
    let bytes = encode(sim, fp, run);
    write_atomic(path, |w| std::io::Write::write_all(w, &bytes))
}

/// Read a checkpoint file into `sim`, a simulation freshly built from
/// `scene` (so its constants are the scene's); returns the run state.
pub fn read(path: &Path, scene: &Scene, sim: &mut Simulation) -> Result<RunState, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io { file: path.to_path_buf(), source })?;
    decode(&bytes, path, scene, sim)
}

/// The scene origin recorded in a checkpoint file (where the run's scene
/// came from), after checking the header and checksum.
pub fn origin(path: &Path) -> Result<String, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io { file: path.to_path_buf(), source })?;
    let mut r = Reader::new(payload(&bytes, path)?, path);
    r.u64()?;
    r.u64()?;
    r.string()
}

/// The payload of a checkpoint, after the checks of the header.
fn payload<'a>(bytes: &'a [u8], file: &Path) -> Result<&'a [u8], CheckpointError> {
    let file = file.to_path_buf();
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        return Err(CheckpointError::NotACheckpoint { file });
    }
    if bytes.len() < HEADER {
        return Err(CheckpointError::Truncated {
            file,
            reason: format!("{} bytes, shorter than the {HEADER}-byte header", bytes.len()),
        });
    }
    let word = |at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().expect("8 bytes"));
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != VERSION {
        return Err(CheckpointError::Version { file, found: version, supported: VERSION });
    }
    let (len, sum) = (word(12), word(20));
    let have = (bytes.len() - HEADER) as u64;
    if have < len {
        return Err(CheckpointError::Truncated {
            file,
            reason: format!("the header announces {len} bytes of data, the file holds {have}"),
        });
    }
    if have > len {
        return Err(CheckpointError::Corrupt {
            file,
            reason: format!("{} bytes after the announced end of the data", have - len),
        });
    }
    let payload = &bytes[HEADER..];
    let actual = fnv1a(payload);
    if actual != sum {
        return Err(CheckpointError::Corrupt {
            file,
            reason: format!("checksum {actual:016x} does not match the recorded {sum:016x}"),
        });
    }
    Ok(payload)
}

/// [`read`] from bytes; `file` names them in errors.
pub fn decode(bytes: &[u8], file: &Path, scene: &Scene, sim: &mut Simulation) -> Result<RunState, CheckpointError> {
    let mut r = Reader::new(payload(bytes, file)?, file);
    let mismatch = |what: &str, reason: String| CheckpointError::Mismatch {
        file: file.to_path_buf(),
        what: what.to_string(),
        reason,
    };
    let (scene_hash, model_hash, origin) = (r.u64()?, r.u64()?, r.string()?);
    let here = Fingerprint::of(scene, sim);
    if scene_hash != here.scene {
        return Err(mismatch(
            "scene",
            format!(
                "it was written by a run of `{origin}`, whose settings differ from those of `{}` (scene fingerprint {scene_hash:016x}, this scene's {:016x}); resume with the scene the run started with",
                scene.origin, here.scene
            ),
        ));
    }
    if model_hash != here.model {
        return Err(mismatch(
            "mesh or model",
            format!(
                "the scene's settings match, but the mesh or the constants built from it differ (model fingerprint {model_hash:016x}, this one's {:016x}): the mesh file or the program changed since the checkpoint was written",
                here.model
            ),
        ));
    }
    let m = &sim.model;
    let (nodes, elements, interfaces) = (m.nodes.len(), m.elements.len(), m.interfaces.len());
    for (what, n, here) in
        [("nodes", r.u64()?, nodes), ("elements", r.u64()?, elements), ("interfaces", r.u64()?, interfaces)]
    {
        if n != here as u64 {
            return Err(r.corrupt(format!("{n} {what}, the model has {here}")));
        }
    }

    let steps = r.u64()?;
    let checkpoint_every = Some(r.u64()?).filter(|&n| n > 0);
    let wall_seconds = r.f64()?;
    let rows = r.len(8)?;
    let mut history = Vec::with_capacity(rows);
    for _ in 0..rows {
        history.push(r.f64s()?);
    }
    let frames_n = r.len(16)?;
    let mut frames = Vec::with_capacity(frames_n);
    for _ in 0..frames_n {
        frames.push((r.f64()?, r.string()?));
    }
    let run = RunState { steps, checkpoint_every, history, frames, wall_seconds };

    let step = r.u64()?;
    let time = r.f64()?;
    let kinetic = r.f64()?;
    let friction_work = r.f64()?;
    let damping_work = r.f64()?;
    let external_work = r.f64()?;
    let breaking_energy = r.f64()?;
    let initial_energy = r.f64()?;
    let stage_times = StageTimes {
        elements: r.f64()?,
        springs: r.f64()?,
        contact_detection: r.f64()?,
        contact_forces: r.f64()?,
        integration: r.f64()?,
    };

    let pos = r.pairs_exact(nodes, "positions")?;
    let vel = r.pairs_exact(nodes, "velocities")?;
    let means = if sim.params.damping_mean_steps > 0.0 { nodes } else { 0 };
    let vel_mean = r.pairs_exact(means, "mean velocities")?;
    let force = r.pairs_exact(nodes, "forces")?;
    let mut triples = |what: &str| -> Result<Vec<[f64; 3]>, CheckpointError> {
        r.need(elements.saturating_mul(24), what)?;
        (0..elements).map(|_| Ok([r.f64()?, r.f64()?, r.f64()?])).collect()
    };
    let stress = triples("stresses")?;
    let strain = triples("strains")?;
    r.need(interfaces.saturating_mul(34), "interface states")?;
    let (mut state, mut normal, mut shear) =
        (Vec::with_capacity(interfaces), Vec::with_capacity(interfaces), Vec::with_capacity(interfaces));
    for i in 0..interfaces {
        let s = [r.spring_state()?, r.spring_state()?];
        let (n0, s0, n1, s1) = (r.f64()?, r.f64()?, r.f64()?, r.f64()?);
        if ifs_flaw(sim, i) != (s[0] == SpringState::Flaw) || (s[0] == SpringState::Flaw) != (s[1] == SpringState::Flaw)
        {
            return Err(r.corrupt(format!("interface {i}: flaw states that do not match the mesh's flaws")));
        }
        state.push(s);
        normal.push([n0, n1]);
        shear.push([s0, s1]);
    }

    let n_breaks = r.len(62)?;
    let mut breaks = Vec::with_capacity(n_breaks);
    for k in 0..n_breaks {
        let (bstep, btime, interface, end, mode) = (r.u64()?, r.f64()?, r.u32()?, r.u8()?, r.spring_state()?);
        if interface as usize >= interfaces || end > 1 || !matches!(mode, SpringState::Tension | SpringState::Shear) {
            return Err(r.corrupt(format!("break {k}: interface {interface}, end {end}, mode {mode:?}")));
        }
        let (x, y, nf, sf, load) = (r.f64()?, r.f64()?, r.f64()?, r.f64()?, r.f64()?);
        breaks.push(Break {
            step: bstep,
            time: btime,
            interface,
            end,
            mode,
            pos: [x, y],
            normal: nf,
            shear: sf,
            platen_load: load,
        });
    }

    let edges = 3 * elements;
    let active = r.u32s()?;
    let mut active_index = vec![u32::MAX; edges];
    for (k, &e) in active.iter().enumerate() {
        if e as usize >= edges || active_index[e as usize] != u32::MAX {
            return Err(r.corrupt(format!("active edge {e} out of range or listed twice")));
        }
        active_index[e as usize] = k as u32;
    }
    let edge_active: Vec<bool> = active_index.iter().map(|&k| k != u32::MAX).collect();
    let broad = match r.u8()? {
        0 => Method::Auto,
        1 => Method::Grid,
        2 => Method::AllPairs,
        3 => Method::Neighbours,
        b => return Err(r.corrupt(format!("unknown broad-phase method {b}"))),
    };
    let separated = r.bool()?;
    let n_pairs = r.len(40)?;
    let (mut pairs, mut pair_shear) = (Vec::with_capacity(n_pairs), Vec::with_capacity(n_pairs));
    for _ in 0..n_pairs {
        let p = [r.u32()?, r.u32()?];
        if p.iter().any(|&i| i as usize >= active.len()) {
            return Err(r.corrupt(format!("candidate pair {p:?} beyond the {} active edges", active.len())));
        }
        pairs.push(p);
        pair_shear.push([r.f64()?, r.f64()?, r.f64()?, r.f64()?]);
    }
    let n_list = r.len(48)?;
    let mut list = Vec::with_capacity(n_list);
    for _ in 0..n_list {
        let (spring, target) = (r.u32()?, r.u32()?);
        if spring as usize >= 2 * edges || target as usize >= edges {
            return Err(r.corrupt(format!("contact of semi-spring {spring} on edge {target} out of range")));
        }
        let (gap, s, weight, normal, shear) = (r.f64()?, r.f64()?, r.f64()?, r.f64()?, r.f64()?);
        list.push(Contact { spring, target, gap, s, weight, normal, shear });
    }
    let n_built = r.len(32)?;
    if n_built > active.len() {
        return Err(r.corrupt(format!("{n_built} recorded edge positions for {} active edges", active.len())));
    }
    let mut built_at = Vec::with_capacity(n_built);
    for _ in 0..n_built {
        built_at.push([[r.f64()?, r.f64()?], [r.f64()?, r.f64()?]]);
    }
    let since_build = r.u64()?;
    let stale = r.bool()?;
    let builds = r.u64()?;
    if !r.rest.is_empty() {
        return Err(r.corrupt(format!("{} bytes left after the last field", r.rest.len())));
    }

    // Everything read and checked: now change the simulation.
    sim.step = step;
    sim.time = time;
    sim.kinetic = kinetic;
    sim.friction_work = friction_work;
    sim.damping_work = damping_work;
    sim.external_work = external_work;
    sim.breaking_energy = breaking_energy;
    sim.initial_energy = initial_energy;
    sim.stage_times = stage_times;
    let m = &mut sim.model;
    m.nodes.pos = pos;
    m.nodes.vel = vel;
    m.nodes.force = force;
    sim.vel_mean = vel_mean;
    m.elements.stress = stress;
    m.elements.strain = strain;
    m.interfaces.state = state;
    m.interfaces.normal = normal;
    m.interfaces.shear = shear;
    sim.breaks = breaks;
    let c = &mut sim.contacts;
    c.edge_active = edge_active;
    c.active = active;
    c.active_index = active_index;
    c.broad = broad;
    c.separated = separated;
    c.pairs = pairs;
    c.pair_shear = pair_shear;
    c.lists = vec![list];
    c.built_at = built_at;
    // Not stored: the Verlet check looks at every edge until the next build.
    c.built_drift = f64::INFINITY;
    c.since_build = since_build;
    c.stale = stale;
    c.builds = builds;
    // Scratch that holds for the state it was made in, not this one: the
    // contact stage's ownership and budgets, and the drift the budgets are
    // measured against (not stored: the next step measures it again).
    sim.contact_stage = Default::default();
    sim.positions_changed();
    Ok(run)
}

fn ifs_flaw(sim: &Simulation, i: usize) -> bool {
    sim.model.interfaces.flaw[i] != u32::MAX
}

/// Little-endian encoder.
#[derive(Default)]
struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn bytes(&mut self, v: &[u8]) {
        self.u64(v.len() as u64);
        self.buf.extend_from_slice(v);
    }
    fn str(&mut self, s: &str) {
        self.bytes(s.as_bytes());
    }
    fn bools(&mut self, v: &[bool]) {
        self.u64(v.len() as u64);
        self.buf.extend(v.iter().map(|&b| u8::from(b)));
    }
    fn u32s(&mut self, v: &[u32]) {
        self.u64(v.len() as u64);
        for &x in v {
            self.u32(x);
        }
    }
    fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        for &x in v {
            self.f64(x);
        }
    }
    fn pairs(&mut self, v: &[[f64; 2]]) {
        self.u64(v.len() as u64);
        for p in v {
            self.f64(p[0]);
            self.f64(p[1]);
        }
    }
}

/// Little-endian decoder over the payload; every read is bounds-checked.
struct Reader<'a> {
    rest: &'a [u8],
    file: &'a Path,
}

impl<'a> Reader<'a> {
    fn new(rest: &'a [u8], file: &'a Path) -> Reader<'a> {
        Reader { rest, file }
    }

    fn corrupt(&self, reason: String) -> CheckpointError {
        CheckpointError::Corrupt { file: self.file.to_path_buf(), reason }
    }

    fn need(&self, n: usize, what: &str) -> Result<(), CheckpointError> {
        if self.rest.len() < n {
            return Err(self.corrupt(format!("the data ends inside the {what}")));
        }
        Ok(())
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], CheckpointError> {
        self.need(n, "fields")?;
        let (head, tail) = self.rest.split_at(n);
        self.rest = tail;
        Ok(head)
    }

    fn u8(&mut self) -> Result<u8, CheckpointError> {
        Ok(self.take(1)?[0])
    }
    fn bool(&mut self) -> Result<bool, CheckpointError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(self.corrupt(format!("a flag of value {b}"))),
        }
    }
    fn u32(&mut self) -> Result<u32, CheckpointError> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4 bytes")))
    }
    fn u64(&mut self) -> Result<u64, CheckpointError> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }
    fn f64(&mut self) -> Result<f64, CheckpointError> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// A length of items of at least `item` bytes each, checked against
    /// what is left (so a corrupt length cannot reserve unbounded memory).
    fn len(&mut self, item: usize) -> Result<usize, CheckpointError> {
        let n = self.u64()?;
        if n > (self.rest.len() / item.max(1)) as u64 {
            return Err(self.corrupt(format!("a length of {n} items, more than the data left holds")));
        }
        Ok(n as usize)
    }
    fn string(&mut self) -> Result<String, CheckpointError> {
        let n = self.len(1)?;
        let b = self.take(n)?;
        String::from_utf8(b.to_vec()).map_err(|_| self.corrupt("a string that is not UTF-8".into()))
    }
    fn u32s(&mut self) -> Result<Vec<u32>, CheckpointError> {
        let n = self.len(4)?;
        (0..n).map(|_| self.u32()).collect()
    }
    fn f64s(&mut self) -> Result<Vec<f64>, CheckpointError> {
        let n = self.len(8)?;
        (0..n).map(|_| self.f64()).collect()
    }
    fn pairs_exact(&mut self, expect: usize, what: &str) -> Result<Vec<[f64; 2]>, CheckpointError> {
        let n = self.len(16)?;
        if n != expect {
            return Err(self.corrupt(format!("{n} node {what}, the model has {expect} nodes")));
        }
        (0..n).map(|_| Ok([self.f64()?, self.f64()?])).collect()
    }
    fn spring_state(&mut self) -> Result<SpringState, CheckpointError> {
        match self.u8()? {
            0 => Ok(SpringState::Intact),
            1 => Ok(SpringState::Tension),
            2 => Ok(SpringState::Shear),
            3 => Ok(SpringState::Flaw),
            b => Err(self.corrupt(format!("a spring state of code {b}"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::integrate::Partial;
    use crate::interface::spring::SpringStage;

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
        for scene in [scene_damped_against_the_frame(), scene()] {
            restores(&scene);
        }
    }

    fn restores(scene: &Scene) {
        let (_, mut sim) = crate::run::build(scene).unwrap();
        assert_eq!(sim.vel_mean.is_empty(), scene.damping_mean_steps.is_none());
        while sim.breaks.len() < 2 || sim.contacts.contact_count() == 0 {
            sim.step().unwrap();
            assert!(sim.step < 20_000, "no break and contact by step 20,000");
        }
        for _ in 0..30 {
            sim.step().unwrap();
        }
        let fp = Fingerprint::of(scene, &sim);
        let run = RunState {
            steps: 9,
            checkpoint_every: Some(3),
            history: vec![vec![1.0, -0.0, f64::MIN_POSITIVE]],
            frames: vec![(0.5, "x".into())],
            wall_seconds: 2.0,
        };
        let bytes = encode(&sim, &fp, &run);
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
}
