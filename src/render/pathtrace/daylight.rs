//! Next-event estimation of the delta lights (suns, point and spot
//! lights) in the path tracer: at diffuse bounces and through glossy lobes
//! (the glint), with shadow rays that pass thin clear sheets (window
//! panes) weighted by their transmittance.

use super::Tracer;
use crate::base::color::Rgb;
use crate::base::math::{HashStream, Vec3};
use crate::scene::lobe::Lobe;

impl Tracer<'_> {
    /// Next-event estimation of the suns and point lights at a diffuse
    /// bounce at `p` about the side normal `side`: the reflected radiance
    /// per unit diffuse reflectance, sum of E_i cos_i / pi over the lights
    /// a shadow ray reaches ([`Tracer::transmittance`]). A point sun is one shadow ray along its direction; a
    /// disc sun one direction uniform in its cone, carrying E / Omega over
    /// the density 1 / Omega (so again E cos / pi). Delta lights cannot be
    /// hit by BSDF sampling, so there is no MIS weight.
    pub(super) fn direct_daylight(&self, p: Vec3, side: Vec3, rng: &mut HashStream) -> Rgb {
        let mut sum = Rgb::BLACK;
        let o = p + side * self.eps;
        for l in self
            .daylight
            .sample_all(o, &mut || (rng.uniform(), rng.uniform()))
        {
            let cos = l.direction.dot(side);
            if cos > 0.0 {
                sum += l.irradiance * self.transmittance(o, l.direction, l.distance) * cos;
            }
        }
        sum * std::f32::consts::FRAC_1_PI
    }

    /// Next-event estimation of the suns and point lights through a glossy
    /// lobe `shape` about `axis`, at `p` on the side `side_n` (unit): the
    /// lobe's density towards each light times its irradiance there, the
    /// postprocess's glint (a lobe sampled exactly reflects
    /// `k * pdf(w) * L(w) dw`, so a delta light of irradiance E gives
    /// `k * pdf * E`). Ideal mirrors (no lobe) never see a delta light.
    /// The lights are sampled from the surface point `p` itself and only
    /// the shadow ray leaves from the offset origin: a point light's
    /// direction from the offset point is off by up to `eps / r`, which the
    /// narrow lobes of shiny finishes turn into percents (issue 22).
    pub(super) fn glint(
        &self,
        p: Vec3,
        axis: Vec3,
        side_n: Vec3,
        shape: &Lobe,
        rng: &mut HashStream,
    ) -> Rgb {
        let mut sum = Rgb::BLACK;
        let axis = axis.normalize();
        let o = p + side_n * self.eps;
        for l in self
            .daylight
            .sample_all(p, &mut || (rng.uniform(), rng.uniform()))
        {
            let pdf = shape.pdf(l.direction.dot(axis) as f64) as f32;
            if pdf > 0.0 && l.direction.dot(side_n) > 0.0 {
                sum += l.irradiance * self.transmittance(o, l.direction, l.distance) * pdf;
            }
        }
        sum
    }

    /// The share of a light's radiance that reaches `o` along unit `d`
    /// from up to `t_max` away
    /// ([`crate::visibility::accel::Bvh::transmittance`]): white when
    /// nothing is in the way, black behind an opaque surface, and through
    /// thin clear sheets (window panes: `thin`, transmission of spread 0,
    /// no translucency map) the product of their specular transmittance at
    /// that angle (Fresnel of a thin slab for a dielectric), the direction
    /// kept. BSDF sampling can reach an area emitter through a pane but
    /// never a delta light, so only these shadow rays pass panes; the area
    /// emitters' keep the any-hit test.
    pub(super) fn transmittance(&self, o: Vec3, d: Vec3, t_max: f32) -> Rgb {
        self.bvh.transmittance(o, d, t_max, self.eps, |hit| {
            let t = &self.tris[hit.id as usize];
            self.materials[t.material as usize].pane_transmittance(d, t.normal)
        })
    }
}
