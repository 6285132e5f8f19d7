//! The specular lobe ([`twopass::scene::lobe`]) shared by the path tracer and the
//! postprocess:
//!
//! - sampling matches the density: a chi-square test over (cos alpha, phi)
//!   cells, 400k samples, for several spreads;
//! - the path tracer's lobe and the postprocess's frustum weight table are
//!   the same function: directions sampled from the lobe fall into the
//!   frustum's pixels in the proportions of the table's weights
//!   (chi-square again).
//!
//! The chi-square bound is dof + 6 sqrt(2 dof) (six standard deviations of
//! the statistic): the random numbers are a fixed hash, so a pass is
//! deterministic, and a wrong density (a 1 % error in the exponent is
//! enough) exceeds it many times over.

use twopass::base::math::hash_unit;
use twopass::scene::lobe::{Lobe, WeightTable};

const SAMPLES: u64 = 400_000;

fn chi_square(observed: &[f64], expected: &[f64]) -> (f64, usize) {
    let mut chi = 0.0;
    let mut dof = 0usize;
    // Cells expecting fewer than 5 samples are pooled.
    let (mut po, mut pe) = (0.0, 0.0);
    for (&o, &e) in observed.iter().zip(expected) {
        if e < 5.0 {
            po += o;
            pe += e;
        } else {
            chi += (o - e) * (o - e) / e;
            dof += 1;
        }
    }
    if pe >= 5.0 {
        chi += (po - pe) * (po - pe) / pe;
        dof += 1;
    } else {
        assert!(po <= 5.0 + 5.0 * pe, "{po} samples where {pe} expected");
    }
    (chi, dof.saturating_sub(1))
}

fn bound(dof: usize) -> f64 {
    dof as f64 + 6.0 * (2.0 * dof as f64).sqrt()
}

#[test]
fn lobe_sampling_matches_its_density() {
    for spread in [0.032f32, 0.16, 0.79, 2.0] {
        let lobe = Lobe::new(spread).unwrap();
        let (nc, np) = (20usize, 12usize);
        let c0 = (lobe.half_angle as f64).cos();
        let mut observed = vec![0.0; nc * np];
        for k in 0..SAMPLES {
            let d = lobe.sample(hash_unit(11, 2 * k), hash_unit(11, 2 * k + 1));
            let c = d.z as f64;
            let phi = (d.y as f64)
                .atan2(d.x as f64)
                .rem_euclid(std::f64::consts::TAU);
            let ic = (((c - c0) / (1.0 - c0)) * nc as f64)
                .floor()
                .clamp(0.0, nc as f64 - 1.0);
            let ip = (phi / std::f64::consts::TAU * np as f64)
                .floor()
                .min(np as f64 - 1.0);
            observed[ic as usize * np + ip as usize] += 1.0;
        }
        let expected = expected_counts(&lobe, c0, nc, np);
        let (chi, dof) = chi_square(&observed, &expected);
        assert!(
            chi < bound(dof),
            "spread {spread}: chi2 {chi:.1} with {dof} dof"
        );
        // The same test catches a slightly wrong lobe (a spread 2 % wider).
        let wrong = expected_counts(&Lobe::new(spread * 1.02).unwrap(), c0, nc, np);
        let (chi_wrong, _) = chi_square(&observed, &wrong);
        assert!(
            chi_wrong > bound(dof),
            "spread {spread}: a 2 % wider lobe passes ({chi_wrong:.1})"
        );
    }
}

/// `lobe`'s density integrated over (cos alpha, phi) cells of [c0, 1] x
/// [0, 2 pi) (midpoint rule in cos alpha, 200 sub-steps; exact in phi),
/// scaled to SAMPLES in all.
fn expected_counts(lobe: &Lobe, c0: f64, nc: usize, np: usize) -> Vec<f64> {
    let mut expected = vec![0.0; nc * np];
    for ic in 0..nc {
        let a = c0 + (1.0 - c0) * ic as f64 / nc as f64;
        let b = c0 + (1.0 - c0) * (ic + 1) as f64 / nc as f64;
        let steps = 200;
        let h = (b - a) / steps as f64;
        let mass: f64 = (0..steps)
            .map(|s| lobe.pdf(a + h * (s as f64 + 0.5)) * h)
            .sum::<f64>();
        for ip in 0..np {
            expected[ic * np + ip] = mass;
        }
    }
    let total: f64 = expected.iter().sum();
    expected
        .iter()
        .map(|e| e * SAMPLES as f64 / total)
        .collect()
}

#[test]
fn the_path_tracers_lobe_is_the_frustum_weight_table() {
    for spread in [0.16f32, 0.79, 1.5] {
        let lobe = Lobe::new(spread).unwrap();
        for res in [10u32, 15] {
            let table = WeightTable::new(lobe, res);
            let mut observed = vec![0.0; (res * res) as usize];
            for k in 0..SAMPLES {
                let d = lobe.sample(hash_unit(5, 2 * k), hash_unit(5, 2 * k + 1));
                let pixel = table.pixel_of(d).expect("the lobe lies inside its frustum");
                observed[pixel as usize] += 1.0;
            }
            let expected: Vec<f64> = table
                .weights
                .iter()
                .map(|&w| w as f64 * SAMPLES as f64)
                .collect();
            let (chi, dof) = chi_square(&observed, &expected);
            assert!(
                chi < bound(dof),
                "spread {spread} res {res}: chi2 {chi:.1} with {dof} dof"
            );
        }
    }
}
