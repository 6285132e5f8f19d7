//! The TOML scene file's lights that are not polygons: `[sky]`, `[sun]`,
//! `[[light]]` and `[[luminaire]]` (documented in
//! `docs/scene-format.md`). Unknown keys are errors; angles are in
//! degrees.

use std::path::Path;

use serde::Deserialize;

use crate::base::color::Rgb;
use crate::base::error::{Error, Location, Result};
use crate::base::math::Vec3;
use crate::scene::light::{
    Lights, Luminaire, Mounting, PointLight, Sky, SkyModel, Spot, Sun, SUN_ANGULAR_DIAMETER,
};
use crate::scene::photometry::Photometry;
use crate::scene::units::Units;

/// A colour: one grey number or `[r, g, b]`.
#[derive(Deserialize, Clone, Copy)]
#[serde(untagged)]
enum Colour {
    Grey(f32),
    Rgb([f32; 3]),
}

impl Colour {
    fn rgb(self) -> Rgb {
        match self {
            Colour::Grey(v) => Rgb::splat(v),
            Colour::Rgb([r, g, b]) => Rgb::new(r, g, b),
        }
    }
}

/// `[sky]`: `radiance` (uniform) or `model = "cie-overcast"` with
/// `zenith_radiance`; `up` defaults to +Y.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SkyDef {
    model: Option<String>,
    radiance: Option<Colour>,
    zenith_radiance: Option<Colour>,
    up: Option<[f32; 3]>,
}

/// `[sun]`: `direction` towards the sun (normalised here), `irradiance`
/// on a plane facing it, and its disc: `angular_diameter` in degrees
/// (default 0: a point sun) or `disc = true` (0.53 degrees).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SunDef {
    direction: [f32; 3],
    irradiance: Colour,
    angular_diameter: Option<f32>,
    #[serde(default)]
    disc: bool,
}

/// `[[light]]`: a point light of `intensity` (W/sr) at `position`, a spot
/// light with `direction` and `inner_cone`/`outer_cone` half-angles in
/// degrees (glTF's defaults 0 and 45).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PointDef {
    name: Option<String>,
    position: [f32; 3],
    intensity: Colour,
    direction: Option<[f32; 3]>,
    inner_cone: Option<f32>,
    outer_cone: Option<f32>,
}

/// `[[luminaire]]`: a photometric file (`ies`, an `.ies` or `.ldt` path
/// relative to the scene file) at `position`, `aim` (gamma = 0; default
/// straight down), `orient` (C = 0; default +x), `multiplier` (light loss
/// factor or dimming; default 1), and `lamp_lumens` to rescale a
/// relative file's candela to other lamps.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LuminaireDef {
    name: Option<String>,
    ies: String,
    position: [f32; 3],
    aim: Option<[f32; 3]>,
    orient: Option<[f32; 3]>,
    multiplier: Option<f64>,
    lamp_lumens: Option<f64>,
}

/// The luminaires, their files read beside the scene file (`dir`);
/// every problem named with the file it is in.
pub(super) fn luminaires_from_defs(
    defs: &[LuminaireDef],
    dir: &Path,
    units: Units,
    at: &Location,
) -> Result<Vec<Luminaire>> {
    let mut out = Vec::with_capacity(defs.len());
    for (k, d) in defs.iter().enumerate() {
        let name = d.name.clone().unwrap_or_else(|| format!("luminaire[{k}]"));
        let bad = |m: String| Error::invalid(at.clone(), m);
        let path = dir.join(&d.ies);
        let (mut photometry, tilt) = Photometry::load(&path)?;
        if let Some(l) = d.lamp_lumens {
            match photometry.stated_lumens {
                Some(s) if s > 0.0 && l.is_finite() && l > 0.0 => {
                    photometry = photometry.scaled(l / s);
                }
                _ => {
                    return Err(bad(format!(
                        "luminaire `{name}`: lamp_lumens = {l} needs a positive value and a file that states its lamps' lumens (relative photometry)"
                    )))
                }
            }
        }
        let aim = Vec3::from(d.aim.unwrap_or([0.0, -1.0, 0.0]));
        let orient = Vec3::from(d.orient.unwrap_or([1.0, 0.0, 0.0]));
        // The installed tilt: the aim's angle from straight down (+Y up).
        let tilt_deg = (aim.normalize_or_zero().dot(-Vec3::Y) as f64)
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees();
        let factor = tilt
            .factor(tilt_deg)
            .map_err(|m| bad(format!("luminaire `{name}` ({}): {m}", path.display())))?;
        let mounting = Mounting {
            name,
            position: Vec3::from(d.position),
            aim,
            orient,
            multiplier: d.multiplier.unwrap_or(1.0),
        };
        out.push(Luminaire::new(mounting, photometry, factor, units.length.metres()).map_err(bad)?);
    }
    Ok(out)
}

fn unit(v: [f32; 3]) -> Vec3 {
    let v = Vec3::from(v);
    // A zero vector stays zero (not a unit) and is refused by validate.
    v.normalize_or_zero()
}

/// The lights the file defines, or the problem with them (validated by
/// [`Lights::validate`] afterwards).
pub(super) fn lights_from_defs(
    sky: Option<&SkyDef>,
    sun: Option<&SunDef>,
    points: &[PointDef],
    units: Units,
) -> std::result::Result<Lights, String> {
    let mut lights = Lights::default();
    if let Some(s) = sky {
        let up = s.up.map_or(Vec3::Y, unit);
        let model = match (s.model.as_deref(), s.radiance, s.zenith_radiance) {
            (None | Some("uniform"), Some(r), None) => SkyModel::Uniform { radiance: r.rgb() },
            (Some("cie-overcast"), None, Some(z)) => SkyModel::CieOvercast { zenith: z.rgb() },
            (None | Some("uniform"), _, _) => {
                return Err(
                    "[sky]: a uniform sky needs `radiance` (and no `zenith_radiance`)".into(),
                )
            }
            (Some("cie-overcast"), _, _) => {
                return Err(
                    "[sky]: model \"cie-overcast\" needs `zenith_radiance` (and no `radiance`)"
                        .into(),
                )
            }
            (Some(m), _, _) => {
                return Err(format!(
                    "[sky]: unknown model `{m}` (expected \"uniform\" or \"cie-overcast\")"
                ))
            }
        };
        lights.sky = Some(Sky { model, up });
    }
    if let Some(s) = sun {
        let angular_diameter = match (s.angular_diameter, s.disc) {
            (Some(_), true) => {
                return Err("[sun]: give `angular_diameter` or `disc = true`, not both".into())
            }
            (Some(deg), false) => deg.to_radians(),
            (None, true) => SUN_ANGULAR_DIAMETER,
            (None, false) => 0.0,
        };
        lights.push(Sun {
            direction: unit(s.direction),
            irradiance: s.irradiance.rgb(),
            angular_diameter,
        });
    }
    for (k, l) in points.iter().enumerate() {
        let name = l.name.clone().unwrap_or_else(|| format!("light[{k}]"));
        let spot = match (l.direction, l.inner_cone, l.outer_cone) {
            (None, None, None) => None,
            (None, _, _) => {
                return Err(format!(
                    "light `{name}`: cone angles need a spot `direction`"
                ))
            }
            (Some(d), inner, outer) => Some(Spot {
                direction: unit(d),
                inner_cone: inner.unwrap_or(0.0).to_radians(),
                outer_cone: outer.unwrap_or(45.0).to_radians(),
            }),
        };
        // Intensity over the unit's square metres, so that I / r^2 with r
        // in scene units is W m^-2 (metres: unchanged).
        let m = units.length.metres() as f32;
        lights.push(PointLight {
            name,
            position: Vec3::from(l.position),
            intensity: l.intensity.rgb() * (1.0 / (m * m)),
            spot,
        });
    }
    Ok(lights)
}
