//! A luminaire given by its photometric file (IES LM-63 or EULUMDAT,
//! `scene::photometry`): a point source at its photometric centre whose
//! intensity follows the file's candela by direction.
//!
//! Frame (SPEC, as Radiance's `ies2rad`): gamma = 0 (the nadir) along
//! `aim`, C = 0 along `orient` (made perpendicular to `aim`), C = 90
//! along `(-aim) x orient`, counter-clockwise seen from above for a
//! luminaire aimed down. The luminous opening is not modelled: the
//! luminaire is a point, exact beyond about five times the opening's
//! largest side (the photometric distance rule the candela were measured
//! under); closer receivers see the point's inverse square law.
//!
//! Units: `candela x multiplier x tilt factor / 683` W sr^-1 in every
//! band (`scene::units`), divided by the scene unit's square metres so
//! that `I / r^2` with `r` in scene units is W m^-2.

use serde::{Deserialize, Serialize};

use super::{unit_ok, Light, LightSample};
use crate::base::color::Rgb;
use crate::base::math::Vec3;
use crate::scene::photometry::Photometry;
use crate::scene::units::LUMENS_PER_WATT;

/// Where and how a luminaire is mounted (the `[[luminaire]]` table's keys).
#[derive(Debug, Clone, PartialEq)]
pub struct Mounting {
    pub name: String,
    pub position: Vec3,
    /// Where gamma = 0 (the nadir) points; need not be unit.
    pub aim: Vec3,
    /// Where C = 0 points; its part perpendicular to `aim` is used.
    pub orient: Vec3,
    /// Light loss factor or dimming.
    pub multiplier: f64,
}

/// A luminaire: candela by direction at a point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Luminaire {
    pub name: String,
    pub position: Vec3,
    /// Unit direction of gamma = 0 (the nadir).
    aim: Vec3,
    /// Unit direction of C = 0, perpendicular to `aim`.
    orient: Vec3,
    /// Light loss factor or dimming, as given.
    multiplier: f64,
    /// W sr^-1 (per scene unit squared over square metres) per candela:
    /// multiplier x tilt factor / 683 / metres_per_unit^2.
    scale: f64,
    photometry: Photometry,
}

impl Luminaire {
    /// A luminaire mounted as `m`; `tilt_factor` is the file's TILT
    /// factor at the installed angle; `metres_per_unit` the scene's
    /// length unit.
    pub fn new(
        m: Mounting,
        photometry: Photometry,
        tilt_factor: f64,
        metres_per_unit: f64,
    ) -> Result<Luminaire, String> {
        let Mounting {
            name,
            position,
            aim,
            orient,
            multiplier,
        } = m;
        let aim = aim.normalize_or_zero();
        if aim == Vec3::ZERO || !aim.is_finite() {
            return Err(format!(
                "luminaire `{name}`: `aim` must be a non-zero vector"
            ));
        }
        let orient = (orient - aim * orient.dot(aim)).normalize_or_zero();
        if orient == Vec3::ZERO || !orient.is_finite() {
            return Err(format!(
                "luminaire `{name}`: `orient` must not be zero or parallel to `aim`"
            ));
        }
        if !(multiplier.is_finite() && multiplier >= 0.0) {
            return Err(format!(
                "luminaire `{name}`: multiplier {multiplier} must be finite and >= 0"
            ));
        }
        let scale =
            multiplier * tilt_factor / LUMENS_PER_WATT / (metres_per_unit * metres_per_unit);
        Ok(Luminaire {
            name,
            position,
            aim,
            orient,
            multiplier,
            scale,
            photometry,
        })
    }

    /// The file's candela towards unit direction `d` (from the luminaire),
    /// before the multiplier: the (gamma, C) of `d` in the frame.
    pub fn candela_towards(&self, d: Vec3) -> f64 {
        let c90 = (-self.aim).cross(self.orient);
        let cos_g = (d.dot(self.aim) as f64).clamp(-1.0, 1.0);
        let gamma = cos_g.acos().to_degrees();
        let c = (d.dot(c90) as f64)
            .atan2(d.dot(self.orient) as f64)
            .to_degrees();
        self.photometry.candela(gamma, c)
    }

    pub fn photometry(&self) -> &Photometry {
        &self.photometry
    }
}

#[typetag::serde(name = "luminaire")]
impl Light for Luminaire {
    fn name(&self) -> &str {
        &self.name
    }

    /// Towards the luminaire, `I(-d) / r^2`; draws no random numbers.
    fn sample(&self, p: Vec3, _uv: &mut dyn FnMut() -> (f32, f32)) -> Option<LightSample> {
        let candela = |d| Rgb::splat((self.candela_towards(d) * self.scale).max(0.0) as f32);
        super::point::point_sample(self.position, p, candela)
    }

    /// The file's lumens (integrated candela) in watts per band.
    fn power(&self, _scene_radius: f32) -> Rgb {
        Rgb::splat((self.photometry.lumens() * self.scale) as f32)
    }

    fn describe(&self) -> String {
        format!(
            "{:<24} at {} aim {} luminaire {} ({:?}, peak {:.0} cd, x {})",
            self.name,
            self.position,
            self.aim,
            self.photometry.source.display(),
            self.photometry.symmetry,
            self.photometry.peak_candela(),
            self.multiplier
        )
    }

    fn validate(&self) -> Result<(), String> {
        let name = &self.name;
        if !self.position.is_finite() {
            return Err(format!("luminaire `{name}`: position is not finite"));
        }
        if !unit_ok(self.aim) || !unit_ok(self.orient) || self.aim.dot(self.orient).abs() > 1e-3 {
            return Err(format!(
                "luminaire `{name}`: aim and orient must be perpendicular unit vectors"
            ));
        }
        if !(self.scale.is_finite() && self.scale >= 0.0) {
            return Err(format!("luminaire `{name}`: its scale must be finite"));
        }
        Ok(())
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
