//! Point and spot lights against references written from the published
//! formulas, not from twopass's code (issue 22's mend):
//!
//! - the spot's falloff against glTF `KHR_lights_punctual`'s reference
//!   implementation (the extension's README, "Inner and Outer Cone
//!   Angles"): `lightAngleScale = 1 / max(0.001, cos(inner) -
//!   cos(outer))`, `lightAngleOffset = -cos(outer) * lightAngleScale`,
//!   `attenuation = clamp(cd * scale + offset, 0, 1)^2`, at 20 001 angles
//!   for several cone pairs (bound 1e-5 of the intensity plus the
//!   falloff's slope times 2e-7, the f32 cosines' rounding);
//! - the spot's flux (`Light::power`) against a quadrature of that
//!   attenuation over the sphere (composite Gauss-Legendre in the polar
//!   angle, 64 panels of 8 points, split at both cone edges; bound 1e-5);
//! - the glint, a point light's highlight on a glossy surface in the
//!   postprocess, against an independent integration of the lobe from its
//!   definition (SPEC.md "Phong-like lobe", `docs`: cos^N about the mirror
//!   direction, truncated to the cone of half the spread, falling to 1/16
//!   at its edge, normalised over the cone with cos(theta) folded in): the
//!   light taken as a small sphere of the same intensity (radius 1e-3 of
//!   its distance: its radiance times the lobe integrated over the cap it
//!   subtends, by a 2D quadrature), the lobe's normalisation by its own
//!   quadrature. Bound 2e-4 of the peak per pixel (measured in the test's
//!   output), pixels whose light lies within 3e-3 rad of the lobe's cut-off
//!   skipped (a handful). This found the glint 2.6 % off a pixel from the
//!   peak: the lights were sampled from the shadow ray's offset origin
//!   (eps = 1e-5 of the scene's diagonal above the surface), so a point
//!   light's direction was off by eps / r, which a narrow lobe magnifies;
//!   both renderers now sample from the surface point.

use std::f64::consts::PI;
use std::path::Path;

use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::render::postprocess::Postprocess;
use twopass::scene::camera::Camera;
use twopass::scene::file;
use twopass::scene::light::{Light, PointLight, Spot};
use twopass::{Rgb, Scene, Solution};

/// glTF KHR_lights_punctual's spot attenuation, as its README writes it.
fn khr_spot_attenuation(cd: f64, inner: f64, outer: f64) -> f64 {
    let light_angle_scale = 1.0 / 0.001f64.max(inner.cos() - outer.cos());
    let light_angle_offset = -outer.cos() * light_angle_scale;
    let a = (cd * light_angle_scale + light_angle_offset).clamp(0.0, 1.0);
    a * a
}

/// Gauss-Legendre nodes and weights on [-1, 1], 8 points.
const GL8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];

/// `int_a^b f` by `panels` panels of 8-point Gauss-Legendre.
fn quad(a: f64, b: f64, panels: usize, f: impl Fn(f64) -> f64) -> f64 {
    let h = (b - a) / panels as f64;
    (0..panels)
        .map(|k| {
            let m = a + h * (k as f64 + 0.5);
            GL8.iter()
                .map(|&(x, w)| w * f(m + 0.5 * h * x))
                .sum::<f64>()
                * 0.5
                * h
        })
        .sum()
}

fn spot(inner: f32, outer: f32) -> PointLight {
    PointLight {
        name: "spot".into(),
        position: Vec3::ZERO,
        intensity: Rgb::new(1.0, 2.0, 3.0),
        spot: Some(Spot {
            direction: Vec3::new(0.0, -1.0, 0.0),
            inner_cone: inner,
            outer_cone: outer,
        }),
    }
}

const CONES: [(f32, f32); 5] = [
    (0.0, std::f32::consts::FRAC_PI_4),
    (0.3, 1.2),
    // 20 and 30 degrees.
    (0.349_065_85, std::f32::consts::FRAC_PI_6),
    (1.0, std::f32::consts::FRAC_PI_2),
    // Closer than the 0.001 floor on the cosines' difference.
    (0.5, 0.500_5),
];

#[test]
fn the_spot_falloff_is_khr_lights_punctuals() {
    let mut worst = 0f64;
    for (inner, outer) in CONES {
        let l = spot(inner, outer);
        for k in 0..=20_000 {
            // From the axis to 100 degrees off it.
            let theta = 1.745 * k as f64 / 20_000.0;
            let d = Vec3::new(theta.sin() as f32, -theta.cos() as f32, 0.0);
            let cd = d.dot(Vec3::new(0.0, -1.0, 0.0)) as f64;
            let want = khr_spot_attenuation(cd, inner as f64, outer as f64);
            let got = l.intensity_towards(d);
            // f32 cosines (rounding about 1e-7) times the falloff's slope.
            let scale = 1.0 / 0.001f64.max((inner as f64).cos() - (outer as f64).cos());
            let bound = 1e-5 + 2.0 * scale * 2e-7;
            for c in 0..3 {
                let i = l.intensity.0[c] as f64;
                let err = (got.0[c] as f64 - i * want).abs() / i;
                worst = worst.max(err / bound);
                assert!(
                    err < bound,
                    "cones {inner}..{outer} at {theta} rad: {} vs {}",
                    got.0[c],
                    i * want
                );
            }
        }
    }
    println!("spot falloff: worst difference from KHR_lights_punctual {worst:.2} of its bound");
}

#[test]
fn the_spot_flux_is_the_falloff_integrated_over_the_sphere() {
    for (inner, outer) in CONES {
        let l = spot(inner, outer);
        let (i, o) = (inner as f64, outer as f64);
        // Phi = I int 2 pi sin(theta) att(cos theta) dtheta, split where the
        // integrand has kinks (the cone edges).
        let f = |t: f64| 2.0 * PI * t.sin() * khr_spot_attenuation(t.cos(), i, o);
        let edge = (o.cos() + 0.001f64.max(i.cos() - o.cos())).min(1.0).acos();
        let want: f64 = [0.0, edge, o, PI]
            .windows(2)
            .map(|w| quad(w[0], w[1], 64, f))
            .sum();
        let got = l.power(1.0);
        for c in 0..3 {
            let want = want * l.intensity.0[c] as f64;
            let rel = (got.0[c] as f64 / want - 1.0).abs();
            println!(
                "cones {inner}..{outer}: flux {} vs quadrature {want} ({rel:.1e})",
                got.0[c]
            );
            assert!(rel < 1e-5, "cones {inner}..{outer}: {} vs {want}", got.0[c]);
        }
    }
}

/// The lobe of spread `spread` from its definition: cos^N(alpha) on the
/// cone alpha <= spread / 2, N such that it is 1/16 at the edge, divided by
/// its integral over the cone (by quadrature).
struct ReferenceLobe {
    half: f64,
    n: f64,
    norm: f64,
}

impl ReferenceLobe {
    fn new(spread: f64) -> ReferenceLobe {
        let half = spread / 2.0;
        let n = (1.0f64 / 16.0).ln() / half.cos().ln();
        let norm = quad(0.0, half, 64, |a| 2.0 * PI * a.sin() * a.cos().powf(n));
        ReferenceLobe { half, n, norm }
    }

    fn density(&self, alpha: f64) -> f64 {
        if alpha > self.half {
            0.0
        } else {
            alpha.cos().powf(self.n) / self.norm
        }
    }
}

/// Radiance reflected towards the eye at `q` (mirror direction `r`) from
/// a sphere of radiance `l_s` and radius `rho` at `c`: ks times the lobe
/// integrated over the cap the sphere subtends (polar coordinates about
/// the direction to its centre, Gauss-Legendre in both).
fn glint_reference(q: [f64; 3], r: [f64; 3], c: [f64; 3], rho: f64, lobe: &ReferenceLobe) -> f64 {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let unit = |a: [f64; 3]| {
        let l = dot(a, a).sqrt();
        [a[0] / l, a[1] / l, a[2] / l]
    };
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let to = sub(c, q);
    let dist = dot(to, to).sqrt();
    let w = unit(to);
    let u = unit(cross(
        w,
        if w[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        },
    ));
    let v = cross(w, u);
    let cap = (rho / dist).asin();
    quad(0.0, cap, 8, |t| {
        quad(0.0, 2.0 * PI, 16, |p| {
            let (st, ct) = t.sin_cos();
            let d = [
                w[0] * ct + st * (u[0] * p.cos() + v[0] * p.sin()),
                w[1] * ct + st * (u[1] * p.cos() + v[1] * p.sin()),
                w[2] * ct + st * (u[2] * p.cos() + v[2] * p.sin()),
            ];
            lobe.density(dot(d, r).clamp(-1.0, 1.0).acos()) * st
        })
    })
}

fn glossy_floor() -> Scene {
    let text = r#"
[materials.m]
kd = 0
ks = 0.8
spread = 0.3
[[objects]]
quad = { corner = [-100, 0, -100], u = [0, 0, 200], v = [200, 0, 0] }
material = "m"
"#;
    file::parse(text, Path::new("glossy.toml")).unwrap().scene
}

#[test]
fn a_point_lights_glint_is_the_lobe_integrated_over_the_light() {
    let cam = Camera {
        eye: [0.0, 1.0, 0.0],
        target: [0.0, 0.0, -1.0],
        up: [0.0, 1.0, 0.0],
        vfov_deg: 40.0,
        width: 32,
        height: 32,
    };
    let eye = Vec3::from(cam.eye);
    let dir = |x: u32, y: u32| {
        cam.view()
            .direction(x as f32 + 0.5, y as f32 + 0.5)
            .normalize()
    };
    // The light 2 above the floor, near the mirror of the image centre:
    // the floor point seen at the centre mirrored, pushed further along.
    let d0 = dir(16, 16);
    let q0 = eye + d0 * (-eye.y / d0.y);
    let r0 = Vec3::new(d0.x, -d0.y, d0.z);
    let light_pos = q0 + r0 * (2.0 / r0.y) + Vec3::X * 0.1;
    let intensity = Rgb::new(3.0, 6.0, 9.0);
    let (ks, spread) = (0.8, 0.3);
    let lobe = ReferenceLobe::new(spread);
    for spot in [
        None,
        Some(Spot {
            direction: (q0 - light_pos).normalize(),
            // The falloff spans the glint (about 0.65 at its rim).
            inner_cone: 0.0,
            outer_cone: 0.25,
        }),
    ] {
        let mut scene = glossy_floor();
        let light = PointLight {
            name: "bulb".into(),
            position: light_pos,
            intensity,
            spot,
        };
        scene.lights_mut().push(light.clone());
        let mut settings = twopass::Settings::default();
        settings.render.spp = 1;
        settings.render.edge_spp = 0;
        let sol = Solution::compute(&scene, &settings, &Silent).unwrap();
        let img = Postprocess::new(&sol, &settings.render)
            .unwrap()
            .render(&cam, &Silent)
            .unwrap()
            .0;
        let peak = intensity.0[2] as f64 * ks / (2.0f64 * 2.0) * lobe.density(0.0);
        let (mut worst, mut lit) = (0f64, 0);
        let mut failures: Vec<String> = Vec::new();
        let mut skipped = 0;
        for y in 0..cam.height {
            for x in 0..cam.width {
                let d = dir(x, y);
                let q = eye + d * (-eye.y / d.y);
                let r = Vec3::new(d.x, -d.y, d.z);
                let to = light_pos - q;
                let dist = to.length() as f64;
                // A sphere of radius rho and radiance L has intensity
                // L pi rho^2 towards every direction; the spot's falloff
                // (glTF's formula) towards q scales it.
                let rho = 1e-3 * dist;
                let falloff = spot.map_or(1.0, |s| {
                    let cd = (-to.normalize()).dot(s.direction) as f64;
                    khr_spot_attenuation(cd, s.inner_cone as f64, s.outer_cone as f64)
                });
                // The lobe is cut at its cone: a pixel whose light straddles
                // the edge (within the sphere's angular radius, 1e-3, and
                // f32 slack) shows all or nothing of a partial reference.
                let alpha = (r.normalize().dot(to.normalize()) as f64)
                    .clamp(-1.0, 1.0)
                    .acos();
                if (alpha - lobe.half).abs() < 3e-3 {
                    skipped += 1;
                    continue;
                }
                let got = img.get(x, y);
                for c in 0..3 {
                    let l_s = intensity.0[c] as f64 * falloff / (PI * rho * rho);
                    let want = ks
                        * l_s
                        * glint_reference(
                            q.as_dvec3().to_array(),
                            r.as_dvec3().normalize().to_array(),
                            light_pos.as_dvec3().to_array(),
                            rho,
                            &lobe,
                        );
                    let err = (got.0[c] as f64 - want).abs() / peak;
                    worst = worst.max(err);
                    if err >= 2e-4 && failures.len() < 8 {
                        failures.push(format!("({x}, {y}) {spot:?}: {} vs {want}", got.0[c]));
                    }
                    lit += (c == 2 && want > 1e-3 * peak) as usize;
                }
            }
        }
        println!(
            "glint, spot {:?}: {lit} pixels lit, {skipped} at the cone's edge skipped, worst {worst:.2e} of the peak",
            spot.is_some()
        );
        assert!(skipped < 12, "{skipped} pixels at the edge");
        assert!(
            failures.is_empty(),
            "worst {worst:.2e} of the peak: {failures:#?}"
        );
        assert!(lit > 40 && lit < 32 * 32 - 40, "{lit} pixels lit");
    }
}
