//! The hemi-cube's delta form factors (Cohen & Greenberg 1985): the weight
//! of every pixel of the top face and of a half side face, computed once per
//! resolution and normalised so that the whole table sums to 1.
//!
//! Its own file because the table is a pure function of the resolution,
//! tested on its own (it sums to 1 and has the hemi-cube's symmetries),
//! while the hemi-cube that reads it draws and accumulates.

/// The delta form factors of one resolution, normalised to sum to 1.
#[derive(Debug, Clone)]
pub struct DeltaFormFactors {
    resolution: u32,
    /// `R x R`, row-major, row 0 at the top face's +y edge.
    top: Vec<f32>,
    /// `R x R/2`, row 0 next to the pole, the last row at the horizon.
    side: Vec<f32>,
    /// Running sums of each row (`R + 1` per row, starting at 0), in f64, so
    /// a run of pixels seeing one item costs one subtraction.
    top_prefix: Vec<f64>,
    side_prefix: Vec<f64>,
}

impl DeltaFormFactors {
    /// Builds the table for an even resolution `r >= 2`.
    pub fn new(r: u32) -> DeltaFormFactors {
        assert!(r >= 2 && r % 2 == 0, "hemi-cube resolution must be even");
        let n = r as usize;
        let d = 2.0 / r as f64;
        let da = d * d / std::f64::consts::PI;
        let mut top = vec![0f64; n * n];
        for j in 0..n {
            let y = 1.0 - (j as f64 + 0.5) * d;
            for i in 0..n {
                let x = -1.0 + (i as f64 + 0.5) * d;
                let s = x * x + y * y + 1.0;
                top[j * n + i] = da / (s * s);
            }
        }
        let mut side = vec![0f64; n * n / 2];
        for j in 0..n / 2 {
            let z = 1.0 - (j as f64 + 0.5) * d;
            for i in 0..n {
                let x = -1.0 + (i as f64 + 0.5) * d;
                let s = x * x + z * z + 1.0;
                side[j * n + i] = z * da / (s * s);
            }
        }
        let total: f64 = top.iter().sum::<f64>() + 4.0 * side.iter().sum::<f64>();
        let top: Vec<f32> = top.iter().map(|v| (v / total) as f32).collect();
        let side: Vec<f32> = side.iter().map(|v| (v / total) as f32).collect();
        let prefix = |t: &[f32]| {
            let mut out = Vec::with_capacity(t.len() + t.len() / n);
            for row in t.chunks(n) {
                let mut acc = 0.0;
                out.push(0.0);
                for &v in row {
                    acc += v as f64;
                    out.push(acc);
                }
            }
            out
        };
        DeltaFormFactors {
            resolution: r,
            top_prefix: prefix(&top),
            side_prefix: prefix(&side),
            top,
            side,
        }
    }

    pub fn resolution(&self) -> u32 {
        self.resolution
    }
    pub fn top(&self) -> &[f32] {
        &self.top
    }
    pub fn side(&self) -> &[f32] {
        &self.side
    }
    /// Running sums of the top face's rows (`R + 1` per row, from 0).
    pub(super) fn top_prefix(&self) -> &[f64] {
        &self.top_prefix
    }
    /// Running sums of a side face's rows (`R + 1` per row, from 0).
    pub(super) fn side_prefix(&self) -> &[f64] {
        &self.side_prefix
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delta_form_factors_sum_to_one_and_are_symmetric() {
        for r in [4, 10, 50, 100, 150] {
            let d = DeltaFormFactors::new(r);
            let n = r as usize;
            let total: f64 = d.top().iter().map(|&v| v as f64).sum::<f64>()
                + 4.0 * d.side().iter().map(|&v| v as f64).sum::<f64>();
            assert!((total - 1.0).abs() < 1e-5, "r = {r}: {total}");
            for j in 0..n {
                for i in 0..n {
                    let v = d.top()[j * n + i];
                    assert_eq!(v, d.top()[j * n + (n - 1 - i)]);
                    assert_eq!(v, d.top()[(n - 1 - j) * n + i]);
                    assert_eq!(v, d.top()[i * n + j]);
                }
            }
            for j in 0..n / 2 {
                for i in 0..n {
                    assert_eq!(d.side()[j * n + i], d.side()[j * n + (n - 1 - i)]);
                }
            }
            // Unnormalised, the table integrates cos/pi over the hemisphere,
            // so the top face alone is the factor to a unit square at unit
            // height seen from its centre: 4 x B-3(1, 1, 1) = 0.5541...
            let top: f64 = d.top().iter().map(|&v| v as f64).sum();
            if r >= 50 {
                assert!((top - 0.554_06).abs() < 2e-3, "{top}");
            }
        }
    }
}
