//! The postprocess's side of direct light at the pixel
//! ([`crate::render::direct`]): which of a pixel's samples carry its
//! estimates ([`DirectPlan`]), the BVH as the estimator's [`Shadows`], and
//! the direct radiance a sample shows. Public: [`Postprocess::direct_irradiance`],
//! the same estimate at any point, for callers that want irradiance (lux,
//! texels) rather than an image.

use crate::base::color::Rgb;
use crate::base::math::Vec3;
use crate::render::direct::{estimate_numbers, DirectPoint, LightNumbers, Shadows, Tally};

use super::display::DisplayElement;
use super::Postprocess;

/// Which of a pixel's `s x s` samples carry its direct-light estimates,
/// and how many each: `direct_samples` estimates a pixel, on a sub-grid
/// of the samples (every `s / t`-th in each direction, at an offset drawn
/// per pixel) when that count is a square `t^2` whose side divides `s`, on
/// a pseudo-random subset otherwise, several a sample when it exceeds the
/// samples. Each carrying sample stands for `n / m` samples.
#[derive(Clone, Copy)]
pub(super) struct DirectPlan {
    s: u32,
    /// Samples carrying estimates.
    pub m: u32,
    /// Estimates per carrying sample.
    pub r: u32,
    grid: Option<(u32, u32, u32)>,
    /// Picks the carriers.
    key: u64,
    /// Draws the estimates' numbers.
    numbers_key: u64,
}

impl DirectPlan {
    pub(super) fn new(s: u32, direct_samples: u32, key: u64) -> DirectPlan {
        let n = s * s;
        if direct_samples >= n {
            return DirectPlan {
                s,
                m: n,
                r: direct_samples / n,
                grid: None,
                key,
                numbers_key: key,
            };
        }
        let t = (direct_samples as f64).sqrt().round() as u32;
        let grid = (t * t == direct_samples && s % t == 0).then(|| {
            let stride = s / t;
            let h = crate::base::math::hash_u64(key ^ 0x00ff_5e70);
            (
                stride,
                (h % stride as u64) as u32,
                ((h >> 32) % stride as u64) as u32,
            )
        });
        DirectPlan {
            s,
            m: direct_samples,
            r: 1,
            grid,
            key,
            numbers_key: key,
        }
    }

    /// The same carriers with `factor` times the estimates each, drawn
    /// afresh (a penumbra's second pass).
    pub(super) fn refined(&self, factor: u32) -> DirectPlan {
        DirectPlan {
            r: self.r * factor,
            numbers_key: crate::base::math::hash_u64(self.numbers_key ^ 0x2e7a),
            ..*self
        }
    }

    /// Samples of the pixel.
    pub(super) fn samples(&self) -> u32 {
        self.s * self.s
    }

    /// The index (`0..m`) of the estimates sample `(x, y)` of the block
    /// carries, if it carries any.
    pub(super) fn carrier(&self, x: u32, y: u32) -> Option<u32> {
        let n = self.s * self.s;
        if self.m == n {
            return Some(y * self.s + x);
        }
        if let Some((stride, ox, oy)) = self.grid {
            let t = self.s / stride;
            return (x % stride == ox && y % stride == oy).then(|| (y / stride) * t + x / stride);
        }
        let k = crate::base::math::permute(y * self.s + x, n, self.key as u32);
        (k < self.m).then_some(k)
    }

    /// The numbers of estimate `i` (`0..r`) of carrier `k`: stratified
    /// over the pixel's `m r` estimates (a jittered grid in a permuted
    /// order) for the position on a polygon, another such for a sun's
    /// disc, and a plain one for the polygon's pick.
    pub(super) fn numbers(&self, k: u32, i: u32) -> (LightNumbers, (f32, f32)) {
        estimate_numbers(k * self.r + i, self.m * self.r, self.numbers_key)
    }
}

impl Shadows for Postprocess<'_> {
    fn blocked(&self, o: Vec3, w: Vec3) -> bool {
        self.bvh().occluded(o, w, 0.0, 1.0 - 1e-4)
    }
    fn transmittance(&self, o: Vec3, d: Vec3, t_max: f32) -> Rgb {
        Postprocess::transmittance(self, o, d, t_max)
    }
}

impl Postprocess<'_> {
    /// The direct radiance `kd E / pi` leaving element `e` (`el`) at `p`
    /// (corner weights `w`) towards the camera: the mean of `plan.r`
    /// estimates of carrier `k` ([`DirectPlan`]), `kd` the texel's where
    /// the element is textured; `tally` counts its shadow rays to extended
    /// lights. Black unless the render computes direct light per pixel.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn direct_radiance(
        &self,
        e: u32,
        el: &DisplayElement,
        p: Vec3,
        w: &[f32; 4],
        plan: &DirectPlan,
        k: u32,
        tally: &mut Tally,
    ) -> Rgb {
        if self.pixel_direct.is_none() {
            return Rgb::BLACK;
        }
        let mesh = self.solution.mesh();
        let h = self.direct_sum(el, p, w, plan, k, tally);
        let kd = match el.textured {
            true => mesh
                .uv_at(e as usize, w)
                .map(|uv| mesh.material_of(e as usize).kd_at(uv))
                .unwrap_or_else(|| mesh.reflectance(e as usize)),
            false => mesh.reflectance(e as usize),
        };
        kd * h * (std::f32::consts::FRAC_1_PI / plan.r as f32)
    }

    /// The direct irradiance at `p` of `el` (corner weights `w`): the
    /// mean of carrier `k`'s `plan.r` estimates, what
    /// [`Postprocess::direct_radiance`] shows times `kd / pi`. Black
    /// unless the render computes direct light per pixel.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn direct_irradiance_sample(
        &self,
        el: &DisplayElement,
        p: Vec3,
        w: &[f32; 4],
        plan: &DirectPlan,
        k: u32,
        tally: &mut Tally,
    ) -> Rgb {
        if self.pixel_direct.is_none() {
            return Rgb::BLACK;
        }
        self.direct_sum(el, p, w, plan, k, tally) * (1.0 / plan.r as f32)
    }

    /// The sum of carrier `k`'s `plan.r` direct irradiance estimates at
    /// `p` of `el` (the render computes direct light per pixel).
    fn direct_sum(
        &self,
        el: &DisplayElement,
        p: Vec3,
        w: &[f32; 4],
        plan: &DirectPlan,
        k: u32,
        tally: &mut Tally,
    ) -> Rgb {
        let Some((lights, _)) = &self.pixel_direct else {
            return Rgb::BLACK;
        };
        let ng = el.normal;
        let ns = self.shading_normal(el, w);
        let at = DirectPoint {
            p,
            origin: p + ng * self.eps,
            ng,
            ns,
        };
        let numbers = |i| plan.numbers(k, i);
        lights.irradiance_sum(self.solution.mesh(), self, &at, plan.r, numbers, tally)
    }

    /// The direct irradiance at surface point `p` (geometric normal `ng`,
    /// shading normal `ns`, both on the side being lit) from the
    /// solution's split emitters and its light sources, by `n` stratified
    /// estimates seeded by `key` ([`crate::render::direct::DirectLights::irradiance`]),
    /// shadow rays starting just off the surface and passing clear panes as
    /// the render's do. `None` unless this postprocess computes direct light
    /// per pixel (`render.direct = "pixel"` and a solution that kept its
    /// direct light apart), when the solution's own values hold it all.
    pub fn direct_irradiance(&self, p: Vec3, ng: Vec3, ns: Vec3, n: u32, key: u64) -> Option<Rgb> {
        let (lights, _) = self.pixel_direct.as_ref()?;
        let at = DirectPoint {
            p,
            origin: p + ng * self.eps,
            ng,
            ns,
        };
        Some(lights.irradiance(self.solution.mesh(), self, &at, n, key))
    }
}
