//! Textures (`map_Kd`): the radiosity of an element uses the texture's mean
//! reflectance over it, the image shows the texture at full resolution as
//! the element's irradiance times the texel's reflectance, and the path
//! tracer looks up the same texel.
//!
//! Data: `tests/data/texture/`, written by
//! `bench/mitsuba/mitsuba_texture.py` (which also renders the Mitsuba 3
//! reference of the textured Cornell box).

mod common;

use std::path::Path;

use common::data;
use twopass::base::image::{compare, masked_mean};
use twopass::base::progress::Silent;
use twopass::render::pathtrace::{self, PathSettings};
use twopass::scene::settings::{Method, Settings};
use twopass::{Camera, Image, Scene, Solution};

/// The half wall's folder with its MTL replaced by `mtl` (the texture and
/// OBJ files copied beside it).
fn half_variant(mtl: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for f in ["wall.obj", "light.obj", "half.png"] {
        std::fs::copy(data("texture/half").join(f), dir.path().join(f)).unwrap();
    }
    std::fs::write(dir.path().join("materials.mtl"), mtl).unwrap();
    dir
}

const LIGHT: &str = "newmtl light\nKd 0 0 0\nKe 1 1 1\n";

/// Looking at the wall (x, y in [0, 1], z = 0) from between it and the
/// emitter: image x along +x, the wall from 0.05 to 0.95 across the image.
fn half_camera() -> Camera {
    Camera {
        eye: [0.5, 0.5, 0.45],
        target: [0.5, 0.5, 0.0],
        up: [0.0, 1.0, 0.0],
        vfov_deg: 90.0,
        width: 64,
        height: 64,
    }
}

fn half_settings(method: Method) -> Settings {
    let mut s = Settings::default();
    s.solver.method = method;
    // 16 x 16 elements on the wall: the texture's edge (u = 0.5) falls on
    // element edges.
    s.mesh.max_element_size = Some(1.0 / 16.0);
    s.mesh.max_patch_size = Some(0.25);
    s
}

fn solve_and_render(dir: &Path, method: Method) -> (Solution, Image) {
    let scene = Scene::load_obj_dir(dir).unwrap();
    let settings = half_settings(method);
    let solution = Solution::compute(&scene, &settings, &Silent).unwrap();
    let (image, _) =
        twopass::render::postprocess::render(&solution, &half_camera(), &settings.render, &Silent)
            .unwrap();
    (solution, image)
}

/// Mean radiance (all bands) over image columns `x0..x1`, rows 8..56.
fn columns_mean(img: &Image, x0: u32, x1: u32) -> f64 {
    let mut s = 0.0;
    let mut n = 0;
    for y in 8..56 {
        for x in x0..x1 {
            s += img.get(x, y).sum() as f64 / 3.0;
            n += 1;
        }
    }
    s / n as f64
}

/// The half-black, half-white wall under a black emitter (no light comes
/// back to the wall, so its irradiance does not depend on its reflectance):
/// - the black half shows nothing (below 1e-6 of the white half);
/// - away from the edge (more than 1.5 elements, 6 pixels), every pixel of
///   the white half is the radiance of an untextured wall of Kd 1 (bound
///   0.2 %; measured 0.082 % by hemi-cubes, where a vertex next to the
///   blurred edge texels weighs its elements' irradiance by their
///   reflectance, and 3e-7 by ray casting);
/// - the bookkeeping uses the mean: absorbed and escaped power equal an
///   untextured wall of Kd 0.5 (by symmetry of the irradiance; bound 1 %;
///   measured 0.00 % by hemi-cubes, 0.14 % by ray casting, whose shooter
///   cluster reflects the mean of its elements').
fn half_wall(method: Method) {
    let textured = data("texture/half");
    let white = half_variant(&format!("newmtl wall\nKd 1 1 1\n{LIGHT}"));
    let grey = half_variant(&format!("newmtl wall\nKd 0.5 0.5 0.5\n{LIGHT}"));
    let (sol_t, img_t) = solve_and_render(&textured, method);
    let (_, img_w) = solve_and_render(white.path(), method);
    let (sol_g, _) = solve_and_render(grey.path(), method);
    assert!(sol_t.mesh().is_textured());
    let black = columns_mean(&img_t, 0, 26);
    let lit = columns_mean(&img_t, 38, 64);
    assert!(lit > 0.05, "white half {lit}");
    assert!(black < 1e-6 * lit, "black half {black} vs white {lit}");
    let mut worst = 0f64;
    for y in 8..56 {
        for x in 38..64 {
            let (a, b) = (img_t.get(x, y), img_w.get(x, y));
            for k in 0..3 {
                worst = worst.max(((a.0[k] - b.0[k]) / b.0[k]).abs() as f64);
            }
        }
    }
    assert!(
        worst < 2e-3,
        "{method:?}: white half off the untextured wall by {worst}"
    );
    let (t, g) = (&sol_t.report().solve, &sol_g.report().solve);
    eprintln!(
        "{method:?}: white half off by {worst:.2e}; black/white {:.1e}; absorbed {:.4} vs {:.4}, escaped {:.4} vs {:.4}",
        black / lit,
        t.absorbed_power,
        g.absorbed_power,
        t.escaped_power,
        g.escaped_power
    );
    assert!((t.emitted_power - g.emitted_power).abs() < 1e-9 * g.emitted_power);
    for (what, a, b) in [
        ("absorbed", t.absorbed_power, g.absorbed_power),
        ("escaped", t.escaped_power, g.escaped_power),
    ] {
        assert!(
            (a - b).abs() < 0.01 * b.max(1e-3 * g.emitted_power),
            "{method:?}: {what} power {a} textured vs {b} at the mean reflectance"
        );
    }
}

#[test]
fn half_black_wall_by_hemicubes() {
    half_wall(Method::Hemicube);
}

#[test]
fn half_black_wall_by_ray_casting() {
    half_wall(Method::Raycast);
}

/// The mean reflectance of the elements: 0 on the black half, 1 on the
/// white, and their area-weighted mean is the texture's (0.5).
#[test]
fn element_reflectance_is_the_texture_mean_over_the_element() {
    let scene = Scene::load_obj_dir(&data("texture/half")).unwrap();
    let settings = half_settings(Method::Hemicube);
    let mesh = twopass::Mesh::build(&scene, &settings.mesh).unwrap();
    let (mut sum, mut area) = (0.0, 0.0);
    for (e, el) in mesh.elements().iter().enumerate() {
        if mesh.material_of(e).kd_map.is_none() {
            assert!(mesh.element_uvs(e).is_none());
            continue;
        }
        let rho = mesh.reflectance(e).0[0] as f64;
        let x = el.centre.x;
        // Bilinear filtering blurs the edge over one texel (1/64), and the
        // wall's sides (u = 0 and 1) with each other (repeat).
        let inner = (1.0 / 16.0..=1.0 - 1.0 / 16.0).contains(&x);
        if inner && x < 0.5 - 1.0 / 16.0 {
            assert_eq!(rho, 0.0, "element at x = {x}");
        } else if inner && x > 0.5 + 1.0 / 16.0 {
            assert!((rho - 1.0).abs() < 1e-6, "element at x = {x}: {rho}");
        }
        sum += rho * el.area;
        area += el.area;
    }
    assert!((sum / area - 0.5).abs() < 1e-3, "{}", sum / area);
}

/// Refinement keeps the UVs: children of a textured element tile its UV
/// footprint, and their mean reflectance averages to the parent's.
#[test]
fn refined_elements_keep_their_uvs() {
    let scene = Scene::load_obj_dir(&data("texture/half")).unwrap();
    let mut settings = half_settings(Method::Hemicube);
    settings.mesh.max_element_size = Some(0.25);
    let mesh = twopass::Mesh::build(&scene, &settings.mesh).unwrap();
    // The element straddling nothing but touching the edge: x in 0.25..0.5.
    let e = (0..mesh.elements().len())
        .find(|&e| {
            mesh.element_uvs(e).is_some() && (mesh.elements()[e].centre.x - 0.375).abs() < 1e-3
        })
        .unwrap();
    let mut split = vec![false; mesh.elements().len()];
    split[e] = true;
    let (fine, origin) = mesh.refine(&split);
    let children: Vec<usize> = (0..fine.elements().len())
        .filter(|&c| origin[c].is_none())
        .collect();
    assert_eq!(children.len(), 4);
    let parent_uv = mesh.element_uvs(e).unwrap();
    let mut mean = 0.0;
    for &c in &children {
        let uv = fine.element_uvs(c).unwrap();
        let centre = fine.elements()[c].centre;
        // UVs follow positions: u = x, v = 1 - y on this wall.
        let uc = (uv[0] + uv[1] + uv[2] + uv[3]) * 0.25;
        assert!((uc.x - centre.x).abs() < 1e-5 && (uc.y - (1.0 - centre.y)).abs() < 1e-5);
        mean += fine.reflectance(c).0[0] as f64 * 0.25;
    }
    assert!(parent_uv
        .iter()
        .all(|p| p.x >= 0.25 - 1e-6 && p.x <= 0.5 + 1e-6));
    assert!((mean - mesh.reflectance(e).0[0] as f64).abs() < 1e-3);
    // Unchanged elements keep theirs.
    for (c, o) in origin.iter().enumerate() {
        if let Some(o) = o {
            assert_eq!(fine.reflectance(c), mesh.reflectance(*o as usize));
        }
    }
}

/// The display is the texture at full resolution: across the wall, columns
/// of the textured image follow the texel (0 or kd) times the irradiance,
/// and the path tracer's image of the textured wall matches its image of
/// the white wall on the white half and is black on the black half.
#[test]
fn the_path_tracer_looks_up_the_same_texels() {
    let textured = Scene::load_obj_dir(&data("texture/half")).unwrap();
    let white = half_variant(&format!("newmtl wall\nKd 1 1 1\n{LIGHT}"));
    let white = Scene::load_obj_dir(white.path()).unwrap();
    let s = PathSettings {
        spp: 16,
        ..Default::default()
    };
    let (a, _) = pathtrace::render(&textured, &half_camera(), &s, &Silent).unwrap();
    let (b, _) = pathtrace::render(&white, &half_camera(), &s, &Silent).unwrap();
    let black = columns_mean(&a, 0, 30);
    let (lit_a, lit_b) = (columns_mean(&a, 34, 64), columns_mean(&b, 34, 64));
    assert!(black < 1e-6 * lit_b, "{black}");
    // The same random numbers where the texel is 1: identical paths.
    assert!((lit_a - lit_b).abs() < 1e-4 * lit_b, "{lit_a} vs {lit_b}");
}

/// `map_Kd` naming a missing file: an error naming the texture and the
/// MTL line; the CLI exits 1 and writes no image.
#[test]
fn a_missing_texture_is_an_error_naming_it() {
    let dir = half_variant(&format!(
        "newmtl wall\nKd 1 1 1\nmap_Kd -s 2 2 nowhere.png\n{LIGHT}"
    ));
    let e = Scene::load_obj_dir(dir.path()).unwrap_err().to_string();
    assert!(
        e.contains("nowhere.png") && e.contains("materials.mtl:3"),
        "{e}"
    );
    let out = dir.path().join("out.exr");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_twopass"))
        .args(["render"])
        .arg(dir.path().join("wall.obj"))
        .arg(dir.path().join("light.obj"))
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("nowhere.png") && !err.contains("panicked"),
        "{err}"
    );
    assert!(!out.exists());
    // An unreadable one (not an image) too.
    std::fs::write(dir.path().join("bad.png"), b"not a png").unwrap();
    std::fs::write(
        dir.path().join("materials.mtl"),
        format!("newmtl wall\nmap_Kd bad.png\n{LIGHT}"),
    )
    .unwrap();
    let e = Scene::load_obj_dir(dir.path()).unwrap_err().to_string();
    assert!(
        e.contains("bad.png") && e.contains("materials.mtl:2"),
        "{e}"
    );
}

/// `vt` is flipped (v -> 1 - v) and `-clamp on` clamps.
#[test]
fn vt_is_flipped_and_clamp_is_read() {
    let dir = half_variant(&format!(
        "newmtl wall\nKd 1 1 1\nmap_Kd -clamp on half.png\n{LIGHT}"
    ));
    let scene = Scene::load_obj_dir(dir.path()).unwrap();
    let p = scene.polygons().iter().find(|p| p.uvs.is_some()).unwrap();
    let uv = p.uvs.as_ref().unwrap();
    // Corner (0, 0, 0) has vt (0, 0): uv (0, 1); corner (1, 1, 0) vt (1, 1): uv (1, 0).
    assert_eq!(uv[0], twopass::scene::texture::Vec2::new(0.0, 1.0));
    assert_eq!(uv[2], twopass::scene::texture::Vec2::new(1.0, 0.0));
    let m = scene.material(p.material).kd_map.as_ref().unwrap();
    assert_eq!(m.wrap, [twopass::scene::texture::Wrap::Clamp; 2]);
    // Clamped: far right stays white, far left black; repeated it would wrap.
    assert_eq!(
        m.sample(twopass::scene::texture::Vec2::new(1.7, 0.5)).0[0],
        1.0
    );
    assert_eq!(
        m.sample(twopass::scene::texture::Vec2::new(-0.7, 0.5)).0[0],
        0.0
    );
}

/// The textured Cornell box (the back wall an 8 x 8 checker with a red top
/// row: a flipped or mirrored texture fails) against Mitsuba 3
/// (`tests/data/texture/cornell/reference.exr`, 64 x 64, 16384 spp, its own
/// clamped noise, from reference.json, removed in quadrature), both by the
/// two-pass method at the default settings and by our path tracer at 512
/// spp. Bounds:
/// - two-pass: clamped relative RMSE below 7 % (measured 5.3 %; the
///   untextured box at this size against its reference downsampled
///   measures 4.4 %), the mean over the back wall's region within 5 % in
///   every band (measured +2.9 to +4.2 %; the untextured box measures +2.3
///   to +2.9 % there: the method's own bias at these settings);
/// - path tracer: clamped relative RMSE below 12 % (its noise at 512 spp
///   and the reference's: measured 8.4 %), the back wall's mean within 2 %
///   (measured -0.03 to +0.08 %).
#[test]
fn textured_cornell_box_matches_mitsuba() {
    let dir = data("texture/cornell");
    let scene = Scene::load_obj_dir(&dir).unwrap();
    let camera = Camera::load(&dir.join("camera.json")).unwrap();
    let reference = Image::read(&dir.join("reference.exr")).unwrap();
    let info = common::json("texture/cornell/reference.json");
    let noise = info["noise_clamped_abs"].as_f64().unwrap();
    let settings = Settings::default();
    let solution = Solution::compute(&scene, &settings, &Silent).unwrap();
    let (twopass_img, _) =
        twopass::render::postprocess::render(&solution, &camera, &settings.render, &Silent)
            .unwrap();
    let ps = PathSettings {
        spp: 512,
        ..Default::default()
    };
    let (pt_img, _) = pathtrace::render(&scene, &camera, &ps, &Silent).unwrap();
    // The back wall's region, clear of the blocks: image rows 10..26,
    // columns 12..52 at 64 x 64.
    let (w, h) = (camera.width, camera.height);
    let mask: Vec<bool> = (0..w * h)
        .map(|i| (10..26).contains(&(i / w)) && (12..52).contains(&(i % w)))
        .collect();
    let theirs = masked_mean(&reference, &mask);
    let mut failures = Vec::new();
    for (name, img, bound, mean_bound) in [
        ("two-pass", &twopass_img, 0.07, 0.05),
        ("path tracer", &pt_img, 0.12, 0.02),
    ] {
        let m = compare(img, &reference, noise).unwrap();
        let ours = masked_mean(img, &mask);
        let ratio: Vec<f64> = ours.iter().zip(&theirs).map(|(a, b)| a / b).collect();
        let ok = m.rel_rmse_clamped_debiased < bound
            && ratio.iter().all(|r| (r - 1.0).abs() < mean_bound);
        if !ok {
            let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/test-evidence");
            std::fs::create_dir_all(&out).unwrap();
            img.write(
                &out.join(format!("texture-cornell-{}.exr", name.replace(' ', "-"))),
                0.0,
            )
            .unwrap();
        }
        let line = format!(
            "{name}: clamped relative RMSE {:.4} (debiased {:.4}), back wall ratio {ratio:?}",
            m.rel_rmse_clamped, m.rel_rmse_clamped_debiased
        );
        eprintln!("{line}");
        if !ok {
            failures.push(line);
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// A JPEG texture loads as a PNG does (sRGB, decoded to linear), and the
/// TOML key `kd_map` gives an OBJ's faces (with their `vt`) a texture; a
/// missing one is an error naming it.
#[test]
fn jpeg_textures_and_the_toml_kd_map_key() {
    let dir = half_variant(&format!("newmtl wall\nKd 1 1 1\nmap_Kd grey.jpg\n{LIGHT}"));
    // A uniform sRGB 188 (linear 0.5) JPEG, written by the image crate.
    let img = image::RgbImage::from_pixel(16, 16, image::Rgb([188, 188, 188]));
    img.save(dir.path().join("grey.jpg")).unwrap();
    let scene = Scene::load_obj_dir(dir.path()).unwrap();
    let m = scene
        .materials()
        .iter()
        .find_map(|m| m.kd_map.as_ref())
        .unwrap();
    let mean = m.texture.mean().0[0];
    assert!((mean - 0.5).abs() < 0.01, "{mean}");
    let toml = |map: &str| {
        format!(
            "[camera]\neye = [0.5, 0.5, 0.45]\ntarget = [0.5, 0.5, 0]\nup = [0, 1, 0]\nvfov_deg = 90\nwidth = 16\nheight = 16\n\
             [materials.tex]\nkd = 0.8\nkd_map = \"{map}\"\n\
             [[objects]]\nobj = \"wall.obj\"\nmaterial = \"tex\"\n"
        )
    };
    let path = dir.path().join("scene.toml");
    std::fs::write(&path, toml("half.png")).unwrap();
    let f = twopass::scene::file::load(&path).unwrap();
    let p = &f.scene.polygons()[0];
    assert!(p.uvs.is_some());
    assert!(f.scene.material(p.material).kd_map.is_some());
    std::fs::write(&path, toml("gone.png")).unwrap();
    let e = twopass::scene::file::load(&path).unwrap_err().to_string();
    assert!(e.contains("gone.png") && e.contains("scene.toml"), "{e}");
}

/// A saved textured solution renders the same image once read back (the
/// texture is stored as its file and decoded again).
#[test]
fn a_saved_textured_solution_renders_the_same_image() {
    let scene = Scene::load_obj_dir(&data("texture/half")).unwrap();
    let settings = half_settings(Method::Hemicube);
    let solution = Solution::compute(&scene, &settings, &Silent).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("half.tpsol");
    solution.save(&path).unwrap();
    let back = Solution::load(&path).unwrap();
    assert!(back.mesh().is_textured());
    let render = |s: &Solution| {
        twopass::render::postprocess::render(s, &half_camera(), &settings.render, &Silent)
            .unwrap()
            .0
    };
    assert_eq!(render(&solution).pixels(), render(&back).pixels());
}
