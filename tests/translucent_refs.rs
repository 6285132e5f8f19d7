//! Translucent sheets against Mitsuba 3 (issue 12): examples/glass (the
//! paper's Figure 8: an opal pane, kd 0.15 + td 0.75; a frosted pane and
//! a nearly clear one, thin, kd 0.02 + tf 0.9 with transmission spreads
//! 0.79 and 0.16; a lamp on the camera's side, a striped back wall and an
//! orange ball behind them), rendered at 96 x 64 by
//! `bench/mitsuba/mitsuba_specular.py` with `twopass_sheet`, a Mitsuba BSDF
//! written in Python from the documented model (docs/scene-format.md,
//! "Translucency" and the `thin` sheet; the lobe of docs/architecture.md
//! about the straight-through direction), and by
//! `bench/mitsuba/mitsuba_first_glossy.py` for the panes' transmission
//! without the transfer the preprocess lacks; and examples/glass/etched.toml
//! (Figure 9: one pane whose spread comes from the `rings` translucency
//! map). Commands, times and noise:
//! `tests/data/glass/README.md`; the figures: `common::refs`.

mod common;

use common::refs::{self, check, rect_in, sym, Bounds};
use twopass::base::image::masked_mean;
use twopass::Image;

const SIZE: (u32, u32) = (96, 64);

fn rect(x0: u32, x1: u32, y0: u32, y1: u32) -> Vec<bool> {
    rect_in(SIZE.0, SIZE.1, x0, x1, y0, y1)
}

/// The image regions: the three panes (inside their edges), the floor in
/// front of them, the walls and ceiling above them.
fn regions() -> [(&'static str, Vec<bool>); 5] {
    [
        ("opal", rect(6, 28, 10, 45)),
        ("frosted", rect(37, 59, 10, 45)),
        ("clear", rect(68, 90, 10, 45)),
        ("floor", rect(0, 96, 54, 64)),
        ("above", rect(4, 92, 0, 6)),
    ]
}

/// The scene without the sheets' specular transmission (tf 0 on the
/// frosted and clear panes): what the two-pass preprocess sees of them.
fn no_tf(text: String) -> String {
    let out = text.replace("tf = 0.9", "tf = 0.0");
    assert_ne!(out, text);
    out
}

/// Both renderers against Mitsuba's image of the scene
/// (`tests/data/glass/reference.exr`, 16384 spp).
/// - Path tracer at 1024 spp: clamped relative RMSE below 11 % (measured
///   7.9 %, its noise), binned L1 below 2.5 % (1.55 %), every region within
///   1.5 % (0.77 % at worst): the path tracer's sheet (kd both faces, td
///   Lambert through, tf along the lobe about the straight-through
///   direction) and `twopass_sheet`, written apart, agree.
/// - Two-pass (the scene file's settings): the method's known bias,
///   bounded from both sides. Its preprocess passes light through a thin
///   sheet only where it is a clear filter (transmission spread up to
///   `mirror_spread`, 0 by default: `mesh::windows`), so the frosted and
///   the clear pane are opaque there (their tf lost) and the room behind
///   them is lit only over and beside the panes: the walls and ceiling
///   above the panes -33 to -34 % (bound [-42 %, -25 %]), the panes, which
///   show that darker room, frosted -30 to -38 % ([-45 %, -22 %]), clear
///   -32 % ([-40 %, -24 %]), the opal pane, whose td carries the back
///   room's light, -16 to -18 % ([-25 %, -10 %]), the floor in front -6 %
///   ([-10 %, -3 %]); binned L1 below 28 % (21.9 %); the RMSE (27 %) is
///   not bounded. `glass_panes_two_pass_without_transfer` shows that this
///   is all of it.
#[test]
fn glass_panes_match_mitsuba() {
    let failures = full(
        "glass/scene",
        "reference",
        &regions(),
        Bounds {
            rmse: 0.11,
            l1: 0.025,
            regions: sym(&[0.015; 5]),
        },
        Bounds {
            rmse: f64::INFINITY,
            l1: 0.28,
            regions: vec![
                (-0.25, -0.10),
                (-0.45, -0.22),
                (-0.40, -0.24),
                (-0.10, -0.03),
                (-0.42, -0.25),
            ],
        },
    );
    assert!(failures.is_empty(), "{failures:?}");
}

/// "glass/etched" as "glass etched" (evidence files are named by labels).
fn label(scene: &str) -> String {
    scene.replace('/', " ")
}

/// `examples/<scene>.toml`'s two renders against Mitsuba's
/// `tests/data/glass/<reference>.exr` (path tracer at 1024 spp): the
/// failed bounds' lines.
fn full(
    scene: &str,
    reference: &str,
    regions: &[(&str, Vec<bool>)],
    pt_bounds: Bounds,
    tp_bounds: Bounds,
) -> Vec<String> {
    let dir = common::data("glass");
    let image = Image::read(&dir.join(format!("{reference}.exr"))).unwrap();
    let info = common::json(&format!("glass/{reference}.json"));
    let noise = info["noise_clamped_abs"].as_f64().unwrap();
    let (tp, pt) = refs::renders(&format!("{scene}.toml"), SIZE, 1024, |t| t);
    let mut failures = Vec::new();
    for (label, img, b) in [
        (format!("{} path tracer", label(scene)), &pt, pt_bounds),
        (format!("{} two-pass", label(scene)), &tp, tp_bounds),
    ] {
        if let Err(e) = check(&label, img, &image, noise, regions, &b) {
            failures.push(e);
        }
    }
    failures
}

/// The two-pass method without the transfer its preprocess lacks:
/// - With tf 0 on the frosted and clear panes (the scene as its
///   preprocess sees it) against Mitsuba's the same (`no_specular.exr`,
///   16384 spp): the radiosity solution, the opal pane's translucency
///   (B = E + kd H_front + td H_back) included, within 3 % on every region
///   (measured -0.15 % on the opal pane, +1.8 % at worst: above the
///   panes), clamped relative RMSE below 8 % (6.1 %: the mesh's Gouraud
///   shading at the panes' and stripes' edges), binned L1 below 2.5 %
///   (1.35 %).
/// - The panes' transmission (the image less the tf-0 image) against
///   Mitsuba's transmission of its tf-0 solution through the same lobe
///   (`transmission_no_transfer.exr`, 8192 spp,
///   `bench/mitsuba/mitsuba_first_glossy.py`: tf times the tf-0 scene's
///   radiance along one lobe direction about the straight-through one per
///   camera ray meeting a pane), over each pane's pixels: the mean within
///   5 % (measured -2.3 to -2.9 % frosted, -1.1 to -1.3 % clear), the
///   pixel-by-pixel relative L1 below 4.5 % (3.6 %, 3.4 %; the reference's
///   own noise is 1.4 % a pixel). What that catches: the clear pane's
///   spread 0.16 rendered as 0.25 gives 5.1 %; the frosted pane's
///   background is too smooth at 96 x 64 for its spread (0.79 as 0.6:
///   4.05 %) to show.
#[test]
fn glass_panes_two_pass_without_transfer() {
    let regions = regions();
    let failures = without_transfer(
        "glass/scene",
        "",
        &regions,
        &regions[1..3],
        Bounds {
            rmse: 0.08,
            l1: 0.025,
            regions: sym(&[0.03; 5]),
        },
        (0.05, 0.045),
    );
    assert!(failures.is_empty(), "{failures:?}");
}

/// `examples/<scene>.toml`'s two-pass render with the sheets' tf 0 against
/// Mitsuba's `<prefix>no_specular.exr` (`plain` bounds), and its sheets'
/// transmission (the render less that one) on the pixels of each of
/// `panes` (if any) where Mitsuba's `<prefix>transmission_no_transfer.exr` is lit:
/// the mean ratio less 1 below `bound.0` in every band, the pixel-by-pixel
/// relative L1 below `bound.1`. The failed bounds' lines.
fn without_transfer(
    scene: &str,
    prefix: &str,
    regions: &[(&str, Vec<bool>)],
    panes: &[(&str, Vec<bool>)],
    plain_bounds: Bounds,
    bound: (f64, f64),
) -> Vec<String> {
    let dir = common::data("glass");
    let plain = Image::read(&dir.join(format!("{prefix}no_specular.exr"))).unwrap();
    let info = common::json(&format!("glass/{prefix}no_specular.json"));
    let noise = info["noise_clamped_abs"].as_f64().unwrap();
    let file = format!("{scene}.toml");
    let tp = refs::two_pass(&file, SIZE, |t| t);
    let tp0 = refs::two_pass(&file, SIZE, no_tf);
    let mut failures = Vec::new();
    let tf0 = format!("{} two-pass tf 0", label(scene));
    if let Err(e) = check(&tf0, &tp0, &plain, noise, regions, &plain_bounds) {
        failures.push(e);
    }
    if panes.is_empty() {
        return failures;
    }
    let glossy = Image::read(&dir.join(format!("{prefix}transmission_no_transfer.exr"))).unwrap();
    let (w, h) = SIZE;
    for (name, region) in panes {
        let m: Vec<bool> = (0..w * h)
            .map(|i| region[i as usize] && glossy.get(i % w, i / w).0.iter().all(|&c| c > 0.0))
            .collect();
        let (a, a0, g) = (
            masked_mean(&tp, &m),
            masked_mean(&tp0, &m),
            masked_mean(&glossy, &m),
        );
        let r: Vec<f64> = (0..3).map(|c| (a[c] - a0[c]) / g[c] - 1.0).collect();
        // Pixel by pixel: the blur's shape (a wrong spread moves light
        // between the ball's and the stripes' pixels and the wall's).
        let (mut diff, mut total) = (0.0, 0.0);
        for i in (0..w * h).filter(|&i| m[i as usize]) {
            let (x, y) = (i % w, i / w);
            for c in 0..3 {
                let ours = (tp.get(x, y).0[c] - tp0.get(x, y).0[c]) as f64;
                let theirs = glossy.get(x, y).0[c] as f64;
                diff += (ours - theirs).abs();
                total += theirs;
            }
        }
        let l1 = diff / total;
        let line = format!(
            "{} two-pass: the {name} pane's transmission / Mitsuba's without transfer - 1: \
             {r:+.4?}, pixel L1 {l1:.4}",
            label(scene)
        );
        eprintln!("{line}");
        if r.iter().any(|d| d.abs() >= bound.0) || l1 >= bound.1 {
            failures.push(line);
        }
    }
    failures
}

/// The etched pane's regions (examples/glass/etched.toml: one pane, x
/// 1.2..-1.2, y 0..2.4 at z = 0, its spread from the `rings` map, 0.6
/// where black to 0 (clear) where white, one 2.4 tile): the pane inside
/// its edges, the rings' centre (clear), the ball seen through it, the
/// floor in front, the walls left and right of it.
fn etched_regions() -> [(&'static str, Vec<bool>); 6] {
    [
        ("pane", rect(24, 72, 4, 50)),
        ("centre", rect(44, 52, 24, 32)),
        ("ball", rect(38, 48, 35, 45)),
        ("floor", rect(0, 96, 56, 64)),
        ("left", rect(2, 20, 4, 50)),
        ("right", rect(76, 94, 4, 50)),
    ]
}

/// Both renderers against Mitsuba's image of the etched pane
/// (`tests/data/glass/etched.exr`, 16384 spp; `twopass_sheet` with the
/// map's spread per point: `rings_spread` in the script, written from
/// docs/scene-format.md and the pattern's definition, spreads below 0.01
/// rad taken as 0.01, a blur far below a pixel).
/// - Path tracer at 1024 spp: clamped relative RMSE below 13 % (measured
///   9.6 %, its noise), binned L1 below 2.5 % (1.9 %), every region within
///   3.5 % (1.8 % at worst: the rings' clear centre, 64 pixels).
/// - Two-pass: its preprocess takes the etched pane as a clear filter
///   (`mesh::windows` makes a thin sheet a filter when its `tspread`, 0
///   here, is within `mirror_spread`; the map is not consulted), so unlike
///   the frosted pane of `glass_panes_match_mitsuba` the light reaches the
///   room behind, straight on rather than spread. Measured: the pane -3.2
///   to -3.5 % (bound [-6 %, 0]), the rings' centre -4.5 to -6.0 %
///   ([-9 %, -2 %]), the ball through it -2.5 to -2.9 % ([-6 %, 0]), the
///   floor and the walls beside the pane within 0.8 % (2 %); clamped
///   relative RMSE below 6 % (3.6 %), binned L1 below 3 % (1.9 %).
#[test]
fn etched_pane_matches_mitsuba() {
    let failures = full(
        "glass/etched",
        "etched",
        &etched_regions(),
        Bounds {
            rmse: 0.13,
            l1: 0.025,
            regions: sym(&[0.035; 6]),
        },
        Bounds {
            rmse: 0.06,
            l1: 0.03,
            regions: vec![
                (-0.06, 0.0),
                (-0.09, -0.02),
                (-0.06, 0.0),
                (-0.02, 0.02),
                (-0.02, 0.02),
                (-0.02, 0.02),
            ],
        },
    );
    assert!(failures.is_empty(), "{failures:?}");
}

/// The etched scene's radiosity with the pane's tf 0 (opaque, kd 0.02 on
/// both faces) against Mitsuba's the same (`etched_no_specular.exr`, 16384
/// spp): every region within 2 % (measured 0.9 % at worst), clamped
/// relative RMSE below 10 % (7.8 %: Gouraud shading at the edges), binned
/// L1 below 2.5 % (1.8 %). (Its pane's transmission is not compared with a
/// reference without transfer, as the glass panes' is: this pane's
/// preprocess does pass its light on, as a filter.)
#[test]
fn etched_pane_two_pass_tf0_matches_mitsuba() {
    let failures = without_transfer(
        "glass/etched",
        "etched_",
        &etched_regions(),
        &[],
        Bounds {
            rmse: 0.10,
            l1: 0.025,
            regions: sym(&[0.02; 6]),
        },
        (0.0, 0.0),
    );
    assert!(failures.is_empty(), "{failures:?}");
}
