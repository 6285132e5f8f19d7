//! Point and spot lights (glTF's `KHR_lights_punctual`, TOML `[[light]]`).

use serde::{Deserialize, Serialize};

use super::{colour_ok, unit_ok, Light, LightSample};
use crate::base::color::Rgb;
use crate::base::math::Vec3;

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

#[typetag::serde(name = "point")]
impl Light for PointLight {
    fn name(&self) -> &str {
        &self.name
    }

    /// The direction to the light, `I(-d) / r^2`, and a shadow ray that
    /// stops just short of it; draws no random numbers.
    fn sample(&self, p: Vec3, _uv: &mut dyn FnMut() -> (f32, f32)) -> Option<LightSample> {
        point_sample(self.position, p, |d| self.intensity_towards(d))
    }

    /// `4 pi I`; a spot's `I int t^2 d omega` over its falloff
    /// ([`PointLight::intensity_towards`]), in closed form: `t` is linear
    /// in the cosine `c` and reaches 1 at `c1 = min(cos_outer + s, 1)`
    /// (`s` the falloff's width in cosine), so the integral is `2 pi ((1 -
    /// c1) + (c1 - cos_outer)^3 / (3 s^2))`. (Before issue 22 this took
    /// pbrt's full cone to the mean half-angle, 10 % high for cones of 20
    /// and 30 degrees.)
    fn power(&self, _scene_radius: f32) -> Rgb {
        let sr = match self.spot {
            None => 4.0 * std::f64::consts::PI,
            Some(s) => {
                let (ci, co) = (s.inner_cone.cos() as f64, s.outer_cone.cos() as f64);
                let w = (ci - co).max(1e-3);
                let c1 = (co + w).min(1.0);
                std::f64::consts::TAU * ((1.0 - c1) + (c1 - co).powi(3) / (3.0 * w * w))
            }
        };
        self.intensity * sr as f32
    }

    fn describe(&self) -> String {
        let spot = self.spot.map_or(String::new(), |s| {
            format!(
                " spot towards {} cones {:.1}..{:.1} deg",
                s.direction,
                s.inner_cone.to_degrees(),
                s.outer_cone.to_degrees()
            )
        });
        format!(
            "{:<24} at {} intensity {:?} W/sr{spot}",
            self.name, self.position, self.intensity.0
        )
    }

    fn validate(&self) -> Result<(), String> {
        let name = &self.name;
        if !colour_ok(self.intensity) {
            return Err(format!(
                "light `{name}`: intensity {:?} must be finite and >= 0",
                self.intensity.0
            ));
        }
        if !self.position.is_finite() {
            return Err(format!(
                "light `{name}`: position {} is not finite",
                self.position
            ));
        }
        if let Some(s) = self.spot {
            if !unit_ok(s.direction) {
                return Err(format!(
                    "light `{name}`: the spot direction must be a unit vector"
                ));
            }
            let half_pi = std::f32::consts::FRAC_PI_2;
            if !(0.0 <= s.inner_cone && s.inner_cone < s.outer_cone && s.outer_cone <= half_pi) {
                return Err(format!(
                    "light `{name}`: spot cones need 0 <= inner ({}) < outer ({}) <= pi/2",
                    s.inner_cone, s.outer_cone
                ));
            }
        }
        Ok(())
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

/// The sample of a point source at `position` seen from `p`: the unit
/// direction to it, `I(-d) / r^2` with `intensity(-d)` the intensity it
/// sends towards `p`, and a shadow ray that stops just short of it; none
/// at the source itself or where it sends nothing. Shared by every point
/// source (point and spot lights, luminaires).
pub(crate) fn point_sample(
    position: Vec3,
    p: Vec3,
    intensity: impl Fn(Vec3) -> Rgb,
) -> Option<LightSample> {
    let to = position - p;
    let r2 = to.length_squared();
    if r2 <= 0.0 {
        return None;
    }
    let r = r2.sqrt();
    let direction = to / r;
    let i = intensity(-direction);
    (!i.is_black()).then(|| LightSample {
        direction,
        irradiance: i / r2,
        distance: r * (1.0 - 1e-4),
        pdf: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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

    /// A sample is the inverse square law towards the light, draws no
    /// numbers, and is `None` outside the cone; a point light's power is
    /// `4 pi I`, and the spot's cone power lies between those of its cones.
    #[test]
    fn sample_and_power() {
        let mut l = PointLight {
            name: "p".into(),
            position: Vec3::new(0.0, 2.0, 0.0),
            intensity: Rgb::splat(8.0),
            spot: None,
        };
        let mut never = || -> (f32, f32) { panic!("a point light draws no numbers") };
        let s = l.sample(Vec3::ZERO, &mut never).unwrap();
        assert_eq!(s.direction, Vec3::Y);
        assert_eq!(s.irradiance, Rgb::splat(2.0));
        assert!(s.distance < 2.0 && s.distance > 1.999);
        let four_pi = 4.0 * std::f32::consts::PI;
        assert!((l.power(1.0).0[0] - 8.0 * four_pi).abs() < 1e-4);
        l.spot = Some(Spot {
            direction: Vec3::Y,
            inner_cone: 0.2,
            outer_cone: 0.4,
        });
        assert!(l.sample(Vec3::ZERO, &mut never).is_none());
        let cone = |a: f32| 8.0 * std::f32::consts::TAU * (1.0 - a.cos());
        let p = l.power(1.0).0[0];
        assert!(p > cone(0.2) && p < cone(0.4), "{p}");
    }
}
