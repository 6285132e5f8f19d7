//! One bounce of a path: the surface a path hit as its bounce sees it
//! (side and shading normals, the specular split, the four lobes' weights),
//! the lobe picked by weight, the specular bounce (glint, then a lobe
//! sample) and the diffuse one (next-event estimation of the area emitters
//! and of the delta lights, then a cosine sample), and both halves of the
//! multiple importance sampling of the area emitters. Its own file because
//! it is the shading that `radiance`'s loop calls once a hit, apart from
//! the tracer's set-up and the camera's sampling.

use super::{Path, Tracer, Tri};
use crate::base::color::Rgb;
use crate::base::math::{self, Frame, HashStream, Vec3};
use crate::scene::lobe::{Lobe, SpecularSplit};
use crate::scene::material::Material;
use crate::visibility::accel::Hit;

impl Tracer<'_> {
    /// The MIS weight of an emitter a path hits: against the light
    /// sampler's density if the last bounce was diffuse (and so also
    /// light-sampled), 1 after a specular bounce or from the camera.
    #[inline]
    pub(super) fn emitter_weight(&self, hit: &Hit, t: &Tri, d: Vec3, last_pdf: f32) -> f32 {
        if last_pdf > 0.0 {
            let dist2 = (hit.t * d.length()).powi(2);
            let cos_l = -t.normal.dot(d.normalize());
            let light_pdf = self.light_pdf_area(hit.id) * dist2 / cos_l.max(1e-8);
            power_heuristic(last_pdf, light_pdf)
        } else {
            1.0
        }
    }

    /// The surface a path hit as its bounce sees it (side normal, shading
    /// normal, lobe weights); `None` where the path ends there (a one-sided
    /// surface seen from behind that bounds no transmitting solid).
    #[inline]
    pub(super) fn shading_point<'s>(
        &self,
        t: &'s Tri,
        m: &'s Material,
        hit: &Hit,
        p: Vec3,
        d: Vec3,
        front: bool,
    ) -> Option<ShadingPoint<'s>> {
        // A one-sided surface seen from behind is black, unless it
        // bounds a transmitting solid, seen from inside.
        let inside = !front && !m.two_sided;
        if inside && m.tf.is_black() {
            return None;
        }
        let n = if front { t.normal } else { -t.normal };
        let ns = match t.normals {
            Some(c) => {
                let v = c[0] * (1.0 - hit.u - hit.v) + c[1] * hit.u + c[2] * hit.v;
                let v = if v.dot(n) < 0.0 { -v } else { v };
                v.try_normalize().unwrap_or(n)
            }
            None => n,
        };
        let dn = d.normalize();
        let split = if m.ks.is_black() && m.tf.is_black() {
            None
        } else {
            Some(SpecularSplit::new(m, dn, n, ns, inside))
        };
        let (kd, td) = if inside {
            (Rgb::BLACK, Rgb::BLACK)
        } else {
            let kd = match t.uvs {
                // The texel at the hit: the postprocess's own lookup.
                Some(uv) => m.kd_at(uv[0] * (1.0 - hit.u - hit.v) + uv[1] * hit.u + uv[2] * hit.v),
                None => m.kd,
            };
            (kd, m.td)
        };
        let (kr, kt) = split.map_or((Rgb::BLACK, Rgb::BLACK), |s| (s.reflect, s.transmit));
        Some(ShadingPoint {
            t,
            m,
            p,
            n,
            split,
            lobes: [kd, td, kr, kt],
        })
    }

    /// A specular bounce (lobe 2 reflection, 3 transmission): the delta
    /// lights through the lobe (the glint), then a direction sampled from
    /// it; false where that direction is blocked by the surface itself.
    #[inline]
    pub(super) fn specular_bounce(
        &self,
        path: &mut Path,
        at: &ShadingPoint,
        lobe: usize,
        k: Rgb,
        p_lobe: f32,
        rng: &mut HashStream,
    ) -> bool {
        let (t, m, p, n) = (at.t, at.m, at.p, at.n);
        let split = at.split.expect("specular lobes come with a split");
        let (axis, spread, side) = if lobe == 2 {
            (split.reflected, m.spread, 1.0)
        } else {
            let side = if split.transmits_through { -1.0 } else { 1.0 };
            let spread = match &self.maps[t.material as usize] {
                // The map's frame follows the polygon's front.
                Some(map) => map.spread_at(t.origin, t.normal, p),
                None => m.tspread,
            };
            (split.transmitted, spread, side)
        };
        let shape = Lobe::new(spread);
        if let Some(shape) = &shape {
            let g = self.glint(p, axis, n * side, shape, rng);
            if !g.is_black() {
                path.l += path.throughput * k * g / p_lobe;
            }
        }
        let dir = match shape {
            Some(l) => Frame::from_normal(axis).to_world(l.sample(rng.uniform(), rng.uniform())),
            None => axis,
        };
        if dir.dot(n) * side <= 0.0 {
            return false;
        }
        path.d = dir;
        path.o = p + n * (self.eps * side);
        path.throughput = path.throughput * k / p_lobe;
        path.last_pdf = 0.0;
        true
    }

    /// A diffuse bounce, reflection (lobe 0) or transmission (lobe 1):
    /// next-event estimation of the area emitters (MIS) and of the delta
    /// lights, then a cosine-weighted direction on that side.
    #[inline]
    pub(super) fn diffuse_bounce(
        &self,
        path: &mut Path,
        at: &ShadingPoint,
        lobe: usize,
        k: Rgb,
        p_lobe: f32,
        rng: &mut HashStream,
    ) {
        let (p, n) = (at.p, at.n);
        // About the side normal `side`.
        let side = if lobe == 0 { n } else { -n };
        if let Some(e) = self.area_light_nee(p, side, p_lobe, rng) {
            path.l += path.throughput * k * e.0 * e.1;
        }
        let direct = self.direct_daylight(p, side, rng);
        if !direct.is_black() {
            path.l += path.throughput * k * direct / p_lobe;
        }
        // Cosine-weighted direction on that side.
        let (u1, u2) = (rng.uniform(), rng.uniform());
        let local = math::cosine_hemisphere(u1, u2);
        path.d = Frame::from_normal(side).to_world(local);
        path.o = p;
        path.throughput = path.throughput * k / p_lobe;
        path.last_pdf = p_lobe * local.z * std::f32::consts::FRAC_1_PI;
    }

    /// Next-event estimation of the area emitters from `p` on the side
    /// `side`: one shadow ray to a point the light sampler picks, as the
    /// emitter's radiance and the factor (cosine, densities, MIS weight)
    /// that it is weighted by; `None` where it is unseen.
    #[inline]
    fn area_light_nee(
        &self,
        p: Vec3,
        side: Vec3,
        p_lobe: f32,
        rng: &mut HashStream,
    ) -> Option<(Rgb, f32)> {
        let (q, id, pdf_area) = self.sample_light(rng)?;
        let to = q - p;
        let dist2 = to.length_squared();
        let wi = to / dist2.sqrt();
        let lt = &self.tris[id as usize];
        let cos = wi.dot(side);
        let cos_l = -lt.normal.dot(wi);
        if cos > 0.0
            && cos_l > 0.0
            && !self.bvh.occluded(
                p + side * self.eps,
                to,
                self.t_min(p) / dist2.sqrt(),
                1.0 - 1e-4,
            )
        {
            let light_pdf = pdf_area * dist2 / cos_l;
            let bsdf_pdf = p_lobe * cos * std::f32::consts::FRAC_1_PI;
            let w = power_heuristic(light_pdf, bsdf_pdf);
            let le = self.materials[lt.material as usize].emission;
            Some((
                le,
                std::f32::consts::FRAC_1_PI * cos / light_pdf * w / p_lobe,
            ))
        } else {
            None
        }
    }
}

/// Where a path hit, as its bounce needs it: the triangle, its material,
/// the point, the normal on the path's side, the specular split and the
/// four lobes' weights (diffuse reflection, diffuse transmission, specular
/// reflection, specular transmission).
pub(super) struct ShadingPoint<'s> {
    t: &'s Tri,
    m: &'s Material,
    p: Vec3,
    n: Vec3,
    split: Option<SpecularSplit>,
    lobes: [Rgb; 4],
}

impl ShadingPoint<'_> {
    /// Picks a lobe by its mean weight: (lobe, its weight, its
    /// probability); `None` where no lobe carries light on.
    #[inline]
    pub(super) fn pick_lobe(&self, rng: &mut HashStream) -> Option<(usize, Rgb, f32)> {
        let [kd, td, kr, kt] = self.lobes;
        let weights = [kd.sum(), td.sum(), kr.sum(), kt.sum()];
        let total: f32 = weights.iter().sum();
        if total <= 0.0 {
            return None;
        }
        let x = rng.uniform() * total;
        let mut lobe = 0;
        let mut acc = weights[0];
        while lobe < 3 && x >= acc {
            lobe += 1;
            acc += weights[lobe];
        }
        let k = [kd, td, kr, kt][lobe];
        let p_lobe = weights[lobe] / total;
        Some((lobe, k, p_lobe))
    }
}

fn power_heuristic(a: f32, b: f32) -> f32 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 > 0.0 {
        a2 / (a2 + b2)
    } else {
        0.0
    }
}
