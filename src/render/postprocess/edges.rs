//! Outline refinement: which pixels straddle an emitter's or the sky's
//! outline, and their second rendering at `edge_spp`. A pixel's true value
//! exceeds 1 as soon as a few percent of it sees the light, so clamped-error
//! metrics and the eye are dominated by those pixels. Its own file because
//! it is a pass of its own over the first pass's coverage, with its own rule
//! (emitters dilate to the neighbours, the sky does not).

use rayon::prelude::*;

use crate::base::color::Rgb;
use crate::base::image::Image;
use crate::visibility::raster::ItemBuffer;

use super::primary::{Coverage, Primary};

/// The pixels of the `w x h` `coverage` (row-major) to render again.
pub(super) fn outline_pixels(coverage: &[Coverage], w: u32, h: u32) -> Vec<(u32, u32)> {
    // A pixel may see a sliver of an emitter that none of its samples
    // hit: refine every pixel that is not wholly emitter and is partial
    // or next to a pixel where an emitter was seen.
    let mut refine = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let c = coverage[(y * w + x) as usize];
            let near_emitter = matches!(c, Coverage::Partial | Coverage::SkyEdge)
                || (matches!(c, Coverage::None | Coverage::SkyEdge) && {
                    let (x0, x1) = (x.saturating_sub(1), (x + 1).min(w - 1));
                    let (y0, y1) = (y.saturating_sub(1), (y + 1).min(h - 1));
                    (y0..=y1).any(|yy| {
                        (x0..=x1).any(|xx| {
                            matches!(
                                coverage[(yy * w + xx) as usize],
                                Coverage::Partial | Coverage::Full
                            )
                        })
                    })
                });
            if near_emitter {
                refine.push((x, y));
            }
        }
    }
    refine
}

/// Pass 2: renders the pixels `refine` of `image` again at `es x es`
/// samples each.
pub(super) fn refine(primary: &Primary, image: &mut Image, refine: &[(u32, u32)], es: u32) {
    let window = primary.window();
    let w = image.width();
    let refined: Vec<Rgb> = refine
        .par_iter()
        .map_init(
            || (ItemBuffer::new(es, es), Vec::new()),
            |(buf, glossy), &(x, y)| {
                let win = window.sub_window(x, y, x + 1, y + 1, es);
                buf.reset(es, es);
                primary.draw(&win, buf);
                let pixel = y as u64 * w as u64 + x as u64;
                primary.shade_block(&win, buf, 0, 0, es, pixel, glossy).0
            },
        )
        .collect();
    for (&(x, y), v) in refine.iter().zip(refined) {
        image.set(x, y, v);
    }
}
