//! The sections, or parts of them, that the reader reads itself from the
//! file's bytes: the entry counts of `$Nodes` and `$Elements` (checked
//! before `mshio` parses them), `$PhysicalNames` (which `mshio` skips), and
//! the node tags of `$Nodes` (which `mshio` drops when they are contiguous).

use std::collections::HashMap;

use super::header::Header;
use super::limits::{MAX_ENTRIES, MAX_TRIANGLES};
use super::mshio_parser::Msh;
use super::scan::{Scan, find_section};

/// Refuse a `$Nodes` or `$Elements` section that announces no entries, on
/// which `mshio` computes `0 - 1` in unsigned arithmetic (a panic with
/// overflow checks, a wrong answer without), or more than [`MAX_ENTRIES`].
pub(super) fn precheck_counts(bytes: &[u8], header: Header) -> Result<(), String> {
    for (name, what) in [("$Nodes", "nodes"), ("$Elements", "elements")] {
        let Some(start) = find_section(bytes, name.as_bytes()) else { continue };
        let mut scan = Scan { bytes, pos: start, header };
        let _blocks = scan.size_t();
        let line = || bytes[..start].iter().filter(|&&b| b == b'\n').count() + 1;
        match scan.size_t() {
            Some(0) => {
                return Err(format!(
                    "the `{name}` section (line {}) announces 0 {what}: leave the section out, or give a mesh",
                    line()
                ));
            }
            Some(n) if n > MAX_ENTRIES => {
                return Err(format!(
                    "the `{name}` section (line {}) announces {n} {what}, more than the {MAX_ENTRIES} this reader \
                     takes (at most {MAX_TRIANGLES} triangles)",
                    line()
                ));
            }
            _ => {}
        }
    }
    Ok(())
}

/// The `$PhysicalNames` section (always ASCII, also in binary files; `mshio`
/// skips it): (dimension, physical tag) -> name.
pub(super) fn physical_names(bytes: &[u8]) -> Result<HashMap<(i32, i32), String>, String> {
    let mut names = HashMap::new();
    let Some(start) = find_section(bytes, b"$PhysicalNames") else {
        return Ok(names);
    };
    let end_tag = b"$EndPhysicalNames";
    let len = bytes[start..]
        .windows(end_tag.len())
        .position(|w| w == end_tag)
        .ok_or("the `$PhysicalNames` section has no `$EndPhysicalNames`")?;
    let text = String::from_utf8_lossy(&bytes[start..start + len]);
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let bad = |l: &str| format!("`$PhysicalNames`: malformed entry `{l}` (expected `dimension tag \"name\"`)");
    let count_line = lines.next().unwrap_or("");
    let count: usize = count_line.parse().map_err(|_| bad(count_line))?;
    let mut found = 0;
    for line in lines {
        let (dim, rest) = line.split_once(char::is_whitespace).ok_or_else(|| bad(line))?;
        let (tag, name) = rest.trim_start().split_once(char::is_whitespace).ok_or_else(|| bad(line))?;
        let name = name.trim();
        let (Ok(dim), Ok(tag)) = (dim.parse::<i32>(), tag.parse::<i32>()) else {
            return Err(bad(line));
        };
        let name = name.strip_prefix('"').and_then(|n| n.strip_suffix('"')).ok_or_else(|| bad(line))?;
        names.entry((dim, tag)).or_insert_with(|| name.to_string());
        found += 1;
    }
    if found != count {
        return Err(format!("`$PhysicalNames` announces {count} names but holds {found}"));
    }
    Ok(names)
}

/// Node tag -> coordinates.
///
/// `mshio` keeps the node tags only when they are sparse; when they form a
/// contiguous range it drops them, although they may still come in any
/// order. So the tags are read here again from the `$Nodes` section (whose
/// layout `mshio` has already checked) and paired with `mshio`'s
/// coordinates.
pub(super) fn node_table(bytes: &[u8], header: Header, msh: &Msh) -> Result<HashMap<u64, [f64; 3]>, String> {
    let Some(nodes) = &msh.data.nodes else {
        return Ok(HashMap::new());
    };
    let garbled = || "cannot read the node tags of the `$Nodes` section".to_string();
    let start = find_section(bytes, b"$Nodes").ok_or_else(garbled)?;
    let mut scan = Scan { bytes, pos: start, header };
    let n_blocks = scan.size_t().ok_or_else(garbled)?;
    for _ in 0..3 {
        scan.size_t().ok_or_else(garbled)?;
    }
    if n_blocks != nodes.node_blocks.len() as u64 {
        return Err(garbled());
    }
    let mut table = HashMap::new();
    for block in &nodes.node_blocks {
        for _ in 0..3 {
            scan.int().ok_or_else(garbled)?;
        }
        let n = scan.size_t().ok_or_else(garbled)?;
        if n != block.nodes.len() as u64 {
            return Err(garbled());
        }
        let mut tags = Vec::with_capacity(block.nodes.len());
        for _ in 0..n {
            tags.push(scan.size_t().ok_or_else(garbled)?);
        }
        scan.skip_floats(3 * block.nodes.len()).ok_or_else(garbled)?;
        for (tag, node) in tags.into_iter().zip(&block.nodes) {
            if table.insert(tag, [node.x, node.y, node.z]).is_some() {
                return Err(format!("node tag {tag} appears twice in the `$Nodes` section"));
            }
        }
    }
    Ok(table)
}
