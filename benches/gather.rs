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
//!
//! `-- rays [N]` measures the gather's ray casting alone (no shading), on
//! one thread: 256 stratified cosine rays from every 8th vertex of
//! Sibenik's mesh, closest hits by `Bvh::intersect`, best of N rounds
//! (default 5): the traversal's share of the gather figure.

use std::path::Path;

use std::time::Instant;

use twopass::base::math::{cosine_hemisphere, hash_unit, Frame, Vec3};
use twopass::base::progress::Silent;
use twopass::scene::file;
use twopass::scene::settings::Method;
use twopass::visibility::accel::Bvh;
use twopass::Mesh;
use twopass::Solution;

fn main() {
    let runs: Option<usize> = std::env::args().skip(1).find_map(|a| a.parse().ok());
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/sibenik/scene.toml");
    let mut f = file::load(&path).expect("examples/sibenik/scene.toml loads");
    if std::env::args().any(|a| a == "rays") {
        return rays(&f, runs.unwrap_or(5));
    }
    let runs = runs.unwrap_or(2);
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

/// Rays per receiver, as the gather's default (16 x 16 strata).
const GATHER_RAYS: u64 = 256;

/// The gather's ray casting alone: single rays against bundles.
fn rays(f: &file::SceneFile, rounds: usize) {
    let mesh = Mesh::build(&f.scene, &f.settings.mesh).expect("meshes");
    let (tris, _) = mesh.front_triangles();
    let ids: Vec<u32> = (0..tris.len() as u32).collect();
    let bvh = Bvh::build(&tris, &ids);
    let eps = mesh.diagonal() * 1e-5;
    let receivers: Vec<(Vec3, Vec<Vec3>)> = (0..mesh.n_vertices())
        .step_by(8)
        .map(|v| {
            let n = mesh.normals()[v];
            let frame = Frame::from_normal(n);
            let dirs = (0..GATHER_RAYS)
                .map(|k| {
                    let a = ((k % 16) as f32 + hash_unit(v as u64, 2 * k)) / 16.0;
                    let b = ((k / 16) as f32 + hash_unit(v as u64, 2 * k + 1)) / 16.0;
                    frame.to_world(cosine_hemisphere(a, b))
                })
                .collect();
            (mesh.positions()[v] + n * (2.0 * eps), dirs)
        })
        .collect();
    let n_rays = receivers.len() as u64 * GATHER_RAYS;
    let mut single = vec![None; n_rays as usize];
    let mut best_single = f64::INFINITY;
    for _ in 0..rounds {
        let t = Instant::now();
        for ((o, dirs), out) in receivers
            .iter()
            .zip(single.chunks_mut(GATHER_RAYS as usize))
        {
            for (d, h) in dirs.iter().zip(out) {
                *h = bvh.intersect(*o, *d, 0.0, f32::INFINITY);
            }
        }
        best_single = best_single.min(t.elapsed().as_secs_f64());
    }
    let hits = single.iter().filter(|h| h.is_some()).count();
    println!(
        "Sibenik, {} triangles, {} receivers x {GATHER_RAYS} rays ({hits} hit), one thread, best of {rounds}",
        tris.len(),
        receivers.len()
    );
    println!(
        "closest hits {best_single:.3} s, {:.3} M rays/s",
        n_rays as f64 / best_single * 1e-6
    );
}
