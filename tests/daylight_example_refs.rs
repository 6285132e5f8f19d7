//! examples/daylight-room against Mitsuba 3 (issue 12: a sun-lit, textured
//! scene): a room lit through a window by a CIE overcast sky and a low sun,
//! an oak-textured floor, a block in the sun patch, a 4 km ground outside.
//! Mitsuba's scene is written by `bench/mitsuba/mitsuba_specular.py` from
//! the same file (`envmap` of the CIE sky L_z (1 + 2 cos theta) / 3 above
//! the horizon, `directional` sun of the file's irradiance, the parquet a
//! `bitmap` texture; `tests/data/daylight_room/README.md`). Mitsuba's
//! `directional` is a point sun, so both renderers here get the file with
//! `disc = false` (the disc's penumbrae are not checked). At 96 x 64;
//! figures from `common::refs` (the radiance here is far above 1, so the
//! clamped RMSE says nothing and is not bounded; the binned L1 and the
//! region means are unclamped).

mod common;

use common::refs::{self, check, rect_in, Bounds};
use twopass::Image;

const SIZE: (u32, u32) = (96, 64);

fn rect(x0: u32, x1: u32, y0: u32, y1: u32) -> Vec<bool> {
    rect_in(SIZE.0, SIZE.1, x0, x1, y0, y1)
}

fn point_sun(text: String) -> String {
    let out = text.replace("disc = true", "disc = false");
    assert_ne!(out, text);
    out
}

/// Regions: the back wall left of the window (sky and sun light, one
/// bounce or more), the window (the sky and the ground seen directly),
/// the floor in the shade by the camera, the sun patch's inside.
///
/// - Path tracer at 1024 spp: binned L1 below 4 % (measured 2.6 %, its
///   noise), every region within 4 % (measured 0.05 % on the sun patch and
///   the window, -0.9 to -2.2 % on the wall and the floor in the shade,
///   its noise there: those pixels see the sky only through the window).
///   Before the path tracer's ray offsets were fixed (its nearest hit was
///   1e-5 of the scene's diagonal, 11 cm with the 4 km ground) light
///   leaked through the room's corners: the wall was +11 % here, +28 %
///   under the sky alone.
/// - Two-pass (the file's settings): binned L1 below 4 % (measured 3.0 %
///   with the sun's direct light at the pixel; 4.4 % with it interpolated,
///   the sun patch's edges on the mesh, when the bound was 6 %), every
///   region within 3 % (measured -1.0 to -1.5 % on the wall and the floor
///   in the shade, -0.2 % on the sun patch (-0.6 % interpolated), +0.2 %
///   on the window).
#[test]
fn daylight_room_example_matches_mitsuba() {
    let dir = common::data("daylight_room");
    let reference = Image::read(&dir.join("reference.exr")).unwrap();
    let (tp, pt) = refs::renders("daylight-room/scene.toml", SIZE, 1024, point_sun);
    let regions = [
        ("wall", rect(4, 40, 4, 30)),
        ("window", rect(60, 84, 14, 28)),
        ("floor shade", rect(4, 28, 50, 62)),
        ("sun patch", rect(60, 74, 50, 58)),
    ];
    let mut failures = Vec::new();
    for (label, img, b) in [
        (
            "daylight-room path tracer",
            &pt,
            Bounds {
                rmse: f64::INFINITY,
                l1: 0.04,
                regions: vec![(-0.04, 0.04); 4],
            },
        ),
        (
            "daylight-room two-pass",
            &tp,
            Bounds {
                rmse: f64::INFINITY,
                l1: 0.04,
                regions: vec![(-0.03, 0.03); 4],
            },
        ),
    ] {
        if let Err(e) = check(label, img, &reference, 0.0, &regions, &b) {
            failures.push(e);
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}
