//! The baked light map as a real engine shows it: `twopass bake` of the
//! Cornell box loaded by three.js's `GLTFLoader` (npm `three`, from
//! `tests/npm/`) in headless Chromium (software WebGL 2 through
//! SwiftShader, `tests/view_util/webdriver.rs`), drawn through the scene's
//! camera with tone mapping off and sRGB output, equals
//! `twopass render --diffuse-only` of that camera.
//!
//! Two ways of drawing it, both as `docs/export.md` gives them: the GLB as
//! loaded (its unlit materials show the lit image), and the documented
//! `MeshBasicMaterial({ color: kd, lightMap })` with the light-map PNG on
//! `uv1` (kd per object from the scene's materials).
//!
//! The reference is the renderer, the thing under test the light map: per
//! texel (direct light by shadow rays over each texel, the rest from the
//! vertices), clamped and 8-bit sRGB in the PNG, filtered by the GPU;
//! `render_diffuse` interpolates per vertex with the direct light per
//! pixel. They agree away from the shadow edges under the boxes and the
//! light's rim, where a texel's mean and a pixel's point sample differ, so
//! the bounds are on the mean and the 90th percentile of the per-pixel
//! differences, not the maximum. Measured (160 x 160, light map 256, a
//! coarse solve): mean |d| 0.82 (as loaded) and 0.93 (kd x lightMap) per
//! 8-bit channel, 90th percentile of the per-pixel sum over channels 6,
//! mean relative difference in linear light 2.4 % and 2.8 %; bounds 1.2,
//! 9 and 4 %.
//!
//! It found two defects, fixed: the light-mapped untextured primitives
//! carried `COLOR_0`, which glTF multiplies into the lit image (three.js
//! showed L x L, mean relative difference 0.80); and three.js's
//! `MeshBasicMaterial` divides its `lightMap` by pi (0.187), so the
//! documented lines set `lightMapIntensity: Math.PI`.

mod view_util;

use std::time::Duration;

use serde_json::{json, Value};

use twopass::render::postprocess::Postprocess;
use twopass::scene::settings::RenderSettings;
use twopass::Solution;
use view_util::webdriver::{data_url_bytes, tools_present, Browser};
use view_util::{bin, coarse_solution, decode_png, example, percentile, pixel_diff, serve_dirs};

const W: u32 = 160;
const H: u32 = 160;

fn three_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/npm/node_modules/three")
}

/// Whether three.js is installed (`scripts/test.sh`: `npm ci` in
/// `tests/npm`); otherwise skip with a message, or fail under
/// `TWOPASS_REQUIRE_TOOLS=1`.
fn three_present(test: &str) -> bool {
    if three_dir().join("build/three.module.js").exists() {
        return true;
    }
    if std::env::var("TWOPASS_REQUIRE_TOOLS").is_ok_and(|v| v == "1") {
        panic!("{test}: tests/npm/node_modules/three missing and TWOPASS_REQUIRE_TOOLS=1 (cd tests/npm && npm ci)");
    }
    eprintln!("SKIPPED {test}: tests/npm/node_modules/three missing (cd tests/npm && npm ci; scripts/test.sh runs it)");
    false
}

const PAGE: &str = r#"<!doctype html>
<html><body style="margin:0;background:#000">
<canvas id="c"></canvas>
<script type="importmap">
{"imports": {"three": "/three/build/three.module.js", "three/addons/": "/three/examples/jsm/"}}
</script>
<script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
window.draw = async (cfg) => {
  const renderer = new THREE.WebGLRenderer({ canvas: document.getElementById('c'), antialias: false, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(cfg.width, cfg.height, false);
  renderer.toneMapping = THREE.NoToneMapping;
  renderer.outputColorSpace = THREE.SRGBColorSpace;
  const gltf = await new GLTFLoader().loadAsync('/files/cornell.glb');
  if (cfg.lightMap) {
    // docs/export.md's three.js lines.
    const lightMap = await new THREE.TextureLoader().loadAsync('/files/cornell.lightmap.png');
    lightMap.flipY = false; lightMap.channel = 1; lightMap.colorSpace = THREE.SRGBColorSpace;
    const named = (o) => { while (o && !(o.name in cfg.kd)) o = o.parent; if (!o) throw new Error('no kd for a mesh'); return cfg.kd[o.name]; };
    const albedo = (o) => new THREE.Color().setRGB(...named(o), THREE.LinearSRGBColorSpace);
    gltf.scene.traverse((o) => { if (o.isMesh) o.material = new THREE.MeshBasicMaterial({ color: albedo(o), map: o.material.name.startsWith('twopass light-mapped') ? null : o.material.map, lightMap, lightMapIntensity: Math.PI }); });
  }
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0, 0, 0);
  scene.add(gltf.scene);
  const cam = new THREE.PerspectiveCamera(cfg.vfov, cfg.width / cfg.height, cfg.near, cfg.far);
  cam.position.set(...cfg.eye);
  cam.up.set(...cfg.up);
  cam.lookAt(...cfg.target);
  renderer.render(scene, cam);
  const url = renderer.domElement.toDataURL('image/png');
  renderer.dispose();
  return url;
};
window.ready = true;
</script></body></html>
"#;

fn linear(c: u8) -> f64 {
    let c = c as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Mean relative difference in linear light: sum |a - b| / sum b.
fn relative(a: &[u8], b: &[u8]) -> f64 {
    let (d, s) = a.iter().zip(b).fold((0.0, 0.0), |(d, s), (&p, &q)| {
        (d + (linear(p) - linear(q)).abs(), s + linear(q))
    });
    d / s
}

/// The scene's kd per object name (each Cornell object has one material),
/// 1 in a band where kd is 0: the light map holds L / kd, L itself where
/// kd is 0, so the engine's albedo multiplies it back.
fn albedos(sol: &Solution) -> Value {
    let mesh = sol.mesh();
    let mut kd = serde_json::Map::new();
    for e in 0..mesh.elements().len() {
        let name = &mesh.object_names()[mesh.surface_of(e).object.0 as usize];
        let c = mesh
            .material_of(e)
            .kd
            .0
            .map(|k| if k > 0.0 { k } else { 1.0 });
        kd.entry(name.clone()).or_insert(json!(c));
    }
    Value::Object(kd)
}

#[test]
fn three_js_draws_the_baked_cornell_box_as_the_diffuse_only_render() {
    let test = "lightmap_browser";
    if !tools_present(test) || !three_present(test) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let sol_path = coarse_solution(&example("cornell-box/scene.toml"), dir.path(), "cornell");
    let glb = dir.path().join("cornell.glb");
    let o = std::process::Command::new(bin())
        .arg("-q")
        .arg("bake")
        .arg(&sol_path)
        .arg("-o")
        .arg(&glb)
        .args(["--lightmap", "256"])
        .output()
        .expect("run twopass bake");
    assert!(
        o.status.success(),
        "twopass bake: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::write(dir.path().join("index.html"), PAGE).unwrap();

    let solution = Solution::load(&sol_path).unwrap();
    let mut cam = solution.camera().unwrap().clone();
    cam.resize(Some(W), Some(H));
    let reference = Postprocess::new(&solution, &RenderSettings::default())
        .unwrap()
        .render_diffuse(&cam)
        .unwrap()
        .to_srgb8(0.0);

    let server = serve_dirs(&[("files", dir.path().to_path_buf()), ("three", three_dir())]);
    let b = Browser::start(W + 100, H + 100);
    b.goto(&format!("http://{}/files/index.html", server.addr));
    b.wait_for(
        "return window.ready === true;",
        Duration::from_secs(60),
        "three.js loaded",
    );
    let cfg = |light_map: bool| {
        json!({"width": W, "height": H, "vfov": cam.vfov_deg, "near": 1.0, "far": 1.0e5,
            "eye": cam.eye, "target": cam.target, "up": cam.up,
            "lightMap": light_map, "kd": albedos(&solution)})
    };
    for (light_map, what) in [(false, "as loaded (unlit)"), (true, "kd x lightMap")] {
        let url = b.exec_async(
            "const done = arguments[arguments.length - 1]; \
             window.draw(arguments[0]).then(done, (e) => done('error: ' + (e && e.stack || e)));",
            json!([cfg(light_map)]),
        );
        let url = url.as_str().expect("a string");
        assert!(!url.starts_with("error"), "{what}: {url}");
        let (w, h, px) = decode_png(&data_url_bytes(url));
        assert_eq!((w, h), (W, H));
        let d = pixel_diff(&px, &reference);
        let mean = d.iter().sum::<u32>() as f64 / (3 * d.len()) as f64;
        let p90 = percentile(&d, 0.90);
        let rel = relative(&px, &reference);
        eprintln!(
            "three.js {what} vs diffuse-only: mean |d| {mean:.3} per 8-bit channel, 90th percentile {p90} (sum of 3 channels), 99th {}, max {}, mean relative (linear) {rel:.4}",
            percentile(&d, 0.99),
            d.iter().max().unwrap()
        );
        // Measured: as loaded mean 0.820, 90th 6, relative 0.0237; kd x
        // lightMap mean 0.933, 90th 6, relative 0.0283 (the 99th, 28-31,
        // and the max, 287, are the shadow edges and the light's rim).
        assert!(
            mean < 1.2,
            "{what}: mean difference {mean} per 8-bit channel"
        );
        assert!(p90 <= 9, "{what}: 90th percentile {p90}");
        assert!(rel < 0.04, "{what}: mean relative difference {rel}");
    }
}
