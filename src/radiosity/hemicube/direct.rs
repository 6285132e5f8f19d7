//! The exact first bounce of the lights that are not polygons (sky, suns,
//! point lights) in the hemi-cube preprocess's solver: each element's
//! direct irradiance, found by its hemi-cube's empty pixels and by shadow
//! rays, enters the solution before the shooting.

use super::System;
use crate::base::color::Rgb;
use crate::radiosity::report::SolveReport;

/// The exact first bounce of the sky, suns and point lights: each
/// element's `rho H` joins its radiosity and (unless `direct_only`) its
/// patch's unshot power, `td H` its twin's; the delivered power goes to
/// the report per kind. Returns the power absorbed.
pub(super) fn receive_direct(
    sys: &System,
    direct_only: bool,
    b: &mut [[f64; 3]],
    unshot: &mut [[f64; 3]],
    report: &mut SolveReport,
) -> f64 {
    let mut absorbed = 0.0;
    for (e, d) in sys.direct.iter().enumerate() {
        let h = d.total();
        if h.is_black() {
            continue;
        }
        let rho = sys.reflectance[e];
        let fwd = sys.forward.get(e).copied().unwrap_or(Rgb::BLACK);
        let a = sys.element_area[e];
        let p = sys.element_patch[e] as usize;
        let w = a / sys.patch_area[p];
        let twin = match (sys.twin.get(e), sys.transmittance.get(e)) {
            (Some(&t), Some(&td)) if t != crate::mesh::NO_TWIN => Some((t as usize, td)),
            _ => None,
        };
        for c in 0..3 {
            // What a window passes on is counted where it lands.
            let kept = a * (1.0 - fwd[c] as f64);
            report.sky_power += d.sky[c] as f64 * kept;
            report.source_power += d.sources[c] as f64 * kept;
            let h = h[c] as f64;
            let gain = rho[c] as f64 * h;
            b[e][c] += gain;
            if !direct_only {
                unshot[p][c] += gain * w;
            }
            absorbed += (1.0 - rho[c] as f64 - fwd[c] as f64) * h * a;
            if let Some((t, td)) = twin {
                let pt = sys.element_patch[t] as usize;
                let gain = td[c] as f64 * h;
                b[t][c] += gain;
                if !direct_only {
                    unshot[pt][c] += gain * sys.element_area[t] / sys.patch_area[pt];
                }
                absorbed -= gain * a;
            }
        }
    }
    absorbed
}
