//! The cost of specular-to-diffuse transfer: the mirror room
//! (`examples/mirror-room`, the Cornell box with a mirror on the back wall)
//! with a second mirror on the right wall, solved with 0, 1 and 2 mirror
//! bounces. Each hemi-cube that sees a mirror
//! draws the scene once more per window on the path.
//!
//!     cargo bench --bench mirrors

use std::path::Path;

use twopass::base::progress::Silent;
use twopass::scene::file;
use twopass::Solution;

fn main() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/mirror-room/scene.toml");
    // A second mirror on the right (green) wall, facing the first, so depth
    // 2 has mirrors in mirrors to follow.
    let text = std::fs::read_to_string(&path).unwrap()
        + "\n[[objects]]\nname = \"mirror2\"\nquad = { corner = [1.5, 60, 100], u = [0, 380, 0], v = [0, 0, 380] }\nmaterial = \"mirror\"\n";
    let f = file::parse(&text, &path).unwrap();
    println!(
        "{:>6} {:>9} {:>8} {:>16} {:>8} {:>7} {:>22}",
        "depth",
        "elements",
        "patches",
        "form factors s",
        "solve s",
        "shots",
        "window factors stored"
    );
    for depth in 0..=2 {
        let mut s = f.settings;
        s.hemicube.mirror_depth = depth;
        let mut best: Option<Solution> = None;
        for _ in 0..3 {
            let sol = Solution::compute(&f.scene, &s, &Silent).unwrap();
            if best
                .as_ref()
                .is_none_or(|b| ff_seconds(&sol) < ff_seconds(b))
            {
                best = Some(sol);
            }
        }
        let best = best.unwrap();
        let (r, h) = (best.report(), best.report().hemicube().unwrap());
        println!(
            "{:>6} {:>9} {:>8} {:>16.3} {:>8.3} {:>7} {:>22}",
            depth,
            r.n_elements,
            r.n_patches,
            h.seconds_form_factors,
            h.seconds_solve,
            r.solve.shots,
            h.n_window_factors
        );
    }
}

/// The hemi-cube preprocess's form-factor seconds of `sol`.
fn ff_seconds(sol: &Solution) -> f64 {
    sol.report()
        .hemicube()
        .map_or(f64::INFINITY, |h| h.seconds_form_factors)
}
