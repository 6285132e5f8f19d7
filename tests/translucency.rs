//! Diffuse transmission (the paper's 3.11): a two-sided translucent sheet
//! splitting a closed 2 x 1 x 1 box, lit from one half.
//!
//! - The energy bookkeeping closes: emitted = absorbed + escaped + unshot,
//!   to 1e-9, with escaped below 0.5 % (a closed box loses only hemi-cube
//!   closure error).
//! - With Td > 0 the dark half is lit, by about the transmitted share.
//! - The magnitude, in closed form: in mode direct the sheet's back face
//!   has td pi L F(lamp) and its front kd pi L F(lamp) (3e-3 of the peak);
//!   after the lamp's and the sheet's shots, a floor that sees the lamp only
//!   through the sheet has kd B_back F(floor -> sheet) (2e-3).
//! - With Td = 0 the sheet is opaque: the far half stays black (to 1e-5 of
//!   what Td = 0.5 gives it). That the transmission path with Td = 0 is
//!   bitwise the opaque solver is tested in `radiosity::hemicube::system`.

use std::f64::consts::PI;
use std::path::Path;

use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::radiosity::hemicube::exact;
use twopass::scene::file;
use twopass::scene::settings::{Mode, Settings};
use twopass::Solution;

/// The box with a sheet at x = 1 of material `sheet`; the floor of the left
/// half emits.
fn scene(sheet: &str) -> String {
    format!(
        r#"
[materials.wall]
kd = 0.6
[materials.lamp]
kd = 0.6
emission = 1.0
[materials.sheet]
{sheet}

[[objects]]
name = "room"
box = {{ min = [0, 0, 0], max = [2, 1, 1], inward = true }}
material = "wall"
[[objects]]
name = "lamp"
quad = {{ corner = [0.2, 0.001, 0.2], u = [0, 0, 0.6], v = [0.6, 0, 0] }}
material = "lamp"
[[objects]]
name = "sheet"
polygon = [[1, 0, 0], [1, 1, 0], [1, 1, 1], [1, 0, 1]]
material = "sheet"
"#
    )
}

fn solve(sheet: &str) -> Solution {
    let f = file::parse(&scene(sheet), Path::new("box.toml")).unwrap();
    let mut settings = Settings::default();
    settings.mesh.max_element_size = Some(0.1);
    settings.mesh.max_patch_size = Some(0.25);
    settings.solver.threshold = 1e-7;
    Solution::compute(&f.scene, &settings, &Silent).unwrap()
}

/// Area-weighted mean radiosity (green band) of the room's elements with
/// centres beyond x = 1 (the far half).
fn far_half(sol: &Solution) -> f64 {
    let mesh = sol.mesh();
    let (mut s, mut a) = (0.0, 0.0);
    for (e, el) in mesh.elements().iter().enumerate() {
        let obj = &mesh.object_names()[mesh.surface_of(e).object.0 as usize];
        if obj == "room" && el.centre.x > 1.0 {
            s += sol.element_radiosity()[e].g() as f64 * el.area;
            a += el.area;
        }
    }
    s / a
}

#[test]
fn a_translucent_sheet_passes_light_and_conserves_energy() {
    let sol = solve("kd = 0.3\ntd = 0.5");
    let r = sol.report().solve;
    let closing = r.emitted_power - r.absorbed_power - r.escaped_power - r.unshot_power;
    // Measured 1.2e-13 (f64 bookkeeping: only rounding) and escaped 3.3e-3.
    assert!(closing.abs() < 1e-9 * r.emitted_power, "{r:?}");
    assert!(r.escaped_power.abs() < 0.005 * r.emitted_power, "{r:?}");
    let lit = far_half(&sol);
    assert!(lit > 0.01, "the far half is lit through the sheet: {lit}");
    // The light reaching the far half is nearly proportional to Td (light
    // bouncing back through the sheet adds a little): halving Td halves it
    // to within 3 % (measured: ratio 2.028).
    let half = far_half(&solve("kd = 0.3\ntd = 0.25"));
    let ratio = lit / half;
    eprintln!("far half at td 0.5 / at td 0.25: {ratio:.4}");
    assert!((ratio - 2.0).abs() < 0.06, "ratio {ratio}");
}

#[test]
fn an_opaque_sheet_transmits_nothing() {
    // With Td = 0 nothing passes the sheet; the far half only catches the
    // hemi-cube's pixel cracks at the T-junctions where the sheet's long
    // edges meet the walls' patch corners (measured 5.9e-6 of what the far
    // half gets at Td = 0.5).
    let sol = solve("kd = 0.3\ntd = 0.0\ntwo_sided = true");
    let lit = solve("kd = 0.3\ntd = 0.5");
    assert!(
        far_half(&sol) < 1e-5 * far_half(&lit),
        "{} vs {}",
        far_half(&sol),
        far_half(&lit)
    );
}

/// A lamp (0.4 square, L = 1, facing down at y = 1) over a two-sided
/// translucent sheet (2 x 2 at y = 0.5, one patch a side, kd 0.2, td 0.5)
/// over a floor (unit square at y = 0, kd 0.5) that sees the lamp only
/// through the sheet; nothing else (what leaves escapes).
const SHEET: &str = r#"
[materials.lamp]
kd = 0
emission = 1.0
[materials.sheet]
kd = 0.2
td = 0.5
[materials.floor]
kd = 0.5

[[objects]]
name = "lamp"
quad = { corner = [0.3, 1, 0.3], u = [0.4, 0, 0], v = [0, 0, 0.4] }
material = "lamp"
max_patch_size = 1.0
[[objects]]
name = "sheet"
quad = { corner = [-0.5, 0.5, -0.5], u = [0, 0, 2], v = [2, 0, 0] }
material = "sheet"
max_patch_size = 10.0
[[objects]]
name = "floor"
quad = { corner = [0, 0, 0], u = [0, 0, 1], v = [1, 0, 0] }
material = "floor"
"#;

fn lamp() -> [Vec3; 4] {
    [
        Vec3::new(0.3, 1.0, 0.3),
        Vec3::new(0.7, 1.0, 0.3),
        Vec3::new(0.7, 1.0, 0.7),
        Vec3::new(0.3, 1.0, 0.7),
    ]
}

fn sheet_solution(mode: Mode, shots: u64) -> Solution {
    let f = file::parse(SHEET, Path::new("sheet.toml")).unwrap();
    let mut s = Settings::default();
    s.mesh.max_element_size = Some(0.1);
    s.hemicube.resolution = 256;
    s.solver.mode = mode;
    s.solver.max_shots = shots;
    Solution::compute(&f.scene, &s, &Silent).unwrap()
}

/// The transmission's magnitude, first stage: in mode direct each element
/// of the sheet's lit face has kd H and each of its back face td H, H = pi
/// L F(centre -> lamp) the front's irradiance (docs/scene-format.md: B_back
/// = kd H_back + td H_front), with the exact (Lambert) factor. Bound 3e-3
/// of the peak (the hemi-cube at 256; measured 1.2e-3).
#[test]
fn the_back_of_a_sheet_shows_td_times_the_fronts_irradiance() {
    let sol = sheet_solution(Mode::Direct, 100);
    let mesh = sol.mesh();
    let (mut worst, mut peak, mut n_back) = (0f64, 0f64, 0);
    for (e, el) in mesh.elements().iter().enumerate() {
        let s = mesh.surface_of(e);
        if mesh.object_names()[s.object.0 as usize] != "sheet" {
            continue;
        }
        // The lit face's irradiance, at this element's place.
        let h = PI * exact::point_to_polygon(el.centre, Vec3::Y, &lamp());
        let want = if s.is_back { 0.5 * h } else { 0.2 * h };
        n_back += s.is_back as usize;
        let got = sol.element_radiosity()[e].g() as f64;
        worst = worst.max((got - want).abs());
        peak = peak.max(want);
    }
    eprintln!("sheet: worst {:.2e} of the peak {peak:.4}", worst / peak);
    assert!(n_back > 300, "{n_back} back elements");
    assert!(worst < 3e-3 * peak, "{worst} of {peak}");
}

/// Second stage: after the lamp's shot and the sheet's back patch's, the
/// floor under the sheet has kd B_back F(floor point -> sheet), B_back = td
/// pi L times the sheet's area-mean factor to the lamp (an independent
/// 200 x 200 midpoint rule over the sheet of the exact factor). The floor
/// sees no lamp directly, and mode direct leaves it black. Bound 2e-3 of
/// the peak (measured 6.2e-4).
#[test]
fn the_floor_under_a_sheet_gets_the_transmitted_light() {
    let n = 200;
    let mut mean_f = 0.0;
    for i in 0..n {
        for j in 0..n {
            let p = Vec3::new(
                -0.5 + 2.0 * (i as f32 + 0.5) / n as f32,
                0.5,
                -0.5 + 2.0 * (j as f32 + 0.5) / n as f32,
            );
            mean_f += exact::point_to_polygon(p, Vec3::Y, &lamp());
        }
    }
    mean_f /= (n * n) as f64;
    let b_back = 0.5 * PI * mean_f;
    let sheet = [
        Vec3::new(-0.5, 0.5, -0.5),
        Vec3::new(1.5, 0.5, -0.5),
        Vec3::new(1.5, 0.5, 1.5),
        Vec3::new(-0.5, 0.5, 1.5),
    ];
    let direct = sheet_solution(Mode::Direct, 100);
    let full = sheet_solution(Mode::Full, 2);
    let mesh = full.mesh();
    let (mut worst, mut peak, mut n_floor) = (0f64, 0f64, 0);
    for (e, el) in mesh.elements().iter().enumerate() {
        if mesh.object_names()[mesh.surface_of(e).object.0 as usize] != "floor" {
            continue;
        }
        n_floor += 1;
        assert_eq!(
            direct.element_radiosity()[e].g(),
            0.0,
            "no light straight through"
        );
        let want = 0.5 * b_back * exact::point_to_polygon(el.centre, Vec3::Y, &sheet);
        let got = full.element_radiosity()[e].g() as f64;
        worst = worst.max((got - want).abs());
        peak = peak.max(want);
    }
    eprintln!(
        "floor: B_back {b_back:.5}, peak {peak:.5}, worst {:.2e} of it",
        worst / peak
    );
    assert!(n_floor >= 100, "{n_floor} floor elements");
    assert!(worst < 2e-3 * peak, "{worst} of {peak}");
}

/// The `pattern:rings` translucency map against its definition (the
/// `Pattern::Rings` doc and docs/scene-format.md), evaluated here in f64:
/// concentric rings about each tile's centre, grey g = (1 + cos(2 pi 4 r))
/// / 2 at distance r from it in tile units (four rings across a tile:
/// white at r = 0, 1/4, 1/2, black at 1/8, 3/8), the spread black + g
/// (white - black) quantised to MAP_LEVELS steps, the tiles laid in the
/// plane from the polygon's first vertex along the tangents of
/// `math::Frame::from_normal(front)`. At 24 radii x 7 angles in two tiles
/// of a tilted plane; points whose g MAP_LEVELS lies within 1e-3 of a
/// rounding boundary are left out (f32 against f64).
#[test]
fn the_rings_pattern_is_its_definition() {
    use twopass::base::math::Frame;
    use twopass::scene::material::{MapSource, Pattern, SpreadMap, TranslucencyMap, MAP_LEVELS};
    let (black, white, tile) = (0.79f32, 0.05f32, 0.4f32);
    let map = SpreadMap::load(&TranslucencyMap {
        source: MapSource::Pattern(Pattern::Rings),
        black,
        white,
        tile,
    })
    .unwrap();
    let origin = Vec3::new(0.3, -0.2, 1.1);
    let front = Vec3::new(0.2, 0.9, -0.4).normalize();
    let f = Frame::from_normal(front);
    let (mut checked, mut extremes) = (0, [false; 2]);
    for (ti, tj) in [(0.0f32, 0.0f32), (2.0, -1.0)] {
        // The tile's centre, in the plane.
        let centre = origin + f.t * (tile * (ti + 0.5)) + f.b * (tile * (tj + 0.5));
        for k in 0..24 {
            let r = k as f64 * 0.49 / 23.0; // tile units, up to 0.49
            for a in 0..7 {
                let phi = a as f64 * 0.9;
                let p = centre
                    + f.t * (tile * (r * phi.cos()) as f32)
                    + f.b * (tile * (r * phi.sin()) as f32);
                let g = 0.5 + 0.5 * (2.0 * std::f64::consts::PI * 4.0 * r).cos();
                let levels = g * MAP_LEVELS as f64;
                if (levels.fract() - 0.5).abs() < 1e-3 {
                    continue;
                }
                let want =
                    black as f64 + (white - black) as f64 * levels.round() / MAP_LEVELS as f64;
                let got = map.spread_at(origin, front, p) as f64;
                assert!(
                    (got - want).abs() < 1e-5,
                    "tile ({ti}, {tj}), r {r:.4}, phi {phi:.1}: {got} vs {want}"
                );
                checked += 1;
                extremes[0] |= (got - black as f64).abs() < 1e-6;
                extremes[1] |= (got - white as f64).abs() < 1e-6;
            }
        }
    }
    assert!(checked > 300, "{checked}");
    assert!(
        extremes[0] && extremes[1],
        "both ends of the spread reached"
    );
    // The exact radii: white at the centre, black an eighth out.
    let at = |r: f32| {
        map.spread_at(
            origin,
            front,
            origin + (f.t + f.b) * (tile * 0.5) + f.t * (tile * r),
        )
    };
    assert!((at(0.0) - white).abs() < 1e-6);
    assert!((at(0.125) - black).abs() < 1e-6);
    assert!((at(0.25) - white).abs() < 1e-6);
}
