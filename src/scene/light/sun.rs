//! The sun: a directional source at infinity, a point or a disc of the
//! sun's angular diameter (soft shadows).

use serde::{Deserialize, Serialize};

use super::{colour_ok, unit_ok, Light, LightSample};
use crate::base::color::Rgb;
use crate::base::math::{Frame, Vec3};

/// The sun's mean angular diameter seen from the earth, radians (0.53 deg).
pub const SUN_ANGULAR_DIAMETER: f32 = 0.00925;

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
        Frame::from_normal(self.direction)
            .to_world(Vec3::new(s * phi.cos(), s * phi.sin(), c))
            .normalize()
    }

    /// The disc's solid angle, sr (0 for a point sun).
    pub fn solid_angle(&self) -> f32 {
        std::f32::consts::TAU * (1.0 - self.cos_radius())
    }
}

#[typetag::serde(name = "sun")]
impl Light for Sun {
    fn name(&self) -> &str {
        "sun"
    }

    /// One direction uniform in the disc (the disc's radiance over the
    /// density 1 / Omega: the whole irradiance), a delta light to every
    /// consumer: rays leaving the scene do not meet the disc.
    fn sample(&self, _p: Vec3, uv: &mut dyn FnMut() -> (f32, f32)) -> Option<LightSample> {
        let (u, v) = uv();
        Some(LightSample {
            direction: self.sample_direction(u, v),
            distance: f32::INFINITY,
            irradiance: self.irradiance,
            pdf: None,
        })
    }

    fn is_extended(&self) -> bool {
        self.angular_diameter > 0.0
    }

    fn power(&self, scene_radius: f32) -> Rgb {
        self.irradiance * (std::f32::consts::PI * scene_radius * scene_radius)
    }

    fn describe(&self) -> String {
        format!(
            "sun towards {} irradiance {:?} {}",
            self.direction,
            self.irradiance.0,
            if self.angular_diameter > 0.0 {
                format!("disc {:.3} deg", self.angular_diameter.to_degrees())
            } else {
                "point".into()
            }
        )
    }

    fn validate(&self) -> Result<(), String> {
        if !colour_ok(self.irradiance) {
            return Err(format!(
                "the sun's irradiance {:?} must be finite and >= 0",
                self.irradiance.0
            ));
        }
        if !unit_ok(self.direction) {
            return Err(format!(
                "the sun's direction {} must be a unit vector",
                self.direction
            ));
        }
        if !(0.0..=0.2).contains(&self.angular_diameter) {
            return Err(format!(
                "the sun's angular diameter {} rad must be in [0, 0.2]",
                self.angular_diameter
            ));
        }
        Ok(())
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    /// The sample draws exactly one pair and carries the whole irradiance;
    /// the power is E over the scene's cross-section.
    #[test]
    fn sample_and_power() {
        let sun = Sun {
            direction: Vec3::Y,
            irradiance: Rgb::splat(2.0),
            angular_diameter: 0.0,
        };
        let mut calls = 0;
        let s = sun
            .sample(Vec3::ZERO, &mut || {
                calls += 1;
                (0.5, 0.5)
            })
            .unwrap();
        assert_eq!(calls, 1);
        assert_eq!(
            (s.direction, s.irradiance, s.pdf),
            (Vec3::Y, Rgb::splat(2.0), None)
        );
        assert!(s.distance.is_infinite());
        let p = sun.power(3.0).0[0];
        assert!((p - 2.0 * std::f32::consts::PI * 9.0).abs() < 1e-4);
    }
}
