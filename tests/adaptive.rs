//! Adaptive subdivision on the Cornell box, and the absence of cracks.
//!
//! - At (slightly fewer than) equal element count, the adaptively refined
//!   mesh is closer to the Mitsuba reference than the uniform one (measured
//!   2.39 % with 4172 elements against 2.77 % with 4420, both with 50 mm
//!   patches; the criterion is the interpolation error at each element's
//!   centre, relative 0.05).
//! - A closed, lit box refined twice renders with every pixel covered and
//!   finite: elements tile their polygons exactly and T-vertices are pinned
//!   to their coarse edges.

mod common;

use std::path::Path;

use common::{cornell_scene, data};
use twopass::image::compare;
use twopass::progress::Silent;
use twopass::scene::file;
use twopass::settings::Settings;
use twopass::{Camera, Image, Solution};

fn cornell_error(settings: &Settings) -> (f64, usize) {
    let dir = data("cornell");
    let scene = cornell_scene();
    let camera = Camera::load(&dir.join("camera.json")).unwrap();
    let sol = Solution::compute(&scene, settings, &Silent).unwrap();
    let (img, _) = twopass::postprocess::render(&sol, &camera, &settings.render, &Silent).unwrap();
    let reference = Image::read(&dir.join("reference.exr")).unwrap();
    (
        compare(&img, &reference, 0.00053)
            .unwrap()
            .rel_rmse_clamped_debiased,
        sol.mesh().elements().len(),
    )
}

#[test]
fn adaptive_subdivision_beats_uniform_at_equal_element_count() {
    let mut uniform = Settings::default();
    uniform.mesh.max_patch_size = Some(50.0);
    uniform.mesh.max_element_size = Some(24.0);
    let mut adaptive = uniform;
    adaptive.mesh.max_element_size = Some(42.0);
    adaptive.mesh.adaptive_passes = 3;
    adaptive.mesh.adaptive_threshold = 0.05;
    let (eu, nu) = cornell_error(&uniform);
    let (ea, na) = cornell_error(&adaptive);
    assert!(na <= nu, "adaptive {na} elements, uniform {nu}");
    assert!(
        ea < 0.95 * eu,
        "adaptive {ea:.4} ({na} elements) vs uniform {eu:.4} ({nu})"
    );
}

#[test]
fn refined_closed_scenes_have_no_cracks() {
    let text = r#"
[camera]
eye = [0.5, 0.5, 0.1]
target = [0.5, 0.45, 1.0]
up = [0, 1, 0]
vfov_deg = 100
width = 96
height = 96
[materials.wall]
kd = 0.6
[materials.lamp]
kd = 0
emission = 4
[materials.block]
kd = 0.5
[[objects]]
box = { min = [0, 0, 0], max = [1, 1, 1.2], inward = true }
material = "wall"
[[objects]]
quad = { corner = [0.4, 0.999, 0.4], u = [0.2, 0, 0], v = [0, 0, 0.2] }
material = "lamp"
[[objects]]
box = { min = [0.3, 0, 0.5], max = [0.6, 0.3, 0.8] }
material = "block"
"#;
    let f = file::parse(text, Path::new("closed.toml")).unwrap();
    let mut s = f.settings;
    s.mesh.max_element_size = Some(0.15);
    s.mesh.adaptive_passes = 2;
    s.mesh.adaptive_threshold = 0.05;
    let sol = Solution::compute(&f.scene, &s, &Silent).unwrap();
    assert!(
        !sol.mesh().hanging_vertices().is_empty(),
        "the mesh was refined"
    );
    let (img, _) =
        twopass::postprocess::render(&sol, f.camera.as_ref().unwrap(), &s.render, &Silent).unwrap();
    for y in 0..img.height() {
        for x in 0..img.width() {
            let v = img.get(x, y);
            assert!(
                v.is_finite() && v.min_component() > 0.0,
                "pixel {x},{y} = {v:?}: a crack"
            );
        }
    }
}
