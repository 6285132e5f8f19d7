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
    let text = std::fs::read_to_string(dir.join("radiance_room.csv")).unwrap();
    let refs: Vec<[f64; 4]> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('x'))
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect();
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

/// The side-lit room's daylight factor against Radiance
/// (`bench/radiance/dayroom.py`: `gensky -c -g 0`, `rtrace -I -ab 8 -ad
/// 8192 -aa 0 -u+`, 4 runs, standard error at most 2.7 % per sensor;
/// `tests/data/lighting/radiance_dayroom.csv`), 4096 gather rays per
/// sensor. Measured: 7.8 % RMS, +5 % mean, 21 % at worst, within 5 %
/// in the half of the room by the window and 6-21 % high at the back
/// (both preprocesses alike, so not the hemi-cube's sky through the
/// window; not yet explained). The 3 % RMS is NOT met: the bounds
/// here (10 % RMS, 30 % per sensor, 6 % in the front half) hold the measured
/// state so that it cannot get worse unseen.
#[test]
fn the_side_lit_room_daylight_factor_against_radiance() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/lighting");
    let mut f = file::load(&dir.join("dayroom.toml")).unwrap();
    let eh = 10_000.0;
    let lz = eh / 683.0 * 9.0 / (7.0 * std::f64::consts::PI);
    f.scene.daylight_only(twopass::Rgb::splat(lz as f32));
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
    let sensors = analysis::workplane_grid(sol.mesh(), 0.8).unwrap();
    let text = std::fs::read_to_string(dir.join("radiance_dayroom.csv")).unwrap();
    let refs: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('x'))
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(refs.len(), sensors.len());
    let s = SensorSettings {
        gather_rays: 4096,
        ..SensorSettings::default()
    };
    let lux = analysis::illuminance(&sol, &sensors, &s).unwrap();
    let mut sum2 = 0.0;
    for ((q, r), e) in sensors.iter().zip(&refs).zip(&lux) {
        let df = 100.0 * e / eh;
        let rel = df / r[3] - 1.0;
        let bound = if q.position.x < 3.0 { 0.06 } else { 0.3 };
        assert!(
            rel.abs() < bound,
            "sensor at {}: DF {df} % vs Radiance {} %",
            q.position,
            r[3]
        );
        sum2 += rel * rel;
    }
    let rms = (sum2 / lux.len() as f64).sqrt();
    assert!(rms < 0.10, "RMS {rms}");
}
