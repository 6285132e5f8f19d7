//! False-colour pictures people read (issue 20, item 5): a rendered
//! image's luminance (cd/m2), an irradiance image's illuminance (lux,
//! `render --falsecolor illuminance`), or a sensor grid's, mapped
//! to a colour ramp with a legend beside it, as Radiance's `falsecolor`
//! (Ward; Larson and Shakespeare, *Rendering with Radiance*, ch. 10)
//! does for its pictures.
//!
//! - [`ramp`]: the colours (viridis, lightness monotonic);
//! - [`scale`]: value -> ramp position, linear or over decades;
//! - [`legend`] and [`font`]: the bar, ticks, numbers and unit;
//! - [`contour`]: isolines of a regular grid (marching squares);
//! - [`plan`]: a sensor grid seen from above;
//! - [`canvas`]: the 8-bit picture and its atomic PNG write.
//!
//! Luminance is [`crate::scene::units::luminous`] of each pixel's linear
//! RGB radiance: 683 lm/W x (0.2126 R + 0.7152 G + 0.0722 B); illuminance
//! the same of its irradiance (W m^-2).

pub mod canvas;
pub mod contour;
pub mod font;
pub mod legend;
pub mod plan;
pub mod ramp;
pub mod scale;

use rayon::prelude::*;

use crate::base::color::Rgb;
use crate::base::image::Image;
use crate::scene::units::luminous;

pub use canvas::Canvas;
pub use legend::Layout;
pub use ramp::ramp;
pub use scale::Scale;

/// What a false-colour picture shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Luminance of the image's radiance, cd/m2.
    Luminance,
    /// Illuminance, lux.
    Illuminance,
}

impl Quantity {
    /// The unit the legend prints.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Luminance => "cd/m2",
            Quantity::Illuminance => "lux",
        }
    }
}

/// Each pixel's luminance, cd/m2, in pixel order.
pub fn luminance(image: &Image) -> Vec<f64> {
    image
        .pixels()
        .par_iter()
        .map(|&p: &Rgb| luminous(p))
        .collect()
}

/// The image's luminance in false colour on `scale` (the automatic one
/// when `None`), with the legend on its right; the scale used is
/// returned for the summary.
pub fn luminance_picture(
    image: &Image,
    scale: Option<Scale>,
    decades: Option<f64>,
) -> crate::base::error::Result<(Canvas, Layout, Scale)> {
    picture(
        image,
        &luminance(image),
        scale,
        decades,
        Quantity::Luminance,
    )
}

/// An irradiance image's illuminance (lux, [`luminous`] of each pixel's
/// W m^-2, `Postprocess::render_irradiance`) in false colour with the
/// legend in lux. Pixels that are not finite (NaN: they see no surface,
/// the sky or the back of a one-sided surface) are drawn black, not in
/// the ramp's bottom colour (0 lux is viridis' dark violet), and left out
/// of the automatic scale.
pub fn illuminance_picture(
    image: &Image,
    scale: Option<Scale>,
    decades: Option<f64>,
) -> crate::base::error::Result<(Canvas, Layout, Scale)> {
    let lux = luminance(image);
    picture(image, &lux, scale, decades, Quantity::Illuminance)
}

/// `values` (one a pixel of `image`) in false colour with the legend of
/// `quantity`; non-finite illuminance black.
fn picture(
    image: &Image,
    values: &[f64],
    scale: Option<Scale>,
    decades: Option<f64>,
    quantity: Quantity,
) -> crate::base::error::Result<(Canvas, Layout, Scale)> {
    let scale = match scale {
        Some(s) => s,
        None => Scale::auto(values, decades)?,
    };
    let mut body = Canvas::new(image.width(), image.height(), [0; 3]);
    for (i, &l) in values.iter().enumerate() {
        let (x, y) = (i as u32 % image.width(), i as u32 / image.width());
        // (A luminance picture maps every value, NaN to the bottom.)
        if l.is_finite() || quantity == Quantity::Luminance {
            body.set(x as i64, y as i64, ramp(scale.fraction(l)));
        }
    }
    let (out, lay) = legend::with_legend(&body, &scale, quantity.unit());
    Ok((out, lay, scale))
}
