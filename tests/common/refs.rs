//! The comparison of our renders of an example scene with a Mitsuba 3
//! reference (issue 12), shared by `tests/specular_refs.rs` and
//! `tests/translucent_refs.rs`.
//!
//! Figures: the clamped relative RMSE with the reference's own noise
//! removed in quadrature (`image::compare`), the relative L1 difference
//! of 4 x 4 pixel bins (sum |a - b| / sum b over bins and bands: the path
//! tracer's noise averages down), and the mean over named image regions
//! per band.

use std::path::Path;

use twopass::base::image::{compare, masked_mean};
use twopass::base::progress::Silent;
use twopass::render::pathtrace::{self, PathSettings};
use twopass::scene::file;
use twopass::{Image, Solution};

/// An example's scene file (`examples/<file>`, e.g. "glass/scene.toml"), its
/// text passed through `edit`, and its camera at `size` (width, height).
pub fn example(
    file: &str,
    size: (u32, u32),
    edit: impl Fn(String) -> String,
) -> (file::SceneFile, twopass::Camera) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(file);
    let text = edit(std::fs::read_to_string(&path).unwrap());
    let f = file::parse(&text, &path).unwrap();
    let mut camera = f.camera.clone().unwrap();
    (camera.width, camera.height) = size;
    (f, camera)
}

/// The two-pass render of an example ([`example`]) with the scene file's
/// settings.
pub fn two_pass(file: &str, size: (u32, u32), edit: impl Fn(String) -> String) -> Image {
    let (f, camera) = example(file, size, edit);
    let solution = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
    twopass::render::postprocess::render(&solution, &camera, &f.settings.render, &Silent)
        .unwrap()
        .0
}

/// Both renders of an example ([`example`]): (two-pass, path tracer at
/// `spp`).
pub fn renders(
    file: &str,
    size: (u32, u32),
    spp: u32,
    edit: impl Fn(String) -> String + Copy,
) -> (Image, Image) {
    let tp = two_pass(file, size, edit);
    let (f, camera) = example(file, size, edit);
    let ps = PathSettings {
        spp,
        ..Default::default()
    };
    let (pt, _) = pathtrace::render(&f.scene, &camera, &ps, &Silent).unwrap();
    (tp, pt)
}

/// Relative L1 difference of 4 x 4 bins.
pub fn binned_l1(test: &Image, reference: &Image) -> f64 {
    let (w, h) = (reference.width(), reference.height());
    let (mut diff, mut total) = (0.0, 0.0);
    for by in 0..h / 4 {
        for bx in 0..w / 4 {
            for c in 0..3 {
                let (mut a, mut b) = (0.0, 0.0);
                for y in by * 4..by * 4 + 4 {
                    for x in bx * 4..bx * 4 + 4 {
                        a += test.get(x, y).0[c] as f64;
                        b += reference.get(x, y).0[c] as f64;
                    }
                }
                diff += (a - b).abs();
                total += b;
            }
        }
    }
    diff / total
}

/// Pixels of rows `y0..y1`, columns `x0..x1` of a `w` x `h` image.
pub fn rect_in(w: u32, h: u32, x0: u32, x1: u32, y0: u32, y1: u32) -> Vec<bool> {
    (0..w * h)
        .map(|i| (y0..y1).contains(&(i / w)) && (x0..x1).contains(&(i % w)))
        .collect()
}

/// Bounds of [`check`]: the debiased clamped relative RMSE, the binned L1.
pub struct Bounds {
    pub rmse: f64,
    pub l1: f64,
    /// Per region: ours / theirs - 1 inside (lo, hi) in every band.
    pub regions: Vec<(f64, f64)>,
}

/// Symmetric region bounds.
pub fn sym(b: &[f64]) -> Vec<(f64, f64)> {
    b.iter().map(|&b| (-b, b)).collect()
}

/// Compares `img` with `reference` and returns a line of figures, or the
/// line as an error when a bound fails (the image is then written to
/// target/test-evidence).
pub fn check(
    label: &str,
    img: &Image,
    reference: &Image,
    noise: f64,
    regions: &[(&str, Vec<bool>)],
    b: &Bounds,
) -> Result<String, String> {
    let m = compare(img, reference, noise).unwrap();
    let l1 = binned_l1(img, reference);
    let mut ok = m.rel_rmse_clamped_debiased < b.rmse && l1 < b.l1;
    let mut line = format!(
        "{label}: clamped rel RMSE {:.4} (debiased {:.4}), binned L1 {l1:.4}",
        m.rel_rmse_clamped, m.rel_rmse_clamped_debiased
    );
    for ((name, mask), bound) in regions.iter().zip(&b.regions) {
        let (a, r) = (masked_mean(img, mask), masked_mean(reference, mask));
        let ratio: Vec<f64> = a.iter().zip(&r).map(|(a, r)| a / r - 1.0).collect();
        ok &= ratio.iter().all(|d| bound.0 < *d && *d < bound.1);
        line += &format!(
            ", {name} {:+.4} {:+.4} {:+.4}",
            ratio[0], ratio[1], ratio[2]
        );
    }
    eprintln!("{line}");
    if ok {
        return Ok(line);
    }
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/test-evidence");
    std::fs::create_dir_all(&out).unwrap();
    img.write(&out.join(format!("{}.exr", label.replace(' ', "-"))), 0.0)
        .unwrap();
    Err(line)
}
