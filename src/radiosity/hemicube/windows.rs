//! Virtual worlds through mirror and filter windows (the paper's 3.12 and
//! Figure 3): a pixel of a hemi-cube face that sees a window's item also
//! sees, further on, the scene reflected in the window's plane (a mirror)
//! or the scene behind it (a filter); the items of that virtual world earn
//! factors on the path through the window, one or two windows deep.
//!
//! Its own file because it is a second rendering pass with its own
//! bookkeeping (chain ids, the factor per chain and item, the sky beyond
//! each chain), layered on the real faces that [`super::Hemicube`] draws;
//! the methods here extend [`Hemicube`] with that pass.

use super::{seen_as, Hemicube, Occluder, Viewpoint, BACK_ITEM};
use crate::base::math::Vec3;
use crate::visibility::raster::{self, ItemBuffer, Window, NO_ITEM};

/// A planar specular surface seen as a window into a virtual world (the
/// paper's 3.12 and Figure 3): through a mirror the scene reflected in its
/// plane, through a filter the scene behind it as it is. A pixel that sees
/// one of the window's items also sees, further on, the virtual world, and
/// that item earns an extra factor on the path through this window.
#[derive(Debug, Clone)]
pub struct MirrorWindow {
    /// A point of the window's plane and its front normal.
    pub point: Vec3,
    pub normal: Vec3,
    /// The items (patches) of the window surface.
    pub items: std::ops::Range<u32>,
    /// Reflect (a mirror) or look straight through (a filter).
    pub reflect: bool,
}

impl MirrorWindow {
    /// The map from the real world to this window's virtual world.
    fn transform(&self) -> glam::Affine3A {
        if self.reflect {
            let n = glam::Vec3A::from(self.normal);
            let m = glam::Mat3A::IDENTITY
                - glam::Mat3A::from_cols(n * (2.0 * n.x), n * (2.0 * n.y), n * (2.0 * n.z));
            glam::Affine3A::from_mat3_translation(
                m.into(),
                self.normal * (2.0 * self.point.dot(self.normal)),
            )
        } else {
            glam::Affine3A::IDENTITY
        }
    }
}

/// Encodes a path through windows `w1` (then `w2`, 0 = none) as one id:
/// `w1 + 1 + (w2 + 1) (n + 1)` with `n` windows.
pub fn mirror_chain(first: usize, second: Option<usize>, n_windows: usize) -> u32 {
    (first + 1 + second.map_or(0, |w| (w + 1) * (n_windows + 1))) as u32
}

/// The windows of a chain id, first to last.
pub fn decode_mirror_chain(chain: u32, n_windows: usize) -> Vec<usize> {
    let base = n_windows as u32 + 1;
    let mut out = vec![(chain % base) as usize - 1];
    if chain / base > 0 {
        out.push((chain / base) as usize - 1);
    }
    out
}

/// Mirror and filter windows, and how many deep to follow them (0: off).
#[derive(Debug, Clone, Copy)]
pub struct Windows<'a> {
    pub list: &'a [MirrorWindow],
    pub depth: u32,
}

#[derive(Debug, Clone, Copy)]
pub(super) enum FaceTable {
    Top,
    Side,
}

/// Draws the virtual world `transform(scene)`, cut to the half-spaces
/// behind `planes` (point, normal: kept where (q - point) . normal <= 0),
/// without the window's own items, into a fresh buffer of one face.
fn render_virtual(
    at: &Viewpoint,
    map: Option<fn(Vec3) -> Vec3>,
    win: &Window,
    scene: &[Occluder],
    transform: glam::Affine3A,
    planes: &[(Vec3, Vec3)],
    exclude: &std::ops::Range<u32>,
) -> ItemBuffer {
    let mut buf = ItemBuffer::new(win.width, win.height);
    let flips = transform.matrix3.determinant() < 0.0;
    let mut poly: Vec<Vec3> = Vec::with_capacity(8);
    let mut clipped: Vec<Vec3> = Vec::with_capacity(8);
    for o in scene {
        if exclude.contains(&o.item) {
            continue;
        }
        poly.clear();
        for k in 0..o.n_corners as usize {
            poly.push(transform.transform_point3(o.corners[k]));
        }
        if flips {
            poly.reverse();
        }
        let normal = transform.transform_vector3(o.normal);
        for &(p0, n) in planes {
            clipped.clear();
            let m = poly.len();
            for i in 0..m {
                let (a, b) = (poly[i], poly[(i + 1) % m]);
                let (da, db) = ((a - p0).dot(n), (b - p0).dot(n));
                if da <= 0.0 {
                    clipped.push(a);
                }
                if (da <= 0.0) != (db <= 0.0) {
                    clipped.push(a + (b - a) * (da / (da - db)));
                }
            }
            std::mem::swap(&mut poly, &mut clipped);
            if poly.len() < 3 {
                break;
            }
        }
        if poly.len() < 3 || poly.len() > 8 {
            continue;
        }
        let Some(item) = seen_as(o, normal.dot(at.origin - poly[0])) else {
            continue;
        };
        let mut v = [Vec3::ZERO; 8];
        let mut above = false;
        for (k, q) in poly.iter().enumerate() {
            let l = at.frame.to_local(*q - at.origin);
            above |= l.z > 0.0;
            v[k] = match map {
                Some(f) => f(l),
                None => l,
            };
        }
        if above {
            raster::draw_polygon(win, &mut buf, &v[..poly.len()], item);
        }
    }
    buf
}

impl Hemicube {
    /// The virtual worlds seen through the windows in one face whose real
    /// item buffer is `seen`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn through_windows(
        &mut self,
        at: &Viewpoint,
        map: Option<fn(Vec3) -> Vec3>,
        win: &Window,
        scene: &[Occluder],
        windows: &Windows,
        seen: &[u32],
        table: FaceTable,
    ) {
        let n = windows.list.len();
        for (w, window) in windows.list.iter().enumerate() {
            let mask: Vec<bool> = seen.iter().map(|i| window.items.contains(i)).collect();
            if !mask.contains(&true) {
                continue;
            }
            let t = window.transform();
            let planes = [(window.point, window.normal)];
            let vbuf = render_virtual(at, map, win, scene, t, &planes, &window.items);
            self.add_virtual(&vbuf, &mask, table, mirror_chain(w, None, n));
            if windows.depth < 2 {
                continue;
            }
            for (w2, second) in windows.list.iter().enumerate() {
                if w2 == w {
                    continue;
                }
                let mask2: Vec<bool> = mask
                    .iter()
                    .zip(vbuf.items())
                    .map(|(&m, i)| m && second.items.contains(i))
                    .collect();
                if !mask2.contains(&true) {
                    continue;
                }
                // Through `window`, then through the virtual image of `second`.
                let t2 = t * second.transform();
                let p2 = t.transform_point3(second.point);
                let n2 = t.transform_vector3(second.normal);
                let planes = [(window.point, window.normal), (p2, n2)];
                let vbuf2 = render_virtual(at, map, win, scene, t2, &planes, &second.items);
                self.add_virtual(&vbuf2, &mask2, table, mirror_chain(w, Some(w2), n));
            }
        }
    }

    fn add_virtual(&mut self, vbuf: &ItemBuffer, mask: &[bool], table: FaceTable, chain: u32) {
        let delta = match table {
            FaceTable::Top => self.delta.top(),
            FaceTable::Side => self.delta.side(),
        };
        let mut empty = 0.0;
        for ((&m, &item), &d) in mask.iter().zip(vbuf.items()).zip(delta) {
            if m && item == NO_ITEM {
                empty += d as f64;
            } else if m && item != BACK_ITEM {
                *self.mirror_accum.entry((chain, item)).or_insert(0.0) += d as f64;
            }
        }
        if empty > 0.0 {
            match self.sky_through.binary_search_by_key(&chain, |x| x.0) {
                Ok(i) => self.sky_through[i].1 += empty,
                Err(i) => self.sky_through.insert(i, (chain, empty)),
            }
        }
    }

    /// Moves the factors on paths through windows, gathered by the faces'
    /// virtual renders, to `out_windows` sorted by chain then item.
    pub(super) fn drain_window_factors(&mut self, out_windows: &mut Vec<(u32, u32, f32)>) {
        let mut through: Vec<((u32, u32), f64)> = self.mirror_accum.drain().collect();
        through.sort_unstable_by_key(|&(k, _)| k);
        out_windows.extend(through.into_iter().map(|((c, i), f)| (c, i, f as f32)));
    }
}
