//! The study programs' results beside the report: `mesh-study` writes
//! `mesh-sensitivity`, `mesh-sample` and `mesh-fine` (`.json`, `.md` and
//! `figures/NAME-wings.png`), `rate-study` writes `rate-sensitivity`
//! (`.json`, `.md`, `figures/rate-sensitivity.png`), `fracture-study`
//! writes `fracture-CASE` (`.json`, `.md`, `figures/fracture-CASE.png`),
//! beside the page or, for a variant of a study, in a folder of its own
//! (`--out`: `fracture-griffith-window/`, `fracture-griffith-half/`).
//! The report does not rerun them (they take 4 minutes to over an hour
//! each); it shows the results it finds, their tables built from the
//! `.json` files.
//!
//! A report written elsewhere than `reports/` copies the committed
//! results it finds there beside its page, so that the page's links and
//! figures resolve wherever it is opened.

use std::path::{Path, PathBuf};

use serde_json::Value;

use super::ReportError;

/// What a study measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `mesh-study`: runs per mesh (`cases`), ranges per size (`ranges`).
    Mesh,
    /// `rate-study`: runs per platen speed (`speeds`).
    Rate,
    /// `fracture-study`: runs per crack length, law and mesh level
    /// (`runs`), their trends (`trends`).
    Fracture,
}

/// One study the page knows of.
#[derive(Debug, Clone, Copy)]
pub struct Known {
    /// Its name on the page (the heading's id).
    pub name: &'static str,
    /// The folder of its files, relative to the page's (`""`: beside the
    /// page), and their stem.
    pub dir: &'static str,
    pub stem: &'static str,
    pub kind: Kind,
    /// What it asks.
    pub title: &'static str,
    /// The command that writes it.
    pub command: &'static str,
}

/// Every study, in the page's order.
pub const KNOWN: [Known; 14] = [
    Known {
        name: "mesh-sensitivity",
        dir: "",
        stem: "mesh-sensitivity",
        kind: Kind::Mesh,
        title: "The mesh sensitivity of the single-flaw case (three meshes at each of four element sizes)",
        command: "cargo run --release -p fdem-verification --bin mesh-study",
    },
    Known {
        name: "mesh-sample",
        dir: "",
        stem: "mesh-sample",
        kind: Kind::Mesh,
        title: "How often one mesh of the scene's size (nine meshes of about 10,000 elements) puts a wing angle \
                outside its band",
        command: "cargo run --release -p fdem-verification --bin mesh-study -- --sizes 0.00245,0.0026,0.00275 \
                  --name mesh-sample",
    },
    Known {
        name: "mesh-fine",
        dir: "",
        stem: "mesh-fine",
        kind: Kind::Mesh,
        title: "Whether finer meshes (1.7 and 1.4 mm, 24,000 to 38,000 elements) narrow the wing angles' scatter",
        command: "cargo run --release -p fdem-verification --bin mesh-study -- --sizes 0.0017,0.0014 --name mesh-fine",
    },
    Known {
        name: "mesh-softening",
        dir: "",
        stem: "mesh-softening",
        kind: Kind::Mesh,
        title: "The four sizes under the softening interface law (G_I = 1.5e-4, G_II = 3.75e-3 J/m^2: both \
                characteristic lengths about 7.5 mm, twice the coarsest element)",
        command: "cargo run --release -p fdem-verification --bin mesh-study -- --sizes 0.004,0.0032,0.0026,0.0021 \
                  --name mesh-softening --softening 1.5e-4,3.75e-3",
    },
    Known {
        name: "mesh-softening-fine",
        dir: "",
        stem: "mesh-softening-fine",
        kind: Kind::Mesh,
        title: "The 1.7 mm size under the softening interface law",
        command: "cargo run --release -p fdem-verification --bin mesh-study -- --sizes 0.0017 \
                  --name mesh-softening-fine --softening 1.5e-4,3.75e-3 --max-steps 420000",
    },
    Known {
        name: "mesh-softening-finest",
        dir: "",
        stem: "mesh-softening-finest",
        kind: Kind::Mesh,
        title: "The 1.4 mm size under the softening interface law",
        command: "cargo run --release -p fdem-verification --bin mesh-study -- --sizes 0.0014 \
                  --name mesh-softening-finest --softening 1.5e-4,3.75e-3 --max-steps 420000",
    },
    Known {
        name: "mesh-softening-fine-more",
        dir: "",
        stem: "mesh-softening-fine-more",
        kind: Kind::Mesh,
        title: "Four more meshes of the 1.7 mm size under the softening interface law",
        command: "cargo run --release -p fdem-verification --bin mesh-study -- --sizes 0.0017 \
                  --factors 0.97,0.99,1.01,1.03 --name mesh-softening-fine-more --softening 1.5e-4,3.75e-3 \
                  --max-steps 420000",
    },
    Known {
        name: "mesh-softening-finest-more",
        dir: "",
        stem: "mesh-softening-finest-more",
        kind: Kind::Mesh,
        title: "Four more meshes of the 1.4 mm size under the softening interface law",
        command: "cargo run --release -p fdem-verification --bin mesh-study -- --sizes 0.0014 \
                  --factors 0.97,0.99,1.01,1.03 --name mesh-softening-finest-more --softening 1.5e-4,3.75e-3 \
                  --max-steps 420000",
    },
    Known {
        name: "rate-sensitivity",
        dir: "",
        stem: "rate-sensitivity",
        kind: Kind::Rate,
        title: "What the platen speed does to the single-flaw case past wing onset (the load against travel, the \
                peak, the wing angles)",
        command: "cargo run --release -p fdem-verification --bin rate-study",
    },
    Known {
        name: "rate-nodal",
        dir: "",
        stem: "rate-nodal",
        kind: Kind::Rate,
        title: "The single-flaw case with nodal masses at 4, 2 and 1 times the paper's platen speed (whether a \
                better-conditioned relaxation allows a faster loading)",
        command: "cargo run --release -p fdem-verification --bin rate-study -- --nodal --speeds 4,2,1",
    },
    Known {
        name: "fracture-griffith",
        dir: "",
        stem: "fracture-griffith",
        kind: Kind::Fracture,
        title: "Mode I growth against Griffith: a central crack in a plate under tension, two crack lengths, three \
                mesh levels, both laws",
        command: "cargo run --release -p fdem-verification --bin fracture-study -- griffith",
    },
    Known {
        name: "fracture-griffith-window",
        dir: "fracture-griffith-window",
        stem: "fracture-griffith",
        kind: Kind::Fracture,
        title: "The Griffith plate under the softening law with a sixteenth of the damping window (15.25 us), on \
                four mesh levels down to 0.1 mm",
        command: "cargo run --release -p fdem-verification --bin fracture-study -- griffith --window 1.525e-5 \
                  --laws softening --levels 0.0008,0.0004,0.0002,0.0001 --out reports/fracture-griffith-window",
    },
    Known {
        name: "fracture-griffith-half",
        dir: "fracture-griffith-half",
        stem: "fracture-griffith",
        kind: Kind::Fracture,
        title: "The same at half the platen speed: the error against the continuum cohesive crack falls at every \
                refinement",
        command: "cargo run --release -p fdem-verification --bin fracture-study -- griffith --window 1.525e-5 \
                  --laws softening --levels 0.0008,0.0004,0.0002,0.0001 --speed 0.5 --out \
                  reports/fracture-griffith-half",
    },
    Known {
        name: "fracture-beam",
        dir: "",
        stem: "fracture-beam",
        kind: Kind::Fracture,
        title: "A notched concrete beam in three-point bending against an experiment: the peak load and the load \
                against crack-mouth opening on every mesh level, both laws",
        command: "cargo run --release -p fdem-verification --bin fracture-study -- beam",
    },
];

impl Known {
    /// The study program's figure, in `figures/` of its folder.
    pub fn figure(&self) -> String {
        match self.kind {
            Kind::Mesh => format!("{}-wings.png", self.stem),
            Kind::Rate | Kind::Fracture => format!("{}.png", self.stem),
        }
    }

    /// `file` in the study's folder, relative to the page's, as a link.
    fn at(&self, file: &str) -> String {
        if self.dir.is_empty() { file.to_string() } else { format!("{}/{file}", self.dir) }
    }

    /// Its `.json` file, relative to the page's folder.
    pub fn json_path(&self) -> String {
        self.at(&format!("{}.json", self.stem))
    }

    /// Its `.md` file, relative to the page's folder.
    pub fn md_path(&self) -> String {
        self.at(&format!("{}.md", self.stem))
    }

    /// Its figure, relative to the page's folder.
    pub fn figure_path(&self) -> String {
        self.at(&format!("figures/{}", self.figure()))
    }

    /// Its files, relative to the report's folder.
    fn files(&self) -> [PathBuf; 3] {
        [self.json_path(), self.md_path(), self.figure_path()].map(PathBuf::from)
    }
}

/// A study found beside the page.
#[derive(Debug, Clone)]
pub struct Study {
    pub known: Known,
    /// Its `.json` file.
    pub json: Value,
    /// Whether its `.md` file and its figure are there too.
    pub markdown: bool,
    pub figure: bool,
}

/// The studies found, and the report's own figure of the mesh studies.
#[derive(Debug, Clone, Default)]
pub struct Studies {
    pub list: Vec<Study>,
    /// Wing-onset load, peak load and initiation angles against element
    /// size over every mesh study, in `figures/` (drawn by
    /// [`super::plots::study_figure`]).
    pub figure: Option<String>,
}

/// The name of the report's own figure of the mesh studies.
pub const FIGURE: &str = "studies-mesh.png";

/// The studies whose `.json` is in `dir` (one that does not parse is left
/// out), and the mesh studies' figure if it is in `dir/figures`.
pub fn read(dir: &Path) -> Studies {
    let list = KNOWN
        .iter()
        .filter_map(|k| {
            let [json, md, figure] = k.files();
            let text = std::fs::read_to_string(dir.join(json)).ok()?;
            let json: Value = serde_json::from_str(&text).ok()?;
            Some(Study { known: *k, json, markdown: dir.join(md).is_file(), figure: dir.join(figure).is_file() })
        })
        .collect();
    let figure = dir.join("figures").join(FIGURE).is_file().then(|| FIGURE.to_string());
    Studies { list, figure }
}

/// Copy into `out` the files of each study that `from` has and `out` has
/// not (nothing when they are the same folder); returns how many files.
pub fn copy_missing(from: &Path, out: &Path) -> Result<usize, ReportError> {
    let same = match (from.canonicalize(), out.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same {
        return Ok(0);
    }
    let mut copied = 0;
    for k in &KNOWN {
        if out.join(k.json_path()).is_file() {
            continue;
        }
        for f in k.files() {
            let (src, dst) = (from.join(&f), out.join(&f));
            if src.is_file() {
                if let Some(d) = dst.parent() {
                    std::fs::create_dir_all(d).map_err(|e| ReportError::io(d, e))?;
                }
                std::fs::copy(&src, &dst).map_err(|e| ReportError::io(&dst, e))?;
                copied += 1;
            }
        }
    }
    Ok(copied)
}

/// The runs of a mesh study grouped by nominal size, in the order the
/// study ran them (the order of its `ranges` before `all`).
pub fn mesh_groups(json: &Value) -> Vec<(f64, Vec<&Value>)> {
    let mut groups: Vec<(f64, Vec<&Value>)> = Vec::new();
    for c in json.get("cases").and_then(Value::as_array).into_iter().flatten() {
        let n = c.get("nominal_size").and_then(Value::as_f64).unwrap_or(f64::NAN);
        match groups.iter_mut().find(|g| g.0 == n) {
            Some(g) => g.1.push(c),
            None => groups.push((n, vec![c])),
        }
    }
    groups
}
