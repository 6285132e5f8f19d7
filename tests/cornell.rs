//! The Cornell box against the Mitsuba 3 path-traced reference
//! (`tests/data/cornell/reference.exr`, 16384 spp; its own clamped noise,
//! 0.00053, is removed in quadrature as `shared/scenes/cornell/README.md`
//! explains).
//!
//! Bounds, at the default settings: clamped relative RMSE against the truth
//! below 4 % (measured 3.2 %; converged mesh radiosity with exact factors
//! reaches 3.7 % at this element count by the README's table), and the mean
//! radiance of the floor region within 2 % of the reference in every band
//! (measured +0.4 %). On failure the image is kept in
//! `target/test-evidence/cornell.exr`.

mod common;

use common::{cornell_scene, data};
use twopass::base::image::{compare, masked_mean, read_pgm_mask};
use twopass::base::progress::Silent;
use twopass::scene::settings::Settings;
use twopass::{Camera, Image, Solution};

#[test]
fn cornell_box_matches_the_path_traced_reference() {
    let dir = data("cornell");
    let scene = cornell_scene();
    let camera = Camera::load(&dir.join("camera.json")).unwrap();
    let settings = Settings::default();
    let solution = Solution::compute(&scene, &settings, &Silent).unwrap();
    let (image, _) =
        twopass::render::postprocess::render(&solution, &camera, &settings.render, &Silent)
            .unwrap();
    let reference = Image::read(&dir.join("reference.exr")).unwrap();
    let m = compare(&image, &reference, 0.00053).unwrap();
    let (w, h, mask) = read_pgm_mask(&dir.join("floor_mask.pgm")).unwrap();
    assert_eq!((w, h), (image.width(), image.height()));
    let (ours, theirs) = (masked_mean(&image, &mask), masked_mean(&reference, &mask));
    let ratio: Vec<f64> = ours.iter().zip(&theirs).map(|(a, b)| a / b).collect();
    let ok = m.rel_rmse_clamped_debiased < 0.04 && ratio.iter().all(|r| (r - 1.0).abs() < 0.02);
    if !ok {
        let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/test-evidence");
        std::fs::create_dir_all(&out).unwrap();
        image.write(&out.join("cornell.exr"), 0.0).unwrap();
    }
    assert!(
        ok,
        "clamped relative RMSE {:.4} (debiased {:.4}), floor ratio {ratio:?}",
        m.rel_rmse_clamped, m.rel_rmse_clamped_debiased
    );
}
