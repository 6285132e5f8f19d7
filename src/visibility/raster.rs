//! A z-buffer / item-buffer rasteriser for one pinhole frustum.
//!
//! It knows nothing of radiosity: it takes polygons in *view space* (the eye
//! at the origin looking down +z, x right, y up), each with an item id, and
//! fills an [`ItemBuffer`] with the id of the nearest polygon at every pixel
//! centre. The hemi-cube draws its five faces with it, the display draws the
//! camera view, and a GPU back end would implement the same seam: a
//! [`Window`] and view-space polygons in, item ids out.
//!
//! Invariants (tested below): polygons that share an edge cover every pixel
//! centre along it exactly once (fixed-point edge functions with the top-left
//! rule, intersections computed in a canonical edge direction); depth ties are
//! broken towards the smaller item id, so the result does not depend on draw
//! order; nothing nearer than the near plane or outside the window is drawn.

use crate::base::math::Vec3;

/// The id of a pixel that sees nothing.
pub const NO_ITEM: u32 = u32::MAX;

/// Sub-pixel precision of vertex positions: 1/256 pixel.
const SUBPIXEL_BITS: i64 = 8;
const ONE: i64 = 1 << SUBPIXEL_BITS;

/// An off-axis view frustum: the image window spans `[left, right] x
/// [bottom, top]` on the plane z = 1 of view space, divided into `width` x
/// `height` pixels, row 0 at the top. Nothing nearer than `near` is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    pub left: f32,
    pub right: f32,
    pub bottom: f32,
    pub top: f32,
    pub near: f32,
    pub width: u32,
    pub height: u32,
}

impl Window {
    /// The window of pixel sub-rectangle `[x0, x1) x [y0, y1)` of this one,
    /// at `scale` samples per pixel side.
    pub fn sub_window(&self, x0: u32, y0: u32, x1: u32, y1: u32, scale: u32) -> Window {
        let sx = (self.right - self.left) / self.width as f32;
        let sy = (self.top - self.bottom) / self.height as f32;
        Window {
            left: self.left + x0 as f32 * sx,
            right: self.left + x1 as f32 * sx,
            top: self.top - y0 as f32 * sy,
            bottom: self.top - y1 as f32 * sy,
            near: self.near,
            width: (x1 - x0) * scale,
            height: (y1 - y0) * scale,
        }
    }

    /// Point on the z = 1 plane at the centre of pixel `(x, y)`.
    pub fn pixel_centre(&self, x: u32, y: u32) -> (f32, f32) {
        let u = self.left + (x as f32 + 0.5) / self.width as f32 * (self.right - self.left);
        let v = self.top - (y as f32 + 0.5) / self.height as f32 * (self.top - self.bottom);
        (u, v)
    }
}

/// The result of rasterising: the nearest item id and its 1/depth per pixel.
#[derive(Debug, Clone)]
pub struct ItemBuffer {
    width: u32,
    height: u32,
    inv_depth: Vec<f32>,
    items: Vec<u32>,
}

impl ItemBuffer {
    pub fn new(width: u32, height: u32) -> ItemBuffer {
        let n = width as usize * height as usize;
        ItemBuffer {
            width,
            height,
            inv_depth: vec![0.0; n],
            items: vec![NO_ITEM; n],
        }
    }

    /// Resizes if needed and clears to "nothing seen".
    pub fn reset(&mut self, width: u32, height: u32) {
        let n = width as usize * height as usize;
        self.width = width;
        self.height = height;
        self.inv_depth.clear();
        self.inv_depth.resize(n, 0.0);
        self.items.clear();
        self.items.resize(n, NO_ITEM);
    }

    pub fn width(&self) -> u32 {
        self.width
    }
    pub fn height(&self) -> u32 {
        self.height
    }
    /// Item ids, row-major, row 0 at the top.
    pub fn items(&self) -> &[u32] {
        &self.items
    }
    pub fn item(&self, x: u32, y: u32) -> u32 {
        self.items[y as usize * self.width as usize + x as usize]
    }
    /// 1 / view depth of the nearest surface (0 where nothing is seen).
    pub fn inv_depth(&self, x: u32, y: u32) -> f32 {
        self.inv_depth[y as usize * self.width as usize + x as usize]
    }
}

/// Homogeneous clip-space vertex: the window maps to -w <= x, y <= w.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Clip {
    x: f32,
    y: f32,
    w: f32,
}

const MAX_CLIPPED: usize = 16;

/// Draws one convex planar polygon (3 to 8 vertices, view space) with `item`.
/// Non-convex input must be triangulated first.
pub fn draw_polygon(window: &Window, target: &mut ItemBuffer, polygon: &[Vec3], item: u32) {
    debug_assert!(polygon.len() >= 3 && polygon.len() <= 8);
    debug_assert_eq!((target.width, target.height), (window.width, window.height));
    let sx = 2.0 / (window.right - window.left);
    let ox = (window.right + window.left) / (window.right - window.left);
    let sy = 2.0 / (window.top - window.bottom);
    let oy = (window.top + window.bottom) / (window.top - window.bottom);
    let near = window.near;

    let mut buf_a = [Clip {
        x: 0.0,
        y: 0.0,
        w: 0.0,
    }; MAX_CLIPPED];
    let mut n = polygon.len();
    let mut out_or = 0u8;
    let mut out_and = 0x1fu8;
    for (i, v) in polygon.iter().enumerate() {
        let c = Clip {
            x: v.x * sx - ox * v.z,
            y: v.y * sy - oy * v.z,
            w: v.z,
        };
        let code = outcode(c, near);
        out_or |= code;
        out_and &= code;
        buf_a[i] = c;
    }
    if out_and != 0 {
        return; // wholly outside one plane
    }
    let mut buf_b = [Clip {
        x: 0.0,
        y: 0.0,
        w: 0.0,
    }; MAX_CLIPPED];
    let verts: &[Clip] = if out_or == 0 {
        &buf_a[..n]
    } else {
        // Sutherland-Hodgman against the planes that some vertex is outside.
        let (mut src, mut dst) = (&mut buf_a, &mut buf_b);
        for plane in 0..5u8 {
            if out_or & (1 << plane) == 0 {
                continue;
            }
            let dist = |c: Clip| match plane {
                0 => c.w - near,
                1 => c.w - c.x,
                2 => c.w + c.x,
                3 => c.w - c.y,
                _ => c.w + c.y,
            };
            let mut m = 0;
            for i in 0..n {
                let a = src[i];
                let b = src[(i + 1) % n];
                let da = dist(a);
                let db = dist(b);
                if da >= 0.0 && m < MAX_CLIPPED {
                    dst[m] = a;
                    m += 1;
                }
                if (da >= 0.0) != (db >= 0.0) && m < MAX_CLIPPED {
                    dst[m] = intersect(a, da, b, db);
                    m += 1;
                }
            }
            n = m;
            if n < 3 {
                return;
            }
            std::mem::swap(&mut src, &mut dst);
        }
        &src[..n]
    };

    // To screen space: fixed-point positions and 1/w.
    let w = window.width as f32;
    let h = window.height as f32;
    let mut xs = [0i64; MAX_CLIPPED];
    let mut ys = [0i64; MAX_CLIPPED];
    let mut iw = [0f32; MAX_CLIPPED];
    for (i, c) in verts.iter().enumerate() {
        let inv = 1.0 / c.w;
        let px = (c.x * inv + 1.0) * 0.5 * w;
        let py = (1.0 - c.y * inv) * 0.5 * h;
        // Round to the sub-pixel grid (the window keeps px, py >= 0 up to
        // rounding; the same input always snaps to the same point).
        xs[i] = (px * ONE as f32 + 0.5) as i64;
        ys[i] = (py * ONE as f32 + 0.5) as i64;
        iw[i] = inv;
    }
    convex(target, &xs[..n], &ys[..n], &iw[..n], item);
}

fn outcode(c: Clip, near: f32) -> u8 {
    ((c.w < near) as u8)
        | (((c.x > c.w) as u8) << 1)
        | (((c.x < -c.w) as u8) << 2)
        | (((c.y > c.w) as u8) << 3)
        | (((c.y < -c.w) as u8) << 4)
}

/// The crossing point of edge a-b with a plane, computed from the endpoint
/// that sorts first so that both polygons sharing the edge get the same bits.
fn intersect(a: Clip, da: f32, b: Clip, db: f32) -> Clip {
    let (p, dp, q, dq) = if (a.x, a.y, a.w) <= (b.x, b.y, b.w) {
        (a, da, b, db)
    } else {
        (b, db, a, da)
    };
    let t = dp / (dp - dq);
    Clip {
        x: p.x + (q.x - p.x) * t,
        y: p.y + (q.y - p.y) * t,
        w: p.w + (q.w - p.w) * t,
    }
}

#[inline]
fn is_top_left(dx: i64, dy: i64) -> bool {
    dy < 0 || (dy == 0 && dx > 0)
}

/// floor(a / b) for b > 0.
#[inline]
fn floor_div(a: i64, b: i64) -> i64 {
    a.div_euclid(b)
}

/// ceil(a / b) for b > 0.
#[inline]
fn ceil_div(a: i64, b: i64) -> i64 {
    -(-a).div_euclid(b)
}

/// Scan-converts a convex polygon in fixed-point screen coordinates: for
/// each pixel row, the span of pixel centres where every edge function is
/// non-negative (with the top-left bias) is found exactly in integers, then
/// depth-tested pixel by pixel.
fn convex(target: &mut ItemBuffer, xs: &[i64], ys: &[i64], iw: &[f32], item: u32) {
    let area = twice_area(xs, ys);
    if area == 0 {
        return;
    }
    let edges = Edges::new(xs, ys, area);
    let width = target.width as i64;
    let height = target.height as i64;
    let (min_y, max_y) = ys
        .iter()
        .fold((i64::MAX, i64::MIN), |(lo, hi), &y| (lo.min(y), hi.max(y)));
    let py0 = ceil_div(min_y - ONE / 2, ONE).max(0);
    let py1 = floor_div(max_y - ONE / 2, ONE).min(height - 1);
    if py0 > py1 {
        return;
    }
    let Some(plane) = DepthPlane::new(xs, ys, iw) else {
        return;
    };
    let dz_px = (plane.dzdx * ONE as f64) as f32;
    let mut spans = Spans::new(&edges, py0 * ONE + ONE / 2);
    for py in py0..=py1 {
        let cy = py * ONE + ONE / 2;
        let (lo, hi) = spans.next_row(&edges, width);
        if lo > hi {
            continue;
        }
        let cx = lo * ONE + ONE / 2;
        let z_start = plane.at(cx, cy);
        fill_span(target, py, (lo, hi), z_start, dz_px, item);
    }
}

/// A convex polygon's edges (a -> b) in positive winding order, zero-length
/// ones dropped: what each row's span is bounded by.
struct Edges {
    ex: [i64; MAX_CLIPPED],
    ey: [i64; MAX_CLIPPED],
    edx: [i64; MAX_CLIPPED],
    edy: [i64; MAX_CLIPPED],
    bias: [i64; MAX_CLIPPED],
    n: usize,
}

impl Edges {
    /// The edges of the polygon `xs, ys` of twice signed area `area` (not
    /// zero), made positive in winding.
    #[inline]
    fn new(xs: &[i64], ys: &[i64], area: i64) -> Edges {
        let n = xs.len();
        let mut e = Edges {
            ex: [0i64; MAX_CLIPPED],
            ey: [0i64; MAX_CLIPPED],
            edx: [0i64; MAX_CLIPPED],
            edy: [0i64; MAX_CLIPPED],
            bias: [0i64; MAX_CLIPPED],
            n: 0,
        };
        let mut m = 0;
        for k in 0..n {
            let (a, b) = if area > 0 {
                (k, (k + 1) % n)
            } else {
                ((k + 1) % n, k)
            };
            // Clipping and snapping can repeat a vertex: a zero-length edge
            // bounds nothing.
            if xs[a] == xs[b] && ys[a] == ys[b] {
                continue;
            }
            e.ex[m] = xs[a];
            e.ey[m] = ys[a];
            // Our y runs down, so a positive shoelace area is clockwise on
            // screen; the edge function below is positive inside for it.
            e.edx[m] = xs[b] - xs[a];
            e.edy[m] = ys[b] - ys[a];
            e.bias[m] = if is_top_left(e.edx[m], e.edy[m]) {
                0
            } else {
                -1
            };
            m += 1;
        }
        e.n = m;
        e
    }
}

/// Twice the signed (shoelace) area of the polygon `xs, ys`.
#[inline]
fn twice_area(xs: &[i64], ys: &[i64]) -> i64 {
    let n = xs.len();
    let mut area = 0i64;
    for k in 0..n {
        let l = (k + 1) % n;
        area += xs[k] * ys[l] - xs[l] * ys[k];
    }
    area
}

/// 1/w as an affine function of the screen position (fixed-point units).
struct DepthPlane {
    x0: f64,
    y0: f64,
    z0: f64,
    dzdx: f64,
    dzdy: f64,
}

impl DepthPlane {
    /// From the polygon's widest-spread corner triple; `None` when that
    /// triple is degenerate.
    #[inline]
    fn new(xs: &[i64], ys: &[i64], iw: &[f32]) -> Option<DepthPlane> {
        let n = xs.len();
        let (mut best, mut tri) = (0i64, (0, 1, 2));
        for k in 1..n - 1 {
            let a2 = ((xs[k] - xs[0]) * (ys[k + 1] - ys[0])
                - (ys[k] - ys[0]) * (xs[k + 1] - xs[0]))
                .abs();
            if a2 > best {
                best = a2;
                tri = (0, k, k + 1);
            }
        }
        let (i0, i1, i2) = tri;
        let (x0, y0, z0) = (xs[i0] as f64, ys[i0] as f64, iw[i0] as f64);
        let (x1, y1, z1) = (xs[i1] as f64, ys[i1] as f64, iw[i1] as f64);
        let (x2, y2, z2) = (xs[i2] as f64, ys[i2] as f64, iw[i2] as f64);
        let det = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
        if det == 0.0 {
            return None;
        }
        let dzdx = ((z1 - z0) * (y2 - y0) - (z2 - z0) * (y1 - y0)) / det;
        let dzdy = ((x1 - x0) * (z2 - z0) - (x2 - x0) * (z1 - z0)) / det;
        Some(DepthPlane {
            x0,
            y0,
            z0,
            dzdx,
            dzdy,
        })
    }

    /// 1/w at the screen position (`cx`, `cy`).
    #[inline]
    fn at(&self, cx: i64, cy: i64) -> f32 {
        (self.z0 + self.dzdx * (cx as f64 - self.x0) + self.dzdy * (cy as f64 - self.y0)) as f32
    }
}

/// Each edge's bound on the row's span, stepped row by row: a sloped edge
/// bounds it by floor(c / |dy|), where c = dx (cy - ay) + dy ax + bias grows
/// by dx ONE per row, kept exactly as a quotient and remainder (no division
/// in the loop); a flat edge by the sign of c. The edges are split by the
/// side of the span they bound.
struct Spans {
    q: [i64; MAX_CLIPPED],
    r: [i64; MAX_CLIPPED],
    dq: [i64; MAX_CLIPPED],
    dr: [i64; MAX_CLIPPED],
    flat_c: [i64; MAX_CLIPPED],
    left: [usize; MAX_CLIPPED],
    right: [usize; MAX_CLIPPED],
    flat: [usize; MAX_CLIPPED],
    nl: usize,
    nr: usize,
    nf: usize,
}

impl Spans {
    /// The edges' bounds at the first row, whose pixel centres are at `cy0`.
    #[inline]
    fn new(e: &Edges, cy0: i64) -> Spans {
        let mut s = Spans {
            q: [0i64; MAX_CLIPPED],
            r: [0i64; MAX_CLIPPED],
            dq: [0i64; MAX_CLIPPED],
            dr: [0i64; MAX_CLIPPED],
            flat_c: [0i64; MAX_CLIPPED],
            left: [0usize; MAX_CLIPPED],
            right: [0usize; MAX_CLIPPED],
            flat: [0usize; MAX_CLIPPED],
            nl: 0,
            nr: 0,
            nf: 0,
        };
        for k in 0..e.n {
            let c = e.edx[k] * (cy0 - e.ey[k]) + e.edy[k] * e.ex[k] + e.bias[k];
            let step = e.edx[k] * ONE;
            let m = e.edy[k].abs();
            if m == 0 {
                s.flat_c[k] = c;
                continue;
            }
            s.q[k] = floor_div(c, m);
            s.r[k] = c - s.q[k] * m;
            s.dq[k] = floor_div(step, m);
            s.dr[k] = step - s.dq[k] * m;
        }
        for k in 0..e.n {
            match e.edy[k].signum() {
                1 => {
                    s.right[s.nr] = k;
                    s.nr += 1;
                }
                -1 => {
                    s.left[s.nl] = k;
                    s.nl += 1;
                }
                _ => {
                    s.flat[s.nf] = k;
                    s.nf += 1;
                }
            }
        }
        s
    }

    /// The span [lo, hi] of this row's pixel columns (within `width`) whose
    /// centres x = px ONE + ONE/2 satisfy every edge: x <= c/dy (dy > 0) or
    /// x >= -c/|dy| (dy < 0); then steps every bound to the next row.
    #[inline]
    fn next_row(&mut self, e: &Edges, width: i64) -> (i64, i64) {
        let mut lo = 0i64;
        let mut hi = width - 1;
        for &k in &self.right[..self.nr] {
            hi = hi.min((self.q[k] - ONE / 2) >> SUBPIXEL_BITS);
            step(
                &mut self.q[k],
                &mut self.r[k],
                self.dq[k],
                self.dr[k],
                e.edy[k],
            );
        }
        for &k in &self.left[..self.nl] {
            lo = lo.max(-((ONE / 2 + self.q[k]) >> SUBPIXEL_BITS));
            step(
                &mut self.q[k],
                &mut self.r[k],
                self.dq[k],
                self.dr[k],
                -e.edy[k],
            );
        }
        for &k in &self.flat[..self.nf] {
            if self.flat_c[k] < 0 {
                hi = -1;
            }
            self.flat_c[k] += e.edx[k] * ONE;
        }
        (lo, hi)
    }
}

/// Steps a bound's quotient `q` and remainder `r` (divisor `m`) by one row.
#[inline]
fn step(q: &mut i64, r: &mut i64, dq: i64, dr: i64, m: i64) {
    *q += dq;
    *r += dr;
    if *r >= m {
        *q += 1;
        *r -= m;
    }
}

/// Depth-tests the pixels `lo..=hi` of row `py` against `item`, whose 1/w
/// is `z_start` at `lo` and grows by `dz_px` a pixel (nearer wins, ties to
/// the lower item).
#[inline]
fn fill_span(
    target: &mut ItemBuffer,
    py: i64,
    (lo, hi): (i64, i64),
    z_start: f32,
    dz_px: f32,
    item: u32,
) {
    let base = py as usize * target.width as usize;
    let depth = &mut target.inv_depth[base + lo as usize..=base + hi as usize];
    let items = &mut target.items[base + lo as usize..=base + hi as usize];
    for (i, (d, it)) in depth.iter_mut().zip(items.iter_mut()).enumerate() {
        let z = z_start + dz_px * i as f32;
        if z > *d || (z == *d && item < *it) {
            *d = z;
            *it = item;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn window(n: u32) -> Window {
        Window {
            left: -1.0,
            right: 1.0,
            bottom: -1.0,
            top: 1.0,
            near: 1e-3,
            width: n,
            height: n,
        }
    }

    fn count(buf: &ItemBuffer, item: u32) -> usize {
        buf.items().iter().filter(|&&i| i == item).count()
    }

    #[test]
    fn a_full_screen_quad_covers_every_pixel() {
        let w = window(16);
        let mut b = ItemBuffer::new(16, 16);
        let q = [
            Vec3::new(-5.0, -5.0, 2.0),
            Vec3::new(5.0, -5.0, 2.0),
            Vec3::new(5.0, 5.0, 2.0),
            Vec3::new(-5.0, 5.0, 2.0),
        ];
        draw_polygon(&w, &mut b, &q, 7);
        assert_eq!(count(&b, 7), 256);
        assert!((b.inv_depth(3, 4) - 0.5).abs() < 1e-6);
    }

    #[test]
    fn shared_edges_cover_each_pixel_exactly_once() {
        // A fan of triangles around an off-centre point, tiling a square
        // exactly; with the top-left rule no pixel is missed or doubled.
        let n = 37;
        let w = window(n);
        let c = Vec3::new(0.123, -0.271, 1.0);
        let ring = [
            Vec3::new(-0.9, -0.8, 1.0),
            Vec3::new(0.3, -0.95, 1.0),
            Vec3::new(0.85, -0.7, 1.0),
            Vec3::new(0.9, 0.2, 1.0),
            Vec3::new(0.7, 0.9, 1.0),
            Vec3::new(-0.2, 0.75, 1.0),
            Vec3::new(-0.95, 0.1, 1.0),
        ];
        let mut total = ItemBuffer::new(n, n);
        let mut coverage = vec![0u32; (n * n) as usize];
        for i in 0..ring.len() {
            let mut b = ItemBuffer::new(n, n);
            draw_polygon(
                &w,
                &mut b,
                &[c, ring[i], ring[(i + 1) % ring.len()]],
                i as u32,
            );
            for (k, &it) in b.items().iter().enumerate() {
                if it != NO_ITEM {
                    coverage[k] += 1;
                }
            }
            draw_polygon(
                &w,
                &mut total,
                &[c, ring[i], ring[(i + 1) % ring.len()]],
                i as u32,
            );
        }
        assert!(coverage.iter().all(|&c| c <= 1), "a pixel was drawn twice");
        // Pixel centres inside the ring's convex hull are all covered.
        let mut whole = ItemBuffer::new(n, n);
        draw_polygon(&w, &mut whole, &ring, 0);
        let covered = coverage.iter().filter(|&&c| c == 1).count();
        assert_eq!(covered, count(&whole, 0));
    }

    #[test]
    fn nearer_polygons_win_and_ties_go_to_the_smaller_id() {
        let w = window(8);
        let quad = |z: f32| {
            [
                Vec3::new(-z, -z, z),
                Vec3::new(z, -z, z),
                Vec3::new(z, z, z),
                Vec3::new(-z, z, z),
            ]
        };
        for order in [[0usize, 1], [1, 0]] {
            let mut b = ItemBuffer::new(8, 8);
            let polys = [(quad(2.0), 5u32), (quad(3.0), 3u32)];
            for &k in &order {
                draw_polygon(&w, &mut b, &polys[k].0, polys[k].1);
            }
            assert_eq!(count(&b, 5), 64);
            let mut b = ItemBuffer::new(8, 8);
            for &k in &order {
                draw_polygon(&w, &mut b, &quad(2.0), [9, 4][k]);
            }
            assert_eq!(count(&b, 4), 64);
        }
    }

    #[test]
    fn near_plane_clipping_keeps_the_visible_part() {
        // A floor-like quad from behind the eye to far ahead, below the eye:
        // it covers exactly the lower half of the window.
        let n = 32;
        let w = window(n);
        let mut b = ItemBuffer::new(n, n);
        let q = [
            Vec3::new(-100.0, -1.0, -50.0),
            Vec3::new(100.0, -1.0, -50.0),
            Vec3::new(100.0, -1.0, 1000.0),
            Vec3::new(-100.0, -1.0, 1000.0),
        ];
        draw_polygon(&w, &mut b, &q, 1);
        for y in 0..n {
            for x in 0..n {
                let expect = y >= n / 2 && {
                    // The far edge at z = 1000 is at y = -0.001: rows strictly
                    // below the centre line are covered.
                    true
                };
                assert_eq!(b.item(x, y) == 1, expect, "pixel {x},{y}");
            }
        }
        // Wholly behind the eye: nothing.
        let mut b = ItemBuffer::new(n, n);
        let behind: Vec<Vec3> = q
            .iter()
            .map(|v| Vec3::new(v.x, v.y, -1.0 - v.z.abs()))
            .collect();
        draw_polygon(&w, &mut b, &behind, 2);
        assert_eq!(count(&b, 2), 0);
    }

    #[test]
    fn coverage_of_a_square_matches_its_area() {
        // A square of side 0.5 (a quarter of the window's width) covers
        // about 1/16 of the pixels, to within one pixel row per side.
        let n = 200;
        let w = window(n);
        let mut b = ItemBuffer::new(n, n);
        let s = [
            Vec3::new(0.1, 0.1, 1.0),
            Vec3::new(0.6, 0.1, 1.0),
            Vec3::new(0.6, 0.6, 1.0),
            Vec3::new(0.1, 0.6, 1.0),
        ];
        draw_polygon(&w, &mut b, &s, 0);
        assert_eq!(count(&b, 0), 50 * 50);
    }

    #[test]
    fn sub_windows_tile_the_window() {
        let w = window(8);
        let s = w.sub_window(2, 3, 4, 5, 4);
        assert_eq!((s.width, s.height), (8, 8));
        assert!((s.left - (-0.5)).abs() < 1e-6 && (s.right - 0.0).abs() < 1e-6);
        assert!((s.top - 0.25).abs() < 1e-6 && (s.bottom - (-0.25)).abs() < 1e-6);
    }

    #[test]
    fn repeated_vertices_after_clipping_do_not_empty_a_polygon() {
        // A hemi-cube side face: the polygon touches the eye's plane (depth
        // 0), so clipping at the near and top planes repeats a vertex.
        let w = Window {
            left: -1.0,
            right: 1.0,
            bottom: 0.0,
            top: 1.0,
            near: 1e-6,
            width: 16,
            height: 8,
        };
        let mut b = ItemBuffer::new(16, 8);
        let q = [
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 2.0),
            Vec3::new(0.0, 1.0, 2.0),
        ];
        draw_polygon(&w, &mut b, &q, 3);
        // Visible where up/depth <= 1 and x/depth in [0, 1/2]: rows 0..4
        // (up/depth from 1 down to 1/2), a triangle-ish wedge on the right.
        assert!(count(&b, 3) > 10, "{}", count(&b, 3));
        assert!((0..16).all(|x| b.item(x, 7) != 3));
    }
}
