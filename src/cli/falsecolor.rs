//! `render --falsecolor`: the flags checked before any work, and the
//! picture written in place of the display image.

use std::path::Path;

use anyhow::{bail, Context, Result};

use twopass::base::image::Image;
use twopass::base::progress::Progress;
use twopass::output::falsecolor::{self, Quantity, Scale};
use twopass::render::postprocess::{Postprocess, RenderReport};
use twopass::Camera;

use crate::{FalseColorArg, ScaleArgs};

/// A checked false-colour request: what it shows, the scale, or the
/// decades of an automatic one.
#[derive(Debug, Clone, Copy)]
pub struct Plan {
    quantity: Quantity,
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
    let mut plan = scale_plan(s)?;
    if q == FalseColorArg::Illuminance {
        plan.quantity = Quantity::Illuminance;
    }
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
    Ok(Plan {
        quantity: Quantity::Luminance,
        scale,
        decades,
    })
}

/// `--falsecolor illuminance` renders the irradiance of the two-pass
/// solution, one view: not with the path tracer or --diffuse-only.
pub fn check_renderer(plan: Option<Plan>, pathtrace: bool, diffuse_only: bool) -> Result<()> {
    if plan.is_some_and(|p| p.quantity == Quantity::Illuminance) && (pathtrace || diffuse_only) {
        bail!("--falsecolor illuminance renders the irradiance of the two-pass solution at each pixel: not with --method pathtrace or --diffuse-only (use --falsecolor luminance there)");
    }
    Ok(())
}

/// The view's image for `plan`: the irradiance at each pixel
/// (`Postprocess::render_irradiance`) for illuminance, else the render.
pub fn render(
    post: &Postprocess,
    camera: &Camera,
    plan: Option<Plan>,
    progress: &dyn Progress,
) -> twopass::Result<(Image, RenderReport)> {
    match plan {
        Some(p) if p.quantity == Quantity::Illuminance => post.render_irradiance(camera, progress),
        _ => post.render(camera, progress),
    }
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
    let (canvas, _, scale) = match plan.quantity {
        Quantity::Luminance => falsecolor::luminance_picture(image, plan.scale, plan.decades)?,
        Quantity::Illuminance => falsecolor::illuminance_picture(image, plan.scale, plan.decades)?,
    };
    canvas
        .write_png(output)
        .with_context(|| format!("cannot write {}", output.display()))?;
    if !quiet {
        eprintln!(
            "{}: {} in false colour, {}..{} {}{}{}",
            output.display(),
            match plan.quantity {
                Quantity::Luminance => "luminance",
                Quantity::Illuminance => "illuminance",
            },
            scale.max() / 10f64.powf(scale.decades().unwrap_or(f64::INFINITY)),
            scale.max(),
            plan.quantity.unit(),
            scale
                .decades()
                .map_or(String::new(), |d| format!(", log over {d} decades")),
            if plan.quantity == Quantity::Illuminance {
                " (black: no surface)"
            } else {
                ""
            }
        );
    }
    Ok(())
}
