//! The annual run of issue 21 on the side-lit room: the room of
//! `tests/data/daylight/sidelit.toml` (4 x 6 x 3 m, an unglazed south
//! opening, LM-83 reflectances, 0.25 m elements) with its 100 work-plane
//! sensors (the 10 x 10 grid of `sidelit.pts`), a year of 8760 hours.
//! Prints each stage's seconds, best of `N` runs (default 1): the sky
//! basis (mesh, hemi-cubes binned by sky patch, one solve per patch), the
//! sensor coefficients (1024 gather rays a sensor), the hourly product
//! with the sun's shadow rays, the metrics and `illuminance.csv`'s text.
//!
//! The year's skies are made here, so that the bench times the daylight
//! coefficients alone (`twopass annual` reads a weather file through
//! `perez::sky_hours`, 5-7 s of its own): the sun by a textbook declination and hour angle at
//! 42 N (not SPA), a CIE overcast sky of zenith radiance 30 sin(altitude)
//! W sr^-1 m^-2, 600 W m^-2 of direct normal irradiance while the sun is
//! up. The timing depends on the number of sunny hours, not on their sky.
//!
//!     cargo bench --bench annual          # one run
//!     cargo bench --bench annual -- 3     # best of 3

use std::time::Instant;

use twopass::analysis::annual::{
    illuminance_csv, occupied_epw_hour, Annual, AnnualMetrics, SensorCoefficients,
};
use twopass::analysis::Sensor;
use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::daylight::DaylightCoefficients;
use twopass::scene::light::patches::{Horizon, PatchSky, SkyPatches};

const ROOM: &str = r#"
[mesh]
max_element_size = 0.25
[materials.floor]
kd = 0.2
[materials.wall]
kd = 0.5
[materials.ceiling]
kd = 0.7
[[objects]]
quad = { corner = [0, 0, -6], u = [0, 0, 6], v = [4, 0, 0] }
material = "floor"
[[objects]]
quad = { corner = [0, 3, -6], u = [4, 0, 0], v = [0, 0, 6] }
material = "ceiling"
[[objects]]
quad = { corner = [0, 0, -6], u = [4, 0, 0], v = [0, 3, 0] }
material = "wall"
[[objects]]
quad = { corner = [0, 0, -6], u = [0, 3, 0], v = [0, 0, 6] }
material = "wall"
[[objects]]
quad = { corner = [4, 0, -6], u = [0, 0, 6], v = [0, 3, 0] }
material = "wall"
[[objects]]
quad = { corner = [0, 0, 0], u = [0, 0.9, 0], v = [4, 0, 0] }
material = "wall"
[[objects]]
quad = { corner = [0, 2.4, 0], u = [0, 0.6, 0], v = [4, 0, 0] }
material = "wall"
[[objects]]
quad = { corner = [0, 0.9, 0], u = [0, 1.5, 0], v = [0.5, 0, 0] }
material = "wall"
[[objects]]
quad = { corner = [3.5, 0.9, 0], u = [0, 1.5, 0], v = [0.5, 0, 0] }
material = "wall"
"#;

/// The year's 8760 hours as (EPW hour 1..=24, sky vector with the sun).
fn year(p: &SkyPatches) -> Vec<(u32, PatchSky)> {
    let lat = 42f64.to_radians();
    let h = *p.horizon();
    (0..8760)
        .map(|i| {
            let day = (i / 24) as f64;
            let hour = (i % 24 + 1) as u32;
            let decl = 23.44f64.to_radians() * (std::f64::consts::TAU * (day - 80.0) / 365.0).sin();
            let w = ((hour as f64 - 0.5) - 12.0) * 15f64.to_radians();
            let sin_alt = lat.sin() * decl.sin() + lat.cos() * decl.cos() * w.cos();
            let alt = sin_alt.clamp(-1.0, 1.0).asin();
            let cos_azi =
                ((decl.sin() - sin_alt * lat.sin()) / (alt.cos() * lat.cos())).clamp(-1.0, 1.0);
            let azi = if w > 0.0 {
                std::f64::consts::TAU - cos_azi.acos()
            } else {
                cos_azi.acos()
            };
            let up = sin_alt.max(0.0) as f32;
            let radiance = p.mean_radiance(
                |d| {
                    if d.y > 0.0 {
                        30.0 * up * (1.0 + 2.0 * d.y) / 3.0
                    } else {
                        0.0
                    }
                },
                2,
            );
            let sun = (alt > 0.0).then(|| (h.direction(alt, azi), 600.0));
            (hour, PatchSky { radiance, sun })
        })
        .collect()
}

fn main() {
    let runs: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(1);
    let f = twopass::scene::file::parse(ROOM, std::path::Path::new("sidelit.toml"))
        .expect("the room parses");
    let sensors: Vec<Sensor> = (0..100)
        .map(|k| Sensor {
            position: Vec3::new(
                0.2 + 0.4 * (k % 10) as f32,
                0.8,
                -0.3 - 0.6 * (k / 10) as f32,
            ),
            direction: Vec3::Y,
        })
        .collect();
    let patches = SkyPatches::tregenza(Horizon::default());
    let hours = year(&patches);
    let occupied: Vec<bool> = hours.iter().map(|(h, _)| occupied_epw_hour(*h)).collect();
    let labels: Vec<String> = (0..hours.len()).map(|i| format!("h{}", i + 1)).collect();
    let mut best = [f64::INFINITY; 5];
    let mut last = None;
    for _ in 0..runs {
        let t = Instant::now();
        let dc = DaylightCoefficients::compute(&f.scene, &f.settings, patches.clone(), &Silent)
            .expect("the basis");
        let t_basis = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let c = SensorCoefficients::compute(&dc, &sensors, 1024, 0, &Silent).expect("coefficients");
        let t_coeff = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let a = Annual::compute(&dc, &c, &sensors, &hours, &Silent).expect("the year");
        let t_year = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let m = AnnualMetrics::compute(&a, &occupied).expect("metrics");
        let csv = illuminance_csv(&a, &sensors, &labels);
        let t_out = t.elapsed().as_secs_f64();
        let total = t_basis + t_coeff + t_year + t_out;
        for (b, x) in best
            .iter_mut()
            .zip([t_basis, t_coeff, t_year, t_out, total])
        {
            *b = b.min(x);
        }
        last = Some((*dc.report(), m.sda300_50, m.ase1000_250, csv.len()));
    }
    let (r, sda, ase, bytes) = last.expect("at least one run");
    println!(
        "side-lit room: {} elements, {} vertices, {} sky bins; {} sensors x {} hours",
        r.n_elements,
        r.n_vertices,
        r.n_bins,
        sensors.len(),
        hours.len()
    );
    println!(
        "  basis {:.2} s (mesh {:.2}, hemi-cubes + representative solve {:.2}, {} patch solves {:.2})",
        best[0], r.seconds_mesh, r.seconds_preprocess, r.n_bins, r.seconds_basis
    );
    println!("  sensor coefficients (1024 rays) {:.2} s", best[1]);
    println!("  hourly product + sun shadow rays {:.2} s", best[2]);
    println!(
        "  metrics + illuminance.csv text ({bytes} bytes) {:.2} s",
        best[3]
    );
    println!("  total {:.2} s (target <= 60 s); sDA300/50 {sda:.1} %, ASE1000,250 {ase:.1} % (made-up skies)", best[4]);
}
