//! Annual daylight at sensors (issue 21, item 4): the year's hourly
//! illuminance from daylight coefficients, and the metrics of IES LM-83
//! (sDA300/50 %, ASE1000,250) and useful daylight illuminance.
//!
//! At sensor `s` and hour `h`, with `L_hb` the hour's sky vector (the sun
//! apart) and the sun of direct normal irradiance `E_sun` towards `d_sun`,
//!
//! ```text
//! E_sh = sum_b (D_sb + I_sb) L_hb            the sky, direct and interreflected
//!      + I_s,bin(d_sun) E_sun / Omega_bin    the sun's interreflected part
//!      + 683 E_sun cos T(d_sun)              the sun direct, one shadow ray
//! ```
//!
//! (lux). `D_sb` and `I_sb` ([`SensorCoefficients`], lux per unit patch
//! radiance) come from one stratified cosine gather per sensor over the
//! sky basis ([`DaylightCoefficients`]): rays that escape add `683 pi / N`
//! to their patch's `D` (the sky seen straight through the openings),
//! rays that hit add the per-patch interpolated radiance there to every
//! `I` at once. The sun's energy goes to the patch it is in, as Radiance's
//! two-phase method puts it (spread over the patch's solid angle), but
//! only through `I`: its direct part is the exact shadow ray
//! (`Bvh::transmittance` through what the renderers' shadow rays pass,
//! as `render::direct`), so it is not counted twice, and it is exactly
//! what LM-83's ASE asks for (direct sunlight, no interreflection). The
//! sky term is one matrix product (sensors x bins by bins x hours).
//!
//! Metrics over the occupied hours (LM-83: 08:00-18:00 local standard
//! time every day, the EPW records ending at 09:00 through 18:00, 3650 a
//! year): DA300 (% of hours with E >= 300 lx), UDI100_2000 (% with 100 <=
//! E <= 2000), direct_sun_hours (hours with direct sun >= 1000 lx); over
//! the grid sDA300_50 (% of sensors with DA300 >= 50 %) and ASE1000_250
//! (% of sensors with >= 250 such hours). Blinds are not modelled
//! (LM-83's blind operation is left for later).
//!
//! Invariants (tests in `tests/annual.rs`): coefficients times a sky
//! vector equal the point-in-time illuminance of the same sky; a uniform
//! sky of radiance L gives an open sensor pi L; the metrics of a
//! hand-made matrix.

use rayon::prelude::*;
use serde::Serialize;

use super::Sensor;
use crate::base::color::Rgb;
use crate::base::error::{Error, Result};
use crate::base::progress::Progress;
use crate::daylight::DaylightCoefficients;
use crate::render::postprocess::{GatherRay, Postprocess};
use crate::scene::light::patches::PatchSky;
use crate::scene::settings::RenderSettings;
use crate::scene::units::{luminous, LUMENS_PER_WATT};

/// Illuminance thresholds of the metrics, lux.
pub const DA_LUX: f64 = 300.0;
pub const UDI_LOW_LUX: f64 = 100.0;
pub const UDI_HIGH_LUX: f64 = 2000.0;
pub const DIRECT_SUN_LUX: f64 = 1000.0;
/// sDA: the share of occupied hours a sensor must reach DA_LUX (%).
pub const SDA_PERCENT: f64 = 50.0;
/// ASE: the occupied hours of direct sun above DIRECT_SUN_LUX.
pub const ASE_HOURS: u32 = 250;
/// The occupied hours as stated in the outputs.
pub const OCCUPIED_RULE: &str = "08:00-18:00 local standard time every day (EPW records ending at 09:00 through 18:00), IES LM-83";
/// What the outputs say about blinds.
pub const BLINDS: &str = "not modelled (LM-83's blind operation is left for later)";

/// Whether the EPW record of hour `h` (1..=24, the hour ending at h:00
/// local standard time) is occupied: 08:00-18:00, records 9..=18.
pub fn occupied_epw_hour(h: u32) -> bool {
    (9..=18).contains(&h)
}

/// Each sensor's daylight coefficients, lux per unit radiance (W sr^-1
/// m^-2) of each sky bin, in two parts: `direct`, the sky seen straight
/// (gather rays that escape in the bin), and `interreflected`, the light
/// of the bin reflected by the scene (gather rays that hit).
#[derive(Debug, Clone, PartialEq)]
pub struct SensorCoefficients {
    n_bins: usize,
    direct: Vec<f32>,
    interreflected: Vec<f32>,
}

impl SensorCoefficients {
    /// One stratified cosine gather of `rays` rays per sensor over the sky
    /// basis, seeded as `analysis::illuminance` seeds sensor `i` (so the
    /// same rays as a point-in-time gather with the same seed); sensors in
    /// parallel.
    pub fn compute(
        dc: &DaylightCoefficients,
        sensors: &[Sensor],
        rays: u32,
        seed: u64,
        progress: &dyn Progress,
    ) -> Result<SensorCoefficients> {
        SensorCoefficients::compute_from(dc, sensors, 0, rays, seed, progress)
    }

    /// As [`compute`](Self::compute) for a run of a larger grid whose
    /// first sensor is sensor `first` of the whole: each sensor is seeded
    /// by its index in the whole grid (`first + i`), so any split into
    /// runs gives the whole grid's coefficients bitwise (work shared out
    /// over processes or machines, issue 23).
    pub fn compute_from(
        dc: &DaylightCoefficients,
        sensors: &[Sensor],
        first: usize,
        rays: u32,
        seed: u64,
        progress: &dyn Progress,
    ) -> Result<SensorCoefficients> {
        if rays == 0 {
            return Err(Error::setting(
                "rays",
                rays,
                "sensors need at least one gather ray",
            ));
        }
        let post = Postprocess::new(dc.solution(), &RenderSettings::default())?;
        let nb = dc.n_bins();
        let patches = dc.patches();
        progress.start("sensor coefficients", sensors.len() as u64);
        let rows: Vec<(Vec<f32>, Vec<f32>)> = sensors
            .par_iter()
            .enumerate()
            .map(|(i, q)| {
                let key = seed ^ ((first + i) as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
                let mut escaped = vec![0u32; nb];
                let mut inter = vec![Rgb::BLACK; nb];
                post.gather_with(q.position, q.direction, rays, key, |ray| match ray {
                    GatherRay::Escaped(d) => escaped[patches.bin(d)] += 1,
                    GatherRay::Hit(hit) => {
                        let (_, corners, n) = hit.linear_display();
                        for &(v, w) in &corners[..n] {
                            for (acc, &b) in inter.iter_mut().zip(dc.vertex_row(v as usize)) {
                                *acc += b * w;
                            }
                        }
                    }
                    GatherRay::Back => {}
                });
                let scale = std::f64::consts::PI / rays as f64;
                let direct = escaped
                    .iter()
                    .map(|&k| (LUMENS_PER_WATT * scale * k as f64) as f32)
                    .collect();
                let inter = inter
                    .iter()
                    .map(|&l| (luminous(l) * scale) as f32)
                    .collect();
                progress.advance(1);
                (direct, inter)
            })
            .collect();
        progress.finish();
        let mut direct = Vec::with_capacity(sensors.len() * nb);
        let mut interreflected = Vec::with_capacity(sensors.len() * nb);
        for (d, i) in rows {
            direct.extend(d);
            interreflected.extend(i);
        }
        Ok(SensorCoefficients {
            n_bins: nb,
            direct,
            interreflected,
        })
    }

    pub fn n_sensors(&self) -> usize {
        self.direct.len() / self.n_bins.max(1)
    }

    pub fn n_bins(&self) -> usize {
        self.n_bins
    }

    /// Sensor `s`'s direct part by bin (lux per unit radiance).
    pub fn direct(&self, s: usize) -> &[f32] {
        &self.direct[s * self.n_bins..(s + 1) * self.n_bins]
    }

    /// Sensor `s`'s interreflected part by bin.
    pub fn interreflected(&self, s: usize) -> &[f32] {
        &self.interreflected[s * self.n_bins..(s + 1) * self.n_bins]
    }

    /// The sky's illuminance at sensor `s` under sky vector `radiance`
    /// (no sun), lux.
    pub fn illuminance(&self, s: usize, radiance: &[f32]) -> f64 {
        self.direct(s)
            .iter()
            .zip(self.interreflected(s))
            .zip(radiance)
            .map(|((&d, &i), &l)| (d as f64 + i as f64) * l as f64)
            .sum()
    }
}

/// The year at the sensors: hourly illuminance and its direct-sun part,
/// lux, sensor-major (`lux[s * n_hours + h]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Annual {
    n_sensors: usize,
    n_hours: usize,
    lux: Vec<f32>,
    direct_sun: Vec<f32>,
}

impl Annual {
    /// From matrices made elsewhere (tests, other simulations):
    /// `lux` and `direct_sun` sensor-major, `n_sensors x n_hours` each.
    pub fn from_matrices(
        n_sensors: usize,
        n_hours: usize,
        lux: Vec<f32>,
        direct_sun: Vec<f32>,
    ) -> Result<Annual> {
        if lux.len() != n_sensors * n_hours || direct_sun.len() != lux.len() {
            return Err(Error::setting(
                "annual matrix",
                lux.len(),
                format!("needs {n_sensors} sensors x {n_hours} hours"),
            ));
        }
        Ok(Annual {
            n_sensors,
            n_hours,
            lux,
            direct_sun,
        })
    }

    /// The hourly product for `hours` (any stamp with each hour's sky
    /// vector, as `scene::weather`'s `sky_hours` gives them): the sky by
    /// one matrix product of the coefficients with the sky vectors, the
    /// sun's interreflected part through its bin, the sun direct by a
    /// shadow ray per sensor and sunny hour.
    pub fn compute<T>(
        dc: &DaylightCoefficients,
        coefficients: &SensorCoefficients,
        sensors: &[Sensor],
        hours: &[(T, PatchSky)],
        progress: &dyn Progress,
    ) -> Result<Annual> {
        let nb = coefficients.n_bins();
        let ns = sensors.len();
        if coefficients.n_sensors() != ns || nb != dc.n_bins() {
            return Err(Error::setting(
                "sensor coefficients",
                coefficients.n_sensors(),
                format!(
                    "were made for other sensors or sky bins ({ns} sensors, {} bins here)",
                    dc.n_bins()
                ),
            ));
        }
        for (h, (_, sky)) in hours.iter().enumerate() {
            if sky.radiance.len() != nb {
                return Err(Error::setting(
                    "sky vector",
                    sky.radiance.len(),
                    format!("of hour {} needs one radiance per sky bin ({nb})", h + 1),
                ));
            }
        }
        let nh = hours.len();
        progress.start("annual", ns as u64);
        // The sky: (D + I) (sensors x bins) times L^T (bins x hours).
        let total: Vec<f32> = coefficients
            .direct
            .iter()
            .zip(&coefficients.interreflected)
            .map(|(d, i)| d + i)
            .collect();
        let skies: Vec<f32> = hours
            .iter()
            .flat_map(|(_, s)| s.radiance.iter().copied())
            .collect();
        let mut lux = matmul_transposed(&total, &skies, ns, nh, nb);
        // The sun: its bin and the radiance it gives the bin.
        let patches = dc.patches();
        let suns: Vec<Option<(glam::Vec3, f32, usize, f32)>> = hours
            .iter()
            .map(|(_, s)| {
                s.sun.and_then(|(d, dni)| {
                    let d = d.try_normalize()?;
                    (dni > 0.0).then(|| {
                        let b = patches.bin(d);
                        (d, dni, b, (dni as f64 / patches.solid_angle(b)) as f32)
                    })
                })
            })
            .collect();
        let post = Postprocess::new(dc.solution(), &RenderSettings::default())?;
        let eps = post.ray_offset();
        let direct_sun: Vec<f32> = sensors
            .par_iter()
            .enumerate()
            .flat_map_iter(|(_, q)| {
                let out: Vec<f32> = suns
                    .iter()
                    .map(|sun| {
                        let Some((d, dni, _, _)) = *sun else {
                            return 0.0;
                        };
                        let cos = q.direction.dot(d);
                        if cos <= 0.0 {
                            return 0.0;
                        }
                        let o = q.position + q.direction * eps;
                        let t = post.shadow_transmittance(o, d, f32::INFINITY);
                        luminous(t * (dni * cos)) as f32
                    })
                    .collect();
                progress.advance(1);
                out
            })
            .collect();
        progress.finish();
        lux.par_chunks_mut(nh.max(1))
            .enumerate()
            .for_each(|(s, row)| {
                let inter = coefficients.interreflected(s);
                let direct = &direct_sun[s * nh..(s + 1) * nh];
                for (h, e) in row.iter_mut().enumerate() {
                    if let Some((_, _, b, l)) = suns[h] {
                        *e += inter[b] * l;
                    }
                    *e += direct[h];
                }
            });
        Ok(Annual {
            n_sensors: ns,
            n_hours: nh,
            lux,
            direct_sun,
        })
    }

    pub fn n_sensors(&self) -> usize {
        self.n_sensors
    }

    pub fn n_hours(&self) -> usize {
        self.n_hours
    }

    /// Sensor `s`'s hourly illuminance, lux.
    pub fn lux(&self, s: usize) -> &[f32] {
        &self.lux[s * self.n_hours..(s + 1) * self.n_hours]
    }

    /// Sensor `s`'s hourly direct sunlight (no interreflection), lux.
    pub fn direct_sun(&self, s: usize) -> &[f32] {
        &self.direct_sun[s * self.n_hours..(s + 1) * self.n_hours]
    }

    /// The two matrices, moved out: `(lux, direct_sun)`, sensor-major
    /// (`n_sensors x n_hours` each), as `from_matrices` takes them.
    pub fn into_matrices(self) -> (Vec<f32>, Vec<f32>) {
        (self.lux, self.direct_sun)
    }
}

/// `A B^T` for row-major `A` (`m x k`) and `B` (`n x k`): `m x n`,
/// row-major; rows of `A` in parallel, dot products in f32 over eight
/// lanes (the sums are of at most a few thousand positive terms).
pub fn matmul_transposed(a: &[f32], b: &[f32], m: usize, n: usize, k: usize) -> Vec<f32> {
    debug_assert_eq!(a.len(), m * k);
    debug_assert_eq!(b.len(), n * k);
    let mut out = vec![0f32; m * n];
    if k == 0 {
        return out;
    }
    out.par_chunks_mut(n.max(1))
        .zip(a.par_chunks(k))
        .for_each(|(row, x)| {
            for (o, y) in row.iter_mut().zip(b.chunks_exact(k)) {
                *o = dot(x, y);
            }
        });
    out
}

/// A dot product in eight independent lanes (vectorisable).
fn dot(x: &[f32], y: &[f32]) -> f32 {
    let mut lanes = [0f32; 8];
    let (xc, xr) = x.split_at(x.len() / 8 * 8);
    let (yc, yr) = y.split_at(xc.len());
    for (p, q) in xc.chunks_exact(8).zip(yc.chunks_exact(8)) {
        for i in 0..8 {
            lanes[i] += p[i] * q[i];
        }
    }
    let mut s: f32 = lanes.iter().sum();
    for (p, q) in xr.iter().zip(yr) {
        s += p * q;
    }
    s
}

/// The annual metrics of LM-83 and UDI, per sensor in input order and
/// over the grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnnualMetrics {
    pub occupied_hours: usize,
    pub occupied_rule: &'static str,
    pub blinds: &'static str,
    /// % of occupied hours with E >= 300 lx, per sensor.
    #[serde(rename = "DA300")]
    pub da300: Vec<f64>,
    /// % of occupied hours with 100 <= E <= 2000 lx, per sensor.
    #[serde(rename = "UDI100_2000")]
    pub udi100_2000: Vec<f64>,
    /// Occupied hours with direct sunlight >= 1000 lx, per sensor.
    pub direct_sun_hours: Vec<u32>,
    /// % of sensors with DA300 >= 50 %.
    #[serde(rename = "sDA300_50")]
    pub sda300_50: f64,
    /// % of sensors with >= 250 occupied hours of direct sun >= 1000 lx.
    #[serde(rename = "ASE1000_250")]
    pub ase1000_250: f64,
}

impl AnnualMetrics {
    /// The metrics of `annual` over the hours `occupied` marks (one flag
    /// per hour).
    pub fn compute(annual: &Annual, occupied: &[bool]) -> Result<AnnualMetrics> {
        if occupied.len() != annual.n_hours() {
            return Err(Error::setting(
                "occupied hours",
                occupied.len(),
                format!("need one flag per hour ({})", annual.n_hours()),
            ));
        }
        let n_occ = occupied.iter().filter(|&&o| o).count();
        if n_occ == 0 {
            return Err(Error::setting(
                "occupied hours",
                0,
                "no hour is occupied: the metrics are undefined",
            ));
        }
        let pct = |k: usize| 100.0 * k as f64 / n_occ as f64;
        let mut da = Vec::with_capacity(annual.n_sensors());
        let mut udi = Vec::with_capacity(annual.n_sensors());
        let mut sun = Vec::with_capacity(annual.n_sensors());
        for s in 0..annual.n_sensors() {
            let (mut k_da, mut k_udi, mut k_sun) = (0, 0, 0u32);
            for ((&e, &d), _) in annual
                .lux(s)
                .iter()
                .zip(annual.direct_sun(s))
                .zip(occupied)
                .filter(|(_, &o)| o)
            {
                let e = e as f64;
                k_da += (e >= DA_LUX) as usize;
                k_udi += (UDI_LOW_LUX..=UDI_HIGH_LUX).contains(&e) as usize;
                k_sun += (d as f64 >= DIRECT_SUN_LUX) as u32;
            }
            da.push(pct(k_da));
            udi.push(pct(k_udi));
            sun.push(k_sun);
        }
        let n = annual.n_sensors().max(1) as f64;
        let sda = 100.0 * da.iter().filter(|&&d| d >= SDA_PERCENT).count() as f64 / n;
        let ase = 100.0 * sun.iter().filter(|&&h| h >= ASE_HOURS).count() as f64 / n;
        Ok(AnnualMetrics {
            occupied_hours: n_occ,
            occupied_rule: OCCUPIED_RULE,
            blinds: BLINDS,
            da300: da,
            udi100_2000: udi,
            direct_sun_hours: sun,
            sda300_50: sda,
            ase1000_250: ase,
        })
    }

    /// `metrics.csv`: a header, then one row per sensor in input order.
    pub fn to_csv(&self, sensors: &[Sensor]) -> String {
        let mut out = String::from("sensor,x,y,z,DA300,UDI100_2000,direct_sun_hours\n");
        for (i, q) in sensors.iter().enumerate() {
            let p = q.position;
            out += &format!(
                "{i},{},{},{},{:.3},{:.3},{}\n",
                p.x,
                p.y,
                p.z,
                self.da300.get(i).copied().unwrap_or(0.0),
                self.udi100_2000.get(i).copied().unwrap_or(0.0),
                self.direct_sun_hours.get(i).copied().unwrap_or(0)
            );
        }
        out
    }
}

/// `illuminance.csv`: a header row (`sensor,x,y,z` then `labels`, one
/// per hour), then one row per sensor in input order, lux to 0.1.
pub fn illuminance_csv(annual: &Annual, sensors: &[Sensor], labels: &[String]) -> String {
    use std::fmt::Write;
    let mut out = String::with_capacity(annual.n_sensors() * annual.n_hours() * 8 + 64);
    out += "sensor,x,y,z";
    for l in labels {
        out.push(',');
        out += l;
    }
    out.push('\n');
    for (s, q) in sensors.iter().enumerate().take(annual.n_sensors()) {
        let p = q.position;
        let _ = write!(out, "{s},{},{},{}", p.x, p.y, p.z);
        for &e in annual.lux(s) {
            let _ = write!(out, ",{:.1}", e);
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matmul_transposed_matches_the_naive_product() {
        let (m, n, k) = (3, 5, 19);
        let a: Vec<f32> = (0..m * k).map(|i| (i % 7) as f32 * 0.5).collect();
        let b: Vec<f32> = (0..n * k).map(|i| (i % 5) as f32 - 1.0).collect();
        let c = matmul_transposed(&a, &b, m, n, k);
        for i in 0..m {
            for j in 0..n {
                let want: f32 = (0..k).map(|t| a[i * k + t] * b[j * k + t]).sum();
                assert!((c[i * n + j] - want).abs() < 1e-4, "{i} {j}");
            }
        }
    }

    #[test]
    fn a_year_has_3650_occupied_hours() {
        let n = (0..365)
            .flat_map(|_| 1..=24u32)
            .filter(|&h| occupied_epw_hour(h))
            .count();
        assert_eq!(n, 3650);
    }
}
