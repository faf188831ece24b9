//! The sections parsed by the `mshio` crate (`$MeshFormat`, `$Entities`,
//! `$Nodes`, `$Elements`): running it, and its errors (and panics) as short
//! messages that say where the file went wrong.

use std::panic;

use mshio::{ElementType, MshFile};

use super::header::Header;

pub(super) type Msh = MshFile<u64, i32, f64>;

/// Run `mshio`, turning its errors, and any panic in it, into a message.
pub(super) fn parse_with_mshio(bytes: &[u8], header: Header) -> Result<Msh, String> {
    let run = || mshio::parse_msh_bytes(bytes).map_err(|e| describe_mshio_error(&e, bytes, header));
    match panic::catch_unwind(run) {
        Ok(result) => result,
        Err(payload) => {
            let why = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown reason".into());
            Err(format!("malformed MSH file (the MSH parser gave up: {why})"))
        }
    }
}

/// A short form of an `mshio` error: what went wrong, in which section, and
/// where (line for ASCII files, byte offset for binary ones). `mshio`'s own
/// `Display` appends a hex dump of the whole rest of the file.
fn describe_mshio_error(e: &mshio::MshParserError<&[u8]>, bytes: &[u8], header: Header) -> String {
    let trace = e.filtered_backtrace();
    // The innermost entry says what failed; without one (only low-level
    // parser errors, e.g. a missing `$End...` line) the location still helps.
    let at = trace.first().map(|(at, _)| *at).or_else(|| e.backtrace.first().map(|(at, _)| *at));
    let offset = at.map(|at| (at.as_ptr() as usize).wrapping_sub(bytes.as_ptr() as usize));
    let at_end = offset == Some(bytes.len());
    let what = match trace.first() {
        Some((_, kind)) => match kind.context() {
            Some(ctx) => format!("cannot read the {ctx}"),
            None => kind.to_string(),
        },
        None if at_end => "unexpected end of file".to_string(),
        None => "unexpected content (a missing or misplaced `$End...` line?)".to_string(),
    };
    let within: Vec<String> = trace.iter().skip(1).rev().map(|(_, k)| k.to_string()).collect();
    let within = if within.is_empty() { String::new() } else { format!(" (in {})", within.join(" > ")) };
    let place = match offset.and_then(|o| bytes.get(..o)) {
        Some(before) if before.len() == bytes.len() => " at its end".to_string(),
        Some(before) if !header.binary => {
            format!(" at line {}", before.iter().filter(|&&b| b == b'\n').count() + 1)
        }
        Some(before) => format!(" at byte {}", before.len()),
        None => String::new(),
    };
    // No `$` after the error: not even the `$End...` line of the section.
    let no_end = offset.and_then(|o| bytes.get(o..)).is_some_and(|rest| !rest.contains(&b'$'));
    let truncated = if at_end || no_end { " (is the file truncated?)" } else { "" };
    format!("malformed MSH file{place}{within}: {what}{truncated}")
}

/// The gmsh element type as "number (name)".
pub(super) fn type_name(t: ElementType) -> String {
    format!("{} ({t:?})", t as i32)
}
