//! `render --falsecolor`: a uniform luminance maps every pixel to its
//! colour on the scale, the legend's bar is the ramp, and bad flags are
//! clear errors that write nothing. `--falsecolor illuminance`: the lux on
//! the surface seen at each pixel (`Postprocess::render_irradiance`) is
//! the closed form under a point light (both preprocesses, a grey and a
//! black plane), a half-black textured floor under a uniform sky reads
//! pi L x 683 on both halves (H, not the texture), and pixels that see no
//! surface have no value (black in the picture).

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
    let cases: [(&[&str], &str); 9] = [
        (&["--falsecolor", "luminance", "--scale", "0"], "--scale"),
        (&["--falsecolor", "luminance", "--scale", "-5"], "--scale"),
        (&["--falsecolor", "luminance", "--log", "0"], "--log"),
        (&["--falsecolor", "luminance", "--log", "-1"], "--log"),
        (&["--falsecolor", "nonsense"], "nonsense"),
        (
            &["--falsecolor", "illuminance", "--method", "pathtrace"],
            "two-pass",
        ),
        (
            &["--falsecolor", "illuminance", "--diffuse-only"],
            "two-pass",
        ),
        (&["--falsecolor", "illuminance", "--log", "0"], "--log"),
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

use std::f64::consts::PI;

use twopass::base::progress::Silent;
use twopass::render::postprocess::Postprocess;
use twopass::scene::file;
use twopass::scene::settings::Method;
use twopass::scene::units::luminous;
use twopass::Solution;

/// A camera at height `eye_h` over the origin looking straight down (+x
/// to the image's right, +z down it), `w x w` pixels seeing the square
/// `[-half, half]^2` of the plane y = 0.
fn camera_down(eye_h: f32, half: f32, w: u32) -> String {
    let vfov = 2.0 * (half / eye_h).atan().to_degrees();
    format!(
        "[camera]\neye = [0, {eye_h}, 0]\ntarget = [0, 0, 0]\nup = [0, 0, -1]\nvfov_deg = {vfov}\nwidth = {w}\nheight = {w}\n"
    )
}

/// The mean of `f` over the plane points seen by the `g x g` samples of
/// pixel `(x, y)` of [`camera_down`] (sample centres, as the postprocess
/// places them).
fn pixel_mean(x: u32, y: u32, half: f32, w: u32, g: u32, f: impl Fn(f64, f64) -> f64) -> f64 {
    let n = (w * g) as f64;
    let mut sum = 0.0;
    for j in 0..g {
        for i in 0..g {
            let u = (((x * g + i) as f64 + 0.5) / n * 2.0 - 1.0) * half as f64;
            let v = (((y * g + j) as f64 + 0.5) / n * 2.0 - 1.0) * half as f64;
            sum += f(u, v);
        }
    }
    sum / (g * g) as f64
}

/// One element per polygon, whatever its size.
const COARSE: &str =
    "[mesh]\nmax_patch_size = 1000\nmax_element_size = 1000\nadaptive_passes = 0\n";

/// The irradiance image of the scene file `f` solved by `method`, every
/// sample carrying a direct estimate (so a pixel is the mean of the
/// closed form over its sample grid).
fn irradiance(mut f: file::SceneFile, method: Method) -> Image {
    f.settings.solver.method = method;
    f.settings.solver.threshold = 1e-6;
    f.settings.render.direct_samples = f.settings.render.spp;
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).expect("solves");
    let post = Postprocess::new(&sol, &f.settings.render).expect("postprocess");
    post.render_irradiance(&f.camera.expect("a camera"), &Silent)
        .expect("renders")
        .0
}

/// A point light of I W/sr at height h over a plane of reflectance 0.5
/// (and 0, where the radiosity holds no trace of H and the gather stands
/// in), under a uniform sky of radiance L (in the solution's rest, read
/// back as B_rest / kd or gathered): 683 (I cos^3 / h^2 + pi L) lux at
/// every pixel (the mean over its samples),
/// within 0.3 %, with both preprocesses, one element for the whole plane
/// (the interpolated solution alone is far off); the pixels beyond the
/// plane's edge see no surface and are NaN.
#[test]
fn illuminance_under_a_point_light_is_683_i_cos3_over_h2() {
    let (h, intensity, half, w, s) = (2.0f64, 40.0f64, 3.0f32, 48u32, 2.5f32);
    // A uniform sky too, which stays in the solution's rest: pi L more.
    let sky = 0.05f64;
    for kd in [0.5, 0.0] {
        let text = format!(
            "{}[materials]\nfloor = {{ kd = {kd} }}\n{COARSE}[[objects]]\nmaterial = \"floor\"\npolygon = [[{m}, 0, {m}], [{m}, 0, {s}], [{s}, 0, {s}], [{s}, 0, {m}]]\n[[light]]\nposition = [0, {h}, 0]\nintensity = {intensity}\n[sky]\nradiance = {sky}\n",
            camera_down(6.0, half, w),
            m = -s
        );
        let f = file::parse(&text, std::path::Path::new("lux.toml")).expect("valid scene");
        let g = twopass::scene::settings::grid_side(f.settings.render.spp).unwrap();
        for method in [Method::Hemicube, Method::Raycast] {
            let img = irradiance(f.clone(), method);
            let (mut worst, mut none, mut lit) = (0f64, 0, 0);
            for y in 0..w {
                for x in 0..w {
                    let lux = luminous(img.get(x, y));
                    let inside = |u: f64, v: f64| u.abs() < s as f64 && v.abs() < s as f64;
                    let share = pixel_mean(x, y, half, w, g, |u, v| inside(u, v) as u8 as f64);
                    if share == 0.0 {
                        assert!(
                            lux.is_nan(),
                            "{kd} {method:?} ({x}, {y}) sees no surface: {lux}"
                        );
                        none += 1;
                        continue;
                    }
                    // Over the samples that see the plane.
                    let want = pixel_mean(x, y, half, w, g, |u, v| {
                        let cos = h / (h * h + u * u + v * v).sqrt();
                        683.0 * intensity * cos.powi(3) / (h * h) * inside(u, v) as u8 as f64
                    }) / share
                        + 683.0 * PI * sky;
                    worst = worst.max((lux - want).abs() / want);
                    lit += 1;
                }
            }
            assert!(none > 0 && lit > 1000, "{none} {lit}");
            eprintln!(
                "kd {kd} {method:?}: worst {worst:.2e} over {lit} pixels, {none} without a surface"
            );
            assert!(
                worst < 3e-3,
                "kd {kd} {method:?}: off the closed form by {worst}"
            );
        }
    }
}

/// A floor textured black on its left half, white on its right (Kd 1 x
/// tests/data/texture/half/half.png), open under a uniform sky of radiance
/// L: every pixel's illuminance is 683 pi L on both halves (the white
/// half's from (B - E) / rho, the black half's, where the radiosity is
/// zero, from the gather), while the radiance render shows the texture
/// (black on the left). Bound 2 % away from the floor's outer ring of
/// elements (the preprocess's sky; a cosine gather of a uniform sky is
/// exact).
#[test]
fn a_textured_floor_shows_its_irradiance_not_its_texture() {
    let dir = tempfile::tempdir().unwrap();
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/texture/half");
    std::fs::copy(data.join("half.png"), dir.path().join("half.png")).unwrap();
    std::fs::write(
        dir.path().join("floor.mtl"),
        "newmtl floor\nKd 1 1 1\nmap_Kd half.png\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("floor.obj"),
        "mtllib floor.mtl\no floor\nv -1 0 1\nv 1 0 1\nv 1 0 -1\nv -1 0 -1\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl floor\nf 1/1 2/2 3/3 4/4\n",
    )
    .unwrap();
    let l = 0.3f64;
    let text = format!(
        "{}[mesh]\nmax_element_size = 0.25\n[sky]\nradiance = {l}\n[[objects]]\nobj = \"floor.obj\"\n",
        camera_down(4.0, 0.9, 32)
    );
    let path = dir.path().join("floor.toml");
    std::fs::write(&path, &text).unwrap();
    let f = file::load(&path).expect("valid scene");
    let want = 683.0 * PI * l;
    for method in [Method::Hemicube, Method::Raycast] {
        let img = irradiance(f.clone(), method);
        let radiance = {
            let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
            let cam = f.camera.clone().unwrap();
            twopass::render::postprocess::render(&sol, &cam, &f.settings.render, &Silent)
                .unwrap()
                .0
        };
        let mut worst = 0f64;
        // Pixel centres at |u|, |v| < 0.7: off the floor's outer ring of
        // elements, whose vertex values are extrapolated (`radiosity::vertex`)
        // and where the texture's wrap brings white into the black side's
        // mean reflectance: there the solution's own vertex values mix
        // reflectances (the radiance display shares it), up to 25 % off.
        let inner = |k: u32| ((k as f64 + 0.5) / 32.0 * 2.0 - 1.0).abs() * 0.9 < 0.7;
        for y in (0..32).filter(|&y| inner(y)) {
            for x in (0..32).filter(|&x| inner(x)) {
                worst = worst.max((luminous(img.get(x, y)) - want).abs() / want);
            }
        }
        eprintln!("{method:?}: textured floor worst {worst:.2e}");
        assert!(
            worst < 0.02,
            "{method:?}: the floor's lux off 683 pi L by {worst}"
        );
        // The radiance shows the texture: black left (away from the
        // middle), L = H / pi on the right.
        let (left, right) = (radiance.get(4, 16), radiance.get(27, 16));
        assert!(left.max_component() < 1e-4, "{method:?}: {left:?}");
        assert!(
            (right.g() as f64 - l).abs() < 0.02 * l,
            "{method:?}: {right:?}"
        );
    }
}

/// `render --falsecolor illuminance`: the PNG shows the plane's lux in
/// the ramp's colours (the centre, 683 I / h^2 = 6830 lux on a scale of
/// 10 000, is ramp(0.683) give or take a code value), black where the view
/// sees no surface; the summary names lux.
#[test]
fn cli_illuminance_picture() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("lux.toml");
    let s = 1.5;
    std::fs::write(
        &scene,
        format!(
            "{}[materials]\nfloor = {{ kd = 0.5 }}\n{COARSE}[[objects]]\nmaterial = \"floor\"\npolygon = [[{m}, 0, {m}], [{m}, 0, {s}], [{s}, 0, {s}], [{s}, 0, {m}]]\n[[light]]\nposition = [0, 2, 0]\nintensity = 40\n",
            camera_down(6.0, 3.0, 40),
            m = -s
        ),
    )
    .unwrap();
    let out = dir.path().join("lux.png");
    let o = Command::new(env!("CARGO_BIN_EXE_twopass"))
        .arg("render")
        .arg(&scene)
        .args(["--falsecolor", "illuminance", "--scale", "10000", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("illuminance in false colour") && err.contains("lux"),
        "{err}"
    );
    let img = image::open(&out).unwrap().to_rgb8();
    assert!(img.width() > 40 && img.height() == 40);
    assert_eq!(img.get_pixel(1, 1).0, [0, 0, 0], "no surface: black");
    let centre = img.get_pixel(20, 20).0;
    let want =
        ramp(6830.0 / 10000.0 * (2.0f64 * 2.0 / (2.0 * 2.0 + 2.0 * 0.075f64.powi(2))).powf(1.5));
    for c in 0..3 {
        assert!(
            (centre[c] as i32 - want[c] as i32).abs() <= 3,
            "centre {centre:?} vs {want:?}"
        );
    }
}

/// The luminaire room (tests/data/lighting/room.toml: two RAB downlights,
/// grey 0.5 walls, so most of the floor's light after the first bounce is
/// interreflected): the floor's illuminance image, seen from above,
/// agrees with `twopass illuminance`'s sensors lying on the floor at the
/// pixel centres (direct by the same shadow rays, the rest by a 1024-ray
/// gather of the solution where the image reads (B_rest - E) / kd), in
/// the mean and per pixel, with both preprocesses.
#[test]
fn the_image_agrees_with_sensors_on_the_surface() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/lighting/room.toml");
    let mut f = file::load(&path).unwrap();
    let (w, half, eye_h) = (24u32, 1.8f32, 2.9f32);
    let vfov = 2.0 * (half / eye_h).atan().to_degrees();
    f.camera = Some(
        serde_json::from_value(serde_json::json!({
            "eye": [3.0, eye_h, 2.0], "target": [3.0, 0.0, 2.0], "up": [0.0, 0.0, -1.0],
            "vfov_deg": vfov, "width": w, "height": w,
        }))
        .unwrap(),
    );
    for method in [Method::Hemicube, Method::Raycast] {
        let mut f = f.clone();
        f.settings.solver.method = method;
        let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
        f.settings.render.direct_samples = f.settings.render.spp;
        let post = Postprocess::new(&sol, &f.settings.render).unwrap();
        let img = post
            .render_irradiance(f.camera.as_ref().unwrap(), &Silent)
            .unwrap()
            .0;
        let mut sensors = Vec::new();
        for y in 0..w {
            for x in 0..w {
                let u = ((x as f32 + 0.5) / w as f32 * 2.0 - 1.0) * half;
                let v = ((y as f32 + 0.5) / w as f32 * 2.0 - 1.0) * half;
                sensors.push(twopass::analysis::Sensor {
                    position: [3.0 + u, 0.0, 2.0 + v].into(),
                    direction: [0.0, 1.0, 0.0].into(),
                });
            }
        }
        let s = twopass::analysis::SensorSettings {
            gather_rays: 1024,
            ..Default::default()
        };
        let lux = twopass::analysis::illuminance(&sol, &sensors, &s).unwrap();
        let (mut sum_i, mut sum_s, mut worst) = (0.0, 0.0, 0f64);
        for (k, &e) in lux.iter().enumerate() {
            let got = luminous(img.get(k as u32 % w, k as u32 / w));
            sum_i += got;
            sum_s += e;
            worst = worst.max((got - e).abs() / e);
        }
        let mean = (sum_i - sum_s) / sum_s;
        eprintln!(
            "{method:?}: image mean {:.1} lux, sensors {:.1} lux ({mean:+.2e}); worst pixel {worst:.2e}",
            sum_i / lux.len() as f64,
            sum_s / lux.len() as f64
        );
        // Measured: -0.09 % / -0.10 % in the mean, 0.25 % / 0.49 % worst.
        assert!(mean.abs() < 5e-3, "{method:?}: means differ by {mean}");
        assert!(worst < 0.02, "{method:?}: a pixel differs by {worst}");
    }
}
