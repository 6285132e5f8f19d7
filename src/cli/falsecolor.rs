//! `render --falsecolor`: the flags checked before any work, and the
//! picture written in place of the display image.

use std::path::Path;

use anyhow::{bail, Context, Result};

use twopass::base::image::Image;
use twopass::output::falsecolor::{self, Scale};

use crate::{FalseColorArg, ScaleArgs};

/// A checked false-colour request: the scale, or the decades of an
/// automatic one.
#[derive(Debug, Clone, Copy)]
pub struct Plan {
    scale: Option<Scale>,
    decades: Option<f64>,
}

/// Checks `--scale`, `--log` (only with `--falsecolor`) and that the
/// output is a PNG, before any work: a bad flag writes nothing.
pub fn prepare(q: Option<FalseColorArg>, s: &ScaleArgs, output: &Path) -> Result<Option<Plan>> {
    let Some(q) = q else {
        if s.max.is_some() || s.decades.is_some() {
            bail!("--scale and --log set the false-colour scale: give them with --falsecolor");
        }
        return Ok(None);
    };
    if q == FalseColorArg::Illuminance {
        bail!("--falsecolor illuminance is not available from `render` yet (it needs the irradiance at each pixel's visible point, not pi L / rho, which is wrong on textured and black surfaces); use --falsecolor luminance, or `twopass illuminance --workplane H --plot plan.png` for lux");
    }
    let plan = scale_plan(s)?;
    if !is_png(output) {
        bail!("{}: --falsecolor writes a .png", output.display());
    }
    Ok(Some(plan))
}

pub fn is_png(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
}

/// `--scale` and `--log` checked (also for `illuminance --plot`).
pub fn scale_plan(s: &ScaleArgs) -> Result<Plan> {
    let decades = s.decades;
    // Checks the decades whether or not the top is given.
    Scale::new(1.0, decades)?;
    let scale = s.max.map(|m| Scale::new(m, decades)).transpose()?;
    Ok(Plan { scale, decades })
}

impl Plan {
    /// The scale for these values: the given one, or the automatic.
    pub fn scale(&self, values: &[f64]) -> Result<Scale> {
        match self.scale {
            Some(s) => Ok(s),
            None => Ok(Scale::auto(values, self.decades)?),
        }
    }
}

/// Writes the display image, or with a plan its false-colour picture.
pub fn write(
    image: &Image,
    output: &Path,
    exposure: f32,
    plan: Option<Plan>,
    quiet: bool,
) -> Result<()> {
    let Some(plan) = plan else {
        return image
            .write(output, exposure)
            .with_context(|| format!("cannot write {}", output.display()));
    };
    let (canvas, _, scale) = falsecolor::luminance_picture(image, plan.scale, plan.decades)?;
    canvas
        .write_png(output)
        .with_context(|| format!("cannot write {}", output.display()))?;
    if !quiet {
        eprintln!(
            "{}: luminance in false colour, {}..{} cd/m2{}",
            output.display(),
            scale.max() / 10f64.powf(scale.decades().unwrap_or(f64::INFINITY)),
            scale.max(),
            scale
                .decades()
                .map_or(String::new(), |d| format!(", log over {d} decades"))
        );
    }
    Ok(())
}
