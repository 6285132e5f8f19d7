//! Lights that are not polygons: the sky, the sun, and point and spot
//! lights (glTF's `KHR_lights_punctual`, TOML `[sky]`, `[sun]`,
//! `[[light]]`, the CLI's `--sky-radiance`, `--sun-direction`,
//! `--sun-irradiance`).
//!
//! Units follow SPEC: the sky is a radiance (W sr^-1 m^-2) per direction,
//! the sun an irradiance (W m^-2) on a plane facing it, a point light an
//! intensity (W sr^-1). The sky surrounds the scene at infinity: a
//! direction no surface covers sees it. Every renderer and both preprocesses
//! read the same [`Lights`], so they light the same scene.

use serde::{Deserialize, Serialize};

use crate::base::color::Rgb;
use crate::base::error::{Error, Location, Result};
use crate::base::math::Vec3;

/// The sun's mean angular diameter seen from the earth, radians (0.53 deg).
pub const SUN_ANGULAR_DIAMETER: f32 = 0.00925;

/// How the sky's radiance varies with direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum SkyModel {
    /// The same radiance from every direction of the whole sphere (Mitsuba
    /// 3's `constant` emitter).
    Uniform { radiance: Rgb },
    /// The CIE standard overcast sky (Moon & Spencer 1942):
    /// `L(theta) = L_z (1 + 2 cos theta) / 3` above the horizon, nothing
    /// below; it gives an open horizontal plane the irradiance `7/9 pi L_z`.
    CieOvercast { zenith: Rgb },
}

/// The sky: a radiance for every direction that leaves the scene.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sky {
    pub model: SkyModel,
    /// The zenith (unit; +Y by default, as glTF).
    pub up: Vec3,
}

impl Sky {
    pub fn uniform(radiance: Rgb) -> Sky {
        Sky {
            model: SkyModel::Uniform { radiance },
            up: Vec3::Y,
        }
    }

    /// The radiance arriving from unit direction `d` (pointing away from
    /// the scene, towards the sky).
    pub fn radiance(&self, d: Vec3) -> Rgb {
        match self.model {
            SkyModel::Uniform { radiance } => radiance,
            SkyModel::CieOvercast { zenith } => {
                let c = d.dot(self.up);
                if c <= 0.0 {
                    Rgb::BLACK
                } else {
                    zenith * ((1.0 + 2.0 * c) / 3.0)
                }
            }
        }
    }

    /// The irradiance the whole sky gives an unoccluded plane facing `up`
    /// (uniform: `pi L`; CIE overcast: `7/9 pi L_z`), a closed form for
    /// tests and for the energy bookkeeping.
    pub fn horizontal_irradiance(&self) -> Rgb {
        match self.model {
            SkyModel::Uniform { radiance } => radiance * std::f32::consts::PI,
            SkyModel::CieOvercast { zenith } => zenith * (7.0 / 9.0 * std::f32::consts::PI),
        }
    }
}

/// A directional source at infinity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sun {
    /// Unit vector from the scene towards the sun.
    pub direction: Vec3,
    /// Irradiance on a plane facing the sun, W m^-2.
    pub irradiance: Rgb,
    /// Full angular diameter of the disc, radians; 0 is a point sun (hard
    /// shadows), [`SUN_ANGULAR_DIAMETER`] the real one (soft shadows).
    pub angular_diameter: f32,
}

/// A spot light's cone, as glTF defines it: full intensity inside
/// `inner_cone`, none outside `outer_cone` (half-angles from the axis,
/// radians), a smooth falloff between.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spot {
    /// Unit axis the light points along.
    pub direction: Vec3,
    pub inner_cone: f32,
    pub outer_cone: f32,
}

/// A point (or spot) light.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointLight {
    pub name: String,
    pub position: Vec3,
    /// Radiant intensity, W sr^-1.
    pub intensity: Rgb,
    pub spot: Option<Spot>,
}

impl PointLight {
    /// The intensity towards unit direction `d` (from the light): the glTF
    /// spot falloff, `t^2` with `t` the cosine's position between the
    /// outer and the inner cone.
    pub fn intensity_towards(&self, d: Vec3) -> Rgb {
        match self.spot {
            None => self.intensity,
            Some(s) => {
                let (ci, co) = (s.inner_cone.cos(), s.outer_cone.cos());
                let scale = 1.0 / (ci - co).max(1e-3);
                let t = ((d.dot(s.direction) - co) * scale).clamp(0.0, 1.0);
                self.intensity * (t * t)
            }
        }
    }
}

/// All the non-polygon lights of a scene.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Lights {
    pub sky: Option<Sky>,
    pub suns: Vec<Sun>,
    pub points: Vec<PointLight>,
}

impl Lights {
    pub fn is_empty(&self) -> bool {
        self.sky.is_none() && self.suns.is_empty() && self.points.is_empty()
    }

    /// The sky's radiance towards `d`, black without a sky.
    pub fn sky_radiance(&self, d: Vec3) -> Rgb {
        self.sky.map_or(Rgb::BLACK, |s| s.radiance(d))
    }

    /// Problems with the values, each naming the light (`at` is where the
    /// lights were given).
    pub fn validate(&self, at: &Location) -> Result<()> {
        let bad = |msg: String| Err(Error::invalid(at.clone(), msg));
        let colour_ok = |c: Rgb| c.is_finite() && c.min_component() >= 0.0;
        if let Some(s) = &self.sky {
            let c = match s.model {
                SkyModel::Uniform { radiance } => radiance,
                SkyModel::CieOvercast { zenith } => zenith,
            };
            if !colour_ok(c) {
                return bad(format!(
                    "the sky's radiance {:?} must be finite and >= 0",
                    c.0
                ));
            }
            if !s.up.is_finite() || (s.up.length() - 1.0).abs() > 1e-3 {
                return bad(format!(
                    "the sky's up vector {} must be a unit vector",
                    s.up
                ));
            }
        }
        for s in &self.suns {
            if !colour_ok(s.irradiance) {
                return bad(format!(
                    "the sun's irradiance {:?} must be finite and >= 0",
                    s.irradiance.0
                ));
            }
            if !s.direction.is_finite() || (s.direction.length() - 1.0).abs() > 1e-3 {
                return bad(format!(
                    "the sun's direction {} must be a unit vector",
                    s.direction
                ));
            }
            if !(0.0..=0.2).contains(&s.angular_diameter) {
                return bad(format!(
                    "the sun's angular diameter {} rad must be in [0, 0.2]",
                    s.angular_diameter
                ));
            }
        }
        for l in &self.points {
            if !colour_ok(l.intensity) {
                return bad(format!(
                    "light `{}`: intensity {:?} must be finite and >= 0",
                    l.name, l.intensity.0
                ));
            }
            if !l.position.is_finite() {
                return bad(format!(
                    "light `{}`: position {} is not finite",
                    l.name, l.position
                ));
            }
            if let Some(s) = l.spot {
                if !s.direction.is_finite() || (s.direction.length() - 1.0).abs() > 1e-3 {
                    return bad(format!(
                        "light `{}`: the spot direction must be a unit vector",
                        l.name
                    ));
                }
                let half_pi = std::f32::consts::FRAC_PI_2;
                if !(0.0 <= s.inner_cone && s.inner_cone < s.outer_cone && s.outer_cone <= half_pi)
                {
                    return bad(format!(
                        "light `{}`: spot cones need 0 <= inner ({}) < outer ({}) <= pi/2",
                        l.name, s.inner_cone, s.outer_cone
                    ));
                }
            }
        }
        Ok(())
    }
}

/// A delta light (a sun or a point light) as one point sees it.
#[derive(Debug, Clone, Copy)]
pub struct DeltaLight {
    /// Unit direction from the point towards the light.
    pub direction: Vec3,
    /// The irradiance on a plane facing the light there (no cosine, no
    /// occlusion), W m^-2.
    pub irradiance: Rgb,
    /// How far along `direction` a shadow ray must find nothing: infinite
    /// for a sun, just short of a point light.
    pub distance: f32,
}

impl Lights {
    /// Every sun (a direction in its disc from `uv`, called once per sun)
    /// and every point light as seen from `p`, for next-event estimation
    /// and glints: what the renderers' shadow rays aim at. Point lights
    /// that send nothing towards `p` (outside a spot's cone) are left out.
    pub fn delta_lights<'a>(
        &'a self,
        p: Vec3,
        mut uv: impl FnMut() -> (f32, f32) + 'a,
    ) -> impl Iterator<Item = DeltaLight> + 'a {
        let suns = self.suns.iter().map(move |s| {
            let (u, v) = uv();
            DeltaLight {
                direction: s.sample_direction(u, v),
                irradiance: s.irradiance,
                distance: f32::INFINITY,
            }
        });
        let points = self.points.iter().filter_map(move |l| {
            let to = l.position - p;
            let r2 = to.length_squared();
            if r2 <= 0.0 {
                return None;
            }
            let r = r2.sqrt();
            let direction = to / r;
            let i = l.intensity_towards(-direction);
            (!i.is_black()).then(|| DeltaLight {
                direction,
                irradiance: i / r2,
                distance: r * (1.0 - 1e-4),
            })
        });
        suns.chain(points)
    }
}

/// Sampling helpers the preprocesses and the renderers share.
impl Sun {
    /// The cosine of the disc's angular radius (1 for a point sun).
    pub fn cos_radius(&self) -> f32 {
        (0.5 * self.angular_diameter).cos()
    }

    /// A direction towards the sun from two uniform numbers in [0, 1):
    /// uniform over the solid angle of its disc (the exact direction for a
    /// point sun). Each sample carries the whole irradiance: the disc's
    /// radiance times its solid angle is `irradiance`.
    pub fn sample_direction(&self, u: f32, v: f32) -> Vec3 {
        if self.angular_diameter <= 0.0 {
            return self.direction;
        }
        let cos_max = self.cos_radius();
        let c = 1.0 - u * (1.0 - cos_max);
        let s = (1.0 - c * c).max(0.0).sqrt();
        let phi = std::f32::consts::TAU * v;
        crate::base::math::Frame::from_normal(self.direction)
            .to_world(Vec3::new(s * phi.cos(), s * phi.sin(), c))
            .normalize()
    }

    /// The disc's solid angle, sr (0 for a point sun).
    pub fn solid_angle(&self) -> f32 {
        std::f32::consts::TAU * (1.0 - self.cos_radius())
    }
}

/// Shadow-ray helpers for point lights.
impl PointLight {
    /// The irradiance this light gives a surface at `p` with unit normal
    /// `n`, ignoring occlusion: `I(d) cos / r^2`, and the vector from `p`
    /// to the light (for the shadow ray). `None` when the surface faces
    /// away or stands at the light.
    pub fn irradiance_at(&self, p: Vec3, n: Vec3) -> Option<(Rgb, Vec3)> {
        let w = self.position - p;
        let r2 = w.length_squared();
        if r2 <= 0.0 {
            return None;
        }
        let r = r2.sqrt();
        let cos = n.dot(w) / r;
        if cos <= 0.0 {
            return None;
        }
        let i = self.intensity_towards(-w / r);
        (!i.is_black()).then(|| (i * (cos / r2), w))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CIE overcast sky integrated over the upper hemisphere with the
    /// cosine gives 7/9 pi L_z (the closed form [`Sky::horizontal_irradiance`]
    /// states), and a uniform sky pi L.
    #[test]
    fn sky_irradiance_matches_its_closed_form() {
        for sky in [
            Sky::uniform(Rgb::splat(2.0)),
            Sky {
                model: SkyModel::CieOvercast {
                    zenith: Rgb::splat(3.0),
                },
                up: Vec3::Y,
            },
        ] {
            let n = 2000;
            let mut e = 0.0f64;
            for i in 0..n {
                let theta = (i as f64 + 0.5) / n as f64 * std::f64::consts::FRAC_PI_2;
                let d = Vec3::new(theta.sin() as f32, theta.cos() as f32, 0.0);
                let l = sky.radiance(d).0[0] as f64;
                e += l * theta.cos() * theta.sin() * std::f64::consts::FRAC_PI_2 / n as f64;
            }
            e *= std::f64::consts::TAU;
            let want = sky.horizontal_irradiance().0[0] as f64;
            assert!((e - want).abs() < 1e-3 * want, "{e} vs {want}");
        }
    }

    #[test]
    fn spot_falloff_follows_gltf() {
        let l = PointLight {
            name: "s".into(),
            position: Vec3::ZERO,
            intensity: Rgb::splat(1.0),
            spot: Some(Spot {
                direction: -Vec3::Y,
                inner_cone: 0.2,
                outer_cone: 0.4,
            }),
        };
        assert_eq!(l.intensity_towards(-Vec3::Y), Rgb::splat(1.0));
        assert_eq!(l.intensity_towards(Vec3::X), Rgb::BLACK);
        let mid = (0.3f32.sin(), -(0.3f32.cos()));
        let v = l.intensity_towards(Vec3::new(mid.0, mid.1, 0.0)).0[0];
        assert!(v > 0.1 && v < 0.9, "{v}");
    }

    /// Disc samples stay within the disc's cone, fill it (mean cosine to
    /// the axis as uniform solid-angle sampling gives), and a point sun
    /// returns its direction.
    #[test]
    fn sun_disc_samples_fill_its_cone() {
        let mut sun = Sun {
            direction: Vec3::new(0.3, 0.9, 0.1).normalize(),
            irradiance: Rgb::splat(1.0),
            angular_diameter: 0.1,
        };
        let cos_max = 0.05f32.cos();
        let mut mean = 0.0f64;
        let n = 4096;
        for i in 0..n {
            let d =
                sun.sample_direction((i as f32 + 0.5) / n as f32, (i * 37 % n) as f32 / n as f32);
            let c = d.dot(sun.direction);
            assert!(c >= cos_max - 1e-6 && (d.length() - 1.0).abs() < 1e-5);
            mean += c as f64 / n as f64;
        }
        let want = 0.5 * (1.0 + cos_max as f64);
        assert!((mean - want).abs() < 1e-5, "{mean} vs {want}");
        let omega = sun.solid_angle() as f64;
        assert!((omega - std::f64::consts::PI * 0.05f64.powi(2)).abs() < 1e-3 * omega);
        sun.angular_diameter = 0.0;
        assert_eq!(sun.sample_direction(0.3, 0.7), sun.direction);
        assert_eq!(sun.solid_angle(), 0.0);
    }

    #[test]
    fn bad_values_are_refused() {
        let at = Location::file("scene.toml");
        let mut l = Lights::default();
        l.suns.push(Sun {
            direction: Vec3::new(0.0, 2.0, 0.0),
            irradiance: Rgb::splat(1.0),
            angular_diameter: 0.0,
        });
        assert!(l
            .validate(&at)
            .unwrap_err()
            .to_string()
            .contains("unit vector"));
    }
}
