//! The sun's position and its sunrise and sunset (issue 21) against an
//! independent almanac: astropy's `get_body('sun')` in an `AltAz` frame
//! (`bench/sun/almanac.py`, which wrote `tests/data/sun/almanac.csv` and
//! `sunrise.csv`; its docstring states the model), at 15 times over 13
//! sites: both hemispheres, the tropics with the sun 0.3 and 1.6 degrees
//! from the zenith, the midnight sun and a low winter sun above 64
//! degrees of latitude, McMurdo, and times near sunrise and sunset.
//!
//! - Zenith and azimuth within 0.01 degrees, airless: SPA at pressure 0
//!   (its refraction is proportional to pressure) against AltAz at
//!   pressure 0, with each row's Delta T (TT - UT1). The azimuth is
//!   compared as the arc it spans on the sky, `dA sin(zenith)`, where the
//!   sun stands within 1 degree of the zenith (there the azimuth itself
//!   turns fast: at Honolulu 0.33 degrees from the zenith a 0.001-degree
//!   place is 0.2 degrees of azimuth).
//! - With refraction (1013.25 hPa, 12 C): the refracted zenith within
//!   0.01 degrees where the altitude is above 15 degrees, ERFA's model's
//!   range (nearer the horizon SPA's formula and ERFA's differ by more).
//! - Sunrise and sunset (the sun's centre at -0.8333 degrees airless, SPA's
//!   definition) within 5 s at 11 days, latitudes -55 to 70 (measured
//!   3.1 s worst, Reykjavik at the winter solstice; positions measured
//!   1.4e-4 degrees of zenith and 4.9e-3 of azimuth worst, the refracted
//!   zenith 1.2e-3).

use std::path::PathBuf;

use twopass::base::math::Vec3;
use twopass::scene::site::{self, LocalTime, Site, SpaParams};

fn data(name: &str) -> Vec<Vec<String>> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/sun")
        .join(name);
    let text = std::fs::read_to_string(&path).expect("the almanac data");
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("a number: {s}"))
}

/// The site of a row's first five fields.
fn site_of(r: &[String]) -> Site {
    Site {
        latitude: num(&r[1]),
        longitude: num(&r[2]),
        elevation: num(&r[3]),
        timezone: num(&r[4]),
        north: Vec3::NEG_Z,
    }
}

/// `YYYY-MM-DD` and an optional ` HH:MM:SS`.
fn local_time(s: &str) -> LocalTime {
    let (date, time) = s.split_once(' ').unwrap_or((s, "00:00:00"));
    let d: Vec<f64> = date.split('-').map(num).collect();
    let t: Vec<f64> = time.split(':').map(num).collect();
    LocalTime::from_hours(
        d[0] as i32,
        d[1] as u32,
        d[2] as u32,
        t[0] + t[1] / 60.0 + t[2] / 3600.0,
    )
}

fn params(delta_t: f64, pressure: f64) -> SpaParams {
    SpaParams {
        delta_t,
        pressure,
        temperature: 12.0,
        ..SpaParams::default()
    }
}

fn azimuth_gap(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

#[test]
fn sun_position_matches_the_almanac_to_a_hundredth_of_a_degree() {
    let rows = data("almanac.csv");
    assert_eq!(rows.len(), 15);
    let (mut worst_z, mut worst_a, mut worst_r) = (0.0f64, 0.0f64, 0.0f64);
    for r in &rows {
        let site = site_of(r);
        let t = local_time(&r[5]);
        let delta_t = num(&r[6]);
        let (zenith, azimuth, refracted) = (num(&r[7]), num(&r[8]), num(&r[9]));
        let s = site::sun_position_with(&site, t, Vec3::Y, &params(delta_t, 0.0));
        let dz = s.zenith - zenith;
        let da = azimuth_gap(s.azimuth, azimuth);
        // Near the zenith the azimuth's arc on the sky, not its angle.
        let da_sky = if zenith < 1.0 {
            da * zenith.to_radians().sin()
        } else {
            da
        };
        let a = site::sun_position_with(&site, t, Vec3::Y, &params(delta_t, 1013.25));
        let dr = a.zenith - refracted;
        println!(
            "{:10} {}: zenith {:+.5}, azimuth {:+.5} (on the sky {:.5}), refracted zenith {:+.5}",
            r[0], r[5], dz, da, da_sky, dr
        );
        assert!(
            dz.abs() < 0.01,
            "{} {}: zenith {} vs {zenith}",
            r[0],
            r[5],
            s.zenith
        );
        assert!(
            da_sky < 0.01,
            "{} {}: azimuth {} vs {azimuth}",
            r[0],
            r[5],
            s.azimuth
        );
        worst_z = worst_z.max(dz.abs());
        worst_a = worst_a.max(da_sky);
        if zenith < 75.0 {
            assert!(
                dr.abs() < 0.01,
                "{} {}: refracted {} vs {refracted}",
                r[0],
                r[5],
                a.zenith
            );
            worst_r = worst_r.max(dr.abs());
        }
    }
    println!("worst: zenith {worst_z:.5}, azimuth {worst_a:.5}, refracted zenith (altitude > 15) {worst_r:.5}");
}

#[test]
fn sunrise_and_sunset_match_the_almanac_to_five_seconds() {
    let rows = data("sunrise.csv");
    assert_eq!(rows.len(), 11);
    let mut worst = 0.0f64;
    for r in &rows {
        let site = site_of(r);
        let d = local_time(&r[5]);
        let times = site::sun_times(&site, d.year, d.month, d.day, &params(num(&r[6]), 1013.25));
        let rise = (times.sunrise.expect("a sunrise") - num(&r[7])) * 3600.0;
        let set = (times.sunset.expect("a sunset") - num(&r[8])) * 3600.0;
        println!(
            "{:10} {}: sunrise {rise:+.1} s, sunset {set:+.1} s",
            r[0], r[5]
        );
        worst = worst.max(rise.abs()).max(set.abs());
    }
    println!("worst {worst:.1} s");
    assert!(worst < 5.0, "{worst} s");
}
