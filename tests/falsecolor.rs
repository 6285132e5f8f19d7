//! `render --falsecolor`: a uniform luminance maps every pixel to its
//! colour on the scale, the legend's bar is the ramp, and bad flags are
//! clear errors that write nothing.

use std::process::Command;

use twopass::base::color::Rgb;
use twopass::base::image::Image;
use twopass::output::falsecolor::{luminance_picture, ramp, Scale};

/// A view filled by one radiance (an emitting quad filling the frame):
/// L = 683 (0.2126 r + 0.7152 g + 0.0722 b) cd/m2, and every pixel of
/// the picture is the ramp's colour at L / MAX (linear) or at
/// 1 + log10(L / MAX) / d (log).
#[test]
fn uniform_luminance_is_one_colour() {
    let (r, g, b) = (0.1f32, 0.2, 0.05);
    let l = 683.0 * (0.2126 * r as f64 + 0.7152 * g as f64 + 0.0722 * b as f64);
    let img = Image::from_pixels(64, 48, vec![Rgb::new(r, g, b); 64 * 48]);
    for (scale, f) in [
        (Scale::new(200.0, None).unwrap(), l / 200.0),
        (
            Scale::new(1000.0, Some(3.0)).unwrap(),
            1.0 + (l / 1000.0).log10() / 3.0,
        ),
    ] {
        let (pic, lay, _) = luminance_picture(&img, Some(scale), None).unwrap();
        assert_eq!(lay.strip_x, 64);
        let want = ramp(f);
        for y in 0..48 {
            for x in 0..64 {
                assert_eq!(pic.get(x, y), want, "pixel {x},{y}");
            }
        }
    }
    // The automatic top: the round number above 114.7 cd/m2.
    let (_, _, s) = luminance_picture(&img, None, None).unwrap();
    assert!(
        (l - 114.68).abs() < 0.01 && s.max() == 200.0,
        "{l} {}",
        s.max()
    );
}

/// The legend's bar, row by row, is the ramp from 1 at the top to 0 at
/// the bottom, and MAX/10 of a 2-decade log scale sits half-way up it.
#[test]
fn legend_bar_is_the_ramp() {
    let img = Image::from_pixels(300, 300, vec![Rgb::splat(0.1); 300 * 300]);
    let scale = Scale::new(100.0, Some(2.0)).unwrap();
    let (pic, lay, _) = luminance_picture(&img, Some(scale), None).unwrap();
    assert!(pic.width() > 300 && pic.height() == 300);
    assert_eq!(pic.get(lay.bar_x0, lay.bar_top), ramp(1.0));
    assert_eq!(pic.get(lay.bar_x0, lay.bar_bottom), ramp(0.0));
    for row in lay.bar_top..=lay.bar_bottom {
        for x in lay.bar_x0..lay.bar_x1 {
            assert_eq!(pic.get(x, row), ramp(lay.fraction(row)), "bar {x},{row}");
        }
    }
    let mid = lay.row(scale.fraction(10.0));
    let half_row = 0.5 / (lay.bar_bottom - lay.bar_top) as f64;
    assert!(
        (lay.fraction(mid) - 0.5).abs() <= half_row + 1e-12,
        "row {mid}"
    );
    // Ink: the tick at MAX/10 and some label and unit pixels are white.
    assert_eq!(pic.get(lay.bar_x1, mid), [255, 255, 255]);
    let white = (lay.strip_x..pic.width())
        .flat_map(|x| (0..lay.bar_top).map(move |y| (x, y)))
        .filter(|&(x, y)| pic.get(x, y) == [255, 255, 255])
        .count();
    assert!(white > 20, "the unit's letters: {white} white pixels");
}

/// Bad flags fail before any work and leave no file.
#[test]
fn bad_flags_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fc.png");
    let cornell = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cornell");
    let objs: Vec<_> = std::fs::read_dir(&cornell)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "obj"))
        .collect();
    let cases: [(&[&str], &str); 7] = [
        (&["--falsecolor", "luminance", "--scale", "0"], "--scale"),
        (&["--falsecolor", "luminance", "--scale", "-5"], "--scale"),
        (&["--falsecolor", "luminance", "--log", "0"], "--log"),
        (&["--falsecolor", "luminance", "--log", "-1"], "--log"),
        (&["--falsecolor", "nonsense"], "nonsense"),
        (&["--falsecolor", "illuminance"], "not available"),
        (&["--scale", "100"], "with --falsecolor"),
    ];
    for (flags, says) in cases {
        let o = Command::new(env!("CARGO_BIN_EXE_twopass"))
            .arg("render")
            .args(&objs)
            .args(["--width", "16", "--height", "16", "-o"])
            .arg(&out)
            .args(flags)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{flags:?} succeeded");
        assert!(err.contains(says), "{flags:?}: {err}");
        assert!(!out.exists(), "{flags:?} wrote {}", out.display());
    }
    let exr = dir.path().join("fc.exr");
    let o = Command::new(env!("CARGO_BIN_EXE_twopass"))
        .arg("render")
        .args(&objs)
        .args(["--falsecolor", "luminance", "-o"])
        .arg(&exr)
        .output()
        .unwrap();
    assert!(!o.status.success() && !exr.exists());
    assert!(String::from_utf8_lossy(&o.stderr).contains(".png"));
}

/// `illuminance --plot`: the room's work plane as a plan beside its CSV;
/// a bad scale or extension writes neither file.
#[test]
fn plan_of_the_workplane() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, png) = (dir.path().join("e.csv"), dir.path().join("plan.png"));
    let room =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/lighting/room.toml");
    let run = |extra: &[&str], plot: &std::path::Path| {
        Command::new(env!("CARGO_BIN_EXE_twopass"))
            .arg("illuminance")
            .arg(&room)
            .args([
                "--workplane",
                "0.8",
                "--rays",
                "16",
                "--direct-estimates",
                "4",
                "-o",
            ])
            .arg(&csv)
            .arg("--plot")
            .arg(plot)
            .args(extra)
            .output()
            .unwrap()
    };
    for (extra, plot) in [
        (&["--scale", "0"][..], png.clone()),
        (&["--log", "0"][..], png.clone()),
        (&[][..], dir.path().join("plan.jpg")),
    ] {
        let o = run(extra, &plot);
        assert!(!o.status.success(), "{extra:?} {}", plot.display());
        assert!(!csv.exists() && !plot.exists());
    }
    let o = run(&["--scale", "100"], &png);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = image::open(&png).unwrap().to_rgb8();
    // 9 x 5 cells, 53 px wide (480 / 9) and as tall as the grid's
    // spacing across the room says, and the legend strip beside them.
    assert!(
        img.width() > 9 * 53 && img.height() % 5 == 0 && img.height() >= 5 * 40,
        "{:?}",
        img.dimensions()
    );
    // Black isolux pixels are drawn (the room's E spans 26..77 lux).
    let black = img.pixels().filter(|p| p.0 == [0, 0, 0]).count();
    assert!(black > 100, "{black} contour pixels");
}
