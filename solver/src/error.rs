//! Typed errors of the solver library. Each says where: the file, key,
//! element or step, and why.

use std::path::PathBuf;

/// A scene file (or a scene given as text) that cannot be turned into a
/// typed [`crate::scene::Scene`].
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{file}: cannot read the scene file: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// TOML syntax, a wrong type, an unknown or a missing key, as reported by
    /// the TOML parser (its message names the line and the key).
    #[error("{file}: {message}")]
    Parse { file: String, message: String },
    /// A value that parses but is out of its allowed range or inconsistent.
    #[error("{file}: key `{key}`: {reason}")]
    Invalid { file: String, key: String, reason: String },
    /// The mesh of the scene could not be built or read.
    #[error("{file}: {source}")]
    Mesh {
        file: String,
        #[source]
        source: MeshError,
    },
}

/// A mesh that cannot be used: generated or read from gmsh.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    #[error("cannot read mesh file {file}: {reason}")]
    Read { file: PathBuf, reason: String },
    #[error("triangle {element} is degenerate (area {area:e} m^2)")]
    Degenerate { element: usize, area: f64 },
    #[error("triangle {element} is inverted (clockwise nodes, signed area {area:e} m^2)")]
    Inverted { element: usize, area: f64 },
    #[error("triangle {element} duplicates triangle {other} (same three nodes)")]
    Duplicate { element: usize, other: usize },
    #[error("triangle {element} refers to node {node}, but the mesh has {nodes} nodes")]
    MissingNode { element: usize, node: usize, nodes: usize },
    #[error("boundary `{group}`: edge {a}-{b} is not an edge of any triangle")]
    StrayBoundaryEdge { group: String, a: usize, b: usize },
    #[error("the mesh has no triangles")]
    Empty,
    /// An edge shared by more than two triangles: the interfaces of an
    /// FDEM mesh join two elements at a time.
    #[error("edge {a}-{b} is shared by {triangles} triangles; a mesh of a 2D body shares an edge between at most two")]
    NonManifoldEdge { a: usize, b: usize, triangles: usize },
    #[error("meshing failed: {0}")]
    Generate(String),
    /// Refinement ended with a triangle below the minimum angle asked for
    /// (it aims for the angle but cannot promise it above about 20.7
    /// degrees, or where features are closer than an element size).
    #[error(
        "meshing failed: the smallest angle reached is {reached:.2} degrees, below geometry.min_angle = {asked} \
         degrees (flaws or boundaries closer than about an element size leave no room for better triangles); \
         lower geometry.min_angle or geometry.element_size"
    )]
    AngleNotReached { reached: f64, asked: f64 },
}

/// An error while stepping a simulation.
#[derive(Debug, thiserror::Error)]
pub enum SolverError {
    /// A node's state became non-finite or absurdly large: the explicit
    /// integration is unstable (time step above its limit) or the loading is
    /// unphysical. Nothing non-finite is written.
    #[error(
        "diverged at step {step}: {what} at node {node} of element {element} (time step {dt:e} s; the computed stable step is {dt_stable:e} s)"
    )]
    Diverged { step: u64, element: u32, node: u32, what: String, dt: f64, dt_stable: f64 },
    /// A user-given time step above the computed stability limit.
    #[error(
        "the time step {dt:.4e} s is above the stability limit {limit:.4e} s of this mesh; use at most {limit:.4e} s, leave `time.dt` out for the automatic step, or set `time.unstable_dt = \"clamp\"`"
    )]
    UnstableTimeStep { dt: f64, limit: f64 },
    /// An element turned inside out.
    #[error(
        "element {element} inverted at step {step} (current/reference area {ratio:.3e}): the run has diverged (time step above its limit) or the load is more than the mesh can follow"
    )]
    InvertedElement { element: u32, step: u64, ratio: f64 },
    /// Output could not be written.
    #[error("cannot write {file}: {source}")]
    Output {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A run could not resume from its checkpoint.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The output folder cannot take this run: it is a file, it holds
    /// another run's files, or the run in it cannot be continued so.
    /// Nothing was written.
    #[error("{dir}: {reason}")]
    Folder { dir: PathBuf, reason: String },
}

/// A checkpoint that cannot be resumed from ([`crate::checkpoint`]).
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The file could not be read.
    #[error("{file}: cannot read the checkpoint: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file does not start with the checkpoint magic.
    #[error("{file}: not an fdem checkpoint (it does not start with the bytes \"FDEMCKPT\")")]
    NotACheckpoint { file: PathBuf },
    /// Written by a build with another format version.
    #[error(
        "{file}: checkpoint format version {found}; this fdem reads version {supported} only{}",
        if found < supported { " (the checkpoint was written by an older fdem: resume it with that build, or run the scene again)" } else { " (the checkpoint was written by a newer fdem)" }
    )]
    Version { file: PathBuf, found: u32, supported: u32 },
    /// Shorter than its header says.
    #[error("{file}: truncated checkpoint: {reason}")]
    Truncated { file: PathBuf, reason: String },
    /// A checksum mismatch or an inconsistent field.
    #[error("{file}: corrupt checkpoint: {reason}")]
    Corrupt { file: PathBuf, reason: String },
    /// Written by a run of another scene, mesh or program.
    #[error("{file}: the checkpoint belongs to a different {what}: {reason}")]
    Mismatch { file: PathBuf, what: String, reason: String },
}
