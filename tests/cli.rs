//! The `twopass` binary as a user meets it: help, bad input, determinism.
//!
//! Every bad input must give exit code 1 (not a panic's 101), a message
//! naming the file (and line where known), and leave no output file, not
//! even a temporary one.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::data;

fn twopass(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_twopass"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A scratch folder holding a copy of the Cornell box.
fn cornell_copy() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for e in std::fs::read_dir(data("cornell")).unwrap() {
        let p = e.unwrap().path();
        if p.extension()
            .is_some_and(|x| x == "obj" || x == "mtl" || x == "json")
        {
            std::fs::copy(&p, dir.path().join(p.file_name().unwrap())).unwrap();
        }
    }
    dir
}

/// Writes `text` to `dir/name`; returns the path as a string.
fn write_file(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

fn objs(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "obj"))
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Runs a render expected to fail; checks the exit code, that the message
/// contains every `needles`, and that the output folder holds no image.
fn fails(args: &[&str], out_dir: &Path, needles: &[&str]) {
    let o = twopass(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "args {args:?}\nstderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "expected `{n}` in: {err}");
    }
    let leftovers: Vec<PathBuf> = std::fs::read_dir(out_dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            name.ends_with(".exr") || name.ends_with(".png") || name.starts_with(".twopass-")
        })
        .collect();
    assert!(leftovers.is_empty(), "left behind: {leftovers:?}");
}

#[test]
fn help_documents_every_subcommand_and_default() {
    for sub in ["render", "solve", "viewfactors", "info", "compare"] {
        let o = twopass(&[sub, "--help"]);
        assert!(o.status.success());
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(
            text.contains("--quiet") && text.contains("--threads"),
            "{text}"
        );
        if sub == "render" {
            for flag in [
                "--spp",
                "--edge-spp",
                "--camera",
                "--hemicube-resolution",
                "--element-size",
                "--patch-size",
                "--threshold",
                "--exposure",
                "--frustum",
                "--specular-depth",
                "--no-frustum-rotation",
                "--frusta-per-pixel",
                "--frustum-visibility",
                "--hide",
            ] {
                assert!(text.contains(flag), "{flag} missing from render --help");
            }
            assert!(text.matches("[default").count() >= 8, "{text}");
        }
    }
}

#[test]
fn bad_scene_files_are_reported_with_file_and_line() {
    let dir = cornell_copy();
    let d = dir.path();
    let out = d.join("out.exr");
    let out_s = out.to_str().unwrap();
    let cam = d.join("camera.json");
    let cam_s = cam.to_str().unwrap();
    let write = |name: &str, text: &str| write_file(d, name, text);
    // Malformed TOML, and an unknown key.
    let t = write("bad.toml", "[camera\neye = 1\n");
    fails(&["render", &t, "-o", out_s], d, &["bad.toml:1"]);
    let t = write(
        "typo.toml",
        "[hemicube]\nresolutoin = 50\n[[objects]]\nobj = \"light.obj\"\n",
    );
    fails(
        &["render", &t, "-o", out_s],
        d,
        &["typo.toml:2", "resolutoin"],
    );
    // A missing OBJ named by a scene file.
    let t = write("missing.toml", "[[objects]]\nobj = \"nowhere.obj\"\n");
    fails(&["render", &t, "-o", out_s], d, &["nowhere.obj"]);
    // Malformed OBJ.
    let o = write("bad.obj", "v 0 0 0\nv 1 0 x\nv 0 1 0\nf 1 2 3\n");
    fails(
        &["render", &o, "--camera", cam_s, "-o", out_s],
        d,
        &["bad.obj:2"],
    );
    // A face index out of range.
    let o = write("range.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n");
    fails(
        &["render", &o, "--camera", cam_s, "-o", out_s],
        d,
        &["range.obj:3", "out of range"],
    );
    // Malformed MTL: a reflectance above 1.
    write("hot.mtl", "newmtl hot\nKd 1.5 0.5 0.5\n");
    let o = write(
        "hot.obj",
        "mtllib hot.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl hot\nf 1 2 3\n",
    );
    fails(
        &["render", &o, "--camera", cam_s, "-o", out_s],
        d,
        &["hot.mtl:1", "[0, 1]"],
    );
    // A missing MTL.
    let o = write(
        "nomtl.obj",
        "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    fails(
        &["render", &o, "--camera", cam_s, "-o", out_s],
        d,
        &["nomtl.obj:1", "gone.mtl"],
    );
    // Malformed camera JSON, and a camera with a missing field.
    let c = write(
        "cam_bad.json",
        "{\"eye\": [0, 0, 0],\n \"target\": [0, 0, 1] \n",
    );
    let light = d.join("light.obj");
    let light = light.to_str().unwrap();
    fails(
        &["render", light, "--camera", &c, "-o", out_s],
        d,
        &["cam_bad.json"],
    );
    let c = write("cam_short.json", "{\"eye\": [0, 0, 0], \"target\": [0, 0, 1], \"up\": [0, 1, 0], \"vfov_deg\": 40, \"width\": 8}");
    fails(
        &["render", light, "--camera", &c, "-o", out_s],
        d,
        &["cam_short.json", "height"],
    );
    // Missing files.
    fails(
        &[
            "render",
            "/no/such/scene.obj",
            "--camera",
            cam_s,
            "-o",
            out_s,
        ],
        d,
        &["/no/such/scene.obj"],
    );
    fails(
        &[
            "render",
            light,
            "--camera",
            "/no/such/camera.json",
            "-o",
            out_s,
        ],
        d,
        &["/no/such/camera.json"],
    );
}

#[test]
fn bad_geometry_and_absurd_settings_are_refused() {
    let dir = cornell_copy();
    let d = dir.path();
    let out = d.join("out.exr");
    let out_s = out.to_str().unwrap();
    let cam = d.join("camera.json");
    let cam_s = cam.to_str().unwrap();
    let write = |name: &str, text: &str| write_file(d, name, text);
    let o = write("degenerate.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
    fails(
        &["render", &o, "--camera", cam_s, "-o", out_s],
        d,
        &["degenerate.obj:4", "degenerate"],
    );
    let o = write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
    fails(
        &["render", &o, "--camera", cam_s, "-o", out_s],
        d,
        &["nan.obj:4", "finite"],
    );
    let o = write("huge.obj", "v 0 0 0\nv 1e30 0 0\nv 0 1 0\nf 1 2 3\n");
    fails(
        &["render", &o, "--camera", cam_s, "-o", out_s],
        d,
        &["huge.obj:4", "absurd"],
    );
    let scene = objs(d)
        .into_iter()
        .filter(|p| !p.contains("degenerate") && !p.contains("nan") && !p.contains("huge"))
        .collect::<Vec<_>>();
    let run = |extra: &[&str], needle: &str| {
        let mut args = vec!["render"];
        args.extend(scene.iter().map(|s| s.as_str()));
        args.extend(["--camera", cam_s, "-o", out_s]);
        args.extend(extra);
        fails(&args, d, &[needle]);
    };
    run(&["--hemicube-resolution", "0"], "resolution");
    run(&["--hemicube-resolution", "100000"], "resolution");
    run(&["--spp", "0"], "spp");
    run(&["--spp", "15"], "perfect square");
    run(&["--width", "0"], "width");
    run(&["--height", "100000"], "height");
    run(&["--element-size", "0.0001"], "elements");
    run(&["--element-size=-3"], "max_element_size");
    run(&["--threshold", "2"], "threshold");
    run(&["--frustum", "0"], "frustum");
    run(&["--frustum", "15,1000"], "frustum");
    run(&["--specular-depth", "99"], "specular_depth");
    run(&["--frusta-per-pixel", "0"], "frusta_per_pixel");
    run(&["--hide", "no such object"], "no such object");
    // The hemi-cube's factors cannot fit: the error names the flag that
    // fixes it (auto takes the ray-cast preprocess there instead).
    run(
        &[
            "--element-size",
            "2",
            "--patch-size",
            "5",
            "--preprocess",
            "hemicube",
        ],
        "--preprocess raycast",
    );
    run(&["--gather-rays", "100000"], "gather_rays");
    run(&["--transport-rays", "1"], "transport_rays");
    run(&["--time-limit", "0"], "time_limit");
    // An output format we cannot write, checked before any work.
    let mut args = vec!["render"];
    args.extend(scene.iter().map(|s| s.as_str()));
    let bad_out = d.join("out.jpg");
    args.extend(["--camera", cam_s, "-o", bad_out.to_str().unwrap()]);
    fails(&args, d, &["out.jpg"]);
}

#[test]
fn renders_are_bitwise_identical_on_one_and_two_threads() {
    let dir = cornell_copy();
    let d = dir.path();
    let cam = d.join("camera.json");
    let scene = objs(d);
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let out = d.join(format!("t{threads}.exr"));
        let mut args: Vec<&str> = vec!["render", "--quiet", "--threads", threads];
        args.extend(scene.iter().map(|s| s.as_str()));
        args.extend([
            "--camera",
            cam.to_str().unwrap(),
            "--width",
            "96",
            "--height",
            "96",
            "-o",
            out.to_str().unwrap(),
        ]);
        let o = twopass(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        outs.push(std::fs::read(&out).unwrap());
    }
    assert!(outs[0].len() > 1000);
    assert!(outs[0] == outs[1], "1 and 2 threads differ");
}

#[test]
fn scene_files_render_and_viewfactors_print_json() {
    let toml = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/cornell-box/scene.toml");
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("c.png");
    let o = twopass(&[
        "render",
        toml.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--width",
        "64",
        "--height",
        "64",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("elements"),
        "the summary line is printed"
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");

    let obj = dir.path().join("two.obj");
    std::fs::write(&obj, "o A1\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\no A2\nv 0 0 1\nv 0 1 1\nv 1 1 1\nv 1 0 1\nf 5 6 7 8\n").unwrap();
    // A folder of OBJ files renders as they are.
    let folder = cornell_copy();
    let out = dir.path().join("folder.png");
    let cam = folder.path().join("camera.json");
    let o = twopass(&[
        "render",
        "-q",
        folder.path().to_str().unwrap(),
        "--camera",
        cam.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--width",
        "32",
        "--height",
        "32",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let empty = tempfile::tempdir().unwrap();
    let o = twopass(&[
        "render",
        empty.path().to_str().unwrap(),
        "--camera",
        cam.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no .obj files"), "{}", stderr(&o));

    let o = twopass(&["viewfactors", obj.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["surfaces"][0]["name"], "A1");
    assert!((v["surfaces"][1]["area"].as_f64().unwrap() - 1.0).abs() < 1e-6);
    let f = v["F"][0][1].as_f64().unwrap();
    assert!((f - 0.199_825).abs() < 0.002, "{f}");
    assert_eq!(v["F"][0][0].as_f64().unwrap(), 0.0);
    let o = twopass(&[
        "viewfactors",
        obj.to_str().unwrap(),
        "--format",
        "csv",
        "--quiet",
    ]);
    let csv = String::from_utf8_lossy(&o.stdout);
    assert!(csv.starts_with("from\\to,area,A1,A2,closure\n"), "{csv}");
    assert!(csv.contains("\n# accuracy hemicube; row sums "), "{csv}");
}

#[test]
fn compare_reports_known_figures_and_refuses_bad_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let a = twopass::Image::from_pixels(
        2,
        1,
        vec![twopass::Rgb::splat(0.5), twopass::Rgb::splat(2.0)],
    );
    let b = twopass::Image::from_pixels(
        2,
        1,
        vec![twopass::Rgb::splat(0.6), twopass::Rgb::splat(3.0)],
    );
    let (pa, pb) = (d.join("a.exr"), d.join("b.pfm"));
    a.write(&pa, 0.0).unwrap();
    b.write(&pb, 0.0).unwrap();
    let json = |args: &[&str]| -> serde_json::Value {
        let o = twopass(args);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let same = json(&[
        "compare",
        pa.to_str().unwrap(),
        pa.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(same["rmse"].as_f64(), Some(0.0));
    assert_eq!(same["rel_rmse_clamped"].as_f64(), Some(0.0));
    // b against a: clamped errors 0.1 and 0 over a clamped mean of 0.75;
    // unclamped errors 0.1 and 1 over a mean of 1.25.
    let diff = d.join("diff.png");
    let m = json(&[
        "compare",
        pb.to_str().unwrap(),
        pa.to_str().unwrap(),
        "--json",
        "--diff",
        diff.to_str().unwrap(),
    ]);
    let close =
        |k: &str, v: f64| assert!((m[k].as_f64().unwrap() - v).abs() < 1e-6, "{k}: {}", m[k]);
    close("rmse_clamped", (0.01f64 / 2.0).sqrt());
    close("rel_rmse_clamped", (0.01f64 / 2.0).sqrt() / 0.75);
    close("rel_rmse", ((0.01 + 1.0) / 2.0f64).sqrt() / 1.25);
    assert!(std::fs::metadata(&diff).unwrap().len() > 0);
    // Bad files: missing, different size, not an image.
    let small = d.join("small.exr");
    twopass::Image::new(1, 1).write(&small, 0.0).unwrap();
    let junk = write_file(d, "junk.exr", "not an image");
    for (args, needle) in [
        (vec![pa.to_str().unwrap(), "/no/such.exr"], "/no/such.exr"),
        (vec![pa.to_str().unwrap(), small.to_str().unwrap()], "1x1"),
        (vec![junk.as_str(), pa.to_str().unwrap()], "junk.exr"),
        (vec![pa.to_str().unwrap(), "x.png"], "x.png"),
    ] {
        let mut all = vec!["compare"];
        all.extend(args);
        let o = twopass(&all);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{needle}: {}", stderr(&o));
    }
}

#[test]
fn a_saved_solution_renders_the_same_image_and_bad_ones_are_refused() {
    let dir = cornell_copy();
    let d = dir.path();
    let cam = d.join("camera.json");
    let scene = objs(d);
    let sol = d.join("box.tpsol");
    let mut args: Vec<&str> = vec!["solve", "--quiet"];
    args.extend(scene.iter().map(|s| s.as_str()));
    args.extend(["-o", sol.to_str().unwrap(), "--element-size", "40"]);
    let o = twopass(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let size = ["--width", "64", "--height", "64"];
    let (a, b) = (d.join("a.exr"), d.join("b.exr"));
    let o = twopass(
        &[
            &[
                "render",
                "-q",
                sol.to_str().unwrap(),
                "--camera",
                cam.to_str().unwrap(),
                "-o",
                a.to_str().unwrap(),
            ][..],
            &size[..],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let mut direct: Vec<&str> = vec!["render", "-q", "--element-size", "40"];
    direct.extend(scene.iter().map(|s| s.as_str()));
    direct.extend(["--camera", cam.to_str().unwrap(), "-o", b.to_str().unwrap()]);
    direct.extend(size);
    let o = twopass(&direct);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
        "saved and direct renders differ"
    );
    // A damaged or foreign file.
    let bad = write_file(d, "bad.tpsol", "twopass-solution 1\n{\"mesh\": 3}");
    let foreign = write_file(d, "foreign.tpsol", "hello\n");
    // The real file truncated, and with one byte of its body flipped: the
    // header's length and checksum refuse both.
    let good = std::fs::read(&sol).unwrap();
    let cut = d.join("cut.tpsol");
    std::fs::write(&cut, &good[..good.len() - 7]).unwrap();
    let cut = cut.to_str().unwrap().to_string();
    let mut bytes = good.clone();
    let mid = bytes.len() - bytes.len() / 3;
    bytes[mid] ^= 0x04;
    let flip = d.join("flip.tpsol");
    std::fs::write(&flip, &bytes).unwrap();
    let flip = flip.to_str().unwrap().to_string();
    for (f, why) in [
        (&bad, "re-solve"),
        (&foreign, "not a twopass solution"),
        (&cut, "truncated"),
        (&flip, "checksum"),
    ] {
        let o = twopass(&[
            "render",
            f,
            "--camera",
            cam.to_str().unwrap(),
            "-o",
            d.join("x.exr").to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(1));
        assert!(stderr(&o).contains(".tpsol"), "{}", stderr(&o));
        assert!(stderr(&o).contains(why), "{}", stderr(&o));
    }
    assert!(!d.join("x.exr").exists());
}

/// A glossy scene through the CLI: the postprocess runs with the given
/// frusta and reports them; a rotation-free render differs from a rotated
/// one; a translucency map that is not there is named.
#[test]
fn specular_scenes_render_with_frustum_flags() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write_file(
        d,
        "glossy.toml",
        r#"
[camera]
eye = [0, 1, -3]
target = [0, 0.5, 0]
up = [0, 1, 0]
vfov_deg = 40
width = 48
height = 36
[materials.wall]
kd = 0.6
[materials.lamp]
kd = 0
emission = 5
[materials.steel]
kd = 0.1
ks = 0.7
spread = 0.3
[[objects]]
name = "room"
box = { min = [-2, 0, -4], max = [2, 3, 2], inward = true }
material = "wall"
[[objects]]
name = "lamp"
quad = { corner = [-0.5, 2.99, -0.5], u = [1, 0, 0], v = [0, 0, 1] }
material = "lamp"
[[objects]]
name = "ball"
sphere = { center = [0, 0.6, 0], radius = 0.6 }
material = "steel"
"#,
    );
    let a = d.join("a.exr");
    let o = twopass(&[
        "render",
        &scene,
        "-o",
        a.to_str().unwrap(),
        "--frustum",
        "7,5",
        "--spp",
        "4",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("frusta of"), "{}", stderr(&o));
    let b = d.join("b.exr");
    let o = twopass(&[
        "render",
        &scene,
        "-o",
        b.to_str().unwrap(),
        "--frustum",
        "7,5",
        "--spp",
        "4",
        "--no-frustum-rotation",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let c = d.join("c.exr");
    let o = twopass(&[
        "render",
        &scene,
        "-o",
        c.to_str().unwrap(),
        "--hide",
        "ball",
        "--spp",
        "4",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        !stderr(&o).contains("frusta of"),
        "the hidden ball casts no frusta"
    );

    let mtl = write_file(
        d,
        "etched.mtl",
        "newmtl etched\nKd 0 0 0\nTf 1 1 1\nthin 1\ntspread_map nothere.png 0 0.5\n",
    );
    let obj = write_file(
        d,
        "pane.obj",
        "mtllib etched.mtl\nusemtl etched\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n",
    );
    let cam = write_file(
        d,
        "cam.json",
        r#"{"eye": [0.5, 0.5, 2], "target": [0.5, 0.5, 0], "up": [0, 1, 0], "vfov_deg": 40, "width": 16, "height": 16}"#,
    );
    let out_dir = tempfile::tempdir().unwrap();
    let out = out_dir.path().join("pane.exr");
    fails(
        &[
            "render",
            &obj,
            "--camera",
            &cam,
            "-o",
            out.to_str().unwrap(),
        ],
        out_dir.path(),
        &["etched.mtl:1", "nothere.png"],
    );
    let _ = mtl;
}

/// Every example scene loads and meshes, with its camera: a broken example
/// is a broken first impression.
#[test]
fn every_example_scene_loads() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut n = 0;
    for dir in std::fs::read_dir(&root).unwrap() {
        for f in std::fs::read_dir(dir.unwrap().path()).unwrap() {
            let p = f.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") {
                let scene = twopass::scene::file::load(&p)
                    .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                assert!(scene.camera.is_some(), "{} has no camera", p.display());
                twopass::Mesh::build(&scene.scene, &scene.settings.mesh)
                    .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                scene.settings.validate().unwrap();
                n += 1;
            }
        }
    }
    assert!(n >= 11, "{n} example scenes");
}

/// The ray-cast preprocess gives the same image on one and two threads, and
/// a time limit turns either preprocess into a quick preview that still
/// writes an image (the ray-cast gather thinned, the hemi-cube's shooting
/// stopped with the ambient term filling in).
#[test]
fn raycast_is_deterministic_and_a_time_limit_gives_a_preview() {
    let dir = cornell_copy();
    let d = dir.path();
    let cam = d.join("camera.json");
    let scene = objs(d);
    let render = |name: &str, extra: &[&str]| {
        let out = d.join(name);
        let mut args: Vec<&str> = vec!["render"];
        args.extend(scene.iter().map(|s| s.as_str()));
        args.extend(["--camera", cam.to_str().unwrap(), "--width", "64"]);
        args.extend(["--height", "64", "-o", out.to_str().unwrap()]);
        args.extend(extra);
        let o = twopass(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        (std::fs::read(&out).unwrap(), stderr(&o))
    };
    let rc = ["--preprocess", "raycast", "--gather-rays", "16"];
    let (one, _) = render("r1.exr", &[&rc[..], &["--threads", "1"]].concat());
    let (two, log) = render("r2.exr", &[&rc[..], &["--threads", "2"]].concat());
    assert!(one == two, "1 and 2 threads differ");
    assert!(
        log.contains("ray-cast preprocess") && log.contains("peak memory"),
        "{log}"
    );
    let (_, log) = render(
        "p1.exr",
        &["--preprocess", "raycast", "--time-limit", "0.001"],
    );
    assert!(log.contains("(0 rays a vertex)"), "{log}");
    let (_, log) = render(
        "p2.exr",
        &[
            "--preprocess",
            "hemicube",
            "--time-limit",
            "0.001",
            "--ambient",
        ],
    );
    assert!(
        log.contains("time limit") && log.contains("ambient term added"),
        "{log}"
    );
}

/// A scene that brings no camera (OBJ files, a glTF without one) is framed
/// whole, with a warning saying so; `--width` alone keeps the aspect ratio,
/// and an absurd `--height` names the flag.
#[test]
fn a_scene_without_a_camera_is_framed_and_one_side_keeps_the_aspect() {
    let dir = cornell_copy();
    let out = dir.path().join("framed.png");
    let mut args: Vec<String> = objs(dir.path());
    args.insert(0, "render".into());
    let tail = ["--width", "24", "--spp", "1", "-o", out.to_str().unwrap()];
    args.extend(tail.iter().map(|s| s.to_string()));
    let refs: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let o = twopass(&refs);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("framing the whole scene"),
        "{}",
        stderr(&o)
    );
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (24, 24));
    std::fs::remove_file(&out).unwrap();
    let mut bad = refs.clone();
    bad.extend(["--height", "0"]);
    fails(&bad, dir.path(), &["--height 0", "outside"]);
}

/// The path tracer takes any sample count (here 10, not a square), and
/// reports it; the two-pass method still refuses a non-square spp.
#[test]
fn the_path_tracer_takes_any_sample_count() {
    let dir = cornell_copy();
    let d = dir.path();
    let cam = d.join("camera.json");
    let scene = objs(d);
    let out = d.join("pt.exr");
    let mut args: Vec<&str> = vec!["render"];
    args.extend(scene.iter().map(|s| s.as_str()));
    args.extend(["--camera", cam.to_str().unwrap(), "--width", "16"]);
    args.extend(["--height", "16", "-o", out.to_str().unwrap(), "--spp", "10"]);
    let o = twopass(&[&args[..], &["--method", "pathtrace"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("at 10 spp"), "{}", stderr(&o));
    assert!(out.exists());
    let o = twopass(&args);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("perfect square"), "{}", stderr(&o));
}

/// A solution saved from a scene with a camera keeps that camera: `render
/// x.tpsol` without `--camera` renders the scene's view, bitwise the direct
/// render's.
#[test]
fn a_saved_solution_keeps_the_scenes_camera() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = data("../../examples/cornell-box/scene.toml");
    let scene = scene.to_str().unwrap();
    let sol = d.join("box.tpsol");
    let coarse = ["--element-size", "60"];
    let o = twopass(
        &[
            &["solve", "-q", scene, "-o", sol.to_str().unwrap()][..],
            &coarse,
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (a, b) = (d.join("a.png"), d.join("b.png"));
    let size = ["--width", "48"];
    let o = twopass(
        &[
            &[
                "render",
                "-q",
                sol.to_str().unwrap(),
                "-o",
                a.to_str().unwrap(),
            ][..],
            &size,
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = twopass(
        &[
            &["render", "-q", scene, "-o", b.to_str().unwrap()][..],
            &coarse,
            &size,
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
        "the saved camera's render differs from the scene's"
    );
}

/// `solve a.obj b.obj --camera cam.json` saves that camera (issue 22): the
/// saved solution renders the view bitwise as `render` of the same OBJ
/// files with `--camera` does; without it the solution has no view.
#[test]
fn solve_takes_a_camera_for_obj_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let objs: Vec<String> = [
        "floor_ceiling_back_white.obj",
        "left_wall_red.obj",
        "right_wall_green.obj",
        "light.obj",
    ]
    .iter()
    .map(|n| data("cornell").join(n).to_str().unwrap().to_string())
    .collect();
    let objs: Vec<&str> = objs.iter().map(|s| s.as_str()).collect();
    let camera = data("cornell/camera.json");
    let camera = camera.to_str().unwrap();
    let (sol, bare) = (d.join("box.tpsol"), d.join("bare.tpsol"));
    let common = ["-q", "--element-size", "100"];
    let run = |args: &[&[&str]]| {
        let o = twopass(&args.concat());
        assert!(o.status.success(), "{}", stderr(&o));
    };
    let (sol_s, bare_s) = (sol.to_str().unwrap(), bare.to_str().unwrap());
    run(&[
        &["solve"],
        &objs,
        &common,
        &["--camera", camera, "-o", sol_s],
    ]);
    run(&[&["solve"], &objs, &common, &["-o", bare_s]]);
    let (a, b) = (d.join("a.png"), d.join("b.png"));
    let size = ["--width", "32", "--diffuse-only"];
    run(&[&["render", "-q", sol_s, "-o", a.to_str().unwrap()], &size]);
    run(&[
        &["render"],
        &objs,
        &common,
        &["--camera", camera, "-o", b.to_str().unwrap()],
        &size,
    ]);
    assert!(std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap());
    let o = twopass(&["render", "-q", bare_s, "-o", "never.png"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no camera"), "{}", stderr(&o));
}
