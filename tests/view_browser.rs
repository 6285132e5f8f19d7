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
//! `view_bench` (ignored) measures the frame rate and the refinement
//! latency of BENCHMARKS.md.

mod view_util;

use std::time::Duration;

use serde_json::{json, Value};

use twopass::postprocess::Postprocess;
use twopass::progress::Silent;
use twopass::settings::RenderSettings;
use twopass::{Camera, Solution};
use view_util::webdriver::{data_url_bytes, tools_present, Browser};
use view_util::{coarse_solution, decode_png, example, start_view};

const W: u32 = 160;
const H: u32 = 120;

/// The diffuse-only render: one sample at each pixel centre, no edge
/// refinement, no specular part.
fn diffuse_only() -> RenderSettings {
    RenderSettings {
        spp: 1,
        edge_spp: 0,
        specular_depth: 0,
        ..RenderSettings::default()
    }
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

/// Per-pixel sum over the channels of |a - b|.
fn pixel_diff(a: &[u8], b: &[u8]) -> Vec<u32> {
    a.chunks(3)
        .zip(b.chunks(3))
        .map(|(p, q)| {
            (0..3)
                .map(|c| (p[c] as i32 - q[c] as i32).unsigned_abs())
                .sum()
        })
        .collect()
}

fn percentile(v: &[u32], q: f64) -> u32 {
    let mut s = v.to_vec();
    s.sort_unstable();
    s[((s.len() - 1) as f64 * q) as usize]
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

    let b = Browser::start(W + 100, H + 100);
    b.goto(&format!("http://{addr}/?width={W}&height={H}"));
    b.wait_for(
        "const s = twopassViewer && twopassViewer.state(); if (s && s.error) throw new Error(s.error); \
         return s && s.ready && s.frames > 0;",
        Duration::from_secs(60),
        "the first WebGL frame",
    );
    assert_eq!(page_camera(&b), cam, "the page starts at the scene camera");

    // 1. The WebGL frame is the diffuse-only render.
    let frame = png_of(&b.exec("return twopassViewer.frameDataURL();", json!([])));
    let diffuse = render8(&solution, &cam, &diffuse_only(), &[]);
    let d = pixel_diff(&frame, &diffuse);
    let mean = d.iter().sum::<u32>() as f64 / (3 * d.len()) as f64;
    let p99 = percentile(&d, 0.99);
    eprintln!("WebGL vs diffuse-only: mean |d| {mean:.3} per channel, 99th percentile {p99} (sum of 3 channels), max {}", d.iter().max().unwrap());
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
    let shown = pixel_diff(&refined0, &frame);
    let specular = pixel_diff(&full, &diffuse);
    let floor: Vec<bool> = pixel_diff(
        &diffuse,
        &render8(&solution, &cam, &diffuse_only(), &["polished floor"]),
    )
    .iter()
    .map(|&v| v > 0)
    .collect();
    let total: u64 = shown.iter().map(|&v| v as u64).sum();
    let on_floor: u64 = shown
        .iter()
        .zip(&floor)
        .filter(|(_, &f)| f)
        .map(|(&v, _)| v as u64)
        .sum();
    let off_floor_mean = (total - on_floor) as f64 / floor.iter().filter(|&&f| !f).count() as f64;
    let on_floor_mean = on_floor as f64 / floor.iter().filter(|&&f| f).count() as f64;
    let follows = shown
        .iter()
        .zip(&specular)
        .map(|(&a, &s)| (a as i64 - s as i64).unsigned_abs())
        .sum::<u64>() as f64
        / shown.len() as f64;
    eprintln!(
        "refined vs WebGL: {:.1} % of the difference on the floor ({:.1} % of the pixels); mean per pixel {on_floor_mean:.2} on it, {off_floor_mean:.2} elsewhere; mean ||refined - WebGL| - |full - diffuse-only|| {follows:.3}",
        100.0 * on_floor as f64 / total as f64,
        100.0 * floor.iter().filter(|&&f| f).count() as f64 / floor.len() as f64
    );
    assert!(
        on_floor_mean > 10.0,
        "the specular part shows on the floor: {on_floor_mean}"
    );
    assert!(
        on_floor as f64 > 0.8 * total as f64,
        "the difference lies on the floor"
    );
    assert!(off_floor_mean < 2.0, "off the floor: {off_floor_mean}");
    assert!(
        follows < 1.0,
        "the difference is the specular part: {follows}"
    );

    // 3. A drag changes the view and drops the refinement at once.
    let before = b.exec("return twopassViewer.state();", json!([]));
    b.drag(((W / 2) as i64, (H / 2) as i64), (40, 10), 8);
    let after = b.exec("return twopassViewer.state();", json!([]));
    assert!(after["viewId"].as_u64() > before["viewId"].as_u64());
    assert_eq!(
        after["refinedView"],
        Value::Null,
        "moving hides the refinement"
    );
    let moved = page_camera(&b);
    assert_ne!(moved.eye, cam.eye, "the drag orbits the eye");
    assert_eq!(moved.target, cam.target, "orbiting keeps the target");
    let frames = after["frames"].as_u64().unwrap();
    b.wait_for(
        &format!("return twopassViewer.state().frames > {frames};"),
        Duration::from_secs(10),
        "a new frame",
    );
    let frame1 = png_of(&b.exec("return twopassViewer.frameDataURL();", json!([])));
    let changed = pixel_diff(&frame1, &frame)
        .iter()
        .filter(|&&v| v > 6)
        .count();
    assert!(
        changed > frame.len() / 30,
        "the frame changed in {changed} pixels"
    );
    let refined1 = refined(&b);
    assert_eq!(
        refined1,
        render8(&solution, &moved, &refinement(), &[]),
        "the refinement is of the new view"
    );
}
