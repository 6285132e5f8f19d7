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

/// What one gather ray met ([`Postprocess::gather_with`]).
#[derive(Debug)]
pub enum GatherRay<'p> {
    /// It left the scene along this unit direction (the sky's).
    Escaped(Vec3),
    /// It met the front of a surface (or a two-sided sheet's twin).
    Hit(GatherHit<'p>),
    /// It met the back of a one-sided surface: no light leaves it.
    Back,
}

/// Where a gather ray landed: the element seen, its corner weights there,
/// and how its displayed radiance reads any vertex values.
#[derive(Debug)]
pub struct GatherHit<'p> {
    post: &'p Postprocess<'p>,
    element: u32,
    weights: [f32; 4],
}

impl GatherHit<'_> {
    /// The element met (the twin where a two-sided sheet was met from
    /// behind).
    pub fn element(&self) -> u32 {
        self.element
    }

    /// The solution's diffuse radiance there, the emission of an emitter
    /// the direct estimate samples left out (what
    /// [`Postprocess::gathered_irradiance`] adds).
    pub fn radiance(&self) -> Rgb {
        let post = self.post;
        let e = self.element;
        let el = &post.elements[e as usize];
        let mut l = post.diffuse_with(e, el, &self.weights);
        if let Some(split) = post.solution.direct_split() {
            let mesh = post.solution.mesh();
            let patch = mesh.elements()[e as usize].patch;
            if post.pixel_direct.is_some() && split.emitters.binary_search(&patch).is_ok() {
                l = (l - mesh.material_of(e as usize).emission).map(|c| c.max(0.0));
            }
        }
        l
    }

    /// The displayed radiance as a linear map of vertex radiosities, for
    /// reading many vertex arrays at this point: `(offset, [(vertex,
    /// weight)], corners)` with radiance `offset + sum weight B_vertex`
    /// (the 1 / pi folded into the weights; texture too).
    pub fn linear_display(&self) -> (Rgb, [(u32, Rgb); 4], usize) {
        let el = &self.post.elements[self.element as usize];
        self.post.linear_display(self.element, el, &self.weights)
    }
}

impl Postprocess<'_> {
    /// The irradiance at `p` facing unit `n` from what the direct estimate
    /// leaves out (see the module), by `rays` cosine rays seeded by `key`.
    pub fn gathered_irradiance(&self, p: Vec3, n: Vec3, rays: u32, key: u64) -> Rgb {
        let mut sum = Rgb::BLACK;
        self.gather_with(p, n, rays, key, |ray| {
            sum += match ray {
                GatherRay::Escaped(d) => self.sky(d),
                GatherRay::Hit(hit) => hit.radiance(),
                GatherRay::Back => Rgb::BLACK,
            }
        });
        sum * (std::f32::consts::PI / rays.max(1) as f32)
    }

    /// The gather's rays at `p` facing unit `n`: `rays` cosine-distributed
    /// directions, stratified on a `sqrt(rays)` square grid and seeded by
    /// `key`, each handed to `visit` with what it met. Each ray stands for
    /// `pi / rays` of the irradiance per unit radiance it brings back.
    pub fn gather_with(
        &self,
        p: Vec3,
        n: Vec3,
        rays: u32,
        key: u64,
        mut visit: impl FnMut(GatherRay<'_>),
    ) {
        let frame = Frame::from_normal(n);
        let origin = p + n * self.eps;
        let side = ((rays as f64).sqrt() as u32).max(1);
        let mut rng = HashStream(hash_u64(key ^ 0x6a7e_5e45));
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
            visit(self.gather_ray(origin, d));
        }
    }

    /// What one gather ray from `origin` along unit `d` meets.
    fn gather_ray(&self, origin: Vec3, d: Vec3) -> GatherRay<'_> {
        let Some(hit) = self.bvh().intersect(origin, d, 0.0, f32::INFINITY) else {
            return GatherRay::Escaped(d);
        };
        let el = &self.elements[hit.id as usize];
        let e = if el.normal.dot(d) < 0.0 {
            hit.id
        } else if el.twin != NO_TWIN {
            el.twin
        } else {
            return GatherRay::Back;
        };
        let el = &self.elements[e as usize];
        GatherRay::Hit(GatherHit {
            post: self,
            element: e,
            weights: Self::weights(el, origin + d * hit.t),
        })
    }

    /// The share of light from `o` along unit `d` for up to `t_max` that
    /// arrives through what the renderers' shadow rays pass (clear panes
    /// by [`crate::scene::material::Material::pane_transmittance`];
    /// everything else blocks): the sun at a sensor.
    pub fn shadow_transmittance(&self, o: Vec3, d: Vec3, t_max: f32) -> Rgb {
        self.transmittance(o, d, t_max)
    }

    /// The offset the renderers step off a surface before casting.
    pub fn ray_offset(&self) -> f32 {
        self.eps
    }
}
