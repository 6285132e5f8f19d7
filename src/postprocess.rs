//! Pass 2, the postprocess: the view-dependent image of a [`Solution`]
//! (the paper's section 3.2).
//!
//! For each image sample the visible element is found by z-buffering the
//! mesh at the supersampled resolution (the [`raster`] item
//! buffer, drawn in horizontal bands in parallel, each band drawing only the
//! elements the [`Bvh`] culls to its frustum); its diffuse intensity is the
//! Gouraud (bilinear on quads, barycentric on triangles) interpolation of
//! the vertex radiosities, shown as radiance L = B / pi. Emitters are part of
//! B (B = E + rho H), so they show their emitted radiance. A textured
//! element shows its interpolated irradiance times the texel's reflectance
//! at full resolution ([`crate::mesh::Mesh::textured_radiosity`]), for
//! primary samples and frustum rays alike.
//!
//! Where the surface is specular, the specular intensity is added by
//! reflection and transmission frusta (`postprocess/specular.rs`): low-resolution views
//! along the mirror and refracted directions whose pixels are weighted by a
//! precomputed table of the lobe ([`crate::lobe`]), recursively. The frusta
//! are ray cast through exactly their pixel centres with the same BVH (the
//! same point sampling as z-buffering them, at a cost that grows with the
//! log of the scene size).
//!
//! Pixels whose samples see both an emitter and something else are rendered
//! again at `edge_spp`: a pixel's true value exceeds 1 as soon as a few
//! percent of it sees the light, so clamped-error metrics and the eye are
//! dominated by those outline pixels.
//!
//! A sample or frustum ray that meets no surface sees the sky
//! ([`crate::light::Sky`]) in its direction, so mirrors and glossy surfaces
//! reflect it and windows show it; pixels whose samples see both the
//! (non-black) sky and a surface are refined at `edge_spp` too (themselves
//! only: the sky is large, so the emitters' dilation to the neighbours is
//! not needed). Suns and point lights are delta lights: not seen directly,
//! nor in ideal mirrors; glossy lobes show them (`specular::glint`).
//!
//! The backs of one-sided surfaces are black (seen from inside, a
//! transmitting solid still shows what its frusta see); the back of a
//! two-sided pair is its twin.

mod specular;

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use glam::Vec4;
use rayon::prelude::*;

use crate::accel::Bvh;
use crate::camera::{Camera, View};
use crate::color::Rgb;
use crate::error::{Error, Result};
use crate::image::Image;
use crate::math::{hash_u64, Frame, Vec3};
use crate::mesh::NO_TWIN;
use crate::progress::Progress;
use crate::radiosity::Solution;
use crate::raster::{self, ItemBuffer, Window, NO_ITEM};
use crate::settings::{grid_side, RenderSettings};

use specular::Specular;

/// Item id for the back of a one-sided element (black).
const BACK: u32 = u32::MAX - 1;
/// Pixel rows per parallel band.
const BAND_ROWS: u32 = 8;

/// How much of a pixel's samples saw an emitter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Coverage {
    None,
    Partial,
    Full,
    /// No emitter, but the samples see both the sky and a surface (a
    /// window's or a silhouette's outline): refined itself, without the
    /// emitters' dilation to its neighbours (the sky is no sliver).
    SkyEdge,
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
    /// Reflection and transmission frusta gathered (ideal mirrors: one ray).
    pub frusta: u64,
    /// Rays cast for them.
    pub frustum_rays: u64,
    /// Seconds spent in the specular part, summed over threads.
    pub specular_seconds: f64,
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
    material: u32,
    surface: u32,
    twin: u32,
    /// Shown as its irradiance times a texture ([`Postprocess::diffuse_with`]).
    textured: bool,
}

/// Renders the solution as seen by `camera`: diffuse, plus the specular
/// postprocess where the scene has specular materials.
pub fn render(
    solution: &Solution,
    camera: &Camera,
    settings: &RenderSettings,
    progress: &dyn Progress,
) -> Result<(Image, RenderReport)> {
    Postprocess::new(solution, settings)?.render(camera, progress)
}

/// The postprocess of one solution: display elements, the ray-casting
/// hierarchy and the frustum weight tables, built once and shared by every
/// view and thread.
pub struct Postprocess<'a> {
    solution: &'a Solution,
    settings: RenderSettings,
    elements: Vec<DisplayElement>,
    /// Over the elements of front surfaces (a two-sided pair's back is its
    /// front's twin).
    bvh: Bvh,
    specular: Specular,
    /// Elements left out of primary visibility.
    hidden: Vec<bool>,
    eps: f32,
    frusta: AtomicU64,
    frustum_rays: AtomicU64,
    specular_nanos: AtomicU64,
}

impl std::fmt::Debug for Postprocess<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Postprocess")
            .field("elements", &self.elements.len())
            .field("settings", &self.settings)
            .finish()
    }
}

/// One primary sample that hit a surface.
#[derive(Clone, Copy)]
struct SampleHit {
    element: u32,
    point: Vec3,
    dir: Vec3,
    /// Gouraud weights of `point` in the element.
    weights: [f32; 4],
}

impl<'a> Postprocess<'a> {
    /// Prepares the postprocess: validates the settings, builds the BVH,
    /// loads translucency maps (errors name the file) and builds the weight
    /// tables of every spread and resolution the scene needs.
    pub fn new(solution: &'a Solution, settings: &RenderSettings) -> Result<Postprocess<'a>> {
        settings.validate()?;
        let mesh = solution.mesh();
        let mut elements = Vec::with_capacity(mesh.elements().len());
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
            elements.push(DisplayElement {
                normal,
                origin,
                frame,
                corners,
                vertices: el.vertices,
                quad: el.n_vertices() == 4,
                emitter: !surface.is_back && mesh.material_of(e).is_emitter(),
                material: surface.material.0,
                surface: mesh.patch_of(e).surface,
                twin: el.twin,
                textured: mesh.element_uvs(e).is_some(),
            });
        }
        let (tris, corners) = mesh.front_triangles();
        let ids: Vec<u32> = corners.iter().map(|&(e, _)| e).collect();
        let bvh = Bvh::build(&tris, &ids);
        let specular = Specular::new(mesh, settings)?;
        Ok(Postprocess {
            solution,
            settings: *settings,
            hidden: vec![false; elements.len()],
            elements,
            bvh,
            specular,
            eps: mesh.diagonal() * 1e-5,
            frusta: AtomicU64::new(0),
            frustum_rays: AtomicU64::new(0),
            specular_nanos: AtomicU64::new(0),
        })
    }

    /// Leaves the named objects out of primary visibility (a cut-away view:
    /// they still light the scene and show in reflections). Unknown names
    /// are an error.
    pub fn hide_objects(&mut self, names: &[&str]) -> Result<()> {
        let mesh = self.solution.mesh();
        for name in names {
            let Some(id) = mesh.object_names().iter().position(|n| n == name) else {
                return Err(Error::setting(
                    "hide",
                    name,
                    "names no object of the scene (see `twopass info`)",
                ));
            };
            for e in 0..self.elements.len() {
                if mesh.surface_of(e).object.0 as usize == id {
                    self.hidden[e] = true;
                }
            }
        }
        Ok(())
    }

    /// Radiance arriving at `origin` along `dir` (any length): what a
    /// frustum pixel or an ideal-mirror ray sees, with the specular part of
    /// what it sees after `bounces` earlier specular bounces; `key` seeds the
    /// rotations of the frusta further down.
    pub fn incoming(&self, origin: Vec3, dir: Vec3, bounces: u32, key: u64) -> Rgb {
        self.trace(origin, dir.normalize(), bounces, key)
    }

    /// [`Postprocess::incoming`] for a unit `dir`.
    fn trace(&self, origin: Vec3, dir: Vec3, bounces: u32, key: u64) -> Rgb {
        match self.bvh.intersect(origin, dir, 0.0, f32::INFINITY) {
            Some(hit) => self.shade_hit(hit.id, origin + dir * hit.t, dir, bounces, key),
            None => self.sky(dir),
        }
    }

    /// The sky's radiance along unit `dir` (black without a sky): what a
    /// ray that meets no surface brings back.
    fn sky(&self, dir: Vec3) -> Rgb {
        self.solution.mesh().lights().sky_radiance(dir)
    }

    /// What a ray along unit `dir` brings back from front-surface element
    /// `e`, met at `p` on either side.
    fn shade_hit(&self, e: u32, p: Vec3, dir: Vec3, bounces: u32, key: u64) -> Rgb {
        let el = &self.elements[e as usize];
        if el.normal.dot(dir) < 0.0 {
            self.shade(e, p, dir, bounces, key, false)
        } else if el.twin != NO_TWIN {
            self.shade(el.twin, p, dir, bounces, key, false)
        } else {
            // Inside a one-sided solid: no diffuse unknown on this side.
            self.shade(e, p, dir, bounces, key, true)
        }
    }

    /// Diffuse (with emission) plus specular radiance leaving element `e` at
    /// `p` towards `-dir`.
    fn shade(&self, e: u32, p: Vec3, dir: Vec3, bounces: u32, key: u64, inside: bool) -> Rgb {
        let el = &self.elements[e as usize];
        let w = Self::weights(el, p);
        let mut l = if inside {
            Rgb::BLACK
        } else {
            self.diffuse_with(e, el, &w)
        };
        if bounces < self.settings.specular_depth && self.specular.is_specular(el.material) {
            l += self.specular_with(e, p, dir, bounces, key, inside, &w);
        }
        l
    }

    /// Renders the view `camera`.
    pub fn render(
        &self,
        camera: &Camera,
        progress: &dyn Progress,
    ) -> Result<(Image, RenderReport)> {
        camera.validate(&crate::error::Location::file(""))?;
        let t0 = Instant::now();
        self.frusta.store(0, Ordering::Relaxed);
        self.frustum_rays.store(0, Ordering::Relaxed);
        self.specular_nanos.store(0, Ordering::Relaxed);
        let view = camera.view();
        let primary = Primary::new(self, view);
        let settings = &self.settings;
        let s = grid_side(settings.spp).unwrap_or(1);
        let (w, h) = (camera.width, camera.height);
        let window = primary.window();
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
                let mut glossy = Vec::new();
                primary.draw(&win, &mut buf);
                let mut pixels = Vec::with_capacity((w * (y1 - y0)) as usize);
                let mut mixed = Vec::with_capacity(pixels.capacity());
                for py in 0..(y1 - y0) {
                    for px in 0..w {
                        let pixel = (y0 + py) as u64 * w as u64 + px as u64;
                        let (value, emitters, sky, n) =
                            primary.shade_block(&win, &buf, px * s, py * s, s, pixel, &mut glossy);
                        pixels.push(value);
                        mixed.push(match emitters {
                            0 if sky > 0 && sky < n => Coverage::SkyEdge,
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
        // Pass 2: emitter outlines at edge_spp.
        let es = if settings.edge_spp > settings.spp {
            grid_side(settings.edge_spp).unwrap_or(0)
        } else {
            0
        };
        if es > 0 && !refine.is_empty() {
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
        let report = RenderReport {
            width: w,
            height: h,
            spp: settings.spp,
            refined_pixels: if es > 0 { refine.len() } else { 0 },
            edge_spp: if es > 0 { settings.edge_spp } else { 0 },
            frusta: self.frusta.load(Ordering::Relaxed),
            frustum_rays: self.frustum_rays.load(Ordering::Relaxed),
            specular_seconds: self.specular_nanos.load(Ordering::Relaxed) as f64 * 1e-9,
            seconds: t0.elapsed().as_secs_f64(),
        };
        Ok((image, report))
    }

    /// Gouraud weights of the corners of `el` at the point `p` of its plane.
    fn weights(el: &DisplayElement, p: Vec3) -> [f32; 4] {
        let d = p - el.origin;
        let q = [d.dot(el.frame.t), d.dot(el.frame.b)];
        if el.quad {
            let (u, v) = inverse_bilinear(q, &el.corners);
            [(1.0 - u) * (1.0 - v), u * (1.0 - v), u * v, (1.0 - u) * v]
        } else {
            let w = barycentric(q, &el.corners);
            [w[0], w[1], w[2], 0.0]
        }
    }

    /// Gouraud-interpolated diffuse radiance B / pi of element `e` (`el`)
    /// at the point whose corner weights ([`Postprocess::weights`]) are
    /// `w`; on a textured element, its irradiance times the texel's
    /// reflectance there ([`crate::mesh::Mesh::textured_radiosity`]).
    fn diffuse_with(&self, e: u32, el: &DisplayElement, w: &[f32; 4]) -> Rgb {
        let b = self.solution.vertex_radiosity();
        if el.textured {
            if let Some(t) = self.solution.mesh().textured_radiosity(e as usize, b, w) {
                return t * std::f32::consts::FRAC_1_PI;
            }
        }
        let n = if el.quad { 4 } else { 3 };
        let mut sum = Rgb::BLACK;
        for k in 0..n {
            sum += b[el.vertices[k] as usize] * w[k];
        }
        sum * std::f32::consts::FRAC_1_PI
    }

    /// The interpolated shading normal of `el` from the corner weights `w`
    /// of a point, on its front side.
    fn shading_normal(&self, el: &DisplayElement, w: &[f32; 4]) -> Vec3 {
        let normals = self.solution.mesh().normals();
        let n = if el.quad { 4 } else { 3 };
        let mut sum = Vec3::ZERO;
        for k in 0..n {
            sum += normals[el.vertices[k] as usize] * w[k];
        }
        let sum = if sum.dot(el.normal) < 0.0 { -sum } else { sum };
        sum.try_normalize().unwrap_or(el.normal)
    }
}

/// Primary visibility of one view: the z-buffered image samples.
struct Primary<'p, 'a> {
    post: &'p Postprocess<'a>,
    view: View,
    /// Mesh vertices in view coordinates.
    view_positions: Vec<Vec3>,
    /// Item drawn for each element: its index, BACK, or NO_ITEM (skipped).
    items: Vec<u32>,
    near: f32,
}

impl<'p, 'a> Primary<'p, 'a> {
    fn new(post: &'p Postprocess<'a>, view: View) -> Primary<'p, 'a> {
        let mesh = post.solution.mesh();
        let view_positions = mesh.positions().iter().map(|&p| view.to_view(p)).collect();
        let items = post
            .elements
            .iter()
            .enumerate()
            .map(|(e, el)| {
                let facing = el.normal.dot(view.eye - el.origin) > 0.0;
                if post.hidden[e] {
                    NO_ITEM
                } else if facing {
                    e as u32
                } else if el.twin != NO_TWIN {
                    NO_ITEM
                } else {
                    BACK
                }
            })
            .collect();
        Primary {
            post,
            view,
            view_positions,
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

    /// The world-space planes of the pyramid of `win` (and its near plane).
    fn planes(&self, win: &Window) -> [Vec4; 5] {
        let v = &self.view;
        let dir = |x: f32, y: f32| v.forward + v.right * x + v.up * y;
        let centre = dir(0.5 * (win.left + win.right), 0.5 * (win.bottom + win.top));
        let corners = [
            dir(win.left, win.bottom),
            dir(win.right, win.bottom),
            dir(win.right, win.top),
            dir(win.left, win.top),
        ];
        let mut planes = [Vec4::ZERO; 5];
        for k in 0..4 {
            let mut n = corners[k].cross(corners[(k + 1) % 4]);
            if n.dot(centre) < 0.0 {
                n = -n;
            }
            planes[k] = n.extend(-n.dot(v.eye));
        }
        planes[4] = v.forward.extend(-v.forward.dot(v.eye) - self.near);
        planes
    }

    /// Draws the elements the BVH culls to `win` (both sides of a pair).
    fn draw(&self, win: &Window, buf: &mut ItemBuffer) {
        let mesh = self.post.solution.mesh();
        let mut list = Vec::new();
        self.post.bvh.cull(&self.planes(win), &mut list);
        list.sort_unstable();
        list.dedup();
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
        for e in list {
            draw(e as usize);
            let twin = self.post.elements[e as usize].twin;
            if twin != NO_TWIN {
                draw(twin as usize);
            }
        }
    }

    /// Mean radiance of the `s x s` samples at `(x0, y0)` in `buf` (image
    /// pixel `pixel`), the numbers of those that see an emitter and that
    /// see the (non-black) sky, and the sample count; `glossy` is scratch
    /// space.
    #[allow(clippy::too_many_arguments)]
    fn shade_block(
        &self,
        win: &Window,
        buf: &ItemBuffer,
        x0: u32,
        y0: u32,
        s: u32,
        pixel: u64,
        glossy: &mut Vec<SampleHit>,
    ) -> (Rgb, u32, u32, u32) {
        let post = self.post;
        let mut sum = Rgb::BLACK;
        let mut emitters = 0;
        let mut skies = 0;
        glossy.clear();
        let specular = post.settings.specular_depth > 0;
        let key = hash_u64(post.settings.seed ^ hash_u64(pixel));
        for y in y0..y0 + s {
            for x in x0..x0 + s {
                let item = buf.item(x, y);
                if item == BACK {
                    continue;
                }
                let (u, v) = win.pixel_centre(x, y);
                let dir = (self.view.forward + self.view.right * u + self.view.up * v).normalize();
                if item == NO_ITEM {
                    // No surface: the sky (its outlines are refined).
                    let sky = post.sky(dir);
                    if !sky.is_black() {
                        sum += sky;
                        skies += 1;
                    }
                    continue;
                }
                let el = &post.elements[item as usize];
                if el.emitter {
                    emitters += 1;
                }
                let denom = el.normal.dot(dir);
                let t = if denom != 0.0 {
                    el.normal.dot(el.origin - self.view.eye) / denom
                } else {
                    0.0
                };
                let point = self.view.eye + dir * t;
                let weights = Postprocess::weights(el, point);
                sum += post.diffuse_with(item, el, &weights);
                if specular && post.specular.is_specular(el.material) {
                    if post.specular.is_glossy(el.material) {
                        glossy.push(SampleHit {
                            element: item,
                            point,
                            dir,
                            weights,
                        });
                    } else {
                        // Ideal mirrors and clear glass: a ray per sample.
                        let k = hash_u64(key ^ ((y * s + x) as u64));
                        sum += post.specular_with(item, point, dir, 0, k, false, &weights);
                    }
                }
            }
        }
        // Glossy samples: `frusta_per_pixel` frusta, evenly spread over
        // them, each standing for its share.
        if !glossy.is_empty() {
            let m = glossy.len();
            let k = (post.settings.frusta_per_pixel as usize).min(m);
            let offset = crate::math::hash_unit(key, 1);
            for j in 0..k {
                let idx = (((j as f32 + offset) * m as f32 / k as f32) as usize).min(m - 1);
                let hit = glossy[idx];
                let spec = post.specular_with(
                    hit.element,
                    hit.point,
                    hit.dir,
                    0,
                    hash_u64(key ^ j as u64),
                    false,
                    &hit.weights,
                );
                sum += spec * (m as f32 / k as f32);
            }
        }
        (sum / (s * s) as f32, emitters, skies, s * s)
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
