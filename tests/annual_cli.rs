//! `twopass annual` end to end (issue 21, item 4): the side-lit room of
//! `tests/data/daylight/` over the Chicago TMY3 year against Radiance's
//! two-phase result (`radiance_annual_summary.json`, `radiance_annual.csv`:
//! `rfluxmtx -ab 7 -ad 8192`, the suns by `rcontrib -ab 0`), and bad
//! arguments refused before any work, writing nothing.

use std::path::{Path, PathBuf};
use std::process::Command;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/daylight")
        .join(name)
}

fn twopass(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_twopass"))
        .args(args)
        .output()
        .expect("twopass runs")
}

/// The room's year at the scene's 0.25 m elements: sDA300/50 and
/// ASE1000,250 within 3 percentage points of Radiance's (measured: 100 %
/// and 40 %, both equal to Radiance's); per sensor, DA300 within 3 points
/// RMS (measured 0.81), UDI100-2000 within 4 points RMS (measured 2.11;
/// against Radiance's sun-exact variant 1.39), direct-sun hours within 20
/// hours RMS (measured 9.8: one ray at the sun's centre against Radiance's
/// 0.533 degree disc, SPA against gendaylit's sun positions).
#[test]
fn the_side_lit_rooms_year_agrees_with_radiance() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("annual");
    let o = twopass(&[
        "annual",
        data("sidelit.toml").to_str().unwrap(),
        "--weather",
        data("chicago_ohare_tmy3.epw").to_str().unwrap(),
        "--points",
        data("sidelit.pts").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--plot",
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let r: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(data("radiance_annual_summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(m["occupied_hours"], 3650);
    assert!(m["blinds"].as_str().unwrap().starts_with("not modelled"));
    for key in ["sDA300_50", "ASE1000_250"] {
        let (ours, theirs) = (m[key].as_f64().unwrap(), r[key].as_f64().unwrap());
        eprintln!("{key}: {ours} vs Radiance {theirs}");
        assert!((ours - theirs).abs() <= 3.0, "{key}: {ours} vs {theirs}");
    }
    let reference = std::fs::read_to_string(data("radiance_annual.csv")).unwrap();
    let rows: Vec<Vec<f64>> = reference
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("sensor"))
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 100);
    let rms = |key: &str, col: usize| {
        let ours = m[key].as_array().unwrap();
        let s: f64 = rows
            .iter()
            .zip(ours)
            .map(|(r, o)| (o.as_f64().unwrap() - r[col]).powi(2))
            .sum();
        (s / rows.len() as f64).sqrt()
    };
    let (da, udi, sun) = (
        rms("DA300", 4),
        rms("UDI100_2000", 5),
        rms("direct_sun_hours", 6),
    );
    eprintln!("per sensor RMS: DA300 {da:.2}, UDI {udi:.2}, direct-sun hours {sun:.1}");
    assert!(da < 3.0 && udi < 4.0 && sun < 20.0, "{da} {udi} {sun}");
    let csv = std::fs::read_to_string(out.join("illuminance.csv")).unwrap();
    let mut lines = csv.lines();
    let head = lines.next().unwrap();
    assert_eq!(head.split(',').count(), 4 + 8760);
    assert!(head.starts_with("sensor,x,y,z,01-01 01,"));
    assert_eq!(lines.count(), 100);
    for f in ["metrics.csv", "sDA.png", "ASE.png"] {
        assert!(out.join(f).is_file(), "{f}");
    }
}

/// Linearity: an hour of the annual result is the point-in-time
/// `illuminance --weather --time` of that hour (the sun at the middle of
/// the hour in both), at 4096 gather rays in both; the overcast hour
/// (03-31, record 12: no sun) differs only by the patches' discretisation
/// and the two gathers' noise, the intermediate one (03-14, record 13)
/// also by the sun's interreflected part, which the annual run spreads
/// over the sun's patch while the point-in-time solve lights the floor
/// with the sun itself. Bounds on the mean and the per-sensor RMS
/// relative difference, the measured figures beside each.
#[test]
fn an_annual_hour_is_the_point_in_time_result() {
    an_annual_hour_against_point_in_time(
        &[],
        &[
            // Measured: -0.42 % and 0.76 % RMS.
            ("03-31 12", "03-31 11:30", 0.01, 0.02),
            // Measured: -0.21 % and 1.53 % RMS.
            ("03-14 13", "03-14 12:30", 0.01, 0.04),
        ],
    );
}

/// The same through the ray-cast preprocess's sky basis
/// (`--preprocess raycast`, both commands): the annual hour against the
/// point-in-time ray-cast solution, which lights the room with the sun
/// itself and refines its receivers along the sun patch's edges. The
/// hemi-cube test's bounds; measured beside each.
#[test]
fn an_annual_hour_is_the_point_in_time_result_by_raycast() {
    an_annual_hour_against_point_in_time(
        &["--preprocess", "raycast"],
        &[
            // Measured: -0.42 % and 0.79 % RMS.
            ("03-31 12", "03-31 11:30", 0.01, 0.02),
            // Measured: -0.12 % and 1.87 % RMS.
            ("03-14 13", "03-14 12:30", 0.01, 0.04),
        ],
    );
}

/// Runs `twopass annual` and `twopass illuminance --time` on the side-lit
/// room with `flags`, and bounds each of `hours` (annual column, time,
/// mean bound, per-sensor RMS bound) as the tests above say.
fn an_annual_hour_against_point_in_time(flags: &[&str], hours: &[(&str, &str, f64, f64)]) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("annual");
    let (scene, weather, points) = (
        data("sidelit.toml"),
        data("chicago_ohare_tmy3.epw"),
        data("sidelit.pts"),
    );
    let args = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
        v.extend(flags.iter().map(|s| s.to_string()));
        v.extend(
            [
                scene.to_str().unwrap(),
                "--weather",
                weather.to_str().unwrap(),
                "--points",
                points.to_str().unwrap(),
                "--rays",
                "4096",
                "-q",
            ]
            .iter()
            .map(|s| s.to_string()),
        );
        v
    };
    let a: Vec<String> = args(&["annual"])
        .into_iter()
        .chain(["-o".into(), out.to_str().unwrap().into()])
        .collect();
    let o = twopass(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("illuminance.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    for &(label, time, mean_bound, rms_bound) in hours {
        let col = head
            .iter()
            .position(|h| *h == label)
            .expect("the hour's column");
        let annual: Vec<f64> = rows.iter().map(|r| r[col].parse().unwrap()).collect();
        let e = dir.path().join("e.csv");
        let p: Vec<String> = args(&["illuminance"])
            .into_iter()
            .chain([
                "--time".into(),
                time.into(),
                "-o".into(),
                e.to_str().unwrap().into(),
            ])
            .collect();
        let o = twopass(&p.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let point: Vec<f64> = std::fs::read_to_string(&e)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
            .collect();
        assert_eq!(point.len(), annual.len());
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let (ma, mp) = (mean(&annual), mean(&point));
        let rms = (annual
            .iter()
            .zip(&point)
            .map(|(a, p)| ((a - p) / p).powi(2))
            .sum::<f64>()
            / point.len() as f64)
            .sqrt();
        eprintln!("{label}: annual mean {ma:.1} lx, point-in-time {mp:.1} lx ({:+.2} %), per-sensor RMS {:.2} %", 100.0 * (ma / mp - 1.0), 100.0 * rms);
        assert!((ma / mp - 1.0).abs() <= mean_bound, "{label}: {ma} vs {mp}");
        assert!(rms <= rms_bound, "{label}: RMS {rms}");
    }
}

/// Bad flags and files are refused with a reason naming them, before any
/// work, and nothing is written.
#[test]
fn bad_annual_arguments_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let scene = data("sidelit.toml");
    let epw = data("chicago_ohare_tmy3.epw");
    let pts = data("sidelit.pts");
    let missing = dir.path().join("missing.epw");
    let (s, e, p, o, m) = (
        scene.to_str().unwrap(),
        epw.to_str().unwrap(),
        pts.to_str().unwrap(),
        out.to_str().unwrap(),
        missing.to_str().unwrap(),
    );
    // (weather, points, extra flags, what the message names)
    let cases: [(&str, &str, &[&str], &str); 5] = [
        (e, p, &["--sky-subdivision", "3"], "--sky-subdivision 3"),
        (e, p, &["--rays", "0"], "--rays 0"),
        (e, p, &["--sky-radiance", "1"], "weather file gives"),
        (m, p, &[], "missing.epw"),
        (e, e, &[], "chicago_ohare_tmy3.epw"),
    ];
    for (weather, points, extra, want) in cases {
        let mut args = vec![
            "annual",
            s,
            "--weather",
            weather,
            "--points",
            points,
            "-o",
            o,
        ];
        args.extend_from_slice(extra);
        let r = twopass(&args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{extra:?} succeeded");
        assert!(err.contains(want), "{extra:?}: {err}");
        assert!(!out.exists(), "{extra:?} wrote {}", out.display());
    }
}
