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
//!
//! This file holds the buffer and window types, the entry [`draw_polygon`]
//! and the clipping to the frustum; the scan conversion of the clipped,
//! snapped polygon is in `convex`.

mod convex;

use crate::base::math::Vec3;

use convex::convex;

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
