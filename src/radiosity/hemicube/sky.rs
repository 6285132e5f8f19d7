//! The sky seen in a hemi-cube's empty pixels: each empty pixel adds its
//! delta form factor times `pi L_sky` in its direction to
//! [`RowSums::sky`], the element's irradiance from the sky.
//!
//! Its own file because it is a reading of the drawn faces apart from the
//! per-item factors: it needs each pixel's direction (the inverse of a
//! face's projection) and the sky model, which the drawing does not. A
//! uniform sky costs no lookups (`pi L` times [`RowSums::empty`]).

use super::RowSums;
use crate::base::math::{Frame, Vec3};
use crate::scene::light::Sky;
use crate::visibility::raster::NO_ITEM;

/// The sky if its radiance varies with direction (so that every empty
/// pixel looks it up); `None` for no sky or a uniform one.
pub(super) fn varying_sky(sky: Option<Sky>) -> Option<Sky> {
    sky.filter(|s| s.uniform_radiance().is_none())
}

/// The top face's empty pixels (`r x r`, `delta` its table).
pub(super) fn add_sky_top(
    items: &[u32],
    delta: &[f32],
    r: u32,
    sky: &Sky,
    frame: &Frame,
    sums: &mut RowSums,
) {
    let d = 2.0 / r as f32;
    let local = |i: usize, j: usize| {
        Vec3::new(-1.0 + (i as f32 + 0.5) * d, 1.0 - (j as f32 + 0.5) * d, 1.0)
    };
    add_sky(items, delta, r as usize, sky, frame, local, sums);
}

/// Side face `f`'s empty pixels (`r x r/2`, `delta` its table), the faces
/// in the order of [`super::Hemicube::form_factors_through`]'s maps.
pub(super) fn add_sky_side(
    f: usize,
    items: &[u32],
    delta: &[f32],
    r: u32,
    sky: &Sky,
    frame: &Frame,
    sums: &mut RowSums,
) {
    let d = 2.0 / r as f32;
    // The inverse of `map`: view (h, u, 1) back to local.
    let unmap: [fn(f32, f32) -> Vec3; 4] = [
        |h, u| Vec3::new(1.0, h, u),
        |h, u| Vec3::new(-1.0, -h, u),
        |h, u| Vec3::new(-h, 1.0, u),
        |h, u| Vec3::new(h, -1.0, u),
    ];
    let unmap = unmap[f];
    let local = |i: usize, j: usize| unmap(-1.0 + (i as f32 + 0.5) * d, 1.0 - (j as f32 + 0.5) * d);
    add_sky(items, delta, r as usize, sky, frame, local, sums);
}

/// A uniform sky's irradiance from the factor to the empty pixels, once
/// all faces are read.
pub(super) fn add_uniform_sky(sky: Option<Sky>, sums: &mut RowSums) {
    if let Some(radiance) = sky.and_then(|s| s.uniform_radiance()) {
        for c in 0..3 {
            sums.sky[c] = std::f64::consts::PI * radiance[c] as f64 * sums.empty;
        }
    }
}

/// Adds `deltaF pi L_sky` of every empty pixel of one face to
/// `sums.sky`; `local(i, j)` is pixel (column i, row j)'s direction in the
/// hemi-cube's frame (not normalised).
fn add_sky(
    items: &[u32],
    delta: &[f32],
    width: usize,
    sky: &Sky,
    frame: &Frame,
    local: impl Fn(usize, usize) -> Vec3,
    sums: &mut RowSums,
) {
    for (k, (&item, &w)) in items.iter().zip(delta).enumerate() {
        if item != NO_ITEM {
            continue;
        }
        let d = frame.to_world(local(k % width, k / width)).normalize();
        let l = sky.radiance(d);
        for c in 0..3 {
            sums.sky[c] += std::f64::consts::PI * w as f64 * l[c] as f64;
        }
    }
}
