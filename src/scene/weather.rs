//! Weather files: EnergyPlus EPW (the location from the header's LOCATION
//! line, 8760 or 8784 hourly records) and Radiance's `.wea` (what
//! `epw2wea` writes and `gendaymtx` reads), read into one [`Weather`].
//!
//! Time stamps (SPEC): EPW hour `h` is the hour ENDING at `h:00` local
//! standard time (1..=24); a `.wea` hour is the middle of its hour
//! (`12.5` is EPW hour 13). Each [`Record`] keeps the EPW hour and the
//! middle of the hour, where `epw2wea` and `gendaymtx` put the hour's sun.
//! Longitudes east positive and time zones in hours from UTC, as EPW; a
//! `.wea` is west positive with its standard meridian in degrees west,
//! and is turned round on reading.
//!
//! EPW fields read (1-based, EnergyPlus's data dictionary): 1 year, 2
//! month, 3 day, 4 hour, 5 minute, 14 global horizontal, 15 direct normal,
//! 16 diffuse horizontal irradiance (W m^-2, 9999 missing), 17-19 the
//! illuminances (lux, 999999 missing; kept for comparison only). Real
//! files carry Latin-1 bytes in their comments: the file is decoded
//! lossily and those lines are not read. Errors name the file and line:
//! too few fields, a non-number, a date or hour out of range, a negative
//! or missing irradiance, records out of sequence or missing.

use std::path::Path;

use crate::base::error::{Error, Location, Result};

/// Where the weather was recorded (EPW's LOCATION line).
#[derive(Debug, Clone, PartialEq)]
pub struct WeatherLocation {
    pub city: String,
    /// Degrees north.
    pub latitude: f64,
    /// Degrees east.
    pub longitude: f64,
    /// Hours from UTC, standard time.
    pub timezone: f64,
    /// Metres.
    pub elevation: f64,
}

/// When a record was taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordStamp {
    /// The record's year (TMY files mix years; `.wea` has none: 2019).
    pub year: i32,
    pub month: u32,
    pub day: u32,
    /// The EPW hour, 1..=24: the hour ending at `hour:00` local standard
    /// time.
    pub hour: u32,
    /// Hours after local midnight of `day` where the hour's sun is put:
    /// its middle (`hour - 0.5` for EPW, as `epw2wea`; the file's own
    /// hour for `.wea`).
    pub middle: f64,
}

/// One hour of weather.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record {
    pub stamp: RecordStamp,
    /// Direct normal irradiance, W m^-2.
    pub direct_normal: f64,
    /// Diffuse horizontal irradiance, W m^-2.
    pub diffuse_horizontal: f64,
    /// Global horizontal irradiance, W m^-2 (EPW only).
    pub global_horizontal: Option<f64>,
    /// The file's global horizontal, direct normal and diffuse horizontal
    /// illuminances, lux (EPW only, `None` where missing): for comparison
    /// with the Perez efficacy model, never used to light anything.
    pub illuminance: Option<[f64; 3]>,
}

/// A weather file's location and hourly records, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct Weather {
    pub location: WeatherLocation,
    pub records: Vec<Record>,
}

/// The year a `.wea` file's records are given (it has none; not a leap
/// year, so 8760 records fit).
pub const WEA_YEAR: i32 = 2019;

impl Weather {
    /// The index of the record of the hour containing local standard time
    /// `hours` (after midnight) of `month`/`day`: EPW hour `ceil(hours)`
    /// (00:00 exactly is hour 24 of the day before), matching any year.
    pub fn record_at(&self, month: u32, day: u32, hours: f64) -> Option<usize> {
        let (mut m, mut d, mut h) = (month, day, hours.ceil() as u32);
        if h == 0 {
            // Midnight: the last hour of the day before.
            h = 24;
            if d > 1 {
                d -= 1;
            } else {
                m = if m > 1 { m - 1 } else { 12 };
                d = days_in_month(m, true);
                if let Some(i) = self.find(m, d, h) {
                    return Some(i);
                }
                d = days_in_month(m, false);
            }
        }
        self.find(m, d, h)
    }

    fn find(&self, month: u32, day: u32, hour: u32) -> Option<usize> {
        self.records
            .iter()
            .position(|r| r.stamp.month == month && r.stamp.day == day && r.stamp.hour == hour)
    }
}

/// Reads a weather file, EPW or `.wea` by its extension (`.wea`; anything
/// else is read as EPW).
pub fn load(path: &Path) -> Result<Weather> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let wea = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("wea"));
    if wea {
        parse_wea(&bytes, path)
    } else {
        parse_epw(&bytes, path)
    }
}

fn days_in_month(month: u32, leap: bool) -> u32 {
    match month {
        2 if leap => 29,
        2 => 28,
        4 | 6 | 9 | 11 => 30,
        _ => 31,
    }
}

fn number(field: &str, what: &str, at: &Location) -> Result<f64> {
    let t = field.trim();
    t.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| Error::parse(at.clone(), format!("{what} `{t}` is not a number")))
}

fn integer(field: &str, what: &str, at: &Location) -> Result<i64> {
    let v = number(field, what, at)?;
    if v.fract() != 0.0 || v.abs() > 1e9 {
        return Err(Error::parse(
            at.clone(),
            format!("{what} `{}` is not a whole number", field.trim()),
        ));
    }
    Ok(v as i64)
}

fn check_date(month: i64, day: i64, at: &Location) -> Result<(u32, u32)> {
    if !(1..=12).contains(&month) {
        return Err(Error::invalid(
            at.clone(),
            format!("month {month} is not in 1..=12"),
        ));
    }
    if day < 1 || day > days_in_month(month as u32, true) as i64 {
        return Err(Error::invalid(
            at.clone(),
            format!("day {day} is not in month {month}"),
        ));
    }
    Ok((month as u32, day as u32))
}

fn irradiance(field: &str, what: &str, at: &Location) -> Result<f64> {
    let v = number(field, what, at)?;
    if v >= 9999.0 {
        return Err(Error::invalid(
            at.clone(),
            format!("{what} is missing (9999)"),
        ));
    }
    if v < 0.0 {
        return Err(Error::invalid(
            at.clone(),
            format!("{what} {v} W/m2 is negative"),
        ));
    }
    Ok(v)
}

/// Parses an EPW file's bytes (decoded lossily: comments may be Latin-1).
pub fn parse_epw(bytes: &[u8], path: &Path) -> Result<Weather> {
    let text = String::from_utf8_lossy(bytes);
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let (n, first) = lines
        .next()
        .ok_or_else(|| Error::parse(Location::file(path), "empty weather file"))?;
    let at = Location::line(path, n);
    let f: Vec<&str> = first.split(',').collect();
    if !f[0].trim().eq_ignore_ascii_case("LOCATION") {
        return Err(Error::parse(
            at,
            "an EPW file must start with its LOCATION line",
        ));
    }
    if f.len() < 10 {
        return Err(Error::parse(
            at,
            format!(
                "the LOCATION line has {} fields, EPW's has 10 (city, state, country, source, WMO, latitude, longitude, time zone, elevation)",
                f.len()
            ),
        ));
    }
    let location = WeatherLocation {
        city: f[1].trim().to_string(),
        latitude: number(f[6], "latitude", &at)?,
        longitude: number(f[7], "longitude", &at)?,
        timezone: number(f[8], "time zone", &at)?,
        elevation: number(f[9], "elevation", &at)?,
    };
    check_location(&location, &at)?;
    // The header runs to the DATA PERIODS line; records follow it.
    let mut header_end = None;
    for (n, l) in lines.by_ref() {
        if l.trim_start()
            .to_ascii_uppercase()
            .starts_with("DATA PERIODS")
        {
            header_end = Some(n);
            break;
        }
    }
    let Some(header_end) = header_end else {
        return Err(Error::parse(
            Location::file(path),
            "no DATA PERIODS line: the EPW header is incomplete",
        ));
    };
    let mut records: Vec<Record> = Vec::with_capacity(8784);
    let mut last_line = header_end;
    for (n, l) in lines {
        if l.trim().is_empty() {
            continue;
        }
        last_line = n;
        let at = Location::line(path, n);
        let f: Vec<&str> = l.split(',').collect();
        if f.len() < 19 {
            return Err(Error::parse(
                at,
                format!(
                    "a weather record needs at least 19 fields (to the diffuse illuminance), this one has {}",
                    f.len()
                ),
            ));
        }
        let year = integer(f[0], "year", &at)?;
        let (month, day) = check_date(
            integer(f[1], "month", &at)?,
            integer(f[2], "day", &at)?,
            &at,
        )?;
        let hour = integer(f[3], "hour", &at)?;
        if !(1..=24).contains(&hour) {
            return Err(Error::invalid(
                at,
                format!("hour {hour} is not in 1..=24 (EPW hours end at h:00)"),
            ));
        }
        let minute = integer(f[4], "minute", &at)?;
        if !(0..=60).contains(&minute) {
            return Err(Error::invalid(
                at,
                format!("minute {minute} is not in 0..=60"),
            ));
        }
        let expected = (records.len() % 24) as i64 + 1;
        if hour != expected {
            return Err(Error::invalid(
                at,
                format!(
                    "hour {hour} is out of sequence: record {} should be hour {expected}",
                    records.len() + 1
                ),
            ));
        }
        if let Some(prev) = records.last() {
            let same_day = prev.stamp.month == month && prev.stamp.day == day;
            if (hour == 1) == same_day {
                return Err(Error::invalid(
                    at,
                    format!(
                        "{month:02}-{day:02} hour {hour} does not follow {:02}-{:02} hour {}",
                        prev.stamp.month, prev.stamp.day, prev.stamp.hour
                    ),
                ));
            }
        }
        let global = irradiance(f[13], "the global horizontal irradiance (field 14)", &at)?;
        let direct = irradiance(f[14], "the direct normal irradiance (field 15)", &at)?;
        let diffuse = irradiance(f[15], "the diffuse horizontal irradiance (field 16)", &at)?;
        let lux = |s: &str| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && (0.0..999_999.0).contains(v))
        };
        let illuminance = match (lux(f[16]), lux(f[17]), lux(f[18])) {
            (Some(a), Some(b), Some(c)) => Some([a, b, c]),
            _ => None,
        };
        records.push(Record {
            stamp: RecordStamp {
                year: year.clamp(-9999, 9999) as i32,
                month,
                day,
                hour: hour as u32,
                middle: hour as f64 - 0.5,
            },
            direct_normal: direct,
            diffuse_horizontal: diffuse,
            global_horizontal: Some(global),
            illuminance,
        });
    }
    if records.len() != 8760 && records.len() != 8784 {
        return Err(Error::invalid(
            Location::line(path, last_line),
            format!(
                "{} hourly records: an EPW year has 8760 (or 8784 in a leap year); the file is truncated or has records missing",
                records.len()
            ),
        ));
    }
    Ok(Weather { location, records })
}

fn check_location(l: &WeatherLocation, at: &Location) -> Result<()> {
    let problem = if l.latitude.abs() > 90.0 {
        Some(format!("latitude {} is not in [-90, 90]", l.latitude))
    } else if l.longitude.abs() > 180.0 {
        Some(format!("longitude {} is not in [-180, 180]", l.longitude))
    } else if l.timezone.abs() > 14.0 {
        Some(format!(
            "time zone {} is not in [-14, 14] hours",
            l.timezone
        ))
    } else {
        None
    };
    match problem {
        Some(p) => Err(Error::invalid(at.clone(), p)),
        None => Ok(()),
    }
}

/// Parses a Radiance `.wea` file (`weather_data_file_units 1`: direct
/// normal and diffuse horizontal irradiance; longitude and meridian west
/// positive, turned to east positive and hours from UTC).
pub fn parse_wea(bytes: &[u8], path: &Path) -> Result<Weather> {
    let text = String::from_utf8_lossy(bytes);
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim().is_empty());
    let mut header = |key: &str| -> Result<(String, Location)> {
        let (n, l) = lines.next().ok_or_else(|| {
            Error::parse(
                Location::file(path),
                format!("the .wea header ends before `{key}`"),
            )
        })?;
        let at = Location::line(path, n);
        let l = l.trim();
        match l.strip_prefix(key) {
            Some(rest) if rest.is_empty() || rest.starts_with(char::is_whitespace) => {
                Ok((rest.trim().to_string(), at))
            }
            _ => Err(Error::parse(
                at,
                format!("expected the .wea header line `{key} ...`, found `{l}`"),
            )),
        }
    };
    let (city, _) = header("place")?;
    let (v, at) = header("latitude")?;
    let latitude = number(&v, "latitude", &at)?;
    let (v, at) = header("longitude")?;
    let longitude = -number(&v, "longitude", &at)?;
    let (v, at) = header("time_zone")?;
    let timezone = -number(&v, "time_zone (the standard meridian, degrees west)", &at)? / 15.0;
    let (v, at) = header("site_elevation")?;
    let elevation = number(&v, "site_elevation", &at)?;
    let (v, at) = header("weather_data_file_units")?;
    if v.trim() != "1" {
        return Err(Error::invalid(
            at,
            format!("weather_data_file_units {v}: only 1 (direct normal and diffuse horizontal irradiance, W/m2) is read"),
        ));
    }
    let location = WeatherLocation {
        city,
        latitude,
        longitude,
        timezone,
        elevation,
    };
    check_location(&location, &at)?;
    let mut records = Vec::new();
    for (n, l) in lines {
        let at = Location::line(path, n);
        let f: Vec<&str> = l.split_whitespace().collect();
        if f.len() < 5 {
            return Err(Error::parse(
                at,
                format!(
                    "a .wea record is `month day hour direct diffuse`, this one has {} fields",
                    f.len()
                ),
            ));
        }
        let (month, day) = check_date(
            integer(f[0], "month", &at)?,
            integer(f[1], "day", &at)?,
            &at,
        )?;
        let hours = number(f[2], "hour", &at)?;
        if !(0.0..=24.0).contains(&hours) {
            return Err(Error::invalid(
                at,
                format!("hour {hours} is not in [0, 24]"),
            ));
        }
        records.push(Record {
            stamp: RecordStamp {
                year: WEA_YEAR,
                month,
                day,
                hour: (hours.ceil() as u32).clamp(1, 24),
                middle: hours,
            },
            direct_normal: irradiance(f[3], "the direct normal irradiance", &at)?,
            diffuse_horizontal: irradiance(f[4], "the diffuse horizontal irradiance", &at)?,
            global_horizontal: None,
            illuminance: None,
        });
    }
    if records.is_empty() {
        return Err(Error::invalid(
            Location::file(path),
            "the .wea file has no records",
        ));
    }
    Ok(Weather { location, records })
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = "LOCATION,Somewhere,XX,YYY,TMY3,1,41.98,-87.92,-6.0,201.0\nDESIGN CONDITIONS,0\nCOMMENTS 1,caf\u{e9}\nDATA PERIODS,1,1,Data,Sunday, 1/ 1,12/31\n";

    fn record(month: u32, day: u32, hour: u32, dni: &str) -> String {
        format!("1986,{month},{day},{hour},0,?9?9,-12.2,-16.1,73,99500,0,0,218,100,{dni},50,0,0,0,0,270\n")
    }

    fn year(dni_at_noon: &str) -> String {
        let mut s = HEAD.to_string();
        let mut i = 0;
        for m in 1..=12 {
            for d in 1..=days_in_month(m, false) {
                for h in 1..=24 {
                    i += 1;
                    s += &record(m, d, h, if i == 12 { dni_at_noon } else { "0" });
                }
            }
        }
        s
    }

    #[test]
    fn a_synthetic_year_reads() {
        let w = parse_epw(year("800").as_bytes(), Path::new("w.epw")).unwrap();
        assert_eq!(w.records.len(), 8760);
        assert_eq!(w.location.city, "Somewhere");
        assert_eq!(w.records[11].direct_normal, 800.0);
        assert_eq!(w.records[11].stamp.middle, 11.5);
        // 12:30 is in the hour ending 13:00; 00:00 is the last hour before.
        assert_eq!(w.record_at(1, 1, 12.5), Some(12));
        assert_eq!(w.record_at(1, 1, 12.0), Some(11));
        assert_eq!(w.record_at(1, 2, 0.0), Some(23));
        assert_eq!(w.record_at(1, 1, 0.0), Some(8759));
    }

    /// Each malformed file is refused with its line (the header is 4
    /// lines, so record k is line k + 4).
    #[test]
    fn malformed_epw_files_name_the_line() {
        let good = year("800");
        let cases: Vec<(String, &str)> = vec![
            (year("-5"), "w.epw:16"),
            (year("abc"), "w.epw:16"),
            (year("9999"), "w.epw:16"),
            (
                good.replacen("1986,1,1,12,0,", "1986,13,1,12,0,", 1),
                "w.epw:16",
            ),
            (
                good.replacen("1986,1,1,12,0,", "1986,1,1,25,0,", 1),
                "w.epw:16",
            ),
            (
                good.replacen("1986,1,1,12,0,", "1986,1,1,13,0,", 1),
                "w.epw:16",
            ),
            (
                good.replacen(
                    "1986,1,1,12,0,?9?9,-12.2,-16.1,73,99500,0,0,218,100,800,50,0,0,0,0,270",
                    "1986,1,1,12,0,?9",
                    1,
                ),
                "w.epw:16",
            ),
            (
                good.lines().take(4 + 8759).collect::<Vec<_>>().join("\n"),
                "8759 hourly",
            ),
            (
                good.lines().take(4 + 100).collect::<Vec<_>>().join("\n") + "\n1986,1,5",
                "w.epw:105",
            ),
            (good.replacen("LOCATION", "LOCATIO", 1), "w.epw:1"),
            (good.replacen("41.98", "141.98", 1), "w.epw:1"),
        ];
        for (text, want) in cases {
            let e = parse_epw(text.as_bytes(), Path::new("w.epw"))
                .unwrap_err()
                .to_string();
            assert!(e.contains(want), "{want}: {e}");
        }
    }

    #[test]
    fn wea_files_read_west_positive() {
        let text = "place Chicago\nlatitude 41.98\nlongitude 87.92\ntime_zone 90\nsite_elevation 201.0\nweather_data_file_units 1\n3 15 11.5 942 89\n3 15 12.5 900 95\n";
        let w = parse_wea(text.as_bytes(), Path::new("c.wea")).unwrap();
        assert_eq!(w.location.longitude, -87.92);
        assert_eq!(w.location.timezone, -6.0);
        assert_eq!(w.records.len(), 2);
        assert_eq!(w.records[0].stamp.hour, 12);
        assert_eq!(w.records[0].stamp.middle, 11.5);
        assert_eq!(w.record_at(3, 15, 12.25), Some(1));
        let bad = text.replace("3 15 12.5 900 95", "3 15 12.5 900");
        let e = parse_wea(bad.as_bytes(), Path::new("c.wea"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("c.wea:8"), "{e}");
        let bad = text.replace("weather_data_file_units 1", "weather_data_file_units 3");
        assert!(parse_wea(bad.as_bytes(), Path::new("c.wea")).is_err());
    }
}
