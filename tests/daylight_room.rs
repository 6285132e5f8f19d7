//! A room lit by a uniform sky and a sun through a window, against Mitsuba
//! 3 (`tests/data/daylight/`: `room.toml` + `room_lights.json`, rendered by
//! `bench/mitsuba/mitsuba_daylight.py` at 16384 spp into
//! `room_mitsuba.exr`; the command is in that folder's README).
//!
//! Compared on 4 x 4 pixel bins (24 x 24 of the 96 x 96 image), so the
//! path tracer's noise is averaged down: the relative L1 difference
//! sum |a - b| / sum b over bins and bands, the image mean per band, and
//! the mean over the sun patch (the pixels whose reference exceeds 1 in
//! the red band, the floor and wall the sun reaches, less the patch's
//! outline: pixels with a neighbour outside it).
//!
//! - Path tracer at 256 spp: L1 below 2 % (measured 1.2 %, its own noise),
//!   means within 0.5 % (0.06 %), sun patch within 1 % (0.02 %).
//! - Two-pass (the scene file's default preprocess + postprocess): L1
//!   below 8 %, means within 3 %, sun patch within 6 % (measured:
//!   5.0 %, -1.6 %, -3.7 %; the
//!   mesh's Gouraud shading softens the sun patch's hard edges).
//! - The same room lit by a point light under its ceiling instead
//!   (`room_point_lights.json`, Mitsuba `point`, 8192 spp,
//!   `room_point_mitsuba.exr`; no sun patch): the path tracer at 256 spp
//!   within the bounds above (measured L1 1.2 %, means 0.01 %), the
//!   two-pass L1 below 3 %, means within 1 % (measured 1.2 %, 0.2 %).
//! - A spot light instead (`room_spot_lights.json`, Mitsuba `spot`, 8192
//!   spp, `room_spot_mitsuba.exr`), cones 0.5 and 0.501 rad: Mitsuba's
//!   falloff between them is linear in the angle, glTF's t^2 in the cosine
//!   with a 1e-3 floor on the cosines' difference, which gives 0.35 % less
//!   flux; the path tracer's means, divided by that ratio (integrated over
//!   the cone), within 0.3 % (measured 0.03 %), L1 below 2 % (1.5 %); the
//!   two-pass L1 below 7 %, means within 2 % (measured
//!   4.2 %, -1.0 %: the spot's hard edge on the mesh).

use std::path::{Path, PathBuf};

use serde_json::Value;
use twopass::base::math::{Frame, Vec3};
use twopass::base::progress::Silent;
use twopass::render::pathtrace::{self, PathSettings};
use twopass::render::postprocess::Postprocess;
use twopass::scene::file::{self, SceneFile};
use twopass::scene::light::{PointLight, Sky, Spot, Sun};
use twopass::{Image, Rgb, Solution};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/daylight")
        .join(name)
}

fn rgb(v: &Value) -> Rgb {
    Rgb::new(
        v[0].as_f64().unwrap() as f32,
        v[1].as_f64().unwrap() as f32,
        v[2].as_f64().unwrap() as f32,
    )
}

/// The room with the lights of `lights` (a JSON file beside it: a uniform
/// sky, a point sun, point and spot lights; each optional).
fn room(lights: &str) -> SceneFile {
    let path = data("room.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut f = file::parse(&text, &path).unwrap();
    let v: Value = serde_json::from_str(&std::fs::read_to_string(data(lights)).unwrap()).unwrap();
    let l = f.scene.lights_mut();
    if !v["sky_radiance"].is_null() {
        l.sky = Some(Sky::uniform(rgb(&v["sky_radiance"])));
    }
    if !v["sun_direction"].is_null() {
        l.push(Sun {
            direction: Vec3::from(rgb(&v["sun_direction"]).0).normalize(),
            irradiance: rgb(&v["sun_irradiance"]),
            angular_diameter: 0.0,
        });
    }
    for (k, p) in v["points"].as_array().into_iter().flatten().enumerate() {
        l.push(PointLight {
            name: format!("point{k}"),
            position: Vec3::from(rgb(&p["position"]).0),
            intensity: rgb(&p["intensity"]),
            spot: p.get("spot").map(|s| Spot {
                direction: Vec3::from(rgb(&s["direction"]).0).normalize(),
                inner_cone: s["inner_cone"].as_f64().unwrap() as f32,
                outer_cone: s["outer_cone"].as_f64().unwrap() as f32,
            }),
        });
    }
    f
}

/// Means of `k x k` bins, per band.
fn bins(img: &Image, k: u32) -> Vec<[f64; 3]> {
    let (w, h) = (img.width() / k, img.height() / k);
    let mut out = vec![[0.0; 3]; (w * h) as usize];
    for y in 0..h * k {
        for x in 0..w * k {
            let p = img.get(x, y);
            let b = &mut out[((y / k) * w + x / k) as usize];
            for c in 0..3 {
                b[c] += p.0[c] as f64 / (k * k) as f64;
            }
        }
    }
    out
}

struct Figures {
    l1: f64,
    mean_ratio: [f64; 3],
    /// Over the sun patch's inside (1 without a sun).
    patch_ratio: [f64; 3],
}

fn figures(test: &Image, reference: &Image, sun: bool) -> Figures {
    assert_eq!(
        (test.width(), test.height()),
        (reference.width(), reference.height())
    );
    let (a, b) = (bins(test, 4), bins(reference, 4));
    let (mut diff, mut total) = (0.0, 0.0);
    for (p, q) in a.iter().zip(&b) {
        for c in 0..3 {
            diff += (p[c] - q[c]).abs();
            total += q[c];
        }
    }
    let (ma, mb) = (test.mean(), reference.mean());
    // The sun patch, less its outline (pixels whose 3 x 3 neighbourhood is
    // all in it): a mesh's shadow edges are smoother than the pixels'.
    let (w, h) = (reference.width() as i64, reference.height() as i64);
    let lit = |x: i64, y: i64| {
        (0..w).contains(&x) && (0..h).contains(&y) && reference.get(x as u32, y as u32).0[0] > 1.0
    };
    let (mut pa, mut pb, mut n) = ([0.0; 3], [0.0; 3], 0);
    for y in 0..h {
        for x in 0..w {
            if (-1..=1).all(|j| (-1..=1).all(|i| lit(x + i, y + j))) {
                n += 1;
                let (p, q) = (
                    test.get(x as u32, y as u32),
                    reference.get(x as u32, y as u32),
                );
                for c in 0..3 {
                    pa[c] += p.0[c] as f64;
                    pb[c] += q.0[c] as f64;
                }
            }
        }
    }
    assert!(!sun || n > 100, "the sun patch's inside covers {n} pixels");
    Figures {
        l1: diff / total,
        mean_ratio: [0, 1, 2].map(|c| ma[c] / mb[c]),
        patch_ratio: [0, 1, 2].map(|c| if sun { pa[c] / pb[c] } else { 1.0 }),
    }
}

fn check(name: &str, f: &Figures, l1: f64, mean: f64, patch: f64) {
    eprintln!(
        "{name}: L1 {:.4}, mean ratio {:?}, sun patch ratio {:?}",
        f.l1, f.mean_ratio, f.patch_ratio
    );
    assert!(f.l1 < l1, "{name}: binned L1 {}", f.l1);
    for c in 0..3 {
        assert!(
            (f.mean_ratio[c] - 1.0).abs() < mean,
            "{name}: mean ratio {:?}",
            f.mean_ratio
        );
        assert!(
            (f.patch_ratio[c] - 1.0).abs() < patch,
            "{name}: sun patch ratio {:?}",
            f.patch_ratio
        );
    }
}

fn reference(name: &str) -> Image {
    Image::read(&data(name)).unwrap()
}

/// Writes `img` to `$TWOPASS_TEST_OUT/name` when that is set.
fn keep(img: &Image, name: &str) {
    if let Some(dir) = std::env::var_os("TWOPASS_TEST_OUT") {
        img.write(&Path::new(&dir).join(name), 0.0).unwrap();
    }
}

#[test]
fn path_tracer_matches_mitsuba_in_the_sunlit_room() {
    let f = room("room_lights.json");
    let cam = f.camera.unwrap();
    let s = PathSettings {
        spp: 256,
        ..Default::default()
    };
    let (img, _) = pathtrace::render(&f.scene, &cam, &s, &Silent).unwrap();
    keep(&img, "room_pathtrace.exr");
    check(
        "path tracer",
        &figures(&img, &reference("room_mitsuba.exr"), true),
        0.02,
        0.005,
        0.01,
    );
}

#[test]

fn two_pass_matches_mitsuba_in_the_sunlit_room() {
    let f = room("room_lights.json");
    let cam = f.camera.unwrap();
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
    let (img, _) = Postprocess::new(&sol, &f.settings.render)
        .unwrap()
        .render(&cam, &Silent)
        .unwrap();
    keep(&img, "room_twopass.exr");
    check(
        "two-pass",
        &figures(&img, &reference("room_mitsuba.exr"), true),
        0.08,
        0.03,
        0.06,
    );
}

#[test]
fn path_tracer_matches_mitsuba_in_the_room_lit_by_a_point_light() {
    let f = room("room_point_lights.json");
    let cam = f.camera.unwrap();
    let s = PathSettings {
        spp: 256,
        ..Default::default()
    };
    let (img, _) = pathtrace::render(&f.scene, &cam, &s, &Silent).unwrap();
    keep(&img, "room_point_pathtrace.exr");
    let fig = figures(&img, &reference("room_point_mitsuba.exr"), false);
    check("path tracer, point light", &fig, 0.02, 0.005, 1.0);
}

#[test]

fn two_pass_matches_mitsuba_in_the_room_lit_by_a_point_light() {
    let f = room("room_point_lights.json");
    let cam = f.camera.unwrap();
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
    let (img, _) = Postprocess::new(&sol, &f.settings.render)
        .unwrap()
        .render(&cam, &Silent)
        .unwrap();
    keep(&img, "room_point_twopass.exr");
    let fig = figures(&img, &reference("room_point_mitsuba.exr"), false);
    check("two-pass, point light", &fig, 0.03, 0.01, 1.0);
}

/// The spot's flux by glTF's falloff ([`PointLight::intensity_towards`]:
/// t^2, t linear in the cosine, with glTF's 1e-3 floor on the cosines'
/// difference) over its flux by Mitsuba's (`spot`: linear in the angle
/// from `beam_width` to `cutoff_angle`), integrated over the cone.
fn spot_flux_ratio(light: &PointLight) -> f64 {
    let s = light.spot.unwrap();
    let (ti, to) = (s.inner_cone as f64, s.outer_cone as f64);
    let (mut ours, mut theirs) = (0.0, 0.0);
    let n = 100_000;
    for k in 0..n {
        let th = (k as f64 + 0.5) / n as f64 * (to + 0.1);
        let d = Frame::from_normal(s.direction).to_world(Vec3::new(
            th.sin() as f32,
            0.0,
            th.cos() as f32,
        ));
        let w = th.sin();
        ours += light.intensity_towards(d).0[0] as f64 / light.intensity.0[0] as f64 * w;
        theirs += if th > to {
            0.0
        } else if th <= ti {
            1.0
        } else {
            (to - th) / (to - ti)
        } * w;
    }
    ours / theirs
}

#[test]
fn path_tracer_matches_mitsuba_in_the_room_lit_by_a_spot_light() {
    let f = room("room_spot_lights.json");
    let cam = f.camera.clone().unwrap();
    let s = PathSettings {
        spp: 256,
        ..Default::default()
    };
    let (img, _) = pathtrace::render(&f.scene, &cam, &s, &Silent).unwrap();
    keep(&img, "room_spot_pathtrace.exr");
    let mut fig = figures(&img, &reference("room_spot_mitsuba.exr"), false);
    // The falloffs differ between the cones (0.5 and 0.501 rad): -0.35 %
    // of the flux, which the means follow.
    let expected = spot_flux_ratio(f.scene.lights().of_type::<PointLight>().next().unwrap());
    assert!((expected - 0.9965).abs() < 5e-4, "{expected}");
    fig.mean_ratio = fig.mean_ratio.map(|r| r / expected);
    check("path tracer, spot light", &fig, 0.02, 0.003, 1.0);
}

#[test]

fn two_pass_matches_mitsuba_in_the_room_lit_by_a_spot_light() {
    let f = room("room_spot_lights.json");
    let cam = f.camera.clone().unwrap();
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
    let (img, _) = Postprocess::new(&sol, &f.settings.render)
        .unwrap()
        .render(&cam, &Silent)
        .unwrap();
    keep(&img, "room_spot_twopass.exr");
    let mut fig = figures(&img, &reference("room_spot_mitsuba.exr"), false);
    let expected = spot_flux_ratio(f.scene.lights().of_type::<PointLight>().next().unwrap());
    fig.mean_ratio = fig.mean_ratio.map(|r| r / expected);
    check("two-pass, spot light", &fig, 0.07, 0.02, 1.0);
}
