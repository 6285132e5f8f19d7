//! A light-map UV set the input already has (glTF `TEXCOORD_1`): `twopass
//! bake` keeps it as the atlas (scaled to the light map's size) instead of
//! charting, says so, and refuses or counts what is wrong with it.
//!
//! The input is a 4 x 4 m plane of two triangles made here, its
//! `TEXCOORD_1` the map u = 0.1 + 0.8 (x + 2) / 4, v = 0.2 + 0.6 (z + 2) / 4
//! (a sub-rectangle, stretched unequally, so a charted atlas cannot pass
//! for it), under a point light I = 10 W/sr (6830 cd) 1 m above its
//! centre. Bounds: the output's `TEXCOORD_1` equals that map at every
//! vertex within 1e-6 (f32 rounding of the affine fit); each texel whose
//! centre lies on the plane equals I cos^3 / (pi h^2) at the world point
//! the map's inverse gives (with one sub-point per texel, as
//! `tests/lightmap.rs`'s charted plane: within 2e-3, measured below).

use std::path::{Path, PathBuf};
use std::process::Command;

use twopass::base::progress::Silent;
use twopass::output::lightmap::{self, AtlasSize, LightmapOptions};
use twopass::{Settings, Solution};

const INTENSITY: f32 = 10.0;
const HEIGHT: f32 = 1.0;

/// The plane's light-map UV at (x, z): the map the file is written with.
fn map(x: f32, z: f32) -> [f32; 2] {
    [0.1 + 0.8 * (x + 2.0) / 4.0, 0.2 + 0.6 * (z + 2.0) / 4.0]
}

/// Its inverse: the plane point (x, z) of UV `uv`.
fn unmap(uv: [f32; 2]) -> (f32, f32) {
    (
        (uv[0] - 0.1) / 0.8 * 4.0 - 2.0,
        (uv[1] - 0.2) / 0.6 * 4.0 - 2.0,
    )
}

/// Writes `plane.gltf` (and its `plane.bin`) in `dir`: the plane, facing
/// up, with `TEXCOORD_1` from `uv1` at each corner, and the point light.
fn write_plane(dir: &Path, uv1: impl Fn(usize, f32, f32) -> [f32; 2]) -> PathBuf {
    let corners = [
        [-2.0f32, 0.0, -2.0],
        [-2.0, 0.0, 2.0],
        [2.0, 0.0, 2.0],
        [2.0, 0.0, -2.0],
    ];
    let mut bin: Vec<u8> = Vec::new();
    for c in corners {
        c.iter().for_each(|v| bin.extend(v.to_le_bytes()));
    }
    for _ in corners {
        [0.0f32, 1.0, 0.0]
            .iter()
            .for_each(|v| bin.extend(v.to_le_bytes()));
    }
    for (i, c) in corners.iter().enumerate() {
        uv1(i, c[0], c[2])
            .iter()
            .for_each(|v| bin.extend(v.to_le_bytes()));
    }
    for i in [0u16, 1, 2, 0, 2, 3] {
        bin.extend(i.to_le_bytes());
    }
    std::fs::write(dir.join("plane.bin"), &bin).unwrap();
    let doc = serde_json::json!({
        "asset": { "version": "2.0" },
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": { "KHR_lights_punctual": { "lights": [
            { "type": "point", "intensity": INTENSITY * 683.0 }
        ] } },
        "scene": 0,
        "scenes": [{ "nodes": [0, 1] }],
        "nodes": [
            { "mesh": 0, "name": "floor" },
            { "translation": [0.0, HEIGHT, 0.0],
              "extensions": { "KHR_lights_punctual": { "light": 0 } } }
        ],
        "materials": [{ "pbrMetallicRoughness": {
            "baseColorFactor": [0.5, 0.5, 0.5, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0
        } }],
        "meshes": [{ "name": "floor", "primitives": [{
            "attributes": { "POSITION": 0, "NORMAL": 1, "TEXCOORD_1": 2 },
            "indices": 3, "material": 0
        }] }],
        "buffers": [{ "uri": "plane.bin", "byteLength": bin.len() }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 48 },
            { "buffer": 0, "byteOffset": 48, "byteLength": 48 },
            { "buffer": 0, "byteOffset": 96, "byteLength": 32 },
            { "buffer": 0, "byteOffset": 128, "byteLength": 12 }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
              "min": [-2.0, 0.0, -2.0], "max": [2.0, 0.0, 2.0] },
            { "bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3" },
            { "bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2" },
            { "bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR" }
        ]
    });
    let path = dir.join("plane.gltf");
    std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    path
}

fn solve(path: &Path) -> Solution {
    let (scene, _) = twopass::scene::gltf::load(path).unwrap();
    Solution::compute(&scene, &Settings::default(), &Silent).unwrap()
}

fn twopass(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_twopass"))
        .args(args)
        .output()
        .unwrap()
}

/// The light map of the plane is its input's UVs, each texel the closed
/// form at the point they put there.
#[test]
fn an_input_texcoord_1_is_the_atlas_and_its_texels_are_the_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let s = solve(&write_plane(dir.path(), |_, x, z| map(x, z)));
    let side = 64u32;
    let options = LightmapOptions {
        size: AtlasSize::Side(side),
        samples: 1,
        ..Default::default()
    };
    let lm = lightmap::bake(&s, &options, &Silent).unwrap();
    assert!(lm.atlas.input.is_some(), "the input's UVs are the atlas");
    assert_eq!(lm.atlas.overlapping_texels, 0);
    let px = lm.irradiance[0].pixels();
    let (mut worst, mut n) = (0f32, 0);
    for y in 0..side {
        for x in 0..side {
            let uv = [
                (x as f32 + 0.5) / side as f32,
                (y as f32 + 0.5) / side as f32,
            ];
            let (wx, wz) = unmap(uv);
            if wx.abs() >= 2.0 || wz.abs() >= 2.0 {
                continue;
            }
            let r2 = wx * wx + wz * wz + HEIGHT * HEIGHT;
            let cos = HEIGHT / r2.sqrt();
            let want = INTENSITY * cos.powi(3) / (std::f32::consts::PI * HEIGHT * HEIGHT);
            let got = px[(y * side + x) as usize];
            for c in 0..3 {
                worst = worst.max((got.0[c] - want).abs() / want);
            }
            n += 1;
        }
    }
    eprintln!("{n} texels on the plane: worst relative error {worst:.2e}");
    // 0.8 x 0.6 of the page's texels lie on the plane.
    assert!(n as f32 >= 0.45 * (side * side) as f32, "{n}");
    assert!(worst <= 2e-3, "{worst}");
    // Every baked vertex carries the input's map.
    for o in &lm.baked.objects {
        for p in &o.primitives {
            assert_eq!(p.uv1.len(), p.positions.len());
            for (q, uv) in p.positions.iter().zip(&p.uv1) {
                let want = map(q[0], q[2]);
                assert!(
                    (uv[0] - want[0]).abs() <= 1e-6 && (uv[1] - want[1]).abs() <= 1e-6,
                    "{q:?}: {uv:?} against {want:?}"
                );
            }
        }
    }
}

/// The CLI: the GLB's `TEXCOORD_1` is the input's and the summary says so;
/// `--rechart` charts anew; UVs outside [0, 1] are refused naming the file
/// and leave no output; overlapping UVs are baked with a counted warning.
#[test]
fn the_bake_command_keeps_refuses_or_warns_about_an_input_texcoord_1() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let input = write_plane(d, |_, x, z| map(x, z));
    let bake = |input: &Path, out: &Path, extra: &[&str]| {
        let mut a: Vec<&std::ffi::OsStr> = vec![
            "bake".as_ref(),
            input.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
            "--lightmap".as_ref(),
            "64".as_ref(),
        ];
        a.extend(extra.iter().map(|s| std::ffi::OsStr::new(*s)));
        twopass(&a)
    };
    let uv1_of = |glb: &Path| -> Vec<([f32; 3], [f32; 2])> {
        let g = gltf::Gltf::open(glb).unwrap();
        let blob = g.blob.clone().expect("a GLB's binary chunk");
        let mut out = Vec::new();
        for m in g.document.meshes() {
            for p in m.primitives() {
                let r = p.reader(|_| Some(blob.as_slice()));
                let uv: Vec<[f32; 2]> = r.read_tex_coords(1).unwrap().into_f32().collect();
                out.extend(r.read_positions().unwrap().zip(uv));
            }
        }
        out
    };
    let kept = d.join("kept.glb");
    let o = bake(&input, &kept, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("the input's own TEXCOORD_1"), "{err}");
    let uvs = uv1_of(&kept);
    assert!(!uvs.is_empty());
    for (q, uv) in &uvs {
        let want = map(q[0], q[2]);
        assert!(
            (uv[0] - want[0]).abs() <= 1e-6 && (uv[1] - want[1]).abs() <= 1e-6,
            "{q:?}: {uv:?} against {want:?}"
        );
    }
    let charted = d.join("charted.glb");
    let o = bake(&input, &charted, &["--rechart"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("charted and packed"), "{err}");
    let moved = uv1_of(&charted).iter().any(|(q, uv)| {
        let want = map(q[0], q[2]);
        (uv[0] - want[0]).abs() > 1e-3 || (uv[1] - want[1]).abs() > 1e-3
    });
    assert!(moved, "--rechart makes its own UVs");

    let bad = tempfile::tempdir().unwrap();
    let outside = write_plane(bad.path(), |i, x, z| {
        let uv = map(x, z);
        if i == 2 {
            [1.5, uv[1]]
        } else {
            uv
        }
    });
    let out = bad.path().join("out.glb");
    let o = bake(&outside, &out, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "UVs outside [0, 1] are refused");
    assert!(
        err.contains("plane.gltf") && err.contains("[0, 1]"),
        "{err}"
    );
    assert!(err.contains("--rechart"), "{err}");
    assert!(!out.exists(), "no partial output");
    let o = bake(&outside, &out, &["--rechart"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let over = tempfile::tempdir().unwrap();
    // Both triangles on one UV triangle: corner 3 takes corner 1's UV, so
    // the second triangle (0, 2, 3) covers what the first (0, 1, 2) does.
    let overlapping = write_plane(
        over.path(),
        |i, x, z| {
            if i == 3 {
                map(-2.0, 2.0)
            } else {
                map(x, z)
            }
        },
    );
    let out = over.path().join("out.glb");
    let o = bake(&overlapping, &out, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("overlaps itself at") && err.contains("plane.gltf"),
        "{err}"
    );
}
