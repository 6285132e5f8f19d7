//! Lighting analysis from a solution (issue 20): illuminance at sensor
//! points, in lux, and its EN 12464-1 summary.
//!
//! Downstream of the solution and the renderers in the data flow
//! (scene -> mesh -> preprocess -> solution -> render, analysis): a saved
//! `.tpsol` answers any number of sensor grids.
//!
//! At each sensor (a point and the unit direction it faces, in free space
//! or on a surface) the irradiance is
//!
//! ```text
//! E = E_direct + E_gathered,
//! ```
//!
//! `E_direct` by shadow rays to the light sources and to the emitting
//! patches the solution's split left to the renderer
//! ([`Postprocess::direct_irradiance`], the render's own estimator), and
//! `E_gathered` by cosine rays over the sensor's hemisphere bringing back
//! the solution's interpolated radiance, the sky where they escape
//! ([`Postprocess::gathered_irradiance`]). Lux = 683 (0.2126 R + 0.7152 G
//! + 0.0722 B) ([`crate::scene::units`]). Sensors read and made in
//! `sensors`.

pub mod annual;
mod sensors;

use rayon::prelude::*;
use serde::Serialize;

use crate::base::color::Rgb;
use crate::base::error::{Error, Result};
use crate::render::postprocess::Postprocess;
use crate::scene::settings::{DirectLighting, RenderSettings};
use crate::scene::units::luminous;
use crate::solution::Solution;

pub use sensors::{parse_points, workplane_grid, Sensor};

/// How a sensor's irradiance is estimated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorSettings {
    /// Gather rays over the hemisphere (stratified; a perfect square is
    /// best). Typical 256: the indirect part's noise is about 1/sqrt(N)
    /// of it.
    pub gather_rays: u32,
    /// Direct-light estimates (each a shadow ray per source and one to
    /// the emitting polygons). Typical 16.
    pub direct_estimates: u32,
    pub seed: u64,
}

impl Default for SensorSettings {
    fn default() -> Self {
        SensorSettings {
            gather_rays: 256,
            direct_estimates: 16,
            seed: 0,
        }
    }
}

/// Illuminance (lux) at each sensor, in input order.
pub fn illuminance(
    solution: &Solution,
    sensors: &[Sensor],
    s: &SensorSettings,
) -> Result<Vec<f64>> {
    illuminance_from(solution, sensors, s, 0)
}

/// [`illuminance`] of `sensors` as the part of a longer grid that starts at
/// sensor `first`: each sensor's numbers are seeded by its index in the
/// whole grid, so a grid split in chunks anywhere (processes, machines)
/// gives bitwise the whole grid's lux.
pub fn illuminance_from(
    solution: &Solution,
    sensors: &[Sensor],
    s: &SensorSettings,
    first: usize,
) -> Result<Vec<f64>> {
    if s.gather_rays == 0 || s.direct_estimates == 0 {
        return Err(Error::setting(
            "rays",
            s.gather_rays.min(s.direct_estimates),
            "sensors need at least one gather ray and one direct estimate",
        ));
    }
    let render = RenderSettings {
        direct: DirectLighting::Pixel,
        ..RenderSettings::default()
    };
    let post = Postprocess::new(solution, &render)?;
    let probe = sensors
        .first()
        .map(|q| post.direct_irradiance(q.position, q.direction, q.direction, 1, 0));
    if let Some(None) = probe {
        return Err(Error::setting(
            "solution",
            "without a direct split",
            "this solution does not keep its direct light apart (made elsewhere or by an old version): re-solve it",
        ));
    }
    Ok(sensors
        .par_iter()
        .enumerate()
        .map(|(i, q)| {
            let key = s.seed ^ ((first + i) as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
            let d = post
                .direct_irradiance(
                    q.position,
                    q.direction,
                    q.direction,
                    s.direct_estimates,
                    key,
                )
                .unwrap_or_default();
            // The control-variate estimates scatter about zero in an umbra
            // (a sensor inside a block); their mean is clamped, as a
            // pixel's sum is, never each estimate.
            let d = Rgb(d.0.map(|c| c.max(0.0)));
            let g = post.gathered_irradiance(q.position, q.direction, s.gather_rays, key);
            luminous(d + g)
        })
        .collect())
}

/// E min, mean, max and the uniformity U0 = E min / E mean (EN 12464-1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    pub sensors: usize,
    pub e_min: f64,
    pub e_mean: f64,
    pub e_max: f64,
    pub u0: f64,
}

impl Summary {
    /// The summary of `lux` (all zero for none).
    pub fn of(lux: &[f64]) -> Summary {
        if lux.is_empty() {
            return Summary {
                sensors: 0,
                e_min: 0.0,
                e_mean: 0.0,
                e_max: 0.0,
                u0: 0.0,
            };
        }
        let e_min = lux.iter().copied().fold(f64::INFINITY, f64::min);
        let e_max = lux.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let e_mean = lux.iter().sum::<f64>() / lux.len() as f64;
        Summary {
            sensors: lux.len(),
            e_min,
            e_mean,
            e_max,
            u0: if e_mean > 0.0 { e_min / e_mean } else { 0.0 },
        }
    }
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} sensors: E min {:.1} lx, mean {:.1} lx, max {:.1} lx, U0 = {:.3}",
            self.sensors, self.e_min, self.e_mean, self.e_max, self.u0
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_known_values() {
        let s = Summary::of(&[100.0, 200.0, 300.0]);
        assert_eq!((s.e_min, s.e_mean, s.e_max), (100.0, 200.0, 300.0));
        assert_eq!(s.u0, 0.5);
    }
}
