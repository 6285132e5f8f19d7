//! BVH ray casting: build time and closest-hit rays per second on the
//! Cornell box meshed to about 1k, 10k and 100k triangles, rays from the
//! camera through jittered pixel positions (all threads).
//!
//!     cargo bench --bench accel

use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;
use twopass::base::math::hash_unit;
use twopass::scene::settings::MeshSettings;
use twopass::visibility::accel::Bvh;
use twopass::{Camera, Mesh, Scene};

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cornell");
    let scene = Scene::load_obj_dir(&dir).unwrap();
    let view = Camera::load(&dir.join("camera.json")).unwrap().view();
    println!(
        "{:>10} {:>8} {:>10} {:>12} {:>10}",
        "triangles", "nodes", "build ms", "Mrays/s", "hit rate"
    );
    for &size in &[90.0f32, 22.0, 6.5] {
        let mesh = Mesh::build(
            &scene,
            &MeshSettings {
                max_patch_size: None,
                max_element_size: Some(size),
                ..Default::default()
            },
        )
        .unwrap();
        let (tris, ids) = mesh.element_triangles();
        let t = Instant::now();
        let bvh = Bvh::build(&tris, &ids);
        let build = t.elapsed().as_secs_f64();
        let n_rays = 2_000_000u64;
        let t = Instant::now();
        let hits: usize = (0..n_rays)
            .into_par_iter()
            .map(|k| {
                let x = hash_unit(1, 2 * k) * view.width as f32;
                let y = hash_unit(1, 2 * k + 1) * view.height as f32;
                bvh.intersect(view.eye, view.direction(x, y), 1e-3, f32::INFINITY)
                    .is_some() as usize
            })
            .sum();
        let secs = t.elapsed().as_secs_f64();
        println!(
            "{:>10} {:>8} {:>10.1} {:>12.2} {:>10.3}",
            tris.len(),
            bvh.n_nodes(),
            build * 1e3,
            n_rays as f64 / secs / 1e6,
            hits as f64 / n_rays as f64
        );
    }
}
