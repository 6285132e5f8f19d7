//! The side-lit room's three Radiance hours (`tests/data/daylight`:
//! `gendaymtx_hours.csv`'s sky vectors and `radiance_hours.csv`'s
//! `rtrace` lux, from `bench/radiance/sidelit_hours.py` and
//! `skyvectors.py`), scored for any daylight-coefficient basis, so the
//! hemi-cube's test (`tests/annual.rs`) and the ray-cast's
//! (`tests/raycast_basis.rs`) compare against the same reference the same
//! way and differ only in their bounds.
#![allow(dead_code)]

use twopass::analysis::annual::{Annual, SensorCoefficients};
use twopass::analysis::Sensor;
use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::daylight::DaylightCoefficients;
use twopass::scene::light::patches::PatchSky;

/// One hour's agreement with Radiance over the sensors.
pub struct HourScore {
    pub name: &'static str,
    /// RMS difference as % of Radiance's mean.
    pub rms_pct: f64,
    /// Mean difference as % of Radiance's mean.
    pub bias_pct: f64,
    /// RMS of the per-sensor relative differences, %.
    pub rel_pct: f64,
    /// The largest per-sensor relative difference, %.
    pub worst_rel_pct: f64,
    /// The largest difference of the direct sun, lx.
    pub worst_sun_lux: f64,
}

fn data(name: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/daylight")
        .join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The clear, intermediate and overcast hours of `dc` with `coeffs` at
/// `sensors` against Radiance, each printed on stderr.
pub fn score(
    dc: &DaylightCoefficients,
    coeffs: &SensorCoefficients,
    sensors: &[Sensor],
) -> Vec<HourScore> {
    let skies = data("gendaymtx_hours.csv");
    let sky_of = |row: &str| -> Vec<f32> {
        let line = skies
            .lines()
            .find(|l| l.starts_with(&format!("{row},sky,")))
            .unwrap();
        // gendaymtx's W/sr/m2 (179 lm/W) as the scene's radiance (683).
        line.split(',')
            .skip(5)
            .map(|v| v.parse::<f32>().unwrap() * 179.0 / 683.0)
            .collect()
    };
    let hours = [
        (
            "clear",
            "1763",
            Some((Vec3::new(0.134035, 0.702867, 0.698579), 96927.3f32)),
        ),
        (
            "intermediate",
            "1740",
            Some((Vec3::new(-0.125440, 0.698761, 0.704271), 35050.5)),
        ),
        ("overcast", "2147", None),
    ];
    let reference = data("radiance_hours.csv");
    let mut out = Vec::new();
    for (name, row, sun) in hours {
        let sky = PatchSky {
            radiance: sky_of(row),
            sun: sun.map(|(d, lux)| (d.normalize(), lux / 683.0)),
        };
        let a = Annual::compute(dc, coeffs, sensors, &[(0, sky)], &Silent).unwrap();
        let rows: Vec<Vec<&str>> = reference
            .lines()
            .filter(|l| l.starts_with(&format!("{name},")))
            .map(|l| l.split(',').collect())
            .collect();
        assert_eq!(rows.len(), sensors.len(), "{name}");
        let (mut sq, mut sum_ref, mut bias, mut worst_sun) = (0f64, 0f64, 0f64, 0f64);
        let (mut sq_rel, mut worst_rel) = (0f64, 0f64);
        for (s, r) in rows.iter().enumerate() {
            let lux: f64 = r[8].parse().unwrap();
            let sun_lux: f64 = r[10].parse().unwrap();
            let got = a.lux(s)[0] as f64;
            sq += (got - lux).powi(2);
            sum_ref += lux;
            bias += got - lux;
            worst_sun = worst_sun.max((a.direct_sun(s)[0] as f64 - sun_lux).abs());
            let rel = got / lux - 1.0;
            sq_rel += rel * rel;
            worst_rel = worst_rel.max(rel.abs());
        }
        let n = rows.len() as f64;
        let h = HourScore {
            name,
            rms_pct: 100.0 * (sq / n).sqrt() / (sum_ref / n),
            bias_pct: 100.0 * bias / sum_ref,
            rel_pct: 100.0 * (sq_rel / n).sqrt(),
            worst_rel_pct: 100.0 * worst_rel,
            worst_sun_lux: worst_sun,
        };
        eprintln!(
            "{name}: RMS {:.2} % of the mean {:.0} lx, bias {:+.2} %, per sensor RMS {:.2} %, worst {:.2} %, direct sun worst {:.2} lx",
            h.rms_pct,
            sum_ref / n,
            h.bias_pct,
            h.rel_pct,
            h.worst_rel_pct,
            h.worst_sun_lux
        );
        out.push(h);
    }
    out
}

/// [`score`] held to the bounds both bases meet: RMS 2, 4 and 5 % of the
/// mean (clear, intermediate, overcast), 8 % per sensor, the direct sun
/// within 1 lx.
pub fn check(dc: &DaylightCoefficients, coeffs: &SensorCoefficients, sensors: &[Sensor]) {
    for h in score(dc, coeffs, sensors) {
        let name = h.name;
        assert!(
            h.worst_sun_lux < 1.0,
            "{name}: direct sun {} lx apart",
            h.worst_sun_lux
        );
        let rms_bound = match name {
            "clear" => 2.0,
            "intermediate" => 4.0,
            _ => 5.0,
        };
        assert!(
            h.rms_pct < rms_bound,
            "{name}: RMS {} % of the mean",
            h.rms_pct
        );
        assert!(h.rel_pct < 8.0, "{name}: per-sensor RMS {} %", h.rel_pct);
    }
}
