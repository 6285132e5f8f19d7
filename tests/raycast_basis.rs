//! The ray-cast preprocess's sky basis (issue 21): daylight coefficients
//! for scenes the hemi-cube's factors do not fit. Its patches add up to
//! the ray-cast point-in-time solution (a uniform sky, the CIE overcast
//! sky and a Perez hour with its circumsolar brightening), one patch on
//! an open plane is the closed form, its sensors agree with Radiance at
//! three hours of the side-lit room, and it is deterministic.

mod sidelit_hours;

use twopass::analysis::annual::SensorCoefficients;
use twopass::base::color::Rgb;
use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::daylight::DaylightCoefficients;
use twopass::scene::light::patches::{Horizon, SkyPatches};
use twopass::scene::light::perez::{perez_params, sky_vector};
use twopass::scene::light::Sky;
use twopass::scene::settings::{Method, Settings};
use twopass::scene::Scene;
use twopass::solution::Solution;

/// The side-lit room of `tests/data/daylight/sidelit.toml` (its geometry
/// and materials, without `[site]`) at `element` m elements, for the
/// ray-cast preprocess.
fn sidelit(element: f32) -> (Scene, Settings) {
    let text = std::fs::read_to_string(data_path("sidelit.toml")).unwrap();
    let f = twopass::scene::file::parse(&text, &data_path("sidelit.toml")).unwrap();
    let mut settings = f.settings;
    settings.mesh.max_element_size = Some(element);
    settings.solver.threshold = 1e-4;
    settings.solver.method = Method::Raycast;
    (f.scene, settings)
}

fn data_path(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/daylight")
        .join(name)
}

fn data(name: &str) -> String {
    let p = data_path(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The point-in-time ray-cast solution of `scene` under `sky` alone.
fn point_in_time(scene: &Scene, settings: &Settings, sky: Sky) -> Vec<Rgb> {
    let mut s = scene.clone();
    s.daylight_only(Rgb::WHITE);
    s.lights_mut().sky = Some(sky);
    Solution::compute(&s, settings, &Silent)
        .unwrap()
        .vertex_radiosity()
        .to_vec()
}

/// Relative differences of `got` against `want` (green band) over the
/// vertices above 1 % of the mean: (mean of |r|, worst |r|, mean of r).
fn compare(got: &[Rgb], want: &[Rgb]) -> (f64, f64, f64) {
    assert_eq!(got.len(), want.len());
    let avg = want.iter().map(|x| x.g() as f64).sum::<f64>() / want.len() as f64;
    let (mut sum, mut worst, mut bias, mut n) = (0f64, 0f64, 0f64, 0usize);
    for (x, y) in got.iter().zip(want) {
        if (y.g() as f64) > 0.01 * avg {
            let r = x.g() as f64 / y.g() as f64 - 1.0;
            sum += r.abs();
            bias += r;
            worst = worst.max(r.abs());
            n += 1;
        }
    }
    (sum / n as f64, worst, bias / n as f64)
}

/// The basis's representative solution is the ray-cast point-in-time
/// one under the CIE overcast sky, bitwise (the same rays: the binning
/// only adds to them); and the patches' sum under a uniform sky of
/// radiance 1 is the point-in-time solution under that sky, which needs
/// no patch at all (each escaping ray adds pi w to one bin, and the sky's
/// radiance is 1 everywhere): measured 2.6e-5 mean, 8.6e-5 worst, bound
/// 5e-4 (f32 sums of 146 cluster solves, each stopped at the threshold
/// 1e-4 of its own input, against one solve stopped at it).
#[test]
fn the_raycast_patches_add_up_to_the_uniform_sky() {
    let (scene, settings) = sidelit(0.5);
    let patches = SkyPatches::tregenza(Horizon::default());
    let n = patches.len();
    let dc = DaylightCoefficients::compute(&scene, &settings, patches, &Silent).unwrap();
    assert_eq!(dc.report().unconverged, 0);
    let overcast = {
        let mut s = scene.clone();
        s.daylight_only(Rgb::WHITE);
        Solution::compute(&s, &settings, &Silent).unwrap()
    };
    assert_eq!(
        dc.solution().vertex_radiosity(),
        overcast.vertex_radiosity()
    );
    let b = dc.vertex_radiosity(&vec![1.0; n]).unwrap();
    let pit = point_in_time(&scene, &settings, Sky::uniform(Rgb::WHITE));
    let (mean, worst, _) = compare(&b, &pit);
    eprintln!("uniform: mean {mean:.2e}, worst {worst:.2e}");
    assert!(worst < 5e-4, "{worst}");
}

/// Under the CIE overcast sky and a Perez hour (Chicago, 14 March 12:30,
/// an intermediate sky whose sun, 44 degrees up, stands in front of the
/// opening, so the circumsolar brightening is seen by the floor), the
/// patches' sum weighted by the sky vector (`perez::sky_vector`: each
/// patch's mean radiance) equals the point-in-time ray-cast solution
/// under that sky. The rays are the same, so what differs is only the
/// patch's mean standing for the sky across it along each ray: for the
/// overcast sky a few per cent where a vertex sees a sliver of a low
/// patch, and more near the circumsolar peak, which varies by 10x inside
/// its patch. Measured (vertices above 1 % of the mean): overcast mean
/// 1.23 %, worst 8.9 %, bias +0.68 %; Perez mean 1.17 %, worst 6.9 %,
/// bias +0.27 %. Bounds: mean 2 % / 2 %, bias 1.5 % / 1 %, worst 15 % /
/// 15 %. And well below the Monte Carlo noise: the mean difference
/// between two point-in-time solutions of different seeds (the default
/// 256 gather rays a vertex) is 11.0 % / 10.6 %; bound: a quarter of it.
#[test]
fn the_raycast_patches_add_up_to_the_point_in_time_solution() {
    let (scene, settings) = sidelit(0.5);
    let patches = SkyPatches::tregenza(Horizon::default());
    let dc = DaylightCoefficients::compute(&scene, &settings, patches.clone(), &Silent).unwrap();
    // The CIE overcast sky of zenith radiance 1.
    let cie = Sky {
        model: twopass::scene::light::SkyModel::CieOvercast { zenith: Rgb::WHITE },
        up: Vec3::Y,
    };
    // Chicago 03-14 12:30 (the EPW record ending 13:00): DNI 365, DHI 283
    // W m^-2 (EPW fields 15, 16), the sun as `twopass illuminance
    // --weather --time` puts it.
    let sun = Vec3::new(-0.125440, 0.698761, 0.704271).normalize();
    let altitude = (sun.y as f64).asin().to_degrees();
    let params = perez_params(365.0, 283.0, altitude, 73).unwrap();
    let perez = Sky::perez(&params, sun, Vec3::Y, altitude, 0.2);
    for (name, sky, bounds) in [
        ("overcast", cie, (0.02, 0.015, 0.15)),
        ("perez", perez, (0.02, 0.01, 0.15)),
    ] {
        let vector = sky_vector(&patches, &sky, None);
        let b = dc.vertex_radiosity(&vector.radiance).unwrap();
        let pit = point_in_time(&scene, &settings, sky);
        let mut reseeded = settings;
        reseeded.hemicube.seed = 1;
        let noise = compare(&point_in_time(&scene, &reseeded, sky), &pit).0;
        let (mean, worst, bias) = compare(&b, &pit);
        eprintln!("{name}: mean {mean:.4}, worst {worst:.4}, bias {bias:+.4}; seed to seed mean {noise:.4}");
        assert!(
            mean < 0.25 * noise,
            "{name}: {mean} against the noise {noise}"
        );
        assert!(mean < bounds.0, "{name}: mean {mean}");
        assert!(bias.abs() < bounds.1, "{name}: bias {bias}");
        assert!(worst < bounds.2, "{name}: worst {worst}");
    }
}

/// An open plane of reflectance 0.5 in free space, one patch lit at a
/// time: every vertex's radiosity is rho times the patch's projected
/// solid angle (B = rho pi L F_eb), against the binning of the final
/// gather's escaping rays. Each vertex has 256 rays, so a patch of 1/145
/// of the sky gets a couple of them: per vertex it is noise, but the mean
/// over the plane's 625 vertices converges. Measured: the worst patch's
/// mean over the vertices 12.0 % off (bound 20 %), the mean over patches
/// of that 2.3 % (bound 4 %); the ground bin is exactly 0.
#[test]
fn an_open_plane_gets_each_patch_by_its_projected_solid_angle() {
    let text = r#"
[mesh]
max_element_size = 0.1
[solver]
method = "raycast"
[materials.ground]
kd = 0.5
[[objects]]
quad = { corner = [-1, 0, -1], u = [0, 0, 2], v = [2, 0, 0] }
material = "ground"
"#;
    let f = twopass::scene::file::parse(text, std::path::Path::new("plane.toml")).unwrap();
    let patches = SkyPatches::tregenza(Horizon::default());
    let dc = DaylightCoefficients::compute(&f.scene, &f.settings, patches, &Silent).unwrap();
    let p = dc.patches();
    let nv = dc.solution().mesh().n_vertices();
    let (mut worst, mut mean_err) = (0f64, 0f64);
    for b in 1..p.len() {
        let ((lo, hi), (_, width)) = p.bounds(b);
        let projected = width * 0.5 * (hi.sin().powi(2) - lo.sin().powi(2));
        let mean: f64 = (0..nv)
            .map(|v| dc.vertex_row(v)[b].g() as f64 / (0.5 * projected))
            .sum::<f64>()
            / nv as f64;
        worst = worst.max((mean - 1.0).abs());
        mean_err += (mean - 1.0).abs() / (p.len() - 1) as f64;
    }
    assert!((0..nv).all(|v| dc.vertex_row(v)[0].g() == 0.0));
    eprintln!("open plane: worst patch {worst:.4}, mean {mean_err:.4} ({nv} vertices)");
    assert!(worst < 0.20 && mean_err < 0.04, "{worst} {mean_err}");
}

/// The same scene, settings and seed give the same basis, bitwise; a
/// basis with adaptive subdivision is refused as the ray-cast preprocess
/// refuses it.
#[test]
fn the_raycast_basis_is_deterministic() {
    let (scene, settings) = sidelit(1.0);
    let patches = SkyPatches::tregenza(Horizon::default());
    let a = DaylightCoefficients::compute(&scene, &settings, patches.clone(), &Silent).unwrap();
    let b = DaylightCoefficients::compute(&scene, &settings, patches.clone(), &Silent).unwrap();
    let nv = a.solution().mesh().n_vertices();
    assert!((0..nv).all(|v| a.vertex_row(v) == b.vertex_row(v)));
    let mut other = settings;
    other.hemicube.seed = 7;
    let c = DaylightCoefficients::compute(&scene, &other, patches.clone(), &Silent).unwrap();
    assert!((0..nv).any(|v| a.vertex_row(v) != c.vertex_row(v)));
    let mut adaptive = settings;
    adaptive.mesh.adaptive_passes = 1;
    let e = DaylightCoefficients::compute(&scene, &adaptive, patches, &Silent).unwrap_err();
    assert!(e.to_string().contains("hemi-cube"), "{e}");
}

/// The side-lit room's three hours against Radiance (`radiance_hours.csv`,
/// `rtrace -I -ab 7 -ad 4096`, as `tests/annual.rs`'s
/// `three_hours_against_radiance` reads them) through the ray-cast basis:
/// the gendaymtx sky vector and gendaylit's sun of each hour, 4096 sensor
/// rays. Measured (RMS as % of the mean; per-sensor relative RMS): clear
/// 0.29 %, 2.4 %; intermediate 1.19 %, 6.3 %; overcast 1.48 %, 4.9 %
/// (the hemi-cube basis: 0.51, 1.04, 1.50 %). Bounds: the hemi-cube
/// test's, 2, 4, 5 % of the mean and 8 % per sensor.
#[test]
fn three_hours_against_radiance_by_the_raycast_basis() {
    let (scene, settings) = sidelit(0.25);
    let sensors =
        twopass::analysis::parse_points(&data("sidelit.pts"), std::path::Path::new("sidelit.pts"))
            .unwrap();
    let patches = SkyPatches::tregenza(Horizon::default());
    let dc = DaylightCoefficients::compute(&scene, &settings, patches, &Silent).unwrap();
    let coeffs = SensorCoefficients::compute(&dc, &sensors, 4096, 0, &Silent).unwrap();
    sidelit_hours::check(&dc, &coeffs, &sensors);
}
