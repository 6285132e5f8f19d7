//! Form factors by the hemi-cube (Cohen & Greenberg 1985; the paper's 3.1).
//!
//! A unit hemi-cube around a point's normal: a top face of `R x R` pixels and
//! four half side faces of `R x R/2`. Each face is a frustum drawn by the
//! [`raster`] item buffer; every pixel carries a *delta form
//! factor* (precomputed, normalised so that the whole table sums to 1), and
//! the form factor from the point to an item is the sum of the delta form
//! factors of the pixels that see it.
//!
//! Invariants (tests here and in `tests/`): the delta table sums to 1 and has
//! the hemi-cube's symmetries; a point inside a closed enclosure sees form
//! factors that sum to 1; the factors agree with the exact point-to-polygon
//! factor ([`exact`]) with an error that falls as the resolution grows.
//!
//! One-sided polygons seen from behind occlude but contribute nothing (the
//! back of an opaque one-sided surface is black); their solid angle is
//! reported as [`RowSums::back`], a numerical symptom of open or
//! inconsistently oriented geometry. Two-sided polygons are meshed as two
//! opposite faces, so the back one of the pair is skipped.

pub mod exact;

use std::sync::Arc;

use crate::light::{Sky, SkyModel};
use crate::math::{Frame, Vec3};
use crate::raster::{self, ItemBuffer, Window, NO_ITEM};

/// Item id drawn for the back of a one-sided polygon.
pub const BACK_ITEM: u32 = u32::MAX - 1;

/// The delta form factors of one resolution, normalised to sum to 1.
#[derive(Debug, Clone)]
pub struct DeltaFormFactors {
    resolution: u32,
    /// `R x R`, row-major, row 0 at the top face's +y edge.
    top: Vec<f32>,
    /// `R x R/2`, row 0 next to the pole, the last row at the horizon.
    side: Vec<f32>,
    /// Running sums of each row (`R + 1` per row, starting at 0), in f64, so
    /// a run of pixels seeing one item costs one subtraction.
    top_prefix: Vec<f64>,
    side_prefix: Vec<f64>,
}

impl DeltaFormFactors {
    /// Builds the table for an even resolution `r >= 2`.
    pub fn new(r: u32) -> DeltaFormFactors {
        assert!(r >= 2 && r % 2 == 0, "hemi-cube resolution must be even");
        let n = r as usize;
        let d = 2.0 / r as f64;
        let da = d * d / std::f64::consts::PI;
        let mut top = vec![0f64; n * n];
        for j in 0..n {
            let y = 1.0 - (j as f64 + 0.5) * d;
            for i in 0..n {
                let x = -1.0 + (i as f64 + 0.5) * d;
                let s = x * x + y * y + 1.0;
                top[j * n + i] = da / (s * s);
            }
        }
        let mut side = vec![0f64; n * n / 2];
        for j in 0..n / 2 {
            let z = 1.0 - (j as f64 + 0.5) * d;
            for i in 0..n {
                let x = -1.0 + (i as f64 + 0.5) * d;
                let s = x * x + z * z + 1.0;
                side[j * n + i] = z * da / (s * s);
            }
        }
        let total: f64 = top.iter().sum::<f64>() + 4.0 * side.iter().sum::<f64>();
        let top: Vec<f32> = top.iter().map(|v| (v / total) as f32).collect();
        let side: Vec<f32> = side.iter().map(|v| (v / total) as f32).collect();
        let prefix = |t: &[f32]| {
            let mut out = Vec::with_capacity(t.len() + t.len() / n);
            for row in t.chunks(n) {
                let mut acc = 0.0;
                out.push(0.0);
                for &v in row {
                    acc += v as f64;
                    out.push(acc);
                }
            }
            out
        };
        DeltaFormFactors {
            resolution: r,
            top_prefix: prefix(&top),
            side_prefix: prefix(&side),
            top,
            side,
        }
    }

    pub fn resolution(&self) -> u32 {
        self.resolution
    }
    pub fn top(&self) -> &[f32] {
        &self.top
    }
    pub fn side(&self) -> &[f32] {
        &self.side
    }
}

/// A polygon the hemi-cube can see: up to four corners, its front normal, the
/// item id it reports, and whether it has a twin facing the other way.
#[derive(Debug, Clone, Copy)]
pub struct Occluder {
    pub corners: [Vec3; 4],
    pub n_corners: u8,
    pub normal: Vec3,
    pub item: u32,
    /// Part of a two-sided pair: the back is skipped, the twin is drawn.
    pub two_sided: bool,
}

/// Where a hemi-cube stands: a point, a frame whose normal is the hemi-cube's
/// axis, and the near-plane distance (geometry closer than that is not seen).
#[derive(Debug, Clone, Copy)]
pub struct Viewpoint {
    pub origin: Vec3,
    pub frame: Frame,
    pub near: f32,
}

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

/// What one hemi-cube saw, besides the per-item factors.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RowSums {
    /// Sum of the factors to items (closure: 1 in a closed enclosure).
    pub items: f64,
    /// Solid angle (as a form factor) covered by the backs of one-sided
    /// polygons.
    pub back: f64,
    /// The factor to the pixels that see nothing (the sky, where there is
    /// one).
    pub empty: f64,
    /// Irradiance from the sky set by [`Hemicube::set_sky`], W m^-2 per
    /// band: the sum over empty pixels of `deltaF pi L_sky(direction)`
    /// (zero without a sky).
    pub sky: [f64; 3],
}

/// Mirror and filter windows, and how many deep to follow them (0: off).
#[derive(Debug, Clone, Copy)]
pub struct Windows<'a> {
    pub list: &'a [MirrorWindow],
    pub depth: u32,
}

#[derive(Debug, Clone, Copy)]
enum FaceTable {
    Top,
    Side,
}

/// The item an occluder shows to a viewer on the side `facing` (the normal
/// dotted with the direction to the viewer): its own id from the front,
/// [`BACK_ITEM`] from behind if one-sided, nothing if two-sided (its twin
/// shows) or seen edge-on.
fn seen_as(o: &Occluder, facing: f32) -> Option<u32> {
    if facing > 0.0 {
        Some(o.item)
    } else if o.two_sided || facing == 0.0 {
        None
    } else {
        Some(BACK_ITEM)
    }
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

/// An occluder in the hemi-cube's local frame (normal = +z).
#[derive(Debug, Clone, Copy)]
struct LocalPolygon {
    corners: [Vec3; 4],
    n: u8,
    item: u32,
    /// Bit f: the polygon may be seen by face f (0 top, 1..=4 sides).
    faces: u8,
}

/// Which frustum planes a view-space point `(h, u, d)` (horizontal, up,
/// depth) is outside of; `up_z` is the height above the tangent plane, which
/// bounds the side faces from below.
#[inline]
fn plane_bits(h: f32, u: f32, d: f32, up_z: f32, near: f32) -> u8 {
    ((d < near) as u8)
        | (((h > d) as u8) << 1)
        | (((h < -d) as u8) << 2)
        | (((u > d) as u8) << 3)
        | (((up_z < 0.0) as u8 | (u < -d) as u8) << 4)
}

impl LocalPolygon {
    fn corners(&self) -> &[Vec3] {
        &self.corners[..self.n as usize]
    }
}

/// A reusable hemi-cube: its delta table and item buffers. One per thread.
#[derive(Debug)]
pub struct Hemicube {
    delta: Arc<DeltaFormFactors>,
    top: ItemBuffer,
    side: ItemBuffer,
    local: Vec<LocalPolygon>,
    accum: Vec<f64>,
    touched: Vec<u32>,
    /// Factors on paths through windows: (chain, item) -> factor.
    mirror_accum: std::collections::HashMap<(u32, u32), f64>,
    /// The factor to empty pixels beyond windows, by chain (the last
    /// call's; see [`Hemicube::sky_through_windows`]).
    sky_through: Vec<(u32, f64)>,
    /// The sky the empty pixels see.
    sky: Option<Sky>,
}

impl Hemicube {
    pub fn new(delta: Arc<DeltaFormFactors>) -> Hemicube {
        let r = delta.resolution();
        Hemicube {
            top: ItemBuffer::new(r, r),
            side: ItemBuffer::new(r, r / 2),
            delta,
            local: Vec::new(),
            accum: Vec::new(),
            touched: Vec::new(),
            mirror_accum: std::collections::HashMap::new(),
            sky_through: Vec::new(),
            sky: None,
        }
    }

    /// The sky its empty pixels see, reported as [`RowSums::sky`]: a
    /// uniform sky costs nothing (`pi L` times [`RowSums::empty`]), another
    /// one a radiance lookup per empty pixel.
    pub fn set_sky(&mut self, sky: Option<Sky>) {
        self.sky = sky;
    }

    /// After [`form_factors_through`](Self::form_factors_through): the
    /// factor to what is empty beyond each window chain, `(chain, F)`
    /// sorted by chain (the sky seen through mirrors and filters, to be
    /// weighted by the chain's attenuation; the sky's radiance is not
    /// looked up there, so it suits a uniform sky).
    pub fn sky_through_windows(&self) -> &[(u32, f64)] {
        &self.sky_through
    }

    pub fn resolution(&self) -> u32 {
        self.delta.resolution()
    }

    /// Form factors from the viewpoint `at` to the items of `scene`,
    /// skipping item `skip` (the point's own patch). Appends `(item, factor)`
    /// pairs sorted by item to `out`; items must be below `n_items`.
    pub fn form_factors(
        &mut self,
        at: &Viewpoint,
        scene: &[Occluder],
        n_items: usize,
        skip: u32,
        out: &mut Vec<(u32, f32)>,
    ) -> RowSums {
        let none = Windows {
            list: &[],
            depth: 0,
        };
        let mut unused = Vec::new();
        self.form_factors_through(at, scene, &none, n_items, skip, out, &mut unused)
    }

    /// As [`form_factors`](Self::form_factors), and also the factors on
    /// paths through mirror and filter windows (up to `windows.depth`
    /// windows deep), appended to `out_windows` as `(chain, item, factor)`
    /// sorted by chain then item; see [`mirror_chain`]. Each visible window
    /// costs one more render of the scene for the faces that see it.
    #[allow(clippy::too_many_arguments)]
    pub fn form_factors_through(
        &mut self,
        at: &Viewpoint,
        scene: &[Occluder],
        windows: &Windows,
        n_items: usize,
        skip: u32,
        out: &mut Vec<(u32, f32)>,
        out_windows: &mut Vec<(u32, u32, f32)>,
    ) -> RowSums {
        let Viewpoint {
            origin,
            frame,
            near,
        } = *at;
        let r = self.resolution();
        self.top.reset(r, r);
        self.side.reset(r, r / 2);
        self.sky_through.clear();
        // Local coordinates of everything facing the point and above its
        // tangent plane.
        self.local.clear();
        for o in scene {
            if o.item == skip {
                continue;
            }
            let Some(item) = seen_as(o, o.normal.dot(origin - o.corners[0])) else {
                continue;
            };
            let mut l = LocalPolygon {
                corners: [Vec3::ZERO; 4],
                n: o.n_corners,
                item,
                faces: 0,
            };
            // Faces the polygon may touch: a face is skipped when every
            // corner is outside one of its frustum planes.
            let mut out = [0x1fu8; 5];
            for k in 0..o.n_corners as usize {
                let p = frame.to_local(o.corners[k] - origin);
                l.corners[k] = p;
                out[0] &= plane_bits(p.x, p.y, p.z, p.z, near);
                out[1] &= plane_bits(p.y, p.z, p.x, p.z, near);
                out[2] &= plane_bits(-p.y, p.z, -p.x, p.z, near);
                out[3] &= plane_bits(-p.x, p.z, p.y, p.z, near);
                out[4] &= plane_bits(p.x, p.z, -p.y, p.z, near);
            }
            l.faces = out
                .iter()
                .enumerate()
                .fold(0u8, |m, (f, &o)| m | (((o == 0) as u8) << f));
            if l.faces != 0 {
                self.local.push(l);
            }
        }
        let top_window = Window {
            left: -1.0,
            right: 1.0,
            bottom: -1.0,
            top: 1.0,
            near,
            width: r,
            height: r,
        };
        let side_window = Window {
            bottom: 0.0,
            height: r / 2,
            ..top_window
        };
        for l in self.local.iter().filter(|l| l.faces & 1 != 0) {
            raster::draw_polygon(&top_window, &mut self.top, l.corners(), l.item);
        }
        if windows.depth > 0 && !windows.list.is_empty() {
            let seen = self.top.items().to_vec();
            self.through_windows(at, None, &top_window, scene, windows, &seen, FaceTable::Top);
        }
        let mut sums = RowSums::default();
        if self.accum.len() < n_items {
            self.accum.resize(n_items, 0.0);
        }
        accumulate(
            self.top.items(),
            &self.delta.top_prefix,
            r as usize,
            &mut self.accum,
            &mut self.touched,
            &mut sums,
        );
        if let Some(sky) = self
            .sky
            .filter(|s| !matches!(s.model, SkyModel::Uniform { .. }))
        {
            let d = 2.0 / r as f32;
            let local = |i: usize, j: usize| {
                Vec3::new(-1.0 + (i as f32 + 0.5) * d, 1.0 - (j as f32 + 0.5) * d, 1.0)
            };
            add_sky(
                self.top.items(),
                self.delta.top(),
                r as usize,
                &sky,
                &frame,
                local,
                &mut sums,
            );
        }
        // The four side faces: (horizontal, up, depth) in local coordinates.
        let maps: [fn(Vec3) -> Vec3; 4] = [
            |p| Vec3::new(p.y, p.z, p.x),
            |p| Vec3::new(-p.y, p.z, -p.x),
            |p| Vec3::new(-p.x, p.z, p.y),
            |p| Vec3::new(p.x, p.z, -p.y),
        ];
        let mut v = [Vec3::ZERO; 4];
        for (f, map) in maps.iter().enumerate() {
            self.side.reset(r, r / 2);
            for l in self.local.iter().filter(|l| l.faces & (2 << f) != 0) {
                let n = l.n as usize;
                for k in 0..n {
                    v[k] = map(l.corners[k]);
                }
                raster::draw_polygon(&side_window, &mut self.side, &v[..n], l.item);
            }
            if windows.depth > 0 && !windows.list.is_empty() {
                let seen = self.side.items().to_vec();
                self.through_windows(
                    at,
                    Some(*map),
                    &side_window,
                    scene,
                    windows,
                    &seen,
                    FaceTable::Side,
                );
            }
            accumulate(
                self.side.items(),
                &self.delta.side_prefix,
                r as usize,
                &mut self.accum,
                &mut self.touched,
                &mut sums,
            );
            if let Some(sky) = self
                .sky
                .filter(|s| !matches!(s.model, SkyModel::Uniform { .. }))
            {
                let d = 2.0 / r as f32;
                // The inverse of `map`: view (h, u, 1) back to local.
                let unmap: [fn(f32, f32) -> Vec3; 4] = [
                    |h, u| Vec3::new(1.0, h, u),
                    |h, u| Vec3::new(-1.0, -h, u),
                    |h, u| Vec3::new(-h, 1.0, u),
                    |h, u| Vec3::new(h, -1.0, u),
                ];
                let unmap = unmap[f];
                let local = |i: usize, j: usize| {
                    unmap(-1.0 + (i as f32 + 0.5) * d, 1.0 - (j as f32 + 0.5) * d)
                };
                let delta = self.delta.side();
                add_sky(
                    self.side.items(),
                    delta,
                    r as usize,
                    &sky,
                    &frame,
                    local,
                    &mut sums,
                );
            }
        }
        if let Some(Sky {
            model: SkyModel::Uniform { radiance },
            ..
        }) = self.sky
        {
            for c in 0..3 {
                sums.sky[c] = std::f64::consts::PI * radiance[c] as f64 * sums.empty;
            }
        }
        self.touched.sort_unstable();
        for &i in &self.touched {
            let f = self.accum[i as usize];
            sums.items += f;
            out.push((i, f as f32));
            self.accum[i as usize] = 0.0;
        }
        self.touched.clear();
        let mut through: Vec<((u32, u32), f64)> = self.mirror_accum.drain().collect();
        through.sort_unstable_by_key(|&(k, _)| k);
        out_windows.extend(through.into_iter().map(|((c, i), f)| (c, i, f as f32)));
        sums
    }

    /// The virtual worlds seen through the windows in one face whose real
    /// item buffer is `seen`.
    #[allow(clippy::too_many_arguments)]
    fn through_windows(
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
}

/// Adds each pixel's delta form factor to the item it sees, a run of equal
/// items at a time (row prefix sums), and the backs' to `sums.back`.
fn accumulate(
    items: &[u32],
    prefix: &[f64],
    width: usize,
    accum: &mut [f64],
    touched: &mut Vec<u32>,
    sums: &mut RowSums,
) {
    for (row, p) in items.chunks(width).zip(prefix.chunks(width + 1)) {
        let mut i = 0;
        while i < width {
            let item = row[i];
            let start = i;
            i += 1;
            while i < width && row[i] == item {
                i += 1;
            }
            let f = p[i] - p[start];
            if item == NO_ITEM {
                sums.empty += f;
                continue;
            }
            if item == BACK_ITEM {
                sums.back += f;
                continue;
            }
            let a = &mut accum[item as usize];
            if *a == 0.0 {
                touched.push(item);
            }
            *a += f;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delta_form_factors_sum_to_one_and_are_symmetric() {
        for r in [4, 10, 50, 100, 150] {
            let d = DeltaFormFactors::new(r);
            let n = r as usize;
            let total: f64 = d.top().iter().map(|&v| v as f64).sum::<f64>()
                + 4.0 * d.side().iter().map(|&v| v as f64).sum::<f64>();
            assert!((total - 1.0).abs() < 1e-5, "r = {r}: {total}");
            for j in 0..n {
                for i in 0..n {
                    let v = d.top()[j * n + i];
                    assert_eq!(v, d.top()[j * n + (n - 1 - i)]);
                    assert_eq!(v, d.top()[(n - 1 - j) * n + i]);
                    assert_eq!(v, d.top()[i * n + j]);
                }
            }
            for j in 0..n / 2 {
                for i in 0..n {
                    assert_eq!(d.side()[j * n + i], d.side()[j * n + (n - 1 - i)]);
                }
            }
            // Unnormalised, the table integrates cos/pi over the hemisphere,
            // so the top face alone is the factor to a unit square at unit
            // height seen from its centre: 4 x B-3(1, 1, 1) = 0.5541...
            let top: f64 = d.top().iter().map(|&v| v as f64).sum();
            if r >= 50 {
                assert!((top - 0.554_06).abs() < 2e-3, "{top}");
            }
        }
    }

    fn closed_box_scene(lo: Vec3, hi: Vec3) -> Vec<Occluder> {
        crate::scene::file::box_faces(lo, hi)
            .into_iter()
            .enumerate()
            .map(|(i, mut f)| {
                f.reverse(); // faces point inwards
                let n = crate::math::polygon_normal(&f).unwrap();
                Occluder {
                    corners: [f[0], f[1], f[2], f[3]],
                    n_corners: 4,
                    normal: n,
                    item: i as u32,
                    two_sided: false,
                }
            })
            .collect()
    }

    #[test]
    fn a_point_inside_a_closed_box_sees_factors_summing_to_one() {
        let scene = closed_box_scene(Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0));
        let delta = Arc::new(DeltaFormFactors::new(64));
        let mut h = Hemicube::new(delta);
        for (k, n) in [
            Vec3::X,
            Vec3::Y,
            -Vec3::Z,
            Vec3::new(1.0, 2.0, -0.5).normalize(),
        ]
        .iter()
        .enumerate()
        {
            let mut out = Vec::new();
            let p = Vec3::new(0.3, 0.7 + 0.1 * k as f32, 1.1);
            let s = h.form_factors(
                &Viewpoint {
                    origin: p,
                    frame: Frame::from_normal(*n),
                    near: 1e-4,
                },
                &scene,
                6,
                NO_ITEM,
                &mut out,
            );
            assert!((s.items - 1.0).abs() < 1e-5, "{s:?}");
            assert_eq!(s.back, 0.0);
            let sum: f64 = out.iter().map(|&(_, f)| f as f64).sum();
            assert!((sum - 1.0).abs() < 1e-5);
            assert!(out.windows(2).all(|w| w[0].0 < w[1].0));
        }
    }

    #[test]
    fn the_back_of_a_one_sided_polygon_occludes_and_is_reported() {
        // From outside the box, looking at it: the box's inward faces are
        // seen from behind.
        let scene = closed_box_scene(Vec3::new(-1.0, -1.0, 1.0), Vec3::new(1.0, 1.0, 3.0));
        let mut h = Hemicube::new(Arc::new(DeltaFormFactors::new(32)));
        let mut out = Vec::new();
        let s = h.form_factors(
            &Viewpoint {
                origin: Vec3::ZERO,
                frame: Frame::from_normal(Vec3::Z),
                near: 1e-4,
            },
            &scene,
            6,
            NO_ITEM,
            &mut out,
        );
        assert!(out.is_empty());
        assert!(s.back > 0.2, "{s:?}");
    }
}
