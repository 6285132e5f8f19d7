//! Primary visibility of one view: the z-buffered image samples (the
//! [`raster`] item buffer at the supersampled resolution, drawn in
//! horizontal bands in parallel, each band drawing only the elements the
//! BVH culls to its frustum) and the shading of a pixel's block of samples.
//! Its own file because it is the one part of the postprocess that sees
//! the camera: everything past a sample's hit point is shared with the
//! frusta.

use glam::Vec4;
use rayon::prelude::*;

use crate::base::color::Rgb;
use crate::base::image::Image;
use crate::base::math::{hash_u64, Vec3};
use crate::base::progress::Progress;
use crate::mesh::NO_TWIN;
use crate::scene::camera::View;
use crate::visibility::raster::{self, ItemBuffer, Window, NO_ITEM};

use super::direct::DirectPlan;
use super::Postprocess;
use crate::render::direct::Tally;

/// How much of a pixel's samples saw an emitter: the first pass's record,
/// from which [`super::edges`] picks the outline pixels to refine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Coverage {
    None,
    Partial,
    Full,
    /// No emitter, but the samples see both the sky and a surface (a
    /// window's or a silhouette's outline): refined itself, without the
    /// emitters' dilation to its neighbours (the sky is no sliver).
    SkyEdge,
}

impl Coverage {
    /// A pixel's coverage from how many of its `n` samples saw an emitter
    /// and how many the (non-black) sky.
    pub(super) fn of(emitters: u32, sky: u32, n: u32) -> Coverage {
        match emitters {
            0 if sky > 0 && sky < n => Coverage::SkyEdge,
            0 => Coverage::None,
            e if e == n => Coverage::Full,
            _ => Coverage::Partial,
        }
    }
}

/// Item id for the back of a one-sided element (black).
const BACK: u32 = u32::MAX - 1;
/// Times the direct-light estimates a penumbra pixel gets a second time.
const PENUMBRA_FACTOR: u32 = 4;
/// Pixel rows per parallel band.
const BAND_ROWS: u32 = 8;
/// Pixel rows per parallel band of the diffuse-only pass (one sample a
/// pixel: larger bands share more of each element's setup).
const DIFFUSE_BAND_ROWS: u32 = 16;

/// One primary sample that hit a surface.
#[derive(Clone, Copy)]
pub(super) struct SampleHit {
    element: u32,
    point: Vec3,
    dir: Vec3,
    /// Gouraud weights of `point` in the element.
    weights: [f32; 4],
}

/// What a sample shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Shading {
    /// The radiance leaving the visible surface towards the eye.
    Radiance,
    /// The irradiance falling on the visible surface
    /// ([`Postprocess::render_irradiance`]).
    Irradiance,
}

/// Gather rays per sample for the irradiance of a surface whose
/// reflectance holds no trace of it (`irradiance::KD_MIN`): 16 samples a
/// pixel make 256 rays, `analysis`'s default per sensor.
const BLACK_GATHER_RAYS: u32 = 16;

/// Primary visibility of one view: the z-buffered image samples.
pub(super) struct Primary<'p, 'a> {
    post: &'p Postprocess<'a>,
    view: View,
    shading: Shading,
    /// Mesh vertices in view coordinates.
    view_positions: Vec<Vec3>,
    /// Item drawn for each element: its index, BACK, or NO_ITEM (skipped).
    items: Vec<u32>,
    near: f32,
}

impl<'p, 'a> Primary<'p, 'a> {
    pub(super) fn new(post: &'p Postprocess<'a>, view: View) -> Primary<'p, 'a> {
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
            shading: Shading::Radiance,
            view_positions,
            items,
            near: mesh.diagonal() * 1e-6,
        }
    }

    /// The same view showing `shading`.
    pub(super) fn showing(self, shading: Shading) -> Primary<'p, 'a> {
        Primary { shading, ..self }
    }

    pub(super) fn window(&self) -> Window {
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

    /// Pass 1: every pixel of the view at `s x s` samples, with how much of
    /// each pixel saw an emitter or the sky (row-major).
    pub(super) fn first_pass(&self, s: u32, progress: &dyn Progress) -> (Image, Vec<Coverage>) {
        let (w, h) = (self.view.width, self.view.height);
        let window = self.window();
        // Bands of at most ~4M samples each (and at most BAND_ROWS rows).
        let band_rows = ((4 << 20) / (w as u64 * (s * s) as u64)).clamp(1, BAND_ROWS as u64) as u32;
        let n_bands = h.div_ceil(band_rows);
        progress.start("render", n_bands as u64);
        let bands: Vec<(Vec<Rgb>, Vec<Coverage>)> = (0..n_bands)
            .into_par_iter()
            .map(|band| {
                let y0 = band * band_rows;
                let y1 = (y0 + band_rows).min(h);
                let win = window.sub_window(0, y0, w, y1, s);
                let mut buf = ItemBuffer::new(win.width, win.height);
                let mut glossy = Vec::new();
                self.draw(&win, &mut buf);
                let mut pixels = Vec::with_capacity((w * (y1 - y0)) as usize);
                let mut mixed = Vec::with_capacity(pixels.capacity());
                for py in 0..(y1 - y0) {
                    for px in 0..w {
                        let pixel = (y0 + py) as u64 * w as u64 + px as u64;
                        let (value, emitters, sky, n) =
                            self.shade_block(&win, &buf, px * s, py * s, s, pixel, &mut glossy);
                        pixels.push(value);
                        mixed.push(Coverage::of(emitters, sky, n));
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
        (image, coverage)
    }

    /// The diffuse-only image ([`Postprocess::render_diffuse`]): one
    /// sample at each pixel centre, in bands of [`DIFFUSE_BAND_ROWS`] rows
    /// drawn in parallel. No rays are cast, so no BVH: each band draws the
    /// elements whose projected rows reach it (an element crossing the
    /// eye's plane, all bands), found from the vertices' view positions.
    pub(super) fn diffuse_pass(&self) -> Image {
        let (w, h) = (self.view.width, self.view.height);
        let window = self.window();
        let n_bands = h.div_ceil(DIFFUSE_BAND_ROWS);
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); n_bands as usize];
        let mesh = self.post.solution.mesh();
        let row_of = |p: Vec3| (window.top - p.y / p.z) / (window.top - window.bottom) * h as f32;
        for (e, el) in mesh.elements().iter().enumerate() {
            if self.items[e] == NO_ITEM {
                continue;
            }
            let vs = el.vertex_ids();
            let (mut lo, mut hi, mut behind, mut front) =
                (f32::INFINITY, f32::NEG_INFINITY, false, false);
            for &v in vs {
                let p = self.view_positions[v as usize];
                if p.z <= self.near {
                    behind = true;
                } else {
                    front = true;
                    let r = row_of(p);
                    lo = lo.min(r);
                    hi = hi.max(r);
                }
            }
            if !front {
                continue; // wholly behind the near plane
            }
            let (b0, b1) = if behind || !(lo.is_finite() && hi.is_finite()) {
                (0, n_bands - 1)
            } else {
                // A row of margin either side: the rasteriser's rows are
                // pixel centres, this is a conservative bound.
                let r0 = (lo - 1.0).clamp(0.0, h as f32 - 1.0) as u32;
                let r1 = (hi + 1.0).clamp(0.0, h as f32 - 1.0) as u32;
                if hi < -1.0 || lo > h as f32 + 1.0 {
                    continue;
                }
                (r0 / DIFFUSE_BAND_ROWS, r1 / DIFFUSE_BAND_ROWS)
            };
            for list in &mut lists[b0 as usize..=b1 as usize] {
                list.push(e as u32);
            }
        }
        let bands: Vec<Vec<Rgb>> = lists
            .par_iter()
            .enumerate()
            .map(|(band, list)| {
                let y0 = band as u32 * DIFFUSE_BAND_ROWS;
                let y1 = (y0 + DIFFUSE_BAND_ROWS).min(h);
                let win = window.sub_window(0, y0, w, y1, 1);
                let mut buf = ItemBuffer::new(win.width, win.height);
                let mut v = [Vec3::ZERO; 4];
                for &e in list {
                    let el = &mesh.elements()[e as usize];
                    let n = el.n_vertices();
                    for k in 0..n {
                        v[k] = self.view_positions[el.vertices[k] as usize];
                    }
                    raster::draw_polygon(&win, &mut buf, &v[..n], self.items[e as usize]);
                }
                let mut pixels = Vec::with_capacity((w * (y1 - y0)) as usize);
                for py in 0..(y1 - y0) {
                    for px in 0..w {
                        let item = buf.item(px, py);
                        pixels.push(self.diffuse_sample(&window, item, px, y0 + py));
                    }
                }
                pixels
            })
            .collect();
        Image::from_pixels(w, h, bands.concat())
    }

    /// The diffuse radiance at the centre of pixel `(x, y)` of `win`, which
    /// sees `item`: the sky, black (a one-sided back) or the
    /// Gouraud-interpolated B / pi.
    fn diffuse_sample(&self, win: &Window, item: u32, x: u32, y: u32) -> Rgb {
        if item == BACK {
            return Rgb::BLACK;
        }
        let (u, v) = win.pixel_centre(x, y);
        let dir = self.view.forward + self.view.right * u + self.view.up * v;
        if item == NO_ITEM {
            return self.post.sky(dir.normalize());
        }
        let el = &self.post.elements[item as usize];
        let denom = el.normal.dot(dir);
        let t = if denom != 0.0 {
            el.normal.dot(el.origin - self.view.eye) / denom
        } else {
            0.0
        };
        let weights = Postprocess::weights(el, self.view.eye + dir * t);
        self.post.diffuse_with(item, el, &weights)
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
    pub(super) fn draw(&self, win: &Window, buf: &mut ItemBuffer) {
        let mesh = self.post.solution.mesh();
        let mut list = Vec::new();
        self.post.bvh().cull(&self.planes(win), &mut list);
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

    /// The direct light of a pixel's samples, summed (each carrier of
    /// `plan` standing for `n / m` samples): where the shadow rays to
    /// extended lights were both seen and blocked (a penumbra), estimated
    /// again with [`PENUMBRA_FACTOR`] times the rays and the two passes
    /// pooled by their counts. Clamped at zero (an umbra's control-variate
    /// estimates scatter about it).
    fn direct_part(&self, plan: &DirectPlan, carriers: &[(SampleHit, u32)]) -> Rgb {
        let post = self.post;
        let irradiance = self.shading == Shading::Irradiance;
        let pass = |plan: &DirectPlan, tally: &mut Tally| {
            carriers.iter().fold(Rgb::BLACK, |acc, (h, k)| {
                let el = &post.elements[h.element as usize];
                acc + if irradiance {
                    post.direct_irradiance_sample(el, h.point, &h.weights, plan, *k, tally)
                } else {
                    post.direct_radiance(h.element, el, h.point, &h.weights, plan, *k, tally)
                }
            })
        };
        let mut tally = Tally::default();
        let mut direct = pass(plan, &mut tally);
        if tally.mixed() && PENUMBRA_FACTOR > 1 {
            let again = pass(&plan.refined(PENUMBRA_FACTOR), &mut tally);
            direct =
                (direct + again * PENUMBRA_FACTOR as f32) * (1.0 / (1 + PENUMBRA_FACTOR) as f32);
        }
        let n = plan.samples() as f32;
        direct.map(|c| c.max(0.0)) * (n / plan.m as f32)
    }

    /// Mean radiance of the `s x s` samples at `(x0, y0)` in `buf` (image
    /// pixel `pixel`), the numbers of those that see an emitter and that
    /// see the (non-black) sky, and the sample count; `glossy` is scratch
    /// space. Showing irradiance: the mean irradiance over the samples
    /// that see the front of a surface (no specular part), NaN where none
    /// does.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn shade_block(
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
        let irradiance = self.shading == Shading::Irradiance;
        let mut surfaces = 0u32;
        let specular = post.settings.specular_depth > 0 && !irradiance;
        let key = hash_u64(post.settings.seed ^ hash_u64(pixel));
        // Direct light at the pixel: estimates on a subset of the samples,
        // each standing for n / m of them.
        let plan = post
            .pixel_direct
            .as_ref()
            .map(|_| DirectPlan::new(s, post.settings.direct_samples, hash_u64(key ^ 0xd1)));
        let mut carriers: Vec<(SampleHit, u32)> = Vec::new();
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
                        if !irradiance {
                            sum += sky;
                        }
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
                surfaces += 1;
                sum += if irradiance {
                    let k = hash_u64(key ^ 0x1bad ^ (((y * s + x) as u64) << 8));
                    post.rest_or_gathered(item, el, &weights, point, BLACK_GATHER_RAYS, k)
                } else {
                    post.diffuse_rest_with(item, el, &weights)
                };
                if let Some(k) = plan.and_then(|p| p.carrier(x - x0, y - y0)) {
                    carriers.push((
                        SampleHit {
                            element: item,
                            point,
                            dir,
                            weights,
                        },
                        k,
                    ));
                }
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
        if let Some(plan) = &plan {
            sum += self.direct_part(plan, &carriers);
        }
        // Glossy samples: `frusta_per_pixel` frusta, evenly spread over
        // them, each standing for its share.
        if !glossy.is_empty() {
            let m = glossy.len();
            let k = (post.settings.frusta_per_pixel as usize).min(m);
            let offset = crate::base::math::hash_unit(key, 1);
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
        let value = match (irradiance, surfaces) {
            (false, _) => sum / (s * s) as f32,
            (true, 0) => Rgb::splat(f32::NAN),
            (true, n) => sum / n as f32,
        };
        (value, emitters, skies, s * s)
    }
}
