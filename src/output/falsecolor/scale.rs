//! The value -> ramp position map: linear from 0 to MAX, or logarithmic
//! over a number of decades below MAX (Radiance `falsecolor -s MAX -log
//! DECADES`, whose defaults these follow in spirit).

use crate::base::error::{Error, Result};

/// A false-colour scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    max: f64,
    decades: Option<f64>,
}

impl Scale {
    /// `max` positive and finite; `decades`, when given, positive and
    /// finite (at most 20: beyond that no display tells the ends apart).
    pub fn new(max: f64, decades: Option<f64>) -> Result<Scale> {
        if !(max.is_finite() && max > 0.0) {
            return Err(Error::setting(
                "--scale",
                max,
                "the scale's top must be a positive number",
            ));
        }
        if let Some(d) = decades {
            if !(d.is_finite() && d > 0.0 && d <= 20.0) {
                return Err(Error::setting(
                    "--log",
                    d,
                    "the decades must be a number in (0, 20]",
                ));
            }
        }
        Ok(Scale { max, decades })
    }

    /// The scale whose top is the round number (1, 2 or 5 x 10^k) at or
    /// above the values' 99th percentile: one hot pixel (a light source
    /// seen directly) does not squash the rest into the bottom colour.
    pub fn auto(values: &[f64], decades: Option<f64>) -> Result<Scale> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        let p99 = if v.is_empty() {
            0.0
        } else {
            v[((v.len() - 1) as f64 * 0.99).round() as usize]
        };
        Scale::new(round_up(p99), decades)
    }

    pub fn max(&self) -> f64 {
        self.max
    }

    pub fn decades(&self) -> Option<f64> {
        self.decades
    }

    /// Where `v` falls on the ramp, in [0, 1]: `v / max` (linear), or
    /// `1 + log10(v / max) / decades` (log); clamped, NaN and v <= 0 at 0.
    pub fn fraction(&self, v: f64) -> f64 {
        if v.is_nan() || v <= 0.0 {
            return 0.0;
        }
        let f = match self.decades {
            None => v / self.max,
            Some(d) => 1.0 + (v / self.max).log10() / d,
        };
        f.clamp(0.0, 1.0)
    }

    /// The legend's tick values, bottom to top: 0, MAX/5, ..., MAX
    /// (linear), or MAX / 10^k for whole k up to the decades (log; the
    /// bottom end too where the decades are fractional).
    pub fn ticks(&self) -> Vec<f64> {
        match self.decades {
            None => (0..=5).map(|i| self.max * i as f64 / 5.0).collect(),
            Some(d) => {
                let mut t: Vec<f64> = (0..=d.floor() as i32)
                    .rev()
                    .map(|k| self.max / 10f64.powi(k))
                    .collect();
                if d.fract() > 1e-9 {
                    t.insert(0, self.max / 10f64.powf(d));
                }
                t
            }
        }
    }
}

/// The smallest of 1, 2, 5 x 10^k at or above `p` (1 where `p` <= 0).
pub fn round_up(p: f64) -> f64 {
    if !(p.is_finite() && p > 0.0) {
        return 1.0;
    }
    let base = 10f64.powf(p.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * base)
        .find(|&r| r >= p * (1.0 - 1e-12))
        .unwrap_or(10.0 * base)
}

/// A tick label in the legend's font (digits, '.', '-', 'e'): three
/// significant digits at most, trailing zeros dropped, `me`k outside
/// 0.01..100 000.
pub fn label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let a = v.abs();
    if (0.01..1e5).contains(&a) {
        let decimals = (2 - a.log10().floor() as i32).clamp(0, 4) as usize;
        trim(format!("{v:.decimals$}"))
    } else {
        let k = a.log10().floor() as i32;
        let m = v / 10f64.powi(k);
        format!("{}e{k}", trim(format!("{m:.1}")))
    }
}

fn trim(s: String) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// --log puts MAX/10 at 1 - 1/decades and MAX/10^d at the bottom.
    #[test]
    fn log_fraction() {
        let s = Scale::new(500.0, Some(2.0)).unwrap();
        assert!((s.fraction(50.0) - 0.5).abs() < 1e-12);
        assert!((s.fraction(5.0)).abs() < 1e-12);
        assert_eq!(s.fraction(500.0), 1.0);
        assert_eq!(s.fraction(1e6), 1.0);
        assert_eq!(s.fraction(0.0), 0.0);
        let s = Scale::new(1000.0, Some(4.0)).unwrap();
        assert!((s.fraction(100.0) - 0.75).abs() < 1e-12);
        assert_eq!(s.ticks(), vec![0.1, 1.0, 10.0, 100.0, 1000.0]);
        let lin = Scale::new(200.0, None).unwrap();
        assert!((lin.fraction(50.0) - 0.25).abs() < 1e-12);
    }

    /// The automatic top is the round number at or above the 99th
    /// percentile, whatever a 1 % of hot pixels says.
    #[test]
    fn auto_scale() {
        let mut v: Vec<f64> = (1..=1000).map(|i| i as f64 * 0.13).collect();
        v.extend([1e9; 5]);
        assert_eq!(Scale::auto(&v, None).unwrap().max(), 200.0);
        assert_eq!(round_up(100.0), 100.0);
        assert_eq!(round_up(101.0), 200.0);
        assert_eq!(round_up(0.0031), 0.005);
        assert_eq!(round_up(0.0), 1.0);
    }

    #[test]
    fn bad_scales_refused() {
        for (m, d) in [
            (0.0, None),
            (-1.0, None),
            (f64::NAN, None),
            (1.0, Some(0.0)),
            (1.0, Some(-2.0)),
        ] {
            assert!(Scale::new(m, d).is_err(), "{m} {d:?}");
        }
    }

    #[test]
    fn labels() {
        assert_eq!(label(0.0), "0");
        assert_eq!(label(200.0), "200");
        assert_eq!(label(0.5), "0.5");
        assert_eq!(label(12.5), "12.5");
        assert_eq!(label(1e-3), "1e-3");
        assert_eq!(label(250_000.0), "2.5e5");
    }
}
