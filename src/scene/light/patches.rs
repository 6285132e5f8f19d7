//! The sky cut into patches: the Tregenza subdivision (145 patches, Tregenza
//! 1987) and Reinhart's finer ones (each Tregenza patch cut `m x m`, the
//! zenith cap kept whole), numbered as Radiance's `reinhart.cal` numbers
//! them so that `gendaymtx`'s sky vectors and `rfluxmtx`'s daylight
//! coefficients line up with ours row for row.
//!
//! Bin 0 is the ground (every direction below the horizon). Above it the
//! rows are `alpha = 90 / (7 m + 0.5)` degrees of altitude high (12 degrees
//! for Tregenza), the last one a cap of half that radius around the zenith;
//! row `r` of the `7 m` below the cap holds `m x (30, 30, 24, 24, 18, 12, 6)
//! [r / m]` patches. Within a row patches go by azimuth measured from north
//! through east, the first centred on north. Numbering runs row by row
//! upwards, so bin `1` is the patch on the horizon due north and the last
//! bin the zenith cap.
//!
//! Invariant (tests below): the patches' solid angles sum to `2 pi`, every
//! direction falls in the patch whose bounds contain it, and each patch's
//! centre falls in itself.

use serde::{Deserialize, Serialize};

use crate::base::math::Vec3;

/// Patches per row of the Tregenza subdivision, from the horizon up
/// (without the zenith cap).
const TREGENZA_ROWS: [u32; 7] = [30, 30, 24, 24, 18, 12, 6];

/// The horizon's frame: the zenith, north and east (`east = north x up`,
/// so with +y up and north -z, east is +x: Radiance's convention turned
/// to +y up).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Horizon {
    pub up: Vec3,
    pub north: Vec3,
    pub east: Vec3,
}

impl Horizon {
    /// The frame of zenith `up` and a direction `north` (projected onto the
    /// horizon); `None` if either is not finite or north is along up.
    pub fn new(up: Vec3, north: Vec3) -> Option<Horizon> {
        let up = up.try_normalize()?;
        let north = (north - up * north.dot(up)).try_normalize()?;
        Some(Horizon {
            up,
            north,
            east: north.cross(up),
        })
    }

    /// The direction of altitude `alt` and azimuth `azi` (radians, azimuth
    /// from north through east).
    pub fn direction(&self, alt: f64, azi: f64) -> Vec3 {
        let (sa, ca) = alt.sin_cos();
        let (sz, cz) = azi.sin_cos();
        (self.up * sa as f32 + (self.north * cz as f32 + self.east * sz as f32) * ca as f32)
            .normalize()
    }

    /// The altitude and azimuth (radians; azimuth in [0, 2 pi) from north
    /// through east) of unit direction `d`.
    pub fn angles(&self, d: Vec3) -> (f64, f64) {
        let z = d.dot(self.up).clamp(-1.0, 1.0) as f64;
        let n = d.dot(self.north) as f64;
        let e = d.dot(self.east) as f64;
        let mut azi = e.atan2(n);
        if azi < 0.0 {
            azi += std::f64::consts::TAU;
        }
        (z.asin(), azi)
    }
}

impl Default for Horizon {
    /// +y up, north -z, east +x.
    fn default() -> Self {
        Horizon::new(Vec3::Y, Vec3::NEG_Z).expect("the default horizon is valid")
    }
}

/// One row of patches: its first bin, how many, and its altitude band.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Row {
    first: usize,
    count: usize,
    /// Altitude of the row's lower edge, radians.
    low: f64,
    /// Altitude of its upper edge (pi / 2 for the cap).
    high: f64,
}

/// A Reinhart subdivision of the sky (`m = 1`: Tregenza's 145 patches) in
/// a horizon frame, plus the ground as bin 0.
#[derive(Debug, Clone, PartialEq)]
pub struct SkyPatches {
    m: u32,
    horizon: Horizon,
    rows: Vec<Row>,
}

impl SkyPatches {
    /// The finest subdivision accepted (`m = 16`: 36 865 patches).
    pub const MAX_M: u32 = 16;

    /// Reinhart's subdivision MF:`m` (1 is Tregenza's) in `horizon`.
    pub fn reinhart(m: u32, horizon: Horizon) -> Result<SkyPatches, String> {
        if m == 0 || m > Self::MAX_M {
            return Err(format!(
                "the sky subdivision MF:{m} must be between 1 and {}",
                Self::MAX_M
            ));
        }
        let alpha = (90.0 / (7.0 * m as f64 + 0.5)).to_radians();
        let mut rows = Vec::with_capacity(7 * m as usize + 1);
        let mut first = 1;
        for r in 0..7 * m {
            let count = (m * TREGENZA_ROWS[(r / m) as usize]) as usize;
            rows.push(Row {
                first,
                count,
                low: r as f64 * alpha,
                high: (r + 1) as f64 * alpha,
            });
            first += count;
        }
        rows.push(Row {
            first,
            count: 1,
            low: (7 * m) as f64 * alpha,
            high: std::f64::consts::FRAC_PI_2,
        });
        Ok(SkyPatches { m, horizon, rows })
    }

    /// Tregenza's 145 patches (Reinhart MF:1).
    pub fn tregenza(horizon: Horizon) -> SkyPatches {
        Self::reinhart(1, horizon).expect("MF:1 is valid")
    }

    /// The subdivision's `m` (MF).
    pub fn m(&self) -> u32 {
        self.m
    }

    pub fn horizon(&self) -> &Horizon {
        &self.horizon
    }

    /// The number of bins, the ground included (146 for Tregenza).
    pub fn len(&self) -> usize {
        let last = self.rows.last().expect("a subdivision has rows");
        last.first + last.count
    }

    /// Never: there is always the ground and the cap.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The bin of unit direction `d`: 0 below the horizon, else its patch
    /// (as `reinhart.cal`'s `rbin`).
    pub fn bin(&self, d: Vec3) -> usize {
        let (alt, azi) = self.horizon.angles(d);
        if alt < 0.0 {
            return 0;
        }
        let alpha = self.rows[0].high;
        let r = ((alt / alpha) as usize).min(self.rows.len() - 1);
        let row = self.rows[r];
        let inc = std::f64::consts::TAU / row.count as f64;
        let col = ((azi + 0.5 * inc) / inc) as usize % row.count;
        row.first + col
    }

    /// The row holding bin `b` (> 0).
    fn row_of(&self, b: usize) -> Row {
        let r = self.rows.partition_point(|row| row.first + row.count <= b);
        self.rows[r]
    }

    /// The solid angle of bin `b` (sr; the ground's is `2 pi`).
    pub fn solid_angle(&self, b: usize) -> f64 {
        assert!(b < self.len(), "bin {b} of {}", self.len());
        if b == 0 {
            return std::f64::consts::TAU;
        }
        let row = self.row_of(b);
        std::f64::consts::TAU / row.count as f64 * (row.high.sin() - row.low.sin())
    }

    /// The centre direction of bin `b`: the middle of its altitude band and
    /// azimuth range (the zenith for the cap, the nadir for the ground).
    pub fn centre(&self, b: usize) -> Vec3 {
        assert!(b < self.len(), "bin {b} of {}", self.len());
        if b == 0 {
            return -self.horizon.up;
        }
        let row = self.row_of(b);
        if row.count == 1 {
            return self.horizon.up;
        }
        let inc = std::f64::consts::TAU / row.count as f64;
        let alt = 0.5 * (row.low + row.high);
        self.horizon.direction(alt, (b - row.first) as f64 * inc)
    }

    /// The bin's bounds: altitude (low, high) and azimuth (start, width),
    /// radians, the azimuth start possibly negative (the patch on north).
    /// The ground is (-pi / 2, 0) by the whole circle.
    pub fn bounds(&self, b: usize) -> ((f64, f64), (f64, f64)) {
        assert!(b < self.len(), "bin {b} of {}", self.len());
        if b == 0 {
            return (
                (-std::f64::consts::FRAC_PI_2, 0.0),
                (0.0, std::f64::consts::TAU),
            );
        }
        let row = self.row_of(b);
        let inc = std::f64::consts::TAU / row.count as f64;
        let start = if row.count == 1 {
            0.0
        } else {
            ((b - row.first) as f64 - 0.5) * inc
        };
        ((row.low, row.high), (start, inc))
    }

    /// A direction in bin `b` from uniform `(u, v)` in [0, 1)^2, uniform
    /// in solid angle over the bin (for patch means and ray sampling).
    pub fn sample(&self, b: usize, u: f64, v: f64) -> Vec3 {
        let ((lo, hi), (start, width)) = self.bounds(b);
        let s = lo.sin() + u * (hi.sin() - lo.sin());
        self.horizon
            .direction(s.clamp(-1.0, 1.0).asin(), start + v * width)
    }
}

/// A sky given by its patches, the sun apart: a sky vector, as
/// `gendaymtx` writes one per hour, which an annual simulation multiplies
/// by its daylight coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct PatchSky {
    /// The mean radiance of each bin (W sr^-1 m^-2, grey; bin 0 the
    /// ground, uniform below the horizon).
    pub radiance: Vec<f32>,
    /// The sun if it is up: the unit direction towards it and its direct
    /// normal irradiance (W m^-2; lux / 683).
    pub sun: Option<(Vec3, f32)>,
}

impl SkyPatches {
    /// The mean over each bin of radiance `f` (a function of the unit
    /// direction towards the sky), by `n x n` stratified directions per
    /// bin, uniform in solid angle: any sky as a sky vector.
    pub fn mean_radiance(&self, f: impl Fn(Vec3) -> f32, n: usize) -> Vec<f32> {
        self.mean_over(&self.sample_directions(n), f)
    }

    /// The `n x n` stratified directions of every bin, bin after bin (what
    /// [`SkyPatches::mean_over`] averages over), so a year of skies makes
    /// them once.
    pub fn sample_directions(&self, n: usize) -> Vec<Vec3> {
        let n = n.max(1);
        let mut out = Vec::with_capacity(self.len() * n * n);
        for b in 0..self.len() {
            for i in 0..n {
                for j in 0..n {
                    out.push(self.sample(
                        b,
                        (i as f64 + 0.5) / n as f64,
                        (j as f64 + 0.5) / n as f64,
                    ));
                }
            }
        }
        out
    }

    /// The mean of `f` over each bin's share of `dirs` (from
    /// [`SkyPatches::sample_directions`]).
    pub fn mean_over(&self, dirs: &[Vec3], f: impl Fn(Vec3) -> f32) -> Vec<f32> {
        let per = (dirs.len() / self.len()).max(1);
        dirs.chunks(per)
            .map(|c| (c.iter().map(|&d| f(d) as f64).sum::<f64>() / c.len() as f64) as f32)
            .collect()
    }

    /// The irradiance a sky vector gives an unoccluded plane facing `up`
    /// (W m^-2): each patch's radiance times its projected solid angle.
    pub fn horizontal_irradiance(&self, radiance: &[f32]) -> f64 {
        (1..self.len())
            .map(|b| {
                let ((lo, hi), (_, width)) = self.bounds(b);
                // The integral of sin(alt) cos(alt) d(alt) d(azi) over the bin.
                radiance[b] as f64 * width * 0.5 * (hi.sin().powi(2) - lo.sin().powi(2))
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tregenza_has_145_patches_and_the_ground() {
        let p = SkyPatches::tregenza(Horizon::default());
        assert_eq!(p.len(), 146);
        assert_eq!(
            SkyPatches::reinhart(2, Horizon::default()).unwrap().len(),
            578
        );
        assert_eq!(
            SkyPatches::reinhart(4, Horizon::default()).unwrap().len(),
            2306
        );
        assert!(SkyPatches::reinhart(0, Horizon::default()).is_err());
    }

    /// The patches tile the upper hemisphere: their solid angles sum to
    /// 2 pi; Tregenza's are within 50 % of their mean (his aim: patches of
    /// about equal size; Reinhart's rows near the zenith are smaller).
    #[test]
    fn solid_angles_tile_the_hemisphere() {
        for m in [1, 2, 4] {
            let p = SkyPatches::reinhart(m, Horizon::default()).unwrap();
            let sum: f64 = (1..p.len()).map(|b| p.solid_angle(b)).sum();
            assert!((sum - std::f64::consts::TAU).abs() < 1e-12, "{sum}");
            let mean = sum / (p.len() - 1) as f64;
            for b in (1..p.len()).filter(|_| m == 1) {
                let r = p.solid_angle(b) / mean;
                assert!((0.5..1.5).contains(&r), "MF:{m} bin {b}: {r}");
            }
        }
    }

    /// Radiance's numbering: bin 1 on the horizon due north, bin 2 east of
    /// it (azimuth 12 degrees), bin 8 centred at 84 degrees (due east is
    /// the edge between 8 and 9), 31 the first of row 1,
    /// 145 the zenith; below the horizon 0. With +y up and north -z, east
    /// is +x.
    #[test]
    fn numbering_follows_reinhart_cal() {
        let h = Horizon::default();
        assert!((h.east - Vec3::X).length() < 1e-6);
        let p = SkyPatches::tregenza(h);
        let dir = |alt: f64, azi: f64| h.direction(alt.to_radians(), azi.to_radians());
        assert_eq!(p.bin(dir(5.0, 0.0)), 1);
        assert_eq!(p.bin(dir(5.0, 359.0)), 1);
        assert_eq!(p.bin(dir(5.0, 12.0)), 2);
        assert_eq!(p.bin(dir(5.0, 84.0)), 8);
        assert_eq!(p.bin(dir(5.0, 91.0)), 9);
        assert_eq!(p.bin(dir(13.0, 0.0)), 31);
        assert_eq!(p.bin(dir(89.0, 10.0)), 145);
        assert_eq!(p.bin(dir(-1.0, 10.0)), 0);
        assert_eq!(p.bin(Vec3::new(1.0, 0.1, -0.1).normalize()), 8);
    }

    /// A uniform sky of radiance L is L in every bin and gives pi L on the
    /// horizontal; the CIE overcast sky's vector gives its 7/9 pi L_z
    /// within the patches' discretisation (a patch's mean radiance stands
    /// for a cosine-weighted one: measured 0.42 % low, bound 0.5 %).
    #[test]
    fn sky_vectors_keep_the_horizontal_irradiance() {
        let p = SkyPatches::tregenza(Horizon::default());
        let v = p.mean_radiance(|_| 2.0, 4);
        assert!(v.iter().all(|&x| (x - 2.0).abs() < 1e-6));
        let e = p.horizontal_irradiance(&v);
        assert!((e - 2.0 * std::f64::consts::PI).abs() < 1e-5, "{e}");
        let cie = |d: Vec3| {
            if d.y > 0.0 {
                (1.0 + 2.0 * d.y) / 3.0
            } else {
                0.0
            }
        };
        let e = p.horizontal_irradiance(&p.mean_radiance(cie, 8));
        let want = 7.0 / 9.0 * std::f64::consts::PI;
        assert!((e / want - 1.0).abs() < 5e-3, "{e} vs {want}");
    }

    /// Samples of a bin fall in it, its centre too.
    #[test]
    fn samples_and_centres_fall_in_their_bin() {
        let h = Horizon::new(Vec3::Z, Vec3::new(0.3, 1.0, 0.0)).unwrap();
        let p = SkyPatches::reinhart(2, h).unwrap();
        for b in 0..p.len() {
            assert_eq!(p.bin(p.centre(b)), b, "centre of {b}");
            for (u, v) in [(0.1, 0.1), (0.5, 0.5), (0.9, 0.9), (0.1, 0.9)] {
                assert_eq!(p.bin(p.sample(b, u, v)), b, "sample of {b}");
            }
        }
    }
}
