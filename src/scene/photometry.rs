//! Luminaire photometry: the candela distribution of an IES LM-63 file
//! (`ies`) or a EULUMDAT file (`ldt`), expanded to the whole sphere and
//! interpolated smoothly.
//!
//! Type C photometry only (the vertical angle gamma from the nadir, the
//! horizontal angle C about the luminaire's axis): both readers give a
//! [`Table`] of the planes the file stores and its [`Symmetry`];
//! [`Photometry::new`] expands the symmetry to a full circle of planes
//! (axial: one plane; quadrant: C, 180 - C, 180 + C, 360 - C; bilateral
//! about C 0-180: C, 360 - C; about C 90-270: C, 180 - C).
//!
//! Interpolation ([`Photometry::candela`]): a monotone piecewise cubic
//! (Fritsch & Carlson 1980, Brodlie's weighted harmonic slopes) along
//! gamma in each plane, then the same across the four nearest C planes,
//! periodic in C: C1, exact at the measured angles, and it neither
//! overshoots nor goes negative between them (a Catmull-Rom spline rings
//! on a downlight's cut-off). Outside the measured gamma range the file
//! sends nothing.
//!
//! Real files carry CRLF, Latin-1 bytes and numbers wrapped across lines
//! (or separated by commas): the readers decode bytes as Latin-1 and read
//! numbers as a token stream that remembers each token's line, so every
//! error names the file and the line.

mod ies;
mod ldt;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::base::error::{Error, Location, Result};

pub use ies::{parse_ies, Tilt};
pub use ldt::parse_ldt;

/// The most candela values a file may hold (a 1-degree grid over the whole
/// sphere has 65 341): bounds what a damaged count can allocate.
const MAX_VALUES: usize = 1_000_000;

/// Which horizontal planes the file stores, and so how they are mirrored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Symmetry {
    /// One plane: the same in every C plane (IES: one horizontal angle;
    /// EULUMDAT `Isym` 1).
    Axial,
    /// C 0-90 stored, mirrored about both the C 0-180 and C 90-270 planes
    /// (IES 0..90; `Isym` 4).
    Quadrant,
    /// C 0-180 stored, mirrored about the C 0-180 plane (IES 0..180;
    /// `Isym` 2).
    BilateralC0,
    /// C 90-270 stored, mirrored about the C 90-270 plane (IES 90..270;
    /// `Isym` 3).
    BilateralC90,
    /// The whole circle stored (IES 0..360; `Isym` 0).
    None,
}

/// What a reader found: the stored planes, absolute candela.
#[derive(Debug, Clone)]
pub struct Table {
    /// Vertical angles, degrees, ascending within [0, 180].
    pub gamma_deg: Vec<f64>,
    /// The stored planes: C in degrees, ascending, and candela per gamma.
    pub planes: Vec<(f64, Vec<f64>)>,
    pub symmetry: Symmetry,
}

/// A luminaire's whole candela distribution, ready to be looked up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Photometry {
    /// The file it was read from (for reports).
    pub source: PathBuf,
    pub symmetry: Symmetry,
    /// Vertical angles, degrees, ascending.
    gamma_deg: Vec<f64>,
    /// C angles of the expanded planes, degrees, ascending in [0, 360).
    c_deg: Vec<f64>,
    /// Candela, `candela[plane][gamma]`.
    candela: Vec<Vec<f64>>,
    /// The luminous flux the file states, lm, where it states one: the
    /// lamps' (relative photometry) or an `[_ABSOLUTELUMENS]` keyword
    /// (IES), the lamps' flux times the light output ratio (EULUMDAT).
    pub stated_lumens: Option<f64>,
    /// Luminous opening (width, length, height), metres, as the file
    /// gives it (negative: round). Not used for lighting: the luminaire
    /// is a point at its photometric centre.
    pub opening_m: [f64; 3],
}

impl Photometry {
    /// Expands `table`'s symmetry to the whole circle; refuses planes
    /// whose angles do not match the symmetry.
    pub fn new(
        table: Table,
        source: &Path,
        stated_lumens: Option<f64>,
        opening_m: [f64; 3],
    ) -> std::result::Result<Photometry, String> {
        let Table {
            gamma_deg,
            planes,
            symmetry,
        } = table;
        check_ascending("vertical", &gamma_deg, 0.0, 180.0)?;
        let cs: Vec<f64> = planes.iter().map(|p| p.0).collect();
        check_ascending("horizontal", &cs, 0.0, 360.0)?;
        let (first, last) = (cs[0], cs[cs.len() - 1]);
        let near = |a: f64, b: f64| (a - b).abs() < 1e-6;
        let want = match symmetry {
            Symmetry::Axial => cs.len() == 1,
            Symmetry::Quadrant => near(first, 0.0) && near(last, 90.0),
            Symmetry::BilateralC0 => near(first, 0.0) && near(last, 180.0),
            Symmetry::BilateralC90 => near(first, 90.0) && near(last, 270.0),
            Symmetry::None => near(first, 0.0) && last > 180.0,
        };
        if !want {
            return Err(format!(
                "horizontal angles {first}..{last} do not fit {symmetry:?} symmetry"
            ));
        }
        for (_, v) in &planes {
            if v.iter().any(|c| !c.is_finite() || *c < 0.0) {
                return Err("candela values must be finite and >= 0".into());
            }
        }
        let mut full: Vec<(f64, Vec<f64>)> = Vec::new();
        for (c, v) in planes {
            let images: Vec<f64> = match symmetry {
                Symmetry::Axial => vec![0.0],
                Symmetry::Quadrant => vec![c, 180.0 - c, 180.0 + c, 360.0 - c],
                Symmetry::BilateralC0 => vec![c, 360.0 - c],
                Symmetry::BilateralC90 => vec![c, 180.0 - c],
                Symmetry::None => vec![c],
            };
            for a in images {
                full.push((a.rem_euclid(360.0), v.clone()));
            }
        }
        full.sort_by(|a, b| a.0.total_cmp(&b.0));
        full.dedup_by(|b, a| (a.0 - b.0).abs() < 1e-6);
        let (c_deg, candela) = full.into_iter().unzip();
        Ok(Photometry {
            source: source.to_path_buf(),
            symmetry,
            gamma_deg,
            c_deg,
            candela,
            stated_lumens,
            opening_m,
        })
    }

    /// Reads an `.ies` or `.ldt` file (by extension, case-insensitive); a
    /// `TILT=<file>` is read beside it. The tilt (if any) is returned for
    /// the luminaire to apply at its installed angle.
    pub fn load(path: &Path) -> Result<(Photometry, Tilt)> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("ldt") => Ok((parse_ldt(&bytes, path)?, Tilt::None)),
            Some("ies") => {
                let (p, tilt) = parse_ies(&bytes, path)?;
                let tilt = match tilt {
                    Tilt::File(name) => {
                        let dir = path.parent().unwrap_or(Path::new("."));
                        let tp = dir.join(&name);
                        let b = std::fs::read(&tp).map_err(|e| Error::io(&tp, e))?;
                        ies::parse_tilt_file(&b, &tp)?
                    }
                    t => t,
                };
                Ok((p, tilt))
            }
            _ => Err(Error::invalid(
                Location::file(path),
                "a photometric file must be .ies (IES LM-63) or .ldt (EULUMDAT)",
            )),
        }
    }

    /// Candela towards vertical angle `gamma_deg` (0 = nadir) in the
    /// horizontal plane `c_deg` (any angle; taken modulo 360).
    pub fn candela(&self, gamma_deg: f64, c_deg: f64) -> f64 {
        let g = &self.gamma_deg;
        if !(g[0]..=g[g.len() - 1]).contains(&gamma_deg) {
            return 0.0;
        }
        let n = self.c_deg.len();
        if n == 1 {
            return along(g, &self.candela[0], Some(&self.candela[0]), gamma_deg);
        }
        let c = c_deg.rem_euclid(360.0);
        // The interval [c_j, c_j+1) holding c, periodic.
        let j = match self.c_deg.iter().rposition(|&a| a <= c) {
            Some(j) => j,
            None => n - 1,
        };
        let mut x = [0.0; 4];
        let mut y = [0.0; 4];
        for k in 0..4 {
            let idx = j as isize - 1 + k as isize;
            let wrapped = idx.rem_euclid(n as isize) as usize;
            let turns = idx.div_euclid(n as isize) as f64;
            x[k] = self.c_deg[wrapped] + 360.0 * turns;
            let across = self.opposite(wrapped).map(|o| &self.candela[o][..]);
            y[k] = along(g, &self.candela[wrapped], across, gamma_deg);
        }
        // c below the first plane lies in the last interval, a turn back.
        let c = if c < x[1] { c + 360.0 } else { c };
        hermite(x, y, true, true, c).max(0.0)
    }

    /// The plane at C + 180, which continues plane `w` across the nadir
    /// and the zenith, where there is one.
    fn opposite(&self, w: usize) -> Option<usize> {
        let c = (self.c_deg[w] + 180.0).rem_euclid(360.0);
        self.c_deg.iter().position(|&a| (a - c).abs() < 1e-6)
    }

    /// The luminous flux, lm: the interpolated candela integrated over the
    /// sphere (midpoint rule, 0.25 degree in gamma, 0.5 degree in C).
    pub fn lumens(&self) -> f64 {
        let (ng, nc) = (720, if self.c_deg.len() == 1 { 1 } else { 720 });
        let (dg, dc) = (
            std::f64::consts::PI / ng as f64,
            std::f64::consts::TAU / nc as f64,
        );
        let mut sum = 0.0;
        for i in 0..ng {
            let g = (i as f64 + 0.5) * dg;
            let mut ring = 0.0;
            for k in 0..nc {
                let c = (k as f64 + 0.5) * dc;
                ring += self.candela(g.to_degrees(), c.to_degrees());
            }
            sum += ring * g.sin();
        }
        sum * dg * dc
    }

    /// The largest candela value of the table.
    pub fn peak_candela(&self) -> f64 {
        self.candela.iter().flatten().fold(0.0f64, |a, &b| a.max(b))
    }

    /// Every value scaled by `k` (a lamp-lumens rescaling).
    pub fn scaled(mut self, k: f64) -> Photometry {
        for p in &mut self.candela {
            for v in p {
                *v *= k;
            }
        }
        self.stated_lumens = self.stated_lumens.map(|l| l * k);
        self
    }
}

/// Interpolates one plane along gamma (within its range). A table that
/// reaches the nadir (or the zenith) continues across it into the
/// opposite plane `across` (C + 180), at -gamma (or 360 - gamma), so the
/// slope there is the distribution's own, not a one-sided secant.
fn along(g: &[f64], v: &[f64], across: Option<&[f64]>, gamma: f64) -> f64 {
    let n = g.len();
    if n == 1 {
        return v[0];
    }
    let i = g[..n - 1].iter().rposition(|&a| a <= gamma).unwrap_or(0);
    let mut x = [0.0; 4];
    let mut y = [0.0; 4];
    let (mut has_prev, mut has_next) = (i > 0, i + 2 < n);
    for k in 0..4 {
        let idx = (i as isize + k as isize - 1).clamp(0, n as isize - 1) as usize;
        (x[k], y[k]) = (g[idx], v[idx]);
    }
    if let Some(o) = across {
        if i == 0 && g[0] == 0.0 {
            (x[0], y[0], has_prev) = (-g[1], o[1], true);
        }
        if i + 2 >= n && g[n - 1] == 180.0 {
            (x[3], y[3], has_next) = (360.0 - g[n - 2], o[n - 2], true);
        }
    }
    hermite(x, y, has_prev, has_next, gamma).max(0.0)
}

/// The monotone cubic Hermite on `[x1, x2]` through `(x1, y1)`, `(x2, y2)`:
/// slopes at the inner points by Fritsch-Carlson with Brodlie's weights
/// (zero at a local extremum, so no overshoot), the secant at an end
/// (`has_prev`/`has_next` false: `x0`/`x3` are not data).
fn hermite(x: [f64; 4], y: [f64; 4], has_prev: bool, has_next: bool, t: f64) -> f64 {
    let h = x[2] - x[1];
    if h <= 0.0 {
        return y[1];
    }
    let s1 = (y[2] - y[1]) / h;
    let slope = |ha: f64, sa: f64, hb: f64, sb: f64| -> f64 {
        if sa * sb <= 0.0 {
            0.0
        } else {
            let w1 = 2.0 * hb + ha;
            let w2 = hb + 2.0 * ha;
            (w1 + w2) / (w1 / sa + w2 / sb)
        }
    };
    let m1 = if has_prev && x[1] > x[0] {
        slope(x[1] - x[0], (y[1] - y[0]) / (x[1] - x[0]), h, s1)
    } else {
        s1
    };
    let m2 = if has_next && x[3] > x[2] {
        slope(h, s1, x[3] - x[2], (y[3] - y[2]) / (x[3] - x[2]))
    } else {
        s1
    };
    let u = ((t - x[1]) / h).clamp(0.0, 1.0);
    let (u2, u3) = (u * u, u * u * u);
    let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
    let h10 = u3 - 2.0 * u2 + u;
    let h01 = -2.0 * u3 + 3.0 * u2;
    let h11 = u3 - u2;
    h00 * y[1] + h10 * h * m1 + h01 * y[2] + h11 * h * m2
}

fn check_ascending(what: &str, a: &[f64], lo: f64, hi: f64) -> std::result::Result<(), String> {
    if a.is_empty() {
        return Err(format!("no {what} angles"));
    }
    if a.iter().any(|v| !v.is_finite() || *v < lo || *v > hi) {
        return Err(format!("{what} angles must lie in {lo}..{hi} degrees"));
    }
    if a.windows(2).any(|w| w[1] <= w[0]) {
        return Err(format!("{what} angles must be strictly ascending"));
    }
    Ok(())
}

/// A number in a photometric file and the line it stands on.
#[derive(Debug, Clone, Copy)]
struct Token<'a> {
    text: &'a str,
    line: usize,
}

/// The numbers of a file's body, read one at a time, each error naming
/// the file and the line (or the last line, at the end of the file).
struct Tokens<'a> {
    path: &'a Path,
    tokens: Vec<Token<'a>>,
    next: usize,
    last_line: usize,
}

impl<'a> Tokens<'a> {
    /// Splits `lines` (numbered from `first_line`) at whitespace and commas.
    fn new(path: &'a Path, lines: impl Iterator<Item = (usize, &'a str)>) -> Tokens<'a> {
        let mut tokens = Vec::new();
        let mut last_line = 1;
        for (line, text) in lines {
            last_line = line;
            for t in text.split(|c: char| c.is_whitespace() || c == ',') {
                if !t.is_empty() {
                    tokens.push(Token { text: t, line });
                }
            }
        }
        Tokens {
            path,
            tokens,
            next: 0,
            last_line,
        }
    }

    fn at(&self, line: usize) -> Location {
        Location::line(self.path, line)
    }

    /// The next number, finite; `what` names it in the error.
    fn number(&mut self, what: &str) -> Result<f64> {
        let Some(t) = self.tokens.get(self.next).copied() else {
            return Err(Error::parse(
                self.at(self.last_line),
                format!("the file ends before {what} (truncated?)"),
            ));
        };
        self.next += 1;
        match t.text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(Error::parse(
                self.at(t.line),
                format!("{what}: `{}` is not a finite number", t.text),
            )),
        }
    }

    /// The next number as a count in `lo..=hi`.
    fn count(&mut self, what: &str, lo: usize, hi: usize) -> Result<usize> {
        let line = self.line();
        let v = self.number(what)?;
        if v.fract() != 0.0 || v < lo as f64 || v > hi as f64 {
            return Err(Error::parse(
                self.at(line),
                format!("{what} must be a whole number in {lo}..={hi}, not {v}"),
            ));
        }
        Ok(v as usize)
    }

    /// `n` numbers.
    fn numbers(&mut self, n: usize, what: &str) -> Result<Vec<f64>> {
        (0..n).map(|_| self.number(what)).collect()
    }

    /// The line of the next token (or the last line).
    fn line(&self) -> usize {
        self.tokens
            .get(self.next)
            .map_or(self.last_line, |t| t.line)
    }
}

/// Bytes as Latin-1 text (every byte is a character, so no file is
/// refused for its encoding), split into lines without their CR.
fn latin1_lines(bytes: &[u8]) -> Vec<String> {
    let text: String = bytes.iter().map(|&b| b as char).collect();
    text.split('\n')
        .map(|l| l.strip_suffix('\r').unwrap_or(l).to_string())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(symmetry: Symmetry, cs: &[f64], f: impl Fn(f64, f64) -> f64) -> Photometry {
        let gamma_deg: Vec<f64> = (0..=36).map(|i| i as f64 * 5.0).collect();
        let planes = cs
            .iter()
            .map(|&c| (c, gamma_deg.iter().map(|&g| f(g, c)).collect()))
            .collect();
        let t = Table {
            gamma_deg,
            planes,
            symmetry,
        };
        Photometry::new(t, Path::new("t.ies"), None, [0.0; 3]).unwrap()
    }

    /// At the measured angles the interpolant is the table; between them
    /// a smooth distribution (cos^2 gamma, 5-degree steps) is met to 0.1 %
    /// of its peak.
    #[test]
    fn interpolation_is_exact_at_nodes_and_close_between() {
        let f = |g: f64, _c: f64| 100.0 * g.to_radians().cos().powi(2) + 10.0;
        let p = table(Symmetry::Axial, &[0.0], f);
        for g in [0.0, 5.0, 45.0, 180.0] {
            assert!((p.candela(g, 33.0) - f(g, 0.0)).abs() < 1e-9);
        }
        for i in 0..1800 {
            let g = i as f64 * 0.1;
            // Against the peak (110 cd): 0.03 % measured.
            let e = (p.candela(g, 0.0) - f(g, 0.0)).abs() / 110.0;
            assert!(e < 1e-3, "gamma {g}: {e}");
        }
    }

    /// The interpolant does not overshoot a sharp cut-off: between two
    /// measured values it stays within them.
    #[test]
    fn no_overshoot_at_a_cut_off() {
        let f = |g: f64, _c: f64| if g <= 30.0 { 1000.0 } else { 0.0 };
        let p = table(Symmetry::Axial, &[0.0], f);
        for i in 0..1800 {
            let v = p.candela(i as f64 * 0.1, 0.0);
            assert!((0.0..=1000.0 + 1e-9).contains(&v), "{v}");
        }
    }

    type Pattern<'a> = &'a dyn Fn(f64, f64) -> f64;

    /// Each symmetry's stored planes give the whole circle: a distribution
    /// with that symmetry (cos C and |sin C| patterns) is met everywhere.
    #[test]
    fn symmetries_expand_to_the_circle() {
        let quad = |g: f64, c: f64| 50.0 + 40.0 * (2.0 * c.to_radians()).cos() * (g / 180.0);
        let bil0 = |g: f64, c: f64| 50.0 + 40.0 * c.to_radians().cos() * (g / 180.0);
        let bil90 = |g: f64, c: f64| 50.0 + 40.0 * c.to_radians().sin() * (g / 180.0);
        let step = |a: f64, b: f64| -> Vec<f64> {
            (0..)
                .map(|i| a + 15.0 * i as f64)
                .take_while(|&c| c <= b)
                .collect()
        };
        let cases: [(Symmetry, Vec<f64>, Pattern); 4] = [
            (Symmetry::Quadrant, step(0.0, 90.0), &quad),
            (Symmetry::BilateralC0, step(0.0, 180.0), &bil0),
            (Symmetry::BilateralC90, step(90.0, 270.0), &bil90),
            (Symmetry::None, step(0.0, 345.0), &bil90),
        ];
        for (sym, cs, f) in cases {
            let p = table(sym, &cs, f);
            for c in (0..24).map(|k| k as f64 * 15.0) {
                for g in [10.0, 90.0, 170.0] {
                    let v = p.candela(g, c);
                    assert!((v - f(g, c)).abs() < 1e-6, "{sym:?} C {c} g {g}: {v}");
                }
            }
        }
    }

    /// An isotropic table integrates to 4 pi I.
    #[test]
    fn isotropic_lumens() {
        let p = table(Symmetry::Axial, &[0.0], |_, _| 100.0);
        let want = 400.0 * std::f64::consts::PI;
        assert!((p.lumens() - want).abs() / want < 1e-5, "{}", p.lumens());
    }

    #[test]
    fn mismatched_symmetry_is_refused() {
        let t = Table {
            gamma_deg: vec![0.0, 90.0],
            planes: vec![(0.0, vec![1.0, 1.0]), (45.0, vec![1.0, 1.0])],
            symmetry: Symmetry::Quadrant,
        };
        let e = Photometry::new(t, Path::new("t.ies"), None, [0.0; 3]).unwrap_err();
        assert!(e.contains("Quadrant"), "{e}");
    }
}
