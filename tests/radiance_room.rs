//! Against Radiance (issue 20): the luminaire room of
//! `bench/radiance/room.py` (two RAB downlights through `ies2rad` in a
//! 6 x 3 x 4 m grey room, the EN 12464-1 work plane at 0.8 m), whose
//! reference lux are committed in `tests/data/lighting/radiance_room.csv`
//! (`rtrace -I -ab 8 -ad 8192 -aa 0 -lw 1e-6 -u+`, the mean of 4 runs;
//! standard error 0.02 % per sensor), so this test needs no Radiance.
//!
//! twopass from `tests/data/lighting/room.toml` (hemi-cube preprocess at
//! its defaults, 256 gather rays and 16 direct estimates per sensor):
//! measured 0.09 % RMS and 0.3 % at worst per sensor on the quiet
//! machine; bounds 0.5 % RMS (the target is 3 %) and 1 % per
//! sensor.
//!
//! The side-lit room (the second test) has a Radiance and a Mitsuba 3
//! reference, which agree with each other.

use std::path::Path;

use twopass::analysis::{self, SensorSettings};
use twopass::base::progress::Silent;
use twopass::scene::file;
use twopass::Solution;

#[test]
fn the_luminaire_room_matches_radiance_per_sensor() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/lighting");
    let f = file::load(&dir.join("room.toml")).unwrap();
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
    let sensors = analysis::workplane_grid(sol.mesh(), 0.8).unwrap();
    let refs = reference(&dir.join("radiance_room.csv"));
    assert_eq!(refs.len(), sensors.len());
    let lux = analysis::illuminance(&sol, &sensors, &SensorSettings::default()).unwrap();
    let mut sum2 = 0.0;
    for ((s, r), e) in sensors.iter().zip(&refs).zip(&lux) {
        let p = s.position;
        let at = [p.x as f64, p.y as f64, p.z as f64];
        assert!((0..3).all(|k| (at[k] - r[k]).abs() < 1e-4), "{p} vs {r:?}");
        let rel = e / r[3] - 1.0;
        assert!(
            rel.abs() < 0.01,
            "sensor at {p}: {e} lx vs Radiance {} lx",
            r[3]
        );
        sum2 += rel * rel;
    }
    let rms = (sum2 / lux.len() as f64).sqrt();
    assert!(rms < 0.005, "RMS {rms}");
}

/// The reference lux or daylight factors of a CSV (`x,y,z,value,...`).
fn reference(path: &Path) -> Vec<[f64; 4]> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('x'))
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

/// The RMS and the largest of `got / want - 1`.
fn errors(got: &[f64], want: &[[f64; 4]]) -> (f64, f64) {
    assert_eq!(got.len(), want.len());
    let rel: Vec<f64> = got.iter().zip(want).map(|(g, w)| g / w[3] - 1.0).collect();
    let rms = (rel.iter().map(|r| r * r).sum::<f64>() / rel.len() as f64).sqrt();
    (rms, rel.iter().fold(0.0, |m: f64, r| m.max(r.abs())))
}

/// The side-lit room's daylight factor against Radiance
/// (`bench/radiance/dayroom.py`: the CIE overcast sky as a `brightfunc`
/// of its own, no ground, `rtrace -I -ab 12 -ad 131072 -aa 0 -lw 1e-6
/// -u+`, 4 runs, standard error at most 0.5 % per sensor;
/// `tests/data/lighting/radiance_dayroom.csv`) and against Mitsuba 3
/// (`bench/mitsuba/mitsuba_dayroom.py`: an `irradiancemeter` per sensor,
/// the sky as an envmap, 4 x 2^20 paths, standard error at most 0.6 %;
/// `tests/data/lighting/mitsuba_dayroom.csv`), 65 536 gather rays per
/// sensor (4096 leave 2.6 % RMS of noise: the window's low sky is a small
/// solid angle that only the gather finds). The references agree to
/// 0.36 % RMS, 0.9 % at worst. Measured, hemi-cube preprocess: 0.38 %
/// RMS, 1.2 % at worst against Radiance; 0.31 %, 0.8 % against Mitsuba.
/// Bounds 1 % RMS (the target is 3 %) and 2.5 % per sensor.
///
/// The first Radiance reference (gensky's sky, `-ab 8 -ad 8192`) put
/// twopass 6-21 % high at the back of the room: gensky's skybright.cal
/// fades the sky into the (black) ground below 15 degrees, which is all
/// the back of the room sees through the window, and `-ad 8192` had not
/// converged there (5 % low); see the script's notes.
#[test]
fn the_side_lit_room_daylight_factor_against_radiance_and_mitsuba() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/lighting");
    let mut f = file::load(&dir.join("dayroom.toml")).unwrap();
    let eh = 10_000.0;
    let lz = eh / 683.0 * 9.0 / (7.0 * std::f64::consts::PI);
    f.scene.daylight_only(twopass::Rgb::splat(lz as f32));
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
    let sensors = analysis::workplane_grid(sol.mesh(), 0.8).unwrap();
    let radiance = reference(&dir.join("radiance_dayroom.csv"));
    let mitsuba = reference(&dir.join("mitsuba_dayroom.csv"));
    assert_eq!(radiance.len(), sensors.len());
    for (q, (r, m)) in sensors.iter().zip(radiance.iter().zip(&mitsuba)) {
        let p = q.position;
        let at = [p.x as f64, p.y as f64, p.z as f64];
        assert!((0..3).all(|k| (at[k] - r[k]).abs() < 1e-4 && (at[k] - m[k]).abs() < 1e-4));
    }
    let (rms, worst) = errors(&mitsuba.iter().map(|m| m[3]).collect::<Vec<_>>(), &radiance);
    assert!(
        rms < 0.01 && worst < 0.02,
        "the references disagree: RMS {rms}, worst {worst}"
    );
    let s = SensorSettings {
        gather_rays: 65_536,
        ..SensorSettings::default()
    };
    let df: Vec<f64> = analysis::illuminance(&sol, &sensors, &s)
        .unwrap()
        .iter()
        .map(|e| 100.0 * e / eh)
        .collect();
    for (name, want) in [("Radiance", &radiance), ("Mitsuba", &mitsuba)] {
        let (rms, worst) = errors(&df, want);
        eprintln!("against {name}: RMS {rms:.4}, worst {worst:.4}");
        assert!(rms < 0.01, "against {name}: RMS {rms}");
        for (q, (d, w)) in sensors.iter().zip(df.iter().zip(want.iter())) {
            assert!(
                (d / w[3] - 1.0).abs() < 0.025,
                "sensor at {}: DF {d} % vs {name} {} %",
                q.position,
                w[3]
            );
        }
    }
}
