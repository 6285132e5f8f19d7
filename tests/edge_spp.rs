//! `--edge-spp` (`RenderSettings::edge_spp`): pixels on an emitter's
//! outline are rendered again with more samples, because there a pixel's
//! true value jumps from the wall's to the lamp's (above 1 in the clamped
//! metrics) and a few samples land it far off.
//!
//! On the Cornell box at 64 x 64 with 16 samples a pixel: against a
//! reference of 1024 samples everywhere, the outline pixels' error falls as
//! edge_spp grows (0, 64, 256, 1024: measured 0.357, 0.349, 0.0078,
//! 0.0048; the reference is 4 x 4 finer pixels at 256 samples averaged,
//! a sample grid independent of the renders'), every other pixel is
//! bitwise what edge_spp 0 gives, only pixels among the reported refined
//! ones change, the same ones whatever the count, and edge_spp 0 (or any
//! count not above spp) refines nothing.

mod common;

use common::{cornell_scene, data};
use twopass::base::progress::Silent;
use twopass::scene::settings::{RenderSettings, Settings};
use twopass::{Camera, Image, Solution};

fn render(sol: &Solution, camera: &Camera, spp: u32, edge_spp: u32) -> (Image, usize, u32) {
    let settings = RenderSettings {
        spp,
        edge_spp,
        ..Default::default()
    };
    let (img, report) =
        twopass::render::postprocess::render(sol, camera, &settings, &Silent).unwrap();
    (img, report.refined_pixels, report.edge_spp)
}

#[test]
fn more_edge_samples_lower_the_outline_error_and_touch_nothing_else() {
    let mut camera = Camera::load(&data("cornell").join("camera.json")).unwrap();
    camera.resize(Some(64), Some(64));
    let sol = Solution::compute(&cornell_scene(), &Settings::default(), &Silent).unwrap();
    // The reference: 4 x 4 finer pixels at 256 samples, averaged: 4096
    // samples a pixel on a grid that shares no position with the renders'.
    let mut fine_camera = camera.clone();
    fine_camera.resize(Some(256), Some(256));
    let (fine, ..) = render(&sol, &fine_camera, 256, 0);
    let mut reference = Image::new(64, 64);
    for y in 0..64 {
        for x in 0..64 {
            let mut sum = [0f32; 3];
            for j in 0..4 {
                for i in 0..4 {
                    let p = fine.get(4 * x + i, 4 * y + j);
                    for c in 0..3 {
                        sum[c] += p[c] / 16.0;
                    }
                }
            }
            reference.set(x, y, twopass::base::color::Rgb::new(sum[0], sum[1], sum[2]));
        }
    }
    let (base, refined0, reported0) = render(&sol, &camera, 16, 0);
    assert_eq!((refined0, reported0), (0, 0), "edge_spp 0 refines nothing");
    // Not above spp: nothing either, bitwise the same image.
    let (same, refined_eq, _) = render(&sol, &camera, 16, 16);
    assert_eq!(refined_eq, 0);
    assert_eq!(same.pixels(), base.pixels());
    let (w, h) = (base.width(), base.height());
    let mut outline: Vec<(u32, u32)> = Vec::new();
    let mut refined_counts = Vec::new();
    let mut images = Vec::new();
    for edge_spp in [64u32, 256, 1024] {
        let (img, refined, reported) = render(&sol, &camera, 16, edge_spp);
        assert_eq!(reported, edge_spp);
        // The pixels that changed are among the refined ones; the rest is
        // bitwise edge_spp 0's image.
        let changed: Vec<(u32, u32)> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| img.get(x, y) != base.get(x, y))
            .collect();
        assert!(
            !changed.is_empty() && changed.len() <= refined,
            "{edge_spp}: {} changed, {refined} refined",
            changed.len()
        );
        outline.extend(changed);
        refined_counts.push(refined);
        images.push(img);
    }
    outline.sort_unstable();
    outline.dedup();
    // The outline comes from the first pass: the same pixels whatever the count.
    assert!(
        refined_counts.iter().all(|&r| r == refined_counts[0]),
        "{refined_counts:?}"
    );
    assert!(outline.len() <= refined_counts[0] && refined_counts[0] < (w * h / 20) as usize);
    // Clamped RMSE over the outline pixels (green band), as the metrics clamp.
    let rmse = |img: &Image| -> f64 {
        let se: f64 = outline
            .iter()
            .map(|&(x, y)| {
                let a = img.get(x, y).g().clamp(0.0, 1.0);
                let b = reference.get(x, y).g().clamp(0.0, 1.0);
                ((a - b) as f64).powi(2)
            })
            .sum();
        (se / outline.len() as f64).sqrt()
    };
    let mut figures = vec![rmse(&base)];
    figures.extend(images.iter().map(rmse));
    eprintln!(
        "{} outline pixels ({} refined); their clamped RMSE at edge_spp 0, 64, 256, 1024: {figures:.5?}",
        outline.len(),
        refined_counts[0]
    );
    // Measured 0.357, 0.349, 0.0078, 0.0048. The lamp is an axis-aligned
    // rectangle, so along each of its edges the outline crosses every
    // pixel at the same offset and a grid's error there is systematic: its
    // far edge covers the last 1/16 of pixel row 7 (0.81 in the
    // reference), which the 4 x 4 and 8 x 8 grids both miss (0.066), and
    // 16 x 16 catches. Bounds: each count lower than the one before, 256
    // below a tenth of 0.
    assert!(figures.windows(2).all(|p| p[1] < p[0]), "{figures:?}");
    assert!(figures[2] < 0.1 * figures[0], "{figures:?}");
}

/// The flag end to end: `--edge-spp 0` reports no edge pixels, 256 some,
/// and only pixels among those differ; a count that is not a perfect
/// square is refused, naming the setting, with no image written.
#[test]
fn the_edge_spp_flag_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let scene = data("cornell");
    let run = |edge_spp: &str, out: &std::path::Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_twopass"))
            .arg("render")
            .arg(&scene)
            .arg("--camera")
            .arg(scene.join("camera.json"))
            .args([
                "--width",
                "32",
                "--height",
                "32",
                "--spp",
                "16",
                "--edge-spp",
                edge_spp,
            ])
            .arg("-o")
            .arg(out)
            .output()
            .unwrap()
    };
    // "... (N edge pixels) ..." in the summary.
    let edge_pixels = |o: &std::process::Output| -> usize {
        let text =
            String::from_utf8_lossy(&o.stderr).to_string() + &String::from_utf8_lossy(&o.stdout);
        let at = text
            .find(" edge pixels)")
            .expect("the summary names the edge pixels");
        let start = text[..at].rfind('(').unwrap() + 1;
        text[start..at].parse().unwrap()
    };
    let (off, on) = (dir.path().join("off.exr"), dir.path().join("on.exr"));
    let (a, b) = (run("0", &off), run("256", &on));
    assert!(a.status.success() && b.status.success());
    let (n_off, n_on) = (edge_pixels(&a), edge_pixels(&b));
    assert_eq!(n_off, 0);
    assert!(n_on > 0, "{n_on}");
    let (ia, ib) = (Image::read(&off).unwrap(), Image::read(&on).unwrap());
    let differ = ia
        .pixels()
        .iter()
        .zip(ib.pixels())
        .filter(|(p, q)| p != q)
        .count();
    assert!(
        differ > 0 && differ <= n_on,
        "{differ} pixels differ, {n_on} refined"
    );
    let bad = dir.path().join("bad.exr");
    let c = run("10", &bad);
    let err = String::from_utf8_lossy(&c.stderr);
    assert!(!c.status.success() && err.contains("edge_spp"), "{err}");
    assert!(!bad.exists(), "no partial output");
}
