//! EULUMDAT (`.ldt`) photometric files (Stockmar 1990; the layout DIALux
//! and Relux write).
//!
//! Fixed lines: 1 company, 2 type `Ityp`, 3 symmetry `Isym` (0 none, 1
//! about the vertical axis, 2 about the C 0-180 plane, 3 about the C
//! 90-270 plane, 4 about both), 4 the number of C planes `Mc` in 0..360,
//! 5 their spacing, 6 the number of gamma angles `Ng`, 7 their spacing,
//! 8-12 text, 13-21 dimensions in mm (luminaire, luminous area, its
//! heights at C 0/90/180/270), 22 downward flux fraction, 23 light output
//! ratio (%), 24 the intensities' conversion factor, 25 the tilt during
//! measurement, 26 the number of lamp sets `n`, then per set (26a-f)
//! lamps, type, total flux (lm), colour, colour rendering, watts; 27 ten
//! direct ratios; then the `Mc` C angles, the `Ng` gamma angles and the
//! intensities in cd per 1000 lm of lamp flux for the stored planes:
//! `Isym` 0 all `Mc`, 1 one, 2 C 0..180 (`Mc/2 + 1`), 3 C 90..270
//! (`Mc/2 + 1`), 4 C 0..90 (`Mc/4 + 1`).
//!
//! Absolute candela = value x (the lamp sets' total flux / 1000) x the
//! conversion factor. Decimal commas (`0,5`) are read as points. The
//! angles and intensities are read as a token stream, so values packed
//! several to a line are read too.

use std::path::Path;

use super::{latin1_lines, Photometry, Symmetry, Table, Tokens, MAX_VALUES};
use crate::base::error::{Error, Location, Result};

/// Parses a EULUMDAT file's bytes; errors name `path` and the line.
pub fn parse_ldt(bytes: &[u8], path: &Path) -> Result<Photometry> {
    let lines: Vec<String> = latin1_lines(bytes)
        .into_iter()
        .map(|l| l.trim().replace(',', "."))
        .collect();
    // Fixed line `n` (1-based) as a number.
    let num = |n: usize, what: &str| -> Result<f64> {
        let Some(l) = lines.get(n - 1) else {
            return Err(Error::parse(
                Location::line(path, lines.len().max(1)),
                format!("the file ends before line {n}, {what} (truncated?)"),
            ));
        };
        match l.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(Error::parse(
                Location::line(path, n),
                format!("{what}: `{l}` is not a finite number"),
            )),
        }
    };
    let count = |n: usize, what: &str, hi: usize| -> Result<usize> {
        let v = num(n, what)?;
        if v.fract() != 0.0 || v < 0.0 || v > hi as f64 {
            return Err(Error::parse(
                Location::line(path, n),
                format!("{what} must be a whole number in 0..={hi}, not {v}"),
            ));
        }
        Ok(v as usize)
    };
    let isym = count(3, "the symmetry indicator Isym", 4)?;
    let mc = count(4, "the number of C planes Mc", MAX_VALUES)?;
    let ng = count(6, "the number of gamma angles Ng", MAX_VALUES)?;
    if mc == 0 || ng == 0 || mc.saturating_mul(ng) > MAX_VALUES {
        return Err(Error::invalid(
            Location::line(path, 4),
            format!("{mc} C planes x {ng} gamma angles is not a luminaire file"),
        ));
    }
    let lor = num(23, "the light output ratio LORL (%)")?;
    let conversion = num(24, "the conversion factor of the intensities")?;
    let n_sets = count(26, "the number of lamp sets", 20)?;
    let mut flux = 0.0;
    for k in 0..n_sets {
        // 26c of set k: after 26a and 26b of every set.
        flux += num(27 + n_sets * 2 + k, "a lamp set's total luminous flux (lm)")?;
    }
    if !(flux > 0.0 && conversion > 0.0) {
        return Err(Error::invalid(
            Location::line(path, 26),
            format!(
                "the lamps' flux ({flux} lm) and the conversion factor ({conversion}) must be > 0"
            ),
        ));
    }
    // Past 26a-f and the ten direct ratios (27).
    let start = 27 + 6 * n_sets + 10;
    let body = lines
        .iter()
        .enumerate()
        .skip(start - 1)
        .map(|(i, l)| (i + 1, l.as_str()));
    let mut tok = Tokens::new(path, body);
    let cs = tok.numbers(mc, "a C angle")?;
    let gamma_deg = tok.numbers(ng, "a gamma angle")?;
    let (symmetry, first, n_planes) = match isym {
        0 => (Symmetry::None, 0, mc),
        1 => (Symmetry::Axial, 0, 1),
        2 => (Symmetry::BilateralC0, 0, mc / 2 + 1),
        3 => (
            Symmetry::BilateralC90,
            cs.iter().position(|&c| c >= 90.0).unwrap_or(mc),
            mc / 2 + 1,
        ),
        _ => (Symmetry::Quadrant, 0, mc / 4 + 1),
    };
    if first + n_planes > mc {
        return Err(Error::invalid(
            Location::line(path, 3),
            format!(
                "Isym {isym} needs {n_planes} stored planes from C = 90 among the {mc} C angles"
            ),
        ));
    }
    let scale = flux / 1000.0 * conversion;
    let mut planes = Vec::with_capacity(n_planes);
    for &c in &cs[first..first + n_planes] {
        let v = tok.numbers(ng, "a luminous intensity (cd/klm)")?;
        let c = if isym == 1 { 0.0 } else { c };
        planes.push((c, v.into_iter().map(|x| x * scale).collect()));
    }
    let table = Table {
        gamma_deg,
        planes,
        symmetry,
    };
    let dims = [
        num(14, "the width")?,
        num(13, "the length")?,
        num(15, "the height")?,
    ];
    let opening_m = dims.map(|d| d / 1000.0);
    Photometry::new(table, path, Some(flux * lor / 100.0), opening_m)
        .map_err(|m| Error::invalid(Location::line(path, start), m))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A EULUMDAT file of `isym` with C planes every `dc` degrees, gamma
    /// every 45 degrees, intensities `f(c, gamma)` cd/klm, 2000 lm of lamps.
    pub(crate) fn ldt(isym: u32, dc: f64, f: impl Fn(f64, f64) -> f64) -> String {
        let mc = (360.0 / dc) as usize;
        let cs: Vec<f64> = (0..mc).map(|i| i as f64 * dc).collect();
        let gs = [0.0, 45.0, 90.0, 135.0, 180.0];
        let stored: Vec<f64> = match isym {
            0 => cs.clone(),
            1 => vec![0.0],
            2 => cs[..mc / 2 + 1].to_vec(),
            3 => cs[mc / 4..mc / 4 + mc / 2 + 1].to_vec(),
            _ => cs[..mc / 4 + 1].to_vec(),
        };
        let mut l: Vec<String> = vec!["ACME".into(), "1".into(), isym.to_string()];
        l.extend([mc.to_string(), dc.to_string(), "5".into(), "45".into()]);
        l.extend(["r", "lum", "n", "f", "d"].map(String::from));
        l.extend(
            [
                "600", "600", "50", "580", "580", "0", "0", "0", "0", "100", "80", "1", "0",
            ]
            .map(String::from),
        );
        l.extend(["1", "2", "LED", "2000", "3000K", "80", "20"].map(String::from));
        l.extend((0..10).map(|_| "0,5".to_string()));
        l.extend(cs.iter().map(|c| c.to_string()));
        l.extend(gs.iter().map(|g| g.to_string()));
        for c in stored {
            l.extend(gs.iter().map(|&g| f(c, g).to_string()));
        }
        l.join("\r\n") + "\r\n"
    }

    type Pattern<'a> = &'a dyn Fn(f64, f64) -> f64;

    #[test]
    fn every_symmetry_reads_and_scales_to_the_lamp_flux() {
        let f = |c: f64, g: f64| 100.0 + 50.0 * (c.to_radians().cos() + 1.0) * (1.0 + g / 180.0);
        // Isym 3's pattern must be symmetric about the C 90-270 plane.
        let f3 = |c: f64, g: f64| 100.0 + 50.0 * (c.to_radians().sin() + 1.0) * (1.0 + g / 180.0);
        let fq = |c: f64, g: f64| {
            100.0 + 50.0 * ((2.0 * c).to_radians().cos() + 1.0) * (1.0 + g / 180.0)
        };
        let fa = |_c: f64, g: f64| 100.0 + g;
        let cases: [(u32, Pattern); 5] = [(0, &f), (1, &fa), (2, &f), (3, &f3), (4, &fq)];
        for (isym, f) in cases {
            let text = ldt(isym, 30.0, f);
            let p = parse_ldt(text.as_bytes(), Path::new("l.ldt")).unwrap();
            for c in [0.0, 30.0, 90.0, 150.0, 210.0, 300.0] {
                let g = 45.0;
                let want = f(c, g) * 2.0;
                let v = p.candela(g, c);
                assert!((v - want).abs() < 1e-9, "Isym {isym} C {c}: {v} vs {want}");
            }
            assert_eq!(p.stated_lumens, Some(1600.0));
        }
    }

    #[test]
    fn bad_files_name_file_and_line() {
        let good = ldt(1, 30.0, |_, _| 10.0);
        let lines: Vec<&str> = good.split("\r\n").collect();
        let truncated = lines[..lines.len() - 3].join("\r\n");
        let e = parse_ldt(truncated.as_bytes(), Path::new("l.ldt"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("l.ldt:") && e.contains("truncated"), "{e}");
        let bad = good.replacen("\r\n1\r\n1\r\n", "\r\n1\r\nx\r\n", 1);
        let e = parse_ldt(bad.as_bytes(), Path::new("l.ldt"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("l.ldt:3") && e.contains("`x`"), "{e}");
    }
}
