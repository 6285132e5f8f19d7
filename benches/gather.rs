//! Rays per second of the ray-cast preprocess on a real model: Sibenik
//! (`examples/sibenik`, 75 284 triangles) solved at the defaults, best of
//! `N` runs (default 2), one line per stage: rays cast, seconds, rays per
//! second and per thread. The final gather is most of the preprocess
//! (about three quarters on Sibenik); its rays per second per thread are
//! the figure issue 19 asks to triple (its shading included, as counted
//! here: each gather ray's landing is looked up and interpolated).
//!
//!     cargo bench --bench gather            # best of 2
//!     cargo bench --bench gather -- 5       # best of 5

use std::path::Path;

use twopass::base::progress::Silent;
use twopass::scene::file;
use twopass::scene::settings::Method;
use twopass::Solution;

fn main() {
    let runs: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(2);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/sibenik/scene.toml");
    let mut f = file::load(&path).expect("examples/sibenik/scene.toml loads");
    f.settings.solver.method = Method::Raycast;
    let threads = rayon::current_num_threads();
    let mut best: Option<twopass::radiosity::report::RaycastReport> = None;
    for _ in 0..runs {
        let sol = Solution::compute(&f.scene, &f.settings, &Silent).expect("solves");
        let r = sol
            .report()
            .raycast()
            .expect("the ray-cast preprocess")
            .clone();
        if best
            .as_ref()
            .is_none_or(|b| r.seconds_gather < b.seconds_gather)
        {
            best = Some(r);
        }
    }
    let r = best.expect("at least one run");
    println!("Sibenik, ray-cast preprocess at the defaults, {threads} threads, best of {runs}");
    println!(
        "{:<10} {:>12} {:>9} {:>12} {:>16}",
        "stage", "rays", "seconds", "M rays/s", "M rays/s/thread"
    );
    for (stage, rays, s) in [
        ("transport", r.transport_rays, r.seconds_transport),
        ("direct", r.shadow_rays, r.seconds_direct),
        ("gather", r.gather_rays, r.seconds_gather),
    ] {
        let rate = rays as f64 / s.max(1e-9) * 1e-6;
        println!(
            "{stage:<10} {rays:>12} {s:>9.2} {rate:>12.3} {:>16.3}",
            rate / threads as f64
        );
    }
}
