//! The irradiance a point receives from the solution itself: a gather of
//! cosine-distributed rays over its hemisphere, each bringing back the
//! Gouraud-interpolated diffuse radiance of what it meets (the same
//! display the renderer shows) or the sky where it escapes.
//!
//! With the direct light at the pixel ([`Postprocess::direct_irradiance`])
//! this completes a sensor's irradiance: the emitting patches the direct
//! estimate samples (the solution's split) have their emission left out
//! here, so nothing is counted twice; every other surface brings its whole
//! radiosity (the light it reflects, and its emission if the split left
//! it in the solution), and escaping rays the sky (the direct estimate has
//! no sky). E = (pi / N) sum L over N cosine rays (stratified on a
//! sqrt(N) x sqrt(N) grid, seeded by the caller's key). Specular surfaces
//! count as diffuse here.

use super::{Postprocess, NO_TWIN};
use crate::base::color::Rgb;
use crate::base::math::{cosine_hemisphere, hash_u64, Frame, HashStream, Vec3};

impl Postprocess<'_> {
    /// The irradiance at `p` facing unit `n` from what the direct estimate
    /// leaves out (see the module), by `rays` cosine rays seeded by `key`.
    pub fn gathered_irradiance(&self, p: Vec3, n: Vec3, rays: u32, key: u64) -> Rgb {
        let frame = Frame::from_normal(n);
        let origin = p + n * self.eps;
        let side = ((rays as f64).sqrt() as u32).max(1);
        let mut rng = HashStream(hash_u64(key ^ 0x6a7e_5e45));
        let mut sum = Rgb::BLACK;
        for k in 0..rays {
            let (u, v) = if k < side * side {
                (
                    ((k % side) as f32 + rng.uniform()) / side as f32,
                    ((k / side) as f32 + rng.uniform()) / side as f32,
                )
            } else {
                (rng.uniform(), rng.uniform())
            };
            let l = cosine_hemisphere(u, v);
            let d = frame.t * l.x + frame.b * l.y + frame.n * l.z;
            sum += self.gathered_radiance(origin, d);
        }
        sum * (std::f32::consts::PI / rays.max(1) as f32)
    }

    /// The diffuse radiance along one gather ray.
    fn gathered_radiance(&self, origin: Vec3, d: Vec3) -> Rgb {
        let Some(hit) = self.bvh().intersect(origin, d, 0.0, f32::INFINITY) else {
            return self.sky(d);
        };
        let el = &self.elements[hit.id as usize];
        let e = if el.normal.dot(d) < 0.0 {
            hit.id
        } else if el.twin != NO_TWIN {
            el.twin
        } else {
            // The back of a one-sided surface: no light leaves it.
            return Rgb::BLACK;
        };
        let el = &self.elements[e as usize];
        let w = Self::weights(el, origin + d * hit.t);
        let mut l = self.diffuse_with(e, el, &w);
        if let Some(split) = self.solution.direct_split() {
            let mesh = self.solution.mesh();
            let patch = mesh.elements()[e as usize].patch;
            if self.pixel_direct.is_some() && split.emitters.binary_search(&patch).is_ok() {
                l = (l - mesh.material_of(e as usize).emission).map(|c| c.max(0.0));
            }
        }
        l
    }
}
