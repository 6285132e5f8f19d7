//! Direct light at a point (issue 19): the irradiance at a surface point
//! (an image sample's, a sensor's, a light-map texel's) from the emitting
//! polygons and the light sources, by shadow rays, to be added to the
//! solution's rest ([`crate::radiosity::DirectSplit`]). This is what the
//! two-pass method's successors did with its diffuse solution (Chen,
//! Rushmeier, Miller & Turner 1991; Shirley 1990; Radiance's direct
//! calculation, Ward 1994): direct light carries the sharp detail (shadow
//! edges, sun patches, penumbrae) that interpolation between receivers
//! blurs. The postprocess uses it per pixel
//! (`render::postprocess`'s `direct`); [`DirectLights::irradiance`] is
//! the same estimator at any point, for whatever else wants lux or texels.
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
//! solution's rest), rays to light sources pass thin clear panes. The
//! caller says what blocks by its [`Shadows`].

mod emitter;

use crate::base::color::Rgb;
use crate::base::math::Vec3;
use crate::mesh::Mesh;
use crate::radiosity::DirectSplit;

use emitter::{emitters, Emitter};

/// Emitting polygons up to which each sample computes every polygon's
/// exact unoccluded irradiance (the control variate); beyond, polygons
/// are picked by power.
pub const ANALYTIC_EMITTERS: usize = 64;

/// Above this ratio of a polygon's area to its squared distance (about
/// its solid angle, sr) directions are sampled in its solid angle; below,
/// points by area, which is cheaper and as good where 1 / r^2 hardly
/// varies over it (the Cornell box's light from the floor: 0.05).
const NEAR_SOLID_ANGLE: f32 = 0.1;

/// The lights whose direct light is estimated at each point: the
/// emitting polygons a [`DirectSplit`] left out of its rest.
#[derive(Debug)]
pub struct DirectLights {
    emitters: Vec<Emitter>,
    /// Cumulative power of `emitters` (for more than [`ANALYTIC_EMITTERS`]).
    power_cdf: Vec<f32>,
}

/// What a shadow ray from a sample point needs of the scene: whether
/// anything blocks `o + t w`, `t` in (0, 1), and what reaches `o` along
/// unit `d` from a light source `t_max` away.
pub trait Shadows {
    fn blocked(&self, o: Vec3, w: Vec3) -> bool;
    fn transmittance(&self, o: Vec3, d: Vec3, t_max: f32) -> Rgb;
}

/// How the shadow rays to extended lights (polygons, disc suns) went: a
/// pixel whose rays were both seen and blocked is in a penumbra, where
/// more estimates pay.
#[derive(Clone, Copy, Debug, Default)]
pub struct Tally {
    pub seen: u32,
    pub blocked: u32,
}

impl Tally {
    pub fn mixed(&self) -> bool {
        self.seen > 0 && self.blocked > 0
    }
}

/// The emitting polygons' exact unoccluded irradiance at one point
/// ([`DirectLights::unoccluded`]; empty past [`ANALYTIC_EMITTERS`]).
#[derive(Debug)]
pub struct Unoccluded {
    weight: [f32; ANALYTIC_EMITTERS],
    total: Rgb,
    sum: f32,
}

/// The random numbers one estimate draws: a point of the unit square for
/// the position on the light (stratified by the caller), and a number
/// for the polygon's pick.
#[derive(Clone, Copy, Debug)]
pub struct LightNumbers {
    pub square: (f32, f32),
    pub pick: f32,
}

impl DirectLights {
    /// The emitting polygons of `split` ([`emitters`]).
    pub fn new(mesh: &Mesh, split: &DirectSplit) -> DirectLights {
        let emitters = emitters(mesh, split);
        let mut total = 0.0;
        let power_cdf = emitters
            .iter()
            .map(|e| {
                total += e.radiance.sum() * e.area;
                total
            })
            .collect();
        DirectLights {
            emitters,
            power_cdf,
        }
    }

    /// Each polygon's exact unoccluded irradiance at `p` (shading normal
    /// `ns`), from its front only: what every estimate at the point shares.
    pub fn unoccluded(&self, p: Vec3, ns: Vec3) -> Unoccluded {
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
    /// [`DirectLights::unoccluded`]); shadow rays start at `origin` (`p`
    /// just off the surface).
    #[allow(clippy::too_many_arguments)]
    pub fn emitters_at(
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
pub fn sources_at(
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

/// The numbers of estimate `q` of the `total` made at one place (a
/// pixel's, a sensor's): stratified over them (a jittered grid in a
/// permuted order) for the position on a polygon, another such for a
/// sun's disc, and a plain one for the polygon's pick; `key` seeds them.
pub fn estimate_numbers(q: u32, total: u32, key: u64) -> (LightNumbers, (f32, f32)) {
    use crate::base::math::{hash_unit, permute};
    let g = (total as f64).sqrt().ceil() as u32;
    let cells = g * g;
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

/// Where and how one point is lit: the surface point `p`, its geometric
/// normal `ng` and shading normal `ns` (both on the side being lit), and
/// `origin`, where its shadow rays start (`p` just off the surface; a
/// sensor in free space may give `p` itself).
#[derive(Clone, Copy, Debug)]
pub struct DirectPoint {
    pub p: Vec3,
    pub origin: Vec3,
    pub ng: Vec3,
    pub ns: Vec3,
}

impl DirectLights {
    /// No emitting polygon to sample.
    pub fn is_empty(&self) -> bool {
        self.emitters.is_empty()
    }

    /// The sum of `n` estimates of the direct irradiance at `at` from the
    /// emitting polygons and `mesh`'s light sources, estimate `i` drawing
    /// `numbers(i)` (a polygon's [`LightNumbers`] and a point of a sun's
    /// disc); what every estimate shares (the polygons' contour integrals,
    /// the point-like sources' one shadow ray) is computed once. Divide by
    /// `n` for the irradiance; `tally` counts the shadow rays to extended
    /// lights.
    pub fn irradiance_sum(
        &self,
        mesh: &Mesh,
        shadows: &dyn Shadows,
        at: &DirectPoint,
        n: u32,
        numbers: impl Fn(u32) -> (LightNumbers, (f32, f32)),
        tally: &mut Tally,
    ) -> Rgb {
        let DirectPoint { p, origin, ng, ns } = *at;
        let un = self.unoccluded(p, ns);
        let exact = (0.5, 0.5);
        let mut h = sources_at(mesh, shadows, p, origin, ng, ns, exact, tally, false) * n as f32;
        for i in 0..n {
            let (u, disc) = numbers(i);
            h += self.emitters_at(shadows, p, origin, ng, ns, &un, u, tally);
            h += sources_at(mesh, shadows, p, origin, ng, ns, disc, tally, true);
        }
        h
    }

    /// The direct irradiance at `at` by `n` stratified estimates
    /// ([`estimate_numbers`] seeded by `key`): exact where every light is
    /// wholly seen or wholly hidden, noisy only in penumbrae.
    pub fn irradiance(
        &self,
        mesh: &Mesh,
        shadows: &dyn Shadows,
        at: &DirectPoint,
        n: u32,
        key: u64,
    ) -> Rgb {
        let n = n.max(1);
        let mut tally = Tally::default();
        let numbers = |i| estimate_numbers(i, n, key);
        self.irradiance_sum(mesh, shadows, at, n, numbers, &mut tally) * (1.0 / n as f32)
    }
}
