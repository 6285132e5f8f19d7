//! Luminaires from photometric files (issue 20), against closed forms.
//!
//! - A point source of intensity I gives E = I(gamma, C) cos(theta) / d^2
//!   on a plane. Synthetic IES files of every symmetry (axial, quadrant,
//!   bilateral about C 0-180 and about C 90-270, none) hold a pattern
//!   that changes with C, the luminaire is turned by `aim` and `orient`,
//!   and the expected (gamma, C) of each receiver is worked out here from
//!   SPEC's convention (C = 90 along (-aim) x orient): a wrong C-plane
//!   convention, a mirrored frame or a wrong symmetry expansion fails. At
//!   the measured angles the interpolant is the table (1e-4); between
//!   them it meets the smooth pattern to 1 % (measured: 0.3 %).
//! - The same through the ray-cast preprocess: floor vertices hold
//!   rho E (1 %, the interpolation between measured angles).
//! - The RAB downlight (`tests/data/lighting/`): its integrated candela
//!   are its stated 532 lm within 1 % (measured 0.1 %), and the lux under
//!   it are its nadir candela over h^2.
//! - An isotropic luminaire of F lumens: its power is F / 683 W per band
//!   and it gives F / (4 pi r^2) lux at distance r, in metres and in
//!   centimetres alike (`[units] length`).
//! - Bad input: errors name the file and the line.

use std::f64::consts::PI;
use std::path::Path;

use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::scene::file;
use twopass::scene::light::{Light, Luminaire};
use twopass::scene::settings::Method;
use twopass::scene::units::luminous;
use twopass::Solution;

/// A smooth pattern of gamma (degrees), times a C factor.
fn pattern(g: f64, c_factor: f64) -> f64 {
    (100.0 + 200.0 * (0.5 * g.to_radians()).cos().powi(2)) * c_factor
}

/// The C factors each symmetry can hold, distinct where it allows.
fn c_factor(kind: &str, c: f64) -> f64 {
    let r = c.to_radians();
    match kind {
        "axial" => 1.0,
        "quadrant" => 1.0 + 0.5 * (2.0 * r).cos(),
        "bilateral0" => 1.0 + 0.5 * r.cos(),
        "bilateral90" => 1.0 + 0.5 * r.sin(),
        _ => 1.0 + 0.3 * r.cos() + 0.5 * r.sin() + 0.1 * (2.0 * r).sin(),
    }
}

/// The horizontal angles an IES file of `kind` stores (15-degree steps).
fn c_angles(kind: &str) -> Vec<f64> {
    let (a, b) = match kind {
        "axial" => (0.0, 0.0),
        "quadrant" => (0.0, 90.0),
        "bilateral0" => (0.0, 180.0),
        "bilateral90" => (90.0, 270.0),
        _ => (0.0, 360.0),
    };
    (0..)
        .map(|i| a + 15.0 * i as f64)
        .take_while(|&c| c <= b)
        .collect()
}

/// The IES LM-63-2002 text of `kind`: gamma 0..180 every 5 degrees.
fn ies(kind: &str) -> String {
    let gs: Vec<f64> = (0..=36).map(|i| i as f64 * 5.0).collect();
    let cs = c_angles(kind);
    let join = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let mut t = format!(
        "IESNA:LM-63-2002\n[TEST]synthetic\nTILT=NONE\n1 -1 1 {} {} 1 2 0 0 0\n1 1 10\n{}\n{}\n",
        gs.len(),
        cs.len(),
        join(&gs),
        join(&cs)
    );
    for &c in &cs {
        let v: Vec<f64> = gs.iter().map(|&g| pattern(g, c_factor(kind, c))).collect();
        t += &join(&v);
        t += "\n";
    }
    t
}

/// A scene (a floor quad, `extra` TOML) written with `files` into a
/// temporary folder, loaded.
fn scene(extra: &str, files: &[(&str, &str)]) -> (tempfile::TempDir, file::SceneFile) {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let text = format!(
        "[mesh]\nmax_element_size = 0.25\n[materials.m]\nkd = 0.5\n[[objects]]\nmaterial = \"m\"\nquad = {{ corner = [-2, 0, -2], u = [0, 0, 4], v = [4, 0, 0] }}\n{extra}"
    );
    let path = dir.path().join("scene.toml");
    std::fs::write(&path, &text).unwrap();
    let f = file::load(&path).unwrap_or_else(|e| panic!("{e}"));
    (dir, f)
}

fn the_luminaire(f: &file::SceneFile) -> &Luminaire {
    f.scene.lights().of_type::<Luminaire>().next().unwrap()
}

/// Lux at `q` facing `n` by the light's sample (no occlusion).
fn lux(l: &Luminaire, q: Vec3, n: Vec3) -> f64 {
    let mut never = || -> (f32, f32) { panic!("a luminaire draws no numbers") };
    match l.sample(q, &mut never) {
        Some(s) => luminous(s.irradiance) * s.direction.dot(n).max(0.0) as f64,
        None => 0.0,
    }
}

/// SPEC's frame, restated here: (gamma, C) in degrees of the direction
/// from `pos` to `q` for a luminaire aimed along `aim` with C = 0 towards
/// `orient`.
fn angles(pos: [f64; 3], aim: [f64; 3], orient: [f64; 3], q: [f64; 3]) -> (f64, f64, f64) {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let norm = |a: [f64; 3]| {
        let l = dot(a, a).sqrt();
        [a[0] / l, a[1] / l, a[2] / l]
    };
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let aim = norm(aim);
    let k = dot(orient, aim);
    let c0 = norm([
        orient[0] - k * aim[0],
        orient[1] - k * aim[1],
        orient[2] - k * aim[2],
    ]);
    let c90 = cross([-aim[0], -aim[1], -aim[2]], c0);
    let v = sub(q, pos);
    let d2 = dot(v, v);
    let d = norm(v);
    let g = dot(d, aim).clamp(-1.0, 1.0).acos().to_degrees();
    let c = dot(d, c90).atan2(dot(d, c0)).to_degrees().rem_euclid(360.0);
    (g, c, d2)
}

fn luminaire_toml(pos: [f64; 3], aim: [f64; 3], orient: [f64; 3], m: f64) -> String {
    format!(
        "[[luminaire]]\nies = \"l.ies\"\nposition = {pos:?}\naim = {aim:?}\norient = {orient:?}\nmultiplier = {m}\n"
    )
}

const KINDS: [&str; 5] = ["axial", "quadrant", "bilateral0", "bilateral90", "none"];

/// Seen from above, C = 90 of a luminaire aimed down with C = 0 along +x
/// lies along -z (counter-clockwise; SPEC, `ies2rad`): checked by hand at
/// the measured angles, gamma 45 at height 1.
#[test]
fn c_90_is_counter_clockwise_seen_from_above() {
    let l = ies("bilateral90");
    let (_d, f) = scene(
        &luminaire_toml([0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0], 1.0),
        &[("l.ies", &l)],
    );
    let lum = the_luminaire(&f);
    // Facing the luminaire: E = I / d^2 with d^2 = 2.
    let at = |x: f32, z: f32| {
        let q = Vec3::new(x, 0.0, z);
        lux(lum, q, (Vec3::new(0.0, 1.0, 0.0) - q).normalize())
    };
    let i45 = pattern(45.0, 1.0);
    for (x, z, factor) in [
        (1.0, 0.0, 1.0),
        (0.0, -1.0, 1.5),
        (-1.0, 0.0, 1.0),
        (0.0, 1.0, 0.5),
    ] {
        let want = i45 * factor / 2.0;
        let got = at(x, z);
        assert!(
            (got - want).abs() < 1e-4 * want,
            "({x}, {z}): {got} vs {want}"
        );
    }
}

/// Every symmetry, the luminaire turned by aim and orient: at the
/// measured angles E = I cos / d^2 to 1e-4; anywhere on a plane to 1 %.
#[test]
fn every_symmetry_gives_the_inverse_square_cosine_law() {
    let pos = [0.3, 2.5, -0.2];
    let aim = [0.4, -1.0, 0.25];
    let orient = [1.0, 0.3, 0.5];
    let m = 0.8;
    for kind in KINDS {
        let text = ies(kind);
        let (_d, f) = scene(&luminaire_toml(pos, aim, orient, m), &[("l.ies", &text)]);
        let lum = the_luminaire(&f);
        // Receivers on the floor (y = 0, facing up) and on a tilted plane.
        let planes = [([0.0, 1.0, 0.0], 0.0), ([0.6, 0.8, 0.0], -0.5)];
        let mut worst: f64 = 0.0;
        for (n, off) in planes {
            for i in 0..15 {
                for j in 0..15 {
                    let (x, z) = (-2.0 + 0.29 * i as f64, -2.0 + 0.27 * j as f64);
                    let y = (off - n[0] * x - n[2] * z) / n[1];
                    let q = [x, y, z];
                    let (g, c, d2) = angles(pos, aim, orient, q);
                    let d = [pos[0] - x, pos[1] - y, pos[2] - z];
                    let cos = (n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) / d2.sqrt();
                    let want = m * pattern(g, c_factor(kind, c)) * cos.max(0.0) / d2;
                    let qv = Vec3::new(x as f32, y as f32, z as f32);
                    let nv = Vec3::new(n[0] as f32, n[1] as f32, n[2] as f32);
                    let got = lux(lum, qv, nv);
                    worst = worst.max((got - want).abs() / want.max(1.0));
                }
            }
        }
        assert!(worst < 0.01, "{kind}: worst {worst}");
        // At measured angles: a receiver along (gamma, C) = (35, 75) and
        // (120, 195), facing the luminaire at distance 2.
        for (g, c) in [(35.0f64, 75.0f64), (120.0, 195.0)] {
            let lum = the_luminaire(&f);
            let dir = direction(aim, orient, g, c);
            let q = Vec3::new(
                (pos[0] + 2.0 * dir[0]) as f32,
                (pos[1] + 2.0 * dir[1]) as f32,
                (pos[2] + 2.0 * dir[2]) as f32,
            );
            let n = Vec3::new(-dir[0] as f32, -dir[1] as f32, -dir[2] as f32);
            let want = m * pattern(g, c_factor(kind, c)) / 4.0;
            let got = lux(lum, q, n);
            assert!(
                (got - want).abs() < 1e-4 * want,
                "{kind} ({g}, {c}): {got} vs {want}"
            );
        }
    }
}

/// The unit direction of (gamma, C) in SPEC's frame, built by hand.
fn direction(aim: [f64; 3], orient: [f64; 3], g: f64, c: f64) -> [f64; 3] {
    let l = (aim[0] * aim[0] + aim[1] * aim[1] + aim[2] * aim[2]).sqrt();
    let a = [aim[0] / l, aim[1] / l, aim[2] / l];
    let k = orient[0] * a[0] + orient[1] * a[1] + orient[2] * a[2];
    let o = [
        orient[0] - k * a[0],
        orient[1] - k * a[1],
        orient[2] - k * a[2],
    ];
    let lo = (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]).sqrt();
    let o = [o[0] / lo, o[1] / lo, o[2] / lo];
    let na = [-a[0], -a[1], -a[2]];
    let c90 = [
        na[1] * o[2] - na[2] * o[1],
        na[2] * o[0] - na[0] * o[2],
        na[0] * o[1] - na[1] * o[0],
    ];
    let (sg, cg) = g.to_radians().sin_cos();
    let (sc, cc) = c.to_radians().sin_cos();
    [0, 1, 2].map(|i| cg * a[i] + sg * (cc * o[i] + sc * c90[i]))
}

/// Through the ray-cast preprocess (shadow rays at the vertices): the
/// floor's vertices hold rho E, E by the closed form (1 %).
#[test]
fn the_raycast_preprocess_sees_the_luminaire() {
    let pos = [0.2, 1.5, 0.1];
    let aim = [0.3, -1.0, 0.0];
    let orient = [0.0, 0.0, 1.0];
    let text = ies("none");
    let (_d, f) = scene(&luminaire_toml(pos, aim, orient, 1.0), &[("l.ies", &text)]);
    let mut s = f.settings;
    s.solver.method = Method::Raycast;
    let sol = Solution::compute(&f.scene, &s, &Silent).unwrap();
    let mut n = 0;
    for (p, b) in sol.mesh().positions().iter().zip(sol.vertex_radiosity()) {
        if p.x.abs().max(p.z.abs()) > 1.99 {
            continue;
        }
        let q = [p.x as f64, p.y as f64, p.z as f64];
        let (g, c, d2) = angles(pos, aim, orient, q);
        let cos = (pos[1] - q[1]) / d2.sqrt();
        let want = 0.5 * pattern(g, c_factor("none", c)) * cos / d2;
        let got = luminous(*b);
        assert!(
            (got - want).abs() < 0.01 * want,
            "vertex {p}: {got} vs {want}"
        );
        n += 1;
    }
    assert!(n > 100, "{n} vertices checked");
}

const RAB: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/lighting/rab_dled6r8y_downlight.ies"
);

/// The RAB downlight: lumens from its candela within 1 % of the 532 lm
/// it states (measured 0.1 %); under it at 2.5 m, its nadir candela
/// (269 cd) over h^2, and 30 degrees off the nadir 200 cd cos^3 / h^2.
#[test]
fn the_rab_downlight_matches_its_stated_lumens_and_closed_form() {
    let (p, _tilt) = twopass::scene::photometry::Photometry::load(Path::new(RAB)).unwrap();
    let stated = p.stated_lumens.unwrap();
    assert_eq!(stated, 532.0);
    let lm = p.lumens();
    assert!((lm - stated).abs() < 0.01 * stated, "{lm} lm vs {stated}");
    let rab = std::fs::read_to_string(RAB).unwrap();
    let (_d, f) = scene(
        "[[luminaire]]\nies = \"rab.ies\"\nposition = [0, 2.5, 0]\n",
        &[("rab.ies", &rab)],
    );
    let lum = the_luminaire(&f);
    let e0 = lux(lum, Vec3::ZERO, Vec3::Y);
    assert!((e0 - 269.0 / 6.25).abs() < 1e-4 * e0, "{e0}");
    let x = 2.5 * 30f64.to_radians().tan();
    let e30 = lux(lum, Vec3::new(x as f32, 0.0, 0.0), Vec3::Y);
    let want = 200.0 * 30f64.to_radians().cos().powi(3) / 6.25;
    assert!((e30 - want).abs() < 1e-4 * want, "{e30} vs {want}");
    // Power: the lumens over 683 W per band.
    let w = lum.power(1.0).r() as f64;
    assert!((w - lm / 683.0).abs() < 1e-6 * w);
}

/// An isotropic luminaire of F lumens (I = F / 4 pi) gives F / (4 pi r^2)
/// at distance r, in a metre scene and the same scene in centimetres.
#[test]
fn isotropic_luminaire_in_any_length_unit() {
    let f_lm = 1000.0;
    let i = f_lm / (4.0 * PI);
    let t = format!(
        "IESNA:LM-63-1995\nTILT=NONE\n1 {f_lm} 1 3 1 1 2 0 0 0\n1 1 10\n0 90 180\n0\n{i} {i} {i}\n"
    );
    let r = 1.7;
    let want = f_lm / (4.0 * PI * r * r);
    for (unit, k) in [("m", 1.0), ("cm", 100.0), ("ft", 1.0 / 0.3048)] {
        let extra = format!(
            "[units]\nlength = \"{unit}\"\n[[luminaire]]\nies = \"l.ies\"\nposition = [0, {}, 0]\n",
            2.0 * k
        );
        let (_d, f) = scene(&extra, &[("l.ies", &t)]);
        let lum = the_luminaire(&f);
        let dir = Vec3::new(0.6, -0.48, 0.64).normalize();
        let q = Vec3::new(0.0, 2.0 * k as f32, 0.0) + dir * (r * k) as f32;
        let got = lux(lum, q, -dir);
        assert!((got - want).abs() < 1e-4 * want, "{unit}: {got} vs {want}");
        assert_eq!(lum.photometry().stated_lumens, Some(f_lm));
    }
}

/// A tilted luminaire applies its TILT=INCLUDE factor at the installed
/// angle (aim 60 degrees from straight down: factor 0.8 between 0.9 at 45
/// and 0.7 at 75, linear), and refuses an angle beyond the table.
#[test]
fn tilt_include_is_applied_at_the_installed_angle() {
    let base = ies("axial");
    let t = base.replace("TILT=NONE", "TILT=INCLUDE\n1\n3\n0 45 75\n1 0.9 0.7");
    let aim = [60f64.to_radians().sin(), -60f64.to_radians().cos(), 0.0];
    let (_d, f) = scene(
        &luminaire_toml([0.0, 2.0, 0.0], aim, [0.0, 0.0, 1.0], 1.0),
        &[("l.ies", &t)],
    );
    let lum = the_luminaire(&f);
    let q = Vec3::new(aim[0] as f32, 2.0 + aim[1] as f32, 0.0);
    let got = lux(lum, q, Vec3::new(-aim[0] as f32, -aim[1] as f32, 0.0));
    let want = 0.8 * pattern(0.0, 1.0);
    assert!((got - want).abs() < 1e-4 * want, "{got} vs {want}");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("l.ies"), &t).unwrap();
    let text = format!(
        "[materials.m]\nkd = 0.5\n[[objects]]\nmaterial = \"m\"\nquad = {{ corner = [-2, 0, -2], u = [0, 0, 4], v = [4, 0, 0] }}\n{}",
        luminaire_toml([0.0, 2.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], 1.0)
    );
    let e = file::parse(&text, &dir.path().join("s.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("outside") && e.contains("l.ies"), "{e}");
}

/// Bad input: an unknown length unit (the scene file and its line), a
/// truncated IES file (its own name and line), orient along aim.
#[test]
fn bad_input_names_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let good = ies("axial");
    std::fs::write(dir.path().join("l.ies"), &good).unwrap();
    std::fs::write(dir.path().join("t.ies"), &good[..good.len() / 2]).unwrap();
    let head = "[materials.m]\nkd = 0.5\n[[objects]]\nmaterial = \"m\"\nquad = { corner = [-2, 0, -2], u = [0, 0, 4], v = [4, 0, 0] }\n";
    let p = dir.path().join("s.toml");
    let cases = [
        (
            format!("{head}[units]\nlength = \"yd\"\n"),
            "s.toml:7",
            "yd",
        ),
        (
            format!("{head}[[luminaire]]\nies = \"t.ies\"\nposition = [0, 2, 0]\n"),
            "t.ies:",
            "truncated",
        ),
        (
            format!(
                "{head}[[luminaire]]\nies = \"l.ies\"\nposition = [0, 2, 0]\norient = [0, 3, 0]\n"
            ),
            "s.toml",
            "parallel",
        ),
        (
            format!("{head}[[luminaire]]\nies = \"nope.ies\"\nposition = [0, 2, 0]\n"),
            "nope.ies",
            "",
        ),
    ];
    for (text, at, why) in cases {
        let e = file::parse(&text, &p).unwrap_err().to_string();
        assert!(e.contains(at) && e.contains(why), "{at} {why}: {e}");
    }
}

/// The EULUMDAT seed (`Isym` 2, decimal comma, CRLF): absolute candela
/// are cd/klm x 3 (3000 lm of lamps), mirrored to C 360 - C; its stated
/// flux is the lamps' times LORL 78.5 %.
#[test]
fn a_eulumdat_file_reads_in_absolute_candela() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/lighting/synthetic_bilateral.ldt");
    let (p, _) = twopass::scene::photometry::Photometry::load(&path).unwrap();
    let cdklm = |g: f64, c: f64| -> f64 {
        (200.0 + 150.0 * g.to_radians().cos().powi(2)) * (1.0 + 0.3 * c.to_radians().cos())
    };
    for (g, c) in [(30.0, 60.0), (75.0, 150.0), (45.0, 300.0)] {
        // The file stores C 0..180; C 300 is the plane at 60.
        let stored = if c > 180.0 { 360.0 - c } else { c };
        let want = 3.0 * cdklm(g, stored);
        let got = p.candela(g, c);
        // The file rounds to 0.1 cd/klm (x 3 here).
        assert!((got - want).abs() <= 0.151, "({g}, {c}): {got} vs {want}");
    }
    assert!((p.stated_lumens.unwrap() - 2355.0).abs() < 1e-9);
}
