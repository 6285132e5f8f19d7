//! Pass 2, the postprocess: the view-dependent image of a [`Solution`].
//!
//! For each image sample the visible element is found by z-buffering the
//! mesh at the supersampled resolution (the [`raster`](crate::raster) item
//! buffer, drawn in horizontal bands in parallel); its diffuse intensity is
//! the Gouraud (bilinear on quads, barycentric on triangles) interpolation of
//! the vertex radiosities, shown as radiance L = B / pi. Emitters are part of
//! B (B = E + rho H), so they show their emitted radiance.
//!
//! Pixels whose samples see both an emitter and something else are rendered
//! again at `edge_spp`: a pixel's true value exceeds 1 as soon as a few
//! percent of it sees the light, so clamped-error metrics and the eye are
//! dominated by those outline pixels.
//!
//! The backs of one-sided surfaces are black; the back of a two-sided pair
//! is skipped (its twin faces the camera).

use std::time::Instant;

use rayon::prelude::*;

use crate::camera::{Camera, View};
use crate::color::Rgb;
use crate::error::Result;
use crate::image::Image;
use crate::math::{Frame, Vec3};
use crate::progress::Progress;
use crate::radiosity::Solution;
use crate::raster::{self, ItemBuffer, Window, NO_ITEM};
use crate::settings::{grid_side, RenderSettings};

/// Item id for the back of a one-sided element (black).
const BACK: u32 = u32::MAX - 1;
/// Pixel rows per parallel band.
const BAND_ROWS: u32 = 8;
/// Side of a screen tile in the refinement pass's bins, pixels.
const TILE: u32 = 16;

/// How much of a pixel's samples saw an emitter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Coverage {
    None,
    Partial,
    Full,
}

/// How the render went.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RenderReport {
    pub width: u32,
    pub height: u32,
    pub spp: u32,
    /// Pixels re-rendered at `edge_spp` because they straddle an emitter's
    /// outline.
    pub refined_pixels: usize,
    pub edge_spp: u32,
    pub seconds: f64,
}

/// An element ready for interpolation: its plane, a 2-D frame in it, and its
/// corners in that frame.
#[derive(Clone, Copy)]
struct DisplayElement {
    normal: Vec3,
    origin: Vec3,
    frame: Frame,
    corners: [[f32; 2]; 4],
    vertices: [u32; 4],
    quad: bool,
    emitter: bool,
}

/// Renders the diffuse solution as seen by `camera`.
pub fn render(
    solution: &Solution,
    camera: &Camera,
    settings: &RenderSettings,
    progress: &dyn Progress,
) -> Result<(Image, RenderReport)> {
    settings.validate()?;
    camera.validate(&crate::error::Location::file(""))?;
    let t0 = Instant::now();
    let r = Renderer::new(solution, camera.view());
    let s = grid_side(settings.spp).unwrap_or(1);
    let (w, h) = (camera.width, camera.height);
    let window = r.window();
    // Bands of at most ~4M samples each (and at most BAND_ROWS rows).
    let band_rows = ((4 << 20) / (w as u64 * (s * s) as u64)).clamp(1, BAND_ROWS as u64) as u32;
    let n_bands = h.div_ceil(band_rows);
    progress.start("render", n_bands as u64);
    // Pass 1: every pixel at spp.
    let bands: Vec<(Vec<Rgb>, Vec<Coverage>)> = (0..n_bands)
        .into_par_iter()
        .map(|band| {
            let y0 = band * band_rows;
            let y1 = (y0 + band_rows).min(h);
            let win = window.sub_window(0, y0, w, y1, s);
            let mut buf = ItemBuffer::new(win.width, win.height);
            r.draw_all(&win, &mut buf, None);
            let mut pixels = Vec::with_capacity((w * (y1 - y0)) as usize);
            let mut mixed = Vec::with_capacity(pixels.capacity());
            for py in 0..(y1 - y0) {
                for px in 0..w {
                    let (sum, emitters, n) = r.shade_block(&win, &buf, px * s, py * s, s);
                    pixels.push(sum / n as f32);
                    mixed.push(match emitters {
                        0 => Coverage::None,
                        e if e == n => Coverage::Full,
                        _ => Coverage::Partial,
                    });
                }
            }
            progress.advance(1);
            (pixels, mixed)
        })
        .collect();
    progress.finish();
    let mut image = Image::new(w, h);
    let mut coverage = Vec::with_capacity((w * h) as usize);
    for (band, (pixels, cov)) in bands.into_iter().enumerate() {
        let y0 = band as u32 * band_rows;
        for (k, p) in pixels.into_iter().enumerate() {
            image.set(k as u32 % w, y0 + k as u32 / w, p);
        }
        coverage.extend(cov);
    }
    // A pixel may see a sliver of an emitter that none of its samples hit:
    // refine every pixel that is not wholly emitter and is partial or next
    // to a pixel where an emitter was seen.
    let mut refine = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let c = coverage[(y * w + x) as usize];
            let near_emitter = c == Coverage::Partial
                || (c == Coverage::None && {
                    let (x0, x1) = (x.saturating_sub(1), (x + 1).min(w - 1));
                    let (y0, y1) = (y.saturating_sub(1), (y + 1).min(h - 1));
                    (y0..=y1).any(|yy| {
                        (x0..=x1).any(|xx| coverage[(yy * w + xx) as usize] != Coverage::None)
                    })
                });
            if near_emitter {
                refine.push((x, y));
            }
        }
    }
    // Pass 2: emitter outlines at edge_spp.
    let es = if settings.edge_spp > settings.spp {
        grid_side(settings.edge_spp).unwrap_or(0)
    } else {
        0
    };
    if es > 0 && !refine.is_empty() {
        let bins = r.bins(w, h);
        let tiles_x = w.div_ceil(TILE);
        let refined: Vec<Rgb> = refine
            .par_iter()
            .map_init(
                || ItemBuffer::new(es, es),
                |buf, &(x, y)| {
                    let win = window.sub_window(x, y, x + 1, y + 1, es);
                    buf.reset(es, es);
                    let tile = &bins[((y / TILE) * tiles_x + x / TILE) as usize];
                    r.draw_all(&win, buf, Some(tile));
                    let (sum, _, n) = r.shade_block(&win, buf, 0, 0, es);
                    sum / n as f32
                },
            )
            .collect();
        for (&(x, y), v) in refine.iter().zip(refined) {
            image.set(x, y, v);
        }
    }
    let report = RenderReport {
        width: w,
        height: h,
        spp: settings.spp,
        refined_pixels: if es > 0 { refine.len() } else { 0 },
        edge_spp: if es > 0 { settings.edge_spp } else { 0 },
        seconds: t0.elapsed().as_secs_f64(),
    };
    Ok((image, report))
}

struct Renderer<'a> {
    solution: &'a Solution,
    view: View,
    /// Mesh vertices in view coordinates.
    view_positions: Vec<Vec3>,
    elements: Vec<DisplayElement>,
    /// Item drawn for each element: its index, BACK, or NO_ITEM (skipped).
    items: Vec<u32>,
    near: f32,
}

impl<'a> Renderer<'a> {
    fn new(solution: &'a Solution, view: View) -> Renderer<'a> {
        let mesh = solution.mesh();
        let view_positions: Vec<Vec3> = mesh.positions().iter().map(|&p| view.to_view(p)).collect();
        let mut elements = Vec::with_capacity(mesh.elements().len());
        let mut items = Vec::with_capacity(mesh.elements().len());
        for (e, el) in mesh.elements().iter().enumerate() {
            let surface = mesh.surface_of(e);
            let normal = surface.normal;
            let frame = Frame::from_normal(normal);
            let origin = mesh.positions()[el.vertices[0] as usize];
            let mut corners = [[0f32; 2]; 4];
            for (k, &v) in el.vertex_ids().iter().enumerate() {
                let d = mesh.positions()[v as usize] - origin;
                corners[k] = [d.dot(frame.t), d.dot(frame.b)];
            }
            let facing = normal.dot(view.eye - origin) > 0.0;
            items.push(if facing {
                e as u32
            } else if surface.two_sided {
                NO_ITEM
            } else {
                BACK
            });
            elements.push(DisplayElement {
                normal,
                origin,
                frame,
                corners,
                vertices: el.vertices,
                quad: el.n_vertices() == 4,
                emitter: !surface.is_back && mesh.material_of(e).is_emitter(),
            });
        }
        Renderer {
            solution,
            view,
            view_positions,
            elements,
            items,
            near: mesh.diagonal() * 1e-6,
        }
    }

    fn window(&self) -> Window {
        Window {
            left: -self.view.half_width,
            right: self.view.half_width,
            bottom: -self.view.half_height,
            top: self.view.half_height,
            near: self.near,
            width: self.view.width,
            height: self.view.height,
        }
    }

    /// Draws all elements (or those listed) into `buf`.
    fn draw_all(&self, win: &Window, buf: &mut ItemBuffer, only: Option<&[u32]>) {
        let mesh = self.solution.mesh();
        let mut v = [Vec3::ZERO; 4];
        let mut draw = |e: usize| {
            let item = self.items[e];
            if item == NO_ITEM {
                return;
            }
            let el = &mesh.elements()[e];
            let n = el.n_vertices();
            for k in 0..n {
                v[k] = self.view_positions[el.vertices[k] as usize];
            }
            raster::draw_polygon(win, buf, &v[..n], item);
        };
        match only {
            Some(list) => list.iter().for_each(|&e| draw(e as usize)),
            None => (0..mesh.elements().len()).for_each(draw),
        }
    }

    /// Sum of the radiance of the `s x s` samples at `(x0, y0)` in `buf`, the
    /// number of those that see an emitter, and the sample count.
    fn shade_block(
        &self,
        win: &Window,
        buf: &ItemBuffer,
        x0: u32,
        y0: u32,
        s: u32,
    ) -> (Rgb, u32, u32) {
        let mut sum = Rgb::BLACK;
        let mut emitters = 0;
        for y in y0..y0 + s {
            for x in x0..x0 + s {
                let item = buf.item(x, y);
                if item == NO_ITEM || item == BACK {
                    continue;
                }
                let (u, v) = win.pixel_centre(x, y);
                let dir = self.view.forward + self.view.right * u + self.view.up * v;
                let el = &self.elements[item as usize];
                if el.emitter {
                    emitters += 1;
                }
                sum += self.radiance(el, dir);
            }
        }
        (sum, emitters, s * s)
    }

    /// Gouraud-interpolated radiance of element `el` where the ray `dir` from
    /// the eye meets its plane.
    fn radiance(&self, el: &DisplayElement, dir: Vec3) -> Rgb {
        let denom = el.normal.dot(dir);
        let t = if denom != 0.0 {
            el.normal.dot(el.origin - self.view.eye) / denom
        } else {
            0.0
        };
        let d = self.view.eye + dir * t - el.origin;
        let p = [d.dot(el.frame.t), d.dot(el.frame.b)];
        let b = self.solution.vertex_radiosity();
        let at = |k: usize| b[el.vertices[k] as usize];
        let bsum = if el.quad {
            let (u, v) = inverse_bilinear(p, &el.corners);
            at(0) * ((1.0 - u) * (1.0 - v))
                + at(1) * (u * (1.0 - v))
                + at(2) * (u * v)
                + at(3) * ((1.0 - u) * v)
        } else {
            let w = barycentric(p, &el.corners);
            at(0) * w[0] + at(1) * w[1] + at(2) * w[2]
        };
        bsum * std::f32::consts::FRAC_1_PI
    }

    /// Element ids per screen tile, by the elements' projected bounds.
    fn bins(&self, w: u32, h: u32) -> Vec<Vec<u32>> {
        let mesh = self.solution.mesh();
        let (tx, ty) = (w.div_ceil(TILE), h.div_ceil(TILE));
        let mut bins = vec![Vec::new(); (tx * ty) as usize];
        let win = self.window();
        for (e, el) in mesh.elements().iter().enumerate() {
            if self.items[e] == NO_ITEM {
                continue;
            }
            let mut lo = [f32::INFINITY; 2];
            let mut hi = [f32::NEG_INFINITY; 2];
            let mut all_in_front = true;
            for &v in el.vertex_ids() {
                let p = self.view_positions[v as usize];
                if p.z <= self.near {
                    all_in_front = false;
                    break;
                }
                let sx = (p.x / p.z - win.left) / (win.right - win.left) * w as f32;
                let sy = (win.top - p.y / p.z) / (win.top - win.bottom) * h as f32;
                lo = [lo[0].min(sx), lo[1].min(sy)];
                hi = [hi[0].max(sx), hi[1].max(sy)];
            }
            let (x0, x1, y0, y1) = if all_in_front {
                if hi[0] < 0.0 || hi[1] < 0.0 || lo[0] > w as f32 || lo[1] > h as f32 {
                    continue;
                }
                let c = |v: f32, n: u32| ((v.max(0.0) as u32) / TILE).min(n - 1);
                (
                    c(lo[0] - 1.0, tx),
                    c(hi[0] + 1.0, tx),
                    c(lo[1] - 1.0, ty),
                    c(hi[1] + 1.0, ty),
                )
            } else {
                (0, tx - 1, 0, ty - 1)
            };
            for y in y0..=y1 {
                for x in x0..=x1 {
                    bins[(y * tx + x) as usize].push(e as u32);
                }
            }
        }
        bins
    }
}

/// Barycentric weights of `p` in the triangle `c[0..3]`, clamped to it.
fn barycentric(p: [f32; 2], c: &[[f32; 2]; 4]) -> [f32; 3] {
    let cross = |a: [f32; 2], b: [f32; 2]| a[0] * b[1] - a[1] * b[0];
    let sub = |a: [f32; 2], b: [f32; 2]| [a[0] - b[0], a[1] - b[1]];
    let area = cross(sub(c[1], c[0]), sub(c[2], c[0]));
    if area == 0.0 {
        return [1.0 / 3.0; 3];
    }
    let w1 = cross(sub(p, c[0]), sub(c[2], c[0])) / area;
    let w2 = cross(sub(c[1], c[0]), sub(p, c[0])) / area;
    let w1 = w1.clamp(0.0, 1.0);
    let w2 = w2.clamp(0.0, 1.0 - w1);
    [1.0 - w1 - w2, w1, w2]
}

/// The bilinear coordinates `(u, v)` of `p` in the quad `c` (corners at
/// (0,0), (1,0), (1,1), (0,1)), clamped to [0, 1].
fn inverse_bilinear(p: [f32; 2], c: &[[f32; 2]; 4]) -> (f32, f32) {
    let cross = |a: [f32; 2], b: [f32; 2]| a[0] * b[1] - a[1] * b[0];
    let e = [c[1][0] - c[0][0], c[1][1] - c[0][1]];
    let f = [c[3][0] - c[0][0], c[3][1] - c[0][1]];
    let g = [
        c[0][0] - c[1][0] + c[2][0] - c[3][0],
        c[0][1] - c[1][1] + c[2][1] - c[3][1],
    ];
    let h = [p[0] - c[0][0], p[1] - c[0][1]];
    let k2 = cross(g, f);
    let k1 = cross(e, f) + cross(h, g);
    let k0 = cross(h, e);
    let scale = cross(e, f).abs().max(f32::MIN_POSITIVE);
    let v = if k2.abs() < 1e-5 * scale {
        // A parallelogram: the equation in v is linear.
        if k1 == 0.0 {
            0.0
        } else {
            -k0 / k1
        }
    } else {
        let disc = (k1 * k1 - 4.0 * k0 * k2).max(0.0).sqrt();
        let v1 = (-k1 - disc) / (2.0 * k2);
        let v2 = (-k1 + disc) / (2.0 * k2);
        if (-0.01..=1.01).contains(&v1) {
            v1
        } else {
            v2
        }
    };
    let den = [e[0] + g[0] * v, e[1] + g[1] * v];
    let u = if den[0].abs() > den[1].abs() {
        (h[0] - f[0] * v) / den[0]
    } else if den[1] != 0.0 {
        (h[1] - f[1] * v) / den[1]
    } else {
        0.0
    };
    (u.clamp(0.0, 1.0), v.clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_bilinear_inverts_the_bilinear_map() {
        let quads = [
            [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]],
            [[0.0, 0.0], [3.0, 0.0], [2.5, 2.0], [0.5, 2.0]],
            [[0.0, 0.0], [1.0, 0.2], [1.3, 1.1], [-0.2, 0.9]],
        ];
        for c in &quads {
            for i in 0..=10 {
                for j in 0..=10 {
                    let (u, v) = (i as f32 / 10.0, j as f32 / 10.0);
                    let p = [
                        c[0][0] * (1.0 - u) * (1.0 - v)
                            + c[1][0] * u * (1.0 - v)
                            + c[2][0] * u * v
                            + c[3][0] * (1.0 - u) * v,
                        c[0][1] * (1.0 - u) * (1.0 - v)
                            + c[1][1] * u * (1.0 - v)
                            + c[2][1] * u * v
                            + c[3][1] * (1.0 - u) * v,
                    ];
                    let (a, b) = inverse_bilinear(p, c);
                    assert!(
                        (a - u).abs() < 1e-4 && (b - v).abs() < 1e-4,
                        "{c:?} {u} {v} -> {a} {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn barycentric_weights_sum_to_one_and_hit_corners() {
        let c = [[0.0, 0.0], [2.0, 0.0], [0.0, 1.0], [0.0, 0.0]];
        assert_eq!(barycentric([0.0, 0.0], &c), [1.0, 0.0, 0.0]);
        let w = barycentric([2.0, 0.0], &c);
        assert!((w[1] - 1.0).abs() < 1e-6);
        let w = barycentric([0.5, 0.25], &c);
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-6);
    }
}
