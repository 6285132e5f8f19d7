//! The sky: a radiance for every direction that leaves the scene, at
//! infinity (CIE S 011: the overcast sky of Moon & Spencer 1942; the
//! Perez all-weather sky of a weather file's hour, `light::perez`).

use serde::{Deserialize, Serialize};

use super::{colour_ok, unit_ok};
use crate::base::color::Rgb;
use crate::base::math::Vec3;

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
    /// The Perez all-weather sky (Perez, Seals & Michalsky 1993; made by
    /// [`Sky::perez`] from an hour of weather, `light::perez`): `scale
    /// lv(zeta, gamma)` above the horizon, grey, with `lv`'s coefficients
    /// a..e and the sun (unit, where the model put it); the uniform ground
    /// glow `ground` below; `horizontal` the irradiance the sky gives an
    /// open horizontal plane, integrated once when the sky was made.
    Perez {
        coefficients: [f32; 5],
        sun: Vec3,
        scale: f32,
        ground: f32,
        horizontal: f32,
    },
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
            SkyModel::Perez {
                coefficients,
                sun,
                scale,
                ground,
                ..
            } => super::perez::perez_radiance(&coefficients, sun, scale, ground, self.up, d),
        }
    }

    /// The radiance if it is the same in every direction: consumers may
    /// then use closed forms (the hemi-cube's `pi L` times the factor to
    /// its empty pixels) instead of looking every direction up.
    pub fn uniform_radiance(&self) -> Option<Rgb> {
        match self.model {
            SkyModel::Uniform { radiance } => Some(radiance),
            _ => None,
        }
    }

    /// The irradiance the whole sky gives an unoccluded plane facing `up`
    /// (uniform: `pi L`; CIE overcast: `7/9 pi L_z`; Perez: the integral
    /// cached at construction, the diffuse horizontal illuminance / 683),
    /// for tests and for the energy bookkeeping.
    pub fn horizontal_irradiance(&self) -> Rgb {
        match self.model {
            SkyModel::Uniform { radiance } => radiance * std::f32::consts::PI,
            SkyModel::CieOvercast { zenith } => zenith * (7.0 / 9.0 * std::f32::consts::PI),
            SkyModel::Perez { horizontal, .. } => Rgb::splat(horizontal),
        }
    }

    /// A one-line description for `twopass info`.
    pub fn describe(&self) -> String {
        match self.model {
            SkyModel::Uniform { radiance } => format!("uniform, radiance {:?}", radiance.0),
            SkyModel::CieOvercast { zenith } => format!(
                "CIE overcast, zenith radiance {:?}, up {}",
                zenith.0, self.up
            ),
            SkyModel::Perez {
                coefficients,
                sun,
                horizontal,
                ground,
                ..
            } => format!(
                "Perez all-weather, a..e {coefficients:?}, sun towards {sun}, horizontal irradiance {horizontal} W/m2 ({:.0} lux), ground {ground} W/m2/sr, up {}",
                horizontal as f64 * crate::scene::units::LUMENS_PER_WATT,
                self.up
            ),
        }
    }

    /// The problem with the values, if any.
    pub fn validate(&self) -> Result<(), String> {
        let c = match self.model {
            SkyModel::Uniform { radiance } => radiance,
            SkyModel::CieOvercast { zenith } => zenith,
            SkyModel::Perez {
                coefficients,
                sun,
                scale,
                ground,
                horizontal,
            } => {
                if !coefficients.iter().all(|c| c.is_finite()) {
                    return Err(format!(
                        "the Perez sky's coefficients {coefficients:?} must be finite"
                    ));
                }
                if !unit_ok(sun) {
                    return Err(format!(
                        "the Perez sky's sun direction {sun} must be a unit vector"
                    ));
                }
                Rgb([scale, ground, horizontal])
            }
        };
        if !colour_ok(c) {
            return Err(format!(
                "the sky's radiance {:?} must be finite and >= 0",
                c.0
            ));
        }
        if !unit_ok(self.up) {
            return Err(format!(
                "the sky's up vector {} must be a unit vector",
                self.up
            ));
        }
        Ok(())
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
}
