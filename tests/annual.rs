//! Annual daylight from daylight coefficients (issue 21, item 4): the
//! sky basis is linear in its sky (a CIE overcast and a uniform sky
//! against point-in-time solutions of the same room), a sensor's
//! coefficients integrate a sky vector as the closed forms say (pi L
//! under a uniform sky, each patch's projected solid angle), the sun
//! arrives by its shadow ray, and the metrics of hand-made matrices.

mod sidelit_hours;

use twopass::analysis::annual::{
    illuminance_csv, occupied_epw_hour, Annual, AnnualMetrics, SensorCoefficients,
};
use twopass::analysis::{illuminance, SensorSettings};
use twopass::base::color::Rgb;
use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::daylight::DaylightCoefficients;
use twopass::scene::light::patches::{Horizon, PatchSky, SkyPatches};
use twopass::scene::settings::{Method, Settings};
use twopass::scene::Scene;
use twopass::solution::Solution;

/// The side-lit room of `tests/data/daylight/sidelit.toml` (4 x 6 x 3 m,
/// an unglazed south opening 3 x 1.5 m, LM-83 reflectances) without its
/// `[site]` table, at `element` m elements.
fn sidelit(element: f32) -> (Scene, Settings) {
    let text = format!(
        r#"
[mesh]
max_element_size = {element}
[materials.floor]
kd = 0.2
[materials.wall]
kd = 0.5
[materials.ceiling]
kd = 0.7
[[objects]]
name = "floor"
quad = {{ corner = [0, 0, -6], u = [0, 0, 6], v = [4, 0, 0] }}
material = "floor"
[[objects]]
name = "ceiling"
quad = {{ corner = [0, 3, -6], u = [4, 0, 0], v = [0, 0, 6] }}
material = "ceiling"
[[objects]]
name = "back"
quad = {{ corner = [0, 0, -6], u = [4, 0, 0], v = [0, 3, 0] }}
material = "wall"
[[objects]]
name = "west"
quad = {{ corner = [0, 0, -6], u = [0, 3, 0], v = [0, 0, 6] }}
material = "wall"
[[objects]]
name = "east"
quad = {{ corner = [4, 0, -6], u = [0, 0, 6], v = [0, 3, 0] }}
material = "wall"
[[objects]]
name = "sill"
quad = {{ corner = [0, 0, 0], u = [0, 0.9, 0], v = [4, 0, 0] }}
material = "wall"
[[objects]]
name = "lintel"
quad = {{ corner = [0, 2.4, 0], u = [0, 0.6, 0], v = [4, 0, 0] }}
material = "wall"
[[objects]]
name = "jamb_west"
quad = {{ corner = [0, 0.9, 0], u = [0, 1.5, 0], v = [0.5, 0, 0] }}
material = "wall"
[[objects]]
name = "jamb_east"
quad = {{ corner = [3.5, 0.9, 0], u = [0, 1.5, 0], v = [0.5, 0, 0] }}
material = "wall"
"#
    );
    let f = twopass::scene::file::parse(&text, std::path::Path::new("sidelit.toml")).unwrap();
    let mut settings = f.settings;
    settings.solver.threshold = 1e-4;
    (f.scene, settings)
}

/// A 5 x 4 grid of work-plane sensors (0.8 m, facing up) in the room.
fn room_sensors() -> Vec<twopass::analysis::Sensor> {
    let mut out = Vec::new();
    for i in 0..5 {
        for j in 0..4 {
            out.push(twopass::analysis::Sensor {
                position: Vec3::new(0.5 + j as f32, 0.8, -0.5 - 1.25 * i as f32),
                direction: Vec3::Y,
            });
        }
    }
    out
}

/// The CIE overcast sky of zenith radiance 1 (W sr^-1 m^-2), +y up.
fn cie(d: Vec3) -> f32 {
    if d.y > 0.0 {
        (1.0 + 2.0 * d.y) / 3.0
    } else {
        0.0
    }
}

/// Coefficients times the CIE overcast sky's vector equal the
/// point-in-time illuminance of the room under that sky
/// (`analysis::illuminance`, the same gather rays), within the patches'
/// discretisation: a patch's mean radiance stands for the sky across it,
/// and an element near the opening sees only part of a low patch, over
/// which the CIE sky varies by 17 %. Measured at MF:1: sensors worst
/// 2.4 %, mean 0.8 % (bounds 4 %, 1.5 %); vertices above 1 % of the mean
/// worst 7.8 % (bound 10 %), and less at MF:2.
#[test]
fn coefficients_times_an_overcast_sky_vector_are_the_point_in_time_solution() {
    let (scene, settings) = sidelit(0.5);
    let sensors = room_sensors();
    let rays = 1024;
    let mut overcast = scene.clone();
    overcast.daylight_only(Rgb::WHITE);
    let sol = Solution::compute(&overcast, &settings, &Silent).unwrap();
    let s = SensorSettings {
        gather_rays: rays,
        direct_estimates: 1,
        seed: 0,
    };
    let want = illuminance(&sol, &sensors, &s).unwrap();
    let pit = sol.vertex_radiosity();
    let avg = pit.iter().map(|x| x.g() as f64).sum::<f64>() / pit.len() as f64;
    let mut worst_by_m = Vec::new();
    for m in [1, 2] {
        let patches = SkyPatches::reinhart(m, Horizon::default()).unwrap();
        let sky = patches.mean_radiance(cie, 8);
        let dc = DaylightCoefficients::compute(&scene, &settings, patches, &Silent).unwrap();
        let coeffs = SensorCoefficients::compute(&dc, &sensors, rays, 0, &Silent).unwrap();
        let (mut worst, mut mean) = (0f64, 0f64);
        for (i, &w) in want.iter().enumerate() {
            let r = (coeffs.illuminance(i, &sky) / w - 1.0).abs();
            worst = worst.max(r);
            mean += r / want.len() as f64;
        }
        let b = dc.vertex_radiosity(&sky).unwrap();
        assert_eq!(b.len(), pit.len());
        let mut worst_v = 0f64;
        for (x, y) in b.iter().zip(pit) {
            if (y.g() as f64) > 0.01 * avg {
                worst_v = worst_v.max((x.g() as f64 / y.g() as f64 - 1.0).abs());
            }
        }
        eprintln!("MF:{m}: sensors worst {worst:.4}, mean {mean:.4}; vertices worst {worst_v:.4}");
        assert!(
            worst < 0.04 && mean < 0.015,
            "MF:{m}: sensors {worst}, {mean}"
        );
        assert!(worst_v < 0.10, "MF:{m}: worst vertex error {worst_v}");
        worst_by_m.push(worst_v);
    }
    assert!(worst_by_m[1] < worst_by_m[0], "{worst_by_m:?}");
}

/// Every hemi-cube's empty pixels binned by sky patch add up to its
/// factor to the empty pixels (here read as a uniform sky's irradiance,
/// `pi L` times that factor): the bins lose and double nothing.
#[test]
fn sky_patch_factors_add_up_to_the_empty_factor() {
    let (mut scene, settings) = sidelit(0.75);
    scene.lights_mut().sky = Some(twopass::scene::light::Sky::uniform(Rgb::WHITE));
    let mesh = twopass::mesh::Mesh::build(&scene, &settings.mesh).unwrap();
    let p = std::sync::Arc::new(SkyPatches::tregenza(Horizon::default()));
    let ff = twopass::radiosity::hemicube::FormFactors::compute_with(
        &mesh,
        &settings.hemicube,
        settings.solver.mode,
        None,
        Some(&p),
        &Silent,
    );
    assert!(ff.has_sky_patches());
    let mut worst = 0f32;
    for e in 0..mesh.elements().len() {
        let row = ff.sky_patch_row(e);
        assert!(row.windows(2).all(|w| w[0].0 < w[1].0));
        let s: f32 = row.iter().map(|x| x.1).sum::<f32>() * std::f32::consts::PI;
        worst = worst.max((s - ff.sky_irradiance()[e].g()).abs());
    }
    assert!(worst < 1e-5, "{worst}");
}

/// The sum of every patch's solution is the solution under a uniform sky
/// of radiance 1, which the point-in-time hemi-cube finds by its closed
/// form (`pi L` times the empty factor, no patch lookups): an independent
/// path. Measured 8e-5 relative at worst; bound 1e-3 (f32 sums of 146
/// solves, each converged to 1e-4).
#[test]
fn the_patches_add_up_to_the_uniform_sky() {
    let (scene, settings) = sidelit(0.75);
    let patches = SkyPatches::tregenza(Horizon::default());
    let n = patches.len();
    let dc = DaylightCoefficients::compute(&scene, &settings, patches, &Silent).unwrap();
    assert_eq!(dc.report().unconverged, 0);
    let b = dc.vertex_radiosity(&vec![1.0; n]).unwrap();
    let mut uniform = scene.clone();
    uniform.lights_mut().sky = Some(twopass::scene::light::Sky::uniform(Rgb::WHITE));
    let sol = Solution::compute(&uniform, &settings, &Silent).unwrap();
    let pit = sol.vertex_radiosity();
    let mut worst = 0f64;
    for (x, y) in b.iter().zip(pit) {
        worst = worst.max(((x.g() - y.g()) / y.g().max(1e-3)).abs() as f64);
    }
    eprintln!("uniform: worst {worst:.2e}");
    assert!(worst < 1e-3, "{worst}");
}

/// An open plane (a floor in free space, the sensor above it facing up):
/// a uniform sky vector of radiance L gives pi L exactly (every ray
/// escapes into some patch), and each patch's direct coefficient is 683
/// times its projected solid angle (65 536 stratified rays: measured
/// worst 3.8 % over the 145 patches, the smallest ones near the zenith;
/// bound 6 %); nothing is interreflected above the floor. One patch lit
/// at a time, each vertex's solution is rho times the patch's projected
/// solid angle: the hemi-cube's binning (resolution 100: a patch of 0.04
/// sr is a few hundred pixels, aliased at its outline) and the per-patch
/// solve against the closed form. Measured: a single vertex 22 % off at
/// worst (bound 30 %), each patch's mean over the plane's vertices, whose
/// hemi-cubes are turned at random, 1.5 % (bound 8 %).
#[test]
fn an_open_plane_integrates_the_sky_vector() {
    let text = r#"
[materials.ground]
kd = 0.5
[[objects]]
quad = { corner = [-1, 0, -1], u = [0, 0, 2], v = [2, 0, 0] }
material = "ground"
"#;
    let f = twopass::scene::file::parse(text, std::path::Path::new("plane.toml")).unwrap();
    let patches = SkyPatches::tregenza(Horizon::default());
    let dc = DaylightCoefficients::compute(&f.scene, &f.settings, patches, &Silent).unwrap();
    let sensors = [twopass::analysis::Sensor {
        position: Vec3::new(0.0, 0.01, 0.0),
        direction: Vec3::Y,
    }];
    let c = SensorCoefficients::compute(&dc, &sensors, 65536, 3, &Silent).unwrap();
    let p = dc.patches();
    let l = 2.5f32;
    let e = c.illuminance(0, &vec![l; p.len()]);
    let want = 683.0 * std::f64::consts::PI * l as f64;
    assert!((e / want - 1.0).abs() < 1e-5, "{e} vs {want}");
    assert!(c.interreflected(0).iter().all(|&x| x == 0.0));
    let mut worst = 0f64;
    for b in 1..p.len() {
        let ((lo, hi), (_, width)) = p.bounds(b);
        let projected = width * 0.5 * (hi.sin().powi(2) - lo.sin().powi(2));
        let r = c.direct(0)[b] as f64 / (683.0 * projected) - 1.0;
        worst = worst.max(r.abs());
    }
    eprintln!("patches: worst {worst:.4}");
    assert!(worst < 0.06, "{worst}");
    assert_eq!(
        c.direct(0)[0],
        0.0,
        "the ground is below a sensor facing up"
    );

    // One lit patch at a time: with nothing above the plane, patch b's
    // solution is rho times its projected solid angle at every vertex
    // (B = rho pi L F_eb, F_eb = projected / pi): the hemi-cube's binning
    // and the per-patch solve against the closed form.
    let nv = dc.solution().mesh().n_vertices();
    let (mut worst_b, mut worst_mean) = (0f64, 0f64);
    for b in 1..p.len() {
        let ((lo, hi), (_, width)) = p.bounds(b);
        let projected = width * 0.5 * (hi.sin().powi(2) - lo.sin().powi(2));
        let mut mean = 0.0;
        for v in 0..nv {
            let r = dc.vertex_row(v)[b].g() as f64 / (0.5 * projected);
            worst_b = worst_b.max((r - 1.0).abs());
            mean += r / nv as f64;
        }
        worst_mean = worst_mean.max((mean - 1.0).abs());
    }
    assert!(
        (0..nv).all(|v| dc.vertex_row(v)[0].g() == 0.0),
        "the ground is below the plane"
    );
    eprintln!(
        "one patch lit: worst vertex {worst_b:.4}, worst patch mean over vertices {worst_mean:.4}"
    );
    assert!(
        worst_b < 0.30 && worst_mean < 0.08,
        "{worst_b} {worst_mean}"
    );
}

/// The sun: at an open sensor its direct part is 683 E cos exactly; in
/// the room a sun behind the back wall sends nothing direct, a sun due
/// south through the opening lights the sensors it reaches; and the
/// sun's interreflected part goes through its patch.
#[test]
fn the_sun_arrives_by_its_shadow_ray() {
    let (scene, settings) = sidelit(0.75);
    let patches = SkyPatches::tregenza(Horizon::default());
    let nb = patches.len();
    let dc = DaylightCoefficients::compute(&scene, &settings, patches, &Silent).unwrap();
    let sensors = room_sensors();
    let coeffs = SensorCoefficients::compute(&dc, &sensors, 256, 0, &Silent).unwrap();
    let south = Vec3::new(0.0, 0.5f32.sin(), 0.5f32.cos()); // 28.6 deg up, due south
    let north = Vec3::new(0.0, 0.5f32.sin(), -0.5f32.cos());
    let hours = vec![
        (
            0,
            PatchSky {
                radiance: vec![0.0; nb],
                sun: Some((south, 800.0)),
            },
        ),
        (
            1,
            PatchSky {
                radiance: vec![0.0; nb],
                sun: Some((north, 800.0)),
            },
        ),
        (
            2,
            PatchSky {
                radiance: vec![0.0; nb],
                sun: None,
            },
        ),
    ];
    let a = Annual::compute(&dc, &coeffs, &sensors, &hours, &Silent).unwrap();
    let want = 683.0 * 800.0 * 0.5f32.sin();
    let lit = (0..sensors.len())
        .filter(|&s| (a.direct_sun(s)[0] - want).abs() < 1e-2 * want)
        .count();
    let dark = (0..sensors.len())
        .filter(|&s| a.direct_sun(s)[0] == 0.0)
        .count();
    assert_eq!(lit + dark, sensors.len(), "each sensor sees the sun or not");
    assert!(lit >= 2 && dark >= 2, "lit {lit}, dark {dark}");
    for s in 0..sensors.len() {
        assert_eq!(a.direct_sun(s)[1], 0.0, "the north sun is behind the wall");
        assert_eq!(a.lux(s)[2], 0.0, "no sky, no sun");
        // The sun's interreflected part: its patch's interreflected
        // coefficient times E / Omega.
        let b = dc.patches().bin(south);
        let inter = coeffs.interreflected(s)[b] as f64 * 800.0 / dc.patches().solid_angle(b);
        let got = (a.lux(s)[0] - a.direct_sun(s)[0]) as f64;
        assert!(
            (got - inter).abs() < 1e-3 * inter.max(1.0),
            "{got} vs {inter}"
        );
    }
}

/// The sun's interreflected part through its patch against a
/// point-in-time solution of the room under that point sun (the
/// preprocess's exact shadow rays, then the sensors' gather), at a clear
/// hour's sun (30 deg up, 20 deg west of south): the patch spreads the
/// sun over 12 x 12 degrees, which moves where its light lands. Measured
/// over the 20 sensors: the sum of their indirect illuminance 3.1 %
/// apart, the worst sensor 27 % (bounds 5 % and 32 %).
#[test]
fn the_suns_patch_stands_for_the_sun_indirectly() {
    let (scene, settings) = sidelit(0.5);
    let patches = SkyPatches::tregenza(Horizon::default());
    let nb = patches.len();
    let dc = DaylightCoefficients::compute(&scene, &settings, patches, &Silent).unwrap();
    let sensors = room_sensors();
    let rays = 1024;
    let coeffs = SensorCoefficients::compute(&dc, &sensors, rays, 0, &Silent).unwrap();
    let (alt, azi) = (30f64.to_radians(), 200f64.to_radians());
    let d = Horizon::default().direction(alt, azi);
    let hours = vec![(
        0,
        PatchSky {
            radiance: vec![0.0; nb],
            sun: Some((d, 700.0)),
        },
    )];
    let a = Annual::compute(&dc, &coeffs, &sensors, &hours, &Silent).unwrap();

    let mut sunny = scene.clone();
    sunny.daylight_only(Rgb::WHITE);
    sunny.lights_mut().sky = None;
    sunny.lights_mut().push(twopass::scene::light::Sun {
        direction: d,
        irradiance: Rgb::splat(700.0),
        angular_diameter: 0.0,
    });
    let sol = Solution::compute(&sunny, &settings, &Silent).unwrap();
    let s = SensorSettings {
        gather_rays: rays,
        direct_estimates: 1,
        seed: 0,
    };
    let total = illuminance(&sol, &sensors, &s).unwrap();
    let (mut sum_got, mut sum_want, mut worst) = (0f64, 0f64, 0f64);
    for (i, &t) in total.iter().enumerate() {
        let direct = a.direct_sun(i)[0] as f64;
        let want = t - direct;
        let got = a.lux(i)[0] as f64 - direct;
        sum_got += got;
        sum_want += want;
        worst = worst.max((got / want - 1.0).abs());
    }
    let mean = (sum_got / sum_want - 1.0).abs();
    eprintln!("sun indirect: mean {mean:.4}, worst {worst:.4}");
    assert!(mean < 0.05 && worst < 0.32, "mean {mean}, worst {worst}");
}

/// Metrics of a hand-made matrix: 3 sensors, 10 hours of which 8 are
/// occupied.
#[test]
fn metrics_of_a_hand_made_matrix() {
    let occupied = [true, true, true, true, false, true, true, true, true, false];
    // Sensor 0: always 500 lx (DA 100 %, UDI 100 %); sensor 1: 50 lx
    // except 3 occupied hours at 2500 (DA 37.5 %, UDI 0); sensor 2: 1000
    // lx, 2 occupied hours of direct sun >= 1000 and one unoccupied.
    let mut lux = vec![500f32; 10];
    lux.extend([
        50.0, 2500.0, 50.0, 2500.0, 2500.0, 2500.0, 50.0, 50.0, 50.0, 50.0,
    ]);
    lux.extend([1000f32; 10]);
    let mut sun = vec![0f32; 20];
    sun.extend([0.0, 1000.0, 999.0, 0.0, 5000.0, 0.0, 0.0, 0.0, 1200.0, 0.0]);
    let a = Annual::from_matrices(3, 10, lux, sun).unwrap();
    let m = AnnualMetrics::compute(&a, &occupied).unwrap();
    assert_eq!(m.occupied_hours, 8);
    assert_eq!(m.da300, vec![100.0, 37.5, 100.0]);
    assert_eq!(m.udi100_2000, vec![100.0, 0.0, 100.0]);
    assert_eq!(m.direct_sun_hours, vec![0, 0, 2]);
    assert!((m.sda300_50 - 200.0 / 3.0).abs() < 1e-9);
    assert_eq!(m.ase1000_250, 0.0);
    let json = serde_json::to_value(&m).unwrap();
    assert_eq!(json["DA300"][1], 37.5);
    assert_eq!(json["occupied_hours"], 8);
    assert!(json["blinds"].as_str().unwrap().starts_with("not modelled"));

    // ASE: a sensor with 250 occupied hours of direct sun counts, 249 not.
    let n = 300;
    let occ = vec![true; n];
    let mut sun = vec![0f32; 2 * n];
    for h in 0..250 {
        sun[h] = 2000.0;
    }
    for h in 0..249 {
        sun[n + h] = 2000.0;
    }
    let a = Annual::from_matrices(2, n, vec![0.0; 2 * n], sun).unwrap();
    let m = AnnualMetrics::compute(&a, &occ).unwrap();
    assert_eq!(m.direct_sun_hours, vec![250, 249]);
    assert_eq!(m.ase1000_250, 50.0);
    assert_eq!(m.sda300_50, 0.0);
}

/// LM-83's occupied hours: the EPW records ending at 09:00 through 18:00,
/// 3650 in a year of 365 days.
#[test]
fn the_occupied_year_has_3650_hours() {
    let flags: Vec<bool> = (0..365 * 24)
        .map(|i| occupied_epw_hour(i % 24 + 1))
        .collect();
    assert_eq!(flags.iter().filter(|&&o| o).count(), 3650);
    assert!(!occupied_epw_hour(8) && occupied_epw_hour(9) && occupied_epw_hour(18));
    assert!(!occupied_epw_hour(19));
}

/// Bad arguments are errors with a reason, never panics: a sky vector of
/// the wrong length, flags that do not match the hours, no rays, no
/// occupied hour, mismatched matrices, and the ray-cast preprocess with
/// adaptive subdivision.
#[test]
fn bad_arguments_are_refused() {
    let (scene, settings) = sidelit(1.0);
    let patches = SkyPatches::tregenza(Horizon::default());
    let dc = DaylightCoefficients::compute(&scene, &settings, patches, &Silent).unwrap();
    let sensors = room_sensors();
    assert!(SensorCoefficients::compute(&dc, &sensors, 0, 0, &Silent).is_err());
    let coeffs = SensorCoefficients::compute(&dc, &sensors, 16, 0, &Silent).unwrap();
    let short = vec![(
        0,
        PatchSky {
            radiance: vec![0.0; 10],
            sun: None,
        },
    )];
    let e = Annual::compute(&dc, &coeffs, &sensors, &short, &Silent).unwrap_err();
    assert!(e.to_string().contains("hour 1"), "{e}");
    let e = Annual::compute(&dc, &coeffs, &sensors[..3], &short, &Silent).unwrap_err();
    assert!(e.to_string().contains("sensors"), "{e}");
    assert!(dc.vertex_radiosity(&[1.0; 3]).is_err());
    let a = Annual::from_matrices(1, 2, vec![0.0; 2], vec![0.0; 2]).unwrap();
    assert!(AnnualMetrics::compute(&a, &[true]).is_err());
    assert!(AnnualMetrics::compute(&a, &[false, false]).is_err());
    assert!(Annual::from_matrices(2, 2, vec![0.0; 3], vec![0.0; 3]).is_err());

    // The ray-cast preprocess has a sky basis (tests/raycast_basis.rs),
    // but not with adaptive subdivision, which it refuses as it does for
    // a point-in-time solution.
    let mut raycast = settings;
    raycast.solver.method = Method::Raycast;
    raycast.mesh.adaptive_passes = 1;
    let patches = SkyPatches::tregenza(Horizon::default());
    let e = DaylightCoefficients::compute(&scene, &raycast, patches, &Silent).unwrap_err();
    assert!(e.to_string().contains("hemi-cube"), "{e}");
}

/// `illuminance.csv`: a header naming the hours, one row per sensor in
/// input order.
#[test]
fn the_illuminance_csv_has_a_row_per_sensor() {
    let a = Annual::from_matrices(2, 3, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.26], vec![0.0; 6]).unwrap();
    let sensors = [
        twopass::analysis::Sensor {
            position: Vec3::new(1.0, 0.8, -2.0),
            direction: Vec3::Y,
        },
        twopass::analysis::Sensor {
            position: Vec3::new(2.0, 0.8, -2.0),
            direction: Vec3::Y,
        },
    ];
    let labels: Vec<String> = ["01-01 01", "01-01 02", "01-01 03"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let csv = illuminance_csv(&a, &sensors, &labels);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "sensor,x,y,z,01-01 01,01-01 02,01-01 03");
    assert_eq!(lines[2], "1,2,0.8,-2,4.0,5.0,6.3");
    assert_eq!(lines.len(), 3);
}

/// The folder's files: `illuminance.csv` with a row per sensor,
/// `metrics.json` with the arrays, the grid figures and the command's
/// extras, `metrics.csv`, and with the plot the sDA and ASE pictures.
#[test]
fn the_annual_folder_holds_the_matrices_and_metrics() {
    let (n_s, n_h) = (6, 4);
    let lux: Vec<f32> = (0..n_s * n_h).map(|i| 100.0 * i as f32).collect();
    let sun: Vec<f32> = (0..n_s * n_h)
        .map(|i| if i % 3 == 0 { 2000.0 } else { 0.0 })
        .collect();
    let a = Annual::from_matrices(n_s, n_h, lux, sun).unwrap();
    let m = AnnualMetrics::compute(&a, &[true, true, false, true]).unwrap();
    let sensors: Vec<twopass::analysis::Sensor> = (0..n_s)
        .map(|k| twopass::analysis::Sensor {
            position: Vec3::new((k % 3) as f32, 0.8, -((k / 3) as f32)),
            direction: Vec3::Y,
        })
        .collect();
    let labels: Vec<String> = (1..=n_h).map(|h| format!("01-01 {h:02}")).collect();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("annual");
    let extra = serde_json::json!({ "sky_subdivision": 1 });
    let written =
        twopass::output::annual::write_dir(&out, &sensors, &a, &m, &labels, extra, true).unwrap();
    assert_eq!(written.len(), 5);
    let csv = std::fs::read_to_string(out.join("illuminance.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + n_s);
    assert!(csv.starts_with("sensor,x,y,z,01-01 01,"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(json["DA300"].as_array().unwrap().len(), n_s);
    assert_eq!(json["occupied_hours"], 3);
    assert_eq!(json["sky_subdivision"], 1);
    assert_eq!(json["sDA300_50"], m.sda300_50);
    let mcsv = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    assert_eq!(mcsv.lines().count(), 1 + n_s);
    for png in ["sDA.png", "ASE.png"] {
        let bytes = std::fs::read(out.join(png)).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
    }
    // Mismatched labels write nothing.
    let other = dir.path().join("other");
    let e = twopass::output::annual::write_dir(
        &other,
        &sensors,
        &a,
        &m,
        &labels[..2],
        serde_json::Value::Null,
        false,
    );
    assert!(e.is_err() && !other.exists());
}

/// Reads `tests/data/daylight/` (Radiance's references, `bench/radiance/`).
fn data(name: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/daylight")
        .join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The side-lit room's three hours against Radiance (`radiance_hours.csv`:
/// `rtrace -I -ab 7 -ad 4096` under gendaylit's sky and sun, 8 runs):
/// twopass's annual product at each hour from `gendaymtx`'s MF:1 sky
/// vector of that hour (`gendaymtx_hours.csv`, part `sky`: the sky
/// without the sun, luminance-weighted, x 179 / 683 into our grey
/// radiance) and gendaylit's sun (`gendaylit_hours.txt`: its direction
/// and direct normal illuminance / 683). The direct sun is each sensor's
/// shadow ray, so it equals Radiance's `direct_sun_lux` to float
/// precision; the totals differ by the sky's patches (a patch's mean for
/// the sky across it), the sun's interreflection through its patch, and
/// gendaymtx's Perez against gendaylit's. Measured at 4096 gather rays
/// (RMS as % of the mean; per-sensor relative RMS): clear 0.51 %, 4.9 %;
/// intermediate 1.04 %, 5.9 %; overcast 1.50 %, 5.0 % (Radiance's own
/// two-phase at -ab 7 -ad 8192: 46.6 %, 27.4 %, 1.3 % of the mean).
/// Bounds: 2, 4, 5 % of the mean; 8 % per sensor; direct sun 1 lx.
#[test]
fn three_hours_against_radiance() {
    let (scene, mut settings) = sidelit(0.25);
    settings.solver.threshold = 1e-4;
    let sensors =
        twopass::analysis::parse_points(&data("sidelit.pts"), std::path::Path::new("sidelit.pts"))
            .unwrap();
    let patches = SkyPatches::tregenza(Horizon::default());
    let dc = DaylightCoefficients::compute(&scene, &settings, patches, &Silent).unwrap();
    let coeffs = SensorCoefficients::compute(&dc, &sensors, 4096, 0, &Silent).unwrap();
    sidelit_hours::check(&dc, &coeffs, &sensors);
}

#[test]
fn runs_of_sensors_in_any_order_give_the_whole_grids_year() {
    // Issue 23: the year spread over processes in runs of sensors. Each
    // sensor is seeded by its index in the whole grid, and its year needs
    // no other sensor, so the runs' rows are the whole grid's, bitwise.
    let (scene, settings) = sidelit(1.0);
    let patches = SkyPatches::tregenza(Horizon::default());
    let overcast = patches.mean_radiance(cie, 4);
    let dc = DaylightCoefficients::compute(&scene, &settings, patches, &Silent).unwrap();
    let sensors = room_sensors();
    let south = Vec3::new(0.2, 0.5f32.sin(), 0.5f32.cos()).normalize();
    let hours: Vec<(u32, PatchSky)> = (0..4)
        .map(|h| {
            let radiance = overcast.iter().map(|l| l * (1.0 + h as f32)).collect();
            let sun = (h % 2 == 0).then_some((south, 300.0 * h as f32 + 100.0));
            (h, PatchSky { radiance, sun })
        })
        .collect();
    let (rays, seed) = (64, 11);
    let c = SensorCoefficients::compute(&dc, &sensors, rays, seed, &Silent).unwrap();
    let whole = Annual::compute(&dc, &c, &sensors, &hours, &Silent).unwrap();
    for r in [12..20, 0..5, 5..12, 19..20] {
        let run = &sensors[r.clone()];
        let cr = SensorCoefficients::compute_from(&dc, run, r.start, rays, seed, &Silent).unwrap();
        let year = Annual::compute(&dc, &cr, run, &hours, &Silent).unwrap();
        for (k, s) in r.clone().enumerate() {
            assert_eq!(cr.direct(k), c.direct(s), "sensor {s}");
            assert_eq!(cr.interreflected(k), c.interreflected(s), "sensor {s}");
            assert_eq!(year.lux(k), whole.lux(s), "sensor {s} of run {r:?}");
            assert_eq!(year.direct_sun(k), whole.direct_sun(s), "sensor {s}");
        }
    }
    // Seeded by the run instead of the grid, a run's gathers differ.
    let run = &sensors[5..12];
    let by_run = SensorCoefficients::compute(&dc, run, rays, seed, &Silent).unwrap();
    let year = Annual::compute(&dc, &by_run, run, &hours, &Silent).unwrap();
    assert!((0..run.len()).any(|k| year.lux(k) != whole.lux(5 + k)));
}
