//! Daylight in the renderers (issue 10, items 3 and 4): the sky seen by
//! escaping rays, suns and point lights by next-event estimation.
//!
//! Path tracer, against closed forms:
//! - an open horizontal plane (kd rho) under a uniform sky L has radiance
//!   rho L (every path escapes after one bounce: exact, 1e-5);
//! - under the CIE overcast sky 7/9 rho L_z (image mean, 1 %; about 6
//!   standard deviations at 18k samples);
//! - a plane at angle theta to a point sun of irradiance E: rho E cos / pi
//!   at every pixel (1e-5; black past 90 deg); a disc sun of 0.53 deg the
//!   same on the image mean (1e-3);
//! - a point light of intensity I at height h: rho I cos^3 / (pi h^2) at
//!   every pixel (2 %, about 5 standard deviations of the 64 jittered
//!   samples against the footprint integrated by 8 x 8 sub-samples; the
//!   image mean 0.3 %); a spot light (cones 0.3 and 1.2 rad) the same times
//!   its glTF falloff (3 % per pixel at 128 spp: steeper across the cone).
//!
//! Postprocess (a diffuse-black scene, so nothing depends on the
//! preprocess's share of the daylight):
//! - background pixels show the sky's radiance in their direction exactly
//!   (uniform, and the CIE sky's variation with elevation);
//! - an ideal mirror of reflectance ks shows ks L_sky(mirror direction);
//! - a glossy surface (spread 0.3) under a uniform sky shows ks L, with
//!   frusta ray cast or z-buffered, and the two agree under the CIE sky.
//! - the outline of a surface against the sky is refined at `edge_spp`
//!   (only the pixels that straddle it) and shows its covered fraction.
//!
//! Window panes: the sun through a thin filter of transmittance tf gives
//! tf rho E cos / pi (exact), through thin clear glass (1 - R_slab(theta))
//! rho E cos / pi (1 %, R_slab = 2r / (1 + r) from the Fresnel equations).
//!
//! Glint: a glossy floor shows a sun through its lobe, ks E pdf(alpha), in
//! the postprocess at each pixel (1e-4) and in the path tracer on the
//! image mean (2 %); seen through a thin filter pane of transmittance tf,
//! tf^2 ks E pdf(alpha) (the light passes the pane both ways).
//!
//! The sun-and-sky room against Mitsuba 3 is in `daylight_room.rs`.

use std::f32::consts::PI;
use std::path::Path;

use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::render::pathtrace::{self, PathSettings};
use twopass::render::postprocess::Postprocess;
use twopass::scene::camera::Camera;
use twopass::scene::file;
use twopass::scene::light::{PointLight, Sky, SkyModel, Spot, Sun, SUN_ANGULAR_DIAMETER};
use twopass::scene::lobe::reflect;
use twopass::scene::settings::FrustumVisibility;
use twopass::{Image, Rgb, Scene, Solution};

const RHO: [f32; 3] = [0.2, 0.5, 0.8];

/// A large horizontal plane y = 0 facing +Y, diffuse `RHO` (or the
/// material given).
fn plane_scene(material: &str) -> Scene {
    let text = format!(
        r#"
[materials.m]
{material}
[[objects]]
quad = {{ corner = [-100, 0, -100], u = [0, 0, 200], v = [200, 0, 0] }}
material = "m"
"#
    );
    file::parse(&text, Path::new("plane.toml")).unwrap().scene
}

fn diffuse_plane() -> Scene {
    plane_scene(&format!("kd = {RHO:?}"))
}

fn camera(eye: [f32; 3], target: [f32; 3], up: [f32; 3], vfov: f32, n: u32) -> Camera {
    Camera {
        eye,
        target,
        up,
        vfov_deg: vfov,
        width: n,
        height: n,
    }
}

/// Looking straight down at the plane from height 2.
fn down_camera(n: u32) -> Camera {
    camera([0.0, 2.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 60.0, n)
}

fn trace(scene: &Scene, cam: &Camera, spp: u32) -> Image {
    let s = PathSettings {
        spp,
        ..Default::default()
    };
    pathtrace::render(scene, cam, &s, &Silent).unwrap().0
}

fn cie(zenith: Rgb) -> Sky {
    Sky {
        model: SkyModel::CieOvercast { zenith },
        up: Vec3::Y,
    }
}

fn rel(a: f32, b: f32) -> f32 {
    (a - b).abs() / b.abs().max(1e-12)
}

#[test]
fn path_tracer_open_plane_under_a_uniform_sky_is_rho_l() {
    let l = Rgb::new(1.0, 2.0, 3.0);
    let mut scene = diffuse_plane();
    scene.lights_mut().sky = Some(Sky::uniform(l));
    let img = trace(&scene, &down_camera(16), 8);
    for p in img.pixels() {
        for c in 0..3 {
            assert!(rel(p.0[c], RHO[c] * l.0[c]) < 1e-5, "{p:?}");
        }
    }
}

#[test]
fn path_tracer_open_plane_under_the_cie_sky_is_seven_ninths_rho_lz() {
    let lz = Rgb::new(1.0, 2.0, 3.0);
    let mut scene = diffuse_plane();
    scene.lights_mut().sky = Some(cie(lz));
    let img = trace(&scene, &down_camera(24), 32);
    let mean = img.mean();
    for c in 0..3 {
        let want = 7.0 / 9.0 * RHO[c] as f64 * lz.0[c] as f64;
        assert!(
            (mean[c] / want - 1.0).abs() < 0.01,
            "band {c}: {} vs {want}",
            mean[c]
        );
    }
}

#[test]
fn path_tracer_plane_at_theta_to_the_sun_is_rho_e_cos_over_pi() {
    let e = Rgb::new(100.0, 200.0, 300.0);
    for deg in [0.0f32, 30.0, 60.0, 80.0, 100.0] {
        let th = deg.to_radians();
        for diameter in [0.0, SUN_ANGULAR_DIAMETER] {
            let mut scene = diffuse_plane();
            scene.lights_mut().push(Sun {
                direction: Vec3::new(th.sin(), th.cos(), 0.0),
                irradiance: e,
                angular_diameter: diameter,
            });
            let img = trace(&scene, &down_camera(12), 8);
            let want = |c: usize| RHO[c] * e.0[c] * th.cos().max(0.0) / PI;
            if diameter == 0.0 {
                for p in img.pixels() {
                    for c in 0..3 {
                        assert!(
                            (p.0[c] - want(c)).abs() <= 1e-5 * e.0[c],
                            "{deg} deg: {p:?}"
                        );
                    }
                }
            } else {
                let mean = img.mean();
                for c in 0..3 {
                    let err = (mean[c] as f32 - want(c)).abs();
                    assert!(err <= 1e-3 * e.0[c], "disc sun, {deg} deg: {mean:?}");
                }
            }
        }
    }
}

/// Every pixel of a down-looking render of the plane against `expected`
/// (radiance at a plane point), the pixel's footprint integrated by 8 x 8
/// sub-samples: within `tol` of the larger of the pixel's value and a tenth
/// of the image's peak (where the value falls to 0 the footprint's jitter
/// noise is absolute), and the image mean within 0.3 %.
fn check_footprints(img: &Image, cam: &Camera, tol: f32, expected: impl Fn(Vec3) -> Rgb) {
    let view = cam.view();
    let eye = Vec3::from(cam.eye);
    let mut wants = Vec::new();
    for y in 0..cam.height {
        for x in 0..cam.width {
            let mut want = Rgb::BLACK;
            for j in 0..8 {
                for i in 0..8 {
                    let d = view.direction(
                        x as f32 + (i as f32 + 0.5) / 8.0,
                        y as f32 + (j as f32 + 0.5) / 8.0,
                    );
                    let q = eye + d * (-eye.y / d.y);
                    want += expected(q) / 64.0;
                }
            }
            wants.push(want);
        }
    }
    let peak = wants.iter().fold(0.0f32, |m, w| m.max(w.max_component()));
    let (mut sum_got, mut sum_want) = (0.0f64, 0.0f64);
    for (k, want) in wants.iter().enumerate() {
        let (x, y) = (k as u32 % cam.width, k as u32 / cam.width);
        let got = img.get(x, y);
        sum_got += got.sum() as f64;
        sum_want += want.sum() as f64;
        for c in 0..3 {
            let scale = want.0[c].max(0.1 * peak * want.0[c] / want.max_component().max(1e-30));
            let scale = scale.max(1e-3 * peak);
            assert!(
                (got.0[c] - want.0[c]).abs() <= tol * scale,
                "pixel ({x}, {y}) band {c}: {} vs {}",
                got.0[c],
                want.0[c]
            );
        }
    }
    assert!(
        (sum_got / sum_want - 1.0).abs() < 0.003,
        "image mean {sum_got} vs {sum_want}"
    );
}

#[test]
fn path_tracer_point_light_over_a_plane_falls_off_as_cos_cubed() {
    let h = 1.0;
    let intensity = Rgb::new(5.0, 10.0, 15.0);
    let cam = camera([0.0, 3.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 70.0, 48);
    let mut scene = diffuse_plane();
    scene.lights_mut().push(PointLight {
        name: "bulb".into(),
        position: Vec3::new(0.0, h, 0.0),
        intensity,
        spot: None,
    });
    let img = trace(&scene, &cam, 64);
    let rho = Rgb(RHO);
    check_footprints(&img, &cam, 0.02, |q| {
        let r2 = q.x * q.x + q.z * q.z + h * h;
        let cos = h / r2.sqrt();
        rho * intensity * (cos * cos * cos / (PI * h * h))
    });

    // A spot pointing down: the same times the glTF falloff.
    let spot = PointLight {
        name: "spot".into(),
        position: Vec3::new(0.0, h, 0.0),
        intensity,
        spot: Some(Spot {
            direction: -Vec3::Y,
            inner_cone: 0.3,
            outer_cone: 1.2,
        }),
    };
    scene.lights_mut().retain(|_| false);
    scene.lights_mut().push(spot.clone());
    let img = trace(&scene, &cam, 128);
    check_footprints(&img, &cam, 0.03, |q| {
        let to = q - spot.position;
        let r2 = to.length_squared();
        let cos = h / r2.sqrt();
        // glTF KHR_lights_punctual's reference falloff (its README), not
        // twopass's own `intensity_towards`.
        let s = spot.spot.unwrap();
        let scale = 1.0 / 0.001f32.max(s.inner_cone.cos() - s.outer_cone.cos());
        let offset = -s.outer_cone.cos() * scale;
        let cd = to.normalize().dot(s.direction);
        let att = (cd * scale + offset).clamp(0.0, 1.0).powi(2);
        rho * spot.intensity * (att * cos / (PI * r2))
    });
}

/// The postprocess of `scene` (solved at the defaults) from `cam` at one
/// sample per pixel at its centre, no outline refinement.
fn post_render(scene: &Scene, cam: &Camera, vis: FrustumVisibility) -> Image {
    let mut settings = twopass::Settings::default();
    settings.render.spp = 1;
    settings.render.edge_spp = 0;
    settings.render.frustum_visibility = vis;
    let sol = Solution::compute(scene, &settings, &Silent).unwrap();
    Postprocess::new(&sol, &settings.render)
        .unwrap()
        .render(cam, &Silent)
        .unwrap()
        .0
}

/// The unit direction through the centre of pixel `(x, y)`.
fn centre_dir(cam: &Camera, x: u32, y: u32) -> Vec3 {
    cam.view()
        .direction(x as f32 + 0.5, y as f32 + 0.5)
        .normalize()
}

#[test]
fn postprocess_background_shows_the_sky() {
    // Looking at the horizon; the only surface is behind the camera.
    let cam = camera([0.0, 1.0, 0.0], [0.0, 1.0, -1.0], [0.0, 1.0, 0.0], 90.0, 32);
    let mut scene = file::parse(
        r#"
[materials.m]
kd = 0.5
[[objects]]
quad = { corner = [-1, 0, 5], u = [2, 0, 0], v = [0, 2, 0] }
material = "m"
"#,
        Path::new("behind.toml"),
    )
    .unwrap()
    .scene;
    scene.lights_mut().sky = Some(Sky::uniform(Rgb::new(1.0, 2.0, 3.0)));
    let img = post_render(&scene, &cam, FrustumVisibility::Raycast);
    for p in img.pixels() {
        assert_eq!(*p, Rgb::new(1.0, 2.0, 3.0));
    }
    let lz = Rgb::new(1.0, 2.0, 3.0);
    scene.lights_mut().sky = Some(cie(lz));
    let img = post_render(&scene, &cam, FrustumVisibility::Raycast);
    for y in 0..cam.height {
        for x in 0..cam.width {
            let d = centre_dir(&cam, x, y);
            let c = d.y;
            let want = if c > 0.0 {
                lz * ((1.0 + 2.0 * c) / 3.0)
            } else {
                Rgb::BLACK
            };
            let got = img.get(x, y);
            for b in 0..3 {
                assert!((got.0[b] - want.0[b]).abs() < 1e-5 * lz.0[b], "({x}, {y})");
            }
        }
    }
    // Brightest at the top row, L_z / 3 just above the horizon, black below.
    assert!(img.get(16, 0).0[0] > 0.75 * lz.0[0]);
    assert!((img.get(16, 15).0[0] / lz.0[0] - 1.0 / 3.0).abs() < 0.05);
    assert_eq!(img.get(16, 16), Rgb::BLACK);
}

/// Looking down at 45 degrees onto the plane y = 0 from height 1: every
/// pixel sees the plane.
fn oblique_camera() -> Camera {
    camera([0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0], 40.0, 24)
}

#[test]
fn postprocess_mirror_reflects_the_sky() {
    let cam = oblique_camera();
    let l = Rgb::new(1.0, 2.0, 3.0);
    let mut scene = plane_scene("kd = 0\nks = 1\nspread = 0");
    scene.lights_mut().sky = Some(Sky::uniform(l));
    let img = post_render(&scene, &cam, FrustumVisibility::Raycast);
    for p in img.pixels() {
        assert_eq!(*p, l);
    }
    // ks 0.7 under the CIE sky: ks L(reflected direction).
    let mut scene = plane_scene("kd = 0\nks = 0.7\nspread = 0");
    scene.lights_mut().sky = Some(cie(l));
    let img = post_render(&scene, &cam, FrustumVisibility::Raycast);
    for y in 0..cam.height {
        for x in 0..cam.width {
            let r = reflect(centre_dir(&cam, x, y), Vec3::Y);
            let want = l * (0.7 * (1.0 + 2.0 * r.y) / 3.0);
            let got = img.get(x, y);
            for b in 0..3 {
                assert!(
                    rel(got.0[b], want.0[b]) < 1e-4,
                    "({x}, {y}) {got:?} {want:?}"
                );
            }
        }
    }
}

#[test]
fn postprocess_glossy_surface_under_a_uniform_sky_is_ks_l() {
    let cam = oblique_camera();
    let l = Rgb::new(1.0, 2.0, 3.0);
    let mut scene = plane_scene("kd = 0\nks = 0.8\nspread = 0.3");
    scene.lights_mut().sky = Some(Sky::uniform(l));
    for vis in [FrustumVisibility::Raycast, FrustumVisibility::Zbuffer] {
        let img = post_render(&scene, &cam, vis);
        for p in img.pixels() {
            for b in 0..3 {
                assert!(rel(p.0[b], 0.8 * l.0[b]) < 1e-4, "{vis:?}: {p:?}");
            }
        }
    }
    // Under the CIE sky the z-buffered frusta see the same sky as the cast
    // ones, and the result is close to ks L(mirror direction).
    scene.lights_mut().sky = Some(cie(l));
    let a = post_render(&scene, &cam, FrustumVisibility::Raycast);
    let b = post_render(&scene, &cam, FrustumVisibility::Zbuffer);
    for y in 0..cam.height {
        for x in 0..cam.width {
            let (pa, pb) = (a.get(x, y), b.get(x, y));
            let r = reflect(centre_dir(&cam, x, y), Vec3::Y);
            let mirror = 0.8 * l.0[0] * (1.0 + 2.0 * r.y) / 3.0;
            assert!(
                rel(pa.0[0], mirror) < 0.02,
                "({x}, {y}): {pa:?} vs {mirror}"
            );
            for c in 0..3 {
                assert!(rel(pa.0[c], pb.0[c]) < 1e-4, "({x}, {y}): {pa:?} vs {pb:?}");
            }
        }
    }
}

/// A glossy floor (ks 0.8, spread 0.3) under a sun near the mirror
/// direction of the view: both renderers show the glint ks E pdf(alpha),
/// alpha the angle between the pixel's mirror direction and the sun, pdf
/// the lobe's density per solid angle (the glossy lobe's share of a delta
/// light); black outside the lobe's cone.
#[test]
fn glossy_surfaces_show_the_sun_through_their_lobe() {
    let cam = oblique_camera();
    let e = Rgb::new(10.0, 20.0, 30.0);
    let mut scene = plane_scene("kd = 0\nks = 0.8\nspread = 0.3");
    // The mirror direction of the image centre, turned by 0.05 rad.
    let centre = reflect(centre_dir(&cam, 12, 12), Vec3::Y);
    let sun_dir = (centre + Vec3::X * 0.05).normalize();
    scene.lights_mut().push(Sun {
        direction: sun_dir,
        irradiance: e,
        angular_diameter: 0.0,
    });
    let lobe = twopass::scene::lobe::Lobe::new(0.3).unwrap();
    let post = post_render(&scene, &cam, FrustumVisibility::Raycast);
    let mut lit = 0;
    for y in 0..cam.height {
        for x in 0..cam.width {
            let r = reflect(centre_dir(&cam, x, y), Vec3::Y);
            let want = e * (0.8 * lobe.pdf(r.dot(sun_dir) as f64) as f32);
            let got = post.get(x, y);
            for c in 0..3 {
                assert!(
                    (got.0[c] - want.0[c]).abs() <= 1e-4 * want.0[c].max(e.0[c] * 1e-3),
                    "({x}, {y}): {got:?} vs {want:?}"
                );
            }
            lit += (!want.is_black()) as usize;
        }
    }
    assert!(lit > 20 && lit < 24 * 24 - 20, "{lit} pixels lit");
    // The path tracer: the same on the image mean (its pixels are
    // footprints, the postprocess's here are centres; 2 %).
    let pt = trace(&scene, &cam, 64);
    let (a, b) = (pt.mean(), post.mean());
    for c in 0..3 {
        assert!((a[c] / b[c] - 1.0).abs() < 0.02, "{a:?} vs {b:?}");
    }
}

/// A black quad's edge crossing pixel column 8 at 30 % of its width, in
/// front of a uniform sky: the outline pixels (and only they: no dilation,
/// 16 of them) are refined at `edge_spp`, so they show 0.7 L within one
/// sample column of the 16 x 16 grid (1/16), where the 2 x 2 grid alone
/// gives 0.5 L.
#[test]
fn postprocess_refines_the_sky_outline() {
    let x_edge = 2.0 * 8.3 / 16.0 - 1.0;
    let text = format!(
        r#"
[materials.black]
kd = 0
[[objects]]
polygon = [[-2, -2, -1], [{x_edge}, -2, -1], [{x_edge}, 2, -1], [-2, 2, -1]]
material = "black"
"#
    );
    let mut scene = file::parse(&text, Path::new("edge.toml")).unwrap().scene;
    let l = Rgb::new(1.0, 2.0, 3.0);
    scene.lights_mut().sky = Some(Sky::uniform(l));
    let cam = camera([0.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0], 90.0, 16);
    let mut settings = twopass::Settings::default();
    settings.render.spp = 4;
    settings.render.edge_spp = 256;
    let sol = Solution::compute(&scene, &settings, &Silent).unwrap();
    let (img, rep) = Postprocess::new(&sol, &settings.render)
        .unwrap()
        .render(&cam, &Silent)
        .unwrap();
    assert_eq!(rep.refined_pixels, 16);
    for y in 0..16 {
        for x in 0..16 {
            let want = match x {
                0..=7 => 0.0,
                8 => 0.7,
                _ => 1.0,
            };
            let got = img.get(x, y).0[0] / l.0[0];
            assert!((got - want).abs() <= 1.0 / 16.0, "({x}, {y}): {got}");
        }
    }
}

/// Unpolarised Fresnel reflectance of glass (n = 1.5) at incidence `cos_i`
/// from air, and the thin slab's 2r / (1 + r) (the textbook formulas).
fn thin_glass_reflectance(cos_i: f32) -> f32 {
    let n = 1.5f32;
    let sin_t = (1.0 - cos_i * cos_i).sqrt() / n;
    let cos_t = (1.0 - sin_t * sin_t).sqrt();
    let rs = ((cos_i - n * cos_t) / (cos_i + n * cos_t)).powi(2);
    let rp = ((cos_t - n * cos_i) / (cos_t + n * cos_i)).powi(2);
    let r = 0.5 * (rs + rp);
    2.0 * r / (1.0 + r)
}

/// The sun through a window pane 1 above the plane: a thin filter of
/// transmittance tf passes tf E (exact: it reflects nothing), thin clear
/// glass 1 - R_slab(theta) (its reflections of the plane add rho R, under
/// 1 % with rho 0.05); the path tracer's shadow rays weigh the panes they
/// pass.
#[test]
fn path_tracer_sun_shines_through_window_panes() {
    let e = Rgb::new(100.0, 200.0, 300.0);
    let tf = [0.9f32, 0.5, 0.2];
    for (pane, rho) in [
        (format!("kd = 0\ntf = {tf:?}\nthin = true"), RHO),
        (
            "kd = 0\nks = 1\ntf = 1\nior = 1.5\ndielectric = true\nthin = true".to_string(),
            [0.05; 3],
        ),
    ] {
        for deg in [0.0f32, 50.0] {
            let text = format!(
                r#"
[materials.m]
kd = {rho:?}
[materials.pane]
{pane}
[[objects]]
quad = {{ corner = [-100, 0, -100], u = [0, 0, 200], v = [200, 0, 0] }}
material = "m"
[[objects]]
quad = {{ corner = [-100, 1, -100], u = [0, 0, 200], v = [200, 0, 0] }}
material = "pane"
"#
            );
            let mut scene = file::parse(&text, Path::new("pane.toml")).unwrap().scene;
            let th = deg.to_radians();
            scene.lights_mut().push(Sun {
                direction: Vec3::new(th.sin(), th.cos(), 0.0),
                irradiance: e,
                angular_diameter: 0.0,
            });
            // From under the pane, looking down.
            let cam = camera([0.0, 0.5, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 60.0, 12);
            let img = trace(&scene, &cam, 16);
            let mean = img.mean();
            let glass = rho[0] == 0.05;
            for c in 0..3 {
                let t = if glass {
                    1.0 - thin_glass_reflectance(th.cos())
                } else {
                    tf[c]
                };
                let want = (rho[c] * e.0[c] * th.cos() * t / PI) as f64;
                let tol = if glass { 0.01 } else { 1e-5 };
                assert!(
                    (mean[c] / want - 1.0).abs() < tol,
                    "{pane} at {deg} deg, band {c}: {} vs {want}",
                    mean[c]
                );
            }
        }
    }
}

/// The glint of `glossy_surfaces_show_the_sun_through_their_lobe` seen
/// through a thin filter pane (tf 0.6) at height 0.5: the sun's light
/// passes it on the way down and the reflection on the way up, tf^2 ks E
/// pdf(alpha) at each pixel of the postprocess (the pane keeps directions)
/// and on the path tracer's mean (2 %).
#[test]
fn the_glint_passes_window_panes() {
    let cam = oblique_camera();
    let e = Rgb::new(10.0, 20.0, 30.0);
    let text = r#"
[materials.m]
kd = 0
ks = 0.8
spread = 0.3
[materials.pane]
kd = 0
tf = 0.6
thin = true
[[objects]]
quad = { corner = [-100, 0, -100], u = [0, 0, 200], v = [200, 0, 0] }
material = "m"
[[objects]]
quad = { corner = [-100, 0.5, -100], u = [0, 0, 200], v = [200, 0, 0] }
material = "pane"
"#;
    let mut scene = file::parse(text, Path::new("pane.toml")).unwrap().scene;
    let centre = reflect(centre_dir(&cam, 12, 12), Vec3::Y);
    let sun_dir = (centre + Vec3::X * 0.05).normalize();
    scene.lights_mut().push(Sun {
        direction: sun_dir,
        irradiance: e,
        angular_diameter: 0.0,
    });
    let lobe = twopass::scene::lobe::Lobe::new(0.3).unwrap();
    let post = post_render(&scene, &cam, FrustumVisibility::Raycast);
    let mut lit = 0;
    for y in 0..cam.height {
        for x in 0..cam.width {
            let r = reflect(centre_dir(&cam, x, y), Vec3::Y);
            let want = e * (0.36 * 0.8 * lobe.pdf(r.dot(sun_dir) as f64) as f32);
            let got = post.get(x, y);
            for c in 0..3 {
                assert!(
                    (got.0[c] - want.0[c]).abs() <= 1e-4 * want.0[c].max(e.0[c] * 1e-3),
                    "({x}, {y}): {got:?} vs {want:?}"
                );
            }
            lit += (!want.is_black()) as usize;
        }
    }
    assert!(lit > 20, "{lit} pixels lit");
    let pt = trace(&scene, &cam, 64);
    let (a, b) = (pt.mean(), post.mean());
    for c in 0..3 {
        assert!((a[c] / b[c] - 1.0).abs() < 0.02, "{a:?} vs {b:?}");
    }
}
