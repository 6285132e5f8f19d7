//! The frustum weight table (`lobe::WeightTable`, the paper's W_ij)
//! against the lobe as docs/architecture.md ("The lobe") defines it,
//! integrated independently (issue 12: the old checks, weights summing to
//! 1 and the edge value EDGE_FRACTION, hold by construction).
//!
//! The definition: weight cos^N(alpha) about the axis, zero beyond the cone
//! alpha <= spread / 2, N = ln(1/16) / ln cos(spread / 2); W_ij the lobe
//! integrated over pixel ij's solid angle, normalised by the lobe's whole
//! integral 2 pi (1 - cos^(N+1)(spread / 2)) / (N + 1) (closed form), the
//! pixels tiling tan-space [-tan(spread / 2), tan(spread / 2)]^2 at
//! distance 1. Here the integral is a midpoint rule in polar coordinates
//! (alpha, phi) about the axis, each polar cell given to the pixel its
//! centre projects into: a different parametrisation and quadrature from
//! the table's (8 x 8 sub-samples in tan-space per pixel).

use std::f64::consts::PI;

use twopass::scene::lobe::{Lobe, WeightTable};

/// (per-pixel weights by polar quadrature, the cone's mass by it / the
/// closed form).
fn polar_weights(spread: f64, n: usize, n_alpha: usize, n_phi: usize) -> (Vec<f64>, f64) {
    let h = spread / 2.0;
    let exponent = (1.0f64 / 16.0).ln() / h.cos().ln();
    let mass = 2.0 * PI * (1.0 - h.cos().powf(exponent + 1.0)) / (exponent + 1.0);
    let extent = h.tan();
    let mut w = vec![0.0; n * n];
    let (da, dp) = (h / n_alpha as f64, 2.0 * PI / n_phi as f64);
    let mut total = 0.0;
    for ia in 0..n_alpha {
        let a = (ia as f64 + 0.5) * da;
        let cell = a.cos().powf(exponent) * a.sin() * da * dp;
        let t = a.tan();
        for ip in 0..n_phi {
            let p = (ip as f64 + 0.5) * dp;
            let (x, y) = (t * p.cos(), t * p.sin());
            let i = (((x + extent) / (2.0 * extent)) * n as f64).floor() as usize;
            let j = (((y + extent) / (2.0 * extent)) * n as f64).floor() as usize;
            w[j.min(n - 1) * n + i.min(n - 1)] += cell;
            total += cell;
        }
    }
    w.iter_mut().for_each(|v| *v /= mass);
    (w, total / mass)
}

#[test]
fn the_exponent_follows_the_documented_edge_rule() {
    // The documented examples: spread 0.79 -> N 35, 0.16 -> N 866.
    for (spread, n) in [(0.79f32, 35.0), (0.16, 866.0)] {
        let lobe = Lobe::new(spread).unwrap();
        assert!(
            (lobe.exponent - n).abs() < 0.5,
            "{spread}: {}",
            lobe.exponent
        );
    }
}

/// Each table weight within 3e-3 of the peak weight of the independent
/// quadrature (measured 0.6 to 1.4e-3), the two tables' L1 distance
/// (sum |a - b|, both summing to 1) below 2e-3 (measured 3.4 to 8.4e-4),
/// and the quadrature's mass the closed form's to 1e-4 (a check of the
/// quadrature itself). Spreads 0.16 (N 866), 0.79 (N 35), 1.5 (N 6).
#[test]
fn weight_table_is_the_lobe_integrated_over_each_pixel() {
    for (spread, n, max_bound, l1_bound) in [
        (0.16f32, 10usize, 3e-3, 2e-3),
        (0.79, 15, 3e-3, 2e-3),
        (0.79, 32, 3e-3, 2e-3),
        (1.5, 10, 3e-3, 2e-3),
    ] {
        let table = WeightTable::new(Lobe::new(spread).unwrap(), n as u32);
        let (quad, mass) = polar_weights(spread as f64, n, 4000, 4096);
        assert!((mass - 1.0).abs() < 1e-4, "{spread}: mass {mass}");
        let peak = quad.iter().cloned().fold(0.0, f64::max);
        let (mut worst, mut l1) = (0.0f64, 0.0);
        for (a, b) in table.weights.iter().zip(&quad) {
            let d = (*a as f64 - b).abs();
            worst = worst.max(d / peak);
            l1 += d;
        }
        eprintln!("spread {spread}, {n} x {n}: worst |W - W'| / peak {worst:.2e}, L1 {l1:.2e}");
        assert!(
            worst < max_bound && l1 < l1_bound,
            "spread {spread}, n {n}: {worst} {l1}"
        );
    }
}
