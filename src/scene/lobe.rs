//! The specular lobe, its frustum weight tables, and the optics of specular
//! transmission (Snell's law, Fresnel): one definition shared by the
//! postprocess (which sums a frustum's pixels with a [`WeightTable`]) and the
//! path tracer (which samples the same [`Lobe`]), so the two renderers agree
//! by construction (a test compares them).
//!
//! # The lobe
//! The paper's "simple Phong-like reflectance function" (section 3.21): about
//! the mirror (or refracted) direction, the incoming directions are weighted
//! by cos^N(alpha), alpha the angle from that axis, truncated to the cone
//! alpha <= spread / 2 inscribed in the square frustum. The exponent is fixed
//! by the spread: the lobe falls to [`EDGE_FRACTION`] of its peak at the
//! cone's edge, so N = ln(EDGE_FRACTION) / ln cos(spread / 2) and "varying the
//! size of the frustum" varies the finish, as in the paper. MTL's `Ns` maps
//! to the spread whose lobe is exactly cos^Ns: spread = 2 acos(EDGE_FRACTION
//! ^ (1 / Ns)) ([`crate::scene::material::spread_from_ns`]).
//!
//! The lobe is normalised over its cone, and the cosine to the surface
//! normal is taken as constant over it (the paper's approximation, "the
//! variation of cos(theta) d omega over the frustum is small"): a surface in
//! a uniform environment L reflects exactly ks L, whatever the spread.
//!
//! Half-angles are capped at [`MAX_HALF_ANGLE`] so a frustum stays a finite
//! pyramid.

use std::f64::consts::PI;

use crate::base::color::Rgb;
use crate::base::math::Vec3;

/// The lobe's value at the edge of its cone, relative to its peak.
pub const EDGE_FRACTION: f64 = 1.0 / 16.0;
/// Largest cone half-angle, radians (80 degrees).
pub const MAX_HALF_ANGLE: f32 = 1.396;
/// Sub-samples per side of a frustum pixel when integrating a weight.
const TABLE_SUBSAMPLES: u32 = 8;

/// A truncated Phong lobe about the local +z axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lobe {
    /// Cone half-angle, radians.
    pub half_angle: f32,
    /// Phong exponent N.
    pub exponent: f64,
    cos_max: f64,
    /// 1 - cos_max^(N+1).
    mass: f64,
}

impl Lobe {
    /// The lobe of a frustum of full apex angle `spread`; `None` for an
    /// ideal mirror (spread 0, or too small to resolve).
    pub fn new(spread: f32) -> Option<Lobe> {
        let half = (spread * 0.5).min(MAX_HALF_ANGLE);
        if half.is_nan() || half <= 1e-5 {
            return None;
        }
        let cos_max = (half as f64).cos();
        let exponent = EDGE_FRACTION.ln() / cos_max.ln();
        let mass = 1.0 - cos_max.powf(exponent + 1.0);
        Some(Lobe {
            half_angle: half,
            exponent,
            cos_max,
            mass,
        })
    }

    /// Relative weight (1 on the axis) of a direction at `cos_alpha` from it.
    pub fn value(&self, cos_alpha: f64) -> f64 {
        if cos_alpha < self.cos_max {
            0.0
        } else {
            cos_alpha.powf(self.exponent)
        }
    }

    /// Density per unit solid angle (integrates to 1 over the cone).
    pub fn pdf(&self, cos_alpha: f64) -> f64 {
        self.value(cos_alpha) * (self.exponent + 1.0) / (2.0 * PI * self.mass)
    }

    /// A direction about +z distributed by [`Lobe::pdf`], from two uniform
    /// numbers (inverse of the cumulative distribution in cos alpha).
    pub fn sample(&self, u1: f32, u2: f32) -> Vec3 {
        let c = (1.0 - u1 as f64 * self.mass).powf(1.0 / (self.exponent + 1.0));
        let c = c.clamp(self.cos_max, 1.0);
        let s = (1.0 - c * c).max(0.0).sqrt();
        let phi = 2.0 * PI * u2 as f64;
        Vec3::new((s * phi.cos()) as f32, (s * phi.sin()) as f32, c as f32)
    }
}

/// The precomputed weights of an n x n frustum for one lobe (the paper's
/// W_ij): each pixel's integral of the lobe over the pixel's solid angle,
/// normalised to sum to 1, with the pixel-centre directions to cast.
///
/// The frustum's image plane is at distance 1 along +z and spans
/// [-tan(half), tan(half)]^2, so its inscribed cone is the lobe's cone.
/// Pixels wholly outside the cone have weight 0 and are left out of
/// `samples`.
#[derive(Debug, Clone, PartialEq)]
pub struct WeightTable {
    pub resolution: u32,
    pub lobe: Lobe,
    /// Weight of every pixel, row-major (y then x), summing to 1.
    pub weights: Vec<f32>,
    /// (pixel index, unit local direction of its centre, weight) of the
    /// pixels with weight > 0.
    pub samples: Vec<(u32, Vec3, f32)>,
}

impl WeightTable {
    pub fn new(lobe: Lobe, resolution: u32) -> WeightTable {
        let n = resolution.max(1);
        let k = TABLE_SUBSAMPLES;
        let extent = (lobe.half_angle as f64).tan();
        let step = 2.0 * extent / n as f64;
        let sub = step / k as f64;
        let mut weights = vec![0f64; (n * n) as usize];
        for j in 0..n {
            for i in 0..n {
                let mut w = 0.0;
                for b in 0..k {
                    for a in 0..k {
                        let x = -extent + step * i as f64 + sub * (a as f64 + 0.5);
                        let y = -extent + step * j as f64 + sub * (b as f64 + 0.5);
                        let len2 = 1.0 + x * x + y * y;
                        let len = len2.sqrt();
                        // Solid angle of a plane element at distance `len`,
                        // tilted by the same angle: dA cos / len^2.
                        w += lobe.value(1.0 / len) * sub * sub / (len2 * len);
                    }
                }
                weights[(j * n + i) as usize] = w;
            }
        }
        let total: f64 = weights.iter().sum();
        let weights: Vec<f32> = weights.iter().map(|w| (w / total) as f32).collect();
        let mut samples = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let w = weights[(j * n + i) as usize];
                if w > 0.0 {
                    let x = -extent + step * (i as f64 + 0.5);
                    let y = -extent + step * (j as f64 + 0.5);
                    let d = Vec3::new(x as f32, y as f32, 1.0).normalize();
                    samples.push((j * n + i, d, w));
                }
            }
        }
        WeightTable {
            resolution: n,
            lobe,
            weights,
            samples,
        }
    }

    /// The pixel of the frustum a local direction falls in, if any.
    pub fn pixel_of(&self, local: Vec3) -> Option<u32> {
        if local.z <= 0.0 {
            return None;
        }
        let extent = (self.lobe.half_angle as f64).tan();
        let n = self.resolution as f64;
        let x = ((local.x as f64 / local.z as f64 + extent) / (2.0 * extent) * n).floor();
        let y = ((local.y as f64 / local.z as f64 + extent) / (2.0 * extent) * n).floor();
        (x >= 0.0 && y >= 0.0 && x < n && y < n).then_some((y * n + x) as u32)
    }
}

/// The mirror direction of `d` (towards the surface) about the unit `n`.
pub fn reflect(d: Vec3, n: Vec3) -> Vec3 {
    d - n * (2.0 * d.dot(n))
}

/// The refracted direction of unit `d` through a surface of unit normal `n`
/// facing the incoming side (d . n < 0), with `eta` = n_incident /
/// n_transmitted; `None` on total internal reflection.
pub fn refract(d: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = -d.dot(n);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((d * eta + n * (eta * cos_i - cos_t)).normalize())
}

/// Unpolarised Fresnel reflectance of a dielectric interface for light
/// arriving at `cos_i` (> 0) with `eta` = n_incident / n_transmitted; 1 on
/// total internal reflection.
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// Reflectance of a thin slab of index `ior` (both interfaces, all internal
/// bounces, no absorption): R = 2r / (1 + r), r the single interface's.
pub fn fresnel_thin(cos_i: f32, ior: f32) -> f32 {
    let r = fresnel_dielectric(cos_i, 1.0 / ior);
    2.0 * r / (1.0 + r)
}

/// How a specular material divides light arriving along `d` between its
/// reflection and transmission lobes, and their axes: the physics both
/// renderers share. Made by `SpecularSplit::new` in
/// [`crate::scene::material`], from a material (this module's optics stand
/// below materials).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpecularSplit {
    /// Weight of the reflection lobe (ks, times Fresnel for a dielectric).
    pub reflect: Rgb,
    /// Weight of the transmission lobe (tf, times 1 - Fresnel).
    pub transmit: Rgb,
    /// Axis of the reflection lobe.
    pub reflected: Vec3,
    /// Axis of the transmission lobe: refracted, straight on for a thin
    /// sheet, or along `reflected` on total internal reflection.
    pub transmitted: Vec3,
    /// The transmission lobe leaves on the far side of the surface (false
    /// on total internal reflection).
    pub transmits_through: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    // The table's values are compared with the lobe integrated
    // independently in tests/lobe_quadrature.rs, and the exponent with the
    // documented edge rule there; its sum (1 by normalisation) and the
    // edge value (EDGE_FRACTION by the exponent's definition) are not
    // tested, as they cannot fail.

    /// The table is symmetric under the frustum's eight symmetries to 1e-6
    /// (a sub-sample grid shifted off the pixel centres breaks the mirror
    /// symmetries far beyond that; the quadrature test's tolerance is 3e-3
    /// of the peak).
    #[test]
    fn weights_are_symmetric_about_the_axis() {
        for spread in [0.032f32, 0.16, 0.79, 2.0] {
            for n in [1u32, 5, 10, 15] {
                let t = WeightTable::new(Lobe::new(spread).unwrap(), n);
                let w = |i: u32, j: u32| t.weights[(j * n + i) as usize];
                for j in 0..n {
                    for i in 0..n {
                        let m = n - 1;
                        for other in [w(m - i, j), w(i, m - j), w(j, i), w(m - j, m - i)] {
                            assert!((w(i, j) - other).abs() <= 1e-6 * w(i, j).max(1e-3));
                        }
                    }
                }
            }
        }
    }

    /// The density's normalisation (its closed-form mass) against a
    /// midpoint rule over cos alpha: 2 pi int pdf dc = 1.
    #[test]
    fn pdf_integrates_to_one_over_the_cone() {
        for spread in [0.05f32, 0.16, 0.79, 2.5] {
            let lobe = Lobe::new(spread).unwrap();
            let steps = 100_000;
            let c0 = (lobe.half_angle as f64).cos();
            let h = (1.0 - c0) / steps as f64;
            let total: f64 = (0..steps)
                .map(|k| 2.0 * PI * lobe.pdf(c0 + h * (k as f64 + 0.5)) * h)
                .sum();
            assert!((total - 1.0).abs() < 1e-6, "{spread}: {total}");
            // Zero outside the cone.
            assert_eq!(lobe.pdf(c0 - 1e-9), 0.0);
        }
        assert!(Lobe::new(0.0).is_none());
    }

    #[test]
    fn snell_and_fresnel() {
        let n = Vec3::Z;
        let d = Vec3::new(0.6, 0.0, -0.8);
        let t = refract(d, n, 1.0 / 1.5).unwrap();
        // n1 sin1 = n2 sin2.
        assert!((0.6 - 1.5 * t.x).abs() < 1e-6 && t.z < 0.0);
        // Normal incidence: ((n-1)/(n+1))^2.
        assert!((fresnel_dielectric(1.0, 1.0 / 1.5) - 0.04).abs() < 1e-6);
        assert!((fresnel_dielectric(1.0, 1.5) - 0.04).abs() < 1e-6);
        // Beyond the critical angle asin(1/1.5) inside glass: total.
        let crit = (1.0f32 / 1.5).asin();
        assert_eq!(fresnel_dielectric((crit + 0.01).cos(), 1.5), 1.0);
        assert!(fresnel_dielectric((crit - 0.01).cos(), 1.5) < 1.0);
        assert!(refract(
            Vec3::new((crit + 0.01).sin(), 0.0, -(crit + 0.01).cos()),
            n,
            1.5
        )
        .is_none());
        // Grazing: everything reflects.
        assert!(fresnel_dielectric(1e-4, 1.0 / 1.5) > 0.99);
        // Thin slab at normal incidence: 2 * 0.04 / 1.04.
        assert!((fresnel_thin(1.0, 1.5) - 0.08 / 1.04).abs() < 1e-6);
    }
}
