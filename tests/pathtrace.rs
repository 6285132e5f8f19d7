//! The reference path tracer.
//!
//! - Cornell box against Mitsuba 3's 16384-spp reference: the clamped
//!   relative RMSE (reference noise removed) falls like 1/sqrt(spp) (the
//!   ratio between 16 and 64 spp within [1.7, 2.3]; measured 2.07), is
//!   below 14 % at 64 spp (measured 12.9 %; Mitsuba 12.8 %), and the floor's
//!   mean is within 1 % (measured 0.1 %).
//! - White furnace for every material: walls with rho = 0.5 emitting
//!   L_e = 0.5 make L = 1 everywhere, and lossless objects inside (a
//!   translucent sheet kd 0.4 + td 0.6, an ideal mirror ks 1, a glossy
//!   sheet ks 1 of spread 0.4, a glass sphere and a thin pane, both
//!   dielectric with Ks = Tf = 1) keep it so: the image mean is 1 within
//!   1 %.
//! - Deterministic for a seed; another seed gives other noise.

mod common;

use std::path::Path;

use common::{cornell_scene, data};
use twopass::base::image::{compare, masked_mean, read_pgm_mask};
use twopass::base::progress::Silent;
use twopass::render::pathtrace::{render, PathSettings};
use twopass::scene::file;
use twopass::{Camera, Image};

#[test]
fn cornell_box_converges_to_the_reference() {
    let scene = cornell_scene();
    let camera = Camera::load(&data("cornell").join("camera.json")).unwrap();
    let reference = Image::read(&data("cornell").join("reference.exr")).unwrap();
    let err = |spp| {
        let (img, rep) = render(
            &scene,
            &camera,
            &PathSettings {
                spp,
                ..Default::default()
            },
            &Silent,
        )
        .unwrap();
        assert_eq!(rep.spp, spp);
        (
            compare(&img, &reference, 0.00053)
                .unwrap()
                .rel_rmse_clamped_debiased,
            img,
        )
    };
    let (e16, _) = err(16);
    let (e64, img) = err(64);
    let ratio = e16 / e64;
    assert!(
        (1.7..2.3).contains(&ratio),
        "error ratio 16 -> 64 spp: {ratio} ({e16}, {e64})"
    );
    assert!(e64 < 0.14, "{e64}");
    let (_, _, mask) = read_pgm_mask(&data("cornell").join("floor_mask.pgm")).unwrap();
    let (a, b) = (masked_mean(&img, &mask), masked_mean(&reference, &mask));
    for c in 0..3 {
        assert!(
            (a[c] / b[c] - 1.0).abs() < 0.01,
            "floor band {c}: {}",
            a[c] / b[c]
        );
    }
}

/// Any sample count: 50 spp (not a square; a 7 x 7 grid plus one) falls
/// between the 16 and 64 spp errors as 1/sqrt(spp) predicts (the error
/// times sqrt(spp) within 15 % of 64 spp's), and the floor's mean is
/// within 1 % of Mitsuba's.
#[test]
fn a_non_square_sample_count_converges() {
    let scene = cornell_scene();
    let camera = Camera::load(&data("cornell").join("camera.json")).unwrap();
    let reference = Image::read(&data("cornell").join("reference.exr")).unwrap();
    let run = |spp| {
        let settings = PathSettings {
            spp,
            ..Default::default()
        };
        let (img, rep) = render(&scene, &camera, &settings, &Silent).unwrap();
        assert_eq!(rep.spp, spp);
        let e = compare(&img, &reference, 0.00053)
            .unwrap()
            .rel_rmse_clamped_debiased;
        (e, img)
    };
    let (e50, img) = run(50);
    let (e64, _) = run(64);
    let scaled = (e50 * 50f64.sqrt()) / (e64 * 64f64.sqrt());
    assert!(
        (0.85..1.15).contains(&scaled),
        "{e50} at 50 spp, {e64} at 64"
    );
    let (_, _, mask) = read_pgm_mask(&data("cornell").join("floor_mask.pgm")).unwrap();
    let (a, b) = (masked_mean(&img, &mask), masked_mean(&reference, &mask));
    for c in 0..3 {
        assert!(
            (a[c] / b[c] - 1.0).abs() < 0.01,
            "floor band {c}: {}",
            a[c] / b[c]
        );
    }
}

const FURNACE: &str = r#"
[camera]
eye = [0.5, 0.5, 0.05]
target = [0.5, 0.5, 1.0]
up = [0, 1, 0]
vfov_deg = 110
width = 48
height = 48
[materials.wall]
kd = 0.5
emission = 0.5
[materials.sheet]
kd = 0.4
td = 0.6
[materials.mirror]
kd = 0
ks = 1
spread = 0
two_sided = true
[[objects]]
box = { min = [0, 0, 0], max = [1, 1, 1], inward = true }
material = "wall"
[[objects]]
polygon = [[0.2, 0.2, 0.6], [0.6, 0.2, 0.6], [0.6, 0.6, 0.7], [0.2, 0.6, 0.7]]
material = "sheet"
[[objects]]
quad = { corner = [0.55, 0.3, 0.4], u = [0.3, 0, 0.1], v = [0, 0.4, 0] }
material = "mirror"
[materials.glossy]
kd = 0
ks = 1
spread = 0.4
two_sided = true
[materials.glass]
kd = 0
ks = 1
tf = 1
ior = 1.5
dielectric = true
[materials.pane]
kd = 0
ks = 1
tf = 1
ior = 1.5
dielectric = true
thin = true
[[objects]]
quad = { corner = [0.1, 0.7, 0.5], u = [0.3, 0, 0], v = [0, 0.1, 0.3] }
material = "glossy"
[[objects]]
sphere = { center = [0.7, 0.75, 0.6], radius = 0.12 }
material = "glass"
[[objects]]
quad = { corner = [0.15, 0.1, 0.35], u = [0, 0.3, 0], v = [0.3, 0, 0.1] }
material = "pane"
"#;

#[test]
fn white_furnace_holds_for_every_material() {
    let f = file::parse(FURNACE, Path::new("furnace.toml")).unwrap();
    let camera = f.camera.unwrap();
    let (img, _) = render(
        &f.scene,
        &camera,
        &PathSettings {
            spp: 32,
            ..Default::default()
        },
        &Silent,
    )
    .unwrap();
    let mean = img.mean();
    for c in 0..3 {
        assert!((mean[c] - 1.0).abs() < 0.01, "band {c}: {}", mean[c]);
    }
}

#[test]
fn path_tracing_is_deterministic_for_a_seed() {
    let f = file::parse(FURNACE, Path::new("furnace.toml")).unwrap();
    let mut camera = f.camera.unwrap();
    camera.width = 16;
    camera.height = 16;
    let s = PathSettings {
        spp: 4,
        ..Default::default()
    };
    let (a, _) = render(&f.scene, &camera, &s, &Silent).unwrap();
    let (b, _) = render(&f.scene, &camera, &s, &Silent).unwrap();
    assert_eq!(a, b);
    let (c, _) = render(&f.scene, &camera, &PathSettings { seed: 9, ..s }, &Silent).unwrap();
    assert_ne!(a, c);
}
