//! IES LM-63 photometric files: LM-63-1986 (no version line), -1991
//! (`IESNA91`), -1995, -2002 (`IESNA:LM-63-...`) and -2019
//! (`IES:LM-63-2019`).
//!
//! Layout (ANSI/IES LM-63-19, section 5): a version line, `[KEYWORD]`
//! lines, `TILT=NONE | INCLUDE | <file>`, the tilt data when included
//! (lamp-to-luminaire geometry, the number of angles, the angles, the
//! multiplying factors), then the numbers: lamps, lumens per lamp (`-1`:
//! absolute photometry), candela multiplier, vertical and horizontal
//! angle counts, photometric type (1 C, 2 B, 3 A), units (1 feet, 2
//! metres), width, length, height of the luminous opening; ballast
//! factor, a field that was the ballast-lamp photometric factor in 1986
//! and 1991 (applied then; "future use" or the file generation type
//! later, ignored), input watts; the angles; the candela values plane by
//! plane.
//!
//! The values become absolute candela: `candela x multiplier x ballast
//! factor` (x the ballast-lamp factor in 1986/1991), for absolute and
//! relative photometry alike (relative files give the candela of their
//! rated lamps; a luminaire may rescale them to other lamps).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{latin1_lines, Photometry, Symmetry, Table, Tokens, MAX_VALUES};
use crate::base::error::{Error, Location, Result};

/// The TILT block: how the lamps' output changes with the luminaire's
/// tilt from its photometric position (the nadir straight down).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Tilt {
    /// `TILT=NONE`.
    None,
    /// `TILT=INCLUDE` or a tilt file, read: angles in degrees and factors.
    Table {
        angles_deg: Vec<f64>,
        factors: Vec<f64>,
    },
    /// `TILT=<file>` not yet read (the name as given).
    File(PathBuf),
}

impl Tilt {
    /// The factor at the installed tilt (degrees), linear between the
    /// table's angles; `Err` outside them.
    pub fn factor(&self, tilt_deg: f64) -> std::result::Result<f64, String> {
        match self {
            Tilt::None => Ok(1.0),
            Tilt::File(p) => Err(format!("the tilt file {} was not read", p.display())),
            Tilt::Table {
                angles_deg: a,
                factors: f,
            } => {
                let (lo, hi) = (a[0], a[a.len() - 1]);
                if !(lo - 1e-6..=hi + 1e-6).contains(&tilt_deg) {
                    return Err(format!(
                        "the installed tilt {tilt_deg:.1} degrees lies outside the file's TILT table ({lo}..{hi} degrees)"
                    ));
                }
                let t = tilt_deg.clamp(lo, hi);
                let i = a[..a.len() - 1].iter().rposition(|&x| x <= t).unwrap_or(0);
                if a.len() == 1 {
                    return Ok(f[0]);
                }
                let u = (t - a[i]) / (a[i + 1] - a[i]);
                Ok(f[i] + u * (f[i + 1] - f[i]))
            }
        }
    }
}

/// The LM-63 version a file declares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Version {
    Y1986,
    Y1991,
    Later,
}

/// Parses an IES LM-63 file's bytes; errors name `path` and the line.
pub fn parse_ies(bytes: &[u8], path: &Path) -> Result<(Photometry, Tilt)> {
    let lines = latin1_lines(bytes);
    let first = lines.first().map(|l| l.trim()).unwrap_or("");
    let version = if first.starts_with("IESNA91") {
        Version::Y1991
    } else if first.starts_with("IESNA:LM-63") || first.starts_with("IES:LM-63") {
        Version::Later
    } else {
        Version::Y1986
    };
    let Some(tilt_at) = lines
        .iter()
        .position(|l| l.trim_start().to_ascii_uppercase().starts_with("TILT"))
    else {
        return Err(Error::parse(
            Location::file(path),
            "no TILT= line: not an IES LM-63 file, or truncated",
        ));
    };
    let mut absolute_lumens = None;
    for l in &lines[..tilt_at] {
        if let Some(rest) = l.trim().strip_prefix("[_ABSOLUTELUMENS]") {
            absolute_lumens = rest.trim().parse::<f64>().ok().filter(|v| v.is_finite());
        }
    }
    let tilt_line = lines[tilt_at].trim();
    let value = tilt_line
        .split_once('=')
        .map(|(_, v)| v.trim())
        .unwrap_or("");
    let body = lines
        .iter()
        .enumerate()
        .skip(tilt_at + 1)
        .map(|(i, l)| (i + 1, l.as_str()));
    let mut tok = Tokens::new(path, body);
    let tilt = match value.to_ascii_uppercase().as_str() {
        "NONE" => Tilt::None,
        "INCLUDE" => read_tilt(&mut tok)?,
        "" => {
            return Err(Error::parse(
                Location::line(path, tilt_at + 1),
                "TILT= names nothing (expected NONE, INCLUDE or a file)",
            ))
        }
        _ => Tilt::File(PathBuf::from(value)),
    };
    let n_lamps = tok.number("the number of lamps")?;
    let lumens_per_lamp = tok.number("the lumens per lamp")?;
    let multiplier = tok.number("the candela multiplier")?;
    let n_vertical = tok.count("the number of vertical angles", 1, MAX_VALUES)?;
    let n_horizontal = tok.count("the number of horizontal angles", 1, MAX_VALUES)?;
    let type_line = tok.line();
    let kind = tok.count("the photometric type", 1, 3)?;
    if kind != 1 {
        let name = if kind == 2 { "Type B" } else { "Type A" };
        return Err(Error::invalid(
            Location::line(path, type_line),
            format!("{name} photometry is not supported (only Type C, photometric type 1)"),
        ));
    }
    let units = tok.count("the units type (1 feet, 2 metres)", 1, 2)?;
    let to_m = if units == 1 { 0.3048 } else { 1.0 };
    let dims = tok.numbers(3, "the luminous opening's width, length and height")?;
    let ballast_line = tok.line();
    let ballast = tok.number("the ballast factor")?;
    let lamp_factor = tok.number("the ballast-lamp photometric factor")?;
    let _watts = tok.number("the input watts")?;
    if n_vertical.saturating_mul(n_horizontal) > MAX_VALUES {
        return Err(Error::invalid(
            Location::line(path, type_line),
            format!(
                "{n_vertical} x {n_horizontal} candela values is more than a luminaire file holds"
            ),
        ));
    }
    let scale = multiplier
        * ballast
        * match version {
            Version::Y1986 | Version::Y1991 => lamp_factor,
            Version::Later => 1.0,
        };
    if scale.is_nan() || scale <= 0.0 {
        return Err(Error::invalid(
            Location::line(path, ballast_line),
            format!("the candela multiplier x ballast factor must be > 0, not {scale}"),
        ));
    }
    let gamma_deg = tok.numbers(n_vertical, "a vertical angle")?;
    let cs = tok.numbers(n_horizontal, "a horizontal angle")?;
    let mut planes = Vec::with_capacity(n_horizontal);
    for c in cs.iter() {
        let v = tok.numbers(n_vertical, "a candela value")?;
        planes.push((*c, v.into_iter().map(|x| x * scale).collect()));
    }
    let symmetry = match (cs.len(), cs[0], cs[cs.len() - 1]) {
        (1, _, _) => Symmetry::Axial,
        (_, a, b) if a == 0.0 && b == 90.0 => Symmetry::Quadrant,
        (_, a, b) if a == 0.0 && b == 180.0 => Symmetry::BilateralC0,
        (_, a, b) if a == 90.0 && b == 270.0 => Symmetry::BilateralC90,
        (_, a, b) if a == 0.0 && b > 180.0 && b <= 360.0 => Symmetry::None,
        (_, a, b) => {
            return Err(Error::invalid(
                Location::line(path, tilt_at + 1),
                format!(
                    "horizontal angles {a}..{b}: Type C files run 0 (axial), 0-90, 0-180, 90-270 or 0-360"
                ),
            ))
        }
    };
    // A full circle closed at 360 repeats the plane at 0.
    if symmetry == Symmetry::None && cs[cs.len() - 1] == 360.0 {
        planes.pop();
    }
    let stated = if lumens_per_lamp > 0.0 {
        Some(lumens_per_lamp * n_lamps.abs() * ballast)
    } else {
        absolute_lumens.map(|l| l * multiplier * ballast)
    };
    let table = Table {
        gamma_deg,
        planes,
        symmetry,
    };
    let opening_m = [dims[0] * to_m, dims[1] * to_m, dims[2] * to_m];
    let p = Photometry::new(table, path, stated, opening_m)
        .map_err(|m| Error::invalid(Location::line(path, tilt_at + 1), m))?;
    Ok((p, tilt))
}

/// The tilt data after `TILT=INCLUDE` (or in a tilt file).
fn read_tilt(tok: &mut Tokens) -> Result<Tilt> {
    let line = tok.line();
    let _geometry = tok.count("the lamp-to-luminaire geometry (1, 2 or 3)", 1, 3)?;
    let n = tok.count("the number of tilt angles", 1, 3600)?;
    let angles_deg = tok.numbers(n, "a tilt angle")?;
    let factors = tok.numbers(n, "a tilt multiplying factor")?;
    let bad = |m: &str| Err(Error::invalid(tok.at(line), m.to_string()));
    if angles_deg.windows(2).any(|w| w[1] <= w[0])
        || angles_deg.iter().any(|a| !(0.0..=180.0).contains(a))
    {
        return bad("tilt angles must ascend within 0..180 degrees");
    }
    if factors.iter().any(|f| *f < 0.0) {
        return bad("tilt factors must be >= 0");
    }
    Ok(Tilt::Table {
        angles_deg,
        factors,
    })
}

/// A tilt file named by `TILT=<file>`: the same block on its own.
pub(super) fn parse_tilt_file(bytes: &[u8], path: &Path) -> Result<Tilt> {
    let lines = latin1_lines(bytes);
    let body = lines.iter().enumerate().map(|(i, l)| (i + 1, l.as_str()));
    read_tilt(&mut Tokens::new(path, body))
}

#[cfg(test)]
mod tests {
    use super::*;

    const AXIAL: &str = "IESNA:LM-63-2002\r\n[TEST]x\r\n[_ABSOLUTELUMENS]100\r\nTILT=NONE\r\n1 -1 2 3 1 1 2 0.1 0.1 0\r\n0.5 1 10\r\n0 45, 90\r\n0\r\n10 20\r\n 30\r\n";

    #[test]
    fn reads_multiplier_ballast_crlf_and_wrapped_numbers() {
        let (p, tilt) = parse_ies(AXIAL.as_bytes(), Path::new("a.ies")).unwrap();
        assert_eq!(tilt, Tilt::None);
        assert_eq!(p.symmetry, Symmetry::Axial);
        // x 2 (multiplier) x 0.5 (ballast).
        assert!((p.candela(45.0, 123.0) - 20.0).abs() < 1e-12);
        assert!((p.candela(90.0, 0.0) - 30.0).abs() < 1e-12);
        assert_eq!(p.candela(91.0, 0.0), 0.0);
        assert_eq!(p.stated_lumens, Some(100.0));
    }

    #[test]
    fn tilt_include_is_read_and_interpolated() {
        let t = AXIAL.replace(
            "TILT=NONE",
            "TILT=INCLUDE\r\n1\r\n3\r\n0 45 90\r\n1 0.9\r\n0.5",
        );
        let (_, tilt) = parse_ies(t.as_bytes(), Path::new("a.ies")).unwrap();
        assert!((tilt.factor(22.5).unwrap() - 0.95).abs() < 1e-12);
        assert!(tilt.factor(100.0).unwrap_err().contains("outside"));
    }

    #[test]
    fn bad_files_name_file_and_line() {
        let cases = [
            (AXIAL.replace("1 1 2 0.1", "1 3 2 0.1"), "a.ies:5", "Type A"),
            (AXIAL.replace("1 1 2 0.1", "1 2 2 0.1"), "a.ies:5", "Type B"),
            (AXIAL[..AXIAL.len() - 6].to_string(), "a.ies:9", "truncated"),
            (AXIAL.replace("0 45, 90", "0 4x5, 90"), "a.ies:7", "4x5"),
            (AXIAL.replace("TILT=NONE", "TILT="), "a.ies:4", "TILT"),
            (AXIAL.replace("TILT=NONE\r\n", ""), "a.ies", "TILT"),
            (AXIAL.replace("0 45, 90", "0 90, 45"), "a.ies", "ascending"),
            (AXIAL.replace("1 -1 2 3", "1 -1 2 3.5"), "a.ies:5", "whole"),
        ];
        for (text, at, why) in cases {
            let e = parse_ies(text.as_bytes(), Path::new("a.ies"))
                .unwrap_err()
                .to_string();
            assert!(e.contains(at) && e.contains(why), "{at} {why}: {e}");
        }
    }

    /// 1986 and 1991 files apply their ballast-lamp factor; later ones
    /// do not (the field is "future use").
    #[test]
    fn old_versions_apply_the_ballast_lamp_factor() {
        let later = AXIAL.replace("0.5 1 10", "1 0.5 10");
        let (p, _) = parse_ies(later.as_bytes(), Path::new("a.ies")).unwrap();
        assert!((p.candela(0.0, 0.0) - 20.0).abs() < 1e-12);
        let old = later.replace("IESNA:LM-63-2002", "IESNA91");
        let (p, _) = parse_ies(old.as_bytes(), Path::new("a.ies")).unwrap();
        assert!((p.candela(0.0, 0.0) - 10.0).abs() < 1e-12);
        let y1986 = later.replace("IESNA:LM-63-2002\r\n", "");
        let (p, _) = parse_ies(y1986.as_bytes(), Path::new("a.ies")).unwrap();
        assert!((p.candela(0.0, 0.0) - 10.0).abs() < 1e-12);
    }
}
