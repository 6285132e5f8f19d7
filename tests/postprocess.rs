//! The specular postprocess (the paper's 3.2) against closed forms:
//!
//! - an ideal mirror returns exactly (ks times) what its mirror ray sees;
//! - a planar mirror's region of the image equals a direct render from the
//!   mirrored camera;
//! - a furnace: a surface in a uniform-radiance enclosure shows (kd + ks) L
//!   whatever the spread and the frustum resolution;
//! - a clear pane of transmittance t shows t L; a thin dielectric pane
//!   transmits 1 - 2r/(1+r);
//! - a thick slab shifts an edge by h (tan(theta) - tan(theta_t));
//! - total internal reflection sets in at asin(1/n);
//! - a translucency map sets the transmission spread per point;
//! - the same seed gives the same image on 1 and 2 threads; another seed
//!   changes only the rotation noise.

use std::path::Path;

use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::render::postprocess::Postprocess;
use twopass::scene::camera::Camera;
use twopass::scene::file;
use twopass::scene::settings::Settings;
use twopass::{Image, Rgb, Solution};

fn solve_toml(text: &str, tweak: impl FnOnce(&mut Settings)) -> (Solution, Settings) {
    let f = file::parse(text, Path::new("test.toml")).unwrap();
    let mut settings = f.settings;
    tweak(&mut settings);
    let sol = Solution::compute(&f.scene, &settings, &Silent).unwrap();
    (sol, settings)
}

fn camera(eye: [f32; 3], target: [f32; 3], up: [f32; 3], vfov: f32, w: u32, h: u32) -> Camera {
    Camera {
        eye,
        target,
        up,
        vfov_deg: vfov,
        width: w,
        height: h,
    }
}

/// A room of diffuse walls (one object each) of different colours, lit from the ceiling,
/// with an ideal mirror (kd 0, ks `ks`) flush on the back wall z = 4.
fn mirror_room(ks: f32) -> String {
    format!(
        r#"
[materials.white]
kd = 0.7
[materials.red]
kd = [0.7, 0.1, 0.1]
[materials.green]
kd = [0.1, 0.7, 0.1]
[materials.lamp]
kd = 0.0
emission = 20.0
[materials.mirror]
kd = 0.0
ks = {ks}
spread = 0.0
[[objects]]
name = "floor"
quad = {{ corner = [-2, 0, -4], u = [0, 0, 8], v = [4, 0, 0] }}
material = "white"
[[objects]]
name = "ceiling"
quad = {{ corner = [-2, 3, -4], u = [4, 0, 0], v = [0, 0, 8] }}
material = "white"
[[objects]]
name = "left"
quad = {{ corner = [-2, 0, -4], u = [0, 3, 0], v = [0, 0, 8] }}
material = "white"
[[objects]]
name = "right"
quad = {{ corner = [2, 0, -4], u = [0, 0, 8], v = [0, 3, 0] }}
material = "white"
[[objects]]
name = "front"
quad = {{ corner = [-2, 0, -4], u = [4, 0, 0], v = [0, 3, 0] }}
material = "white"
[[objects]]
name = "back wall"
quad = {{ corner = [-2, 0, 4], u = [0, 3, 0], v = [4, 0, 0] }}
material = "white"
[[objects]]
name = "red"
quad = {{ corner = [-1.99, 0.2, -3], u = [0, 2, 0], v = [0, 0, 6] }}
material = "red"
[[objects]]
name = "block"
box = {{ min = [0.3, 0, -1.5], max = [1.3, 1.2, -0.5] }}
material = "green"
[[objects]]
name = "lamp"
quad = {{ corner = [-0.5, 2.99, -0.5], u = [1, 0, 0], v = [0, 0, 1] }}
material = "lamp"
[[objects]]
name = "mirror"
quad = {{ corner = [1.2, 0.5, 3.999], u = [-2.4, 0, 0], v = [0, 2, 0] }}
material = "mirror"
[mesh]
max_patch_size = 1.0
max_element_size = 0.4
[solver]
mode = "diffuse"
"#
    )
}

#[test]
fn an_ideal_mirror_returns_exactly_its_mirror_ray() {
    let (sol, mut settings) = solve_toml(&mirror_room(0.8), |_| {});
    // Both rays see the interpolated solution (with direct light at the
    // pixel the mirror's ray would draw its own shadow-ray estimate).
    settings.render.direct = twopass::scene::settings::DirectLighting::Interpolated;
    let post = Postprocess::new(&sol, &settings.render).unwrap();
    for (o, target) in [
        (Vec3::new(0.0, 1.5, -3.0), Vec3::new(0.3, 1.2, 3.999)),
        (Vec3::new(-1.0, 2.0, 0.0), Vec3::new(-0.8, 0.9, 3.999)),
        (Vec3::new(1.5, 0.5, 1.0), Vec3::new(0.5, 2.2, 3.999)),
    ] {
        let d = (target - o).normalize();
        let seen = post.incoming(o, d, 0, 7);
        let r = Vec3::new(d.x, d.y, -d.z);
        let direct = post.incoming(target - Vec3::Z * 1e-4, r, 1, 7);
        for b in 0..3 {
            assert!(
                (seen.0[b] - 0.8 * direct.0[b]).abs() <= 1e-4 * direct.0[b].max(1e-3),
                "{seen:?} vs 0.8 x {direct:?}"
            );
        }
        assert!(
            direct.max_component() > 0.05,
            "the mirror ray sees the room"
        );
    }
}

/// The pixels of the image whose whole footprint lies inside the projected
/// quad `corners` (with a one-pixel margin).
fn inside_mask(cam: &Camera, corners: [Vec3; 4]) -> Vec<bool> {
    let view = cam.view();
    let project = |p: Vec3| {
        let v = view.to_view(p);
        let (sx, sy) = (v.x / v.z / view.half_width, v.y / v.z / view.half_height);
        [
            (sx + 1.0) * 0.5 * cam.width as f32,
            (1.0 - sy) * 0.5 * cam.height as f32,
        ]
    };
    let c: Vec<[f32; 2]> = corners.iter().map(|&p| project(p)).collect();
    let inside = |x: f32, y: f32| {
        let mut sign = 0.0f32;
        for k in 0..4 {
            let (a, b) = (c[k], c[(k + 1) % 4]);
            let e = (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]);
            if sign == 0.0 {
                sign = e.signum();
            } else if e.signum() != sign {
                return false;
            }
        }
        true
    };
    let mut mask = Vec::new();
    for y in 0..cam.height {
        for x in 0..cam.width {
            let (x0, y0) = (x as f32 - 1.0, y as f32 - 1.0);
            let (x1, y1) = (x as f32 + 2.0, y as f32 + 2.0);
            mask.push(inside(x0, y0) && inside(x1, y0) && inside(x1, y1) && inside(x0, y1));
        }
    }
    mask
}

#[test]
fn a_planar_mirror_shows_the_mirrored_camera_view() {
    let (sol, mut settings) = solve_toml(&mirror_room(1.0), |_| {});
    settings.render.spp = 16;
    settings.render.edge_spp = 0;
    let (w, h) = (128u32, 96u32);
    let cam = camera(
        [-0.5, 1.4, -3.5],
        [0.2, 1.2, 4.0],
        [0.0, 1.0, 0.0],
        30.0,
        w,
        h,
    );
    let post = Postprocess::new(&sol, &settings.render).unwrap();
    let (img, _) = post.render(&cam, &Silent).unwrap();
    // The camera mirrored through the plane z = 4 (up stays up).
    let m = |p: [f32; 3]| [p[0], p[1], 8.0 - p[2]];
    let mirrored = camera(m(cam.eye), m(cam.target), cam.up, cam.vfov_deg, w, h);
    let mut post = Postprocess::new(&sol, &settings.render).unwrap();
    // The back wall and the mirror stand between the mirrored camera and
    // the room.
    post.hide_objects(&["mirror", "back wall"]).unwrap();
    let (direct, _) = post.render(&mirrored, &Silent).unwrap();
    let mask = inside_mask(
        &cam,
        [
            Vec3::new(1.2, 0.5, 4.0),
            Vec3::new(-1.2, 0.5, 4.0),
            Vec3::new(-1.2, 2.5, 4.0),
            Vec3::new(1.2, 2.5, 4.0),
        ],
    );
    let n = mask.iter().filter(|&&m| m).count();
    assert!(n > 1500, "the mirror covers {n} pixels");
    // A reflection flips the image left to right.
    let (mut worst, mut sum, mut count) = (0f32, 0f64, 0);
    for y in 0..h {
        for x in 0..w {
            if !mask[(y * w + x) as usize] {
                continue;
            }
            let a = img.get(x, y);
            let b = direct.get(w - 1 - x, y);
            let diff = (a - b).map(f32::abs).max_component();
            worst = worst.max(diff / b.max_component().max(0.05));
            sum += diff as f64;
            count += 1;
        }
    }
    let mean = sum / count as f64;
    // Same rays, one cast and one z-buffered: they differ only where a
    // sample straddles an edge. Measured: mean 5.7e-4 (radiance ~0.3),
    // worst pixel 12 %.
    assert!(mean < 1.5e-3, "mean abs difference {mean}");
    assert!(worst < 0.25, "worst pixel relative difference {worst}");
}

/// A closed box of emitters of radiance `l` (kd 0) around a quad of the
/// given material, tilted 30 degrees towards the camera.
fn furnace(material: &str, l: f32) -> String {
    format!(
        r#"
[materials.glow]
kd = 0.0
emission = {l}
[materials.probe]
{material}
[[objects]]
name = "enclosure"
box = {{ min = [-3, -3, -3], max = [3, 3, 3], inward = true }}
material = "glow"
[[objects]]
name = "probe"
quad = {{ corner = [1, -0.433, 0.25], u = [-2, 0, 0], v = [0, 0.866, -0.5] }}
material = "probe"
[mesh]
max_patch_size = 1.0
max_element_size = 0.5
"#
    )
}

/// Mean of the image over the centre `frac` of it.
fn centre_mean(img: &Image, frac: f32) -> Rgb {
    let (w, h) = (img.width(), img.height());
    let (x0, x1) = (
        ((1.0 - frac) * 0.5 * w as f32) as u32,
        ((1.0 + frac) * 0.5 * w as f32) as u32,
    );
    let (y0, y1) = (
        ((1.0 - frac) * 0.5 * h as f32) as u32,
        ((1.0 + frac) * 0.5 * h as f32) as u32,
    );
    let mut sum = Rgb::BLACK;
    for y in y0..y1 {
        for x in x0..x1 {
            sum += img.get(x, y);
        }
    }
    sum / ((x1 - x0) * (y1 - y0)) as f32
}

#[test]
fn a_furnace_shows_ks_l_plus_the_diffuse_part_whatever_the_spread() {
    let l = 2.0;
    let cam = camera(
        [0.0, 0.0, -2.5],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        12.0,
        32,
        32,
    );
    let mut specular_parts = Vec::new();
    for spread in [0.0f32, 0.16, 0.79, 1.5] {
        let mat = format!("kd = 0.3\nks = 0.5\nspread = {spread}");
        let (sol, mut settings) = solve_toml(&furnace(&mat, l), |_| {});
        settings.render.spp = 4;
        for res in [5u32, 10, 15] {
            settings.render.frustum = [res, res];
            let (img, rep) =
                twopass::render::postprocess::render(&sol, &cam, &settings.render, &Silent)
                    .unwrap();
            assert!(spread == 0.0 || rep.frustum_rays > 1000);
            let m = centre_mean(&img, 0.5);
            // Diffuse kd L within the hemi-cube's closure error, specular
            // ks L exactly.
            for b in 0..3 {
                assert!(
                    (m.0[b] - 0.8 * l).abs() < 0.005 * l,
                    "spread {spread} res {res}: {m:?}"
                );
            }
            specular_parts.push(m.0[1]);
        }
    }
    let (lo, hi) = specular_parts
        .iter()
        .fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(
        hi - lo < 1e-4 * l,
        "spread and resolution change the furnace: {lo} .. {hi}"
    );
}

/// An emitter of radiance 1 (the quad `emitter`, facing the glass) and a
/// glass object (`glass`: a `quad = ...` or `box = ...`) of `material`; the
/// rest of the world is black; elements `size` wide.
fn behind_glass(emitter: &str, material: &str, glass: &str, size: f32) -> String {
    format!(
        r#"
[materials.glow]
kd = 0.0
emission = 1.0
[materials.glass]
{material}
[[objects]]
name = "emitter"
quad = {{ {emitter} }}
material = "glow"
[[objects]]
name = "glass"
{glass}
material = "glass"
[mesh]
max_patch_size = {}
max_element_size = {size}
"#,
        2.0 * size
    )
}

/// A pane of `material` at z = 0 in front of an emitter of radiance 1 at
/// z = 2 (facing the camera at z = -3).
fn pane(material: &str) -> String {
    behind_glass(
        "corner = [-5, -5, 2], u = [0, 10, 0], v = [10, 0, 0]",
        material,
        "quad = { corner = [-2, -2, 0], u = [0, 4, 0], v = [4, 0, 0] }",
        1.0,
    )
}

#[test]
fn a_clear_pane_of_transmittance_t_shows_t_l() {
    let cam = camera(
        [0.0, 0.0, -3.0],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        20.0,
        24,
        24,
    );
    let (sol, settings) = solve_toml(&pane("kd = 0.0\ntf = 0.6\nthin = true"), |_| {});
    let (img, _) =
        twopass::render::postprocess::render(&sol, &cam, &settings.render, &Silent).unwrap();
    let m = centre_mean(&img, 0.8);
    assert!((m.0[0] - 0.6).abs() < 1e-4, "{m:?}");
    // A dielectric thin pane: 1 - 2r/(1+r), r = 0.04, near normal incidence
    // (the corners of this view are 10 degrees off).
    let (sol, settings) = solve_toml(
        &pane("kd = 0.0\nks = 1.0\ntf = 1.0\nior = 1.5\ndielectric = true\nthin = true"),
        |_| {},
    );
    let (img, _) =
        twopass::render::postprocess::render(&sol, &cam, &settings.render, &Silent).unwrap();
    let m = centre_mean(&img, 0.3);
    let t = 1.0 - 0.08 / 1.04;
    assert!((m.0[1] - t).abs() < 1e-3, "{m:?} vs {t}");
}

/// Refracting glass (no Fresnel: a non-dielectric), for the slab tests.
const GLASS: &str = "kd = 0.0\ntf = 1.0\nior = 1.5";

#[test]
fn a_thick_slab_shifts_an_edge_by_the_refracted_offset() {
    // A glass slab z in [0, 1] (a one-sided closed box) between the ray
    // origins (z = -1) and an emitter covering x < 0 at z = 3.
    let text = behind_glass(
        "corner = [-10, -10, 3], u = [0, 20, 0], v = [10, 0, 0]",
        GLASS,
        "box = { min = [-8, -8, 0], max = [8, 8, 1] }",
        2.0,
    );
    let (sol, settings) = solve_toml(&text, |_| {});
    let post = Postprocess::new(&sol, &settings.render).unwrap();
    for theta in [0.2f32, 0.5, 0.8] {
        let d = Vec3::new(theta.sin(), 0.0, theta.cos());
        let lit = |x0: f32| post.incoming(Vec3::new(x0, 0.3, -1.0), d, 0, 0).0[0] > 0.5;
        // Bisect for the origin whose ray meets the emitter's edge x = 0.
        let (mut a, mut b) = (-7.0f32, 2.0f32);
        assert!(lit(a) && !lit(b));
        for _ in 0..40 {
            let m = 0.5 * (a + b);
            if lit(m) {
                a = m;
            } else {
                b = m;
            }
        }
        let theta_t = (theta.sin() / 1.5).asin();
        // 1 unit of air, 1 of glass, 2 of air to the emitter.
        let expected = -(3.0 * theta.tan() + theta_t.tan());
        assert!(
            (a - expected).abs() < 1e-3,
            "theta {theta}: edge at {a}, expected {expected}"
        );
        // Without refraction it would be at -4 tan(theta): a real shift.
        assert!((a + 4.0 * theta.tan()).abs() > 0.05);
        // Radiance through: all of it (tf 1, no Fresnel for a
        // non-dielectric).
        assert!((post.incoming(Vec3::new(a - 1.0, 0.3, -1.0), d, 0, 0).0[0] - 1.0).abs() < 1e-5);
    }
}

#[test]
fn total_internal_reflection_beyond_the_critical_angle() {
    // Inside a slab z in [-1, 1]: light leaves through the top only below
    // asin(1 / 1.5) = 41.81 degrees; an emitter above shows only then.
    let text = behind_glass(
        "corner = [-100, -100, 3], u = [0, 200, 0], v = [200, 0, 0]",
        GLASS,
        "box = { min = [-50, -50, -1], max = [50, 50, 1] }",
        20.0,
    );
    let (sol, settings) = solve_toml(&text, |_| {});
    let post = Postprocess::new(&sol, &settings.render).unwrap();
    let critical = (1.0f32 / 1.5).asin();
    for (deg_off, transmits) in [(-10.0f32, true), (-0.3, true), (0.3, false), (10.0, false)] {
        let theta = critical + deg_off.to_radians();
        let d = Vec3::new(theta.sin(), 0.0, theta.cos());
        let l = post.incoming(Vec3::ZERO, d, 0, 0).0[0];
        if transmits {
            assert!((l - 1.0).abs() < 1e-5, "{deg_off}: {l}");
        } else {
            assert_eq!(
                l, 0.0,
                "{deg_off}: total internal reflection lets nothing out"
            );
        }
    }
}

#[test]
fn a_translucency_map_sets_the_spread_per_point() {
    // A checkerboard map: clear squares (spread 0) and frosted ones (0.79);
    // behind the pane an emitter edge at x = 0. A ray through a clear
    // square near the edge sees it sharply (0 or 1); through a frosted
    // square it sees a blend.
    let text = behind_glass(
        "corner = [-40, -40, 3], u = [0, 80, 0], v = [40, 0, 0]",
        "kd = 0.0\ntf = 1.0\nthin = true\ntspread_map = { map = \"pattern:checker\", black = 0.0, white = 0.79, tile = 8.0 }",
        "quad = { corner = [-4, -4, 0], u = [0, 8, 0], v = [8, 0, 0] }",
        2.0,
    );
    let (sol, settings) = solve_toml(&text, |_| {});
    let post = Postprocess::new(&sol, &settings.render).unwrap();
    let mut sharp = 0;
    let mut blended = 0;
    // Along the pane's y, squares of 1 unit alternate.
    for k in 0..16 {
        let y = -3.75 + 0.5 * k as f32;
        for x in [-0.05f32, 0.05] {
            let l = post.incoming(Vec3::new(x, y, -1.0), Vec3::Z, 0, k).0[0];
            if l == 0.0 || (l - 1.0).abs() < 1e-5 {
                sharp += 1;
            } else if l > 0.1 && l < 0.9 {
                blended += 1;
            }
        }
    }
    assert!(
        sharp >= 12 && blended >= 12,
        "sharp {sharp}, blended {blended}"
    );
}

#[test]
fn a_png_translucency_map_is_read_and_a_bad_one_is_named() {
    // Left half of the map black (frosted, 0.79), right half white (clear).
    let dir = tempfile::tempdir().unwrap();
    let mut img = image::GrayImage::new(16, 16);
    for (x, _, p) in img.enumerate_pixels_mut() {
        p.0[0] = if x < 8 { 0 } else { 255 };
    }
    img.save(dir.path().join("etch.png")).unwrap();
    let text = |map: &str| {
        behind_glass(
            "corner = [-40, -40, 3], u = [0, 40, 0], v = [80, 0, 0]",
            &format!("kd = 0.0\ntf = 1.0\nthin = true\ntspread_map = {{ map = \"{map}\", black = 0.79, white = 0.0, tile = 8.0 }}"),
            "quad = { corner = [-4, -4, 0], u = [0, 8, 0], v = [8, 0, 0] }",
            2.0,
        )
    };
    let scene_path = dir.path().join("pane.toml");
    let f = file::parse(&text("etch.png"), &scene_path).unwrap();
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
    let post = Postprocess::new(&sol, &f.settings.render).unwrap();
    // The map's u runs along the pane's first tangent (+x here) from its
    // first vertex (x = -4): x < 0 is frosted, x > 0 clear. Rays next to
    // the emitter's edge y = 0 see it blurred through the frosted half and
    // sharply through the clear one.
    for x in [-3.0f32, -2.0, -1.0, -0.5, 0.5, 1.0, 2.0, 3.0] {
        let l = post.incoming(Vec3::new(x, 0.05, -1.0), Vec3::Z, 0, 1).0[0];
        let sharp = l == 0.0 || (l - 1.0).abs() < 1e-5;
        assert_eq!(sharp, x > 0.0, "x {x}: {l}");
    }
    // A file that is not an image: the error names it.
    std::fs::write(dir.path().join("bad.png"), b"not a png").unwrap();
    let f = file::parse(&text("bad.png"), &scene_path).unwrap();
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
    let err = Postprocess::new(&sol, &f.settings.render)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("bad.png") && err.contains("translucency map"),
        "{err}"
    );
}

/// The brushed and polished spheres of the paper's Figure 7, small.
fn glossy_scene() -> String {
    r#"
[materials.wall]
kd = 0.6
[materials.red]
kd = [0.6, 0.1, 0.1]
[materials.lamp]
kd = 0.0
emission = 8.0
[materials.brushed]
kd = 0.1
ks = 0.6
spread = 0.79
[materials.polished]
kd = 0.05
ks = 0.8
spread = 0.16
[[objects]]
name = "room"
box = { min = [-3, 0, -4], max = [3, 3, 3], inward = true }
material = "wall"
[[objects]]
name = "panel"
quad = { corner = [-2.99, 0.3, 2], u = [0, 2, 0], v = [0, 0, -4] }
material = "red"
[[objects]]
name = "lamp"
quad = { corner = [-0.5, 2.99, -0.5], u = [1, 0, 0], v = [0, 0, 1] }
material = "lamp"
[[objects]]
name = "a"
sphere = { center = [-0.7, 0.6, 0.5], radius = 0.6 }
material = "brushed"
[[objects]]
name = "b"
sphere = { center = [0.7, 0.6, 0.5], radius = 0.6 }
material = "polished"
[hemicube]
resolution = 50
"#
    .to_string()
}

#[test]
fn frustum_rotation_is_deterministic_and_the_seed_changes_only_noise() {
    let (sol, mut settings) = solve_toml(&glossy_scene(), |_| {});
    settings.render.spp = 4;
    let cam = camera(
        [0.0, 1.0, -3.5],
        [0.0, 0.6, 0.5],
        [0.0, 1.0, 0.0],
        35.0,
        64,
        48,
    );
    let render = |threads: usize, seed: u64| {
        let mut r = settings.render;
        r.seed = seed;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            twopass::render::postprocess::render(&sol, &cam, &r, &Silent)
                .unwrap()
                .0
        })
    };
    let a = render(1, 3);
    let b = render(2, 3);
    assert!(a.pixels() == b.pixels(), "1 and 2 threads differ");
    let c = render(2, 4);
    let (mut changed, mut same_diffuse) = (0, 0);
    let (mut sa, mut sc) = (0.0f64, 0.0f64);
    for (p, q) in a.pixels().iter().zip(c.pixels()) {
        if p != q {
            changed += 1;
        } else {
            same_diffuse += 1;
        }
        sa += p.sum() as f64;
        sc += q.sum() as f64;
    }
    // The spheres' pixels change, the rest (diffuse walls) do not; the
    // image mean moves by noise only.
    assert!(
        changed > 300 && same_diffuse > 1000,
        "{changed} changed, {same_diffuse} same"
    );
    assert!((sa / sc - 1.0).abs() < 2e-3, "means {sa} vs {sc}");
}

/// The two renderers agree on specular transport where the radiosity has no
/// part in it: a glossy quad (kd 0) and a thin etched glass pane (a
/// checkered translucency map) reflecting and transmitting walls of
/// emitting checkers, everything else black. The
/// postprocess sums its 15 x 15 frusta; the path tracer samples the same
/// lobe and the same map lookup (1024 spp). Measured: region means within
/// 0.12 % (glossy) and 0.3 % (pane; bound 1 %), mean absolute pixel
/// difference 3.8 % and 7.2 % of the mean (bound 10 %; at 4096 spp still
/// 6.8 %: mostly the frusta's point sampling of sharp checkers seen
/// through the clear squares).
#[test]
fn frusta_agree_with_the_path_tracer_on_glossy_and_glass() {
    let mut text = String::from(
        r#"
[materials.bright]
kd = 0.0
emission = 2.0
[materials.dim]
kd = 0.0
emission = 0.3
[materials.gloss]
kd = 0.0
ks = 0.8
spread = 0.3
[materials.pane]
kd = 0.0
ks = 1.0
tf = 1.0
ior = 1.5
dielectric = true
thin = true
tspread_map = { map = "pattern:checker", black = 0.3, white = 0.05, tile = 1.6 }
[[objects]]
name = "gloss"
quad = { corner = [-0.1, -0.8, 0.0], u = [-1.4, 0.0, 0.0], v = [0.0, 0.0, 2.0] }
material = "gloss"
[[objects]]
name = "pane"
quad = { corner = [0.1, -1.0, 1.0], u = [0.0, 1.6, 0.0], v = [1.4, 0.0, 0.0] }
material = "pane"
[mesh]
max_patch_size = 2.0
max_element_size = 2.0
"#,
    );
    // Checkers on the wall behind the pane (z = 3, facing -z) and on the
    // ceiling above the glossy quad (y = 1.5, facing down).
    for i in 0..8 {
        for j in 0..8 {
            let m = if (i + j) % 2 == 0 { "bright" } else { "dim" };
            let (a, b) = (-2.0 + 0.5 * i as f32, -2.0 + 0.5 * j as f32);
            text += &format!(
                "[[objects]]\nquad = {{ corner = [{a}, {b}, 3.0], u = [0.0, 0.5, 0.0], v = [0.5, 0.0, 0.0] }}\nmaterial = \"{m}\"\n[[objects]]\nquad = {{ corner = [{a}, 1.5, {}], u = [0.5, 0.0, 0.0], v = [0.0, 0.0, 0.5] }}\nmaterial = \"{m}\"\n",
                b + 2.0
            );
        }
    }
    let f = file::parse(&text, Path::new("checkers.toml")).unwrap();
    let cam = camera(
        [0.0, 0.2, -2.0],
        [0.0, -0.1, 1.0],
        [0.0, 1.0, 0.0],
        60.0,
        96,
        72,
    );
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
    let mut r = f.settings.render;
    r.spp = 16;
    r.frusta_per_pixel = 4;
    let (two, _) = twopass::render::postprocess::render(&sol, &cam, &r, &Silent).unwrap();
    let ps = twopass::render::pathtrace::PathSettings {
        spp: 1024,
        ..Default::default()
    };
    let (pt, _) = twopass::render::pathtrace::render(&f.scene, &cam, &ps, &Silent).unwrap();
    // The pixels that show the glossy quad or the pane: black without the
    // specular part (kd 0), lit with it. The pane is on the left (x > 0 is
    // on the left), the glossy quad on the right.
    let mut d0 = r;
    d0.specular_depth = 0;
    let (diffuse_only, _) = twopass::render::postprocess::render(&sol, &cam, &d0, &Silent).unwrap();
    let (w, h) = (cam.width, cam.height);
    let specular_pixel = |x: u32, y: u32| {
        diffuse_only.get(x, y).max_component() == 0.0 && two.get(x, y).max_component() > 0.0
    };
    let stats = |left: bool| {
        let (mut a, mut b, mut d, mut n) = (0.0f64, 0.0f64, 0.0f64, 0);
        for y in 0..h {
            for x in 0..w {
                if specular_pixel(x, y) && (x < w / 2) == left {
                    a += two.get(x, y).sum() as f64;
                    b += pt.get(x, y).sum() as f64;
                    d += (two.get(x, y).sum() - pt.get(x, y).sum()).abs() as f64;
                    n += 1;
                }
            }
        }
        (a / n as f64, b / n as f64, d / b, n)
    };
    for left in [true, false] {
        let (a, b, diff, n) = stats(left);
        assert!(n > 300 && b > 0.1, "{n} pixels, mean {b}");
        assert!(
            (a / b - 1.0).abs() < 0.01,
            "left {left}: two-pass {a} vs path tracer {b}"
        );
        assert!(diff < 0.1, "left {left}: mean absolute difference {diff}");
    }
}

/// The two ways a frustum can see, the paper's z-buffer of the culled scene
/// and one BVH ray per pixel centre, sample the same points: on the glossy
/// spheres they give the same image but where a pixel centre falls on an
/// element edge (measured: mean absolute difference 1.1e-4 of the mean,
/// bound 1e-3; 1 of 3072 pixels differs by more than 1 %, bound 0.5 %).
#[test]
fn z_buffered_and_ray_cast_frusta_agree() {
    let (sol, mut settings) = solve_toml(&glossy_scene(), |_| {});
    settings.render.spp = 4;
    let cam = camera(
        [0.0, 1.0, -3.5],
        [0.0, 0.6, 0.5],
        [0.0, 1.0, 0.0],
        35.0,
        64,
        48,
    );
    let (cast, rc) =
        twopass::render::postprocess::render(&sol, &cam, &settings.render, &Silent).unwrap();
    settings.render.frustum_visibility = twopass::scene::settings::FrustumVisibility::Zbuffer;
    let (zbuf, rz) =
        twopass::render::postprocess::render(&sol, &cam, &settings.render, &Silent).unwrap();
    assert!(
        rc.frusta.abs_diff(rz.frusta) * 100 < rc.frusta,
        "{} vs {} frusta",
        rc.frusta,
        rz.frusta
    );
    let total: f64 = cast.pixels().iter().map(|p| p.sum() as f64).sum();
    let diff: f64 = cast
        .pixels()
        .iter()
        .zip(zbuf.pixels())
        .map(|(a, b)| (a.sum() - b.sum()).abs() as f64)
        .sum();
    let off = cast
        .pixels()
        .iter()
        .zip(zbuf.pixels())
        .filter(|(a, b)| (a.sum() - b.sum()).abs() > 0.01 * a.sum().max(1e-3))
        .count();
    assert!(diff / total < 1e-3, "mean abs difference {}", diff / total);
    assert!(off * 200 < cast.pixels().len(), "{off} pixels differ");
}
