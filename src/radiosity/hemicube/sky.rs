//! The sky seen in a hemi-cube's empty pixels: each empty pixel adds its
//! delta form factor times `pi L_sky` in its direction to
//! [`RowSums::sky`], the element's irradiance from the sky.
//!
//! Its own file because it is a reading of the drawn faces apart from the
//! per-item factors: it needs each pixel's direction (the inverse of a
//! face's projection) and the sky model, which the drawing does not. A
//! uniform sky costs no lookups (`pi L` times [`RowSums::empty`]).
//!
//! The same reading bins the empty pixels by sky patch for daylight
//! coefficients ([`SkyBins`]): each empty pixel's delta form factor goes
//! to the patch of [`SkyPatches`] its direction falls in, so an element's
//! irradiance from patch `b` at radiance `L_b` is `pi L_b F_eb`, for every
//! sky at once.

use super::RowSums;
use crate::base::math::{Frame, Vec3};
use crate::scene::light::patches::SkyPatches;
use crate::scene::light::Sky;
use crate::visibility::raster::NO_ITEM;

/// The factors of one hemi-cube's empty pixels by sky patch (bin 0 the
/// ground, below the horizon), summed over its faces.
#[derive(Debug, Clone)]
pub(super) struct SkyBins {
    pub(super) patches: std::sync::Arc<SkyPatches>,
    factor: Vec<f64>,
    touched: Vec<u32>,
}

impl SkyBins {
    pub(super) fn new(patches: std::sync::Arc<SkyPatches>) -> SkyBins {
        SkyBins {
            factor: vec![0.0; patches.len()],
            patches,
            touched: Vec::new(),
        }
    }

    fn add(&mut self, d: Vec3, w: f64) {
        let b = self.patches.bin(d);
        if self.factor[b] == 0.0 {
            self.touched.push(b as u32);
        }
        self.factor[b] += w;
    }

    /// The summed factors, `(bin, F)` sorted by bin, and a fresh start.
    pub(super) fn drain(&mut self) -> Vec<(u32, f32)> {
        self.touched.sort_unstable();
        let out = self
            .touched
            .iter()
            .map(|&b| (b, std::mem::take(&mut self.factor[b as usize]) as f32))
            .collect();
        self.touched.clear();
        out
    }
}

/// What the empty pixels of a face feed: the sky's irradiance, the
/// factors by sky patch, or both.
pub(super) struct EmptyPixels<'a> {
    pub(super) sky: Option<Sky>,
    pub(super) bins: Option<&'a mut SkyBins>,
}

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
    sky: EmptyPixels,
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
    sky: EmptyPixels,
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
/// `sums.sky` (a varying sky) and `deltaF` to the pixel's sky patch (with
/// bins); `local(i, j)` is pixel (column i, row j)'s direction in the
/// hemi-cube's frame (not normalised).
fn add_sky(
    items: &[u32],
    delta: &[f32],
    width: usize,
    mut to: EmptyPixels,
    frame: &Frame,
    local: impl Fn(usize, usize) -> Vec3,
    sums: &mut RowSums,
) {
    for (k, (&item, &w)) in items.iter().zip(delta).enumerate() {
        if item != NO_ITEM {
            continue;
        }
        let d = frame.to_world(local(k % width, k / width)).normalize();
        if let Some(sky) = &to.sky {
            let l = sky.radiance(d);
            for c in 0..3 {
                sums.sky[c] += std::f64::consts::PI * w as f64 * l[c] as f64;
            }
        }
        if let Some(bins) = to.bins.as_deref_mut() {
            bins.add(d, w as f64);
        }
    }
}
