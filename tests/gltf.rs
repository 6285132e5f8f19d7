//! glTF 2.0 input against answers that do not come from the glTF loader:
//! the Cornell box's OBJ (loaded by the OBJ loader, triangulated here), a
//! Khronos sample's own figures, and positions worked out by hand for the
//! small model `tests/data/gltf/make_cornell.py` writes (see its header and
//! `tests/data/gltf/README.md`).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::data;
use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::scene::light::{Lights, PointLight, Sun};
use twopass::scene::settings::Settings;
use twopass::scene::texture::{TextureSource, Vec2, Wrap};
use twopass::scene::{Polygon, Scene};
use twopass::{Camera, Image, Rgb, Solution};

fn gltf(name: &str) -> PathBuf {
    data("gltf").join(name)
}

fn twopass(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_twopass"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).length() <= 1e-5 * (1.0 + b.length())
}

/// The OBJ Cornell box with each quad split as the script splits it:
/// (a, b, c) and (a, c, d).
fn cornell_obj_triangulated() -> Scene {
    let quads = common::cornell_scene();
    let mut s = Scene::new();
    for m in quads.materials() {
        s.add_material(m.clone());
    }
    for o in quads.objects() {
        s.add_object(o.clone());
    }
    for p in quads.polygons() {
        for k in 1..p.vertices.len() - 1 {
            let pick = |v: &[Vec3]| vec![v[0], v[k], v[k + 1]];
            s.add_polygon(Polygon {
                vertices: pick(&p.vertices),
                normals: p.normals.as_deref().map(pick),
                uvs: None,
                light_uvs: None,
                ..p.clone()
            });
        }
    }
    s
}

#[test]
fn the_cornell_box_gltf_and_glb_hold_the_obj_box_triangulated() {
    let obj = cornell_obj_triangulated();
    let obj_camera = Camera::load(&data("cornell/camera.json")).unwrap();
    for file in ["cornell.gltf", "cornell.glb"] {
        let (scene, camera) = Scene::load_gltf(&gltf(file)).unwrap();
        assert!(scene.warnings().is_empty(), "{:?}", scene.warnings());
        assert_eq!(scene.polygons().len(), obj.polygons().len());
        let names = |s: &Scene| {
            s.objects()
                .iter()
                .map(|o| o.name.clone())
                .collect::<Vec<_>>()
        };
        assert_eq!(names(&scene), names(&obj));
        for (g, o) in scene.polygons().iter().zip(obj.polygons()) {
            assert_eq!(g.vertices, o.vertices, "{}", g.source);
            assert_eq!(g.normals.as_ref().unwrap().len(), 3);
            for (a, b) in g
                .normals
                .as_ref()
                .unwrap()
                .iter()
                .zip(o.normals.as_ref().unwrap())
            {
                assert!(close(*a, b.normalize()), "{}: {a} {b}", g.source);
            }
            let (mg, mo) = (scene.material(g.material), obj.material(o.material));
            assert_eq!(
                (mg.kd, mg.ks, mg.spread),
                (mo.kd, mo.ks, mo.spread),
                "{}",
                mg.name
            );
            for b in 0..3 {
                let (e, f) = (mg.emission.0[b], mo.emission.0[b]);
                assert!((e - f).abs() <= 1e-6 * f, "{}: {e} {f}", mg.name);
            }
            assert!(!mg.two_sided && !mg.dielectric);
        }
        let c = camera.expect("the glTF camera");
        assert_eq!(c.eye, obj_camera.eye);
        assert!(
            (c.vfov_deg - obj_camera.vfov_deg).abs() < 1e-5,
            "{}",
            c.vfov_deg
        );
        assert_eq!(
            (c.width, c.height),
            (512, 512),
            "aspect 1, 512 on the long side"
        );
        let forward = Vec3::from(c.target) - Vec3::from(c.eye);
        assert!(close(forward.normalize(), Vec3::Z) && c.up == [0.0, 1.0, 0.0]);
    }
}

fn small(camera: &mut Camera) -> Settings {
    camera.width = 48;
    camera.height = 48;
    let mut s = Settings::default();
    s.mesh.max_patch_size = Some(150.0);
    s.mesh.max_element_size = Some(50.0);
    s.hemicube.resolution = 64;
    s.render.spp = 4;
    s.render.edge_spp = 16;
    s
}

fn render(scene: &Scene, mut camera: Camera) -> Image {
    let settings = small(&mut camera);
    let solution = Solution::compute(scene, &settings, &Silent).unwrap();
    twopass::render::postprocess::render(&solution, &camera, &settings.render, &Silent)
        .unwrap()
        .0
}

/// Mean over pixels and bands of |a - b| / (b + 1e-3 max b).
fn mean_relative_difference(a: &Image, b: &Image) -> f64 {
    let peak = b
        .pixels()
        .iter()
        .map(|p| p.max_component())
        .fold(0.0f32, f32::max) as f64;
    let mut sum = 0.0;
    for (p, q) in a.pixels().iter().zip(b.pixels()) {
        for k in 0..3 {
            sum += (p.0[k] as f64 - q.0[k] as f64).abs() / (q.0[k] as f64 + 1e-3 * peak);
        }
    }
    sum / (3 * a.pixels().len()) as f64
}

/// The same polygons, materials and view give the same image: the glTF's
/// camera (its own target, 512 px default replaced by 48 x 48) against
/// camera.json, measured identical (difference 0). Against the OBJ's quads
/// the mesh differs (each quad is meshed as two triangles, at this coarse
/// 50 mm element size), so that bound is looser: measured 1.7 %.
#[test]
fn the_cornell_box_gltf_renders_the_image_of_the_obj() {
    let (scene, camera) = Scene::load_gltf(&gltf("cornell.glb")).unwrap();
    let ours = render(&scene, camera.unwrap());
    let obj_camera = Camera::load(&data("cornell/camera.json")).unwrap();
    let triangulated = render(&cornell_obj_triangulated(), obj_camera.clone());
    let d = mean_relative_difference(&ours, &triangulated);
    assert!(d < 1e-4, "against the triangulated OBJ: {d}");
    let quads = render(&common::cornell_scene(), obj_camera);
    let d = mean_relative_difference(&ours, &quads);
    assert!(d < 0.03, "against the OBJ's quads: {d}");
}

/// PNG width and height from the IHDR chunk (bytes 16..24).
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

#[test]
fn the_khronos_cube_loads_its_external_buffer_and_texture() {
    let path = gltf("Cube/Cube.gltf");
    let (scene, camera) = Scene::load_gltf(&path).unwrap();
    assert!(camera.is_none());
    assert_eq!(scene.polygons().len(), 12);
    assert!(
        (scene.total_area() - 24.0).abs() < 1e-4,
        "{}",
        scene.total_area()
    );
    assert!(scene
        .polygons()
        .iter()
        .all(|p| p.uvs.as_ref().is_some_and(|u| u.len() == 3)));
    assert!(scene.polygons().iter().all(|p| p.normals.is_some()));
    let m = &scene.materials()[0];
    let map = m.kd_map.as_ref().expect("baseColorTexture");
    let png = gltf("Cube/Cube_BaseColor.png");
    assert_eq!(*map.texture.source(), TextureSource::File(png.clone()));
    assert_eq!((map.texture.width(), map.texture.height()), png_size(&png));
    // The UVs span the accessor's declared min and max (the file's own
    // figures, [-1, 1]^2).
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let bound = |k: &str| {
        let b = &json["accessors"][4][k];
        Vec2::new(b[0].as_f64().unwrap() as f32, b[1].as_f64().unwrap() as f32)
    };
    let (lo, hi) = (bound("min"), bound("max"));
    let uvs: Vec<Vec2> = scene
        .polygons()
        .iter()
        .flat_map(|p| p.uvs.clone().unwrap())
        .collect();
    let (ulo, uhi) = uvs
        .iter()
        .fold((Vec2::MAX, Vec2::MIN), |(a, b), &u| (a.min(u), b.max(u)));
    assert_eq!((ulo, uhi), (lo, hi));
    // Outward faces: each normal points away from the centre.
    for p in scene.polygons() {
        let n = twopass::base::math::polygon_normal(&p.vertices).unwrap();
        let c = p.vertices.iter().copied().sum::<Vec3>() / 3.0;
        assert!(n.dot(c) > 0.0, "{}", p.source);
    }
    // It renders through the CLI.
    let dir = tempfile::tempdir().unwrap();
    let cam = dir.path().join("camera.json");
    std::fs::write(
        &cam,
        r#"{"eye":[3,2.5,4],"target":[0,0,0],"up":[0,1,0],"vfov_deg":40,"width":16,"height":16}"#,
    )
    .unwrap();
    let out = dir.path().join("cube.png");
    let o = twopass(&[
        "render",
        path.to_str().unwrap(),
        "--camera",
        cam.to_str().unwrap(),
        "--spp",
        "1",
        "--element-size",
        "0.5",
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.is_file());
}

fn at(p: &Polygon, vs: [[f32; 3]; 3]) -> bool {
    p.vertices
        .iter()
        .zip(vs)
        .all(|(a, b)| close(*a, Vec3::from(b)))
}

/// Hand-computed positions of `instancing.gltf` (make_cornell.py): one mesh
/// of a u8-indexed unit quad, a non-indexed triangle at z 0.5 and a u32
/// triangle strip at z 1, used by four nodes.
#[test]
fn instancing_transforms_and_every_index_type() {
    for file in ["instancing.gltf", "instancing.glb"] {
        let (scene, camera) = Scene::load_gltf(&gltf(file)).unwrap();
        let names: Vec<&str> = scene.objects().iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names, ["A", "B", "Mirror", "Child"]);
        let by_object = |k: u32| -> Vec<&Polygon> {
            scene
                .polygons()
                .iter()
                .filter(|p| p.object.0 == k)
                .collect()
        };
        for k in 0..4 {
            assert_eq!(
                by_object(k).len(),
                5,
                "2 + 1 + 2 triangles, the points skipped"
            );
        }
        // A: translated by (2, 0, 0); quad, triangle, strip (0 1 2), (1 3 2).
        let a = by_object(0);
        assert!(
            at(a[0], [[2., 0., 0.], [3., 0., 0.], [3., 1., 0.]]),
            "{:?}",
            a[0].vertices
        );
        assert!(at(a[1], [[2., 0., 0.], [3., 1., 0.], [2., 1., 0.]]));
        assert!(at(a[2], [[2., 0., 0.5], [3., 0., 0.5], [2., 1., 0.5]]));
        assert!(at(a[3], [[2., 0., 1.], [3., 0., 1.], [2., 1., 1.]]));
        assert!(at(a[4], [[3., 0., 1.], [3., 1., 1.], [2., 1., 1.]]));
        // B: rotated 90 degrees about z and scaled 2: (x, y, z) -> (-2y, 2x, 2z).
        assert!(at(
            by_object(1)[0],
            [[0., 0., 0.], [0., 2., 0.], [-2., 2., 0.]]
        ));
        assert!(at(
            by_object(1)[2],
            [[0., 0., 1.], [0., 2., 1.], [-2., 0., 1.]]
        ));
        // Mirror: x -> -x, the winding flipped so that it still faces +z.
        let m = by_object(2);
        assert!(
            at(m[0], [[0., 0., 0.], [-1., 1., 0.], [-1., 0., 0.]]),
            "{:?}",
            m[0].vertices
        );
        // Child of Parent: (0, 0, 5) + (1, 0, 0).
        assert!(at(
            by_object(3)[0],
            [[1., 0., 5.], [2., 0., 5.], [2., 1., 5.]]
        ));
        for p in scene.polygons() {
            let n = twopass::base::math::polygon_normal(&p.vertices).unwrap();
            assert!(close(n, Vec3::Z), "{}: {n}", p.source);
        }
        // UVs follow the corners; the texture is the 2 x 2 PNG, sRGB.
        assert_eq!(
            a[0].uvs.as_deref(),
            Some(&[Vec2::new(0., 1.), Vec2::new(1., 1.), Vec2::new(1., 0.)][..])
        );
        assert_eq!(
            m[0].uvs.as_deref().unwrap()[1],
            Vec2::new(1., 0.),
            "flipped with its corner"
        );
        assert!(a[2].uvs.is_none());
        let tex = scene.material(a[0].material);
        let map = tex.kd_map.as_ref().unwrap();
        assert_eq!(
            (tex.kd, map.wrap),
            (Rgb::splat(0.5), [Wrap::Clamp, Wrap::Mirror])
        );
        assert_eq!(map.sample(Vec2::new(0.25, 0.25)), Rgb::new(1.0, 0.0, 0.0));
        assert_eq!(map.sample(Vec2::new(0.25, 0.75)), Rgb::new(0.0, 0.0, 1.0));
        assert!(matches!(
            map.texture.source(),
            TextureSource::Embedded { .. }
        ));
        // Metallic 1 (the default), roughness 0: a two-sided mirror of the base.
        let pol = scene.material(a[2].material);
        assert_eq!(
            (pol.kd, pol.ks, pol.spread),
            (Rgb::BLACK, Rgb::new(0.8, 0.6, 0.4), 0.0)
        );
        assert!(pol.two_sided);
        check_camera_and_lights(camera.unwrap(), scene.lights());
        let w = scene.warnings().join("\n");
        for needle in ["orthographic", "range", "points or lines"] {
            assert!(w.contains(needle), "{needle}: {w}");
        }
    }
}

fn check_camera_and_lights(c: Camera, lights: &Lights) {
    // At (0, 0, 10), turned 90 degrees about +y: looking down -x.
    assert!(close(Vec3::from(c.eye), Vec3::new(0., 0., 10.)));
    let forward = (Vec3::from(c.target) - Vec3::from(c.eye)).normalize();
    assert!(close(forward, -Vec3::X), "{forward}");
    assert!(close(Vec3::from(c.up), Vec3::Y));
    assert!((c.vfov_deg - 0.8f32.to_degrees()).abs() < 1e-4);
    assert_eq!((c.width, c.height), (512, 341), "aspect 1.5");
    // 683 lux of (1, 0.5, 0.25) from +y: 1 W m^-2 per unit colour.
    assert_eq!(lights.of_type::<Sun>().count(), 1);
    assert_eq!(lights.sources().len(), 3);
    let sun = *lights.of_type::<Sun>().next().unwrap();
    assert!(close(sun.direction, Vec3::Y), "{}", sun.direction);
    assert!((sun.irradiance.r() - 1.0).abs() < 1e-6 && (sun.irradiance.b() - 0.25).abs() < 1e-6);
    let points: Vec<&PointLight> = lights.of_type::<PointLight>().collect();
    assert_eq!(points.len(), 2);
    let bulb = points[0];
    assert!(close(bulb.position, Vec3::new(0., 3., 0.)) && bulb.spot.is_none());
    assert!((bulb.intensity.g() - 0.1).abs() < 1e-7, "68.3 cd / 683");
    let spot = points[1];
    let cone = spot.spot.unwrap();
    assert!(close(spot.position, Vec3::new(1., 2., 3.)));
    assert!(close(cone.direction, -Vec3::Y));
    assert_eq!((cone.inner_cone, cone.outer_cone), (0.2, 0.5));
    assert!((spot.intensity.g() - 0.01).abs() < 1e-8 && spot.intensity.r() == 0.0);
}

#[test]
fn a_toml_scene_takes_a_glb_as_an_object() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(gltf("instancing.glb"), dir.path().join("m.glb")).unwrap();
    let toml = dir.path().join("s.toml");
    std::fs::write(
        &toml,
        "[camera]\neye = [0, 0, 9]\ntarget = [0, 0, 0]\nup = [0, 1, 0]\nvfov_deg = 40\nwidth = 8\nheight = 8\n\n[[objects]]\nobj = \"m.glb\"\n",
    )
    .unwrap();
    let f = twopass::scene::file::load(&toml).unwrap();
    assert_eq!(f.scene.polygons().len(), 20);
    assert_eq!(f.scene.lights().of_type::<PointLight>().count(), 2);
    assert_eq!(
        f.camera.unwrap().eye,
        [0.0, 0.0, 9.0],
        "the scene file's camera"
    );
}

/// A glTF JSON edited in a scratch folder; `edit` changes the JSON.
fn edited(src: &Path, dir: &Path, edit: impl FnOnce(&mut serde_json::Value)) -> PathBuf {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(src).unwrap()).unwrap();
    edit(&mut v);
    let out = dir.join(src.file_name().unwrap());
    std::fs::write(&out, serde_json::to_string(&v).unwrap()).unwrap();
    out
}

/// Renders `file` through the CLI expecting failure: exit code 1, every
/// needle in the message, no image left behind.
fn fails(file: &Path, needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    let o = twopass(&[
        "render",
        file.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--width",
        "8",
        "--height",
        "8",
        "--quiet",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{}: {err}", file.display());
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "expected `{n}` in: {err}");
    }
    assert!(
        std::fs::read_dir(dir.path()).unwrap().next().is_none(),
        "left an output"
    );
}

#[test]
fn unsupported_and_broken_files_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cube = gltf("Cube/Cube.gltf");
    // Missing .bin (and textures): the buffer's file is named.
    let lone = edited(&cube, d, |_| {});
    fails(&lone, &["Cube.gltf", "buffer 0", "Cube.bin"]);
    // Truncated .bin.
    let bin = std::fs::read(gltf("Cube/Cube.bin")).unwrap();
    std::fs::write(d.join("Cube.bin"), &bin[..1000]).unwrap();
    fails(&lone, &["Cube.gltf", "holds 1000 bytes", "1800"]);
    // The .bin back, the texture missing.
    std::fs::write(d.join("Cube.bin"), &bin).unwrap();
    fails(
        &lone,
        &["Cube.gltf", "Cube_BaseColor.png", "does not exist"],
    );
    // An accessor reading past its buffer view.
    let long = edited(&cube, d, |v| v["accessors"][1]["count"] = 1000.into());
    fails(&long, &["Cube.gltf", "out of range"]);
    let inst = gltf("instancing.gltf");
    let sub = tempfile::tempdir().unwrap();
    let skinned = edited(&inst, sub.path(), |v| {
        v["skins"] = serde_json::json!([{ "joints": [0] }]);
        v["nodes"][0]["skin"] = 0.into();
    });
    fails(&skinned, &["instancing.gltf", "skins"]);
    let draco = edited(&inst, sub.path(), |v| {
        v["extensionsUsed"] = serde_json::json!(["KHR_draco_mesh_compression"]);
        v["extensionsRequired"] = serde_json::json!(["KHR_draco_mesh_compression"]);
    });
    fails(&draco, &["instancing.gltf", "KHR_draco_mesh_compression"]);
    let morph = edited(&inst, sub.path(), |v| {
        v["meshes"][0]["primitives"][0]["targets"] = serde_json::json!([{ "POSITION": 0 }]);
    });
    fails(
        &morph,
        &[
            "instancing.gltf",
            "mesh `Shapes` primitive 0",
            "morph targets",
        ],
    );
    fails(
        &gltf("bad_indices.gltf"),
        &[
            "bad_indices.gltf",
            "mesh `Broken`",
            "index 7",
            "out of range",
        ],
    );
    // An optional extension twopass lacks is one warning, not an error.
    let optional = edited(&inst, sub.path(), |v| {
        v["extensionsUsed"] = serde_json::json!(["KHR_lights_punctual", "EXT_unknown_thing"]);
    });
    let (scene, _) = Scene::load_gltf(&optional).unwrap();
    let hits = scene
        .warnings()
        .iter()
        .filter(|w| w.contains("EXT_unknown_thing"))
        .count();
    assert_eq!(hits, 1, "{:?}", scene.warnings());
}

/// Truncated or corrupted bytes are errors, never panics.
#[test]
fn truncated_and_corrupted_files_are_errors() {
    for file in ["cornell.glb", "instancing.glb", "cornell.gltf"] {
        let bytes = std::fs::read(gltf(file)).unwrap();
        let path = gltf(file);
        for cut in (0..bytes.len()).step_by(37) {
            assert!(
                twopass::scene::gltf::parse(&bytes[..cut], &path).is_err(),
                "{file} cut at {cut}"
            );
        }
        // Flipped bytes: each either loads or fails; none panics.
        for k in (0..bytes.len()).step_by(53) {
            let mut b = bytes.clone();
            b[k] ^= 0x5a;
            let _ = twopass::scene::gltf::parse(&b, &path);
        }
    }
    // An attribute naming an accessor that does not exist.
    let dir = tempfile::tempdir().unwrap();
    let bad = edited(&gltf("instancing.gltf"), dir.path(), |v| {
        v["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 99.into();
    });
    fails(&bad, &["instancing.gltf", "accessor 99"]);
}

/// `features.gltf` (make_cornell.py): the material extensions, the OBJ
/// loader's repairs counted over instances, and a normal under a
/// non-uniform scale.
#[test]
fn material_extensions_repairs_and_normals() {
    let (scene, _) = Scene::load_gltf(&gltf("features.gltf")).unwrap();
    let m = |name: &str| scene.materials().iter().find(|m| m.name == name).unwrap();
    let glass = m("glass");
    assert!(glass.dielectric && glass.thin && glass.ior == 1.45);
    assert_eq!(
        (glass.kd, glass.tf, glass.ks),
        (Rgb::BLACK, Rgb::splat(0.9), Rgb::splat(1.0))
    );
    // 8 x (1, 0.5, 0.25) x the texture's mean, a checker of linear 1 and 0.
    let lamp = m("lamp");
    for (e, want) in lamp.emission.0.iter().zip([4.0, 2.0, 1.0]) {
        assert!((e - want).abs() < 1e-5, "{:?}", lamp.emission);
    }
    assert!(m("uv1").kd_map.is_some());
    // Two instances of one good, one flat and one zero-normal triangle:
    // 2 kept each, the repairs counted once per kind over both.
    let w = scene.warnings().join("\n");
    for needle in [
        "mesh `Repairs` primitive 0 triangle 1: 2 zero-area faces skipped",
        "mesh `Repairs` primitive 0 triangle 2: 2 faces with a zero or non-finite vertex normal",
        "emissiveTexture averaged",
        "texCoord other than 0",
        "`KHR_texture_transform` is not supported",
    ] {
        assert!(w.contains(needle), "{needle}: {w}");
    }
    let of = |name: &str| -> Vec<&Polygon> {
        let k = scene.objects().iter().position(|o| o.name == name).unwrap() as u32;
        scene
            .polygons()
            .iter()
            .filter(|p| p.object.0 == k)
            .collect()
    };
    assert_eq!((of("R1").len(), of("R2").len()), (2, 2));
    assert_eq!(
        of("R2")[1].normals.as_deref().unwrap()[0],
        Vec3::Z,
        "the face normal"
    );
    // (1, 1, 0)/sqrt 2 under scale (1, 2, 1): by the inverse transpose,
    // (1, 1/2, 0) normalised.
    let n = of("S")[0].normals.as_deref().unwrap()[0];
    assert!(close(n, Vec3::new(1.0, 0.5, 0.0).normalize()), "{n}");
}

/// `info`, `solve` and `viewfactors` take a glTF as they take an OBJ.
#[test]
fn info_solve_and_viewfactors_take_gltf() {
    let glb = gltf("cornell.glb");
    let o = twopass(&["info", glb.to_str().unwrap(), "--element-size", "100"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("polygons   38"), "{out}");
    assert!(
        out.contains("camera     eye [278.0, 273.0, -800.0]"),
        "{out}"
    );
    let dir = tempfile::tempdir().unwrap();
    let sol = dir.path().join("c.tpsol");
    let o = twopass(&[
        "solve",
        glb.to_str().unwrap(),
        "-o",
        sol.to_str().unwrap(),
        "--element-size",
        "100",
        "--hemicube-resolution",
        "32",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(sol.is_file());
    let inst = gltf("instancing.gltf");
    let args = [
        "viewfactors",
        inst.to_str().unwrap(),
        "--resolution",
        "16",
        "--subdivisions",
        "2",
        "--format",
        "csv",
    ];
    let o = twopass(&args);
    let csv = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(csv.starts_with("from\\to,area,A,B,Mirror,Child"), "{csv}");
}
