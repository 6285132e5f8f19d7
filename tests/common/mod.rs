//! Helpers shared by the integration tests: the validation data in
//! `tests/data/` (copied from `shared/validation/`) turned into scenes.
#![allow(dead_code)]

pub mod refs;

use std::f64::consts::PI;
use std::fmt::Write;
use std::path::{Path, PathBuf};

use serde_json::Value;
use twopass::scene::{mtl, obj};
use twopass::Scene;

pub fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

pub fn json(name: &str) -> Value {
    let text = std::fs::read_to_string(data(name)).expect("test data present");
    serde_json::from_str(&text).expect("valid JSON")
}

pub fn v3(v: &Value) -> [f64; 3] {
    [
        v[0].as_f64().unwrap(),
        v[1].as_f64().unwrap(),
        v[2].as_f64().unwrap(),
    ]
}

/// A UV sphere: quads between latitudes (planar trapezoids), triangles at the
/// poles; counter-clockwise seen from outside unless `inward`.
pub fn sphere_polygons(
    c: [f64; 3],
    r: f64,
    n_lat: usize,
    n_lon: usize,
    inward: bool,
) -> Vec<Vec<[f64; 3]>> {
    let p = |i: usize, j: usize| {
        let th = PI * i as f64 / n_lat as f64;
        let ph = 2.0 * PI * j as f64 / n_lon as f64;
        [
            c[0] + r * th.sin() * ph.cos(),
            c[1] + r * th.sin() * ph.sin(),
            c[2] + r * th.cos(),
        ]
    };
    let mut out = Vec::new();
    for i in 0..n_lat {
        for j in 0..n_lon {
            let mut f = if i == 0 {
                vec![p(0, 0), p(1, j), p(1, j + 1)]
            } else if i == n_lat - 1 {
                vec![p(i, j), p(n_lat, 0), p(i, j + 1)]
            } else {
                vec![p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)]
            };
            if inward {
                f.reverse();
            }
            out.push(f);
        }
    }
    out
}

/// Polygons of one validation surface: a polygon, a disk's 64-gon, or a
/// tessellated sphere. `None` for differential elements.
pub fn surface_polygons(s: &Value, sphere_lat: usize) -> Option<Vec<Vec<[f64; 3]>>> {
    let verts = |v: &Value| v.as_array().unwrap().iter().map(v3).collect::<Vec<_>>();
    match s["type"].as_str().unwrap() {
        "polygon" => Some(vec![verts(&s["vertices"])]),
        "disk" => Some(vec![verts(&s["polygon_approximation"]["vertices"])]),
        "sphere" => Some(sphere_polygons(
            v3(&s["center"]),
            s["radius"].as_f64().unwrap(),
            sphere_lat,
            2 * sphere_lat,
            s["faces"].as_str().unwrap().starts_with("inward"),
        )),
        _ => None,
    }
}

/// A scene with one object per named surface (white, grey 0.5).
pub fn scene_of(surfaces: &[(String, Vec<Vec<[f64; 3]>>)]) -> Scene {
    let mut text = String::from("mtllib m.mtl\nusemtl grey\n");
    let mut n = 0;
    for (name, polys) in surfaces {
        writeln!(text, "o {name}").unwrap();
        for p in polys {
            for v in p {
                writeln!(text, "v {} {} {}", v[0], v[1], v[2]).unwrap();
            }
            write!(text, "f").unwrap();
            for k in 0..p.len() {
                write!(text, " {}", n + k + 1).unwrap();
            }
            writeln!(text).unwrap();
            n += p.len();
        }
    }
    let s = obj::parse(&text, Path::new("case.obj"), |_| {
        mtl::parse("newmtl grey\nKd 0.5 0.5 0.5\n", Path::new("m.mtl"))
    })
    .expect("valid case geometry");
    s.validate().expect("valid case scene");
    s
}

/// The Cornell box of `tests/data/cornell` (its OBJ files in name order).
pub fn cornell_scene() -> Scene {
    let s = Scene::load_obj_dir(&data("cornell")).unwrap();
    assert_eq!(s.objects().len(), 6);
    s
}

/// The mean of `f` over quad element `e` of `sol`'s mesh by a 24 x 24
/// midpoint rule in its bilinear parameters: the reference an element's
/// radiosity (its mean irradiance times rho) is checked against.
pub fn element_mean(
    sol: &twopass::Solution,
    e: usize,
    f: impl Fn(twopass::base::math::Vec3) -> f64,
) -> f64 {
    let (c, n) = sol.mesh().element_corners(e);
    assert_eq!(n, 4, "element {e} is not a quad");
    let k = 24;
    let mut sum = 0.0;
    for a in 0..k {
        for b in 0..k {
            let (u, v) = ((a as f32 + 0.5) / k as f32, (b as f32 + 0.5) / k as f32);
            sum += f((c[0] * (1.0 - u) + c[1] * u) * (1.0 - v) + (c[3] * (1.0 - u) + c[2] * u) * v);
        }
    }
    sum / (k * k) as f64
}
