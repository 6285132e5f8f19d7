//! Time to quality on the Cornell box, both methods in the same run: wall
//! time (scene load to image) and the clamped relative RMSE against the
//! Mitsuba reference (its noise removed), for the two-pass method at
//! settings from coarse to fine and for the path tracer from 4 to 256 spp.
//!
//!     cargo bench --bench quality
//!
//! It also writes the table to `target/quality.csv`; the plot:
//!
//!     cargo run --release --manifest-path bench/plot/Cargo.toml -- \
//!         target/quality.csv docs/images/quality.png

use std::path::Path;
use std::time::Instant;

use twopass::base::image::compare;
use twopass::base::progress::Silent;
use twopass::render::pathtrace::{self, PathSettings};
use twopass::scene::settings::Settings;
use twopass::{Camera, Image, Scene, Solution};

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cornell");
    let camera = Camera::load(&dir.join("camera.json")).unwrap();
    let reference = Image::read(&dir.join("reference.exr")).unwrap();
    println!(
        "{:<10} {:<36} {:>9} {:>10}",
        "method", "setting", "seconds", "error %"
    );
    let mut csv = String::from("method,setting,seconds,error_percent\n");
    // (name, patch size, element size, adaptive passes, threshold)
    type Setting = (&'static str, Option<f32>, Option<f32>, u32, f32);
    let twopass_settings: [Setting; 5] = [
        ("coarse", None, Some(40.0), 0, 0.25),
        ("default", None, None, 0, 0.25),
        ("patch 50", Some(50.0), None, 0, 0.25),
        ("adaptive", Some(40.0), Some(30.0), 3, 0.04),
        ("patch 30, element 10", Some(30.0), Some(10.0), 0, 0.25),
    ];
    for (name, patch, element, adaptive, threshold) in twopass_settings {
        let t = Instant::now();
        let scene = Scene::load_obj_dir(&dir).unwrap();
        let mut s = Settings::default();
        s.mesh.max_patch_size = patch;
        s.mesh.max_element_size = element;
        s.mesh.adaptive_passes = adaptive;
        s.mesh.adaptive_threshold = threshold;
        let sol = Solution::compute(&scene, &s, &Silent).unwrap();
        let (img, _) =
            twopass::render::postprocess::render(&sol, &camera, &s.render, &Silent).unwrap();
        let secs = t.elapsed().as_secs_f64();
        let e = compare(&img, &reference, 0.00053)
            .unwrap()
            .rel_rmse_clamped_debiased;
        println!(
            "{:<10} {:<36} {:>9.3} {:>10.2}",
            "two-pass",
            name,
            secs,
            100.0 * e
        );
        csv += &format!(
            "two-pass,{},{secs:.4},{:.4}\n",
            name.replace(',', ";"),
            100.0 * e
        );
    }
    for spp in [4, 16, 64, 256] {
        let t = Instant::now();
        let scene = Scene::load_obj_dir(&dir).unwrap();
        let (img, _) = pathtrace::render(
            &scene,
            &camera,
            &PathSettings {
                spp,
                ..Default::default()
            },
            &Silent,
        )
        .unwrap();
        let secs = t.elapsed().as_secs_f64();
        let e = compare(&img, &reference, 0.00053)
            .unwrap()
            .rel_rmse_clamped_debiased;
        println!(
            "{:<10} {:<36} {:>9.3} {:>10.2}",
            "pathtrace",
            format!("{spp} spp"),
            secs,
            100.0 * e
        );
        csv += &format!("path tracer,{spp} spp,{secs:.4},{:.4}\n", 100.0 * e);
    }
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/quality.csv");
    std::fs::write(&out, csv).unwrap();
    println!("wrote {}", out.display());
}
