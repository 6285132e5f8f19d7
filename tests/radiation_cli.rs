//! `twopass radiation` as a user meets it: the example file on a
//! closed box, JSON and CSV with the stated fields, the energy balance in
//! the summary, and bad surfaces files refused with the file and line,
//! exit code 1 and no output left behind.

use std::path::Path;
use std::process::{Command, Output};

fn twopass(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_twopass"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A closed 1 x 1 x 1 box: `A1` the floor, `A2` the ceiling, `walls` the
/// four sides (one object), all facing in.
const BOX: &str = "mtllib m.mtl\nusemtl grey\n\
v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
o A1\nf 1 2 3 4\n\
o A2\nf 5 8 7 6\n\
o walls\nf 1 5 6 2\nf 2 6 7 3\nf 3 7 8 4\nf 4 8 5 1\n";

fn setup(surfaces: &str) -> (tempfile::TempDir, String, String) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("box.obj"), BOX).unwrap();
    std::fs::write(dir.path().join("m.mtl"), "newmtl grey\nKd 0.5 0.5 0.5\n").unwrap();
    std::fs::write(dir.path().join("surfaces.toml"), surfaces).unwrap();
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let (obj, s) = (p("box.obj"), p("surfaces.toml"));
    (dir, obj, s)
}

const EXAMPLE: &str = "[surroundings]          # optional\ntemperature = 300\n\
[surface.A1]\nemissivity = 0.8\ntemperature = 1000\n\
[surface.A2]\nemissivity = 0.5\nheat_flux = 0\n\
[surface.walls]\nemissivity = 0.9\ntemperature = 400\n";

#[test]
fn json_and_csv_hold_every_surface_and_the_balance() {
    let (dir, obj, surfaces) = setup(EXAMPLE);
    let json = dir.path().join("out.json");
    let csv = dir.path().join("out.csv");
    for out in [&json, &csv] {
        let o = twopass(&[
            "radiation",
            &obj,
            "--surfaces",
            &surfaces,
            "--accuracy",
            "exact",
            "-o",
            out.to_str().unwrap(),
            "--gebhart",
        ]);
        if out == &csv {
            // --gebhart is JSON only: refused before any work.
            assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
            assert!(stderr(&o).contains("--gebhart"), "{}", stderr(&o));
            assert!(!csv.exists());
            let o = twopass(&[
                "radiation",
                &obj,
                "--surfaces",
                &surfaces,
                "--accuracy",
                "exact",
                "-o",
                out.to_str().unwrap(),
            ]);
            assert!(o.status.success(), "{}", stderr(&o));
        } else {
            assert!(o.status.success(), "{}", stderr(&o));
            assert!(stderr(&o).contains("energy balance"), "{}", stderr(&o));
        }
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let s = v["surfaces"].as_array().unwrap();
    let names: Vec<&str> = s.iter().map(|x| x["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["A1", "A2", "walls"], "the model's order");
    for x in s {
        for k in [
            "area",
            "temperature",
            "heat_flux",
            "heat_rate",
            "radiosity",
            "irradiation",
        ] {
            assert!(x[k].as_f64().is_some(), "{k} in {x}");
        }
        let (q, j, g) = (
            x["heat_flux"].as_f64().unwrap(),
            x["radiosity"].as_f64().unwrap(),
            x["irradiation"].as_f64().unwrap(),
        );
        assert!((q - (j - g)).abs() <= 1e-9 * j.abs(), "q = J - G: {x}");
    }
    assert_eq!(s[0]["temperature"].as_f64(), Some(1000.0));
    assert_eq!(s[1]["heat_flux"].as_f64(), Some(0.0));
    // The re-radiating ceiling lies between the walls and the floor.
    let t2 = s[1]["temperature"].as_f64().unwrap();
    assert!(t2 > 400.0 && t2 < 1000.0, "{t2}");
    // Closed box: the rates add to what the (unseen) surroundings take.
    let sum: f64 = s.iter().map(|x| x["heat_rate"].as_f64().unwrap()).sum();
    let summary = &v["summary"];
    let taken = summary["surroundings_heat_rate"].as_f64().unwrap();
    assert!((sum - taken).abs() <= 1e-9 * s[0]["heat_rate"].as_f64().unwrap().abs());
    assert!(summary["balance_relative"].as_f64().unwrap() < 1e-9);
    assert_eq!(summary["surroundings_temperature"].as_f64(), Some(300.0));
    // Gebhart rows sum to 1 over the surfaces and the surroundings.
    let b = v["gebhart"]["B"].as_array().unwrap();
    assert_eq!(v["gebhart"]["to"].as_array().unwrap().len(), 4);
    for row in b {
        let sum: f64 = row
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .sum();
        assert!((sum - 1.0).abs() < 1e-9, "{row}");
    }
    // The CSV: the header, then the same rows.
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("name,area,temperature,heat_flux,heat_rate,radiosity,irradiation")
    );
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .skip(1)
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(first[3], s[0]["heat_rate"].as_f64().unwrap());
    assert!(text.contains("# energy balance"));
}

fn assert_refused(surfaces_text: &str, want: &[&str]) {
    let (dir, obj, surfaces) = setup(surfaces_text);
    let out = dir.path().join("out.csv");
    let o = twopass(&[
        "radiation",
        &obj,
        "--surfaces",
        &surfaces,
        "--resolution",
        "16",
        "--subdivisions",
        "2",
        "-o",
        out.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    for w in want {
        assert!(e.contains(w), "`{w}` not in: {e}");
    }
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| {
            let n = Path::new(n);
            n.extension().is_some_and(|x| x == "csv" || x == "tmp")
        })
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

#[test]
fn bad_surfaces_files_name_the_file_and_line() {
    let rest = "[surface.A2]\nemissivity = 0.5\nheat_flux = 0\n[surface.walls]\nemissivity = 0.9\ntemperature = 400\n";
    assert_refused(
        &format!("[surface.A1]\nemissivity = 1.2\ntemperature = 1000\n{rest}"),
        &["surfaces.toml:2", "emissivity 1.2 outside (0, 1]"],
    );
    assert_refused(
        &format!("[surface.A1]\nemissivity = 0.8\ntemperature = 0\n{rest}"),
        &["surfaces.toml:3", "temperature 0 K is not above 0"],
    );
    assert_refused(
        &format!("[surface.A1]\nemissivity = 0.8\ntemperature = 900\n{rest}[surface.A3]\nemissivity = 0.5\nheat_flux = 0\n"),
        &["surfaces.toml:10", "`A3` is not an object of the model"],
    );
    assert_refused(rest, &["surfaces.toml", "A1"]);
    assert_refused("[surface.A1\n", &["surfaces.toml:1"]);
}
