//! The light interface (issue 18): a light type that only implements
//! `twopass::scene::light::Light`, defined here where no consumer can
//! know it, lights both preprocesses and both renderers correctly.
//!
//! `Bulb` is an isotropic point light given by its radiant power
//! (I = Phi / 4 pi). Against closed forms: a plane at distance h below it
//! receives rho I cos^3 / h^2 (ray-cast vertices: 1e-3; hemi-cube
//! elements against their mean by quadrature: 1 %), and the path tracer's
//! image is rho I cos^3 / (pi h^2) per pixel footprint (2 %). Against
//! the built-in point light of the same intensity, which the consumers'
//! code reaches through the same interface: every solution (elements and
//! vertices, both preprocesses) and every image (postprocess with a
//! glossy floor's glints, path tracer) is bitwise equal; a special case
//! for a built-in type anywhere would break that. A saved solution keeps
//! the type (typetag) and renders the same image.

mod common;

use std::f64::consts::PI;
use std::path::Path;

use serde::{Deserialize, Serialize};
use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::render::pathtrace::{self, PathSettings};
use twopass::scene::camera::Camera;
use twopass::scene::file;
use twopass::scene::light::{Light, LightSample, PointLight};
use twopass::scene::settings::{Method, Settings};
use twopass::{Image, Rgb, Scene, Solution};

/// An isotropic point light of radiant power `watts` (per band).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Bulb {
    position: Vec3,
    watts: Rgb,
}

impl Bulb {
    fn intensity(&self) -> Rgb {
        self.watts * (1.0 / (4.0 * std::f32::consts::PI))
    }
}

#[typetag::serde(name = "test-bulb")]
impl Light for Bulb {
    fn name(&self) -> &str {
        "bulb"
    }

    fn sample(&self, p: Vec3, _uv: &mut dyn FnMut() -> (f32, f32)) -> Option<LightSample> {
        let to = self.position - p;
        let r2 = to.length_squared();
        if r2 <= 0.0 {
            return None;
        }
        let r = r2.sqrt();
        Some(LightSample {
            direction: to / r,
            irradiance: self.intensity() / r2,
            distance: r * (1.0 - 1e-4),
            pdf: None,
        })
    }

    fn power(&self, _scene_radius: f32) -> Rgb {
        self.watts
    }

    fn describe(&self) -> String {
        format!("test bulb at {} of {:?} W", self.position, self.watts.0)
    }

    fn validate(&self) -> Result<(), String> {
        Ok(())
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

const H: f32 = 1.0;
const RHO: f64 = 0.5;

fn bulb() -> Bulb {
    Bulb {
        position: Vec3::new(0.0, H, 0.0),
        watts: Rgb::new(40.0, 80.0, 120.0),
    }
}

/// The built-in point light the bulb equals.
fn point_light() -> PointLight {
    PointLight {
        name: "bulb".into(),
        position: bulb().position,
        intensity: bulb().intensity(),
        spot: None,
    }
}

/// A 4 x 4 floor at y = 0 of `material`, elements 0.2, no lights.
fn floor(material: &str) -> (Scene, Settings) {
    let text = format!(
        "[mesh]\nmax_element_size = 0.2\n[materials.m]\n{material}\n[[objects]]\nmaterial = \"m\"\nquad = {{ corner = [-2, 0, -2], u = [0, 0, 4], v = [4, 0, 0] }}\n"
    );
    let f = file::parse(&text, Path::new("floor.toml")).expect("valid scene");
    (f.scene, f.settings)
}

fn solve(scene: &Scene, settings: &Settings, method: Method) -> Solution {
    let mut s = *settings;
    s.solver.method = method;
    s.solver.threshold = 1e-6;
    Solution::compute(scene, &s, &Silent).expect("solves")
}

/// rho I cos^3 / h^2 at `p` on the floor, band 0.
fn closed_form(p: Vec3) -> f64 {
    let r2 = (p.x * p.x + p.z * p.z) as f64;
    let i = bulb().intensity().r() as f64;
    let h = H as f64;
    RHO * i * (h / (h * h + r2).sqrt()).powi(3) / (h * h)
}

#[test]
fn a_light_known_only_by_its_interface_lights_both_preprocesses() {
    let (mut scene, settings) = floor("kd = 0.5");
    scene.lights_mut().push(bulb());
    let (mut builtin, _) = floor("kd = 0.5");
    builtin.lights_mut().push(point_light());
    for method in [Method::Hemicube, Method::Raycast] {
        let sol = solve(&scene, &settings, method);
        if method == Method::Raycast {
            let interior = |p: Vec3| p.x.abs().max(p.z.abs()) < 2.0 - 1e-3;
            let mesh = sol.mesh();
            for (&p, b) in mesh.positions().iter().zip(sol.vertex_radiosity()) {
                if interior(p) {
                    let want = closed_form(p);
                    let got = b.r() as f64;
                    assert!(
                        (got - want).abs() < 1e-3 * want,
                        "vertex at {p}: {got} vs {want}"
                    );
                }
            }
        } else {
            for (e, b) in sol.element_radiosity().iter().enumerate() {
                let (want, got) = (common::element_mean(&sol, e, closed_form), b.r() as f64);
                assert!(
                    (got - want).abs() < 0.01 * want,
                    "element {e}: {got} vs {want}"
                );
            }
        }
        // What the light delivers is counted: the bulb's power times the
        // floor's share of its sphere, 4 asin(4/5) / 4 pi for a 4 x 4
        // square at height 1, summed over the bands.
        let share = 4.0 * (4.0f64 / 5.0).asin() / (4.0 * PI);
        let want = bulb().watts.sum() as f64 * share;
        let got = sol.report().solve.source_power;
        assert!(
            (got - want).abs() < 0.01 * want,
            "{method:?}: {got} vs {want}"
        );

        let same = solve(&builtin, &settings, method);
        assert_eq!(
            sol.element_radiosity(),
            same.element_radiosity(),
            "{method:?}"
        );
        assert_eq!(
            sol.vertex_radiosity(),
            same.vertex_radiosity(),
            "{method:?}"
        );
    }
}

fn down_camera(n: u32) -> Camera {
    Camera {
        eye: [0.0, 3.0, 0.0],
        target: [0.0, 0.0, 0.0],
        up: [0.0, 0.0, 1.0],
        vfov_deg: 60.0,
        width: n,
        height: n,
    }
}

fn trace(scene: &Scene, cam: &Camera) -> Image {
    let s = PathSettings {
        spp: 16,
        ..Default::default()
    };
    pathtrace::render(scene, cam, &s, &Silent).unwrap().0
}

fn postprocess(sol: &Solution, cam: &Camera, settings: &Settings) -> Image {
    twopass::render::postprocess::render(sol, cam, &settings.render, &Silent)
        .unwrap()
        .0
}

/// The path tracer's next-event estimation reaches the bulb through the
/// interface: each pixel is rho I cos^3 / (pi h^2) over its footprint
/// (8 x 8 sub-samples; 16 jittered samples a pixel: 2 %).
#[test]
fn the_path_tracer_sees_the_light_through_its_interface() {
    let (mut scene, _) = floor("kd = 0.5");
    scene.lights_mut().push(bulb());
    let cam = down_camera(24);
    let img = trace(&scene, &cam);
    let view = cam.view();
    let eye = Vec3::from(cam.eye);
    for y in 0..cam.height {
        for x in 0..cam.width {
            let mut want = 0.0;
            let mut on_floor = true;
            for j in 0..8 {
                for i in 0..8 {
                    let d = view.direction(
                        x as f32 + (i as f32 + 0.5) / 8.0,
                        y as f32 + (j as f32 + 0.5) / 8.0,
                    );
                    let q = eye + d * (-eye.y / d.y);
                    on_floor &= q.x.abs() < 2.0 && q.z.abs() < 2.0;
                    want += closed_form(q) / PI / 64.0;
                }
            }
            if on_floor {
                let got = img.get(x, y).r() as f64;
                assert!(
                    (got - want).abs() < 0.02 * want,
                    "pixel ({x}, {y}): {got} vs {want}"
                );
            }
        }
    }
}

/// On a glossy floor (kd 0.3, ks 0.4, spread 0.3) the bulb and the
/// built-in point light of its intensity give bitwise the same images in
/// both renderers (the postprocess's glints and the path tracer's), and a
/// saved solution keeps the bulb.
#[test]
fn a_light_type_of_the_users_renders_as_the_built_in_one() {
    let material = "kd = 0.3\nks = 0.4\nspread = 0.3";
    let (mut scene, settings) = floor(material);
    scene.lights_mut().push(bulb());
    let (mut builtin, _) = floor(material);
    builtin.lights_mut().push(point_light());
    let cam = Camera {
        eye: [0.0, 1.5, 2.5],
        target: [0.0, 0.0, -1.0],
        ..down_camera(32)
    };
    assert_eq!(trace(&scene, &cam).pixels(), trace(&builtin, &cam).pixels());
    for method in [Method::Hemicube, Method::Raycast] {
        let sol = solve(&scene, &settings, method);
        let img = postprocess(&sol, &cam, &settings);
        let want = postprocess(&solve(&builtin, &settings, method), &cam, &settings);
        assert_eq!(img.pixels(), want.pixels(), "{method:?}");
        assert!(img.pixels().iter().any(|p| p.r() > 0.0));

        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bulb.tpsol");
        sol.save(&path).unwrap();
        let back = Solution::load(&path).unwrap();
        let kept = back
            .mesh()
            .lights()
            .of_type::<Bulb>()
            .next()
            .expect("the bulb is kept");
        assert_eq!(kept.watts, bulb().watts);
        assert_eq!(postprocess(&back, &cam, &settings).pixels(), img.pixels());
    }
}
