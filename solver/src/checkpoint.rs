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
//!   damping, margins).
//!
//! Both are FNV-1a 64 hashes (of the scene's JSON text, and of the model's
//! arrays in postcard's encoding). Then the dynamic state, whole: the
//! simulation's [`State`] ([`crate::state`], its list of fields) and the
//! run's [`RunState`] (the step target, the checkpoint interval, the
//! history rows so far, the ParaView frames written so far, the wall time
//! used and the driver's peak watch).
//!
//! ## Format (version 5)
//!
//! ```text
//! offset  size  field
//! 0       8     magic "FDEMCKPT"
//! 8       4     format version (u32, little-endian), 5
//! 12      8     payload length in bytes (u64, little-endian)
//! 20      4     CRC-32 (IEEE) of the payload (u32, little-endian)
//! 24      ...   payload
//! ```
//!
//! The payload is a [`Payload`] (fingerprints, the scene's origin, run
//! state, simulation state) in postcard's format (serde; varint integers,
//! floats as their IEEE-754 bits, so every value comes back exactly). A
//! change of the payload's types changes the version; a file of another
//! version is refused (an older one with a message that says so), as are a
//! truncated file, a checksum mismatch and any inconsistency found while
//! reading (a field that does not decode, an index out of range, a wrong
//! array length: [`Simulation::restore`]), each with a [`CheckpointError`]
//! naming the file and the reason. A failed read leaves the simulation
//! untouched.
//!
//! A checkpoint is written with [`crate::output::atomic::write_atomic`]:
//! the file on disk is always a whole checkpoint, the last one or the one
//! before.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::drive::PeakWatch;
use crate::error::{CheckpointError, SolverError};
use crate::output::atomic::write_atomic;
use crate::pipeline::Simulation;
use crate::scene::{MeshSource, Scene};
use crate::state::State;

/// The file name of a run's checkpoint in its output folder.
pub const FILE_NAME: &str = "checkpoint.bin";
/// The first eight bytes of a checkpoint.
pub const MAGIC: [u8; 8] = *b"FDEMCKPT";
/// The format version this build writes and reads.
pub const VERSION: u32 = 5;
/// Bytes before the payload.
pub const HEADER: usize = 24;

/// The run loop's state beside the simulation's.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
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
    /// The driver's watch of the platen load for the scene's stop past the
    /// peak ([`crate::drive::Rules::past_peak`]), if it has one.
    pub peak: Option<PeakWatch>,
    /// Set when the run has ended (other than by an interrupt): its stop
    /// line. A complete run is not resumed.
    pub complete: Option<String>,
}

/// What a checkpoint must agree with: see the module doc.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fingerprint {
    pub scene: u64,
    pub model: u64,
    /// The scene's origin (file path or `builtin:NAME`, as the run was
    /// given it), for messages and to find the scene of a resumed run.
    pub origin: String,
}

/// The payload of a checkpoint file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Payload {
    pub fingerprint: Fingerprint,
    pub run: RunState,
    pub state: State,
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

/// An edge group borrowed: its name, nodes and edges.
type GroupView<'a> = (&'a str, &'a [u32], &'a [[u32; 2]]);

/// The constants of a model that a step reads and never writes, borrowed
/// for the model fingerprint.
#[derive(Serialize)]
struct ModelView<'a> {
    pos0: &'a [[f64; 2]],
    mass: &'a [f64],
    ext: &'a [[f64; 2]],
    parent: &'a [u32],
    fixed: &'a [u8],
    vel_bc: &'a [[f64; 2]],
    grad: &'a [[[f64; 2]; 3]],
    area: &'a [f64],
    a: &'a [[u32; 2]],
    b: &'a [[u32; 2]],
    length: &'a [f64],
    flaw: &'a [u32],
    groups: Vec<GroupView<'a>>,
    flaw_edge: &'a [bool],
    platen: Option<usize>,
    /// Every constant of the run, new ones included, through their JSON
    /// (exact: the shortest round-trip decimal of each float).
    params: String,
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
        let (m, n) = (&sim.model, &sim.model.nodes);
        let view = ModelView {
            pos0: &n.pos0,
            mass: &n.mass,
            ext: &n.ext,
            parent: &n.parent,
            fixed: &n.fixed,
            vel_bc: &n.vel_bc,
            grad: &m.elements.grad,
            area: &m.elements.area,
            a: &m.interfaces.a,
            b: &m.interfaces.b,
            length: &m.interfaces.length,
            flaw: &m.interfaces.flaw,
            groups: m.groups.iter().map(|g| (g.name.as_str(), g.nodes.as_slice(), g.edges.as_slice())).collect(),
            flaw_edge: &sim.contacts.flaw_edge,
            platen: sim.platen,
            params: serde_json::to_string(&sim.params).expect("params serialise"),
        };
        let bytes = postcard::to_stdvec(&view).expect("the model serialises");
        Fingerprint { scene: scene_hash, model: fnv1a(&bytes), origin: scene.origin.clone() }
    }
}

/// A payload as the bytes of a checkpoint file: header, then the payload.
pub fn seal(payload: &Payload) -> Vec<u8> {
    let body = postcard::to_stdvec(payload).expect("a checkpoint serialises");
    let mut out = Vec::with_capacity(HEADER + body.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(&body).to_le_bytes());
    out.extend_from_slice(&body);
    out
}

/// The payload of checkpoint bytes, after the checks of the header and the
/// checksum; `file` names them in errors.
pub fn unseal(bytes: &[u8], file: &Path) -> Result<Payload, CheckpointError> {
    let body = body(bytes, file)?;
    postcard::from_bytes(body).map_err(|e| CheckpointError::Corrupt {
        file: file.to_path_buf(),
        reason: format!("the data does not decode: {e}"),
    })
}

/// A checkpoint of `sim` and the run state, as bytes.
pub fn encode(sim: &Simulation, fp: &Fingerprint, run: &RunState) -> Vec<u8> {
    seal(&Payload { fingerprint: fp.clone(), run: run.clone(), state: sim.state() })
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
    // The fingerprint comes first: decode only it.
    let (fp, _): (Fingerprint, _) = postcard::take_from_bytes(body(&bytes, path)?).map_err(|e| {
        CheckpointError::Corrupt { file: path.to_path_buf(), reason: format!("the data does not decode: {e}") }
    })?;
    Ok(fp.origin)
}

/// The payload bytes of a checkpoint, after the checks of the header.
fn body<'a>(bytes: &'a [u8], file: &Path) -> Result<&'a [u8], CheckpointError> {
    let file = file.to_path_buf();
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        return Err(CheckpointError::NotACheckpoint { file });
    }
    if bytes.len() < 12 {
        return Err(CheckpointError::Truncated {
            file,
            reason: format!("{} bytes, shorter than the {HEADER}-byte header", bytes.len()),
        });
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != VERSION {
        return Err(CheckpointError::Version { file, found: version, supported: VERSION });
    }
    if bytes.len() < HEADER {
        return Err(CheckpointError::Truncated {
            file,
            reason: format!("{} bytes, shorter than the {HEADER}-byte header", bytes.len()),
        });
    }
    let len = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
    let sum = u32::from_le_bytes(bytes[20..24].try_into().expect("4 bytes"));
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
    let body = &bytes[HEADER..];
    let actual = crc32fast::hash(body);
    if actual != sum {
        return Err(CheckpointError::Corrupt {
            file,
            reason: format!("checksum {actual:08x} does not match the recorded {sum:08x}"),
        });
    }
    Ok(body)
}

/// [`read`] from bytes; `file` names them in errors.
pub fn decode(bytes: &[u8], file: &Path, scene: &Scene, sim: &mut Simulation) -> Result<RunState, CheckpointError> {
    let p = unseal(bytes, file)?;
    let mismatch = |what: &str, reason: String| CheckpointError::Mismatch {
        file: file.to_path_buf(),
        what: what.to_string(),
        reason,
    };
    let (fp, here) = (&p.fingerprint, Fingerprint::of(scene, sim));
    if fp.scene != here.scene {
        return Err(mismatch(
            "scene",
            format!(
                "it was written by a run of `{}`, whose settings differ from those of `{}` (scene fingerprint {:016x}, this scene's {:016x}); resume with the scene the run started with",
                fp.origin, scene.origin, fp.scene, here.scene
            ),
        ));
    }
    if fp.model != here.model {
        return Err(mismatch(
            "mesh or model",
            format!(
                "the scene's settings match, but the mesh or the constants built from it differ (model fingerprint {:016x}, this one's {:016x}): the mesh file or the program changed since the checkpoint was written",
                fp.model, here.model
            ),
        ));
    }
    sim.restore(p.state).map_err(|reason| CheckpointError::Corrupt { file: file.to_path_buf(), reason })?;
    Ok(p.run)
}
