//! `compare --noise` (`image::compare`'s debiasing): a reference with noise
//! of its own inflates the measured error, mse(test, noisy) = mse(test,
//! clean) + sigma^2 for zero-mean noise of deviation sigma independent of
//! the test's error (and no clamping); removing sigma^2 in quadrature
//! recovers the error against the clean image.
//!
//! Here: a clean 256 x 256 image (values 0.17 to 0.83 with the ripple, so
//! clamping to [0, 1] is 3.4 sigma away at the largest noise), a test image with a known error (a
//! sinusoidal ripple, RMS 0.0212) and a reference with seeded Gaussian
//! noise of known sigma (Box-Muller), debiased by the noise's own clamped
//! RMSE against the clean image (what the flag is defined as). What is left
//! is the cross term 2 d n, of spread 2 d sigma / sqrt(N) on the mse (N =
//! 196 608 values): one standard deviation is 0.1 % to 0.5 % of the RMSE
//! for the sigmas used (0.01 to 0.05); the bound is 1.5 % (measured +0.08,
//! +0.18, +0.34 %). Without the debiasing the figure is sqrt(e^2 + (sigma /
//! mean)^2), 11 % to 2.6x too large, which the test checks as well (2 %).
//! End to end, `twopass compare --noise` gives the same, and refuses a
//! negative, NaN or infinite noise (a negative one used to act as its
//! absolute value, NaN as 0).

use std::process::Command;

use twopass::base::color::Rgb;
use twopass::base::image::compare;
use twopass::base::math::hash_unit;
use twopass::Image;

const W: u32 = 256;

fn clean() -> Image {
    let mut img = Image::new(W, W);
    for y in 0..W {
        for x in 0..W {
            let (u, v) = (x as f32 / W as f32, y as f32 / W as f32);
            img.set(x, y, Rgb::new(0.2 + 0.6 * u, 0.2 + 0.6 * v, 0.5));
        }
    }
    img
}

/// The clean image with a ripple of amplitude 0.03 (RMS 0.03 / sqrt 2).
fn rippled(clean: &Image) -> Image {
    let mut img = clean.clone();
    for y in 0..W {
        for x in 0..W {
            let d = 0.03 * ((x as f32 * 0.37 + y as f32 * 0.11).sin());
            let p = img.get(x, y);
            img.set(x, y, Rgb::new(p.r() + d, p.g() - d, p.b() + d));
        }
    }
    img
}

/// The clean image plus Gaussian noise of deviation `sigma`, seeded.
fn noisy(clean: &Image, sigma: f64, seed: u64) -> Image {
    let mut img = clean.clone();
    let mut k = 0u64;
    let mut gauss = || {
        let (u1, u2) = (hash_unit(seed, k) as f64, hash_unit(seed, k + 1) as f64);
        k += 2;
        (-2.0 * (1.0 - u1).ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    };
    for y in 0..W {
        for x in 0..W {
            let p = img.get(x, y);
            let mut n = || (gauss() * sigma) as f32;
            img.set(x, y, Rgb::new(p.r() + n(), p.g() + n(), p.b() + n()));
        }
    }
    img
}

#[test]
fn debiasing_recovers_the_error_against_the_clean_reference() {
    let clean = clean();
    let test = rippled(&clean);
    let truth = compare(&test, &clean, 0.0).unwrap().rel_rmse_clamped;
    // The known error: RMS 0.03 / sqrt(2) over the bands, mean 0.5.
    assert!((truth - 0.0212 / 0.5).abs() < 0.02 * truth, "{truth}");
    for (sigma, seed) in [(0.01, 1u64), (0.02, 2), (0.05, 3)] {
        let reference = noisy(&clean, sigma, seed);
        // The noise as generated: its own clamped RMSE against the clean.
        let measured = compare(&reference, &clean, 0.0).unwrap().rmse_clamped;
        assert!(
            (measured - sigma).abs() < 0.01 * sigma,
            "{sigma}: {measured}"
        );
        // Debiased by that (the flag's definition: the reference's own
        // clamped RMSE against the truth); the nominal sigma differs from it
        // by sigma sqrt(2 / N) / 2, which at 0.05 alone moves the figure by 1 %.
        let m = compare(&test, &reference, measured).unwrap();
        let (debiased, raw) = (m.rel_rmse_clamped_debiased, m.rel_rmse_clamped);
        eprintln!(
            "sigma {sigma}: against the clean {truth:.5}, debiased {debiased:.5} ({:+.2} %), raw {raw:.5}",
            (debiased / truth - 1.0) * 100.0
        );
        assert!(
            (debiased - truth).abs() < 0.015 * truth,
            "{sigma}: {debiased} vs {truth}"
        );
        // Without the debiasing, the noise adds in quadrature (mean 0.5).
        let inflated = (truth * truth + (sigma / 0.5).powi(2)).sqrt();
        assert!(
            (raw - inflated).abs() < 0.02 * inflated,
            "{sigma}: raw {raw} vs {inflated}"
        );
    }
}

#[test]
fn the_noise_flag_debiases_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let clean = clean();
    let (test, reference) = (rippled(&clean), noisy(&clean, 0.02, 2));
    let (t, r) = (dir.path().join("test.exr"), dir.path().join("ref.exr"));
    test.write(&t, 0.0).unwrap();
    reference.write(&r, 0.0).unwrap();
    let truth = compare(&test, &clean, 0.0).unwrap().rel_rmse_clamped;
    let run = |noise: &str| -> serde_json::Value {
        let out = Command::new(env!("CARGO_BIN_EXE_twopass"))
            .args(["compare", "--json", "--noise", noise])
            .arg(&t)
            .arg(&r)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let with = run("0.02")["rel_rmse_clamped_debiased"].as_f64().unwrap();
    let without = run("0")["rel_rmse_clamped_debiased"].as_f64().unwrap();
    eprintln!("CLI: --noise 0.02 {with:.5}, --noise 0 {without:.5}, clean {truth:.5}");
    assert!((with - truth).abs() < 0.015 * truth, "{with} vs {truth}");
    assert!(without > 1.3 * truth, "{without}");
    // A noise larger than the whole error leaves 0, not NaN.
    assert_eq!(run("1")["rel_rmse_clamped_debiased"].as_f64(), Some(0.0));
    // A negative, NaN or non-numeric noise is refused, naming the flag.
    for bad in ["-0.1", "nan", "inf", "abc"] {
        let out = Command::new(env!("CARGO_BIN_EXE_twopass"))
            .arg("compare")
            .arg(format!("--noise={bad}"))
            .arg(&t)
            .arg(&r)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains("--noise"),
            "{bad}: {err}"
        );
        assert!(out.stdout.is_empty(), "{bad}: no figures printed");
    }
}
