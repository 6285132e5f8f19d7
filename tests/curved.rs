//! Curved surfaces: spheres faceted into patches keep exact vertex normals,
//! and vertices are shared across facets by their shading normal, so the
//! interpolated radiosity is smooth over the facets.
//!
//! - Point to sphere: a differential element facing a sphere's centre at
//!   distance d sees F = (r / d)^2; the faceted sphere converges as O(h^2)
//!   (within 2 % at 16 x 32 facets, and better than at 8 x 12).
//! - A sphere inside a concentric sphere: F(inner -> outer) = 1,
//!   F(outer -> inner) = (r1 / r2)^2, F(outer -> outer) = 1 - (r1 / r2)^2,
//!   within 1 %.
//! - The paper's 96-patch sphere renders without faceting: along a row
//!   through the sphere no two neighbouring pixels differ by more than 2 %
//!   of the brightest (measured 0.5 %), while the same facets without
//!   normals (flat) jump three times as much (measured 4.5 %).
//! - The postprocess reflects with the interpolated normals: rays off a
//!   96-facet mirror sphere land where the exact sphere's normal sends them
//!   (mean error 0.28 strips of a 64-strip wall, flat facets 2.5).

use std::path::Path;
use std::sync::Arc;

use twopass::base::math::{Frame, Vec3};
use twopass::base::progress::Silent;
use twopass::radiosity::hemicube::occluders;
use twopass::radiosity::hemicube::{DeltaFormFactors, Hemicube, Viewpoint};
use twopass::scene::file;
use twopass::scene::settings::{MeshSettings, Settings};
use twopass::viewfactors::{self, ViewFactorSettings};
use twopass::visibility::raster::NO_ITEM;
use twopass::{Mesh, Solution};

fn point_to_sphere(stacks: u32, slices: u32) -> f64 {
    let text = format!(
        "[materials.w]\nkd = 0.5\n[[objects]]\nname = \"s\"\nsphere = {{ center = [0, 0, 0], radius = 0.5, stacks = {stacks}, slices = {slices} }}\nmaterial = \"w\"\n"
    );
    let f = file::parse(&text, Path::new("s.toml")).unwrap();
    let mesh = Mesh::build(
        &f.scene,
        &MeshSettings {
            max_patch_size: Some(100.0),
            max_element_size: Some(100.0),
            ..Default::default()
        },
    )
    .unwrap();
    let occ = occluders(&mesh);
    let mut h = Hemicube::new(Arc::new(DeltaFormFactors::new(512)));
    let mut row = Vec::new();
    let p = Vec3::new(0.3, 1.4, 1.3);
    let at = Viewpoint {
        origin: p,
        frame: Frame::from_normal(-p.normalize()),
        near: 1e-6,
    };
    h.form_factors(&at, &occ, occ.len(), NO_ITEM, &mut row);
    row.iter().map(|&(_, f)| f as f64).sum()
}

#[test]
fn point_to_sphere_factor_converges_to_r_over_d_squared() {
    let d2 = 0.3f64 * 0.3 + 1.4 * 1.4 + 1.3 * 1.3;
    let exact = 0.25 / d2;
    let coarse = (point_to_sphere(8, 12) - exact).abs() / exact;
    let fine = (point_to_sphere(16, 32) - exact).abs() / exact;
    assert!(fine < 0.02, "16 x 32 facets: {fine}");
    assert!(fine < coarse, "{fine} < {coarse}");
}

#[test]
fn concentric_spheres_match_the_closed_forms() {
    let text = r#"
[materials.w]
kd = 0.5
[[objects]]
name = "inner"
sphere = { center = [0, 0, 0], radius = 0.5, stacks = 12, slices = 24 }
material = "w"
[[objects]]
name = "outer"
sphere = { center = [0, 0, 0], radius = 1.0, stacks = 12, slices = 24, inward = true }
material = "w"
"#;
    let f = file::parse(text, Path::new("s.toml")).unwrap();
    let s = ViewFactorSettings {
        resolution: 128,
        subdivisions: 12,
        seed: 0,
        ..Default::default()
    };
    let vf = viewfactors::compute(&f.scene, &s, &Silent).unwrap();
    let check = |from: &str, to: &str, want: f64| {
        let got = vf.get(from, to).unwrap();
        assert!(
            (got - want).abs() < 0.01 * want.max(0.25),
            "{from} -> {to}: {got} vs {want}"
        );
    };
    check("inner", "outer", 1.0);
    check("outer", "inner", 0.25);
    check("outer", "outer", 0.75);
}

/// Largest jump between neighbouring pixels along the row through the
/// sphere's image centre, inside its silhouette, over the row's maximum.
fn largest_jump(smooth: bool) -> f32 {
    let faces = twopass::scene::file::sphere_faces(Vec3::new(0.0, 1.0, 0.0), 1.0, 8, 12, false);
    let mut obj = String::from("mtllib m.mtl\nusemtl sphere\no sphere\n");
    let mut n = 0;
    for (vs, ns) in &faces {
        for (v, vn) in vs.iter().zip(ns) {
            obj.push_str(&format!(
                "v {} {} {}\nvn {} {} {}\n",
                v.x, v.y, v.z, vn.x, vn.y, vn.z
            ));
        }
        obj.push('f');
        for k in 0..vs.len() {
            let i = n + k + 1;
            if smooth {
                obj.push_str(&format!(" {i}//{i}"));
            } else {
                obj.push_str(&format!(" {i}"));
            }
        }
        obj.push('\n');
        n += vs.len();
    }
    // A floor and a lamp above.
    obj.push_str("usemtl white\no floor\nv -4 0 -4\nv -4 0 4\nv 4 0 4\nv 4 0 -4\nf -4 -3 -2 -1\n");
    obj.push_str("usemtl lamp\no lamp\nv -0.5 4 -0.5\nv 0.5 4 -0.5\nv 0.5 4 0.5\nv -0.5 4 0.5\nf -4 -3 -2 -1\n");
    let mtl = "newmtl white\nKd 0.7 0.7 0.7\nnewmtl sphere\nKd 0.7 0.7 0.7\nnewmtl lamp\nKd 0 0 0\nKe 10 10 10\n";
    let scene = twopass::scene::obj::parse(&obj, Path::new("sphere.obj"), |_| {
        twopass::scene::mtl::parse(mtl, Path::new("m.mtl"))
    })
    .unwrap();
    let mut settings = Settings::default();
    settings.mesh.max_patch_size = Some(10.0); // one patch per facet: 96
    settings.mesh.max_element_size = Some(10.0);
    let sol = Solution::compute(&scene, &settings, &Silent).unwrap();
    let camera = twopass::Camera {
        eye: [0.0, 1.3, -5.0],
        target: [0.0, 1.0, 0.0],
        up: [0.0, 1.0, 0.0],
        vfov_deg: 30.0,
        width: 128,
        height: 128,
    };
    // The display's interpolation is what is judged: direct light
    // interpolated too (the row through the centre faces away from the
    // lamp, which only the vertices above it see).
    settings.render.direct = twopass::scene::settings::DirectLighting::Interpolated;
    let (img, _) =
        twopass::render::postprocess::render(&sol, &camera, &settings.render, &Silent).unwrap();
    // The row through the sphere centre; the sphere spans about the middle
    // half of the image.
    let y = 64;
    let row: Vec<f32> = (36..92).map(|x| img.get(x, y).g()).collect();
    let max = row.iter().copied().fold(0.0, f32::max);
    row.windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f32::max)
        / max
}

#[test]
fn a_96_patch_sphere_shows_no_faceting() {
    let smooth = largest_jump(true);
    let flat = largest_jump(false);
    println!("largest jump: smooth {smooth}, flat {flat}");
    assert!(smooth < 0.02, "smooth sphere: jump {smooth}");
    assert!(
        flat > smooth * 3.0,
        "the test can tell faceting: flat {flat} vs smooth {smooth}"
    );
}

/// A mirror sphere (radius 1 at the origin, 8 x 12 facets) in front of a
/// wall of 64 emitting strips whose radiance is their index (x from -20
/// to 20 at z = -6): the radiance a ray brings back from the sphere names
/// the strip its reflection hits. Returns, over a grid of parallel rays
/// along +z hitting the sphere within 0.35 of its axis, the mean distance in strips
/// between the strip seen and the strip the exact sphere normal would
/// reflect to.
fn strip_error(smooth: bool) -> f64 {
    let mut text = String::from(
        "[solver]\nmode = \"diffuse\"\n[materials.mirror]\nkd = 0\nks = 1\nspread = 0\n",
    );
    for k in 0..64 {
        let x0 = -20.0 + 40.0 * k as f32 / 64.0;
        text += &format!(
            "[materials.s{k}]\nkd = 0\nemission = {}\n[[objects]]\nquad = {{ corner = [{x0}, -20, -6], u = [{}, 0, 0], v = [0, 40, 0] }}\nmaterial = \"s{k}\"\nmax_patch_size = 40.0\nmax_element_size = 40.0\n",
            k + 1,
            40.0 / 64.0
        );
    }
    if smooth {
        text += "[[objects]]\nsphere = { center = [0, 0, 0], radius = 1 }\nmaterial = \"mirror\"\n";
    } else {
        for (vs, _) in twopass::scene::file::sphere_faces(Vec3::ZERO, 1.0, 8, 12, false) {
            let pts: Vec<String> = vs
                .iter()
                .map(|v| format!("[{}, {}, {}]", v.x, v.y, v.z))
                .collect();
            text += &format!(
                "[[objects]]\npolygon = [{}]\nmaterial = \"mirror\"\n",
                pts.join(", ")
            );
        }
    }
    let f = file::parse(&text, Path::new("strips.toml")).unwrap();
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
    let post = twopass::render::postprocess::Postprocess::new(&sol, &f.settings.render).unwrap();
    let (mut sum, mut n) = (0.0f64, 0);
    for i in -10..=10 {
        for j in -10..=10 {
            let (x, y) = (0.035 * i as f32, 0.035 * j as f32);
            if x * x + y * y > 0.35 * 0.35 {
                continue; // keep reflections well on the wall
            }
            let o = Vec3::new(x, y, -5.0);
            let seen = post.incoming(o, Vec3::Z, 0, 0).0[0];
            // The exact sphere: hit point, normal, reflection, strip.
            let p = Vec3::new(x, y, -(1.0 - x * x - y * y).sqrt());
            let r = Vec3::Z - p * (2.0 * Vec3::Z.dot(p));
            let t = (-6.0 - p.z) / r.z;
            let hx = p.x + r.x * t;
            let exact = ((hx + 20.0) / 40.0 * 64.0).floor() + 1.0;
            sum += (seen as f64 - exact as f64).abs();
            n += 1;
        }
    }
    sum / n as f64
}

/// The frusta use the interpolated normals too: an ideal mirror sphere of
/// 96 facets reflects as the exact sphere would, to a fraction of a strip
/// (measured 0.28 strips), where flat facets send the reflection astray
/// (measured 2.5 strips).
#[test]
fn a_96_patch_mirror_sphere_reflects_like_the_exact_sphere() {
    let smooth = strip_error(true);
    let flat = strip_error(false);
    println!("mean strip error: smooth {smooth}, flat {flat}");
    assert!(smooth < 0.6, "smooth mirror sphere: {smooth} strips off");
    assert!(flat > 4.0 * smooth, "flat {flat} vs smooth {smooth}");
}
