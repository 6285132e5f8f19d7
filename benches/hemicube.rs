//! Hemi-cube throughput: hemi-cubes per second at resolution 100 on the
//! Cornell box meshed to about 1k, 10k and 100k elements, with the patch
//! count fixed (the default 252) and with patches refined along with the
//! elements (4 x 4 elements a patch). One hemi-cube's cost grows with the
//! patches it draws; the preprocess costs elements x that.
//!
//! Up to 4000 elements, evenly spread, are timed (all threads), so the large
//! meshes need not store their form factors.
//!
//!     cargo bench --bench hemicube

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use rayon::prelude::*;
use twopass::base::math::Frame;
use twopass::radiosity::hemicube::occluders;
use twopass::radiosity::hemicube::{DeltaFormFactors, Hemicube, Viewpoint};
use twopass::scene::settings::MeshSettings;
use twopass::{Mesh, Scene};

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cornell");
    let scene = Scene::load_obj_dir(&dir).unwrap();
    let delta = Arc::new(DeltaFormFactors::new(100));
    let threads = rayon::current_num_threads();
    println!("resolution 100, {threads} threads");
    println!(
        "{:<16} {:>9} {:>8} {:>8} {:>12} {:>18} {:>14}",
        "patches",
        "elements",
        "patches",
        "timed",
        "hemicubes/s",
        "us/hemicube/thread",
        "preprocess s"
    );
    for &element in &[62.0f32, 14.0, 4.4] {
        for fixed in [true, false] {
            let mesh = Mesh::build(
                &scene,
                &MeshSettings {
                    max_patch_size: if fixed { None } else { Some(4.0 * element) },
                    max_element_size: Some(element),
                    ..Default::default()
                },
            )
            .unwrap();
            let occ = occluders(&mesh);
            let n = mesh.elements().len();
            let step = n.div_ceil(4000);
            let sample: Vec<usize> = (0..n).step_by(step).collect();
            let near = mesh.diagonal() * 1e-5;
            let t = Instant::now();
            let total: f64 = sample
                .par_chunks(32)
                .map(|chunk| {
                    let mut h = Hemicube::new(delta.clone());
                    let mut row = Vec::new();
                    let mut sum = 0.0;
                    for &e in chunk {
                        let el = &mesh.elements()[e];
                        let frame = Frame::from_normal(mesh.patches()[el.patch as usize].normal);
                        row.clear();
                        let at = Viewpoint {
                            origin: el.centre,
                            frame,
                            near,
                        };
                        sum += h
                            .form_factors(&at, &occ, occ.len(), el.patch, &mut row)
                            .items;
                    }
                    sum
                })
                .sum();
            let s = t.elapsed().as_secs_f64();
            assert!(total > 0.5 * sample.len() as f64, "hemi-cubes saw the room");
            let rate = sample.len() as f64 / s;
            println!(
                "{:<16} {:>9} {:>8} {:>8} {:>12.0} {:>18.1} {:>14.2}",
                if fixed {
                    "fixed (default)"
                } else {
                    "4x4 elements"
                },
                n,
                mesh.patches().len(),
                sample.len(),
                rate,
                1e6 * threads as f64 / rate,
                n as f64 / rate
            );
        }
    }
}
