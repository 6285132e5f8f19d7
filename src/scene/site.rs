//! The site and the sun's position: where the building stands (latitude,
//! longitude, time zone, elevation, the scene direction of north) and
//! where the sun is seen from there at a local standard time, by NREL's
//! Solar Position Algorithm (Reda & Andreas 2004, NREL/TP-560-34302, the
//! full algorithm with its periodic terms, ±0.0003 degrees over
//! -2000..6000), with its sunrise, transit and sunset (the report's
//! appendix A.2).
//!
//! Conventions: longitude east positive and the time zone in hours from
//! UTC, standard time (as EPW); azimuth from north through east; the
//! direction in scene coordinates through the site's [`Horizon`] (north
//! `[site] north`, default -z, so east is +x with +y up, Radiance's
//! frame turned to +y up).
//!
//! Invariant (tests below): SPA's published test case (2003-10-17
//! 12:30:30 local, zone -7, Golden CO) to 1e-4 degrees, and its sunrise
//! and sunset to the second; against astropy at 13 sites, both
//! hemispheres, the tropics and high latitudes, the place within 0.01
//! degrees and sunrise and sunset within 5 s (`tests/sun_almanac.rs`).

mod spa_terms;

use serde::{Deserialize, Serialize};

use crate::base::math::Vec3;
use crate::scene::light::Horizon;

/// Where the scene stands on the earth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Site {
    /// Degrees, north positive, in [-90, 90].
    pub latitude: f64,
    /// Degrees, east positive (as EPW; Radiance's `.wea` is west
    /// positive), in [-180, 180].
    pub longitude: f64,
    /// Hours from UTC, standard time (no daylight saving), in [-14, 14].
    pub timezone: f64,
    /// Metres above sea level (the parallax of SPA; default 0).
    pub elevation: f64,
    /// The scene direction of north (projected onto the horizon; default
    /// `[0, 0, -1]`).
    pub north: Vec3,
}

impl Default for Site {
    /// Greenwich's meridian on the equator, north -z: a placeholder the
    /// weather file's location fills.
    fn default() -> Self {
        Site {
            latitude: 0.0,
            longitude: 0.0,
            timezone: 0.0,
            elevation: 0.0,
            north: Vec3::NEG_Z,
        }
    }
}

impl Site {
    /// The problem with the values, if any.
    pub fn validate(&self, up: Vec3) -> Result<(), String> {
        if !(self.latitude.is_finite() && self.latitude.abs() <= 90.0) {
            return Err(format!(
                "the site's latitude {} must be within [-90, 90] degrees",
                self.latitude
            ));
        }
        if !(self.longitude.is_finite() && self.longitude.abs() <= 180.0) {
            return Err(format!(
                "the site's longitude {} must be within [-180, 180] degrees (east positive)",
                self.longitude
            ));
        }
        if !(self.timezone.is_finite() && self.timezone.abs() <= 14.0) {
            return Err(format!(
                "the site's time zone {} must be within [-14, 14] hours from UTC",
                self.timezone
            ));
        }
        if !(self.elevation.is_finite() && (-500.0..=9000.0).contains(&self.elevation)) {
            return Err(format!(
                "the site's elevation {} m must be within [-500, 9000]",
                self.elevation
            ));
        }
        if self.horizon(up).is_none() {
            return Err(format!(
                "the site's north {} must be a direction not along up {}",
                self.north, up
            ));
        }
        Ok(())
    }

    /// The horizon frame of the site for a scene whose zenith is `up`
    /// (`None` if north is along up or not finite).
    pub fn horizon(&self, up: Vec3) -> Option<Horizon> {
        if !self.north.is_finite() {
            return None;
        }
        Horizon::new(up, self.north)
    }
}

/// The `[site]` table of a scene file as written: every key optional, so
/// that a weather file can give the location. Which wins: `north` is
/// always the scene's (default `[0, 0, -1]`); latitude, longitude and
/// time zone (and elevation) are the scene's if it gives them (all three
/// or none), else the weather file's.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SiteSpec {
    pub latitude: Option<f64>,
    pub longitude: Option<f64>,
    pub timezone: Option<f64>,
    pub elevation: Option<f64>,
    pub north: Option<[f32; 3]>,
}

impl SiteSpec {
    /// The site if the table gives the location.
    pub fn site(&self) -> Option<Site> {
        Some(Site {
            latitude: self.latitude?,
            longitude: self.longitude?,
            timezone: self.timezone?,
            elevation: self.elevation.unwrap_or(0.0),
            north: self.north(),
        })
    }

    /// The scene direction of north (default -z).
    pub fn north(&self) -> Vec3 {
        self.north.map(Vec3::from_array).unwrap_or(Vec3::NEG_Z)
    }

    /// The site with the location taken from `latitude, longitude,
    /// timezone, elevation` (a weather file's) where the table gives none;
    /// `None` if neither gives one.
    pub fn resolve(&self, location: Option<(f64, f64, f64, f64)>) -> Option<Site> {
        if let Some(site) = self.site() {
            return Some(site);
        }
        let (latitude, longitude, timezone, elevation) = location?;
        Some(Site {
            latitude,
            longitude,
            timezone,
            elevation: self.elevation.unwrap_or(elevation),
            north: self.north(),
        })
    }

    /// The problem with the table, if any (`up` the scene's zenith).
    pub fn validate(&self, up: Vec3) -> Result<(), String> {
        let given = [self.latitude, self.longitude, self.timezone]
            .iter()
            .filter(|v| v.is_some())
            .count();
        if given != 0 && given != 3 {
            return Err("[site] needs latitude, longitude and timezone together (or none of them, to take the weather file's)".into());
        }
        let site = self.site().unwrap_or(Site {
            elevation: self.elevation.unwrap_or(0.0),
            north: self.north(),
            ..Site::default()
        });
        site.validate(up)
    }
}

/// A local standard time (the site's `timezone`, no daylight saving).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalTime {
    pub year: i32,
    pub month: u32,
    pub day: u32,
    pub hour: u32,
    pub minute: u32,
    /// Seconds, fractions allowed.
    pub second: f64,
}

impl LocalTime {
    /// The time `hours` (fractional) after midnight of the given day.
    pub fn from_hours(year: i32, month: u32, day: u32, hours: f64) -> LocalTime {
        let s = (hours * 3600.0).max(0.0);
        let hour = (s / 3600.0).floor();
        let minute = ((s - hour * 3600.0) / 60.0).floor();
        LocalTime {
            year,
            month,
            day,
            hour: hour as u32,
            minute: minute as u32,
            second: s - hour * 3600.0 - minute * 60.0,
        }
    }

    /// Hours after local midnight.
    pub fn hours(&self) -> f64 {
        self.hour as f64 + self.minute as f64 / 60.0 + self.second / 3600.0
    }
}

/// The atmosphere and clock SPA needs beyond the site and time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpaParams {
    /// TT - UT, seconds (69.2 s for 2020-2025; 67 s in 2003, SPA's test).
    pub delta_t: f64,
    /// Annual mean local pressure, millibars (refraction; default 1013.25).
    pub pressure: f64,
    /// Annual mean local temperature, deg C (refraction; default 12).
    pub temperature: f64,
    /// The refraction at sunrise and sunset, degrees (SPA's 0.5667).
    pub atmos_refract: f64,
}

impl Default for SpaParams {
    fn default() -> Self {
        SpaParams {
            delta_t: 69.0,
            pressure: 1013.25,
            temperature: 12.0,
            atmos_refract: 0.5667,
        }
    }
}

/// Where the sun is seen from the site.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SunPosition {
    /// Topocentric zenith angle, degrees, refraction included.
    pub zenith: f64,
    /// Topocentric azimuth, degrees from north through east, [0, 360).
    pub azimuth: f64,
    /// 90 - zenith, degrees.
    pub altitude: f64,
    /// The unit direction towards the sun in scene coordinates.
    pub direction: Vec3,
}

/// Sunrise, transit and sunset of one day, local standard hours
/// (`None` for polar day or night).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SunTimes {
    pub sunrise: Option<f64>,
    pub transit: f64,
    pub sunset: Option<f64>,
}

/// The sun's position at local standard time `t` from `site` in a scene
/// whose zenith is `up`, by SPA with `params`. A site whose north lies
/// along `up` gets the default horizon (validate the site first).
pub fn sun_position_with(site: &Site, t: LocalTime, up: Vec3, params: &SpaParams) -> SunPosition {
    let jd = julian_day(t.year, t.month, t.day, t.hours() - site.timezone);
    let g = geocentric(jd, params.delta_t);
    let (zenith, azimuth) = topocentric(site, &g, params);
    let horizon = site.horizon(up).unwrap_or_default();
    SunPosition {
        zenith,
        azimuth,
        altitude: 90.0 - zenith,
        direction: horizon.direction((90.0 - zenith).to_radians(), azimuth.to_radians()),
    }
}

/// [`sun_position_with`] at the default atmosphere and ΔT, +y up.
pub fn sun_position(site: &Site, t: LocalTime) -> SunPosition {
    sun_position_with(site, t, Vec3::Y, &SpaParams::default())
}

/// The Julian day of a UT given as a calendar date and `hours` after its
/// midnight (SPA eq. 4; Gregorian after 1582-10-15).
fn julian_day(year: i32, month: u32, day: u32, hours: f64) -> f64 {
    let (mut y, mut m) = (year as f64, month as f64);
    if m < 3.0 {
        m += 12.0;
        y -= 1.0;
    }
    let d = day as f64 + hours / 24.0;
    let jd = (365.25 * (y + 4716.0)).floor() + (30.6001 * (m + 1.0)).floor() + d - 1524.5;
    if jd > 2_299_160.0 {
        let a = (y / 100.0).floor();
        jd + 2.0 - a + (a / 4.0).floor()
    } else {
        jd
    }
}

fn limit_degrees(d: f64) -> f64 {
    d.rem_euclid(360.0)
}

fn limit_zero2one(x: f64) -> f64 {
    x.rem_euclid(1.0)
}

fn limit_degrees180pm(d: f64) -> f64 {
    let d = d.rem_euclid(360.0);
    if d > 180.0 {
        d - 360.0
    } else {
        d
    }
}

/// One of the earth's heliocentric series: sum_i (sum_rows A cos(B + C x)) x^i / 1e8.
fn earth_series(terms: &[&[[f64; 3]]], jme: f64) -> f64 {
    let mut sum = 0.0;
    for (i, rows) in terms.iter().enumerate() {
        let s: f64 = rows.iter().map(|r| r[0] * (r[1] + r[2] * jme).cos()).sum();
        sum += s * jme.powi(i as i32);
    }
    sum / 1e8
}

/// The sun's geocentric place at one instant (SPA steps 3.2-3.9).
#[derive(Debug, Clone, Copy)]
struct Geocentric {
    /// Apparent sidereal time at Greenwich, degrees.
    nu: f64,
    /// Right ascension and declination, degrees.
    alpha: f64,
    delta: f64,
    /// Earth-sun distance, AU.
    r: f64,
}

fn geocentric(jd: f64, delta_t: f64) -> Geocentric {
    use spa_terms::*;
    let jde = jd + delta_t / 86400.0;
    let jc = (jd - 2_451_545.0) / 36525.0;
    let jce = (jde - 2_451_545.0) / 36525.0;
    let jme = jce / 10.0;
    let l = limit_degrees(earth_series(&[&L0, &L1, &L2, &L3, &L4, &L5], jme).to_degrees());
    let b = earth_series(&[&B0, &B1], jme).to_degrees();
    let r = earth_series(&[&R0, &R1, &R2, &R3, &R4], jme);
    let theta = limit_degrees(l + 180.0);
    let beta = -b;
    // Nutation in longitude and obliquity (3.4).
    let poly = |c: [f64; 4]| c[0] + jce * (c[1] + jce * (c[2] + jce * c[3]));
    let x = [
        poly([297.85036, 445_267.111_480, -0.001_914_2, 1.0 / 189_474.0]),
        poly([357.52772, 35_999.050_340, -0.000_160_3, -1.0 / 300_000.0]),
        poly([134.96298, 477_198.867_398, 0.008_697_2, 1.0 / 56_250.0]),
        poly([93.27191, 483_202.017_538, -0.003_682_5, 1.0 / 327_270.0]),
        poly([125.04452, -1_934.136_261, 0.002_070_8, 1.0 / 450_000.0]),
    ];
    let (mut dpsi, mut deps) = (0.0, 0.0);
    for (y, abcd) in NUTATION_Y.iter().zip(NUTATION_ABCD.iter()) {
        let arg: f64 = (0..5).map(|j| x[j] * y[j] as f64).sum::<f64>().to_radians();
        dpsi += (abcd[0] + abcd[1] * jce) * arg.sin();
        deps += (abcd[2] + abcd[3] * jce) * arg.cos();
    }
    dpsi /= 36_000_000.0;
    deps /= 36_000_000.0;
    // True obliquity of the ecliptic (3.5).
    let u = jme / 10.0;
    let e0 = [
        84_381.448, -4_680.93, -1.55, 1_999.25, -51.38, -249.67, -39.05, 7.12, 27.87, 5.79, 2.45,
    ]
    .iter()
    .rev()
    .fold(0.0, |acc, c| acc * u + c);
    let eps = e0 / 3600.0 + deps;
    // Aberration, apparent longitude (3.6, 3.7).
    let lambda = theta + dpsi - 20.4898 / (3600.0 * r);
    // Apparent sidereal time at Greenwich (3.8).
    let nu0 = limit_degrees(
        280.460_618_37
            + 360.985_647_366_29 * (jd - 2_451_545.0)
            + jc * jc * (0.000_387_933 - jc / 38_710_000.0),
    );
    let nu = nu0 + dpsi * eps.to_radians().cos();
    // Right ascension and declination (3.9, 3.10).
    let (lr, er, br) = (lambda.to_radians(), eps.to_radians(), beta.to_radians());
    let alpha = limit_degrees(
        (lr.sin() * er.cos() - br.tan() * er.sin())
            .atan2(lr.cos())
            .to_degrees(),
    );
    let delta = (br.sin() * er.cos() + br.cos() * er.sin() * lr.sin())
        .asin()
        .to_degrees();
    Geocentric {
        nu,
        alpha,
        delta,
        r,
    }
}

/// Topocentric zenith and azimuth (degrees) from the geocentric place
/// (SPA steps 3.11-3.15), refraction by SPA's formula above the refracted
/// horizon.
fn topocentric(site: &Site, g: &Geocentric, p: &SpaParams) -> (f64, f64) {
    let h = limit_degrees(g.nu + site.longitude - g.alpha).to_radians();
    let xi = (8.794 / (3600.0 * g.r)).to_radians();
    let phi = site.latitude.to_radians();
    let u = (0.996_647_19 * phi.tan()).atan();
    let x = u.cos() + site.elevation / 6_378_140.0 * phi.cos();
    let y = 0.996_647_19 * u.sin() + site.elevation / 6_378_140.0 * phi.sin();
    let delta = g.delta.to_radians();
    let d_alpha = (-x * xi.sin() * h.sin()).atan2(delta.cos() - x * xi.sin() * h.cos());
    let delta_p =
        ((delta.sin() - y * xi.sin()) * d_alpha.cos()).atan2(delta.cos() - x * xi.sin() * h.cos());
    let h_p = h - d_alpha;
    let e0 = (phi.sin() * delta_p.sin() + phi.cos() * delta_p.cos() * h_p.cos())
        .asin()
        .to_degrees();
    let de = if e0 >= -(SUN_RADIUS + p.atmos_refract) {
        (p.pressure / 1010.0) * (283.0 / (273.0 + p.temperature)) * 1.02
            / (60.0 * (e0 + 10.3 / (e0 + 5.11)).to_radians().tan())
    } else {
        0.0
    };
    let zenith = 90.0 - (e0 + de);
    let gamma = h_p
        .sin()
        .atan2(h_p.cos() * phi.sin() - delta_p.tan() * phi.cos())
        .to_degrees();
    (zenith, limit_degrees(gamma + 180.0))
}

/// The sun's apparent radius, degrees (SPA).
const SUN_RADIUS: f64 = 0.26667;

/// Sunrise, transit and sunset of the local day `(year, month, day)` at
/// `site` (SPA appendix A.2: the geocentric place a day before, at and a
/// day after the epoch, interpolated; refraction `params.atmos_refract`
/// at the horizon).
///
/// The epoch is the local day's midnight, not SPA's 0 UT: SPA's events
/// are those of the UT day, so west of Greenwich its "sunset" is the
/// evening before when the sunset falls after 0 UT (Golden, zone -7:
/// its published 17:20:19 for 2003-10-17 is the sunset of the 16th,
/// 88 s later than the 17th's), and east of it the sunrise is the next
/// morning's. Measured against astropy (`tests/sun_almanac.rs`).
pub fn sun_times(site: &Site, year: i32, month: u32, day: u32, params: &SpaParams) -> SunTimes {
    let jd0 = julian_day(year, month, day, -site.timezone);
    let nu = geocentric(jd0, params.delta_t).nu;
    let place = [-1.0, 0.0, 1.0].map(|i| geocentric(jd0 + i, 0.0));
    let alpha = place.map(|g| g.alpha);
    let delta = place.map(|g| g.delta);
    let (phi, sigma) = (site.latitude, site.longitude);
    let h0_prime = -(SUN_RADIUS + params.atmos_refract);
    let m0 = (alpha[1] - sigma - nu) / 360.0;
    let arg = (h0_prime.to_radians().sin() - phi.to_radians().sin() * delta[1].to_radians().sin())
        / (phi.to_radians().cos() * delta[1].to_radians().cos());
    let to_local = |dayfrac: f64| 24.0 * limit_zero2one(dayfrac);
    let interp = |v: [f64; 3], n: f64| {
        let mut a = v[1] - v[0];
        let mut b = v[2] - v[1];
        if a.abs() >= 2.0 {
            a = limit_zero2one(a);
        }
        if b.abs() >= 2.0 {
            b = limit_zero2one(b);
        }
        v[1] + n * (a + b + (b - a) * n) / 2.0
    };
    // For each event (transit, rise, set): its hour angle and altitude.
    let event = |m: f64| {
        let nu_m = nu + 360.985_647 * m;
        let n = m + params.delta_t / 86400.0;
        let a = interp(alpha, n);
        let d = interp(delta, n);
        let hp = limit_degrees180pm(nu_m + sigma - a);
        let alt = (phi.to_radians().sin() * d.to_radians().sin()
            + phi.to_radians().cos() * d.to_radians().cos() * hp.to_radians().cos())
        .asin()
        .to_degrees();
        (hp, alt, d)
    };
    let mt = limit_zero2one(m0);
    let (hp_t, _, _) = event(mt);
    let transit = to_local(mt - hp_t / 360.0);
    if arg.abs() > 1.0 {
        return SunTimes {
            sunrise: None,
            transit,
            sunset: None,
        };
    }
    let h0 = arg.acos().to_degrees().rem_euclid(180.0);
    let rise_set = |m: f64| {
        let (hp, alt, d) = event(m);
        m + (alt - h0_prime)
            / (360.0 * d.to_radians().cos() * phi.to_radians().cos() * hp.to_radians().sin())
    };
    SunTimes {
        sunrise: Some(to_local(rise_set(limit_zero2one(m0 - h0 / 360.0)))),
        transit,
        sunset: Some(to_local(rise_set(limit_zero2one(m0 + h0 / 360.0)))),
    }
}

/// The day of the year (1..=365) as Radiance's `jdate` counts it: no leap
/// day (gendaylit and gendaymtx take their eccentricity from it).
pub fn day_of_year(month: u32, day: u32) -> u32 {
    const START: [u32; 12] = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334];
    START[(month.clamp(1, 12) - 1) as usize] + day
}

#[cfg(test)]
mod tests {
    use super::*;

    fn golden() -> (Site, LocalTime, SpaParams) {
        (
            Site {
                latitude: 39.742476,
                longitude: -105.1786,
                timezone: -7.0,
                elevation: 1830.14,
                north: Vec3::NEG_Z,
            },
            LocalTime {
                year: 2003,
                month: 10,
                day: 17,
                hour: 12,
                minute: 30,
                second: 30.0,
            },
            SpaParams {
                delta_t: 67.0,
                pressure: 820.0,
                temperature: 11.0,
                atmos_refract: 0.5667,
            },
        )
    }

    /// SPA's test case (Reda & Andreas 2004, table A5.1): the Julian day
    /// 2452930.312847 and the zenith 50.11162, azimuth 194.34024 degrees
    /// (the report's own figures, to 1e-4 degrees).
    #[test]
    fn spa_reproduces_its_published_test_case() {
        let (site, t, p) = golden();
        let jd = julian_day(2003, 10, 17, t.hours() - site.timezone);
        assert!((jd - 2_452_930.312_847).abs() < 1e-6, "{jd}");
        let s = sun_position_with(&site, t, Vec3::Y, &p);
        assert!((s.zenith - 50.11162).abs() < 1e-4, "zenith {}", s.zenith);
        assert!(
            (s.azimuth - 194.34024).abs() < 1e-4,
            "azimuth {}",
            s.azimuth
        );
        // Azimuth 194 degrees: south-south-west, so -x (west) and +z (south).
        assert!(s.direction.x < 0.0 && s.direction.z > 0.0 && s.direction.y > 0.0);
        let (alt, azi) = Horizon::default().angles(s.direction);
        assert!((alt.to_degrees() - s.altitude).abs() < 1e-3);
        assert!((azi.to_degrees() - s.azimuth).abs() < 1e-3);
    }

    /// SPA's sunrise 06:12:43 and sunset 17:20:19 local (its tester prints
    /// whole seconds, truncated) and transit 11:46:04.97, to a second
    /// (measured: 06:12:43.4, 17:20:19.2, 11:46:05.0). SPA's days are UT
    /// days, and 17:20 local (zone -7) is 00:20 UT of the 17th: that
    /// sunset is the local 16th's, which `sun_times` gives for the 16th.
    #[test]
    fn spa_sunrise_and_sunset_of_the_test_day() {
        let (site, _, p) = golden();
        let t = SunTimes {
            sunset: sun_times(&site, 2003, 10, 16, &p).sunset,
            ..sun_times(&site, 2003, 10, 17, &p)
        };
        let sec = 1.0 / 3600.0;
        let clock = |h: f64, m: f64, s: f64| h + m / 60.0 + (s + 0.5) / 3600.0;
        assert!(
            (t.sunrise.unwrap() - clock(6.0, 12.0, 43.0)).abs() < sec,
            "{:?}",
            t
        );
        assert!(
            (t.sunset.unwrap() - clock(17.0, 20.0, 19.0)).abs() < sec,
            "{:?}",
            t
        );
        assert!(
            (t.transit - (11.0 + 46.0 / 60.0 + 4.97 / 3600.0)).abs() < sec,
            "{:?}",
            t
        );
        // Polar night at 80 N in December.
        let north = Site {
            latitude: 80.0,
            ..site
        };
        assert!(sun_times(&north, 2003, 12, 21, &p).sunrise.is_none());
    }

    #[test]
    fn bad_sites_are_refused() {
        let ok = Site::default();
        assert!(ok.validate(Vec3::Y).is_ok());
        for bad in [
            Site {
                latitude: 91.0,
                ..ok
            },
            Site {
                longitude: -181.0,
                ..ok
            },
            Site {
                timezone: 15.0,
                ..ok
            },
            Site {
                north: Vec3::Y,
                ..ok
            },
            Site {
                latitude: f64::NAN,
                ..ok
            },
        ] {
            assert!(bad.validate(Vec3::Y).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn site_tables_resolve_with_the_weather_location() {
        let only_north = SiteSpec {
            north: Some([1.0, 0.0, 0.0]),
            ..SiteSpec::default()
        };
        assert!(only_north.validate(Vec3::Y).is_ok());
        assert!(only_north.site().is_none());
        let s = only_north
            .resolve(Some((41.98, -87.92, -6.0, 201.0)))
            .unwrap();
        assert_eq!((s.latitude, s.timezone, s.elevation), (41.98, -6.0, 201.0));
        assert_eq!(s.north, Vec3::X);
        let full = SiteSpec {
            latitude: Some(10.0),
            longitude: Some(20.0),
            timezone: Some(1.0),
            ..SiteSpec::default()
        };
        assert_eq!(
            full.resolve(Some((41.98, -87.92, -6.0, 201.0)))
                .unwrap()
                .latitude,
            10.0
        );
        let partial = SiteSpec {
            latitude: Some(10.0),
            ..SiteSpec::default()
        };
        assert!(partial.validate(Vec3::Y).is_err());
        let up_north = SiteSpec {
            north: Some([0.0, 2.0, 0.0]),
            ..full
        };
        assert!(up_north.validate(Vec3::Y).is_err());
    }

    #[test]
    fn local_time_round_trips_hours() {
        let t = LocalTime::from_hours(2020, 3, 15, 11.5);
        assert_eq!((t.hour, t.minute), (11, 30));
        assert!((t.hours() - 11.5).abs() < 1e-12);
        assert_eq!(day_of_year(3, 15), 74);
    }
}
