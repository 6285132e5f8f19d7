//! Saving and loading a [`Solution`]: a header line naming the format and
//! its version, then the solution as JSON; loading checks the header and
//! every size and index before the postprocess trusts the file.
//!
//! Its own file because the file format is the seam between the two
//! passes (bake once, render many views), apart from how a solution is
//! computed.

use crate::error::{Error, Result};
use crate::radiosity::solution::Solution;

/// The first line of a saved solution.
const SOLUTION_MAGIC: &str = "twopass-solution 1";

impl Solution {
    /// Writes the solution (mesh, radiosities, report) to `path`,
    /// atomically: a header line, then JSON.
    pub fn save(&self, path: &std::path::Path) -> Result<()> {
        crate::image::atomic_write(path, |f| {
            use std::io::Write;
            let mut w = std::io::BufWriter::new(f);
            writeln!(w, "{SOLUTION_MAGIC}").map_err(|e| Error::io(path, e))?;
            serde_json::to_writer(&mut w, self).map_err(|e| Error::io(path, e.into()))?;
            w.flush().map_err(|e| Error::io(path, e))
        })
    }

    /// Reads a solution written by [`save`](Self::save).
    pub fn load(path: &std::path::Path) -> Result<Solution> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let Some(body) = text
            .strip_prefix(SOLUTION_MAGIC)
            .and_then(|t| t.strip_prefix('\n'))
        else {
            return Err(Error::parse(
                crate::error::Location::line(path, 1),
                format!("not a twopass solution (the first line must be `{SOLUTION_MAGIC}`)"),
            ));
        };
        let sol: Solution = serde_json::from_str(body).map_err(|e| {
            Error::parse(
                crate::error::Location::line(path, e.line() + 1),
                format!("solution: {e}"),
            )
        })?;
        let n = sol.mesh.elements().len();
        let consistent = sol.element_radiosity.len() == n
            && sol.vertex_radiosity.len() == sol.mesh.n_vertices()
            && sol.mesh.is_consistent();
        if !consistent {
            return Err(Error::invalid(
                crate::error::Location::file(path),
                "solution: inconsistent sizes or indices",
            ));
        }
        Ok(sol)
    }
}
