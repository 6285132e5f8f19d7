//! `twopass view`'s HTTP server, over a real socket: `/refine` of the scene
//! camera is the image `twopass render` writes for that camera (decoded
//! pixels, bitwise), bad queries are 400 with a message, traversal is 404,
//! other methods 405, a refinement overtaken while waiting is 409 unrendered,
//! and the server keeps answering after all of them.

mod view_util;

use std::process::Command;
use std::time::Duration;

use view_util::{
    bin, coarse_solution, decode_png, example, get, refine_query, request, start_view,
};

const FLAGS: [&str; 4] = ["--spp", "4", "--edge-spp", "16"];

#[test]
fn refine_is_the_render_and_bad_requests_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    // The glossy Cornell box: the refinement has a specular part to get right.
    let sol = coarse_solution(&example("glossy-cornell/scene.toml"), dir.path(), "glossy");
    let sol_s = sol.to_str().unwrap();
    let mut args = vec![sol_s];
    args.extend(FLAGS);
    let (_server, addr) = start_view(&args);

    // The camera route is camera JSON that `--camera` reads.
    let cam = get(addr, "/camera");
    assert_eq!(cam.status, 200, "{}", cam.text());
    let cam_json: serde_json::Value = serde_json::from_slice(&cam.body).unwrap();
    assert_eq!(cam_json["eye"], serde_json::json!([278.0, 273.0, -800.0]));
    let cam_path = dir.path().join("camera.json");
    std::fs::write(&cam_path, &cam.body).unwrap();

    let (w, h) = (96u32, 72u32);
    let query = refine_query(&cam_json, w, h);
    let refined = get(addr, &format!("{query}&view=41"));
    assert_eq!(refined.status, 200, "{}", refined.text());
    assert_eq!(refined.header("Content-Type"), Some("image/png"));
    assert_eq!(refined.header("X-View-Id"), Some("41"));
    let (rw, rh, served) = decode_png(&refined.body);
    assert_eq!((rw, rh), (w, h));

    let out = dir.path().join("render.png");
    let status = Command::new(bin())
        .arg("render")
        .arg(&sol)
        .arg("--camera")
        .arg(&cam_path)
        .args([
            "--width",
            &w.to_string(),
            "--height",
            &h.to_string(),
            "-q",
            "-o",
        ])
        .arg(&out)
        .args(FLAGS)
        .status()
        .unwrap();
    assert!(status.success());
    let (_, _, rendered) = decode_png(&std::fs::read(&out).unwrap());
    assert_eq!(served.len(), rendered.len());
    let differing = served.iter().zip(&rendered).filter(|(a, b)| a != b).count();
    assert_eq!(
        differing, 0,
        "/refine and twopass render differ in {differing} bytes"
    );
    // Not a black picture matching a black picture.
    let mean = served.iter().map(|&v| v as f64).sum::<f64>() / served.len() as f64;
    assert!(mean > 20.0, "mean 8-bit value {mean}");

    // Bad queries: 400 and a message naming the parameter.
    // `query` with parameter `key` set to `value` (None: left out).
    let q = |key: &str, value: Option<&str>| {
        let (path, params) = query.split_once('?').unwrap();
        let kept: Vec<String> = params
            .split('&')
            .filter_map(|p| {
                if p.split('=').next() == Some(key) {
                    value.map(|v| format!("{key}={v}"))
                } else {
                    Some(p.to_string())
                }
            })
            .collect();
        format!("{path}?{}", kept.join("&"))
    };
    let bad = [
        (q("eye", Some("x,y,z")), "eye"),
        (q("eye", Some("1,2&junk=3")), "unknown parameter"),
        (q("eye", Some("NaN,0,0")), "eye"),
        (q("eye", Some("inf,0,0")), "finite"),
        (q("eye", Some("1,2,3,4")), "three numbers"),
        (q("up", Some("0,0,0")), "up"),
        (q("up", Some("0,0,1")), "parallel"),
        (q("up", Some("0,1")), "three numbers"),
        (q("vfov", Some("0")), "vfov"),
        (q("vfov", Some("180")), "vfov"),
        (q("vfov", Some("-5")), "vfov"),
        (q("vfov", Some("1e9")), "vfov"),
        (q("vfov", Some("nan")), "vfov"),
        (q("vfov", Some("")), "vfov"),
        (q("width", Some("0")), "width"),
        (q("width", Some("2049")), "2048"),
        (q("width", Some("-3")), "width"),
        (q("height", Some("100000")), "height"),
        (q("height", None), "missing parameter height"),
        (q("target", Some("278,273,-800")), "coincide"),
        ("/refine".to_string(), "missing parameter"),
        (format!("{query}&view=abc"), "view"),
        (format!("{query}&width=8"), "twice"),
    ];
    for (target, word) in &bad {
        let a = get(addr, target);
        assert_eq!(a.status, 400, "{target}: {}", a.text());
        assert!(a.text().contains(word), "{target}: {}", a.text());
        assert!(a.header("Content-Type").unwrap().starts_with("text/plain"));
    }

    // Traversal and unknown paths: 404, and nothing of the files named.
    for target in [
        "/../Cargo.toml",
        "/%2e%2e/Cargo.toml",
        "/%2e%2e/%2e%2e/etc/passwd",
        "/assets/../../etc/passwd",
        "/viewer.js/../../Cargo.toml",
        "/..%2f..%2fCargo.toml",
        "/src/output/view/assets/viewer.js",
        "/nothing",
    ] {
        let a = get(addr, target);
        assert_eq!(a.status, 404, "{target}");
        assert!(!a.text().contains("[package]") && !a.text().contains("root:"));
    }
    // Only GET.
    for m in ["POST", "PUT", "DELETE"] {
        let a = request(addr, m, "/refine", b"eye=1,2,3");
        assert_eq!(a.status, 405, "{m}");
        assert_eq!(a.header("Allow"), Some("GET"));
    }
    // Not HTTP at all: the server shrugs it off.
    {
        use std::io::Write;
        let mut s = std::net::TcpStream::connect(addr).unwrap();
        let _ = s.write_all(b"\x00\x01garbage\r\n\r\n");
    }

    // The page and its own assets.
    let page = get(addr, "/");
    assert_eq!(page.status, 200);
    assert!(page.text().contains("/viewer.js"));
    let js = get(addr, "/viewer.js");
    assert_eq!(js.status, 200);
    assert!(js.text().contains("twopassViewer"));
    let glb = get(addr, "/scene.glb");
    assert_eq!(glb.status, 200);
    assert_eq!(&glb.body[..4], b"glTF");

    // Still up, and still the same image.
    let again = get(addr, &query);
    assert_eq!(again.status, 200);
    assert_eq!(decode_png(&again.body).2, rendered);
}

#[test]
fn a_refinement_overtaken_while_waiting_is_dropped() {
    let dir = tempfile::tempdir().unwrap();
    let sol = coarse_solution(&example("glossy-cornell/scene.toml"), dir.path(), "glossy");
    let (_server, addr) = start_view(&[sol.to_str().unwrap(), "--spp", "4", "--edge-spp", "16"]);
    let cam: serde_json::Value = serde_json::from_slice(&get(addr, "/camera").body).unwrap();
    // A holds the render lock for seconds (1024 x 768 with glossy frusta);
    // B arrives while A renders and C after B: B is stale when the lock
    // frees, C is current.
    let slow = refine_query(&cam, 1024, 768);
    let small = refine_query(&cam, 32, 24);
    let a = std::thread::spawn(move || get(addr, &slow));
    std::thread::sleep(Duration::from_millis(300));
    let b = {
        let q = format!("{small}&view=2");
        std::thread::spawn(move || get(addr, &q))
    };
    std::thread::sleep(Duration::from_millis(300));
    let c = get(addr, &format!("{small}&view=3"));
    let (a, b) = (a.join().unwrap(), b.join().unwrap());
    assert_eq!(a.status, 200, "{}", a.text());
    let ms: f64 = a.header("X-Render-Ms").unwrap().parse().unwrap();
    assert!(
        ms > 600.0,
        "A rendered in {ms} ms: too fast for B and C to queue behind it"
    );
    assert_eq!(b.status, 409, "{}", b.text());
    assert_eq!(b.header("X-View-Id"), Some("2"));
    assert!(b.text().contains("superseded"));
    assert_eq!(c.status, 200, "{}", c.text());
    assert_eq!(c.header("X-View-Id"), Some("3"));
}

#[test]
fn a_scene_file_is_solved_first_and_keeps_its_camera() {
    let scene = example("cornell-box/scene.toml");
    let (_server, addr) = start_view(&[
        scene.to_str().unwrap(),
        "--patch-size",
        "140",
        "--element-size",
        "70",
        "--hemicube-resolution",
        "32",
    ]);
    let cam: twopass::Camera = serde_json::from_slice(&get(addr, "/camera").body).unwrap();
    let file = twopass::scene::file::load(&scene).unwrap();
    assert_eq!(Some(cam), file.camera);
    let glb = get(addr, "/scene.glb");
    assert_eq!(glb.status, 200);
    assert_eq!(glb.header("Content-Type"), Some("model/gltf-binary"));
    assert_eq!(&glb.body[..4], b"glTF");
    // The GLB's declared length is the body's.
    let declared = u32::from_le_bytes(glb.body[8..12].try_into().unwrap()) as usize;
    assert_eq!(declared, glb.body.len());
}

#[test]
fn binding_elsewhere_warns_and_bad_inputs_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let sol = coarse_solution(&example("cornell-box/scene.toml"), dir.path(), "cornell");
    // 192.0.2.1 (TEST-NET-1) is no address of this machine: the warning
    // comes before the bind, which then fails cleanly; nothing is exposed.
    let out = Command::new(bin())
        .arg("view")
        .arg(&sol)
        .args(["--bind", "192.0.2.1", "--port", "0", "-q"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("warning: --bind 192.0.2.1"), "{err}");
    assert!(err.contains("cannot listen on 192.0.2.1"), "{err}");
    assert!(out.stdout.is_empty(), "no URL printed");
    let out = Command::new(bin())
        .args(["view", "missing.tpsol", "--port", "0"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.tpsol"));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
}
