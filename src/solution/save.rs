//! Saving and loading a [`Solution`]: a header line naming the format, its
//! version, the length of the body and its FNV-1a 64-bit checksum, then the
//! solution as JSON. Loading checks the header, the length and the checksum
//! (a truncated file or flipped bytes are refused before the JSON is read),
//! then every size and index before the postprocess trusts the file.
//!
//! A solution carries its own mesh and is always rendered alone (`twopass
//! render x.tpsol` takes no scene files), so "another scene" cannot be
//! paired with it: the checksum covers the geometry the radiosities belong
//! to. Files of formats 1 (no checksum) and 2 (lights before the light
//! interface) are refused with a message to
//! re-solve.
//!
//! Its own file because the file format is the seam between the two
//! passes (bake once, render many views), apart from how a solution is
//! computed.

use crate::base::error::{Error, Location, Result};
use crate::solution::Solution;

/// The first word of a saved solution.
const SOLUTION_MAGIC: &str = "twopass-solution";

/// The format version written and read.
const SOLUTION_VERSION: u32 = 3;

/// FNV-1a, 64 bits, of `bytes`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl Solution {
    /// Writes the solution (mesh, radiosities, report) to `path`,
    /// atomically: a header line with the body's length and checksum, then
    /// JSON.
    pub fn save(&self, path: &std::path::Path) -> Result<()> {
        let body = serde_json::to_vec(self).map_err(|e| Error::io(path, e.into()))?;
        let header = format!(
            "{SOLUTION_MAGIC} {SOLUTION_VERSION} {} fnv1a64={:016x}\n",
            body.len(),
            fnv1a64(&body)
        );
        crate::base::image::atomic_write(path, |f| {
            use std::io::Write;
            let mut w = std::io::BufWriter::new(f);
            w.write_all(header.as_bytes())
                .and_then(|_| w.write_all(&body))
                .and_then(|_| w.flush())
                .map_err(|e| Error::io(path, e))
        })
    }

    /// Reads a solution written by [`save`](Self::save).
    pub fn load(path: &std::path::Path) -> Result<Solution> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        Solution::parse(&bytes, path)
    }

    /// Parses the bytes of a saved solution; `path` names it in errors.
    pub fn parse(bytes: &[u8], path: &std::path::Path) -> Result<Solution> {
        let body = check_header(bytes, path)?;
        let sol: Solution = serde_json::from_slice(body).map_err(|e| {
            Error::parse(Location::line(path, e.line() + 1), format!("solution: {e}"))
        })?;
        let n = sol.mesh.elements().len();
        let consistent = sol.element_radiosity.len() == n
            && sol.vertex_radiosity.len() == sol.mesh.n_vertices()
            && sol.mesh.is_consistent()
            && sol.direct_split.as_ref().is_none_or(|d| d.fits(&sol.mesh));
        if !consistent {
            return Err(Error::invalid(
                Location::file(path),
                "solution: inconsistent sizes or indices",
            ));
        }
        Ok(sol)
    }
}

/// The body after a valid header line whose length and checksum match it.
fn check_header<'a>(bytes: &'a [u8], path: &std::path::Path) -> Result<&'a [u8]> {
    let bad = |m: String| Err(Error::parse(Location::line(path, 1), m));
    // The header is short; a file without a newline near its start is not one.
    let Some(nl) = bytes.iter().take(200).position(|&b| b == b'\n') else {
        return bad(format!(
            "not a twopass solution (no `{SOLUTION_MAGIC}` header line)"
        ));
    };
    let (line, body) = (&bytes[..nl], &bytes[nl + 1..]);
    let line = String::from_utf8_lossy(line);
    let words: Vec<&str> = line.split(' ').collect();
    if words.first() != Some(&SOLUTION_MAGIC) {
        return bad(format!(
            "not a twopass solution (the first line must start with `{SOLUTION_MAGIC}`)"
        ));
    }
    let version = words.get(1).and_then(|v| v.parse::<u32>().ok());
    if version != Some(SOLUTION_VERSION) {
        let v = words.get(1).copied().unwrap_or("(none)");
        return bad(format!(
            "solution format {v}, but this twopass reads format {SOLUTION_VERSION} \
             only; re-solve the scene with `twopass solve`"
        ));
    }
    let len = words.get(2).and_then(|v| v.parse::<usize>().ok());
    let sum = words
        .get(3)
        .and_then(|v| v.strip_prefix("fnv1a64="))
        .and_then(|v| u64::from_str_radix(v, 16).ok());
    let (Some(len), Some(sum), 4) = (len, sum, words.len()) else {
        return bad(
            "solution: malformed header line (expected `twopass-solution 3 LENGTH fnv1a64=HEX`)"
                .into(),
        );
    };
    if body.len() != len {
        return bad(format!(
            "solution: the header gives {len} bytes but {} follow (truncated or \
             appended to); re-solve the scene",
            body.len()
        ));
    }
    let got = fnv1a64(body);
    if got != sum {
        return bad(format!(
            "solution: checksum mismatch (header {sum:016x}, contents {got:016x}): \
             the file is corrupted; re-solve the scene"
        ));
    }
    Ok(body)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The published FNV-1a 64 test vectors (Fowler, Noll, Vo).
    #[test]
    fn fnv1a64_matches_published_vectors() {
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x85944171f73967e8);
    }

    #[test]
    fn headers_are_checked_before_the_body() {
        let p = std::path::Path::new("x.tpsol");
        let body = b"{}";
        let good = format!("twopass-solution 3 2 fnv1a64={:016x}\n{{}}", fnv1a64(body));
        assert!(check_header(good.as_bytes(), p).is_ok());
        let msg = |b: &[u8]| check_header(b, p).unwrap_err().to_string();
        assert!(msg(b"twopass-solution 1\n{}").contains("re-solve"));
        assert!(msg(b"twopass-solution 2 2 fnv1a64=0\n{}").contains("re-solve"));
        assert!(msg(b"twopass-solution 4 2 fnv1a64=0\n{}").contains("format 4"));
        assert!(msg(b"png\n{}").contains("not a twopass solution"));
        assert!(msg(&good.as_bytes()[..good.len() - 1]).contains("truncated"));
        let mut flipped = good.clone().into_bytes();
        *flipped.last_mut().unwrap() = b']';
        assert!(msg(&flipped).contains("checksum"));
        assert!(msg(b"").contains("x.tpsol"));
    }
}
