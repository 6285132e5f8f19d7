//! The specular postprocess: wall time, frusta and frustum rays per second.
//!
//! 1. The paper's Figure 7 (examples/spheres: spheres from diffuse to
//!    highly specular, 512 x 512, frusta 15 x 15 then 10 x 10): the whole
//!    process, scene file to image, and the postprocess alone.
//! 2. The Cornell box with a polished floor (examples/glossy-cornell: ks 0.5,
//!    spread 0.16), 256 x 256.
//! 3. Growth with scene size: the same view of sixteen polished and brushed
//!    spheres on a floor, tessellated to about 1k, 10k and 100k triangles
//!    (the postprocess alone, on a uniform stand-in solution, so the
//!    radiosity's cost does not enter): time per frustum should grow no
//!    faster than log(triangles).
//!
//!     cargo bench --bench postprocess
//!
//! Figures go to BENCHMARKS.md.

use std::path::Path;
use std::time::Instant;

use twopass::base::progress::Silent;
use twopass::radiosity::PreprocessReport;
use twopass::render::postprocess::Postprocess;
use twopass::scene::file;
use twopass::{Mesh, Rgb, Solution};

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    println!(
        "{:<26} {:>8} {:>9} {:>10} {:>12} {:>11} {:>10}",
        "scene", "tris", "total s", "post s", "frusta", "Mrays", "Mrays/s"
    );

    // 1. Figure 7, whole process.
    let path = root.join("examples/spheres/scene.toml");
    let t0 = Instant::now();
    let f = file::load(&path).unwrap();
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
    let post = Postprocess::new(&sol, &f.settings.render).unwrap();
    let (img, rep) = post.render(f.camera.as_ref().unwrap(), &Silent).unwrap();
    img.write(&std::env::temp_dir().join("twopass-bench-spheres.png"), 0.0)
        .unwrap();
    row("figure 7 (512x512)", &sol, t0.elapsed().as_secs_f64(), &rep);

    // 2. Glossy Cornell box (examples/glossy-cornell).
    let t0 = Instant::now();
    let f = file::load(&root.join("examples/glossy-cornell/scene.toml")).unwrap();
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
    let post = Postprocess::new(&sol, &f.settings.render).unwrap();
    let (img, rep) = post.render(f.camera.as_ref().unwrap(), &Silent).unwrap();
    img.write(
        &std::env::temp_dir().join("twopass-bench-glossy-cornell.png"),
        0.0,
    )
    .unwrap();
    row(
        "glossy Cornell (256x256)",
        &sol,
        t0.elapsed().as_secs_f64(),
        &rep,
    );

    // 3. Growth with scene size.
    for (stacks, slices, floor) in [(5u32, 6u32, 0.8f32), (16, 18, 0.3), (50, 54, 0.1)] {
        let text = growth_scene(stacks, slices, floor);
        let f = file::parse(&text, &root.join("growth.toml")).unwrap();
        let mesh = Mesh::build(&f.scene, &f.settings.mesh).unwrap();
        let n = mesh.elements().len();
        let radiosity: Vec<Rgb> = (0..n)
            .map(|e| {
                let c = mesh.elements()[e].centre;
                Rgb::splat(1.0 + 0.5 * (c.x * 3.0).sin() * (c.z * 3.0).cos())
            })
            .collect();
        let sol = Solution::new(mesh, radiosity, &[], PreprocessReport::default());
        let t0 = Instant::now();
        let post = Postprocess::new(&sol, &f.settings.render).unwrap();
        let (_, rep) = post.render(f.camera.as_ref().unwrap(), &Silent).unwrap();
        row("growth (160x120)", &sol, t0.elapsed().as_secs_f64(), &rep);
    }
}

fn row(name: &str, sol: &Solution, total: f64, rep: &twopass::render::postprocess::RenderReport) {
    let (tris, _) = sol.mesh().element_triangles();
    println!(
        "{:<26} {:>8} {:>9.2} {:>10.2} {:>12} {:>11.1} {:>10.2}",
        name,
        tris.len(),
        total,
        rep.seconds,
        rep.frusta,
        rep.frustum_rays as f64 / 1e6,
        rep.frustum_rays as f64 / rep.seconds / 1e6,
    );
}

/// Sixteen spheres (4 x 4) of `stacks x slices` facets, half polished, half
/// brushed, on a floor of elements `floor` wide, in a room.
fn growth_scene(stacks: u32, slices: u32, floor: f32) -> String {
    let mut s = format!(
        r#"
[camera]
eye = [0, 2.2, -5.5]
target = [0, 0.3, 0.5]
up = [0, 1, 0]
vfov_deg = 40
width = 160
height = 120
[render]
spp = 4
[materials.wall]
kd = 0.6
[materials.floor]
kd = 0.6
[materials.polished]
kd = 0.05
ks = 0.8
spread = 0.05
[materials.brushed]
kd = 0.2
ks = 0.6
spread = 0.5
[[objects]]
name = "room"
box = {{ min = [-4, 0, -6], max = [4, 4, 5], inward = true }}
material = "wall"
max_patch_size = 2.0
max_element_size = 1.0
[[objects]]
name = "floor"
quad = {{ corner = [-3.9, 0.001, -5.9], u = [0, 0, 10.8], v = [7.8, 0, 0] }}
material = "floor"
max_patch_size = {floor}
max_element_size = {floor}
"#
    );
    for i in 0..4 {
        for j in 0..4 {
            let (x, z) = (-2.1 + 1.4 * i as f32, -0.8 + 1.4 * j as f32);
            let m = if (i + j) % 2 == 0 {
                "polished"
            } else {
                "brushed"
            };
            s += &format!(
                "[[objects]]\nsphere = {{ center = [{x}, 0.5, {z}], radius = 0.5, stacks = {stacks}, slices = {slices} }}\nmaterial = \"{m}\"\n"
            );
        }
    }
    s
}
