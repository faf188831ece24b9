//! Scanning the file's own bytes: where a section starts, and a cursor over
//! the numbers of a section in the file's encoding (ASCII tokens, or binary
//! integers of the header's size and byte order).

use super::header::Header;

/// Where the content of section `$name` starts: after the first line that
/// holds `$name` alone (after white space, as `mshio` accepts it).
pub(super) fn find_section(bytes: &[u8], name: &[u8]) -> Option<usize> {
    let mut from = 0;
    while let Some(i) = bytes.get(from..)?.iter().position(|&b| b == b'$') {
        let i = from + i;
        if (i == 0 || bytes[i - 1].is_ascii_whitespace()) && bytes[i..].starts_with(name) {
            let after = &bytes[i + name.len()..];
            if after.starts_with(b"\n") {
                return Some(i + name.len() + 1);
            }
            if after.starts_with(b"\r\n") {
                return Some(i + name.len() + 2);
            }
        }
        from = i + 1;
    }
    None
}

/// A cursor over numbers of an MSH section, in the file's encoding.
pub(super) struct Scan<'a> {
    pub(super) bytes: &'a [u8],
    pub(super) pos: usize,
    pub(super) header: Header,
}

impl Scan<'_> {
    fn token(&mut self) -> Option<&[u8]> {
        let rest = self.bytes.get(self.pos..)?;
        let skip = rest.iter().position(|b| !b.is_ascii_whitespace())?;
        let len = rest[skip..].iter().position(|b| b.is_ascii_whitespace()).unwrap_or(rest.len() - skip);
        self.pos += skip + len;
        Some(&rest[skip..skip + len])
    }

    fn take(&mut self, n: usize) -> Option<&[u8]> {
        let s = self.bytes.get(self.pos..self.pos.checked_add(n)?)?;
        self.pos += n;
        Some(s)
    }

    fn binary_uint(&mut self, n: usize) -> Option<u128> {
        let little = self.header.little_endian;
        let s = self.take(n)?;
        let fold = |acc: u128, &b: &u8| (acc << 8) | u128::from(b);
        Some(if little { s.iter().rev().fold(0, fold) } else { s.iter().fold(0, fold) })
    }

    pub(super) fn size_t(&mut self) -> Option<u64> {
        if self.header.binary {
            u64::try_from(self.binary_uint(self.header.size_t)?).ok()
        } else {
            std::str::from_utf8(self.token()?).ok()?.parse().ok()
        }
    }

    pub(super) fn int(&mut self) -> Option<i64> {
        if self.header.binary {
            Some(i64::from(self.binary_uint(4)? as u32 as i32))
        } else {
            std::str::from_utf8(self.token()?).ok()?.parse().ok()
        }
    }

    pub(super) fn skip_floats(&mut self, n: usize) -> Option<()> {
        if self.header.binary {
            self.take(n.checked_mul(8)?).map(|_| ())
        } else {
            (0..n).try_for_each(|_| self.token().map(|_| ()))
        }
    }
}
