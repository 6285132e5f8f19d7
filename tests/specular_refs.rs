//! Specular transport against Mitsuba 3 (issue 12): the example scenes,
//! rendered by `bench/mitsuba/mitsuba_specular.py` (commands and versions
//! in `tests/data/mirror_room/README.md` and
//! `tests/data/glass_spheres/README.md`), compared with both of our
//! renderers at 64 x 64 (the figures: `common::refs`).

mod common;

use std::path::Path;

use common::refs::{self, check, rect_in, sym, Bounds};
use twopass::base::image::masked_mean;
use twopass::Image;

const RES: u32 = 64;

/// Pixels of rows `y0..y1`, columns `x0..x1` at RES x RES.
fn rect(x0: u32, x1: u32, y0: u32, y1: u32) -> Vec<bool> {
    rect_in(RES, RES, x0, x1, y0, y1)
}

/// Both renders of `examples/<name>/scene.toml` at RES x RES.
fn renders(name: &str, spp: u32, edit: impl Fn(String) -> String + Copy) -> (Image, Image) {
    refs::renders(&format!("{name}/scene.toml"), (RES, RES), spp, edit)
}

/// The two-pass render of `examples/<name>/scene.toml` at RES x RES.
fn two_pass(name: &str, edit: impl Fn(String) -> String) -> Image {
    refs::two_pass(&format!("{name}/scene.toml"), (RES, RES), edit)
}

/// The mirror room (examples/mirror-room: the Cornell box with a mirror
/// kd 0.05 + ks 0.9, spread 0, on its back wall) against Mitsuba 3
/// (`tests/data/mirror_room/reference.exr`, 32768 spp; the mirror a
/// `blendbsdf` of `diffuse` and a Fresnel-free `conductor` summing to
/// exactly kd Lambert + ks mirror). An ideal mirror has no lobe shape, so
/// this checks the mirror transport of both renderers (the postprocess's
/// mirror rays, the preprocess's mirror windows; the path tracer's
/// specular bounce) against an independent renderer.
///
/// Regions (rows, columns at 64 x 64): the mirror clear of the blocks,
/// the red wall's lower part beside the tall block (which the mirror's
/// light doubles: Mitsuba's image with and without ks), the short
/// block's top (likewise +90 %), the floor's bottom rows.
/// - Two-pass (the scene file's settings): clamped relative RMSE below
///   7 % (measured 5.0 %), binned L1 below 2 % (1.1 %), regions within
///   2 / 8 / 3 / 5 % (measured +0.6, +5.2, -1.2, +3.2 % at worst; the
///   plain box's floor and walls show the same +2 to +5 %: the method's
///   bias at these mesh sizes, not the mirror's).
/// - Path tracer at 1024 spp: RMSE below 16 % (10.5 %: its noise, mostly
///   the light that reaches a wall through the mirror, a caustic path it
///   finds only by chance), L1 below 2 % (0.87 %), regions within 9 / 15
///   / 6 / 1 % (measured 5.7, 11.6, 2.4, 0.41 %).
/// - The mirror's light alone (each image less the same scene with ks 0,
///   Mitsuba's `no_specular.exr`, 16384 spp) on the red wall and the block
///   top: the two-pass within 6 % of Mitsuba's (measured 3.3 % at worst),
///   the path tracer within 20 % (15.9 %, the blue band on the red wall,
///   its caustic noise).
#[test]
fn mirror_room_matches_mitsuba() {
    let dir = common::data("mirror_room");
    let reference = Image::read(&dir.join("reference.exr")).unwrap();
    let info = common::json("mirror_room/reference.json");
    let noise = info["noise_clamped_abs"].as_f64().unwrap();
    let (tp, pt) = renders("mirror-room", 1024, |t| t);
    let regions = [
        ("mirror", rect(33, 44, 22, 34)),
        ("red wall in the mirror's light", rect(10, 18, 44, 54)),
        ("short block top", rect(34, 44, 38, 42)),
        ("floor", rect(4, 60, 60, 63)),
    ];
    let mut failures = Vec::new();
    for (label, img, b) in [
        (
            "mirror-room two-pass",
            &tp,
            Bounds {
                rmse: 0.07,
                l1: 0.02,
                regions: sym(&[0.02, 0.08, 0.03, 0.05]),
            },
        ),
        (
            "mirror-room path tracer",
            &pt,
            Bounds {
                rmse: 0.16,
                l1: 0.02,
                regions: sym(&[0.09, 0.15, 0.06, 0.01]),
            },
        ),
    ] {
        if let Err(e) = check(label, img, &reference, noise, &regions, &b) {
            failures.push(e);
        }
    }
    // The mirror's light alone: each renderer's block front less the
    // same without the mirror's ks, against Mitsuba's likewise
    // (no_specular.exr: --no-specular).
    let plain = Image::read(&dir.join("no_specular.exr")).unwrap();
    let (tp0, pt0) = renders("mirror-room", 1024, |t| t.replace("ks = 0.9", "ks = 0.0"));
    let front = &regions[1].1;
    let top = &regions[2].1;
    let gain = |full: &Image, without: &Image, m: &[bool]| {
        let (a, b) = (masked_mean(full, m), masked_mean(without, m));
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    };
    for (label, full, without, bound) in [
        ("two-pass", &tp, &tp0, 0.06),
        ("path tracer", &pt, &pt0, 0.2),
    ] {
        for (name, m) in [("red wall", front), ("block top", top)] {
            let theirs = gain(&reference, &plain, m);
            let ours = gain(full, without, m);
            let r: Vec<f64> = ours.iter().zip(&theirs).map(|(a, b)| a / b - 1.0).collect();
            let line =
                format!("{label}: the mirror's light on the {name}, ours / theirs - 1: {r:+.4?}");
            eprintln!("{line}");
            if r.iter().any(|d| d.abs() >= bound) {
                failures.push(line);
            }
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// The glass spheres (examples/glass-spheres: a dielectric sphere of index
/// 1.5 and a mirror sphere kd 0.02 + ks 0.9 in the Cornell box; both UV
/// meshes of 16 x 24 with exact vertex normals, written for Mitsuba as the
/// same mesh) against Mitsuba 3 (`tests/data/glass_spheres/reference.exr`,
/// 16384 spp; `dielectric` int_ior 1.5, the mirror as in the mirror room).
///
/// Regions (rows, columns at 64 x 64): the glass sphere's inside, the
/// mirror sphere's inside, the caustic under the glass sphere, the walls
/// and ceiling above the spheres (rows 2..34), the floor's left corner.
/// - Path tracer at 1024 spp: clamped relative RMSE below 16 % (measured
///   11.3 %, its noise: the caustic), binned L1 below 2 % (1.0 %), regions
///   within 3 / 4 / 5 / 1 / 1.5 % (measured 0.37, 2.0, 1.9, 0.05, 0.54 %).
/// - Two-pass (the scene file's settings): the method's known bias, bounded
///   from both sides. Its preprocess treats the curved specular objects as
///   opaque (no light through the glass, none off the mirror ball:
///   specular-to-diffuse transfer only through planar mirrors), so it
///   shows the glass sphere's shadow where the caustic is (measured -94 %
///   there: bound [-100 %, -85 %]), the room darker by the light the spheres
///   pass or reflect onto it (walls and ceiling -2.5 to -4.6 %, bound
///   [-8 %, 0]; the ceiling alone -20 to -40 % pixel by pixel; the
///   floor's corner -6 to -10 %, bound [-15 %, -2 %]), and the glass
///   sphere, which shows that darker room and the shadow, -12 to -14 %
///   (bound [-20 %, -5 %]); the mirror ball -1.6 to -5.5 % (bound
///   [-10 %, +2 %]). Binned L1 below 12 % (measured 8.9 %); the clamped
///   RMSE (54 %, the missing caustic) is not bounded.
#[test]
fn glass_spheres_match_mitsuba() {
    let dir = common::data("glass_spheres");
    let reference = Image::read(&dir.join("reference.exr")).unwrap();
    let info = common::json("glass_spheres/reference.json");
    let noise = info["noise_clamped_abs"].as_f64().unwrap();
    let (tp, pt) = renders("glass-spheres", 1024, |t| t);
    let regions = [
        ("glass", rect(36, 49, 41, 54)),
        ("mirror ball", rect(18, 30, 40, 50)),
        ("caustic", rect(39, 46, 56, 60)),
        ("walls", rect(2, 62, 2, 34)),
        ("floor corner", rect(2, 16, 54, 63)),
    ];
    let mut failures = Vec::new();
    for (label, img, b) in [
        (
            "glass-spheres two-pass",
            &tp,
            Bounds {
                rmse: f64::INFINITY,
                l1: 0.12,
                regions: vec![
                    (-0.20, -0.05),
                    (-0.10, 0.02),
                    (-1.0, -0.85),
                    (-0.08, 0.0),
                    (-0.15, -0.02),
                ],
            },
        ),
        (
            "glass-spheres path tracer",
            &pt,
            Bounds {
                rmse: 0.16,
                l1: 0.02,
                regions: sym(&[0.03, 0.04, 0.05, 0.01, 0.015]),
            },
        ),
    ] {
        if let Err(e) = check(label, img, &reference, noise, &regions, &b) {
            failures.push(e);
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// The glossy Cornell box and both references with the floor's glossy
/// part alone: (two-pass, path tracer, two-pass with ks 0, path tracer
/// with ks 0, reference, reference with ks 0, reference noise).
fn glossy_renders() -> [Image; 6] {
    let dir = common::data("glossy_cornell");
    let reference = Image::read(&dir.join("reference.exr")).unwrap();
    let plain = Image::read(&dir.join("no_specular.exr")).unwrap();
    let (tp, pt) = renders("glossy-cornell", 1024, |t| t);
    let (tp0, pt0) = renders("glossy-cornell", 1024, |t| {
        t.replace("ks = 0.5", "ks = 0.0")
    });
    [tp, pt, tp0, pt0, reference, plain]
}

fn glossy_regions() -> [(&'static str, Vec<bool>); 3] {
    [
        ("floor front", rect(4, 60, 50, 63)),
        ("floor back", rect(4, 60, 44, 50)),
        ("walls", rect(2, 62, 2, 34)),
    ]
}

/// Region mean of `full - without` over `other_full - other_without`,
/// less 1, per band.
fn gain_ratio(ours: (&Image, &Image), theirs: (&Image, &Image), m: &[bool]) -> Vec<f64> {
    let g = |a: &Image, b: &Image| {
        let (a, b) = (masked_mean(a, m), masked_mean(b, m));
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    };
    let (a, b) = (g(ours.0, ours.1), g(theirs.0, theirs.1));
    a.iter().zip(&b).map(|(a, b)| a / b - 1.0).collect()
}

/// The glossy Cornell box (examples/glossy-cornell: a polished floor, kd
/// (0.36, 0.35, 0.34) + ks 0.5, spread 0.16, N 866) against Mitsuba 3
/// (`tests/data/glossy_cornell/reference.exr`, 8192 spp). No Mitsuba BSDF
/// has our lobe (cos^N truncated to a cone, the cosine to the normal held
/// constant over it), and a different lobe (roughplastic, a microfacet
/// model) would make any difference unreadable; so the reference uses
/// `twopass_lobe`, a Python BSDF in the script written from the lobe's
/// definition in docs/architecture.md, not from src/scene/lobe.rs. The floor's
/// glossy part alone is each image less the same scene with ks 0 (Mitsuba's
/// `no_specular.exr`, 8192 spp).
///
/// Regions: the floor's front rows 50..63, its back rows 44..50 (both
/// with the blocks' feet), the walls and ceiling rows 2..34.
/// - Path tracer at 1024 spp: clamped relative RMSE below 14 % (measured
///   8.2 %, its noise), binned L1 below 2 % (0.75 %), regions within 2 / 5
///   / 1 % (1.4, 1.5, 0.02 %); the floor's glossy part within 5 % (front,
///   4.1 %, the difference of two 1024-spp images) and 20 % (back, 7.9 %:
///   few pixels, the lobe's noise).
/// - Two-pass with ks 0 (the diffuse part): the floor within 4 % (measured
///   +2.0 %); with ks 0.5 the walls within 4 % (-2.6 %: the preprocess has
///   no glossy-to-diffuse transfer). Its glossy part is checked against a
///   reference without that transfer, and the transfer's share bounded, in
///   `glossy_floor_two_pass_reflection_matches_mitsuba_without_transfer`.
#[test]
fn glossy_cornell_box_matches_mitsuba() {
    let [tp, pt, tp0, pt0, reference, plain] = glossy_renders();
    let info = common::json("glossy_cornell/reference.json");
    let noise = info["noise_clamped_abs"].as_f64().unwrap();
    let regions = glossy_regions();
    let mut failures = Vec::new();
    let b = Bounds {
        rmse: 0.14,
        l1: 0.02,
        regions: sym(&[0.02, 0.05, 0.01]),
    };
    if let Err(e) = check(
        "glossy-cornell path tracer",
        &pt,
        &reference,
        noise,
        &regions,
        &b,
    ) {
        failures.push(e);
    }
    for ((name, m), bound) in regions[..2].iter().zip([0.05, 0.2]) {
        let r = gain_ratio((&pt, &pt0), (&reference, &plain), m);
        let line = format!("path tracer: the {name}'s glossy part, ours / theirs - 1: {r:+.4?}");
        eprintln!("{line}");
        if r.iter().any(|d| d.abs() >= bound) {
            failures.push(line);
        }
    }
    let b = Bounds {
        rmse: f64::INFINITY,
        l1: f64::INFINITY,
        regions: sym(&[0.04, 0.04]),
    };
    if let Err(e) = check(
        "glossy-cornell two-pass ks 0",
        &tp0,
        &plain,
        0.0,
        &regions[..2],
        &b,
    ) {
        failures.push(e);
    }
    let b = Bounds {
        rmse: f64::INFINITY,
        l1: f64::INFINITY,
        regions: sym(&[0.04]),
    };
    if let Err(e) = check(
        "glossy-cornell two-pass",
        &tp,
        &reference,
        noise,
        &regions[2..],
        &b,
    ) {
        failures.push(e);
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// The two-pass method's glossy reflection on the polished floor (its image
/// less the same with ks 0) against Mitsuba's without glossy-to-diffuse
/// transfer (`tests/data/glossy_cornell/glossy_no_transfer.exr`, 32768
/// spp, `bench/mitsuba/mitsuba_first_glossy.py`): at each camera ray that
/// meets the floor, ks times the radiance along one direction of the
/// documented lobe in Mitsuba's own solution of the ks-0 scene. That is
/// what the postprocess computes from its radiosity, which has no light
/// reflected by the glossy floor onto the other surfaces (the preprocess
/// treats a glossy surface as kd Lambert; only planar mirrors of spread
/// up to `mirror_spread`, 0 by default, pass light on: `mesh::windows`).
///
/// No postprocess defect remains: the earlier -34 to -44 % against the
/// full reference is the transfer (bounded below), and against this
/// reference the postprocess reflects what its radiosity holds:
/// - The floor's pixels (where this reference is lit: the floor between
///   the blocks' feet and the camera), those left of the short block
///   (columns < 32: the red wall, the tall block, the back wall) and those
///   right of it (columns >= 48: the green wall): within 5 % in every band
///   (measured +2.3 to +3.1 %, +1.6 to +2.5 %, +0.9 to +1.0 %).
/// - In front of the short block (columns 32..48) the floor reflects the
///   block's base, which the radiosity makes too bright (no contact shadow
///   at this mesh: the two-pass's ks-0 image is +34 to +71 % of Mitsuba's
///   on the block's face at rows 56..60, the method's diffuse bias, not
///   the postprocess's); the glossy part there is +42 to +86 %, which is
///   that excess carried over: (1 + glossy) / (1 + base) - 1 within 15 %
///   (measured +1.9 to +9.0 %), the base's excess above 20 %.
/// - The method's known bias, bounded from both sides: Mitsuba's full
///   glossy part (`reference.exr` less `no_specular.exr`) is larger by the
///   glossy-to-diffuse transfer (the back wall and the blocks lit by the
///   floor's reflection of the lamp), so on the floor's pixels the
///   two-pass's glossy part is -27 to -34 % of it (bound [-45 %, -18 %];
///   -34 to -44 % over rows 50..63 with the blocks' faces); on rows 44..50
///   (the back wall and the blocks' faces above the floor's back edge, row
///   50.0) the two-pass adds nothing (its full and ks-0 images within
///   0.5 %; measured equal) where Mitsuba's ks adds about 24 %: the
///   two-pass is -17 to -20 % of Mitsuba's full image there (bound
///   [-30 %, -12 %]; with ks 0 both agree within 1.1 %).
#[test]
fn glossy_floor_two_pass_reflection_matches_mitsuba_without_transfer() {
    let dir = common::data("glossy_cornell");
    let reference = Image::read(&dir.join("reference.exr")).unwrap();
    let plain = Image::read(&dir.join("no_specular.exr")).unwrap();
    let glossy = Image::read(&dir.join("glossy_no_transfer.exr")).unwrap();
    let tp = two_pass("glossy-cornell", |t| t);
    let tp0 = two_pass("glossy-cornell", |t| t.replace("ks = 0.5", "ks = 0.0"));
    let floor: Vec<bool> = (0..RES * RES)
        .map(|i| glossy.get(i % RES, i / RES).0.iter().all(|&c| c > 0.0))
        .collect();
    // The floor's pixels in columns x0..x1.
    let cols = |x0: u32, x1: u32| -> Vec<bool> {
        (0..RES * RES)
            .map(|i| floor[i as usize] && (x0..x1).contains(&(i % RES)))
            .collect()
    };
    let mean_diff = |a: &Image, b: &Image, m: &[bool]| {
        let (a, b) = (masked_mean(a, m), masked_mean(b, m));
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    };
    let ratio = |ours: [f64; 3], theirs: [f64; 3]| -> Vec<f64> {
        ours.iter().zip(&theirs).map(|(a, b)| a / b - 1.0).collect()
    };
    let mut failures = Vec::new();
    let mut report = |line: String, ok: bool| {
        eprintln!("{line}");
        if !ok {
            failures.push(line);
        }
    };
    for (name, m) in [
        ("floor", floor.clone()),
        ("floor left of the short block", cols(0, 32)),
        ("floor right of the short block", cols(48, RES)),
    ] {
        let r = ratio(mean_diff(&tp, &tp0, &m), masked_mean(&glossy, &m));
        report(
            format!("two-pass: the {name}: glossy part / Mitsuba's without transfer - 1: {r:+.4?}"),
            r.iter().all(|d| d.abs() < 0.05),
        );
    }
    // In front of the short block the floor reflects the block's base,
    // which the radiosity solution makes too bright (no contact shadow at
    // this mesh): the glossy part must carry that excess, no more.
    let base: Vec<bool> = rect(32, 46, 56, 60)
        .iter()
        .zip(&floor)
        .map(|(&r, &f)| r && !f)
        .collect();
    let excess = ratio(masked_mean(&tp0, &base), masked_mean(&plain, &base));
    let front = ratio(
        mean_diff(&tp, &tp0, &cols(32, 48)),
        masked_mean(&glossy, &cols(32, 48)),
    );
    let carried: Vec<f64> = front
        .iter()
        .zip(&excess)
        .map(|(f, e)| (1.0 + f) / (1.0 + e) - 1.0)
        .collect();
    report(
        format!(
            "two-pass: the floor in front of the short block: glossy part / Mitsuba's without \
             transfer - 1: {front:+.4?}; the block's base (ks 0) / Mitsuba's - 1: {excess:+.4?}; \
             the reflection's excess over the base's: {carried:+.4?}"
        ),
        excess.iter().all(|e| *e > 0.2) && carried.iter().all(|d| d.abs() < 0.15),
    );
    // The known bias: Mitsuba's glossy part with the transfer.
    let r = ratio(
        mean_diff(&tp, &tp0, &floor),
        mean_diff(&reference, &plain, &floor),
    );
    report(
        format!("two-pass: the floor's glossy part / Mitsuba's with the transfer - 1: {r:+.4?}"),
        r.iter().all(|d| (-0.45..-0.18).contains(d)),
    );
    let above = rect(4, 60, 44, 50);
    let own = ratio(masked_mean(&tp, &above), masked_mean(&tp0, &above));
    report(
        format!("two-pass: rows 44..50 with ks 0.5 / with ks 0 - 1: {own:+.4?}"),
        own.iter().all(|d| d.abs() < 0.005),
    );
    let r = ratio(masked_mean(&tp, &above), masked_mean(&reference, &above));
    report(
        format!("two-pass: rows 44..50 / Mitsuba's - 1: {r:+.4?}"),
        r.iter().all(|d| (-0.3..-0.12).contains(d)),
    );
    let r = ratio(masked_mean(&tp0, &above), masked_mean(&plain, &above));
    eprintln!("two-pass with ks 0: rows 44..50 / Mitsuba's with ks 0 - 1: {r:+.4?}");
    if !failures.is_empty() {
        let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/test-evidence");
        std::fs::create_dir_all(&out).unwrap();
        tp.write(&out.join("glossy-floor-two-pass.exr"), 0.0)
            .unwrap();
        tp0.write(&out.join("glossy-floor-two-pass-ks0.exr"), 0.0)
            .unwrap();
    }
    assert!(failures.is_empty(), "{failures:?}");
}
