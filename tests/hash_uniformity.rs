//! `math::hash_unit` and `math::HashStream` against the uniform
//! distribution (issue 12: the old unit test compared the hash with
//! itself): Pearson's chi-square over equal bins, against the chi-square
//! distribution's 0.999 quantile for those degrees of freedom (so a good
//! generator fails one seed in a thousand; the seeds here are fixed, the
//! figures deterministic), for single values (64 bins), pairs of
//! consecutive indices (16 x 16 bins: the path tracer draws its 2-D
//! samples so) and seeds that differ in one bit (the per-pixel streams).

use twopass::base::math::{hash_unit, HashStream};

/// Chi-square of `counts` against equal expectation.
fn chi2(counts: &[u64]) -> f64 {
    let n: u64 = counts.iter().sum();
    let e = n as f64 / counts.len() as f64;
    counts.iter().map(|&c| (c as f64 - e).powi(2) / e).sum()
}

/// 0.999 quantiles of chi-square (Wilson-Hilferty: exact to 0.1 % here).
fn q999(dof: f64) -> f64 {
    let z = 3.0902; // the standard normal's 0.999 quantile
    let a = 2.0 / (9.0 * dof);
    dof * (1.0 - a + z * a.sqrt()).powi(3)
}

#[test]
fn chi_square_quantile_matches_the_tables() {
    // Tables: chi2(0.999; 63) = 103.44, (255) = 330.52.
    assert!((q999(63.0) - 103.44).abs() < 0.2, "{}", q999(63.0));
    assert!((q999(255.0) - 330.52).abs() < 0.4, "{}", q999(255.0));
}

#[test]
fn hash_unit_is_uniform_in_one_and_two_dimensions() {
    const N: u64 = 200_000;
    for seed in [0u64, 1, 7, 0xDEAD_BEEF, u64::MAX] {
        let mut one = vec![0u64; 64];
        let mut two = vec![0u64; 256];
        for i in 0..N {
            let (a, b) = (hash_unit(seed, 2 * i), hash_unit(seed, 2 * i + 1));
            assert!((0.0..1.0).contains(&a), "{a}");
            one[(a * 64.0) as usize] += 1;
            two[(a * 16.0) as usize * 16 + (b * 16.0) as usize] += 1;
        }
        let (c1, c2) = (chi2(&one), chi2(&two));
        eprintln!("seed {seed}: chi2 {c1:.1} (63 dof), pairs {c2:.1} (255 dof)");
        assert!(c1 < q999(63.0), "seed {seed}: {c1}");
        assert!(c2 < q999(255.0), "seed {seed}: {c2}");
    }
}

#[test]
fn neighbouring_seeds_give_independent_values() {
    // The same index under seeds s and s ^ 1 (neighbouring pixels' streams).
    let mut two = vec![0u64; 256];
    for s in 0..100_000u64 {
        let (a, b) = (hash_unit(2 * s, 5), hash_unit(2 * s + 1, 5));
        two[(a * 16.0) as usize * 16 + (b * 16.0) as usize] += 1;
    }
    let c = chi2(&two);
    eprintln!("seeds s, s ^ 1: chi2 {c:.1} (255 dof)");
    assert!(c < q999(255.0), "{c}");
}

#[test]
fn hash_stream_is_uniform_and_serially_uncorrelated() {
    let mut s = HashStream(12345);
    let mut two = vec![0u64; 256];
    let (mut sum, mut sum2, mut lag) = (0.0, 0.0, 0.0);
    let mut prev = s.uniform() as f64;
    const N: usize = 200_000;
    for _ in 0..N {
        let x = s.uniform() as f64;
        assert!((0.0..1.0).contains(&x));
        two[(prev * 16.0) as usize * 16 + (x * 16.0) as usize] += 1;
        sum += x;
        sum2 += x * x;
        lag += (x - 0.5) * (prev - 0.5);
        prev = x;
    }
    let n = N as f64;
    let (mean, var, corr) = (sum / n, sum2 / n - (sum / n).powi(2), lag / n * 12.0);
    let c = chi2(&two);
    eprintln!("stream: mean {mean:.5}, variance {var:.5}, lag-1 correlation {corr:+.5}, pairs chi2 {c:.1}");
    // Standard errors: mean 1/sqrt(12 N) = 6.5e-4, variance 1/sqrt(180 N)
    // = 1.7e-4, correlation 1/sqrt(N) = 2.2e-3; bounds at 4 of them.
    assert!((mean - 0.5).abs() < 2.6e-3, "{mean}");
    assert!((var - 1.0 / 12.0).abs() < 6.8e-4, "{var}");
    assert!(corr.abs() < 9e-3, "{corr}");
    assert!(c < q999(255.0), "{c}");
}
