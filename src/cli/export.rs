//! `twopass export`: a saved solution baked to glTF 2.0 (.glb, .gltf) or
//! PLY, with a one-line summary.

use std::time::Instant;

use anyhow::{bail, Context, Result};

use twopass::output::export::{ExportOptions, Format};
use twopass::Solution;

use super::is_solution;
use crate::ExportArgs;

pub fn export(a: &ExportArgs, quiet: bool) -> Result<()> {
    let t0 = Instant::now();
    if !is_solution(&a.input) {
        bail!(
            "{}: the input must be a saved solution (.tpsol, from `twopass solve`)",
            a.input.display()
        );
    }
    // Check the output's extension before the (possibly long) load.
    Format::of_path(&a.output)?;
    let options = ExportOptions {
        exposure: a.exposure.unwrap_or(ExportOptions::default().exposure),
        camera: !a.no_camera,
        seal: true,
    };
    options.validate().context("--exposure")?;
    let solution = Solution::load(&a.input)?;
    let t_load = t0.elapsed().as_secs_f64();
    let done = twopass::output::export::write(&a.output, &solution, &options)
        .with_context(|| format!("cannot export to {}", a.output.display()))?;
    if !quiet {
        eprintln!(
            "{}: {:.2} MB, {} vertices, {} triangles, total {:.2} s: load {:.2} s, bake and write {:.2} s",
            a.output.display(),
            done.bytes as f64 / 1e6,
            done.vertices,
            done.triangles,
            t0.elapsed().as_secs_f64(),
            t_load,
            t0.elapsed().as_secs_f64() - t_load
        );
    }
    Ok(())
}
