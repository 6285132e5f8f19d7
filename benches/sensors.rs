//! Sensors per second from a saved solution (issue 20): Sibenik
//! (`examples/sibenik`, 75 284 triangles) solved once at the defaults and
//! saved, then read back and asked for 10 000 sensors (a 100 x 100 grid
//! over the nave's floor box at 1 m, facing up, 256 gather rays and 16
//! direct estimates each: `twopass illuminance`'s defaults). Prints the
//! load and sensor seconds, best of `N` runs (default 3), and the grid's
//! summary.
//!
//!     cargo bench --bench sensors          # best of 3
//!     cargo bench --bench sensors -- 5

use std::path::Path;
use std::time::Instant;

use twopass::analysis::{self, Sensor, SensorSettings, Summary};
use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::scene::file;
use twopass::Solution;

fn main() {
    let runs: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(3);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/sibenik/scene.toml");
    let f = file::load(&path).expect("examples/sibenik/scene.toml loads");
    let t = Instant::now();
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).expect("solves");
    let t_solve = t.elapsed().as_secs_f64();
    let dir = tempfile::tempdir().expect("a temporary folder");
    let saved = dir.path().join("sibenik.tpsol");
    sol.save(&saved).expect("saves");
    drop(sol);
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for p in f.scene.polygons().iter().flat_map(|p| p.vertices.iter()) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let n = 100;
    let inset = 0.1;
    let sensors: Vec<Sensor> = (0..n * n)
        .map(|k| {
            let (i, j) = ((k % n) as f32, (k / n) as f32);
            let u = inset + (1.0 - 2.0 * inset) * (i + 0.5) / n as f32;
            let v = inset + (1.0 - 2.0 * inset) * (j + 0.5) / n as f32;
            Sensor {
                position: Vec3::new(
                    lo.x + u * (hi.x - lo.x),
                    lo.y + 1.0,
                    lo.z + v * (hi.z - lo.z),
                ),
                direction: Vec3::Y,
            }
        })
        .collect();
    let (mut best_load, mut best_sensors) = (f64::INFINITY, f64::INFINITY);
    let mut summary = None;
    for _ in 0..runs {
        let t = Instant::now();
        let sol = Solution::load(&saved).expect("reads back");
        let t_load = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let lux =
            analysis::illuminance(&sol, &sensors, &SensorSettings::default()).expect("sensors");
        let t_sensors = t.elapsed().as_secs_f64();
        best_load = best_load.min(t_load);
        best_sensors = best_sensors.min(t_sensors);
        summary = Some(Summary::of(&lux));
    }
    println!(
        "sibenik: solve {t_solve:.2} s; from the saved solution, best of {runs}: load {best_load:.2} s, {} sensors {best_sensors:.2} s ({:.0} sensors/s, {} threads)",
        sensors.len(),
        sensors.len() as f64 / best_sensors,
        rayon::current_num_threads()
    );
    if let Some(s) = summary {
        println!("  {s}");
    }
}
