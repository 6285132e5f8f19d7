//! Receivers that follow the light (issue 19, `radiosity::raycast::refine`):
//! the ray-cast preprocess splits elements across which the direct light
//! changes, so shadow and sun-patch edges fall where the geometry puts
//! them. The balance and the pinned T-vertices are checked in
//! `tests/balance.rs` (its brute-force checker, on a ray-cast mesh).

use std::path::Path;

use twopass::base::image::compare;
use twopass::base::progress::Silent;
use twopass::render::postprocess::Postprocess;
use twopass::scene::file;
use twopass::{Image, Solution};

/// A 2 m floor of 0.5 m elements under a point sun, a 1 m wall slanted
/// across it (its back to the sun): the shadow of the wall's top edge runs
/// from (-0.2, -1.62) to (-0.8, 1.38) in (x, z), across the element grid.
/// The camera looks straight down, so a pixel row is a line of constant z.
pub const SLANT: &str = r#"
[camera]
eye = [-0.5, 2.0, 0.0]
target = [-0.5, 0.0, 0.0]
up = [0, 0, -1]
vfov_deg = 30
width = 256
height = 256

[mesh]
max_patch_size = 1.0
max_element_size = 0.5

[solver]
method = "raycast"

[sun]
direction = [0.3, 1.0, 0.12]
irradiance = 1.0

[materials.grey]
kd = 0.5

[[objects]]
name = "floor"
quad = { corner = [-1, 0, -1], u = [0, 0, 2], v = [2, 0, 0] }
material = "grey"

[[objects]]
name = "wall"
quad = { corner = [0.1, 0, -1.5], u = [-0.6, 0, 3], v = [0, 1, 0] }
material = "grey"
"#;

/// The solution of a scene file's text, its settings edited by `edit`.
fn solve(
    text: &str,
    edit: impl Fn(&mut twopass::scene::settings::Settings),
) -> (Solution, file::SceneFile) {
    let mut f = file::parse(text, Path::new("refine.toml")).unwrap();
    edit(&mut f.settings);
    let s = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
    (s, f)
}

/// The geometric shadow edge's x at depth z (the projection of the wall's
/// top edge along the sun).
fn edge_x(z: f32) -> f32 {
    -0.2 - 0.2 * (z + 1.62)
}

/// The largest distance, over the image rows of the floor, between where
/// the diffuse-only image first falls below half the lit radiance (from
/// the left, linearly between pixels) and the geometric shadow edge.
fn edge_error(passes: u32) -> f32 {
    let (s, f) = solve(SLANT, |st| st.raycast.refine_passes = passes);
    let camera = f.camera.unwrap();
    let img = Postprocess::new(&s, &f.settings.render)
        .unwrap()
        .render_diffuse(&camera)
        .unwrap();
    let (w, h) = (img.width(), img.height());
    let half = 2.0 * (15f32).to_radians().tan(); // the view's side on the floor
                                                 // The floor begins 3.6 cm into the view (its edge at x = -1).
    let lit = img.get(w / 8, h / 2).g();
    let mut worst: f32 = 0.0;
    for y in 8..h - 8 {
        let z = (y as f32 + 0.5) / h as f32 * half - half / 2.0;
        let x_of = |px: f32| -0.5 + (px + 0.5) / w as f32 * half - half / 2.0;
        let row: Vec<f32> = (0..w).map(|x| img.get(x, y).g()).collect();
        let start = row.iter().position(|&v| v > 0.5 * lit).unwrap();
        let k = start + row[start..].iter().position(|&v| v < 0.5 * lit).unwrap();
        let t = (row[k - 1] - 0.5 * lit) / (row[k - 1] - row[k]);
        let found = x_of(k as f32 - 1.0 + t);
        worst = worst.max((found - edge_x(z)).abs());
    }
    worst
}

/// The shadow edge in the diffuse-only image lies within the finest
/// element's width (0.5 m / 2^4 = 3.1 cm) of its geometric position at the
/// defaults (measured 1.9 cm: a staircase of the finest elements, the
/// image's pixel 0.42 cm); without refinement it wanders across the 0.5 m
/// elements (measured 17.5 cm).
#[test]
fn sun_shadow_edge_lands_at_its_geometric_position() {
    let refined = edge_error(4);
    let coarse = edge_error(0);
    eprintln!("shadow edge off its place: refined {refined} m, coarse {coarse} m");
    assert!(refined < 0.5 / 16.0, "{refined}");
    assert!(coarse > 4.0 * refined, "{coarse} against {refined}");
}

/// The budget caps the elements refinement adds, and says it did; under
/// the default budget the same scene adds more and does not reach it.
#[test]
fn the_budget_caps_the_added_elements() {
    let (s, _) = solve(SLANT, |st| st.raycast.refine_max_elements = 40);
    let r = s.report().raycast().unwrap().refine;
    assert!(r.added_elements <= 40 && r.added_elements > 0, "{r:?}");
    assert!(r.budget_reached, "{r:?}");
    assert_eq!(r.max_elements, 40);
    assert_eq!(s.mesh().elements().len(), s.report().n_elements);
    let (s, _) = solve(SLANT, |_| {});
    let r = s.report().raycast().unwrap().refine;
    assert!(r.added_elements > 40 && !r.budget_reached, "{r:?}");
    assert_eq!(r.passes, 4);
    assert_eq!(
        s.mesh().n_vertices(),
        s.report().n_vertices,
        "the report counts the refined mesh"
    );
}

/// A closed 2 m room (kd 0.5) lit by a point light beside a floating block
/// (whose shadows refinement follows): every watt is absorbed, so the
/// surfaces' radiosity integrates to rho Phi / (1 - rho) with Phi = 4 pi I,
/// refined or not (measured: 0.3 % refined, 0.9 % not; bound 3 %), and the
/// cluster solve's bookkeeping closes (input = absorbed + escaped +
/// unshot, to 1e-6).
#[test]
fn a_closed_room_keeps_its_energy_after_refinement() {
    let room = r#"
[mesh]
max_patch_size = 1.0
max_element_size = 0.5
[solver]
method = "raycast"
threshold = 1e-6
[materials.white]
kd = 0.5
[[light]]
position = [0.6, 1.7, 0.3]
intensity = 2.0
[[objects]]
name = "room"
box = { min = [-1, 0, -1], max = [1, 2, 1], inward = true }
material = "white"
[[objects]]
name = "block"
box = { min = [0.0, 0.8, -0.3], max = [0.4, 1.2, 0.3] }
material = "white"
"#;
    let rho = 0.5f64;
    let phi = 4.0 * std::f64::consts::PI * 2.0;
    for passes in [0, 4] {
        let (s, _) = solve(room, |st| st.raycast.refine_passes = passes);
        let mesh = s.mesh();
        let sum: f64 = (mesh.elements().iter().zip(s.element_radiosity()))
            .map(|(el, b)| el.area * b.g() as f64)
            .sum();
        let want = rho * phi / (1.0 - rho);
        let r = s.report();
        eprintln!(
            "passes {passes}: sum A B {sum:.4} against {want:.4} ({:+.4}), {} elements",
            sum / want - 1.0,
            mesh.elements().len()
        );
        assert!((sum / want - 1.0).abs() < 0.03, "{sum} against {want}");
        if passes > 0 {
            assert!(r.raycast().unwrap().refine.added_elements > 0);
        }
        let b = &r.solve;
        let input = b.emitted_power + b.sky_power + b.source_power;
        let out = b.absorbed_power + b.escaped_power + b.unshot_power;
        assert!((input - out).abs() < 1e-6 * input, "{input} against {out}");
    }
}

/// The daylight room (examples/daylight-room, its point sun as in
/// `tests/daylight_example_refs.rs`) solved by the ray-cast preprocess,
/// diffuse-only at 8 x 8 samples a pixel of the 96 x 64 Mitsuba 3
/// reference (`tests/data/daylight_room/`), the samples averaged: the
/// solution's error, not one sample's aliasing of the texture. Clamped
/// relative RMSE at the file's exposure (2^-4, where the interior lies in
/// [0, 1] and the sun patch saturates): measured 0.164 without refinement,
/// 0.075 with it (a factor of 2.2; 0.221 before receivers stood a
/// thousandth of their elements off the surface instead of 5.6 cm,
/// `receivers::lift`). Bounds: 0.09, and a factor of 1.8.
#[test]
fn daylight_room_diffuse_error_falls_with_refinement() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/daylight-room/scene.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("disc = true", "disc = false");
    let reference = Image::read(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/daylight_room/reference.exr"),
    )
    .unwrap();
    let (w, h) = (reference.width(), reference.height());
    let error = |passes: u32| {
        let mut f = file::parse(&text, &path).unwrap();
        f.settings.solver.method = twopass::scene::settings::Method::Raycast;
        f.settings.raycast.refine_passes = passes;
        let s = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
        let mut camera = f.camera.clone().unwrap();
        (camera.width, camera.height) = (w * 8, h * 8);
        let fine = Postprocess::new(&s, &f.settings.render)
            .unwrap()
            .render_diffuse(&camera)
            .unwrap();
        let k = 2f32.powi(-4);
        let mut px = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let mut sum = twopass::base::color::Rgb::BLACK;
                for j in 0..8 {
                    for i in 0..8 {
                        sum += fine.get(x * 8 + i, y * 8 + j);
                    }
                }
                px.push(sum * (k / 64.0));
            }
        }
        let img = Image::from_pixels(w, h, px);
        let r = Image::from_pixels(w, h, reference.pixels().iter().map(|&p| p * k).collect());
        compare(&img, &r, 0.0).unwrap().rel_rmse_clamped
    };
    let (coarse, refined) = (error(0), error(4));
    eprintln!(
        "daylight room diffuse-only clamped rel RMSE: coarse {coarse:.4}, refined {refined:.4}"
    );
    assert!(refined < 0.09, "{refined}");
    assert!(coarse > 1.8 * refined, "{coarse} against {refined}");
}
