//! Lighting per texel: each covered texel's irradiance and radiance from
//! the solution, supersampled over the texel's footprint.
//!
//! At each of the texel's `samples x samples` sub-points that lies on one
//! of its chart's elements: the direct light by shadow rays
//! ([`crate::render::direct`], the per-pixel estimator of the render,
//! stratified over the texel's sub-points), the rest interpolated from the
//! solution's split vertex values ([`crate::radiosity::DirectSplit`]: the
//! radiosity less `kd H_d`; the whole radiosity where the solution kept no
//! split). So a sun patch is as sharp as the texels and its edges do not
//! alias.
//!
//! No leaks: a sub-point under a wall or inside a closed object must not
//! bring its light (or its darkness) into the texel. The texel's reference
//! point is the sub-point nearest its centre that is not buried (most of
//! [`BURIAL_RAYS`] short hemisphere rays meet the back of a one-sided
//! surface: it is inside something); only sub-points seen from it (the
//! segment between them, lifted off the surface, meets nothing) count. A
//! texel with no unburied sub-point (wholly under a box standing on the
//! floor) is black: no light reaches it, and the dilation leaves it so.
//!
//! Units: `radiance` L = (B_rest + kd H_d) / pi, W sr^-1 m^-2, what the
//! two-pass image's diffuse part shows; `irradiance` the light map engines
//! multiply by their albedo, L / kd per band (H / pi, with emission over
//! kd; L itself where kd is 0); textured elements: (H_rest + H_d) / pi, H
//! per vertex as `export` bakes it.

use rayon::prelude::*;

use crate::base::color::Rgb;
use crate::base::math::{hash_u64, Vec3};
use crate::base::progress::Progress;
use crate::mesh::Mesh;
use crate::render::direct::{estimate_numbers, DirectLights, DirectPoint, Tally};
use crate::render::postprocess::Postprocess;
use crate::visibility::accel::Bvh;
use crate::Solution;

use super::atlas::{Atlas, Chart, PADDING};

/// Rays a sub-point casts to tell whether it is buried.
pub const BURIAL_RAYS: usize = 5;

/// One sub-point of a texel on an element: the element and its corner
/// weights.
#[derive(Debug, Clone, Copy)]
struct Sub {
    element: u32,
    w: [f32; 4],
    /// The sub-point's index in the texel's grid (for its numbers).
    q: u32,
}

/// One chart's lit texels: (page texel x, y, radiance, irradiance).
type Lit = Vec<(u32, u32, Rgb, Rgb)>;

/// What lighting the texels needs of the solution, built once.
pub struct Lighting<'a> {
    solution: &'a Solution,
    post: Postprocess<'a>,
    lights: Option<DirectLights>,
    rest: &'a [Rgb],
    /// Over every element (ids are elements), for the burial rays.
    bvh: Bvh,
    eps: f32,
    samples: u32,
    seed: u64,
}

impl std::fmt::Debug for Lighting<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Lighting")
            .field("samples", &self.samples)
            .finish()
    }
}

impl<'a> Lighting<'a> {
    /// The solution's lights, rest and ray-casting hierarchy; `samples`
    /// sub-points on a side of each texel (1..=8).
    pub fn new(solution: &'a Solution, samples: u32, seed: u64) -> crate::Result<Lighting<'a>> {
        let mesh = solution.mesh();
        let post = Postprocess::new(solution, &crate::scene::settings::RenderSettings::default())?;
        let split = solution.direct_split();
        let lights = split.map(|s| DirectLights::new(mesh, s));
        let rest = split.map_or(solution.vertex_radiosity(), |s| {
            s.vertex_radiosity.as_slice()
        });
        let (tris, ids) = mesh.element_triangles();
        Ok(Lighting {
            solution,
            post,
            lights,
            rest,
            bvh: Bvh::build(&tris, &ids),
            eps: mesh.diagonal() * 1e-5,
            samples: samples.clamp(1, 8),
            seed,
        })
    }

    fn mesh(&self) -> &Mesh {
        self.solution.mesh()
    }

    /// Every chart's texels, in parallel, `progress` advanced by each
    /// chart's padded texels.
    pub fn light_charts(&self, atlas: &Atlas, progress: &dyn Progress) -> Vec<Lit> {
        atlas
            .charts
            .par_iter()
            .enumerate()
            .map(|(i, c)| {
                let lit = self.light_chart(atlas, i as u32, c);
                progress.advance(padded_texels(c));
                lit
            })
            .collect()
    }

    /// One chart: its elements' sub-points binned by texel, each texel lit.
    fn light_chart(&self, atlas: &Atlas, index: u32, c: &Chart) -> Lit {
        let w = c.size[0] + 2 * PADDING;
        let subs = bin(self.mesh(), atlas, c, self.samples);
        let mut lit = Vec::new();
        for (i, list) in subs.iter().enumerate() {
            if list.is_empty() {
                continue;
            }
            let (x, y) = (i as u32 % w, i as u32 / w);
            let key = hash_u64(self.seed ^ hash_u64(((index as u64) << 32) | i as u64));
            let (l, m) = self.texel(list, key);
            lit.push((c.at[0] + x, c.at[1] + y, l, m));
        }
        lit
    }

    /// One texel from its sub-points: the mean radiance and irradiance
    /// over those seen from its reference point (module docs), black if
    /// every one is buried.
    fn texel(&self, subs: &[Sub], key: u64) -> (Rgb, Rgb) {
        let s2 = self.samples * self.samples;
        let c = (self.samples - 1) as f32 / 2.0;
        let dist = |q: u32| {
            let (a, b) = ((q % self.samples) as f32, (q / self.samples) as f32);
            (a - c).powi(2) + (b - c).powi(2)
        };
        let mut order: Vec<usize> = (0..subs.len()).collect();
        order.sort_by(|&a, &b| dist(subs[a].q).total_cmp(&dist(subs[b].q)).then(a.cmp(&b)));
        let points: Vec<(Vec3, Vec3, Vec3)> = subs.iter().map(|sb| self.point(sb)).collect();
        let Some(reference) = order.iter().copied().find(|&i| !self.buried(points[i])) else {
            // Wholly under something: no light reaches it (and the dilation
            // must not bring any).
            return (Rgb::BLACK, Rgb::BLACK);
        };
        let lift = |(p, ng, _): (Vec3, Vec3, Vec3)| p + ng * (4.0 * self.eps);
        let from = lift(points[reference]);
        let (mut l, mut m, mut n) = (Rgb::BLACK, Rgb::BLACK, 0u32);
        for (i, sb) in subs.iter().enumerate() {
            if i != reference && self.bvh.occluded(from, lift(points[i]) - from, 0.0, 1.0) {
                continue;
            }
            let (li, mi) = self.shade(sb, points[i], key, s2);
            l += li;
            m += mi;
            n += 1;
        }
        let inv = 1.0 / n.max(1) as f32;
        (l * inv, m * inv)
    }

    /// A sub-point's position, geometric normal and shading normal.
    fn point(&self, sb: &Sub) -> (Vec3, Vec3, Vec3) {
        let mesh = self.mesh();
        let e = sb.element as usize;
        let ids = mesh.elements()[e].vertex_ids();
        let ng = mesh.surface_of(e).normal;
        let mut p = Vec3::ZERO;
        let mut ns = Vec3::ZERO;
        for (k, &v) in ids.iter().enumerate() {
            p += mesh.positions()[v as usize] * sb.w[k];
            let n = mesh.normals()[v as usize];
            ns += if n.dot(ng) < 0.0 { -n } else { n } * sb.w[k];
        }
        (p, ng, ns.try_normalize().unwrap_or(ng))
    }

    /// Whether most of [`BURIAL_RAYS`] rays from the point (its normal and
    /// four directions 60 degrees off it) meet the back of a one-sided
    /// surface: it lies inside a closed object or under a wall.
    fn buried(&self, (p, ng, _): (Vec3, Vec3, Vec3)) -> bool {
        let mesh = self.mesh();
        let t = ng.any_orthonormal_vector();
        let b = ng.cross(t);
        let (c, s) = (0.5f32, 0.866_025_4f32);
        let dirs = [
            ng,
            ng * c + t * s,
            ng * c - t * s,
            ng * c + b * s,
            ng * c - b * s,
        ];
        let o = p + ng * (4.0 * self.eps);
        let backs = dirs
            .iter()
            .filter(|&&d| {
                self.bvh
                    .intersect(o, d, 0.0, f32::INFINITY)
                    .is_some_and(|hit| {
                        let surf = mesh.surface_of(hit.id as usize);
                        !surf.two_sided && surf.normal.dot(d) > 0.0
                    })
            })
            .count();
        2 * backs > BURIAL_RAYS
    }

    /// A sub-point's radiance and irradiance (module docs).
    fn shade(&self, sb: &Sub, (p, ng, ns): (Vec3, Vec3, Vec3), key: u64, total: u32) -> (Rgb, Rgb) {
        let mesh = self.mesh();
        let e = sb.element as usize;
        let ids = mesh.elements()[e].vertex_ids();
        let hd = match &self.lights {
            Some(lights) => {
                let at = DirectPoint {
                    p,
                    origin: p + ng * self.eps,
                    ng,
                    ns,
                };
                let numbers = |_| estimate_numbers(sb.q, total, key);
                let mut tally = Tally::default();
                lights.irradiance_sum(mesh, &self.post, &at, 1, numbers, &mut tally)
            }
            None => Rgb::BLACK,
        };
        let rho = mesh.reflectance(e);
        let inv_pi = std::f32::consts::FRAC_1_PI;
        let textured = mesh.element_uvs(e).is_some() && mesh.material_of(e).kd_map.is_some();
        if textured {
            let mut hr = Rgb::BLACK;
            for (k, &v) in ids.iter().enumerate() {
                let r = mesh.vertex_reflectance(v as usize).unwrap_or(Rgb::WHITE);
                let inv = r.map(|x| if x > 0.0 { 1.0 / x } else { 0.0 });
                hr += self.rest[v as usize] * inv * sb.w[k];
            }
            let m = (hr + hd) * inv_pi;
            return (m * rho, m);
        }
        let mut b = Rgb::BLACK;
        for (k, &v) in ids.iter().enumerate() {
            b += self.rest[v as usize] * sb.w[k];
        }
        let l = (b + rho * hd) * inv_pi;
        let m = Rgb(std::array::from_fn(|c| {
            if rho.0[c] > 0.0 {
                l.0[c] / rho.0[c]
            } else {
                l.0[c]
            }
        }));
        (l, m)
    }
}

/// Chart `c`'s elements' sub-points (`samples` x `samples` per texel)
/// binned by the texel of its padded rectangle they fall in (row-major),
/// each sub-point in one element only.
fn bin(mesh: &Mesh, atlas: &Atlas, c: &Chart, samples: u32) -> Vec<Vec<Sub>> {
    let s = samples;
    let (w, h) = (c.size[0] + 2 * PADDING, c.size[1] + 2 * PADDING);
    let mut subs: Vec<Vec<Sub>> = vec![Vec::new(); (w * h) as usize];
    let mut taken = vec![false; (w * h * s * s) as usize];
    let patches = c.surfaces.iter().flat_map(|&sf| {
        let ps = mesh.surfaces()[sf as usize].patches.clone();
        ps.map(move |p| (sf, p))
    });
    for (sf, p) in patches {
        for e in mesh.patches()[p as usize].elements.clone() {
            let (corners, n) = mesh.element_corners(e as usize);
            let t: Vec<[f32; 2]> = corners[..n]
                .iter()
                .map(|&q| {
                    let x = atlas.texel_at(sf, q).unwrap_or([0.0; 2]);
                    [x[0] - c.at[0] as f32, x[1] - c.at[1] as f32]
                })
                .collect();
            for k in 1..n - 1 {
                let tri = [t[0], t[k], t[k + 1]];
                let lo = |a: usize| tri.iter().map(|v| v[a]).fold(f32::INFINITY, f32::min);
                let hi = |a: usize| tri.iter().map(|v| v[a]).fold(f32::NEG_INFINITY, f32::max);
                let x0 = (lo(0).floor().max(0.0) as u32).min(w - 1);
                let x1 = (hi(0).ceil().max(0.0) as u32).min(w);
                let y0 = (lo(1).floor().max(0.0) as u32).min(h - 1);
                let y1 = (hi(1).ceil().max(0.0) as u32).min(h);
                for y in y0..y1 {
                    for x in x0..x1 {
                        for q in 0..s * s {
                            let pt = [
                                x as f32 + ((q % s) as f32 + 0.5) / s as f32,
                                y as f32 + ((q / s) as f32 + 0.5) / s as f32,
                            ];
                            let slot = ((y * w + x) * s * s + q) as usize;
                            if taken[slot] {
                                continue;
                            }
                            let Some(b) = barycentric(tri, pt) else {
                                continue;
                            };
                            taken[slot] = true;
                            let mut wts = [0.0; 4];
                            wts[0] = b[0];
                            wts[k] = b[1];
                            wts[k + 1] = b[2];
                            subs[(y * w + x) as usize].push(Sub {
                                element: e,
                                w: wts,
                                q,
                            });
                        }
                    }
                }
            }
        }
    }
    subs
}

/// Per page, the texels with a sub-point on a surface (those [`Lighting`]
/// lights; their count is the fill ratio's numerator), found without
/// lighting them.
pub fn covered(mesh: &Mesh, atlas: &Atlas, samples: u32) -> Vec<Vec<bool>> {
    let side = atlas.size;
    let per: Vec<Vec<(u32, u32)>> = atlas
        .charts
        .par_iter()
        .map(|c| {
            let w = c.size[0] + 2 * PADDING;
            let subs = bin(mesh, atlas, c, samples.clamp(1, 8));
            (0..subs.len() as u32)
                .filter(|&i| !subs[i as usize].is_empty())
                .map(|i| (c.at[0] + i % w, c.at[1] + i / w))
                .collect()
        })
        .collect();
    let mut pages = vec![vec![false; (side * side) as usize]; atlas.n_pages as usize];
    for (c, texels) in atlas.charts.iter().zip(per) {
        for (x, y) in texels {
            pages[c.page as usize][(y * side + x) as usize] = true;
        }
    }
    pages
}

/// A chart's padded texels (the progress unit).
pub fn padded_texels(c: &Chart) -> u64 {
    ((c.size[0] + 2 * PADDING) * (c.size[1] + 2 * PADDING)) as u64
}

/// The barycentric coordinates of `p` in 2D triangle `t`, if inside
/// (edges included, to a hair, so shared edges lose no sub-point).
fn barycentric(t: [[f32; 2]; 3], p: [f32; 2]) -> Option<[f32; 3]> {
    let d = (t[1][0] - t[0][0]) * (t[2][1] - t[0][1]) - (t[2][0] - t[0][0]) * (t[1][1] - t[0][1]);
    if d == 0.0 {
        return None;
    }
    let b1 = ((p[0] - t[0][0]) * (t[2][1] - t[0][1]) - (t[2][0] - t[0][0]) * (p[1] - t[0][1])) / d;
    let b2 = ((t[1][0] - t[0][0]) * (p[1] - t[0][1]) - (p[0] - t[0][0]) * (t[1][1] - t[0][1])) / d;
    let b0 = 1.0 - b1 - b2;
    let tol = -1e-5;
    (b0 >= tol && b1 >= tol && b2 >= tol).then_some([b0, b1, b2])
}
