//! The Perez all-weather sky (Perez, Seals & Michalsky 1993, Solar Energy
//! 50(3) 235-245, with its erratum, Solar Energy 51(5) 423) from direct
//! normal and diffuse horizontal irradiance, with the luminous efficacy
//! model of Perez, Ineichen, Seals, Michalsky & Stewart 1990 (Solar
//! Energy 44(5) 271-289), as Radiance's `gendaylit -W` and `gendaymtx`
//! compute it.
//!
//! From DNI `I`, DHI `D`, the sun's zenith `Z` and the day of the year:
//! clearness `eps = ((D + I) / D + 1.041 Z^3) / (1 + 1.041 Z^3)`,
//! brightness `delta = D m / (1367 E0)` (Kasten's air mass `m`, Spencer's
//! eccentricity `E0`); the clearness bin (8, bounds 1, 1.065, 1.23, 1.5,
//! 1.95, 2.8, 4.5, 6.2) picks the coefficients of the relative luminance
//! `lv(zeta, gamma) = (1 + a e^(b / cos zeta)) (1 + c e^(d gamma) + e
//! cos^2 gamma)` (zeta from the zenith, gamma from the sun) and of the
//! diffuse and direct efficacies; the sky is `lv` scaled so that its
//! horizontal illuminance is the diffuse one, `D x efficacy`. The ground
//! below the horizon glows uniformly: `rho (E_d + E_s sin(alt)) / pi`.
//!
//! Where the papers leave a choice, `gendaymtx.c` (Ashdown's rewrite, in
//! NREL/Radiance) decides: the sun's altitude taken as 0 below the
//! horizon and at most 87 degrees (its zenith at least 3); eps at most
//! 11.9, delta at least 0.01, and delta at least 0.2 in the coefficients
//! for 1.065 < eps < 2.8 (gendaylit's "correction"); bin 1 (overcast)
//! with `c` and `d` by the paper's equations 7 and 8; precipitable water
//! `exp(0.07 T_d - 0.075)` at a dew point of 11 C (2.0 cm); negative
//! luminance clamped to 0; `cos zeta` at least 0.01 (perezlum.cal); no
//! sky at all when D is 0. Unlike gendaylit (which integrates `lv` at 145
//! fixed directions and takes the ground from gensky's approximations)
//! the normalisation is a fine quadrature and the ground is rho times the
//! global horizontal illuminance, as gendaymtx. perezlum.cal's blend of
//! sky into ground within 0.2 of the horizon is not applied, so a
//! point-in-time sky and its patch vector (gendaymtx has no blend either)
//! are the same sky.
//!
//! Units: illuminances in lux; radiances W sr^-1 m^-2 grey, lux / 683
//! (`scene::units`), so Radiance's visible radiance (179 lm/W) is ours
//! x 683 / 179.
//!
//! Invariants (tests below and `tests/daylight_sky.rs`): the coefficient
//! tables are the paper's; the normalised sky's horizontal illuminance
//! is the diffuse one in every clearness bin; gendaylit's parameters,
//! efficacies and radiances for three Chicago hours; gendaymtx's sky
//! vectors.

use crate::base::color::Rgb;
use crate::base::math::Vec3;
use crate::scene::light::{
    Horizon, PatchSky, Sky, SkyModel, SkyPatches, Sun, SUN_ANGULAR_DIAMETER,
};
use crate::scene::site::{day_of_year, sun_position_with, LocalTime, Site, SiteSpec, SpaParams};
use crate::scene::units::LUMENS_PER_WATT;
use crate::scene::weather::{Record, RecordStamp, Weather};

/// Upper bounds of the clearness bins (the last is open; Perez 1993
/// table 1).
pub const CLEARNESS_BINS: [f64; 8] = [
    1.065,
    1.230,
    1.500,
    1.950,
    2.800,
    4.500,
    6.200,
    f64::INFINITY,
];

/// The sky luminance coefficients by clearness bin: for each of a, b, c,
/// d, e the four numbers `x1 + x2 Z + delta (x3 + x4 Z)` (Perez, Seals &
/// Michalsky 1993, table 1 with the erratum; Radiance's coeff_perez.dat).
/// In bin 1 `c` and `d` follow equations 7 and 8 instead.
#[rustfmt::skip]
pub const PEREZ_COEFFICIENTS: [[f64; 20]; 8] = [
    [1.3525, -0.2576, -0.2690, -1.4366, -0.7670, 0.0007, 1.2734, -0.1233, 2.8000, 0.6004, 1.2375, 1.0000, 1.8734, 0.6297, 0.9738, 0.2809, 0.0356, -0.1246, -0.5718, 0.9938],
    [-1.2219, -0.7730, 1.4148, 1.1016, -0.2054, 0.0367, -3.9128, 0.9156, 6.9750, 0.1774, 6.4477, -0.1239, -1.5798, -0.5081, -1.7812, 0.1080, 0.2624, 0.0672, -0.2190, -0.4285],
    [-1.1000, -0.2515, 0.8952, 0.0156, 0.2782, -0.1812, -4.5000, 1.1766, 24.7219, -13.0812, -37.7000, 34.8438, -5.0000, 1.5218, 3.9229, -2.6204, -0.0156, 0.1597, 0.4199, -0.5562],
    [-0.5484, -0.6654, -0.2672, 0.7117, 0.7234, -0.6219, -5.6812, 2.6297, 33.3389, -18.3000, -62.2500, 52.0781, -3.5000, 0.0016, 1.1477, 0.1062, 0.4659, -0.3296, -0.0876, -0.0329],
    [-0.6000, -0.3566, -2.5000, 2.3250, 0.2937, 0.0496, -5.6812, 1.8415, 21.0000, -4.7656, -21.5906, 7.2492, -3.5000, -0.1554, 1.4062, 0.3988, 0.0032, 0.0766, -0.0656, -0.1294],
    [-1.0156, -0.3670, 1.0078, 1.4051, 0.2875, -0.5328, -3.8500, 3.3750, 14.0000, -0.9999, -7.1406, 7.5469, -3.4000, -0.1078, -1.0750, 1.5702, -0.0672, 0.4016, 0.3017, -0.4844],
    [-1.0000, 0.0211, 0.5025, -0.5119, -0.3000, 0.1922, 0.7023, -1.6317, 19.0000, -5.0000, 1.2438, -1.9094, -4.0000, 0.0250, 0.3844, 0.2656, 1.0468, -0.3788, -2.4517, 1.4656],
    [-1.0500, 0.0289, 0.4260, 0.3590, -0.3250, 0.1156, 0.7781, 0.0025, 31.0625, -14.5000, -46.1148, 55.3750, -7.2312, 0.4050, 13.3500, 0.6234, 1.5000, -0.6426, 1.8564, 0.5636],
];

/// Diffuse luminous efficacy `a + b W + c cos Z + d ln(delta)` by bin,
/// lm/W (Perez et al. 1990, table 4).
#[rustfmt::skip]
pub const DIFFUSE_EFFICACY: [[f64; 4]; 8] = [
    [97.24, -0.46, 12.00, -8.91], [107.22, 1.15, 0.59, -3.95],
    [104.97, 2.96, -5.53, -8.77], [102.39, 5.59, -13.95, -13.90],
    [100.71, 5.94, -22.75, -23.74], [106.42, 3.83, -36.15, -28.83],
    [141.88, 1.90, -53.24, -14.03], [152.23, 0.35, -45.27, -7.98],
];

/// Direct luminous efficacy `max(0, a + b W + c e^(5.73 Z - 5) + d delta)`
/// by bin, lm/W (Perez et al. 1990, table 4).
#[rustfmt::skip]
pub const DIRECT_EFFICACY: [[f64; 4]; 8] = [
    [57.20, -4.55, -2.98, 117.12], [98.99, -3.46, -1.21, 12.38],
    [109.83, -4.90, -1.71, -8.81], [110.34, -5.84, -1.99, -4.56],
    [106.36, -3.97, -1.75, -6.16], [107.19, -1.25, -1.51, -26.73],
    [105.75, 0.77, -1.26, -34.44], [101.18, 1.58, -1.10, -8.29],
];

/// The solar constant, W m^-2 (as gendaylit and gendaymtx).
pub const SOLAR_CONSTANT: f64 = 1367.0;

/// Ground reflectance of the ground glow by default (gendaylit's and
/// gendaymtx's 0.2).
pub const GROUND_REFLECTANCE: f64 = 0.2;

/// gendaymtx's dew point, deg C, for the precipitable water.
const DEW_POINT: f64 = 11.0;

/// What the Perez model makes of one hour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerezParams {
    /// Sky clearness (after the 11.9 cap).
    pub epsilon: f64,
    /// Sky brightness (after the 0.01 floor).
    pub delta: f64,
    /// The clearness bin, 0..8 (0 overcast).
    pub bin: usize,
    /// a, b, c, d, e.
    pub coefficients: [f64; 5],
    /// The sun's zenith angle the model used (radians; 3..90 degrees).
    pub zenith: f64,
    /// Diffuse horizontal illuminance, lux.
    pub diffuse_illuminance: f64,
    /// Direct normal illuminance, lux.
    pub direct_illuminance: f64,
    /// Precipitable water, cm.
    pub precipitable_water: f64,
}

/// Kasten's relative air mass at zenith angle `z` (radians), as Radiance.
pub fn air_mass(z: f64) -> f64 {
    1.0 / (z.cos() + 0.15 * (93.885 - z.to_degrees()).powf(-1.253))
}

/// The earth's orbital eccentricity factor `(R0 / R)^2` on day `day` of
/// the year (Spencer 1971, as gendaylit and gendaymtx).
pub fn eccentricity(day: u32) -> f64 {
    let a = (day as f64 - 1.0) * std::f64::consts::TAU / 365.0;
    1.00011
        + 0.034221 * a.cos()
        + 0.00128 * a.sin()
        + 0.000719 * (2.0 * a).cos()
        + 0.000077 * (2.0 * a).sin()
}

/// The clearness bin of `epsilon` (0..8).
pub fn clearness_bin(epsilon: f64) -> usize {
    CLEARNESS_BINS
        .iter()
        .position(|&hi| epsilon < hi)
        .unwrap_or(7)
}

/// The coefficients a..e for bin `bin`, sun zenith `z` (radians) and
/// brightness `delta` (Perez 1993 eqs. 6-8, gendaylit's delta floor of
/// 0.2 for 1.065 < eps < 2.8 applied by the caller).
pub fn coefficients(bin: usize, z: f64, delta: f64) -> [f64; 5] {
    let x = &PEREZ_COEFFICIENTS[bin.min(7)];
    let lin = |i: usize| x[4 * i] + x[4 * i + 1] * z + delta * (x[4 * i + 2] + x[4 * i + 3] * z);
    if bin == 0 {
        [
            lin(0),
            lin(1),
            (delta * (x[8] + x[9] * z)).powf(x[10]).exp() - x[11],
            -(delta * (x[12] + x[13] * z)).exp() + x[14] + delta * x[15],
            lin(4),
        ]
    } else {
        [lin(0), lin(1), lin(2), lin(3), lin(4)]
    }
}

/// The relative luminance `lv(zeta, gamma)` for `cos zeta` (floored at
/// 0.01) and `gamma` (radians), clamped at 0.
pub fn relative_luminance(k: &[f64; 5], cos_zeta: f64, gamma: f64) -> f64 {
    let cz = cos_zeta.max(0.01);
    let cg = gamma.cos();
    ((1.0 + k[0] * (k[1] / cz).exp()) * (1.0 + k[2] * (k[3] * gamma).exp() + k[4] * cg * cg))
        .max(0.0)
}

/// The Perez model of an hour of direct normal `dni` and diffuse
/// horizontal `dhi` irradiance (W m^-2) with the sun at `altitude_deg`
/// (true, may be negative) on day `day` of the year; `None` when there
/// is no diffuse light (night: no sky at all, as gendaymtx).
pub fn perez_params(dni: f64, dhi: f64, altitude_deg: f64, day: u32) -> Option<PerezParams> {
    if !(dhi > 1e-4 && dni.is_finite() && dni >= 0.0 && dhi.is_finite()) {
        return None;
    }
    let zenith = if altitude_deg <= 0.0 {
        90.0f64
    } else if altitude_deg >= 87.0 {
        3.0
    } else {
        90.0 - altitude_deg
    }
    .to_radians();
    let z3 = 1.041 * zenith.powi(3);
    let epsilon = (((dhi + dni) / dhi + z3) / (1.0 + z3)).min(11.9);
    let delta = (dhi * air_mass(zenith) / (SOLAR_CONSTANT * eccentricity(day))).max(0.01);
    let bin = clearness_bin(epsilon);
    let w = (0.07 * DEW_POINT - 0.075).exp();
    let d = &DIFFUSE_EFFICACY[bin];
    let diffuse_eff = d[0] + d[1] * w + d[2] * zenith.cos() + d[3] * delta.ln();
    let s = &DIRECT_EFFICACY[bin];
    let direct_eff = (s[0] + s[1] * w + s[2] * (5.73 * zenith - 5.0).exp() + s[3] * delta).max(0.0);
    let delta_k = if epsilon > 1.065 && epsilon < 2.8 {
        delta.max(0.2)
    } else {
        delta
    };
    Some(PerezParams {
        epsilon,
        delta,
        bin,
        coefficients: coefficients(bin, zenith, delta_k),
        zenith,
        diffuse_illuminance: dhi * diffuse_eff,
        direct_illuminance: dni * direct_eff,
        precipitable_water: w,
    })
}

/// The integral of `lv cos(zeta)` over the upper hemisphere for a sun at
/// zenith angle `sun_zenith`, by the midpoint rule in (cos^2 zeta,
/// azimuth from the sun): 64 rows uniform in the cosine weight, 64
/// azimuths over the half circle (the sky is symmetric about the sun's
/// vertical plane), the gradation factor once per row. Measured on the
/// Perez skies of every bin against a 400 x 800 rule in
/// `tests/daylight_sky.rs`.
fn perez_cosine_integral(k: &[f64; 5], sun_zenith: f64) -> f64 {
    let (nr, na) = (64usize, 64usize);
    let (sz, cz) = sun_zenith.sin_cos();
    let cos_phi: Vec<f64> = (0..na)
        .map(|j| ((j as f64 + 0.5) / na as f64 * std::f64::consts::PI).cos())
        .collect();
    let mut sum = 0.0;
    for i in 0..nr {
        let c2 = (i as f64 + 0.5) / nr as f64;
        let (c, s) = (c2.sqrt(), (1.0 - c2).sqrt());
        let grad = 1.0 + k[0] * (k[1] / c.max(0.01)).exp();
        for cp in &cos_phi {
            let cg = (cz * c + sz * s * cp).clamp(-1.0, 1.0);
            let scat = 1.0 + k[2] * (k[3] * cg.acos()).exp() + k[4] * cg * cg;
            sum += (grad * scat).max(0.0);
        }
    }
    // Each cell's measure: pi / (nr na) of the projected solid angle.
    sum * std::f64::consts::PI / (nr * na) as f64
}

impl Sky {
    /// The Perez sky of `params` with the sun towards `sun` (unit, scene
    /// coordinates; its position as the model took it, below the horizon
    /// raised to it and above 87 degrees lowered) over zenith `up`, and
    /// the ground glow of reflectance `ground_reflectance` lit by the
    /// diffuse light and the sun at true altitude `sun_altitude_deg`.
    /// The scale is fixed here so that the horizontal illuminance is the
    /// diffuse one, and that irradiance cached.
    pub fn perez(
        params: &PerezParams,
        sun: Vec3,
        up: Vec3,
        sun_altitude_deg: f64,
        ground_reflectance: f64,
    ) -> Sky {
        let up = up.normalize();
        // The sun as the model placed it: its zenith angle params.zenith
        // in the vertical plane of the true sun.
        let horiz = (sun - up * sun.dot(up)).try_normalize().unwrap_or_else(|| {
            Horizon::new(up, Vec3::NEG_Z)
                .or_else(|| Horizon::new(up, Vec3::X))
                .map(|h| h.north)
                .unwrap_or(Vec3::X)
        });
        let (sz, cz) = params.zenith.sin_cos();
        let sun = (up * cz as f32 + horiz * sz as f32).normalize();
        let k = params.coefficients;
        let integral = perez_cosine_integral(&k, params.zenith);
        let diffuse = params.diffuse_illuminance / LUMENS_PER_WATT;
        let scale = if integral > 1e-12 {
            diffuse / integral
        } else {
            0.0
        };
        let global = params.diffuse_illuminance
            + params.direct_illuminance * sun_altitude_deg.to_radians().sin().max(0.0);
        let ground = ground_reflectance * global / std::f64::consts::PI / LUMENS_PER_WATT;
        Sky {
            model: SkyModel::Perez {
                coefficients: k.map(|v| v as f32),
                sun,
                scale: scale as f32,
                ground: ground as f32,
                horizontal: (scale * integral) as f32,
            },
            up,
        }
    }
}

/// The Perez sky's radiance towards unit `d` (the sky part of
/// [`Sky::radiance`]).
pub(crate) fn perez_radiance(
    coefficients: &[f32; 5],
    sun: Vec3,
    scale: f32,
    ground: f32,
    up: Vec3,
    d: Vec3,
) -> Rgb {
    let c = d.dot(up);
    if c <= 0.0 {
        return Rgb::splat(ground);
    }
    let k = coefficients.map(|v| v as f64);
    let gamma = (d.dot(sun).clamp(-1.0, 1.0) as f64).acos();
    Rgb::splat((relative_luminance(&k, c as f64, gamma) * scale as f64) as f32)
}

/// The lights of a weather record at local standard time `t` (the sun
/// exactly there) at `site` in a scene whose zenith is `up`: the Perez
/// sky (black at night) and the disc sun of the direct normal
/// illuminance / 683 if it is up and shining. An hour without diffuse
/// light has no sun either, whatever its DNI (gendaymtx's rule).
pub fn record_lights(record: &Record, site: &Site, up: Vec3, t: LocalTime) -> (Sky, Option<Sun>) {
    let pos = sun_position_with(site, t, up, &SpaParams::default());
    let day = day_of_year(record.stamp.month, record.stamp.day);
    let Some(p) = perez_params(
        record.direct_normal,
        record.diffuse_horizontal,
        pos.altitude,
        day,
    ) else {
        let mut sky = Sky::uniform(Rgb::BLACK);
        sky.up = up.normalize();
        return (sky, None);
    };
    let sky = Sky::perez(&p, pos.direction, up, pos.altitude, GROUND_REFLECTANCE);
    let sun = (pos.altitude > 0.0 && p.direct_illuminance > 0.0).then(|| Sun {
        direction: pos.direction,
        irradiance: Rgb::splat((p.direct_illuminance / LUMENS_PER_WATT) as f32),
        angular_diameter: SUN_ANGULAR_DIAMETER,
    });
    (sky, sun)
}

/// The time of a record's sun: the middle of its hour, as `epw2wea` and
/// `gendaymtx` put it.
pub fn middle_of(stamp: &RecordStamp) -> LocalTime {
    LocalTime::from_hours(stamp.year, stamp.month, stamp.day, stamp.middle)
}

/// The sky and sun of record `index` of `weather` at `site`, zenith `up`,
/// the sun at the middle of the hour (what [`sky_hours`] uses, so an
/// annual result and a point-in-time one at that hour see one sky).
/// `None` if there is no such record.
pub fn hour_lights(
    weather: &Weather,
    index: usize,
    site: &Site,
    up: Vec3,
) -> Option<(Sky, Option<Sun>)> {
    let r = weather.records.get(index)?;
    Some(record_lights(r, site, up, middle_of(&r.stamp)))
}

/// Parses a local standard time `"MM-DD HH:MM"` into (month, day, hours
/// after midnight); `24:00` is the end of the day.
pub fn parse_time(s: &str) -> Result<(u32, u32, f64), String> {
    let bad = || format!("`{s}` is not a time \"MM-DD HH:MM\" (local standard time)");
    let (date, clock) = s.trim().split_once(' ').ok_or_else(bad)?;
    let (m, d) = date.split_once('-').ok_or_else(bad)?;
    let (h, min) = clock.trim().split_once(':').ok_or_else(bad)?;
    let num = |t: &str| t.trim().parse::<u32>().map_err(|_| bad());
    let (month, day, hour, minute) = (num(m)?, num(d)?, num(h)?, num(min)?);
    let days = [31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    if !(1..=12).contains(&month) || day < 1 || day > days[month as usize - 1] {
        return Err(format!("{month:02}-{day:02} is not a date"));
    }
    if minute > 59 || hour > 24 || (hour == 24 && minute > 0) {
        return Err(format!("{hour:02}:{minute:02} is not a time of day"));
    }
    Ok((month, day, hour as f64 + minute as f64 / 60.0))
}

/// The lights of local standard time `month`/`day` `hours` from
/// `weather`: the record of the hour containing it (EPW hour ending
/// `ceil(hours)`), the sun exactly then, at the site `spec` resolves with
/// the file's location (the scene's `[site]` for north, and for the
/// location if it gives one). Returns the sky, the sun and the record's
/// index.
pub fn weather_lights(
    weather: &Weather,
    spec: &SiteSpec,
    up: Vec3,
    month: u32,
    day: u32,
    hours: f64,
) -> Result<(Sky, Option<Sun>, usize), String> {
    let l = &weather.location;
    let site = spec
        .resolve(Some((l.latitude, l.longitude, l.timezone, l.elevation)))
        .ok_or("no site")?;
    site.validate(up)?;
    let i = weather.record_at(month, day, hours).ok_or_else(|| {
        format!(
            "no record for {month:02}-{day:02} {hours:.2} h (the hour ending {:.0}:00)",
            hours.ceil()
        )
    })?;
    let r = &weather.records[i];
    let t = LocalTime::from_hours(r.stamp.year, month, day, hours);
    let (sky, sun) = record_lights(r, &site, up, t);
    Ok((sky, sun, i))
}

/// Samples per bin side for a sky vector of MF:`m` (6 x 6 for Tregenza,
/// 3 x 3 for MF:2, 2 x 2 finer).
fn samples_per_side(m: u32) -> usize {
    (6 / m.max(1) as usize).max(2)
}

/// A sky and sun as a sky vector on `patches`: each bin's mean radiance
/// (the ground bin the ground glow), the sun apart with its direct normal
/// irradiance. gendaymtx takes each patch's value at its centre; the mean
/// is what a daylight coefficient (the response to a patch of uniform
/// unit radiance) multiplies, and differs from the centre value mainly
/// next to the sun.
pub fn sky_vector(patches: &SkyPatches, sky: &Sky, sun: Option<&Sun>) -> PatchSky {
    sky_vector_over(
        patches,
        &patches.sample_directions(samples_per_side(patches.m())),
        sky,
        sun,
    )
}

/// [`sky_vector`] over directions made once (`SkyPatches::sample_directions`).
fn sky_vector_over(patches: &SkyPatches, dirs: &[Vec3], sky: &Sky, sun: Option<&Sun>) -> PatchSky {
    if sky.uniform_radiance() == Some(Rgb::BLACK) {
        return PatchSky {
            radiance: vec![0.0; patches.len()],
            sun: sun.map(|s| (s.direction, s.irradiance.0[1])),
        };
    }
    let radiance = patches.mean_over(dirs, |d| sky.radiance(d).0[1]);
    PatchSky {
        radiance,
        sun: sun.map(|s| (s.direction, s.irradiance.0[1])),
    }
}

/// The year of `weather` as sky vectors on `patches` at `site` (the
/// patches' horizon gives up and north; the site's `north` is not used),
/// in record order, the sun at the middle of each hour: what the annual
/// simulation multiplies by its daylight coefficients.
pub fn sky_hours(
    weather: &Weather,
    site: &Site,
    patches: &SkyPatches,
) -> Vec<(RecordStamp, PatchSky)> {
    use rayon::prelude::*;
    let horizon = *patches.horizon();
    let site = Site {
        north: horizon.north,
        ..*site
    };
    let dirs = patches.sample_directions(samples_per_side(patches.m()));
    weather
        .records
        .par_iter()
        .map(|r| {
            let (sky, sun) = record_lights(r, &site, horizon.up, middle_of(&r.stamp));
            (r.stamp, sky_vector_over(patches, &dirs, &sky, sun.as_ref()))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Spot values of Perez 1993 table 1 (as printed with the erratum and
    /// in gendaylit's coeff_perez.dat): bin 1 a1 1.3525, bin 3 b3 -4.5 (printed "- 4.5000" in gendaymtx.c),
    /// bin 8 e4 0.5636, bin 5 d1 -3.5; and the efficacy tables' corners.
    #[test]
    fn coefficient_tables_are_the_papers() {
        assert_eq!(PEREZ_COEFFICIENTS[0][0], 1.3525);
        assert_eq!(PEREZ_COEFFICIENTS[2][7], 1.1766);
        assert_eq!(PEREZ_COEFFICIENTS[2][6], -4.5);
        assert_eq!(PEREZ_COEFFICIENTS[7][19], 0.5636);
        assert_eq!(PEREZ_COEFFICIENTS[4][12], -3.5);
        assert_eq!(PEREZ_COEFFICIENTS[7][8], 31.0625);
        assert_eq!(DIFFUSE_EFFICACY[7], [152.23, 0.35, -45.27, -7.98]);
        assert_eq!(DIRECT_EFFICACY[0], [57.20, -4.55, -2.98, 117.12]);
        assert_eq!(clearness_bin(1.0), 0);
        assert_eq!(clearness_bin(1.065), 1);
        assert_eq!(clearness_bin(6.2), 7);
        assert_eq!(clearness_bin(11.9), 7);
    }

    #[test]
    fn times_parse_and_bad_ones_are_refused() {
        assert_eq!(parse_time("03-15 11:30"), Ok((3, 15, 11.5)));
        assert_eq!(parse_time("12-31 24:00"), Ok((12, 31, 24.0)));
        for bad in [
            "3/15 11:30",
            "02-30 10:00",
            "03-15 25:00",
            "03-15 11:60",
            "03-15",
            "",
        ] {
            assert!(parse_time(bad).is_err(), "{bad}");
        }
    }

    /// Night and nonsense give no sky.
    #[test]
    fn no_diffuse_light_is_no_sky() {
        assert!(perez_params(0.0, 0.0, 10.0, 100).is_none());
        assert!(perez_params(f64::NAN, 100.0, 10.0, 100).is_none());
        assert!(perez_params(100.0, 100.0, -10.0, 100).is_some());
    }
}
