//! The `$MeshFormat` header, read by the reader itself before `mshio` sees
//! the file: the version, and the encoding (ASCII or binary, the size of
//! `size_t`, the byte order) in which the other sections are then scanned.

/// What the `$MeshFormat` header says about the encoding of the file.
#[derive(Debug, Clone, Copy)]
pub(super) struct Header {
    pub(super) binary: bool,
    /// Size of `size_t` in bytes (binary files only).
    pub(super) size_t: usize,
    pub(super) little_endian: bool,
}

/// Read the `$MeshFormat` header ourselves: to name an unsupported version,
/// and to refuse the header values on which `mshio` would panic.
pub(super) fn sniff_header(bytes: &[u8]) -> Result<Header, String> {
    let not_msh = || "not a gmsh MSH file: it does not start with `$MeshFormat`".to_string();
    let rest = bytes.strip_prefix(b"$MeshFormat").ok_or_else(not_msh)?;
    let rest = rest.strip_prefix(b"\r\n").or_else(|| rest.strip_prefix(b"\n")).ok_or_else(not_msh)?;
    let end = rest.iter().position(|&b| b == b'\n').ok_or("truncated `$MeshFormat` header")?;
    let line = std::str::from_utf8(&rest[..end]).map_err(|_| "malformed `$MeshFormat` header (not text)")?;
    let mut tokens = line.split_whitespace();
    let version = tokens.next().ok_or("malformed `$MeshFormat` header: no version")?;
    if version.parse::<f64>().ok() != Some(4.1) {
        return Err(format!(
            "gmsh MSH format version {version} is not supported: only version 4.1 is read (save the mesh as \
             `Version 4.1` in gmsh, or mesh with `-format msh41`)"
        ));
    }
    let binary = match tokens.next() {
        Some("0") => false,
        Some("1") => true,
        other => {
            return Err(format!(
                "malformed `$MeshFormat` header: file type `{}` (expected 0 for ASCII or 1 for binary)",
                other.unwrap_or("")
            ));
        }
    };
    let size_t = tokens.next().and_then(|t| t.parse::<usize>().ok());
    // (`mshio` panics on an ASCII data size beyond `i32`.)
    let size_t = match size_t {
        Some(s) if (!binary && s <= 255) || [1, 2, 4, 8, 16].contains(&s) => s,
        _ => return Err(format!("malformed `$MeshFormat` header `{}`: bad data size", line.trim())),
    };
    let mut little_endian = true;
    if binary {
        let one = rest.get(end + 1..end + 5).ok_or("truncated binary `$MeshFormat` header")?;
        let one: [u8; 4] = [one[0], one[1], one[2], one[3]];
        if i32::from_le_bytes(one) == 1 {
            little_endian = true;
        } else if i32::from_be_bytes(one) == 1 {
            little_endian = false;
        } else {
            return Err("malformed binary `$MeshFormat` header: no endianness mark".into());
        }
    }
    Ok(Header { binary, size_t, little_endian })
}
