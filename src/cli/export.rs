//! `twopass export`: a saved solution baked to glTF 2.0 (.glb, .gltf) or
//! PLY, with a one-line summary.

use std::time::Instant;

use anyhow::{bail, Context, Result};

use twopass::output::export::{ExportOptions, Format, Quantity};
use twopass::Solution;

use super::is_solution;
use crate::{ExportArgs, QuantityArg};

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
        quantity: match a.quantity {
            QuantityArg::Radiance => {
                if a.scale.max.is_some() || a.scale.decades.is_some() {
                    bail!("--scale and --log set the illuminance export's false-colour scale: give them with --quantity illuminance");
                }
                Quantity::Radiance
            }
            QuantityArg::Illuminance => Quantity::Illuminance {
                scale: a.scale.max,
                decades: a.scale.decades,
            },
        },
    };
    options.validate().context("--exposure, --scale or --log")?;
    let solution = Solution::load(&a.input)?;
    let t_load = t0.elapsed().as_secs_f64();
    let done = twopass::output::export::write(&a.output, &solution, &options)
        .with_context(|| format!("cannot export to {}", a.output.display()))?;
    if !quiet {
        eprintln!(
            "{}: {:.2} MB, {} vertices, {} triangles{}, total {:.2} s: load {:.2} s, bake and write {:.2} s",
            a.output.display(),
            done.bytes as f64 / 1e6,
            done.vertices,
            done.triangles,
            match options.quantity {
                Quantity::Radiance => "",
                Quantity::Illuminance { .. } => ", illuminance (lux) in COLOR_0 and _ILLUMINANCE",
            },
            t0.elapsed().as_secs_f64(),
            t_load,
            t0.elapsed().as_secs_f64() - t_load
        );
    }
    Ok(())
}
