//! `fdem plot`: a run's figures from its output folder.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use fdem::model::SpringState;
use fdem::output::vtu::{Array, read_arrays};
use fdem::plot::{self as draw, CrackMesh, LoadLabels};

fn read(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))
}

/// The named array of a frame.
fn array<'a>(arrays: &'a [Array], name: &str, path: &Path) -> Result<&'a [f64]> {
    arrays
        .iter()
        .find(|a| a.name == name)
        .map(|a| a.values.as_slice())
        .ok_or_else(|| anyhow!("{}: no `{name}` array", path.display()))
}

/// The last frame of `prefix` (`elements`, `interfaces`): its path and step.
fn last_frame(dir: &Path, prefix: &str) -> Result<(PathBuf, u64)> {
    let mut best = None;
    for e in std::fs::read_dir(dir).with_context(|| format!("cannot read the folder {}", dir.display()))? {
        let name = e?.file_name().to_string_lossy().into_owned();
        let step = name
            .strip_prefix(prefix)
            .and_then(|r| r.strip_prefix('_'))
            .and_then(|r| r.strip_suffix(".vtu"))
            .and_then(|r| r.parse::<u64>().ok());
        if let Some(s) = step
            && best.as_ref().is_none_or(|(b, _)| s > *b)
        {
            best = Some((s, name));
        }
    }
    let (step, name) = best
        .ok_or_else(|| anyhow!("no {prefix}_NNNNNN.vtu frame in {} (is it a run's output folder?)", dir.display()))?;
    Ok((dir.join(name), step))
}

/// `history.csv`: its header and rows (comment lines skipped).
fn history(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let text = String::from_utf8(read(path)?).with_context(|| format!("{} is not text", path.display()))?;
    let mut lines = text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let header: Vec<String> =
        lines.next().ok_or_else(|| anyhow!("{} is empty", path.display()))?.split(',').map(String::from).collect();
    let rows = lines
        .filter_map(|l| l.split(',').map(|v| v.trim().parse::<f64>().ok()).collect::<Option<Vec<f64>>>())
        .filter(|r| r.len() == header.len())
        .collect();
    Ok((header, rows))
}

/// A break of `breaks.csv`: step, interface, end, tensile?, platen load.
type BreakRow = (u64, usize, usize, bool, f64);

fn breaks(path: &Path) -> Result<Vec<BreakRow>> {
    let text = String::from_utf8(read(path)?).with_context(|| format!("{} is not text", path.display()))?;
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate().skip(1) {
        if line.trim().is_empty() || line.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        let bad = || anyhow!("{} line {}: not a break row: {line}", path.display(), k + 1);
        if f.len() < 10 {
            return Err(bad());
        }
        if f[4] == "damage_onset" {
            // A softening spring's onset, not a break.
            continue;
        }
        out.push((
            f[0].parse().map_err(|_| bad())?,
            f[2].parse().map_err(|_| bad())?,
            f[3].parse().map_err(|_| bad())?,
            f[4] == "tension",
            f[9].parse().map_err(|_| bad())?,
        ));
    }
    Ok(out)
}

/// The platen's edge group and the sign turning its travel and load
/// positive (the first velocity boundary of the scene in summary.json).
fn platen(summary: &serde_json::Value) -> Option<(String, f64)> {
    summary["scene"]["boundaries"].as_array()?.iter().find_map(|b| {
        let v = b["kind"].get("Velocity")?;
        let vy = v.get(1).and_then(|x| x.as_f64()).unwrap_or(0.0);
        Some((b["edge"].as_str()?.to_string(), if vy < 0.0 { -1.0 } else { 1.0 }))
    })
}

/// The edge group of `history.csv` (columns `G_uy`, `G_fy`) whose last
/// y displacement is the largest in size, with that displacement's sign
/// (turning its travel positive), if one has moved at all.
fn moved_furthest(header: &[String], rows: &[Vec<f64>]) -> Option<(String, f64)> {
    let last = rows.last()?;
    let moved = header.iter().zip(last).filter_map(|(h, &uy)| {
        let g = h.strip_suffix("_uy")?;
        (uy != 0.0 && header.iter().any(|x| *x == format!("{g}_fy"))).then(|| (g.to_string(), uy))
    });
    let (g, uy) = moved.max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))?;
    Some((g, uy.signum()))
}

pub fn plot(dir: &Path, steps: Option<&str>) -> Result<()> {
    if !dir.is_dir() {
        bail!("{} is not a folder", dir.display());
    }
    let history_path = dir.join("history.csv");
    if !history_path.is_file() {
        bail!("no history.csv in {} (is it a run's output folder?)", dir.display());
    }
    let breaks_path = dir.join("breaks.csv");
    if !breaks_path.is_file() {
        bail!("no breaks.csv in {} (is it a run's output folder?)", dir.display());
    }
    let (epath, estep) = last_frame(dir, "elements")?;
    let (ipath, _) = last_frame(dir, "interfaces")?;
    let (header, rows) = history(&history_path)?;
    let breaks = breaks(&breaks_path)?;
    let summary_path = dir.join("summary.json");
    let summary: Option<serde_json::Value> = if summary_path.is_file() {
        Some(
            serde_json::from_slice(&read(&summary_path)?)
                .with_context(|| format!("{} is not JSON", summary_path.display()))?,
        )
    } else {
        None
    };
    let crack_steps: Vec<u64> = match steps {
        Some(s) => s
            .split(',')
            .map(|v| v.trim().parse::<u64>().with_context(|| format!("--steps: `{v}` is not a step")))
            .collect::<Result<_>>()?,
        None => {
            let mut v: Vec<u64> = (1..=4).map(|k| estep * k / 4).collect();
            v.dedup();
            v
        }
    };
    if crack_steps.is_empty() {
        bail!("--steps: no steps given");
    }
    draw::register_font().map_err(|e| anyhow!(e))?;
    let figures = dir.join("figures");
    std::fs::create_dir_all(&figures).with_context(|| format!("cannot create {}", figures.display()))?;
    let fig = |e: String, p: &Path| anyhow!("{}: {e}", p.display());

    // The meshes of the last frames.
    let ebytes = read(&epath)?;
    let earr = read_arrays(&ebytes).map_err(|e| anyhow!("{}: {e}", epath.display()))?;
    let pts = array(&earr, "Points", &epath)?;
    let disp = array(&earr, "displacement", &epath)?;
    if pts.len() % 9 != 0 || disp.len() != pts.len() {
        bail!("{}: the points are not three per triangle", epath.display());
    }
    let cur: Vec<[f64; 2]> = pts.chunks_exact(3).map(|p| [p[0], p[1]]).collect();
    let u: Vec<[f64; 2]> = disp.chunks_exact(3).map(|p| [p[0], p[1]]).collect();
    let ibytes = read(&ipath)?;
    let iarr = read_arrays(&ibytes).map_err(|e| anyhow!("{}: {e}", ipath.display()))?;
    let ipts = array(&iarr, "Points", &ipath)?;
    let flaw: Vec<bool> = array(&iarr, "flaw", &ipath)?.iter().map(|&f| f >= 0.0).collect();
    let segments: Vec<[[f64; 2]; 2]> = ipts.chunks_exact(6).map(|p| [[p[0], p[1]], [p[3], p[4]]]).collect();
    if segments.len() != flaw.len() {
        bail!("{}: {} segments but {} flaw flags", ipath.display(), segments.len(), flaw.len());
    }

    // 1. The crack pattern at the chosen steps, on the last frame's mesh.
    let triangles: Vec<[[f64; 2]; 3]> = cur.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
    let bounds = draw::bounds(cur.iter().copied());
    let mesh = CrackMesh { bounds, triangles, interfaces: segments, flaw: flaw.clone() };
    let panel = draw::panel_size(bounds, 600);
    let states: Vec<Vec<[SpringState; 2]>> = crack_steps
        .iter()
        .map(|&s| {
            let mut st: Vec<[SpringState; 2]> =
                flaw.iter().map(|&f| if f { [SpringState::Flaw; 2] } else { [SpringState::Intact; 2] }).collect();
            for b in breaks.iter().filter(|b| b.0 <= s) {
                if let Some(x) = st.get_mut(b.1).and_then(|x| x.get_mut(b.2)) {
                    *x = if b.3 { SpringState::Tension } else { SpringState::Shear };
                }
            }
            st
        })
        .collect();
    let frames: Vec<(u64, &[[SpringState; 2]])> =
        crack_steps.iter().zip(&states).map(|(&s, st)| (s, st.as_slice())).collect();
    let p = figures.join("cracks.png");
    draw::crack_figure(&p, &mesh, panel, &frames).map_err(|e| fig(e, &p))?;
    println!("{} ({} x {})", p.display(), panel.0 * frames.len() as u32, panel.1);

    // 2. The platen load against its travel, or a load against time.
    let col = |name: &str| header.iter().position(|h| h == name);
    // A running run has no summary.json yet: its platen is the loaded group
    // that has moved furthest in y.
    let platen = match &summary {
        Some(s) => platen(s),
        None => moved_furthest(&header, &rows),
    };
    let (labels, curve, marks) =
        match platen.as_ref().and_then(|(g, k)| Some((g, *k, col(&format!("{g}_fy"))?, col(&format!("{g}_uy"))?))) {
            Some((g, k, fy, uy)) => {
                let curve: Vec<(f64, f64)> = rows.iter().map(|r| (k * r[uy] * 1e6, k * r[fy])).collect();
                let step = col("step").ok_or_else(|| anyhow!("{}: no step column", history_path.display()))?;
                let travel = |s: u64| {
                    let i = rows.partition_point(|r| r[step] <= s as f64);
                    match (i.checked_sub(1).map(|j| &rows[j]), rows.get(i)) {
                        (Some(a), Some(b)) => {
                            let f = (s as f64 - a[step]) / (b[step] - a[step]).max(1.0);
                            k * (a[uy] + (b[uy] - a[uy]) * f) * 1e6
                        }
                        (Some(a), None) => k * a[uy] * 1e6,
                        (None, _) => 0.0,
                    }
                };
                let marks: Vec<(bool, f64, f64)> = breaks.iter().map(|b| (b.3, travel(b.0), k * b.4)).collect();
                let labels = LoadLabels {
                    caption: format!("platen ({g}) load against its travel"),
                    x: format!("platen travel ({}{g}_uy), um", if k < 0.0 { "-" } else { "" }),
                    y: format!("platen load ({}{g}_fy), N", if k < 0.0 { "-" } else { "" }),
                    curve: "platen load".into(),
                };
                (labels, curve, marks)
            }
            None => {
                let t = col("time").ok_or_else(|| anyhow!("{}: no time column", history_path.display()))?;
                let fy = header.iter().position(|h| h.ends_with("_fy"));
                let name = fy.map_or("no loaded group".to_string(), |c| header[c].clone());
                let curve: Vec<(f64, f64)> = match fy {
                    Some(c) => rows.iter().map(|r| (r[t], r[c])).collect(),
                    None => Vec::new(),
                };
                let labels = LoadLabels {
                    caption: format!("{name} against time (no platen)"),
                    x: "time, s".into(),
                    y: format!("{name}, N"),
                    curve: name.clone(),
                };
                (labels, curve, Vec::new())
            }
        };
    let p = figures.join("load.png");
    draw::load_figure(&p, (900, 520), &labels, &curve, &marks).map_err(|e| fig(e, &p))?;
    println!("{} (900 x 520)", p.display());

    // 3. Cumulative breaks against step.
    let last = rows.last().and_then(|r| col("step").map(|c| r[c] as u64)).unwrap_or(estep).max(estep);
    let mut sorted: Vec<(u64, bool)> = breaks.iter().map(|b| (b.0, b.3)).collect();
    sorted.sort_by_key(|b| b.0);
    let mut counts = vec![(0u64, 0usize, 0usize)];
    for (s, tension) in sorted {
        let &(_, t, sh) = counts.last().expect("one row");
        counts.push((s, t + tension as usize, sh + !tension as usize));
    }
    let &(_, t, sh) = counts.last().expect("one row");
    counts.push((last, t, sh));
    let p = figures.join("breaks.png");
    draw::breaks_figure(&p, (900, 480), "cumulative spring breaks", &counts, last, &[]).map_err(|e| fig(e, &p))?;
    println!("{} (900 x 480)", p.display());

    // 4. The displacement magnitude at the last frame, per element, on
    // the reference mesh.
    let reference: Vec<[[f64; 2]; 3]> = cur
        .chunks_exact(3)
        .zip(u.chunks_exact(3))
        .map(|(x, d)| std::array::from_fn(|k| [x[k][0] - d[k][0], x[k][1] - d[k][1]]))
        .collect();
    let magnitude: Vec<f64> =
        u.chunks_exact(3).map(|d| d.iter().map(|v| v[0].hypot(v[1])).sum::<f64>() / 3.0).collect();
    let rb = draw::bounds(reference.iter().flatten().copied());
    let dpanel = draw::panel_size(rb, 600);
    let p = figures.join("displacement.png");
    draw::displacement_figure(&p, dpanel, &format!("step {estep}: |u|"), rb, &reference, &magnitude)
        .map_err(|e| fig(e, &p))?;
    println!("{} ({} x {})", p.display(), dpanel.0, dpanel.1);
    Ok(())
}
