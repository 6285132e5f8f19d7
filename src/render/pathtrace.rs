//! A reference path tracer (Kajiya 1986), the paper's point of comparison:
//! unidirectional paths from the camera with next-event estimation on area
//! emitters and multiple importance sampling (power heuristic, Veach 1995)
//! of the diffuse lobes, Russian roulette, on the same scene (polygons and
//! materials) as the two-pass renderer and the same [`Bvh`].
//!
//! Materials: emission (front face), diffuse reflection `kd` (times its
//! texture at the hit's UV, [`Material::kd_at`], the lookup the
//! postprocess uses), diffuse
//! transmission `td` (two-sided sheets), specular reflection `ks` and
//! transmission `tf` with the postprocess's own lobe ([`crate::scene::lobe::Lobe`],
//! sampled exactly; spread 0 is an ideal mirror), refraction by Snell's law
//! with total internal reflection, Fresnel for dielectrics, thin sheets, and
//! interpolated shading normals on curved surfaces, and translucency maps
//! (the same [`SpreadMap`] lookup), so both renderers see the same scene.
//!
//! Daylight ([`crate::scene::light`]): a path that escapes sees the sky in its
//! direction (reached by BSDF sampling only, so weight 1); suns and point
//! or spot lights are delta lights, estimated at every diffuse bounce by a
//! shadow ray (a disc sun: one direction uniform in its cone) and through
//! glossy lobes by the lobe's density towards them (the postprocess's
//! glint); BSDF sampling never hits them, so no MIS. Ideal mirrors do not
//! see them. Their shadow rays pass thin clear sheets (window panes),
//! weighted by the panes' transmittance (`pathtrace/daylight.rs`).
//!
//! Deterministic: every sample's random numbers come from a hash of the
//! seed, the pixel and the sample index, whatever the threads do.
//!
//! This file holds the tracer's set-up, `radiance`'s bounce loop, the
//! pixel sampling and `render`; what each bounce does at its hit (lobes,
//! specular and diffuse bounces, the area emitters' MIS) is in
//! `pathtrace/bounce.rs`.

mod bounce;
mod daylight;

use std::time::Instant;

use rayon::prelude::*;

use crate::base::color::Rgb;
use crate::base::error::{Error, Result};
use crate::base::image::Image;
use crate::base::math::{self, hash_u64, permute, HashStream, Vec3};
use crate::base::progress::Progress;
use crate::scene::camera::Camera;
use crate::scene::light::Lights;
use crate::scene::material::{Material, SpreadMap};
use crate::scene::Scene;
use crate::visibility::accel::Bvh;

/// Settings of a path-traced render.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSettings {
    /// Samples per pixel (1..=1_000_000, any count; stratified by [`pixel_offset`]).
    pub spp: u32,
    /// Longest path, in bounces.
    pub max_depth: u32,
    /// Russian roulette from this bounce on.
    pub rr_depth: u32,
    pub seed: u64,
    /// Stop after the pass that crosses this many seconds, if set.
    pub time_limit: Option<f64>,
}

impl Default for PathSettings {
    fn default() -> Self {
        PathSettings {
            spp: 64,
            max_depth: 64,
            rr_depth: 5,
            seed: 0,
            time_limit: None,
        }
    }
}

/// What a path-traced render did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathReport {
    /// Samples per pixel actually taken (fewer under a time limit).
    pub spp: u32,
    pub seconds: f64,
}

struct Tri {
    normal: Vec3,
    /// The polygon's first vertex (where a translucency map is tiled from).
    origin: Vec3,
    /// Shading normals of the corners (curved surfaces), if any.
    normals: Option<[Vec3; 3]>,
    area: f32,
    corners: [Vec3; 3],
    material: u32,
    /// Corner UVs on a textured material, if the polygon has them.
    uvs: Option<[crate::scene::texture::Vec2; 3]>,
}

struct Tracer<'a> {
    bvh: Bvh,
    tris: Vec<Tri>,
    materials: &'a [Material],
    /// Each material's translucency map, loaded.
    maps: Vec<Option<SpreadMap>>,
    /// Emitting triangles and the cumulative distribution of their power.
    lights: Vec<u32>,
    light_cdf: Vec<f32>,
    light_total: f32,
    /// The sky, suns and point lights.
    daylight: &'a Lights,
    /// How far ray origins leave their surface (along its normal): 1e-5 of
    /// the scene's diagonal.
    eps: f32,
}
impl<'a> Tracer<'a> {
    fn new(scene: &'a Scene) -> Result<Tracer<'a>> {
        let mut tris = Vec::new();
        for p in scene.polygons() {
            let Some(n) = math::polygon_normal(&p.vertices) else {
                continue;
            };
            for [a, b, c] in math::triangulate(&p.vertices, n) {
                let corners = [p.vertices[a], p.vertices[b], p.vertices[c]];
                let area = math::polygon_area(&corners) as f32;
                if area > 0.0 {
                    tris.push(Tri {
                        normal: n,
                        origin: p.vertices[0],
                        normals: p.normals.as_ref().map(|ns| [ns[a], ns[b], ns[c]]),
                        area,
                        corners,
                        material: p.material.0,
                        uvs: p
                            .uvs
                            .as_ref()
                            .filter(|uv| {
                                uv.len() == p.vertices.len()
                                    && scene.material(p.material).kd_map.is_some()
                            })
                            .map(|uv| [uv[a], uv[b], uv[c]]),
                    });
                }
            }
        }
        let soup: Vec<[Vec3; 3]> = tris.iter().map(|t| t.corners).collect();
        let ids: Vec<u32> = (0..tris.len() as u32).collect();
        let bvh = Bvh::build(&soup, &ids);
        let materials = scene.materials();
        let mut lights = Vec::new();
        let mut light_cdf = Vec::new();
        let mut total = 0.0;
        for (i, t) in tris.iter().enumerate() {
            let e = materials[t.material as usize].emission.sum();
            if e > 0.0 {
                total += e * t.area;
                lights.push(i as u32);
                light_cdf.push(total);
            }
        }
        let maps = materials
            .iter()
            .map(|m| m.tspread_map.as_ref().map(SpreadMap::load).transpose())
            .collect::<Result<_>>()?;
        Ok(Tracer {
            bvh,
            tris,
            materials,
            maps,
            lights,
            light_cdf,
            light_total: total,
            daylight: scene.lights(),
            eps: scene.diagonal() * 1e-5,
        })
    }

    /// The nearest hit a ray from `o` (already lifted off its surface by
    /// `eps`) may take: a few dozen float steps of `o`'s coordinates, at
    /// most `eps`. Not `eps` itself: in a scene with a far-away part (a
    /// 4 km ground outside a 5 m room: eps 11 cm) that would skip walls
    /// within `eps` of the origin, and light leaked through the room's
    /// corners (+28 % on its walls under the sky against Mitsuba 3).
    pub(super) fn t_min(&self, o: Vec3) -> f32 {
        (o.abs().max_element() * 4e-6).min(self.eps)
    }

    /// A point on an emitter, its triangle and the area density of picking it.
    fn sample_light(&self, rng: &mut HashStream) -> Option<(Vec3, u32, f32)> {
        if self.lights.is_empty() {
            return None;
        }
        let x = rng.uniform() * self.light_total;
        let k = self
            .light_cdf
            .partition_point(|&c| c <= x)
            .min(self.lights.len() - 1);
        let id = self.lights[k];
        let t = &self.tris[id as usize];
        let (mut u, mut v) = (rng.uniform(), rng.uniform());
        if u + v > 1.0 {
            (u, v) = (1.0 - u, 1.0 - v);
        }
        let p =
            t.corners[0] + (t.corners[1] - t.corners[0]) * u + (t.corners[2] - t.corners[0]) * v;
        Some((p, id, self.light_pdf_area(id)))
    }

    /// Area density of the light sampler at a point of triangle `id`.
    fn light_pdf_area(&self, id: u32) -> f32 {
        let t = &self.tris[id as usize];
        self.materials[t.material as usize].emission.sum() / self.light_total
    }

    /// Radiance along one camera ray.
    fn radiance(&self, o: Vec3, d: Vec3, s: &PathSettings, rng: &mut HashStream) -> Rgb {
        let mut path = Path {
            o,
            d,
            l: Rgb::BLACK,
            throughput: Rgb::WHITE,
            last_pdf: 0.0,
        };
        for depth in 0..s.max_depth {
            let (o, d) = (path.o, path.d);
            let Some(hit) = self.bvh.intersect(o, d, self.t_min(o), f32::INFINITY) else {
                // Escaped: the sky, reached only by BSDF sampling (weight 1).
                path.l += path.throughput * self.daylight.escaped_radiance(d.normalize());
                break;
            };
            let t = &self.tris[hit.id as usize];
            let m = &self.materials[t.material as usize];
            let p = o + d * hit.t;
            let front = t.normal.dot(d) < 0.0;
            if front && m.is_emitter() {
                let w = self.emitter_weight(&hit, t, d, path.last_pdf);
                path.l += path.throughput * m.emission * w;
            }
            let Some(at) = self.shading_point(t, m, &hit, p, d, front) else {
                break;
            };
            let Some((lobe, k, p_lobe)) = at.pick_lobe(rng) else {
                break;
            };
            if lobe >= 2 {
                if !self.specular_bounce(&mut path, &at, lobe, k, p_lobe, rng) {
                    break; // blocked by the surface itself
                }
            } else {
                self.diffuse_bounce(&mut path, &at, lobe, k, p_lobe, rng);
            }
            if depth + 1 >= s.rr_depth && !path.roulette(rng) {
                break;
            }
        }
        path.l
    }
}

/// A path's state between bounces: where it goes on from, the radiance
/// gathered so far, its throughput, and the solid-angle density of its
/// last diffuse bounce (0: a specular one or the camera, whose emitter
/// hits are not light-sampled).
struct Path {
    o: Vec3,
    d: Vec3,
    l: Rgb,
    throughput: Rgb,
    last_pdf: f32,
}

impl Path {
    /// Russian roulette: false where the path ends, else its throughput
    /// raised by the survival probability.
    #[inline]
    fn roulette(&mut self, rng: &mut HashStream) -> bool {
        let q = self.throughput.max_component().min(0.95);
        if q <= 0.0 || rng.uniform() >= q {
            return false;
        }
        self.throughput = self.throughput / q;
        true
    }
}

/// Where in its pixel sample `k` of `n` lands, stratified for any `n`: the
/// largest square grid of `s * s <= n` cells takes the first `s * s`
/// samples, one a cell, jittered by `(u, v)`, in an order permuted per pixel
/// by `key` (so a time limit that stops early still samples the pixel
/// uniformly); the remaining `n - s * s` samples are uniform in the pixel.
pub fn pixel_offset(k: u32, n: u32, key: u64, u: f32, v: f32) -> (f32, f32) {
    let s = (n as f64).sqrt().floor() as u32;
    let cells = s * s;
    if k >= cells || cells == 0 {
        return (u, v);
    }
    let c = permute(k, cells, key as u32);
    let (cx, cy) = (c % s, c / s);
    let side = s as f32;
    // Below 1 even where the jitter rounds up.
    let at = |c: u32, t: f32| ((c as f32 + t) / side).min(1.0 - f32::EPSILON);
    (at(cx, u), at(cy, v))
}

/// Path-traces `scene` as seen by `camera`: box-filtered pixels, linear
/// radiance, the samples of a pixel stratified ([`pixel_offset`]).
pub fn render(
    scene: &Scene,
    camera: &Camera,
    settings: &PathSettings,
    progress: &dyn Progress,
) -> Result<(Image, PathReport)> {
    camera.validate(&crate::base::error::Location::file(""))?;
    if !(1..=1_000_000).contains(&settings.spp) || settings.max_depth == 0 {
        return Err(Error::setting(
            "spp",
            settings.spp,
            "must lie in 1..=1000000, with max_depth >= 1",
        ));
    }
    let t0 = Instant::now();
    let tracer = Tracer::new(scene)?;
    let view = camera.view();
    let (w, h) = (camera.width, camera.height);
    let mut sum = vec![Rgb::BLACK; (w * h) as usize];
    // Passes of up to 4 samples per pixel, so a time limit can stop early.
    let pass = 4.min(settings.spp);
    let mut done = 0;
    progress.start("path trace", settings.spp as u64);
    while done < settings.spp {
        let n = pass.min(settings.spp - done);
        sum.par_chunks_mut(w as usize)
            .enumerate()
            .for_each(|(y, row)| {
                for (x, px) in row.iter_mut().enumerate() {
                    let pixel = (y as u64) * w as u64 + x as u64;
                    for k in done..done + n {
                        let mut rng = HashStream(hash_u64(
                            settings.seed ^ hash_u64(pixel ^ ((k as u64) << 32)),
                        ));
                        let (u, v) = (rng.uniform(), rng.uniform());
                        let (ox, oy) =
                            pixel_offset(k, settings.spp, hash_u64(settings.seed ^ pixel), u, v);
                        let (sx, sy) = (x as f32 + ox, y as f32 + oy);
                        *px +=
                            tracer.radiance(view.eye, view.direction(sx, sy), settings, &mut rng);
                    }
                }
            });
        done += n;
        progress.advance(n as u64);
        if settings
            .time_limit
            .is_some_and(|l| t0.elapsed().as_secs_f64() >= l)
        {
            break;
        }
    }
    progress.finish();
    let pixels = sum.into_iter().map(|v| v / done as f32).collect();
    Ok((
        Image::from_pixels(w, h, pixels),
        PathReport {
            spp: done,
            seconds: t0.elapsed().as_secs_f64(),
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permute_is_a_bijection_for_any_length() {
        for len in [1, 2, 3, 7, 49, 64, 100, 1000, 4096] {
            for key in [0, 1, 0xdead_beef, u32::MAX] {
                let mut seen = vec![false; len as usize];
                for i in 0..len {
                    let j = permute(i, len, key) as usize;
                    assert!(!seen[j], "len {len} key {key}: {j} twice");
                    seen[j] = true;
                }
            }
        }
    }

    /// 50 samples: the first 49 fall one in each cell of a 7 x 7 grid, the
    /// 50th anywhere in the pixel; every offset lies in [0, 1).
    #[test]
    fn non_square_counts_are_stratified() {
        for n in [50u32, 10000, 4096, 2] {
            let s = (n as f64).sqrt().floor() as u32;
            let mut rng = HashStream(hash_u64(n as u64));
            let mut hit = vec![0u32; (s * s) as usize];
            for k in 0..n {
                let (u, v) = (rng.uniform(), rng.uniform());
                let (x, y) = pixel_offset(k, n, 12345, u, v);
                assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
                if k < s * s {
                    let c = (y * s as f32) as u32 * s + (x * s as f32) as u32;
                    hit[c as usize] += 1;
                }
            }
            assert!(hit.iter().all(|&h| h == 1), "n = {n}");
        }
    }
}
