//! Quality per second on the Cornell box: for settings from coarse to fine,
//! wall time per stage and the clamped relative RMSE against the Mitsuba
//! reference (its own noise removed), as `shared/tools/metric.py` defines it.
//!
//!     cargo bench --bench cornell
//!
//! Figures go to BENCHMARKS.md. Times are in-process (scene load to written
//! EXR); `twopass render` adds about 2 ms of process start-up.

use std::path::Path;
use std::time::Instant;

use twopass::base::image::{compare, masked_mean, read_pgm_mask};
use twopass::base::progress::Silent;
use twopass::scene::settings::Settings;
use twopass::{Camera, Image, Scene, Solution};

struct Setting {
    name: &'static str,
    patch: Option<f32>,
    element: Option<f32>,
    resolution: u32,
    adaptive: u32,
    threshold: f32,
}

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cornell");
    let camera = Camera::load(&dir.join("camera.json")).unwrap();
    let reference = Image::read(&dir.join("reference.exr")).unwrap();
    let (_, _, mask) = read_pgm_mask(&dir.join("floor_mask.pgm")).unwrap();
    let floor_ref = masked_mean(&reference, &mask);
    let out = std::env::temp_dir().join("twopass-bench-cornell.exr");
    let s = |name, patch, element, resolution, adaptive, threshold| Setting {
        name,
        patch,
        element,
        resolution,
        adaptive,
        threshold,
    };
    let settings = [
        s("coarse", None, Some(40.0), 64, 0, 0.25),
        s("default", None, None, 100, 0, 0.25),
        s("fine", Some(50.0), None, 100, 0, 0.25),
        s("finer", Some(40.0), Some(15.0), 100, 0, 0.25),
        s("adapt", Some(50.0), Some(42.0), 100, 3, 0.05),
        s("adapt-2", Some(40.0), Some(30.0), 100, 3, 0.04),
        s("finest", Some(30.0), Some(10.0), 150, 0, 0.25),
    ];
    println!(
        "{:<8} {:>8} {:>8} {:>5} {:>7} {:>8} {:>7} {:>7} {:>7} {:>8} {:>9} {:>7}",
        "setting",
        "elements",
        "patches",
        "res",
        "mesh s",
        "ff s",
        "solve s",
        "image s",
        "write s",
        "total s",
        "rmse_cd %",
        "floor"
    );
    for s in &settings {
        // Best of three runs: machines are noisy.
        let mut best: Option<(f64, String)> = None;
        for _ in 0..3 {
            let t0 = Instant::now();
            let scene = Scene::load_obj_dir(&dir).unwrap();
            let mut cfg = Settings::default();
            cfg.mesh.max_patch_size = s.patch;
            cfg.mesh.max_element_size = s.element;
            cfg.hemicube.resolution = s.resolution;
            cfg.mesh.adaptive_passes = s.adaptive;
            cfg.mesh.adaptive_threshold = s.threshold;
            let sol = Solution::compute(&scene, &cfg, &Silent).unwrap();
            let (img, rr) =
                twopass::render::postprocess::render(&sol, &camera, &cfg.render, &Silent).unwrap();
            let tw = Instant::now();
            img.write(&out, 0.0).unwrap();
            let write = tw.elapsed().as_secs_f64();
            let total = t0.elapsed().as_secs_f64();
            let m = compare(&img, &reference, 0.00053).unwrap();
            let floor = masked_mean(&img, &mask);
            let r = sol.report();
            let h = r.hemicube().expect("the hemi-cube preprocess");
            let line = format!(
                "{:<8} {:>8} {:>8} {:>5} {:>7.3} {:>8.3} {:>7.3} {:>7.3} {:>7.3} {:>8.3} {:>9.2} {:>7.4}",
                s.name,
                r.n_elements,
                r.n_patches,
                s.resolution,
                r.seconds_mesh,
                h.seconds_form_factors,
                h.seconds_solve,
                rr.seconds,
                write,
                total,
                100.0 * m.rel_rmse_clamped_debiased,
                floor[0] / floor_ref[0]
            );
            if best.as_ref().is_none_or(|(t, _)| total < *t) {
                best = Some((total, line));
            }
        }
        println!("{}", best.unwrap().1);
    }
    let _ = std::fs::remove_file(&out);
}
