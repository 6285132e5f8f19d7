//! Illuminance at sensors (issue 20), against closed forms, through the
//! library and the `twopass illuminance` command.
//!
//! - An isotropic luminaire of F lumens at the centre of a sphere of
//!   radius r and reflectance rho (CIE 171:2006's interreflection case in
//!   its integrating-sphere form): a sensor sees F cos / (4 pi d^2)
//!   directly and, from the wall's uniform radiance, rho F / ((1 - rho)
//!   4 pi r^2), the sum of the rho^n series; black (rho = 0) leaves
//!   F / (4 pi r^2). Bound 2 % (the faceted sphere), both preprocesses
//!   at their defaults (measured, rho 0.5: hemi-cube +0.2 to +0.8 %,
//!   ray-cast +0.2 to +1.0 %; the ray-cast was 3-15 % low until its
//!   receivers were kept in front of their flat elements: refinement's
//!   off-centre insets had put them behind the sphere's facets, in the
//!   dark).
//! - A uniform sky L over an open plane gives pi L (683 pi L lux) on the
//!   plane and above it, facing up: every gather ray escapes to the same
//!   radiance, so it is exact up to float rounding (bound 1e-4).
//! - The daylight factor of an open plane under the CIE overcast sky is
//!   100 % (bound 1 %: the gather's noise over the sky's gradient).
//! - Bad input (a sensor line with five numbers, a zero direction, an
//!   unknown output type): an error naming the file and line, non-zero
//!   exit, nothing written.

use std::f64::consts::PI;
use std::path::Path;
use std::process::Command;

use twopass::analysis::{self, Sensor, SensorSettings};
use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::scene::file;
use twopass::scene::settings::Method;
use twopass::Solution;

const F_LM: f64 = 1000.0;

fn iso_ies() -> String {
    let i = F_LM / (4.0 * PI);
    format!(
        "IESNA:LM-63-2002\nTILT=NONE\n1 {F_LM} 1 3 1 1 2 0 0 0\n1 1 10\n0 90 180\n0\n{i} {i} {i}\n"
    )
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn integrating_sphere_and_black_sphere() {
    let r = 2.0;
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "iso.ies", &iso_ies());
    for (rho, method) in [0.0, 0.5]
        .into_iter()
        .flat_map(|rho| [(rho, Method::Hemicube), (rho, Method::Raycast)])
    {
        let text = format!(
            "[materials.grey]\nkd = {rho}\n[[objects]]\nsphere = {{ center = [0, 0, 0], radius = {r}, inward = true, stacks = 16, slices = 32 }}\nmaterial = \"grey\"\n[[luminaire]]\nies = \"iso.ies\"\nposition = [0, 0, 0]\n"
        );
        let p = write(dir.path(), "s.toml", &text);
        let f = file::load(&p).unwrap();
        let mut settings = f.settings;
        settings.solver.method = method;
        let sol = Solution::compute(&f.scene, &settings, &Silent).unwrap();
        let indirect = rho * F_LM / ((1.0 - rho) * 4.0 * PI * r * r);
        // (position, facing, distance to the light or none if facing away).
        let cases = [
            (Vec3::new(0.0, -1.9, 0.0), Vec3::Y, Some(1.9)),
            (Vec3::new(0.5, 0.0, 0.0), Vec3::X, None),
            (Vec3::new(0.0, 0.0, 1.0), -Vec3::Z, Some(1.0)),
            (Vec3::new(1.0, 0.5, 0.0), Vec3::Y, None),
        ];
        let sensors: Vec<Sensor> = cases
            .iter()
            .map(|&(position, direction, _)| Sensor {
                position,
                direction,
            })
            .collect();
        let lux = analysis::illuminance(&sol, &sensors, &SensorSettings::default()).unwrap();
        for (k, &(_, _, d)) in cases.iter().enumerate() {
            let direct = d.map_or(0.0, |d| F_LM / (4.0 * PI * d * d));
            let want = direct + indirect;
            let err = (lux[k] - want).abs();
            assert!(
                err <= 0.02 * want + 1e-6,
                "rho {rho} {method:?} sensor {k}: {} vs {want}",
                lux[k]
            );
        }
    }
}

fn open_plane(sky: &str) -> String {
    format!(
        "[materials.grey]\nkd = 0.3\n[[objects]]\nquad = {{ corner = [-5, 0, -5], u = [0, 0, 10], v = [10, 0, 0] }}\nmaterial = \"grey\"\n[mesh]\nmax_element_size = 2.0\n{sky}"
    )
}

#[test]
fn a_uniform_sky_over_an_open_plane_gives_pi_l() {
    let l = 0.25;
    let f = file::parse(
        &open_plane(&format!("[sky]\nradiance = {l}\n")),
        Path::new("p.toml"),
    )
    .unwrap();
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
    let sensors: Vec<Sensor> = [0.0, 0.8, 2.0]
        .iter()
        .map(|&y| Sensor {
            position: Vec3::new(0.3, y, -0.7),
            direction: Vec3::Y,
        })
        .collect();
    let lux = analysis::illuminance(&sol, &sensors, &SensorSettings::default()).unwrap();
    let want = 683.0 * PI * l;
    for e in lux {
        assert!((e - want).abs() < 1e-4 * want, "{e} vs {want}");
    }
}

fn twopass(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_twopass"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn the_daylight_factor_of_an_open_plane_is_100_percent() {
    let dir = tempfile::tempdir().unwrap();
    // A luminaire and an emitting quad are switched off for the daylight factor.
    write(dir.path(), "iso.ies", &iso_ies());
    let scene = open_plane("[sky]\nmodel = \"cie-overcast\"\nzenith_radiance = 3\n[[luminaire]]\nies = \"iso.ies\"\nposition = [0, 2, 0]\n");
    let s = write(dir.path(), "p.toml", &scene);
    let pts = write(dir.path(), "g.pts", "0 0 0 0 1 0\n1 0.8 -1 0 1 0\n");
    let out = dir.path().join("df.csv");
    let o = twopass(&[
        "illuminance",
        s.to_str().unwrap(),
        "--points",
        pts.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--daylight-factor",
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("x,y,z,dx,dy,dz,lux,daylight_factor_percent")
    );
    let mut n = 0;
    for l in lines {
        let df: f64 = l.rsplit(',').next().unwrap().parse().unwrap();
        assert!((df - 100.0).abs() < 1.0, "{l}");
        n += 1;
    }
    assert_eq!(n, 2);
}

#[test]
fn bad_sensors_are_errors_naming_file_and_line_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let s = write(dir.path(), "p.toml", &open_plane("[sky]\nradiance = 1\n"));
    let out = dir.path().join("out.csv");
    let cases = [
        ("# grid\n0 1 0 0 1 0\n0 1 0 0 1\n", "g.pts:3", "has 5"),
        ("0 1 0 0 0 0\n", "g.pts:1", "zero length"),
    ];
    for (text, at, why) in cases {
        let pts = write(dir.path(), "g.pts", text);
        let o = twopass(&[
            "illuminance",
            s.to_str().unwrap(),
            "--points",
            pts.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.contains(at) && err.contains(why),
            "{err}"
        );
        assert!(!out.exists());
    }
    let pts = write(dir.path(), "g.pts", "0 1 0 0 1 0\n");
    let o = twopass(&[
        "illuminance",
        s.to_str().unwrap(),
        "--points",
        pts.to_str().unwrap(),
        "-o",
        "x.txt",
    ]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains(".csv or .json"));
}

/// The EN 12464-1 grid over a 6 m x 4 m floor at 0.8 m: a 0.5 m border
/// leaves 5 m x 3 m, d = 5 m, p = 0.2 x 5^log10(5) = 0.6155 m, so
/// ceil(5 / p) x ceil(3 / p) = 9 x 5 cells with a sensor at each centre,
/// facing up; the same room in centimetres gives the same grid x 100.
#[test]
fn the_workplane_grid_follows_en_12464_1() {
    for (unit, k) in [("m", 1.0f32), ("cm", 100.0)] {
        let text = format!(
            "[units]\nlength = \"{unit}\"\n[materials.grey]\nkd = 0.3\n[[objects]]\nquad = {{ corner = [0, 0, 0], u = [0, 0, {z}], v = [{x}, 0, 0] }}\nmaterial = \"grey\"\n[mesh]\nmax_element_size = {e}\n[sky]\nradiance = 1\n",
            x = 6.0 * k,
            z = 4.0 * k,
            e = 2.0 * k
        );
        let f = file::parse(&text, Path::new("room.toml")).unwrap();
        let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
        let g = analysis::workplane_grid(sol.mesh(), 0.8 * k).unwrap();
        let p = 0.2 * 5f64.powf(5f64.log10());
        assert!((p - 0.6155).abs() < 1e-3);
        let (nx, nz) = ((5.0 / p).ceil() as usize, (3.0 / p).ceil() as usize);
        assert_eq!((nx, nz), (9, 5));
        assert_eq!(g.len(), nx * nz, "{unit}");
        let first = g[0].position / k;
        let want = Vec3::new(0.5 + 2.5 / 9.0, 0.8, 0.5 + 1.5 / 5.0);
        assert!((first - want).length() < 1e-4, "{unit}: {first}");
        assert!(g.iter().all(|s| s.direction == Vec3::Y));
    }
}

/// A saved solution answers a grid with the same lux as the scene solved
/// in the same command (bitwise: same seeds), JSON carries the rows and
/// the summary, and a solution lit by anything but a CIE sky refuses
/// `--daylight-factor`.
#[test]
fn a_saved_solution_answers_the_same_and_json_has_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "iso.ies", &iso_ies());
    let scene = open_plane("[[luminaire]]\nies = \"iso.ies\"\nposition = [0, 2, 0]\n");
    let s = write(dir.path(), "p.toml", &scene);
    let pts = write(
        dir.path(),
        "g.pts",
        "0 0 0 0 1 0\n1 0.8 -1 0 1 0\n2 1 2 -1 0 0\n",
    );
    let sol = dir.path().join("p.tpsol");
    let o = twopass(&[
        "solve",
        s.to_str().unwrap(),
        "-o",
        sol.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run = |input: &Path, out: &str| {
        let out = dir.path().join(out);
        let o = twopass(&[
            "illuminance",
            input.to_str().unwrap(),
            "--points",
            pts.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stderr).contains("U0"));
        std::fs::read_to_string(out).unwrap()
    };
    assert_eq!(run(&s, "a.csv"), run(&sol, "b.csv"));
    let json: serde_json::Value = serde_json::from_str(&run(&sol, "c.json")).unwrap();
    assert_eq!(json["sensors"].as_array().unwrap().len(), 3);
    // Straight below the 1000 lm isotropic luminaire at 2 m: direct
    // F / (4 pi 4) plus what the grey plane cannot send up to itself (0).
    let e0 = json["sensors"][0]["lux"].as_f64().unwrap();
    let want = F_LM / (4.0 * PI * 4.0);
    assert!((e0 - want).abs() < 1e-3 * want, "{e0} vs {want}");
    let s = &json["summary"];
    assert!(s["u0"].as_f64().unwrap() > 0.0 && s["e_min"].as_f64() <= s["e_mean"].as_f64());
    let out = dir.path().join("df.csv");
    let o = twopass(&[
        "illuminance",
        sol.to_str().unwrap(),
        "--points",
        pts.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--daylight-factor",
    ]);
    assert!(!o.status.success() && !out.exists());
    assert!(String::from_utf8_lossy(&o.stderr).contains("CIE overcast"));
}
