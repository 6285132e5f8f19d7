//! Photometric units: what ties the scene's radiometric values to lux
//! and cd/m2.
//!
//! - **Length.** `[units] length` (m, the default; cm, mm, ft, in) says
//!   what the scene's coordinates are. Irradiance and radiance stay per
//!   square metre whatever the unit: photometric sources (IES candela,
//!   `[[light]]` intensities) are divided by the unit's square metres
//!   when they are loaded, so `I / r^2` with `r` in scene units is W m^-2.
//! - **Efficacy.** One rule, glTF's: 683 lm/W in every band. A white
//!   source of I cd is `I / 683` W sr^-1 in each of R, G and B.
//! - **Luminance weights** of linear RGB (SPEC: linear RGB, three bands,
//!   taken as Rec. 709 / sRGB primaries): Y = 0.2126 R + 0.7152 G +
//!   0.0722 B (ITU-R BT.709), which sum to 1, so a grey value v is v in
//!   every band and 683 v lux (or cd/m2). Radiance's `rtrace -I` with
//!   white sources and grey surfaces gives the same figures whatever its
//!   own weights (0.265, 0.670, 0.065) and efficacy (179 lm/W, applied
//!   to its own watts).

use serde::{Deserialize, Serialize};

use crate::base::color::Rgb;

/// Lumens per watt in every band (glTF's `KHR_lights_punctual` rule).
pub const LUMENS_PER_WATT: f64 = 683.0;

/// The luminance weights of linear RGB (ITU-R BT.709).
pub const LUMINANCE_WEIGHTS: [f64; 3] = [0.2126, 0.7152, 0.0722];

/// The length unit of a scene's coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    #[default]
    M,
    Cm,
    Mm,
    Ft,
    In,
}

impl LengthUnit {
    /// Metres in one unit.
    pub fn metres(self) -> f64 {
        match self {
            LengthUnit::M => 1.0,
            LengthUnit::Cm => 0.01,
            LengthUnit::Mm => 0.001,
            LengthUnit::Ft => 0.3048,
            LengthUnit::In => 0.0254,
        }
    }
}

/// The scene's units (`[units]` in a TOML scene).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Units {
    #[serde(default)]
    pub length: LengthUnit,
}

/// The luminous value of a radiometric RGB value: lux of an irradiance
/// (W m^-2), cd/m2 of a radiance (W sr^-1 m^-2).
pub fn luminous(v: Rgb) -> f64 {
    LUMENS_PER_WATT
        * (LUMINANCE_WEIGHTS[0] * v.r() as f64
            + LUMINANCE_WEIGHTS[1] * v.g() as f64
            + LUMINANCE_WEIGHTS[2] * v.b() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Grey v is 683 v; the weights sum to 1; a pure band gives its weight.
    #[test]
    fn grey_is_683_per_watt() {
        assert!((luminous(Rgb::splat(2.0)) - 1366.0).abs() < 1e-3);
        assert!((luminous(Rgb::new(0.0, 1.0, 0.0)) - 683.0 * 0.7152).abs() < 1e-3);
        assert_eq!(LengthUnit::Ft.metres(), 0.3048);
    }
}
