//! The walkthrough viewer in a real browser: `twopass view` on a free
//! loopback port, headless Chromium (Debian's `chromium` and
//! `chromium-driver`, software WebGL 2 through SwiftShader) driven over
//! W3C WebDriver. On the glossy Cornell box:
//!
//! - the WebGL frame at the scene camera is the diffuse-only render of that
//!   camera (the same Gouraud mesh, one sample at each pixel centre, the
//!   same exposure, clamping and sRGB curve): bounded mean and 99th
//!   percentile of the 8-bit differences;
//! - after resting, the refined image arrives, is exactly the full
//!   two-pass render of that view, and differs from the WebGL frame where
//!   the specular part is: the difference follows |full - diffuse-only|
//!   pixel by pixel, and lies on the polished floor (its mask from the
//!   library: a render with the floor hidden);
//! - a mouse drag (the Actions API) changes the camera and the frame, hides
//!   the refined image at once, and the next refinement is the render of
//!   the page's new camera.
//!
//! On the daylight room (a textured floor, the CIE overcast sky through the
//! window, and the same room under a uniform sky) the frame is the
//! diffuse-only render on the surfaces (bounded mean and 99th percentile)
//! and exactly it on the sky away from outlines.
//!
//! `view_bench` (ignored) measures the frame rate and the refinement
//! latency of BENCHMARKS.md.

mod view_util;

use std::time::Duration;

use serde_json::{json, Value};

use twopass::base::progress::Silent;
use twopass::render::postprocess::Postprocess;
use twopass::scene::settings::RenderSettings;
use twopass::{Camera, Solution};
use view_util::webdriver::{data_url_bytes, tools_present, Browser};
use view_util::{coarse_solution, decode_png, example, percentile, pixel_diff, start_view};

const W: u32 = 160;
const H: u32 = 120;

/// The diffuse-only render (`twopass render --diffuse-only`): one
/// Gouraud sample at each pixel centre, no specular part.
fn diffuse_only(sol: &Solution, cam: &Camera, hide: &[&str]) -> Vec<u8> {
    let mut post = Postprocess::new(sol, &RenderSettings::default()).unwrap();
    post.hide_objects(hide).unwrap();
    post.render_diffuse(cam).unwrap().to_srgb8(0.0)
}

/// What the viewer's refinements use (`twopass view --spp 4 --edge-spp 16`).
fn refinement() -> RenderSettings {
    RenderSettings {
        spp: 4,
        edge_spp: 16,
        ..RenderSettings::default()
    }
}

fn render8(sol: &Solution, cam: &Camera, s: &RenderSettings, hide: &[&str]) -> Vec<u8> {
    let mut post = Postprocess::new(sol, s).unwrap();
    post.hide_objects(hide).unwrap();
    post.render(cam, &Silent).unwrap().0.to_srgb8(0.0)
}

fn png_of(url: &Value) -> Vec<u8> {
    let (w, h, px) = decode_png(&data_url_bytes(url.as_str().expect("a data URL")));
    assert_eq!((w, h), (W, H));
    px
}

fn page_camera(b: &Browser) -> Camera {
    serde_json::from_value(b.exec("return twopassViewer.camera();", json!([]))).unwrap()
}

/// Waits until the refined image of the current view is shown; returns it.
fn refined(b: &Browser) -> Vec<u8> {
    b.wait_for(
        "const s = twopassViewer.state(); if (s.error) throw new Error(s.error); \
         return s.refinedView !== null && s.refinedView === s.viewId;",
        Duration::from_secs(90),
        "the refined image",
    );
    png_of(&b.exec("return twopassViewer.refinedDataURL();", json!([])))
}

/// A browser on the page at `addr`, `W` x `H`, once it has drawn.
fn open_page(addr: std::net::SocketAddr) -> Browser {
    let b = Browser::start(W + 100, H + 100);
    b.goto(&format!("http://{addr}/?width={W}&height={H}"));
    b.wait_for(
        "const s = twopassViewer && twopassViewer.state(); if (s && s.error) throw new Error(s.error); \
         return s && s.ready && s.frames > 0;",
        Duration::from_secs(60),
        "the first WebGL frame",
    );
    b
}

/// The mask and its neighbours (partly covered edge pixels).
fn dilate(mask: &[bool]) -> Vec<bool> {
    (0..mask.len())
        .map(|i| {
            let (x, y) = ((i as u32 % W) as i64, (i as u32 / W) as i64);
            (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (u, v) = (x + dx, y + dy);
                    (0..W as i64).contains(&u)
                        && (0..H as i64).contains(&v)
                        && mask[(v * W as i64 + u) as usize]
                })
            })
        })
        .collect()
}

fn mean_where(d: &[u32], m: impl Fn(usize) -> bool) -> f64 {
    let (s, n) = d
        .iter()
        .enumerate()
        .filter(|(i, _)| m(*i))
        .fold((0u64, 0u64), |(s, n), (_, &v)| (s + v as u64, n + 1));
    s as f64 / n.max(1) as f64
}

#[test]
fn the_viewer_draws_the_solution_and_refines_where_it_is_specular() {
    if !tools_present("view_browser") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let sol_path = coarse_solution(&example("glossy-cornell/scene.toml"), dir.path(), "glossy");
    let (_server, addr) =
        start_view(&[sol_path.to_str().unwrap(), "--spp", "4", "--edge-spp", "16"]);
    let solution = Solution::load(&sol_path).unwrap();
    let mut cam = solution.camera().unwrap().clone();
    cam.resize(Some(W), Some(H));
    let b = open_page(addr);
    assert_eq!(page_camera(&b), cam, "the page starts at the scene camera");

    // 1. The WebGL frame is the diffuse-only render.
    let frame = png_of(&b.exec("return twopassViewer.frameDataURL();", json!([])));
    let diffuse = diffuse_only(&solution, &cam, &[]);
    let d = pixel_diff(&frame, &diffuse);
    let mean = d.iter().sum::<u32>() as f64 / (3 * d.len()) as f64;
    let p99 = percentile(&d, 0.99);
    eprintln!(
        "WebGL vs diffuse-only: mean |d| {mean:.3} per channel, 99th percentile {p99} (sum of 3 channels), max {}",
        d.iter().max().unwrap()
    );
    assert!(mean < 0.5, "mean difference {mean} per 8-bit channel");
    assert!(p99 <= 6, "99th percentile {p99}");

    // 2. The refinement: exactly the full render, differing from the WebGL
    // frame where the specular part is, on the polished floor.
    let refined0 = refined(&b);
    let full = render8(&solution, &cam, &refinement(), &[]);
    assert_eq!(
        refined0, full,
        "the refined image is the two-pass render of the view"
    );
    check_specular_difference(&solution, &cam, &frame, &diffuse, &refined0);

    // 3. A drag changes the view and drops the refinement at once.
    check_drag(&b, &solution, &cam, &frame);
}

/// |refined - WebGL| is the specular part (on the polished floor) plus
/// antialiasing, and nothing else.
fn check_specular_difference(
    solution: &Solution,
    cam: &Camera,
    frame: &[u8],
    diffuse: &[u8],
    refined: &[u8],
) {
    let shown = pixel_diff(refined, frame);
    let specular = pixel_diff(refined, diffuse);
    let floor: Vec<bool> = pixel_diff(diffuse, &diffuse_only(solution, cam, &["polished floor"]))
        .iter()
        .map(|&v| v > 0)
        .collect();
    let near_floor = dilate(&floor);
    // The specular part alone: the refinement minus the same render
    // without it (same samples, so antialiasing cancels).
    let no_specular = RenderSettings {
        specular_depth: 0,
        ..refinement()
    };
    let spec = pixel_diff(refined, &render8(solution, cam, &no_specular, &[]));
    let spec_total: u64 = spec.iter().map(|&v| v as u64).sum();
    let spec_near: u64 = spec
        .iter()
        .zip(&near_floor)
        .filter(|(_, &f)| f)
        .map(|(&v, _)| v as u64)
        .sum();
    let on_floor = mean_where(&shown, |i| floor[i]);
    let off_floor = mean_where(&shown, |i| !near_floor[i]);
    let follows = shown
        .iter()
        .zip(&specular)
        .map(|(&a, &s)| (a as i64 - s as i64).unsigned_abs())
        .sum::<u64>() as f64
        / shown.len() as f64;
    let spec_floor = mean_where(&spec, |i| floor[i]);
    let departs: Vec<u32> = shown
        .iter()
        .zip(&spec)
        .map(|(&a, &s)| (a as i64 - s as i64).unsigned_abs() as u32)
        .collect();
    let floor_match = mean_where(&departs, |i| floor[i]);
    eprintln!(
        "specular part: {:.2} % of it on or beside the floor ({:.1} % of the pixels), mean {spec_floor:.2} on the floor; \
         |refined - WebGL| (sum of 3 channels): mean {on_floor:.2} on the floor, {off_floor:.2} away from it; \
         on the floor it departs from the specular part by {floor_match:.2}; \
         mean ||refined - WebGL| - |full - diffuse-only|| {follows:.3}",
        100.0 * spec_near as f64 / spec_total as f64,
        100.0 * floor.iter().filter(|&&f| f).count() as f64 / floor.len() as f64
    );
    assert!(
        spec_near as f64 >= 0.99 * spec_total as f64,
        "the specular part is the floor's"
    );
    assert!(
        on_floor > 10.0,
        "the specular part shows on the floor: {on_floor}"
    );
    assert!(
        on_floor > 8.0 * off_floor,
        "the difference is on the floor: {on_floor} vs {off_floor}"
    );
    assert!(
        floor_match < 0.25 * spec_floor,
        "on the floor the difference is the specular part"
    );
    assert!(
        follows < 1.0,
        "the difference is the specular part plus antialiasing: {follows}"
    );
}

/// A mouse drag orbits the camera, hides the refinement at once, redraws,
/// and the next refinement is the render of the page's new camera.
fn check_drag(b: &Browser, solution: &Solution, cam: &Camera, frame: &[u8]) {
    let before = b.exec("return twopassViewer.state();", json!([]));
    b.drag(((W / 2) as i64, (H / 2) as i64), (40, 10), 8);
    let after = b.exec("return twopassViewer.state();", json!([]));
    assert!(after["viewId"].as_u64() > before["viewId"].as_u64());
    assert_eq!(
        after["refinedView"],
        Value::Null,
        "moving hides the refinement"
    );
    let moved = page_camera(b);
    assert_ne!(moved.eye, cam.eye, "the drag orbits the eye");
    assert_eq!(moved.target, cam.target, "orbiting keeps the target");
    b.wait_for(
        "const s = twopassViewer.state(); return s.drawnView === s.viewId;",
        Duration::from_secs(10),
        "a frame of the new view",
    );
    let frame1 = png_of(&b.exec("return twopassViewer.frameDataURL();", json!([])));
    let changed = pixel_diff(&frame1, frame)
        .iter()
        .filter(|&&v| v > 6)
        .count();
    assert!(
        changed > frame.len() / 30,
        "the frame changed in {changed} pixels"
    );
    let refined1 = refined(b);
    assert_eq!(
        refined1,
        render8(solution, &moved, &refinement(), &[]),
        "the refinement is of the new view"
    );
}

/// Frames per second of the page's own counter over a camera spin
/// (`twopassViewer.bench(n)`: one full turn in n frames, each read back)
/// at 640 x 480, and the refinement latency (camera change to refined
/// image shown, the 0.5 s rest included), for the Cornell box and, when
/// `TWOPASS_SIBENIK_TPSOL` names its solution, Sibenik. BENCHMARKS.md,
/// "Walkthrough viewer (issue 11)":
///
///     TWOPASS_SIBENIK_TPSOL=sibenik.tpsol [TWOPASS_VIEW_FLAGS="--spp 16"] cargo test --release --test view_browser -- --ignored --nocapture view_bench
#[test]
#[ignore]
fn view_bench() {
    if !tools_present("view_bench") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let cornell = dir.path().join("cornell.tpsol");
    let status = std::process::Command::new(view_util::bin())
        .arg("solve")
        .arg(example("cornell-box/scene.toml"))
        .args(["-q", "-o"])
        .arg(&cornell)
        .status()
        .unwrap();
    assert!(status.success());
    let mut scenes = vec![("Cornell box", cornell)];
    if let Ok(p) = std::env::var("TWOPASS_SIBENIK_TPSOL") {
        scenes.push(("Sibenik", p.into()));
    }
    for (name, sol) in scenes {
        // TWOPASS_VIEW_FLAGS: refinement flags, e.g. "--spp 16 --edge-spp 64".
        let flags = std::env::var("TWOPASS_VIEW_FLAGS").unwrap_or_default();
        let mut args = vec![sol.to_str().unwrap()];
        args.extend(flags.split_whitespace());
        let (_server, addr) = start_view(&args);
        let b = Browser::start(720, 560);
        for (w, h) in [(640, 480), (256, 256)] {
            let t0 = std::time::Instant::now();
            b.goto(&format!("http://{addr}/?width={w}&height={h}"));
            b.wait_for(
                "const s = twopassViewer && twopassViewer.state(); if (s && s.error) throw new Error(s.error); \
                 return s && s.ready && s.frames > 0;",
                Duration::from_secs(300),
                "the first frame",
            );
            let load = t0.elapsed().as_secs_f64();
            let r = b.exec_async(
                "const done = arguments[arguments.length - 1]; twopassViewer.bench(300).then(done);",
                json!([]),
            );
            let mut lat = Vec::new();
            // Sibenik's refinements take long: one each.
            for _ in 0..if name == "Sibenik" { 1 } else { 3 } {
                b.exec("twopassViewer.reset();", json!([]));
                b.wait_for(
                    "const s = twopassViewer.state(); return s.refinedView !== null && s.refinedView === s.viewId;",
                    Duration::from_secs(300),
                    "the refined image",
                );
                let s = b.exec("return twopassViewer.state();", json!([]));
                lat.push((
                    s["lastRefineMs"].as_f64().unwrap(),
                    s["lastRenderMs"].as_f64().unwrap(),
                ));
            }
            eprintln!(
                "{name} {w}x{h}: page ready in {load:.1} s; {:.1} fps over {} frames ({:.0} ms); refined after rest (ms, render ms): {lat:?}",
                r["fps"].as_f64().unwrap(),
                r["frames"],
                r["ms"].as_f64().unwrap()
            );
        }
    }
}

/// Textured primitives (the daylight room's parquet floor): the page
/// multiplies `_RADIANCE` (the irradiance part) by kd and the texel as the
/// diffuse-only render does; the CIE overcast sky seen through the window
/// is drawn per pixel as the render's escaping rays see it. The sky pixels
/// (where the render with every object hidden is not black, and the
/// frame's surface does not cover it) are checked on their own.
#[test]
fn textured_floors_and_the_sky_draw_as_the_diffuse_only_render() {
    if !tools_present("view_browser") {
        return;
    }
    check_room(&example("daylight-room/scene.toml"), "CIE overcast");
    // The same room under a uniform sky (the whole sphere: through the
    // window the sky above the ground, beyond the ground's edge below),
    // unsaturated at the exposure (8 x 2^-4 = 0.5 ...).
    let dir = tempfile::tempdir().unwrap();
    let src = example("daylight-room/scene.toml");
    let src_dir = src.parent().unwrap();
    for f in ["floor.obj", "floor.mtl", "parquet.png"] {
        std::fs::copy(src_dir.join(f), dir.path().join(f)).unwrap();
    }
    let toml = std::fs::read_to_string(&src).unwrap();
    let cie = "model = \"cie-overcast\"\nzenith_radiance = [30, 36, 46]";
    assert!(toml.contains(cie), "the example's sky changed");
    let uniform = dir.path().join("scene.toml");
    std::fs::write(&uniform, toml.replace(cie, "radiance = [8, 10, 12]")).unwrap();
    check_room(&uniform, "uniform");
}

/// Solves the room coarsely, opens the viewer and compares its frame with
/// the diffuse-only render, surfaces and sky apart.
fn check_room(scene: &std::path::Path, label: &str) {
    let dir = tempfile::tempdir().unwrap();
    let sol_path = dir.path().join("room.tpsol");
    let status = std::process::Command::new(view_util::bin())
        .arg("solve")
        .arg(scene)
        .args(["-q", "-o"])
        .arg(&sol_path)
        .args([
            "--patch-size",
            "1.5",
            "--element-size",
            "0.5",
            "--hemicube-resolution",
            "32",
        ])
        .status()
        .unwrap();
    assert!(status.success());
    let (_server, addr) = start_view(&[sol_path.to_str().unwrap(), "--spp", "1", "--exposure=-4"]);
    let solution = Solution::load(&sol_path).unwrap();
    let mut cam = solution.camera().unwrap().clone();
    cam.resize(Some(W), Some(H));
    let b = open_page(addr);
    let frame = png_of(&b.exec("return twopassViewer.frameDataURL();", json!([])));
    let post = Postprocess::new(&solution, &RenderSettings::default()).unwrap();
    let diffuse = post.render_diffuse(&cam).unwrap().to_srgb8(-4.0);
    // The sky: where the diffuse-only render with every object hidden is
    // not black and equals the render with them (nothing in front).
    let mut empty = Postprocess::new(&solution, &RenderSettings::default()).unwrap();
    let names: Vec<String> = solution.mesh().object_names().to_vec();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    empty.hide_objects(&names).unwrap();
    let sky = empty.render_diffuse(&cam).unwrap().to_srgb8(-4.0);
    let sees_sky: Vec<bool> = sky
        .chunks(3)
        .zip(diffuse.chunks(3))
        .map(|(s, d)| s.iter().any(|&v| v > 0) && s == d)
        .collect();
    // Sky pixels away from the window's and the ground's outlines (where
    // the two rasterisers may pick different sides of an edge): the sky
    // itself, not the edges, is what is checked there.
    let near_surface = dilate(&sees_sky.iter().map(|&s| !s).collect::<Vec<_>>());
    let is_sky: Vec<bool> = near_surface.iter().map(|&n| !n).collect();
    if let Ok(out) = std::env::var("TWOPASS_VIEW_DUMP") {
        std::fs::write(format!("{out}/frame-{label}.rgb"), &frame).unwrap();
        std::fs::write(format!("{out}/diffuse-{label}.rgb"), &diffuse).unwrap();
    }
    let all = pixel_diff(&frame, &diffuse);
    let split = |want: bool| -> Vec<u32> {
        all.iter()
            .zip(&is_sky)
            .filter(|(_, &s)| s == want)
            .map(|(&d, _)| d)
            .collect()
    };
    let surface: Vec<u32> = all
        .iter()
        .zip(&sees_sky)
        .filter(|(_, &s)| !s)
        .map(|(&d, _)| d)
        .collect();
    let sky_d = split(true);
    let stats = |d: &[u32]| {
        (
            d.iter().sum::<u32>() as f64 / (3 * d.len()) as f64,
            percentile(d, 0.99),
            *d.iter().max().unwrap(),
        )
    };
    let (mean, p99, max) = stats(&surface);
    let (sky_mean, sky_p99, sky_max) = stats(&sky_d);
    eprintln!(
        "textured room, {label} sky, WebGL vs diffuse-only over {} surface pixels of {}: mean |d| {mean:.3} per channel, \
         99th percentile {p99}, max {max} (sum of 3 channels); over {} sky pixels: mean {sky_mean:.3}, 99th percentile {sky_p99}, max {sky_max}",
        surface.len(),
        W * H,
        sky_d.len()
    );
    assert!(surface.len() > (W * H / 2) as usize);
    assert!(sky_d.len() > (W * H / 40) as usize, "the window shows sky");
    // Measured: mean 0.53, 99th percentile 19 (BENCHMARKS.md, "Walkthrough
    // viewer (issue 11)"): the texels are looked up where the pixel
    // centre's ray meets the plane, as the render does; what is left is
    // the sun patch's edges across the floor's quads (bilinear in the
    // render, two triangles in the glTF) and a few one-pixel cracks at
    // T-junctions where the sky shows through.
    assert!(mean < 0.8, "mean difference {mean}");
    assert!(p99 <= 26, "99th percentile {p99}");
    // Measured on the sky, both models: 0 everywhere (the same formula in
    // f32 at the same pixel centres); a little room for another GPU's pow().
    assert!(sky_mean < 0.1, "sky: mean difference {sky_mean}");
    assert!(sky_max <= 3, "sky: largest difference {sky_max}");
    // Not a black frame matching a black render; the sky is not black.
    let level = frame.iter().map(|&v| v as f64).sum::<f64>() / frame.len() as f64;
    assert!(level > 30.0, "mean level {level}");
}
