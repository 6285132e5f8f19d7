//! `twopass export`: the solution baked to glTF 2.0 and PLY, read back
//! independently of the writer (glTF by the `gltf` crate, PLY parsed in
//! `export_read`) and checked against the solution: counts by the
//! documented rule, COLOR_0 = clamp(B / pi x 2^exposure, 0, 1) and
//! _RADIANCE = B / pi to float precision, node names, winding (each
//! triangle faces its element's surface normal), textures and UVs; and the
//! Khronos glTF validator (npm `gltf-validator`, tests/npm) reports no
//! error and no warning.

mod export_read;
#[path = "skip/mod.rs"]
mod skip;

use std::f32::consts::PI;
use std::path::Path;
use std::process::Command;
use std::sync::OnceLock;

use export_read::*;
use twopass::base::progress::Silent;
use twopass::output::export::{self, ExportOptions, Quantity};
use twopass::{Image, Scene, Settings, Solution};

/// The Cornell box at 100 mm elements (quick), with its camera.
fn cornell() -> &'static Solution {
    static S: OnceLock<Solution> = OnceLock::new();
    S.get_or_init(|| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/cornell-box/scene.toml");
        let f = twopass::scene::file::load(&path).unwrap();
        let mut settings = f.settings;
        settings.mesh.max_element_size = Some(100.0);
        let mut s = Solution::compute(&f.scene, &settings, &Silent).unwrap();
        s.set_camera(f.camera);
        s
    })
}

/// A two-sided panel lit from above only, over a smooth sphere: each side
/// of the panel has its own radiosity (the underside sees only the dark
/// sphere), the sphere has curved shading normals.
fn two_sided() -> &'static Solution {
    static S: OnceLock<Solution> = OnceLock::new();
    S.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("scene.toml");
        std::fs::write(
            &path,
            "[materials.sheet]\nkd = 0.6\ntwo_sided = true\n\
             [materials.lamp]\nkd = 0\nemission = 5\n\
             [materials.ball]\nkd = [0.2, 0.5, 0.8]\n\
             [[objects]]\nname = \"sheet\"\nquad = { corner = [0, 0, 0], u = [0, 0, 1], v = [1, 0, 0] }\nmaterial = \"sheet\"\n\
             [[objects]]\nname = \"lamp\"\nquad = { corner = [0.3, 1, 0.3], u = [0.4, 0, 0], v = [0, 0, 0.4] }\nmaterial = \"lamp\"\n\
             [[objects]]\nname = \"ball\"\nsphere = { center = [0.5, -0.5, 0.5], radius = 0.3 }\nmaterial = \"ball\"\n",
        )
        .unwrap();
        let f = twopass::scene::file::load(&path).unwrap();
        let mut settings = Settings::default();
        settings.mesh.max_element_size = Some(0.2);
        Solution::compute(&f.scene, &settings, &Silent).unwrap()
    })
}

/// The textured Cornell box (tests/data/texture/cornell: the back wall is
/// checker.png) at 100 mm elements.
fn textured() -> &'static Solution {
    static S: OnceLock<Solution> = OnceLock::new();
    S.get_or_init(|| {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/texture/cornell");
        let scene = Scene::load_obj_dir(&dir).unwrap();
        let mut settings = Settings::default();
        settings.mesh.max_element_size = Some(100.0);
        Solution::compute(&scene, &settings, &Silent).unwrap()
    })
}

/// Checks an untextured bake read back from GLB against the solution:
/// counts, names, winding, normals, COLOR_0 and _RADIANCE at `exposure`.
fn check_untextured(s: &Solution, nodes: &[Node], exposure: f32) {
    let scale = 2f32.powf(exposure);
    let names = s.mesh().object_names();
    assert!(nodes.len() >= names.len());
    let node_names: Vec<&str> = nodes[..names.len()]
        .iter()
        .map(|n| n.name.as_str())
        .collect();
    assert_eq!(
        node_names,
        names.iter().map(|s| s.as_str()).collect::<Vec<_>>()
    );
    let (nv, nt) = expected_counts(s, true);
    let got_v: usize = nodes
        .iter()
        .flat_map(|n| &n.prims)
        .map(|p| p.positions.len())
        .sum();
    let got_t: usize = nodes
        .iter()
        .flat_map(|n| &n.prims)
        .map(|p| p.triangles.len())
        .sum();
    assert_eq!((got_v, got_t), (nv, nt));
    let map = corners(s);
    let b = s.vertex_radiosity();
    let mut clipped = 0;
    for (obj, node) in nodes[..names.len()].iter().enumerate() {
        for p in &node.prims {
            assert!(p.unlit && p.texture.is_none() && p.base_colour == [1.0; 3]);
            for &t in &p.triangles {
                let n = facing(&p.positions, t);
                for &i in &t {
                    let i = i as usize;
                    let found = corner_of(s, &map, obj as u32, p.positions[i], n, None);
                    assert!(
                        !found.is_empty(),
                        "{}: no element corner at {:?} facing {n:?}",
                        node.name,
                        p.positions[i]
                    );
                    let want: Vec<[f32; 3]> = found
                        .iter()
                        .map(|c| b[c.2 as usize].0.map(|v| v / PI))
                        .collect();
                    let l = p.radiance[i];
                    let w = *want
                        .iter()
                        .find(|w| (0..3).all(|c| close(l[c], w[c], 1e-6)))
                        .unwrap_or_else(|| panic!("_RADIANCE {l:?}, want one of {want:?}"));
                    for c in 0..3 {
                        let shown = (w[c] * scale).clamp(0.0, 1.0);
                        assert!(
                            close(p.colours[i][c], shown, 1e-6),
                            "COLOR_0 {:?} vs {w:?} x {scale}",
                            p.colours[i]
                        );
                        clipped += (w[c] * scale > 1.0) as usize;
                    }
                    let nn = p.normals[i];
                    assert!(
                        (dot(nn, nn) - 1.0).abs() < 1e-5 && dot(nn, n) > 0.0,
                        "normal {nn:?}"
                    );
                }
            }
        }
    }
    if exposure > 0.0 {
        assert!(
            clipped > 0,
            "the test should see clamping at exposure {exposure}"
        );
    }
}

#[test]
fn cornell_glb_carries_the_vertex_radiance_per_object() {
    let s = cornell();
    for exposure in [0.0, 2.5] {
        let opts = ExportOptions {
            exposure,
            seal: false,
            ..Default::default()
        };
        let glb = export::glb(s, &opts).unwrap();
        let (doc, _, nodes) = read_glb(&glb);
        check_untextured(s, &nodes, exposure);
        // Untextured here, with no vertex shared by two objects: every mesh
        // vertex an element uses is exported once.
        assert_eq!(expected_counts(s, true).0, s.mesh().n_vertices());
        assert_eq!(
            doc.extensions_used().collect::<Vec<_>>(),
            ["KHR_materials_unlit"]
        );
        let extras: serde_json::Value =
            serde_json::from_str(doc.as_json().asset.extras.as_ref().unwrap().get()).unwrap();
        assert_eq!(
            extras["twopass"]["exposure_stops"],
            serde_json::json!(exposure)
        );
    }
}

/// The camera node sits at the eye and looks at the target (glTF cameras
/// look down local -Z, +Y up).
#[test]
fn the_scene_camera_becomes_the_last_node() {
    let s = cornell();
    let c = s.camera().unwrap();
    let (doc, _, _) = read_glb(&export::glb(s, &ExportOptions::default()).unwrap());
    let node = doc.nodes().last().unwrap();
    let cam = node.camera().expect("a camera node");
    let gltf::camera::Projection::Perspective(p) = cam.projection() else {
        panic!()
    };
    assert!(close(p.yfov(), c.vfov_deg.to_radians(), 1e-6));
    let (t, r, _) = node.transform().decomposed();
    assert_eq!(t, c.eye);
    let q = glam::Quat::from_array(r);
    let forward = q * glam::Vec3::NEG_Z;
    let want = (glam::Vec3::from(c.target) - glam::Vec3::from(c.eye)).normalize();
    assert!(forward.dot(want) > 1.0 - 1e-6, "{forward} vs {want}");
    assert!((q * glam::Vec3::Y).dot(glam::Vec3::from(c.up)) > 0.99);
    let no = ExportOptions {
        camera: false,
        ..Default::default()
    };
    let (doc, _, _) = read_glb(&export::glb(s, &no).unwrap());
    assert_eq!(doc.nodes().count(), s.mesh().object_names().len());
}

/// Two sides of a two-sided surface are separate triangles facing apart,
/// each with its own side's radiance; curved normals are unit and on the
/// triangle's side.
#[test]
fn two_sided_surfaces_show_each_side() {
    let s = two_sided();
    let (_, _, nodes) = read_glb(&export::glb(s, &ExportOptions::default()).unwrap());
    check_untextured(s, &nodes, 0.0);
    let sheet = nodes.iter().find(|n| n.name == "sheet").unwrap();
    let (mut up, mut down) = (0.0f32, 0.0f32);
    for p in &sheet.prims {
        for &t in &p.triangles {
            let n = facing(&p.positions, t);
            let l: f32 = t
                .iter()
                .map(|&i| p.radiance[i as usize].iter().sum::<f32>())
                .sum();
            if n[1] > 0.99 {
                up = up.max(l);
            } else {
                assert!(n[1] < -0.99);
                down = down.max(l);
            }
        }
    }
    assert!(up > 10.0 * down, "lit side {up}, underside {down}");
}

/// The `.gltf` is the GLB's document with the same buffer as a base64 data
/// URI (decoded here).
#[test]
fn gltf_embeds_the_same_buffer() {
    let s = cornell();
    let opts = ExportOptions::default();
    let glb = export::glb(s, &opts).unwrap();
    let (_, blob, _) = read_glb(&glb);
    let text = export::gltf(s, &opts).unwrap();
    let mut json: serde_json::Value = serde_json::from_slice(&text).unwrap();
    let uri = json["buffers"][0]["uri"].as_str().unwrap().to_string();
    let data = uri
        .strip_prefix("data:application/octet-stream;base64,")
        .unwrap();
    assert_eq!(decode_base64(data), blob);
    json["buffers"][0].as_object_mut().unwrap().remove("uri");
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let glb_json: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    assert_eq!(json, glb_json);
}

/// PLY: the same vertices, radiance and winding; colours are the exposed
/// radiance as a PNG shows it (`Image::to_srgb8`); objects by their
/// header comments.
#[test]
fn ply_reads_back_the_same() {
    let s = cornell();
    let exposure = 1.5;
    let ply = read_ply(
        &export::ply(
            s,
            &ExportOptions {
                exposure,
                seal: false,
                ..Default::default()
            },
        )
        .unwrap(),
    );
    let (nv, nt) = expected_counts(s, false);
    assert_eq!((ply.positions.len(), ply.faces.len()), (nv, nt));
    let names: Vec<&str> = ply.objects.iter().map(|o| o.0.as_str()).collect();
    assert_eq!(
        names,
        s.mesh()
            .object_names()
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
    );
    let map = corners(s);
    let b = s.vertex_radiosity();
    for (obj, &(_, v0, vn, f0, fn_)) in ply.objects.iter().enumerate() {
        for f in &ply.faces[f0..f0 + fn_] {
            assert_eq!(f.len(), 3);
            let t = [f[0] as u32, f[1] as u32, f[2] as u32];
            assert!(t.iter().all(|&i| (v0..v0 + vn).contains(&(i as usize))));
            let n = facing(&ply.positions, t);
            for &i in &t {
                let i = i as usize;
                let found = corner_of(s, &map, obj as u32, ply.positions[i], n, None);
                let l = ply.radiance[i];
                let w = found
                    .iter()
                    .map(|c| b[c.2 as usize].0.map(|v| v / PI))
                    .find(|w| (0..3).all(|c| close(l[c], w[c], 1e-6)))
                    .unwrap_or_else(|| panic!("radiance {l:?} at {:?}", ply.positions[i]));
                let png = Image::from_pixels(1, 1, vec![twopass::Rgb(w)]).to_srgb8(exposure);
                assert_eq!(ply.rgb[i].to_vec(), png);
                assert!(dot(ply.normals[i], n) > 0.0);
            }
        }
    }
}

/// The textured back wall: TEXCOORD_0 are its elements' corner UVs, the
/// embedded image is checker.png's texels, baseColorFactor its kd, and
/// _RADIANCE x kd x texel(uv) is what the display shows at each corner
/// (`Mesh::textured_radiosity`).
#[test]
fn textured_scenes_round_trip_uvs_and_image() {
    let s = textured();
    let unsealed = ExportOptions {
        seal: false,
        ..Default::default()
    };
    let (doc, blob, nodes) = read_glb(&export::glb(s, &unsealed).unwrap());
    let (nv, nt) = expected_counts(s, true);
    let got: (usize, usize) = nodes.iter().flat_map(|n| &n.prims).fold((0, 0), |a, p| {
        (a.0 + p.positions.len(), a.1 + p.triangles.len())
    });
    assert_eq!(got, (nv, nt));
    let map = corners(s);
    let mesh = s.mesh();
    let mut textured_corners = 0;
    for (obj, node) in nodes.iter().enumerate() {
        for p in node.prims.iter().filter(|p| p.uvs.is_some()) {
            let uvs = p.uvs.as_ref().unwrap();
            let tex = doc
                .textures()
                .nth(p.texture.expect("a base colour texture"))
                .unwrap();
            let gltf::image::Source::View { view, mime_type } = tex.source().source() else {
                panic!()
            };
            assert_eq!(mime_type, "image/png");
            assert_eq!(tex.source().name(), Some("checker.png"));
            let png = &blob[view.offset()..view.offset() + view.length()];
            let ours = image::load_from_memory(png).unwrap().to_rgb8();
            let path = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("tests/data/texture/cornell/checker.png");
            let theirs = image::open(path).unwrap().to_rgb8();
            assert_eq!(ours, theirs, "the embedded image is checker.png's texels");
            for &t in &p.triangles {
                let n = facing(&p.positions, t);
                for &i in &t {
                    let i = i as usize;
                    let found = corner_of(s, &map, obj as u32, p.positions[i], n, Some(uvs[i]));
                    let &(e, k, _) = found.first().expect("a textured corner with this UV");
                    assert!(baked_textured(s, e));
                    assert_eq!(p.base_colour, mesh.material_of(e).kd.0);
                    let mut w = [0.0; 4];
                    w[k] = 1.0;
                    let shown = mesh
                        .textured_radiosity(e, s.vertex_radiosity(), &w)
                        .unwrap();
                    let uv = twopass::scene::texture::Vec2::from(uvs[i]);
                    let texel = mesh.material_of(e).kd_at(uv);
                    for c in 0..3 {
                        let ours = p.radiance[i][c] * texel.0[c];
                        assert!(
                            close(ours, shown.0[c] / PI, 1e-5),
                            "{ours} vs {}",
                            shown.0[c] / PI
                        );
                        assert!(close(
                            p.colours[i][c],
                            p.radiance[i][c].clamp(0.0, 1.0),
                            1e-7
                        ));
                    }
                    textured_corners += 1;
                }
            }
        }
    }
    assert!(textured_corners > 0, "the back wall is textured");
}

/// The Khronos glTF validator (tests/npm/validate.mjs over npm
/// `gltf-validator`) on the Cornell GLB and .gltf and the textured GLB:
/// no errors, no warnings. Skips (printing why) without node or
/// tests/npm/node_modules unless TWOPASS_REQUIRE_TOOLS=1, where it fails.
#[test]
fn the_khronos_validator_finds_no_errors() {
    let Some(validator) = skip::gltf_validator("the_khronos_validator_finds_no_errors") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    for (name, s) in [
        ("cornell.glb", cornell()),
        ("cornell.gltf", cornell()),
        ("textured.glb", textured()),
        ("two-sided.glb", two_sided()),
    ] {
        let path = dir.path().join(name);
        export::write(&path, s, &ExportOptions::default()).unwrap();
        skip::assert_valid_gltf(&validator, &path);
    }
    // Illuminance exports (COLOR_0 the false colour, _ILLUMINANCE SCALAR,
    // the scale in asset.extras).
    let lux = ExportOptions {
        quantity: Quantity::Illuminance {
            scale: None,
            decades: Some(2.0),
        },
        ..Default::default()
    };
    for (name, s) in [
        ("cornell-lux.glb", cornell()),
        ("textured-lux.gltf", textured()),
    ] {
        let path = dir.path().join(name);
        export::write(&path, s, &lux).unwrap();
        skip::assert_valid_gltf(&validator, &path);
    }
}

/// `--quantity illuminance`: a plane of reflectance 0.5 (and 0: the gather
/// stands in for B / kd) under a point light of I W/sr at height h and a
/// uniform sky of radiance L has, at every exported vertex, `_ILLUMINANCE`
/// = 683 (I cos^3 / h^2 + pi L) lux (closed form at the vertex's position),
/// within 0.2 % (the direct light's shadow ray starts a thousandth of the
/// way from the vertex to its element's centre), with both preprocesses on
/// a mesh far too coarse to interpolate the falloff; COLOR_0 is the
/// false colour of that lux on the scale `asset.extras.twopass.illuminance`
/// states, and the primitive is untextured white.
#[test]
fn illuminance_per_vertex_is_the_closed_form() {
    let (h, intensity, l) = (2.0f64, 40.0f64, 0.05f64);
    for kd in [0.5, 0.0] {
        for method in [
            twopass::scene::settings::Method::Hemicube,
            twopass::scene::settings::Method::Raycast,
        ] {
            let text = format!(
                "[materials]\nfloor = {{ kd = {kd} }}\n[mesh]\nmax_patch_size = 1.5\nmax_element_size = 1.5\nadaptive_passes = 0\n\
                 [[objects]]\nname = \"floor\"\nmaterial = \"floor\"\npolygon = [[-3, 0, -3], [-3, 0, 3], [3, 0, 3], [3, 0, -3]]\n\
                 [[light]]\nposition = [0, {h}, 0]\nintensity = {intensity}\n[sky]\nradiance = {l}\n"
            );
            let mut f = twopass::scene::file::parse(&text, Path::new("lux.toml")).unwrap();
            f.settings.solver.method = method;
            f.settings.solver.threshold = 1e-6;
            let s = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
            let opts = ExportOptions {
                quantity: Quantity::Illuminance {
                    scale: Some(10000.0),
                    decades: None,
                },
                ..Default::default()
            };
            let (doc, _, nodes) = read_glb(&export::glb(&s, &opts).unwrap());
            let extras: serde_json::Value =
                serde_json::from_str(doc.as_json().asset.extras.as_ref().unwrap().get()).unwrap();
            let e = &extras["twopass"]["illuminance"];
            assert_eq!(e["scale_max"], 10000.0);
            assert!(e["scale_decades"].is_null() && e["unit"] == "lux", "{e}");
            let scale = twopass::output::falsecolor::Scale::new(10000.0, None).unwrap();
            let (mut worst, mut n) = (0f64, 0);
            for p in nodes.iter().flat_map(|n| &n.prims) {
                assert!(p.texture.is_none() && p.base_colour == [1.0; 3]);
                let lux = p.illuminance.as_ref().expect("an _ILLUMINANCE attribute");
                for (i, q) in p.positions.iter().enumerate() {
                    let (u, v) = (q[0] as f64, q[2] as f64);
                    let cos = h / (h * h + u * u + v * v).sqrt();
                    let want =
                        683.0 * (intensity * cos.powi(3) / (h * h) + std::f64::consts::PI * l);
                    worst = worst.max((lux[i] as f64 - want).abs() / want);
                    let c = export::gltf::false_colour(&scale, lux[i]);
                    assert_eq!(p.colours[i], c, "COLOR_0 at {q:?}");
                    n += 1;
                }
            }
            eprintln!("kd {kd} {method:?}: {n} vertices, worst {worst:.2e}");
            assert!(n == 25, "{n} vertices");
            assert!(
                worst < 2e-3,
                "kd {kd} {method:?}: _ILLUMINANCE off the closed form by {worst}"
            );
        }
    }
}

fn twopass(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_twopass"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// The files in `dir` (to see that a failed export left nothing).
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// `twopass export`: writes each format with a one-line summary (the counts
/// the library reports), `--quiet` prints nothing; a bad extension, a
/// missing or damaged solution, a bad exposure or an output folder that does
/// not exist are errors naming the culprit, exit code 1, no file left.
#[test]
fn the_export_command_writes_or_fails_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sol = d.join("box.tpsol");
    cornell().save(&sol).unwrap();
    for name in ["box.glb", "box.gltf", "box.ply"] {
        let out = d.join(name);
        // The sealed counts: what the library reports for the same bytes.
        let (lib, nv, nt) = export::encode(
            cornell(),
            &ExportOptions {
                exposure: -1.0,
                ..Default::default()
            },
            export::Format::of_path(&out).unwrap(),
        )
        .unwrap();
        let o = twopass(&[
            "export".as_ref(),
            sol.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
            "--exposure".as_ref(),
            "-1".as_ref(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{name}: {err}");
        let size = std::fs::metadata(&out).unwrap().len();
        let want = format!(
            "{}: {:.2} MB, {nv} vertices, {nt} triangles, ",
            out.display(),
            size as f64 / 1e6
        );
        assert!(
            err.starts_with(&want) && err.trim_end().ends_with(" s") && err.lines().count() == 1,
            "{err}\nwant {want}"
        );
        assert_eq!(
            std::fs::read(&out).unwrap(),
            lib,
            "{name}: the command writes what the library makes"
        );
    }
    let q = twopass(&[
        "--quiet".as_ref(),
        "export".as_ref(),
        sol.as_os_str(),
        "-o".as_ref(),
        d.join("q.glb").as_os_str(),
    ]);
    assert!(q.status.success() && q.stderr.is_empty());
    std::fs::write(
        d.join("bad.tpsol"),
        b"twopass-solution 3 8 fnv1a64=0000000000000000\nnot json",
    )
    .unwrap();
    let before = listing(d);
    let cases: Vec<(Vec<std::ffi::OsString>, &str)> = vec![
        (
            vec![sol.clone().into(), "-o".into(), d.join("x.obj").into()],
            "x.obj",
        ),
        (
            vec![
                d.join("gone.tpsol").into(),
                "-o".into(),
                d.join("x.glb").into(),
            ],
            "gone.tpsol",
        ),
        (
            vec![
                d.join("bad.tpsol").into(),
                "-o".into(),
                d.join("x.glb").into(),
            ],
            "bad.tpsol",
        ),
        (
            vec![
                d.join("box.glb").into(),
                "-o".into(),
                d.join("x.glb").into(),
            ],
            "box.glb",
        ),
        (
            vec![
                sol.clone().into(),
                "-o".into(),
                d.join("x.glb").into(),
                "--exposure".into(),
                "99".into(),
            ],
            "exposure",
        ),
        (
            vec![
                sol.clone().into(),
                "-o".into(),
                d.join("no/such/dir/x.glb").into(),
            ],
            "no/such/dir",
        ),
        (
            vec![
                sol.clone().into(),
                "-o".into(),
                d.join("x.glb").into(),
                "--quantity".into(),
                "illuminance".into(),
                "--scale".into(),
                "0".into(),
            ],
            "--scale",
        ),
        (
            vec![
                sol.clone().into(),
                "-o".into(),
                d.join("x.glb").into(),
                "--quantity".into(),
                "illuminance".into(),
                "--log".into(),
                "-2".into(),
            ],
            "--log",
        ),
        (
            vec![
                sol.clone().into(),
                "-o".into(),
                d.join("x.glb").into(),
                "--scale".into(),
                "100".into(),
            ],
            "--quantity illuminance",
        ),
    ];
    for (args, names) in cases {
        let args: Vec<&std::ffi::OsStr> = std::iter::once("export".as_ref())
            .chain(args.iter().map(|a| a.as_os_str()))
            .collect();
        let o = twopass(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(names) && err.starts_with("error: "),
            "{args:?}: {err}"
        );
        assert_eq!(listing(d), before, "{args:?} left a file");
    }
    // An illuminance export: the command writes what the library makes.
    let lux = d.join("lux.glb");
    let o = twopass(&[
        "export".as_ref(),
        sol.as_os_str(),
        "-o".as_ref(),
        lux.as_os_str(),
        "--quantity".as_ref(),
        "illuminance".as_ref(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success() && err.contains("illuminance (lux)"),
        "{err}"
    );
    let opts = ExportOptions {
        quantity: Quantity::Illuminance {
            scale: None,
            decades: None,
        },
        ..Default::default()
    };
    assert_eq!(
        std::fs::read(&lux).unwrap(),
        export::glb(cornell(), &opts).unwrap()
    );
    let help = String::from_utf8_lossy(&twopass(&["export".as_ref(), "--help".as_ref()]).stdout)
        .into_owned();
    for word in [
        "--exposure",
        "--no-camera",
        ".glb",
        ".gltf",
        ".ply",
        "COLOR_0",
    ] {
        assert!(help.contains(word), "help lacks {word}: {help}");
    }
}

/// The luminaire room (tests/data/lighting/room.toml, grey 0.5, two
/// downlights): each floor vertex's `_ILLUMINANCE` (away from the walls,
/// where a sensor's gather grazes them) agrees with `twopass
/// illuminance`'s sensor lying there (the same direct estimator, the rest
/// by a 1024-ray gather of the solution instead of B_rest / kd), in the
/// mean and per vertex, with both preprocesses.
#[test]
fn vertex_illuminance_agrees_with_sensors_on_the_surface() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/lighting/room.toml");
    let f = twopass::scene::file::load(&path).unwrap();
    for method in [
        twopass::scene::settings::Method::Hemicube,
        twopass::scene::settings::Method::Raycast,
    ] {
        let mut settings = f.settings;
        settings.solver.method = method;
        let s = Solution::compute(&f.scene, &settings, &Silent).unwrap();
        let opts = ExportOptions {
            quantity: Quantity::Illuminance {
                scale: None,
                decades: None,
            },
            seal: false,
            ..Default::default()
        };
        let (_, _, nodes) = read_glb(&export::glb(&s, &opts).unwrap());
        let (mut sensors, mut baked) = (Vec::new(), Vec::new());
        for p in nodes.iter().flat_map(|n| &n.prims) {
            let lux = p.illuminance.as_ref().unwrap();
            for (i, q) in p.positions.iter().enumerate() {
                let floor = q[1].abs() < 1e-4 && p.normals[i][1] > 0.99;
                if floor && (0.3..5.7).contains(&q[0]) && (0.3..3.7).contains(&q[2]) {
                    sensors.push(twopass::analysis::Sensor {
                        position: (*q).into(),
                        direction: [0.0, 1.0, 0.0].into(),
                    });
                    baked.push(lux[i] as f64);
                }
            }
        }
        let ss = twopass::analysis::SensorSettings {
            gather_rays: 1024,
            ..Default::default()
        };
        let want = twopass::analysis::illuminance(&s, &sensors, &ss).unwrap();
        let (mut a, mut b, mut worst) = (0.0, 0.0, 0f64);
        for (e, w) in baked.iter().zip(&want) {
            a += e;
            b += w;
            worst = worst.max((e - w).abs() / w);
        }
        let mean = (a - b) / b;
        eprintln!(
            "{method:?}: {} floor vertices, baked mean {:.1} lux vs sensors ({mean:+.2e}); worst {worst:.2e}",
            want.len(),
            a / want.len() as f64
        );
        assert!(want.len() > 100, "{} vertices", want.len());
        // Measured: -0.07 % / -0.08 % in the mean, 0.21 % / 0.65 % worst.
        assert!(mean.abs() < 5e-3, "{method:?}: means differ by {mean}");
        assert!(worst < 0.02, "{method:?}: a vertex differs by {worst}");
    }
}

/// An illuminance PLY: the header declares `float illuminance` after the
/// radiance and names the scale; each vertex's lux is the GLB's
/// `_ILLUMINANCE` (the same bake, the same order) and its colour the
/// ramp's sRGB code at that lux on the GLB's stated scale.
#[test]
fn illuminance_ply_matches_the_glb() {
    let s = cornell();
    let opts = ExportOptions {
        quantity: Quantity::Illuminance {
            scale: None,
            decades: Some(2.0),
        },
        ..Default::default()
    };
    let (doc, _, nodes) = read_glb(&export::glb(s, &opts).unwrap());
    let extras: serde_json::Value =
        serde_json::from_str(doc.as_json().asset.extras.as_ref().unwrap().get()).unwrap();
    let max = extras["twopass"]["illuminance"]["scale_max"]
        .as_f64()
        .unwrap();
    assert_eq!(extras["twopass"]["illuminance"]["scale_decades"], 2.0);
    let scale = twopass::output::falsecolor::Scale::new(max, Some(2.0)).unwrap();
    let lux: Vec<f32> = nodes
        .iter()
        .flat_map(|n| &n.prims)
        .flat_map(|p| p.illuminance.clone().unwrap())
        .collect();
    let bytes = export::ply(s, &opts).unwrap();
    let end = b"end_header\n";
    let at = bytes.windows(end.len()).position(|w| w == end).unwrap() + end.len();
    let header = String::from_utf8_lossy(&bytes[..at]);
    assert!(
        header.contains("property float radiance_b\nproperty float illuminance\n")
            && header.contains("viridis of illuminance (lux)"),
        "{header}"
    );
    const STRIDE: usize = 24 + 3 + 12 + 4;
    for (i, &e) in lux.iter().enumerate() {
        let v = &bytes[at + i * STRIDE..at + (i + 1) * STRIDE];
        let got = f32::from_le_bytes(v[39..43].try_into().unwrap());
        assert_eq!(got, e, "vertex {i}");
        assert_eq!(
            v[24..27],
            twopass::output::falsecolor::ramp(scale.fraction(e as f64))
        );
    }
    let nf = nodes
        .iter()
        .flat_map(|n| &n.prims)
        .map(|p| p.triangles.len())
        .sum::<usize>();
    assert_eq!(bytes.len(), at + lux.len() * STRIDE + nf * 13);
}
