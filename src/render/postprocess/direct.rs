//! Direct light at the pixel (issue 19): the irradiance at an image
//! sample's surface point from the emitting polygons and the light
//! sources, by shadow rays, added to the solution's interpolated rest
//! ([`crate::radiosity::DirectSplit`]). This is what the two-pass method's
//! successors did with its diffuse solution (Chen, Rushmeier, Miller &
//! Turner 1991; Shirley 1990; Radiance's direct calculation, Ward 1994):
//! direct light carries the sharp detail (shadow edges, sun patches,
//! penumbrae) that interpolation between receivers blurs.
//!
//! Emitting polygons (at most [`ANALYTIC_EMITTERS`]) are estimated with
//! their exact unoccluded irradiance as a control variate: Lambert's
//! contour formula gives each polygon's unshadowed irradiance `E_l`, a
//! polygon is picked in proportion to it, a point `y` on it (uniformly by
//! area for a small or far polygon, by solid angle for a large, near one,
//! where the term becomes `L_l Omega_l cos (1 - V) / P_l`), and
//!
//! ```text
//! E = sum_l E_l - (L_l cos cos' / r^2) A_l (1 - V(y)) / P_l,
//! ```
//!
//! unbiased for any visibility `V`, and exact (no noise at all) where the
//! polygon is wholly seen or its cosine-weighted light is all blocked
//! evenly: noise is left only in penumbrae. Beyond that many polygons they
//! are picked by power and the plain area estimator is used. Light
//! sources (suns with their disc, point and spot lights, any
//! [`crate::scene::light::Light`]) get one shadow ray each, through clear
//! panes as the postprocess's other shadow rays go.
//!
//! The visibility rules are the preprocesses': rays to emitting polygons
//! are blocked by any surface (light through windows stays in the
//! solution's rest), rays to light sources pass thin clear panes.

mod emitter;

use crate::base::color::Rgb;
use crate::base::math::Vec3;
use crate::mesh::Mesh;
use crate::radiosity::DirectSplit;

use emitter::{emitters, Emitter};

use super::display::DisplayElement;
use super::Postprocess;

/// Emitting polygons up to which each sample computes every polygon's
/// exact unoccluded irradiance (the control variate); beyond, polygons
/// are picked by power.
pub const ANALYTIC_EMITTERS: usize = 64;

/// Above this ratio of a polygon's area to its squared distance (about
/// its solid angle, sr) directions are sampled in its solid angle; below,
/// points by area, which is cheaper and as good where 1 / r^2 hardly
/// varies over it (the Cornell box's light from the floor: 0.05).
const NEAR_SOLID_ANGLE: f32 = 0.1;

/// The lights a render samples at its pixels.
pub(super) struct PixelLights {
    emitters: Vec<Emitter>,
    /// Cumulative power of `emitters` (for more than [`ANALYTIC_EMITTERS`]).
    power_cdf: Vec<f32>,
}

/// What a shadow ray from a sample point needs of the scene: whether
/// anything blocks `o + t w`, `t` in (0, 1), and what reaches `o` along
/// unit `d` from a light source `t_max` away.
pub(super) trait Shadows {
    fn blocked(&self, o: Vec3, w: Vec3) -> bool;
    fn transmittance(&self, o: Vec3, d: Vec3, t_max: f32) -> Rgb;
}

/// How the shadow rays to extended lights (polygons, disc suns) went: a
/// pixel whose rays were both seen and blocked is in a penumbra, where
/// more estimates pay.
#[derive(Clone, Copy, Default)]
pub(super) struct Tally {
    pub seen: u32,
    pub blocked: u32,
}

impl Tally {
    pub(super) fn mixed(&self) -> bool {
        self.seen > 0 && self.blocked > 0
    }
}

/// The emitting polygons' exact unoccluded irradiance at one point
/// ([`PixelLights::unoccluded`]; empty past [`ANALYTIC_EMITTERS`]).
pub(super) struct Unoccluded {
    weight: [f32; ANALYTIC_EMITTERS],
    total: Rgb,
    sum: f32,
}

/// The random numbers one estimate draws: a point of the unit square for
/// the position on the light (stratified by the caller), and a number
/// for the polygon's pick.
#[derive(Clone, Copy)]
pub(super) struct LightNumbers {
    pub square: (f32, f32),
    pub pick: f32,
}

impl PixelLights {
    /// The emitting polygons of `split` ([`emitters`]).
    pub(super) fn new(mesh: &Mesh, split: &DirectSplit) -> PixelLights {
        let emitters = emitters(mesh, split);
        let mut total = 0.0;
        let power_cdf = emitters
            .iter()
            .map(|e| {
                total += e.radiance.sum() * e.area;
                total
            })
            .collect();
        PixelLights {
            emitters,
            power_cdf,
        }
    }

    /// Each polygon's exact unoccluded irradiance at `p` (shading normal
    /// `ns`), from its front only: what every estimate at the point shares.
    pub(super) fn unoccluded(&self, p: Vec3, ns: Vec3) -> Unoccluded {
        let mut un = Unoccluded {
            weight: [0f32; ANALYTIC_EMITTERS],
            total: Rgb::BLACK,
            sum: 0.0,
        };
        if self.emitters.len() > ANALYTIC_EMITTERS {
            return un;
        }
        for (l, em) in self.emitters.iter().enumerate() {
            if (p - em.corners[0]).dot(em.normal) <= 0.0 {
                continue;
            }
            let e = em.radiance * (std::f32::consts::PI * em.point_factor(p, ns));
            un.weight[l] = e.sum();
            un.total += e;
            un.sum += un.weight[l];
        }
        un
    }

    /// Irradiance from the emitting polygons at `p` (geometric normal
    /// `ng`, shading normal `ns`, both on the side being lit, `un` its
    /// [`PixelLights::unoccluded`]); shadow rays start at `origin` (`p`
    /// just off the surface).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn emitters_at(
        &self,
        shadows: &dyn Shadows,
        p: Vec3,
        origin: Vec3,
        ng: Vec3,
        ns: Vec3,
        un: &Unoccluded,
        u: LightNumbers,
        tally: &mut Tally,
    ) -> Rgb {
        if self.emitters.is_empty() {
            return Rgb::BLACK;
        }
        if self.emitters.len() > ANALYTIC_EMITTERS {
            return self.by_power(shadows, p, origin, ng, ns, u, tally);
        }
        let (weight, total, sum) = (&un.weight, un.total, un.sum);
        if sum <= 0.0 {
            return Rgb::BLACK;
        }
        // Pick a polygon by its share.
        let mut x = u.pick * sum;
        let mut l = 0;
        while l + 1 < self.emitters.len() && (weight[l] <= 0.0 || x >= weight[l]) {
            x -= weight[l];
            l += 1;
        }
        if weight[l] <= 0.0 {
            return total;
        }
        let em = &self.emitters[l];
        let p_l = weight[l] / sum;
        // The point y and the term's unoccluded integrand over its density.
        let (y, term) = if em.area > NEAR_SOLID_ANGLE * (em.corners[0] - p).length_squared() {
            // Large and near: a direction uniform in its solid angle, so
            // the term is L Omega cos, free of the 1 / r^2 that makes area
            // sampling of such a light noisy.
            let pick = (x / weight[l]).clamp(0.0, 1.0 - f32::EPSILON);
            let Some((dir, omega)) = em.sample_direction(p, pick, u.square) else {
                return total;
            };
            let cos = ns.dot(dir);
            let denom = em.normal.dot(dir);
            if cos <= 0.0 || denom >= 0.0 {
                // Below the tangent plane: the clipped part, no term.
                return total;
            }
            let y = p + dir * ((em.corners[0] - p).dot(em.normal) / denom);
            (y, cos * omega)
        } else {
            // Small or far: a point uniform by area (cheaper; the 1 / r^2
            // hardly varies over it).
            let y = em.point(u.square.0, u.square.1);
            let to = y - p;
            let r2 = to.length_squared();
            if r2 <= 0.0 {
                return total;
            }
            let r = r2.sqrt();
            let (cos, cos_l) = (ns.dot(to) / r, -em.normal.dot(to) / r);
            if cos <= 0.0 || cos_l <= 0.0 {
                return total;
            }
            (y, cos * cos_l * em.area / r2)
        };
        let w = y - origin;
        if w.dot(ng) > 0.0 && !shadows.blocked(origin, w) {
            // Seen: the control variate's term vanishes.
            tally.seen += 1;
            return total;
        }
        tally.blocked += 1;
        // Not clamped: in an umbra the estimates scatter about zero, and
        // clamping each would brighten it (the pixel's sum is clamped).
        total - em.radiance * (term / p_l)
    }

    /// The plain estimator for many polygons: one picked by power, a point
    /// on it by area.
    #[allow(clippy::too_many_arguments)]
    fn by_power(
        &self,
        shadows: &dyn Shadows,
        p: Vec3,
        origin: Vec3,
        ng: Vec3,
        ns: Vec3,
        u: LightNumbers,
        tally: &mut Tally,
    ) -> Rgb {
        let total = *self.power_cdf.last().unwrap_or(&0.0);
        if total <= 0.0 {
            return Rgb::BLACK;
        }
        let x = u.pick * total;
        let l = self
            .power_cdf
            .partition_point(|&c| c <= x)
            .min(self.emitters.len() - 1);
        let em = &self.emitters[l];
        let y = em.point(u.square.0, u.square.1);
        let to = y - p;
        let r2 = to.length_squared();
        let w = y - origin;
        if r2 <= 0.0 || w.dot(ng) <= 0.0 {
            return Rgb::BLACK;
        }
        let r = r2.sqrt();
        let cos = ns.dot(to) / r;
        let cos_l = -em.normal.dot(to) / r;
        if cos <= 0.0 || cos_l <= 0.0 {
            return Rgb::BLACK;
        }
        if shadows.blocked(origin, w) {
            tally.blocked += 1;
            return Rgb::BLACK;
        }
        tally.seen += 1;
        let p_l = em.radiance.sum() * em.area / total;
        em.radiance * (cos * cos_l * em.area / (r2 * p_l))
    }
}

#[allow(clippy::too_many_arguments)]
/// Irradiance at `p` from the light sources of `mesh` (one shadow ray
/// each from `origin`, `square` placing it in a sun's disc), through clear
/// panes. The light is sampled at `p` itself, so the inverse square law is
/// the surface's, as the preprocesses sample it. Only the extended sources
/// (a disc sun) or only the others (one ray gives them exactly), as
/// `extended` says.
pub(super) fn sources_at(
    mesh: &Mesh,
    shadows: &dyn Shadows,
    p: Vec3,
    origin: Vec3,
    ng: Vec3,
    ns: Vec3,
    square: (f32, f32),
    tally: &mut Tally,
    extended: bool,
) -> Rgb {
    let mut h = Rgb::BLACK;
    for light in mesh.lights().sources() {
        if light.is_extended() != extended {
            continue;
        }
        let Some(s) = light.sample(p, &mut || square) else {
            continue;
        };
        let cos = ns.dot(s.direction);
        if cos <= 0.0 || ng.dot(s.direction) <= 0.0 {
            continue;
        }
        let t = shadows.transmittance(origin, s.direction, s.distance);
        if light.is_extended() {
            match t.is_black() {
                true => tally.blocked += 1,
                false => tally.seen += 1,
            }
        }
        if !t.is_black() {
            h += s.irradiance * t * cos;
        }
    }
    h
}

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
        use crate::base::math::{hash_unit, permute};
        let total = self.m * self.r;
        let q = k * self.r + i;
        let g = (total as f64).sqrt().ceil() as u32;
        let cells = g * g;
        let key = self.numbers_key;
        let jitter = |cell: u32, salt: u64| {
            (
                ((cell % g) as f32 + hash_unit(key ^ salt, 2 * q as u64)) / g as f32,
                ((cell / g) as f32 + hash_unit(key ^ salt, 2 * q as u64 + 1)) / g as f32,
            )
        };
        let polygon = jitter(permute(q, cells, key as u32), 0x5a3);
        let disc = jitter(permute(q, cells, (key >> 32) as u32), 0xd15c);
        let pick = hash_unit(key ^ 0x91c, q as u64);
        (
            LightNumbers {
                square: polygon,
                pick,
            },
            disc,
        )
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
        let Some((lights, _)) = &self.pixel_direct else {
            return Rgb::BLACK;
        };
        let mesh = self.solution.mesh();
        let ng = el.normal;
        let ns = self.shading_normal(el, w);
        let origin = p + ng * self.eps;
        // What every estimate at the point shares is computed once: the
        // polygons' unoccluded irradiance and the point-like sources.
        let un = lights.unoccluded(p, ns);
        let exact = (0.5, 0.5);
        let mut h = sources_at(mesh, self, p, origin, ng, ns, exact, tally, false) * plan.r as f32;
        for i in 0..plan.r {
            let (u, disc) = plan.numbers(k, i);
            h += lights.emitters_at(self, p, origin, ng, ns, &un, u, tally);
            h += sources_at(mesh, self, p, origin, ng, ns, disc, tally, true);
        }
        let kd = match el.textured {
            true => mesh
                .uv_at(e as usize, w)
                .map(|uv| mesh.material_of(e as usize).kd_at(uv))
                .unwrap_or_else(|| mesh.reflectance(e as usize)),
            false => mesh.reflectance(e as usize),
        };
        kd * h * (std::f32::consts::FRAC_1_PI / plan.r as f32)
    }
}
