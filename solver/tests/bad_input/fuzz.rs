//! Fuzzing with proptest over mutated copies of the valid files in
//! `corpus/`: byte flips, deletions, insertions of random bytes and of
//! tokens of the format, truncations, duplicated, deleted and swapped lines,
//! numbers replaced by extremes (`1e308`, `-0`, `nan`, `inf`, integers past
//! 64 bits, ...) and, for the binary mesh, 4- and 8-byte words replaced by
//! extremes. One to four mutations per input.
//!
//! The properties, for every input:
//!
//! - **scene** (`Scene::from_toml`, then `run::build` when it validates): no
//!   panic; an error names the file [`ORIGIN`] and, for a TOML error, a
//!   line, for a range error, a key; a scene that validates and whose mesh
//!   is estimated at most [`MESH_AT_MOST`] triangles is meshed and built
//!   (larger ones are only validated, to keep the run short: their cost is
//!   bounded by the element limit of the validation).
//! - **gmsh** (`mesh::gmsh::parse`, then `Simulation::new` on the mesh): no
//!   panic; every error is a `MeshError::Read` naming the file; a mesh that
//!   parses passes `ConformingMesh::check` and builds a simulation (or gives
//!   a scene error naming the scene file).
//! - both: each input takes less than [`SECONDS_PER_INPUT`].
//!
//! The number of inputs of each property is `FDEM_FUZZ_CASES` (default
//! [`CI_CASES_SCENE`] and [`CI_CASES_GMSH`], a short pass for CI); set
//! `FDEM_FUZZ_REPORT=1` to print the counts of each outcome. Failures are
//! kept in `fuzz.proptest-regressions` next to this file and re-run first.
//!
//! ## The long pass (at least a million inputs)
//!
//! `FDEM_FUZZ_CASES=500000 FDEM_FUZZ_REPORT=1 cargo test -p fdem --test
//! bad_input fuzz -- --nocapture --test-threads 1`, once, on the shared
//! 2-core machine under load (nice 15), with the corpus as committed
//! (including `checkpoint_every`): 1,000,006 inputs in 116 s wall, peak
//! resident memory 32 MB, no failure.
//!
//! | property | inputs | time | outcomes |
//! | --- | --- | --- | --- |
//! | gmsh | 500,003 | 29.5 s (slowest input 136 ms) | read error 482,751; read and built 16,088; read, scene error when built 1,164 |
//! | scene | 500,003 | 86.1 s (slowest input 282 ms) | parse error 429,955; validation error 34,326; valid, meshed and built 34,868; valid, error when meshed or built 786; valid, too large to mesh here 68 |

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use fdem::error::{MeshError, SceneError};
use fdem::mesh::gmsh;
use fdem::scene::MeshSource;
use fdem::{Scene, Simulation};
use proptest::test_runner::{Config, FileFailurePersistence, TestCaseError, TestRunner};
use proptest::{collection, prelude::*};

use crate::{BASE, FEATURES, GMSH_SCENE, ORIGIN, SLIT, SQUARE, SQUARE_BINARY};

/// Inputs of the scene property in a normal (CI) run.
const CI_CASES_SCENE: u32 = 5000;
/// Inputs of the gmsh property in a normal (CI) run.
const CI_CASES_GMSH: u32 = 20000;
/// A scene that validates is meshed when its estimated element count is at
/// most this.
const MESH_AT_MOST: f64 = 20_000.0;
/// The wall time one input may take, s: far above the slowest seen (2.9 s,
/// a 20,000-triangle mesh on a loaded machine), far below a hang.
const SECONDS_PER_INPUT: f64 = 10.0;

/// A position in a collection of any size, as a fraction `0 / 2^32 ..
/// (2^32 - 1) / 2^32` of it (shrinks towards the start).
#[derive(Debug, Clone, Copy)]
struct Idx(u32);

impl Idx {
    fn index(self, size: usize) -> usize {
        assert!(size > 0);
        ((size as u64 * u64::from(self.0)) >> 32) as usize
    }
}

/// One change to a file.
#[derive(Debug, Clone)]
enum Mutation {
    Flip { at: Idx, bit: u8 },
    Delete { at: Idx, len: usize },
    Insert { at: Idx, bytes: Vec<u8> },
    InsertToken { at: Idx, token: Idx },
    Truncate { at: Idx },
    DuplicateLine { line: Idx },
    DeleteLine { line: Idx },
    SwapLines { a: Idx, b: Idx },
    ReplaceNumber { which: Idx, with: Idx },
    ReplaceWord { at: Idx, with: Idx },
}

/// Numbers a user (or a broken program) might write instead of a sane one.
const EXTREMES: &[&str] = &[
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e400",
    "-0",
    "-0.0",
    "0",
    "0.0",
    "nan",
    "-nan",
    "NaN",
    "inf",
    "-inf",
    "+inf",
    "1e-308",
    "5e-324",
    "1e-400",
    "18446744073709551616",
    "18446744073709551615",
    "9223372036854775807",
    "-9223372036854775808",
    "4294967296",
    "2147483648",
    "-2147483649",
    "-1",
    "99999999999999999999999999",
    "0x7fffffff",
    "1_000",
    "1e6",
    "1e-12",
    "3",
    "2",
    "1",
];

/// Binary words (little-endian) to overwrite a binary file with.
fn extreme_words() -> Vec<Vec<u8>> {
    let mut w: Vec<Vec<u8>> =
        [u64::MAX, 0, 1 << 63, 1_000_000_000_000_000_000, 1 << 32].iter().map(|v| v.to_le_bytes().to_vec()).collect();
    for f in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0, 1e308, 5e-324, -1.0] {
        w.push(f.to_le_bytes().to_vec());
    }
    for i in [i32::MAX, i32::MIN, 0, -1, 2, 3, 15] {
        w.push(i.to_le_bytes().to_vec());
    }
    w
}

/// Pieces of scene files.
const SCENE_TOKENS: &[&str] = &[
    "=",
    "[",
    "]",
    "[[",
    "]]",
    "\"",
    "'",
    "{",
    "}",
    ",",
    "\n",
    "#",
    ".",
    "\"\"\"",
    "true",
    "\u{feff}",
    "\\u0000",
    "é",
    "[geometry]\n",
    "[gmsh]\nfile = \"mesh.msh\"\n",
    "[output]\nevery = 1\n",
    "[[geometry.flaw]]\ncenter = [0.05, 0.05]\nlength = 0.02\nangle = 0.0\n",
    "[[geometry.flaw]]\ncenter = [0.05, 0.15]\nlength = 0.02\nangle = 90.0\nwidth = 0.005\n",
    "[[boundary]]\nedge = \"left\"\nkind = \"fixed\"\n",
    "[[boundary]]\nedge = \"right\"\nkind = \"traction\"\npressure = 1e6\n",
    "[[boundary]]\nedge = \"right\"\nkind = \"velocity\"\nvx = 1.0\n",
    "initial_velocity = \"uniaxial\"\n",
    "dt = 1e-3\n",
    "unstable_dt = \"clamp\"\n",
    "element_size = 0.002\n",
    "width = 0.001\n",
    "min_angle = 30\n",
    "times_e = 1e4",
    "value = 1e-300",
];

/// Pieces of gmsh files.
const GMSH_TOKENS: &[&str] = &[
    "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n",
    "$Nodes\n",
    "$EndNodes\n",
    "$Elements\n",
    "$EndElements\n",
    "$PhysicalNames\n",
    "$EndPhysicalNames\n",
    "$Entities\n",
    "$EndEntities\n",
    "$Comments\nhello\n$EndComments\n",
    "$",
    "\"",
    " ",
    "\n",
    "\r\n",
    "-",
    "0",
    "0 ",
    "1 ",
    "1 2 3\n",
    "7 1 2 3\n",
    "2 1 2 1\n7 2 3 4\n",
    "1 1 1 1\n9 1 3\n",
    "1 9 \"flaw_x\"\n",
    "2 9 \"rock\"\n",
    "0 1 0 1\n9\n0.5 0.5 0\n",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    let index = || any::<u32>().prop_map(Idx);
    prop_oneof![
        2 => (index(), 0u8..8).prop_map(|(at, bit)| Mutation::Flip { at, bit }),
        1 => (index(), 1usize..48).prop_map(|(at, len)| Mutation::Delete { at, len }),
        1 => (index(), collection::vec(any::<u8>(), 1..12)).prop_map(|(at, bytes)| Mutation::Insert { at, bytes }),
        2 => (index(), index()).prop_map(|(at, token)| Mutation::InsertToken { at, token }),
        1 => index().prop_map(|at| Mutation::Truncate { at }),
        1 => index().prop_map(|line| Mutation::DuplicateLine { line }),
        1 => index().prop_map(|line| Mutation::DeleteLine { line }),
        1 => (index(), index()).prop_map(|(a, b)| Mutation::SwapLines { a, b }),
        4 => (index(), index()).prop_map(|(which, with)| Mutation::ReplaceNumber { which, with }),
        1 => (index(), index()).prop_map(|(at, with)| Mutation::ReplaceWord { at, with }),
    ]
}

/// The `[start, end)` of every line, its newline included.
fn lines(bytes: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, &b) in bytes.iter().enumerate() {
        if b == b'\n' {
            out.push((start, i + 1));
            start = i + 1;
        }
    }
    if start < bytes.len() {
        out.push((start, bytes.len()));
    }
    out
}

/// The `[start, end)` of every number written in text: a run of digits,
/// signs, dots and exponents that holds a digit and does not continue a word.
fn numbers(bytes: &[u8]) -> Vec<(usize, usize)> {
    let is_num = |b: u8| b.is_ascii_digit() || matches!(b, b'.' | b'e' | b'E' | b'+' | b'-');
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let word_before = i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_');
        if is_num(bytes[i]) && bytes[i] != b'e' && bytes[i] != b'E' && !word_before {
            let mut j = i;
            while j < bytes.len() && is_num(bytes[j]) {
                j += 1;
            }
            let word_after = j < bytes.len() && (bytes[j].is_ascii_alphanumeric() || bytes[j] == b'_');
            if !word_after && bytes[i..j].iter().any(u8::is_ascii_digit) {
                out.push((i, j));
            }
            i = j.max(i + 1);
        } else {
            i += 1;
        }
    }
    out
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation, tokens: &[&str], words: &[Vec<u8>]) {
    let n = bytes.len();
    match m {
        Mutation::Flip { at, bit } => {
            if n > 0 {
                bytes[at.index(n)] ^= 1 << bit;
            }
        }
        Mutation::Delete { at, len } => {
            if n > 0 {
                let i = at.index(n);
                bytes.drain(i..(i + len).min(n));
            }
        }
        Mutation::Insert { at, bytes: new } => {
            let i = at.index(n + 1);
            bytes.splice(i..i, new.iter().copied());
        }
        Mutation::InsertToken { at, token } => {
            let i = at.index(n + 1);
            bytes.splice(i..i, tokens[token.index(tokens.len())].bytes());
        }
        Mutation::Truncate { at } => bytes.truncate(at.index(n + 1)),
        Mutation::DuplicateLine { line } => {
            let ls = lines(bytes);
            if !ls.is_empty() {
                let (s, e) = ls[line.index(ls.len())];
                let copy = bytes[s..e].to_vec();
                bytes.splice(e..e, copy);
            }
        }
        Mutation::DeleteLine { line } => {
            let ls = lines(bytes);
            if !ls.is_empty() {
                let (s, e) = ls[line.index(ls.len())];
                bytes.drain(s..e);
            }
        }
        Mutation::SwapLines { a, b } => {
            let ls = lines(bytes);
            if ls.len() >= 2 {
                let (mut x, mut y) = (ls[a.index(ls.len())], ls[b.index(ls.len())]);
                if x.0 > y.0 {
                    std::mem::swap(&mut x, &mut y);
                }
                if x != y {
                    let (first, second) = (bytes[x.0..x.1].to_vec(), bytes[y.0..y.1].to_vec());
                    bytes.splice(y.0..y.1, first);
                    bytes.splice(x.0..x.1, second);
                }
            }
        }
        Mutation::ReplaceNumber { which, with } => {
            let ns = numbers(bytes);
            if !ns.is_empty() {
                let (s, e) = ns[which.index(ns.len())];
                bytes.splice(s..e, EXTREMES[with.index(EXTREMES.len())].bytes());
            }
        }
        Mutation::ReplaceWord { at, with } => {
            if n > 0 {
                let i = at.index(n);
                let w = &words[with.index(words.len())];
                let end = (i + w.len()).min(n);
                bytes[i..end].copy_from_slice(&w[..end - i]);
            }
        }
    }
}

/// A seed file and the mutations to apply to it.
fn input(seeds: usize) -> impl Strategy<Value = (usize, Vec<Mutation>)> {
    (0..seeds, collection::vec(mutation(), 1..=4))
}

fn cases(ci: u32) -> u32 {
    match std::env::var("FDEM_FUZZ_CASES") {
        Ok(v) => v.parse().unwrap_or_else(|_| panic!("FDEM_FUZZ_CASES must be a count, got `{v}`")),
        Err(_) => ci,
    }
}

fn config(cases: u32) -> Config {
    Config {
        cases,
        source_file: Some(file!()),
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("proptest-regressions"))),
        // The inputs are cheap and independent: no need to give up early on
        // rejections (there are none) or to shrink for ever.
        max_shrink_iters: 4096,
        rng_seed: crate::seed::rng_seed(),
        ..Config::default()
    }
}

/// Counts of outcomes, printed with `FDEM_FUZZ_REPORT=1`.
struct Tally {
    name: &'static str,
    counts: Mutex<Vec<(&'static str, u64)>>,
    slowest_ns: AtomicU64,
}

impl Tally {
    const fn new(name: &'static str) -> Tally {
        Tally { name, counts: Mutex::new(Vec::new()), slowest_ns: AtomicU64::new(0) }
    }

    fn count(&self, what: &'static str) {
        let mut c = self.counts.lock().unwrap();
        match c.iter_mut().find(|(w, _)| *w == what) {
            Some((_, n)) => *n += 1,
            None => c.push((what, 1)),
        }
    }

    fn time(&self, start: Instant) -> Result<(), TestCaseError> {
        let s = start.elapsed().as_secs_f64();
        self.slowest_ns.fetch_max((s * 1e9) as u64, Ordering::Relaxed);
        prop_assert!(s < SECONDS_PER_INPUT, "one input took {s:.2} s");
        Ok(())
    }

    fn report(&self, cases: u32, start: Instant) {
        if std::env::var_os("FDEM_FUZZ_REPORT").is_some() {
            let c = self.counts.lock().unwrap();
            let total: u64 = c.iter().map(|(_, n)| n).sum();
            eprintln!(
                "fuzz {}: {cases} cases, {total} inputs run (with shrinking and regressions) in {:.1} s, slowest input {:.1} ms",
                self.name,
                start.elapsed().as_secs_f64(),
                self.slowest_ns.load(Ordering::Relaxed) as f64 * 1e-6
            );
            for (what, n) in c.iter() {
                eprintln!("  {what}: {n}");
            }
        }
    }
}

fn mutate(seed: &[u8], mutations: &[Mutation], tokens: &[&str], words: &[Vec<u8>]) -> Vec<u8> {
    let mut bytes = seed.to_vec();
    for m in mutations {
        apply(&mut bytes, m, tokens, words);
    }
    bytes
}

/// The checks every scene error must pass.
fn check_scene_error(e: &SceneError) -> Result<(), TestCaseError> {
    let shown = e.to_string();
    prop_assert!(shown.starts_with(&format!("{ORIGIN}: ")), "the error does not name the file: {shown}");
    match e {
        SceneError::Parse { file, message } => {
            prop_assert_eq!(file, ORIGIN);
            prop_assert!(message.starts_with("TOML parse error at line "), "no line: {}", shown);
        }
        SceneError::Invalid { file, key, reason } => {
            prop_assert_eq!(file, ORIGIN);
            prop_assert!(!key.is_empty() && !reason.is_empty(), "{}", shown);
        }
        SceneError::Mesh { file, source } => {
            prop_assert_eq!(file, ORIGIN);
            if let MeshError::Read { file, reason } = source {
                prop_assert!(!file.as_os_str().is_empty() && !reason.is_empty(), "{}", shown);
            }
        }
        SceneError::Io { .. } => prop_assert!(false, "no file is read from text: {}", shown),
    }
    Ok(())
}

fn scene_folder() -> PathBuf {
    let dir = crate::scratch("fuzz-scene");
    std::fs::write(dir.join("mesh.msh"), SQUARE).unwrap();
    dir
}

static SCENE_TALLY: Tally = Tally::new("scene");

fn scene_case(text: &str, base: &Path) -> Result<(), TestCaseError> {
    let t = &SCENE_TALLY;
    let start = Instant::now();
    match Scene::from_toml(text, ORIGIN, base) {
        Err(e) => {
            t.count(match e {
                SceneError::Parse { .. } => "parse error",
                _ => "validation error",
            });
            check_scene_error(&e)?;
        }
        Ok(scene) => {
            let small = match &scene.mesh {
                MeshSource::Generated(s) => {
                    s.width * s.height / (3f64.sqrt() / 4.0 * s.element_size * s.element_size) <= MESH_AT_MOST
                }
                MeshSource::Gmsh(_) => true,
            };
            if small {
                match fdem::run::build(&scene) {
                    Ok((_, sim)) => {
                        t.count("valid, meshed and built");
                        let p = sim.params().step;
                        prop_assert!(
                            p.dt > 0.0 && p.dt.is_finite() && p.limit > 0.0 && p.limit.is_finite(),
                            "a scene that builds has the time step {:e} s (limit {:e} s)",
                            p.dt,
                            p.limit
                        );
                    }
                    Err(e) => {
                        t.count("valid, error when meshed or built");
                        check_scene_error(&e)?;
                    }
                }
            } else {
                t.count("valid, too large to mesh here");
            }
        }
    }
    t.time(start)
}

/// The scene parser, validation, meshing and setup never panic or hang on a
/// mutated scene file, and every error names the file and the line or key.
#[test]
fn fuzz_scene_files() {
    let n = cases(CI_CASES_SCENE);
    let seeds = [BASE, FEATURES, GMSH_SCENE];
    let base = scene_folder();
    let words = extreme_words();
    let start = Instant::now();
    TestRunner::new(config(n))
        .run(&input(seeds.len()), |(seed, mutations)| {
            let bytes = mutate(seeds[seed].as_bytes(), &mutations, SCENE_TOKENS, &words);
            scene_case(&String::from_utf8_lossy(&bytes), &base)
        })
        .unwrap_or_else(|e| panic!("{e}"));
    SCENE_TALLY.report(n, start);
}

static GMSH_TALLY: Tally = Tally::new("gmsh");

fn gmsh_case(bytes: &[u8], scene: &Scene) -> Result<(), TestCaseError> {
    let t = &GMSH_TALLY;
    let file = Path::new("fuzz.msh");
    let start = Instant::now();
    match gmsh::parse(bytes, file) {
        Err(MeshError::Read { file: f, reason }) => {
            t.count("read error");
            prop_assert_eq!(f.as_path(), file);
            prop_assert!(!reason.is_empty());
            // A panic inside `mshio` is caught and reported, but its message
            // still reaches stderr: each one is a case to refuse before.
            prop_assert!(!reason.contains("the MSH parser gave up"), "mshio panicked: {}", reason);
        }
        Err(other) => prop_assert!(false, "not a read error naming the file: {other:?}"),
        Ok(mesh) => {
            prop_assert!(mesh.check().is_ok(), "a mesh that was read fails its check: {:?}", mesh.check());
            match Simulation::new(scene, &mesh) {
                Ok(sim) => {
                    t.count("read and built");
                    let p = sim.params().step;
                    prop_assert!(
                        p.dt > 0.0 && p.dt.is_finite() && p.limit > 0.0 && p.limit.is_finite(),
                        "a mesh that builds has the time step {:e} s (limit {:e} s)",
                        p.dt,
                        p.limit
                    );
                }
                Err(e) => {
                    t.count("read, scene error when built");
                    check_scene_error(&e)?;
                }
            }
        }
    }
    t.time(start)
}

/// The gmsh reader never panics or hangs on a mutated mesh file, every error
/// names the file, and what it reads is a valid mesh a simulation can use.
#[test]
fn fuzz_gmsh_files() {
    let n = cases(CI_CASES_GMSH);
    let seeds: [&[u8]; 3] = [SQUARE.as_bytes(), SLIT.as_bytes(), SQUARE_BINARY];
    let dir = crate::scratch("fuzz-gmsh");
    std::fs::write(dir.join("mesh.msh"), SQUARE).unwrap();
    let scene = Scene::from_toml(GMSH_SCENE, ORIGIN, &dir).unwrap();
    let words = extreme_words();
    let start = Instant::now();
    TestRunner::new(config(n))
        .run(&input(seeds.len()), |(seed, mutations)| {
            gmsh_case(&mutate(seeds[seed], &mutations, GMSH_TOKENS, &words), &scene)
        })
        .unwrap_or_else(|e| panic!("{e}"));
    GMSH_TALLY.report(n, start);
}

#[test]
fn mutations_do_what_they_say() {
    let words = extreme_words();
    let idx = |i: u32| Idx(i * (u32::MAX / 1000));
    let m = |m: Mutation, s: &str| String::from_utf8(mutate(s.as_bytes(), &[m], SCENE_TOKENS, &words)).unwrap();
    assert_eq!(numbers(b"a = 1e-5\nb2 = [0.5, -3]\nx_1 = 2"), vec![(4, 8), (15, 18), (20, 22), (30, 31)]);
    assert_eq!(m(Mutation::ReplaceNumber { which: idx(0), with: idx(0) }, "a = 2.5"), "a = 1e308");
    assert_eq!(m(Mutation::DuplicateLine { line: idx(999) }, "a\nb\n"), "a\nb\nb\n");
    assert_eq!(m(Mutation::DeleteLine { line: idx(0) }, "a\nb\n"), "b\n");
    assert_eq!(m(Mutation::SwapLines { a: idx(999), b: idx(0) }, "a\nbb\n"), "bb\na\n");
    assert_eq!(m(Mutation::Truncate { at: idx(500) }, "abcd"), "ab");
    assert_eq!(m(Mutation::Delete { at: idx(0), len: 2 }, "abcd"), "cd");
    assert_eq!(m(Mutation::Flip { at: idx(0), bit: 0 }, "a"), "`");
}
