//! Camera paths and diffuse-only frames (issue 11, part 2).
//!
//! - frame k of `twopass render --camera-path` is bitwise the single render
//!   from camera k, full (a glossy scene, so the frusta and their per-pixel
//!   rotations run) and `--diffuse-only`, for listed cameras and keyframes;
//! - keyframe interpolation passes through the keyframes bitwise, two
//!   keyframes give the straight segment at constant speed (closed form),
//!   the spline is C1 at an inner keyframe, and the up vector turns at a
//!   constant rate;
//! - bad path files and output patterns are refused naming the file, with
//!   no frame written;
//! - a diffuse-only frame against closed forms: an emitting furnace of
//!   reflectance rho shows L = Le / (1 - rho) everywhere (and its PNG the
//!   sRGB encoding of that after the exposure), pixels that escape show the
//!   sky's radiance, and on the (diffuse) Cornell box it agrees with the
//!   supersampled full render on the pixels inside smooth shading (most).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use twopass::base::error::Location;
use twopass::scene::camera::path::{Interpolation, KeyCamera, Keyframe};
use twopass::scene::camera::CameraPath;
use twopass::{Camera, Image};

fn twopass(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_twopass"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn ok(args: &[&str]) {
    let o = twopass(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn examples(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(rel)
        .to_string_lossy()
        .into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn cam(eye: [f32; 3], target: [f32; 3], vfov: f32) -> Camera {
    Camera {
        eye,
        target,
        up: [0.0, 1.0, 0.0],
        vfov_deg: vfov,
        width: 40,
        height: 32,
    }
}

/// Three views of the Cornell box.
fn cornell_cameras() -> Vec<Camera> {
    vec![
        cam([278.0, 273.0, -800.0], [278.0, 273.0, 0.0], 39.3077),
        cam([150.0, 350.0, -400.0], [300.0, 200.0, 300.0], 50.0),
        cam([420.0, 400.0, 60.0], [200.0, 150.0, 400.0], 60.0),
    ]
}

fn pixels_bits(p: &Path) -> Vec<u32> {
    let img = Image::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    img.pixels()
        .iter()
        .flat_map(|c| c.0.map(f32::to_bits))
        .collect()
}

/// Solves `scene` once at a coarse mesh into `dir/x.tpsol`.
fn solve(dir: &Path, scene: &str) -> PathBuf {
    let sol = dir.join("x.tpsol");
    ok(&[
        "solve",
        "-q",
        scene,
        "-o",
        s(&sol),
        "--element-size",
        "60",
        "--hemicube-resolution",
        "40",
    ]);
    sol
}

/// Renders `path_file` from `input` into `dir/<tag>/%03d.exr` and each
/// camera of `expect` alone; asserts frame k is bitwise camera k's image.
fn frames_equal_single_renders(
    dir: &Path,
    input: &str,
    path_file: &Path,
    expect: &[(usize, Camera)],
    extra: &[&str],
    tag: &str,
) {
    let pattern = dir.join(tag).join("%03d.exr");
    let mut args = vec![
        "render",
        "-q",
        input,
        "--camera-path",
        s(path_file),
        "-o",
        s(&pattern),
    ];
    args.extend(extra);
    ok(&args);
    for (k, c) in expect {
        let cam_file = dir.join(format!("{tag}-cam{k}.json"));
        std::fs::write(&cam_file, serde_json::to_string(c).unwrap()).unwrap();
        let single = dir.join(format!("{tag}-single{k}.exr"));
        let mut args = vec![
            "render",
            "-q",
            input,
            "--camera",
            s(&cam_file),
            "-o",
            s(&single),
        ];
        args.extend(extra);
        ok(&args);
        let frame = dir.join(tag).join(format!("{k:03}.exr"));
        let (a, b) = (pixels_bits(&frame), pixels_bits(&single));
        assert_eq!(a.len(), b.len());
        assert!(a == b, "{tag}: frame {k} differs from its single render");
    }
}

#[test]
fn frames_of_a_path_are_bitwise_the_single_renders() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The glossy box: full frames run the floor's frusta, rotated per pixel.
    let sol = solve(d, &examples("glossy-cornell/scene.toml"));
    let cams = cornell_cameras();
    let list = d.join("list.json");
    std::fs::write(&list, serde_json::json!({ "cameras": cams }).to_string()).unwrap();
    let expect: Vec<(usize, Camera)> = cams.iter().cloned().enumerate().collect();
    let full = ["--spp", "4", "--edge-spp", "16", "--frustum", "5,4"];
    frames_equal_single_renders(d, s(&sol), &list, &expect, &full, "full");
    frames_equal_single_renders(d, s(&sol), &list, &expect, &["--diffuse-only"], "diffuse");
    // Keyframes: frames 0, 5 and 9 are the keyframes' cameras; frame 3 is
    // interpolated (the library's camera, rendered alone).
    let keys: Vec<Keyframe> = [0, 5, 9]
        .iter()
        .zip(&cams)
        .map(|(&frame, c)| Keyframe {
            frame,
            camera: key(c),
        })
        .collect();
    let kf = d.join("keys.json");
    std::fs::write(
        &kf,
        serde_json::json!({ "keyframes": keys, "frames": 10 }).to_string(),
    )
    .unwrap();
    let path = CameraPath::load(&kf).unwrap();
    let expect = vec![
        (0, cams[0].clone()),
        (3, path.cameras()[3].clone()),
        (5, cams[1].clone()),
        (9, cams[2].clone()),
    ];
    frames_equal_single_renders(d, s(&sol), &kf, &expect, &["--diffuse-only"], "keys");
    // A scene file: the preprocess runs once, the frames are the solution's
    // (frame 1 equals the saved solution's render of camera 1).
    let scene = examples("cornell-box/scene.toml");
    let pattern = d.join("scene/f%d.png");
    let o = twopass(&[
        "render",
        &scene,
        "--camera-path",
        s(&list),
        "-o",
        s(&pattern),
        "--diffuse-only",
        "--width",
        "24",
        "--height",
        "20",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    // The summary line counts the frames and gives the seconds a frame.
    assert!(err.contains("3 frames of 24x20, diffuse only"), "{err}");
    assert!(err.contains("s a frame"), "{err}");
    let names: Vec<String> = (0..3).map(|k| format!("f{k}.png")).collect();
    let mut got: Vec<String> = std::fs::read_dir(d.join("scene"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    got.sort();
    assert_eq!(got, names, "--width/--height frames, no temporary left");
    let png = image_size(&d.join("scene/f2.png"));
    assert_eq!(png, (24, 20));
}

fn image_size(p: &Path) -> (u32, u32) {
    let bytes = std::fs::read(p).unwrap();
    // PNG IHDR: width and height, big-endian, at bytes 16..24.
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

fn key(c: &Camera) -> KeyCamera {
    KeyCamera {
        eye: c.eye,
        target: c.target,
        up: c.up,
        vfov_deg: c.vfov_deg,
        width: Some(c.width),
        height: Some(c.height),
    }
}

fn keyframes(frames: &[u32], cams: &[Camera]) -> Vec<Keyframe> {
    frames
        .iter()
        .zip(cams)
        .map(|(&frame, c)| Keyframe {
            frame,
            camera: key(c),
        })
        .collect()
}

fn at() -> Location {
    Location::file("p.json")
}

#[test]
fn keyframes_are_hit_bitwise_and_two_give_the_straight_segment() {
    let cams = cornell_cameras();
    for how in [Interpolation::CatmullRom, Interpolation::Linear] {
        let keys = keyframes(&[0, 7, 20], &cams);
        let p = CameraPath::from_keyframes(&keys, 25, how, &at()).unwrap();
        assert_eq!(p.len(), 25);
        assert_eq!(p.cameras()[0], cams[0]);
        assert_eq!(p.cameras()[7], cams[1]);
        assert_eq!(p.cameras()[20], cams[2]);
        // After the last keyframe the path holds it.
        assert_eq!(p.cameras()[24], cams[2]);

        // Two keyframes: eye(f) = e0 + f / n (e1 - e0), the target alike,
        // the field of view linear too.
        let (a, b) = (&cams[0], &cams[2]);
        let p = CameraPath::from_keyframes(
            &keyframes(&[0, 12], &[a.clone(), b.clone()]),
            13,
            how,
            &at(),
        )
        .unwrap();
        for (f, c) in p.cameras().iter().enumerate() {
            let t = f as f64 / 12.0;
            for k in 0..3 {
                let lerp = |x: f32, y: f32| x as f64 + t * (y as f64 - x as f64);
                assert!(
                    (c.eye[k] as f64 - lerp(a.eye[k], b.eye[k])).abs() < 1e-3,
                    "{how:?} frame {f}"
                );
                assert!((c.target[k] as f64 - lerp(a.target[k], b.target[k])).abs() < 1e-3);
            }
            let vfov = a.vfov_deg as f64 + t * (b.vfov_deg - a.vfov_deg) as f64;
            assert!((c.vfov_deg as f64 - vfov).abs() < 1e-4);
            assert_eq!((c.width, c.height), (a.width, a.height));
        }
    }
}

#[test]
fn the_spline_is_smooth_at_inner_keyframes_and_up_turns_evenly() {
    let cams = cornell_cameras();
    // Frames 100 apart, so one frame is a short step: the velocity just
    // before and just after keyframe 1 agree (C1); straight segments do not.
    let keys = keyframes(&[0, 100, 300], &cams);
    let speed = |p: &CameraPath, f: usize| -> [f64; 3] {
        let (a, b) = (p.cameras()[f].eye, p.cameras()[f + 1].eye);
        [0, 1, 2].map(|k| (b[k] - a[k]) as f64)
    };
    let dist = |u: [f64; 3], v: [f64; 3]| {
        ((u[0] - v[0]).powi(2) + (u[1] - v[1]).powi(2) + (u[2] - v[2]).powi(2)).sqrt()
    };
    let cr = CameraPath::from_keyframes(&keys, 301, Interpolation::CatmullRom, &at()).unwrap();
    let lin = CameraPath::from_keyframes(&keys, 301, Interpolation::Linear, &at()).unwrap();
    let (before, after) = (speed(&cr, 99), speed(&cr, 100));
    let jump = dist(before, after);
    let norm = dist(before, [0.0; 3]);
    assert!(
        jump < 0.05 * norm,
        "Catmull-Rom kink {jump} at speed {norm}"
    );
    let lin_jump = dist(speed(&lin, 99), speed(&lin, 100));
    assert!(
        lin_jump > 0.3 * norm,
        "the straight segments should turn: {lin_jump}"
    );

    // Up from +y to +x over 10 frames (looking down -z): the angle from +y
    // grows by 9 degrees a frame and up stays a unit vector.
    let mut a = cam([0.0, 0.0, 5.0], [0.0, 0.0, 0.0], 40.0);
    let mut b = a.clone();
    a.up = [0.0, 1.0, 0.0];
    b.up = [1.0, 0.0, 0.0];
    let p = CameraPath::from_keyframes(
        &keyframes(&[0, 10], &[a, b]),
        11,
        Interpolation::CatmullRom,
        &at(),
    )
    .unwrap();
    for (f, c) in p.cameras().iter().enumerate() {
        let u = c.up.map(f64::from);
        let len = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
        assert!((len - 1.0).abs() < 1e-6);
        let angle = u[0].atan2(u[1]).to_degrees();
        assert!((angle - 9.0 * f as f64).abs() < 1e-3, "frame {f}: {angle}");
    }
}

/// Runs a render that must fail: exit code 1, no panic, every needle in
/// the message, no frame (nor temporary) written in `out`.
fn refused(args: &[&str], out: &Path, needles: &[&str]) {
    let o = twopass(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "expected `{n}` in: {err}");
    }
    let left = std::fs::read_dir(out).map_or(0, |d| d.count());
    assert_eq!(left, 0, "{args:?} left files in {}", out.display());
}

#[test]
fn bad_path_files_and_patterns_are_refused_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sol = solve(d, &examples("cornell-box/scene.toml"));
    let out = d.join("out");
    std::fs::create_dir(&out).unwrap();
    let pattern = out.join("%04d.png");
    let c = serde_json::to_value(&cornell_cameras()[0]).unwrap();
    let mut c2 = c.clone();
    c2["eye"] = serde_json::json!([278, 273, -500]);
    let kf = |frames: serde_json::Value, keys: &[(u32, &serde_json::Value)]| {
        let keys: Vec<_> = keys
            .iter()
            .map(|(f, c)| serde_json::json!({ "frame": f, "camera": c }))
            .collect();
        serde_json::json!({ "keyframes": keys, "frames": frames }).to_string()
    };
    let mut bad_cam = c.clone();
    bad_cam["vfov_deg"] = serde_json::json!(0);
    let mut other_size = c2.clone();
    other_size["width"] = serde_json::json!(99);
    let cases: Vec<(String, &str)> = vec![
        ("{\"cameras\": [".into(), "line"),
        ("{\"views\": []}".into(), "expected"),
        ("{\"cameras\": []}".into(), "0 cameras"),
        (
            serde_json::json!({ "cameras": [c, bad_cam] }).to_string(),
            "cameras[1]",
        ),
        (
            serde_json::json!({ "cameras": [c], "fps": 3 }).to_string(),
            "unknown field",
        ),
        (kf(serde_json::json!(10), &[(0, &c)]), "at least two"),
        (
            kf(serde_json::json!(10), &[(0, &c), (0, &c2)]),
            "must increase",
        ),
        (
            kf(serde_json::json!(10), &[(0, &c), (7, &c2), (3, &c)]),
            "must increase",
        ),
        (kf(serde_json::json!(10), &[(2, &c), (7, &c2)]), "frame 0"),
        (kf(serde_json::json!(0), &[(0, &c), (7, &c2)]), "0 frames"),
        (
            kf(serde_json::json!(100_001), &[(0, &c), (7, &c2)]),
            "1..=100000",
        ),
        (
            kf(serde_json::json!(5), &[(0, &c), (7, &c2)]),
            "last keyframe",
        ),
        (kf(serde_json::json!(-3), &[(0, &c), (7, &c2)]), "line"),
        (
            kf(serde_json::json!(10), &[(0, &c), (7, &other_size)]),
            "differs",
        ),
        (
            kf(serde_json::json!(10), &[(0, &c), (7, &bad_cam)]),
            "keyframes[1]",
        ),
    ];
    for (k, (text, why)) in cases.iter().enumerate() {
        let f = d.join(format!("bad{k}.json"));
        std::fs::write(&f, text).unwrap();
        let args = ["render", s(&sol), "--camera-path", s(&f), "-o", s(&pattern)];
        refused(&args, &out, &[s(&f), why]);
    }
    let good = d.join("good.json");
    std::fs::write(&good, kf(serde_json::json!(4), &[(0, &c), (3, &c2)])).unwrap();
    let one = out.join("one.png");
    let cases = [
        (s(&one), "names one file"),
        ("x/%d-%d.png", "more than one"),
        ("x/%s.png", "%0Nd"),
        ("x/%04d.jpg", "unknown image format"),
    ];
    for (p, why) in cases {
        let args = ["render", s(&sol), "--camera-path", s(&good), "-o", p];
        refused(&args, &out, &[why]);
    }
    assert!(!Path::new("x").exists());
    let missing = d.join("missing.json");
    let args = [
        "render",
        s(&sol),
        "--camera-path",
        s(&missing),
        "-o",
        s(&pattern),
    ];
    refused(&args, &out, &[s(&missing)]);
    // An absurd --width for every frame, and flags that diffuse-only ignores.
    let args = [
        "render",
        s(&sol),
        "--camera-path",
        s(&good),
        "-o",
        s(&pattern),
        "--width",
        "0",
    ];
    refused(&args, &out, &["--width"]);
    let args = [
        "render",
        s(&sol),
        "--diffuse-only",
        "--spp",
        "16",
        "-o",
        s(&one),
    ];
    let o = twopass(&args);
    assert_eq!(o.status.code(), Some(2), "a usage error");
    assert!(String::from_utf8_lossy(&o.stderr).contains("--spp"));
    assert!(!one.exists());
}

/// The sRGB encoding of a linear value (IEC 61966-2-1), to 8 bits.
fn srgb8(v: f64) -> u8 {
    let v = v.clamp(0.0, 1.0);
    let e = if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (e * 255.0).round() as u8
}

#[test]
fn diffuse_only_shows_the_closed_forms() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A closed box, every wall reflectance 0.4 emitting Le = 0.6: B / pi =
    // Le / (1 - rho) = 1 everywhere, at every pixel centre.
    let furnace = d.join("furnace.toml");
    std::fs::write(
        &furnace,
        r#"
[camera]
eye = [0.3, -0.2, 0.1]
target = [1, 0.5, 2]
up = [0, 1, 0]
vfov_deg = 70
width = 32
height = 24
[materials.glow]
kd = 0.4
emission = 0.6
[[objects]]
name = "box"
box = { min = [-1, -1, -1], max = [1, 1, 1], inward = true }
material = "glow"
[mesh]
max_patch_size = 1.0
max_element_size = 0.5
[solver]
threshold = 1e-7
"#,
    )
    .unwrap();
    let (exr, png) = (d.join("f.exr"), d.join("f.png"));
    ok(&["render", "-q", s(&furnace), "--diffuse-only", "-o", s(&exr)]);
    ok(&[
        "render",
        "-q",
        s(&furnace),
        "--diffuse-only",
        "--exposure=-1.5",
        "-o",
        s(&png),
    ]);
    let img = Image::read(&exr).unwrap();
    for p in img.pixels() {
        for v in p.0 {
            assert!((v - 1.0).abs() < 2e-3, "furnace pixel {v}, want 1");
        }
    }
    let want = srgb8(2f64.powf(-1.5));
    let bytes = png_pixels(&png);
    assert_eq!(bytes.len(), 32 * 24 * 3);
    assert!(
        bytes.iter().all(|&b| b.abs_diff(want) <= 1),
        "PNG bytes, want {want}"
    );

    // One floor quad under a uniform sky of radiance 0.25: the pixels above
    // the horizon see nothing and show exactly the sky.
    let floor = d.join("floor.toml");
    std::fs::write(
        &floor,
        r#"
[camera]
eye = [0, 1, 0]
target = [0, 1, 5]
up = [0, 1, 0]
vfov_deg = 60
width = 20
height = 20
[materials.grey]
kd = 0.5
[[objects]]
name = "floor"
quad = { corner = [-2, 0, 0.5], u = [4, 0, 0], v = [0, 0, 3] }
material = "grey"
"#,
    )
    .unwrap();
    let sky = d.join("sky.exr");
    ok(&[
        "render",
        "-q",
        s(&floor),
        "--sky-radiance",
        "0.25",
        "--diffuse-only",
        "-o",
        s(&sky),
    ]);
    let img = Image::read(&sky).unwrap();
    for x in 0..20 {
        for y in 0..10 {
            assert_eq!(
                img.get(x, y).0,
                [0.25; 3],
                "pixel ({x}, {y}) above the horizon"
            );
        }
    }
    assert!(img.get(10, 19).0[0] != 0.25, "the floor is seen below");
}

/// The RGB bytes of an 8-bit PNG written by twopass.
fn png_pixels(p: &Path) -> Vec<u8> {
    let img = image::open(p).unwrap().to_rgb8();
    img.into_raw()
}

#[test]
fn diffuse_only_agrees_with_the_full_render_on_most_pixels() {
    // The plain Cornell box has no specular surface: the full render is the
    // same Gouraud shading, averaged over 64 samples a pixel (edges refined).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sol = solve(d, &examples("cornell-box/scene.toml"));
    let (a, b) = (d.join("d.exr"), d.join("f.exr"));
    let size = ["--width", "64", "--height", "64"];
    let mut args = vec!["render", "-q", s(&sol), "--diffuse-only", "-o", s(&a)];
    args.extend(size);
    ok(&args);
    // The full render with the solution's own (interpolated) direct
    // light, which is what the diffuse-only pass shows.
    let mut args = vec![
        "render",
        "-q",
        s(&sol),
        "-o",
        s(&b),
        "--direct",
        "interpolated",
    ];
    args.extend(size);
    ok(&args);
    let (di, fi) = (Image::read(&a).unwrap(), Image::read(&b).unwrap());
    let mut rel: Vec<f32> = di
        .pixels()
        .iter()
        .zip(fi.pixels())
        .map(|(x, y)| {
            let (x, y) = (x.0[0] + x.0[1] + x.0[2], y.0[0] + y.0[1] + y.0[2]);
            (x - y).abs() / y.max(1e-3)
        })
        .collect();
    rel.sort_by(f32::total_cmp);
    let q = |p: usize| rel[(rel.len() - 1) * p / 100];
    // Most pixels are inside a smooth Gouraud ramp, where the pixel-centre
    // sample is the pixel's mean (exactly, for an affine shading): a
    // quarter of them may straddle an edge or a kink of the coarse mesh.
    assert!(
        q(50) < 0.002 && q(75) < 0.01,
        "median {}, 75th percentile {}",
        q(50),
        q(75)
    );
    // At edges (the blocks' and walls' outlines, the lamp) they do differ:
    // the comparison can fail.
    assert!(q(100) > 0.1, "largest difference {}", q(100));
}

#[test]
fn diffuse_only_is_the_one_sample_render_without_specular() {
    // Two ways to the same pixel-centre samples: the postprocess at 1 spp
    // with no outline refinement and no specular bounce (banded item
    // buffers culled by the BVH) and the diffuse-only pass (no BVH). On
    // the glossy box the full render differs (the floor's reflections), so
    // diffuse-only drops the specular part and nothing else.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sol = solve(d, &examples("glossy-cornell/scene.toml"));
    let (a, b, c) = (d.join("a.exr"), d.join("b.exr"), d.join("c.exr"));
    let size = ["--width", "96", "--height", "80"];
    // With the solution's own direct light, as the diffuse-only pass.
    let one = ["--spp", "1", "--edge-spp", "0", "--direct", "interpolated"];
    let run = |extra: &[&str], out: &Path| {
        let mut args = vec!["render", "-q", s(&sol), "-o", s(out)];
        args.extend(size);
        args.extend(extra);
        ok(&args);
    };
    run(&["--diffuse-only"], &a);
    run(&[&one[..], &["--specular-depth", "0"]].concat(), &b);
    run(&one, &c);
    let (a, b, c) = (
        Image::read(&a).unwrap(),
        Image::read(&b).unwrap(),
        Image::read(&c).unwrap(),
    );
    let differ = |x: &Image, y: &Image, tol: f32| {
        x.pixels()
            .iter()
            .zip(y.pixels())
            .filter(|(p, q)| (0..3).any(|k| (p.0[k] - q.0[k]).abs() > tol * q.0[k].max(1e-3)))
            .count()
    };
    let n = 96 * 80;
    // Float rounding of the band windows may move a sample across an edge.
    assert!(
        differ(&a, &b, 1e-4) <= n / 500,
        "{} of {n} differ",
        differ(&a, &b, 1e-4)
    );
    assert!(
        differ(&a, &c, 1e-2) > n / 20,
        "the specular part should show"
    );
}
