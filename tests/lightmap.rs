//! Light maps (`output::lightmap`, `twopass bake`): texels against closed
//! forms, no leaks, seams, the atlas's packing and the Khronos validator.
//!
//! Bounds (measured figures beside each): a plane under a point light at
//! its texel centres, rho I cos^3 / (pi h^2), to 0.2 % with one sub-point
//! per texel (measured 6e-7 relative) and 2 % with 3 x 3 (the mean over the
//! texel: 0.1 %); a sun's shadow edge behind a box within one texel of where the
//! geometry puts it (measured 0.1 texel); the floor wholly under a box
//! exactly black; the floor
//! of a closed dark room beside a sunlit one below 1e-3 of the lit floor,
//! also in texels whose sub-points reach across the wall (measured 0; 9.4
//! against 28 without the visibility test); across every seam of a cube under
//! a uniform sky and of a sunlit sphere, texels facing each other (the
//! light map read bilinearly at points of the shared edge from either
//! chart) within 2 % (cube, the closed form H / pi = L on every face:
//! measured 1e-7) and 1 % of the largest value (sphere, stitched: measured
//! 0.4 %, 23 % unstitched).

#[path = "skip/mod.rs"]
mod skip;

use std::path::Path;
use std::process::Command;

use twopass::base::progress::Silent;
use twopass::output::lightmap::atlas::{Chart, PADDING};
use twopass::output::lightmap::{self, AtlasSize, LightMap, LightmapOptions};
use twopass::{Rgb, Settings, Solution};

/// Solves the TOML scene `text`.
fn solve(text: &str) -> Solution {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.toml");
    std::fs::write(&path, text).unwrap();
    let f = twopass::scene::file::load(&path).unwrap();
    let settings: Settings = f.settings;
    Solution::compute(&f.scene, &settings, &Silent).unwrap()
}

fn bake(s: &Solution, side: u32, samples: u32) -> LightMap {
    let options = LightmapOptions {
        size: AtlasSize::Side(side),
        samples,
        ..Default::default()
    };
    lightmap::bake(s, &options, &Silent).unwrap()
}

/// The charts of object `name`.
fn charts<'a>(s: &Solution, lm: &'a LightMap, name: &str) -> Vec<&'a Chart> {
    let mesh = s.mesh();
    lm.atlas
        .charts
        .iter()
        .filter(|c| {
            let o = mesh.surfaces()[c.surfaces[0] as usize].object.0 as usize;
            mesh.object_names()[o] == name
        })
        .collect()
}

/// Every interior texel of chart `c`: its page texel and its centre's
/// world point.
fn texels(lm: &LightMap, c: &Chart) -> Vec<((u32, u32), glam::Vec3)> {
    let mut out = Vec::new();
    for y in 0..c.size[1] {
        for x in 0..c.size[0] {
            let (px, py) = (c.at[0] + PADDING + x, c.at[1] + PADDING + y);
            let p = lm.atlas.point_of(c, [px as f32 + 0.5, py as f32 + 0.5]);
            out.push(((px, py), p));
        }
    }
    out
}

fn light_map(lm: &LightMap, page: u32, (x, y): (u32, u32)) -> Rgb {
    lm.irradiance[page as usize].pixels()[(y * lm.atlas.size + x) as usize]
}

/// The light map read bilinearly at page texel coordinates `t`.
fn bilinear(lm: &LightMap, page: u32, t: [f32; 2]) -> Rgb {
    let (x, y) = (t[0] - 0.5, t[1] - 0.5);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let at = |dx: f32, dy: f32| light_map(lm, page, ((x0 + dx) as u32, (y0 + dy) as u32));
    at(0.0, 0.0) * ((1.0 - fx) * (1.0 - fy))
        + at(1.0, 0.0) * (fx * (1.0 - fy))
        + at(0.0, 1.0) * ((1.0 - fx) * fy)
        + at(1.0, 1.0) * (fx * fy)
}

const POINT_LIT_PLANE: &str = "[materials.floor]\nkd = 0.5\n\
    [[objects]]\nname = \"floor\"\nquad = { corner = [-2, 0, -2], u = [0, 0, 4], v = [4, 0, 0] }\nmaterial = \"floor\"\n\
    [[light]]\nposition = [0, 1, 0]\nintensity = 10\n";

/// A plane alone under a point light I at height h: no indirect light, so
/// each texel centre's irradiance over pi is I cos^3 / (pi h^2).
#[test]
fn a_plane_under_a_point_light_is_the_closed_form_at_each_texel() {
    let s = solve(POINT_LIT_PLANE);
    let (i, h) = (10.0f32, 1.0f32);
    for (samples, bound) in [(1, 2e-3f32), (3, 2e-2)] {
        let lm = bake(&s, 64, samples);
        let floor = charts(&s, &lm, "floor");
        assert_eq!(floor.len(), 1);
        let mut worst = 0f32;
        for (t, p) in texels(&lm, floor[0]) {
            let r2 = p.x * p.x + p.z * p.z + h * h;
            let cos = h / r2.sqrt();
            let want = i * cos.powi(3) / (std::f32::consts::PI * h * h);
            let got = light_map(&lm, floor[0].page, t);
            for c in 0..3 {
                worst = worst.max((got.0[c] - want).abs() / want);
            }
            // The radiance shown is kd times it.
            let l = lm.radiance[0].pixels()[(t.1 * lm.atlas.size + t.0) as usize];
            assert!((l.0[0] - 0.5 * got.0[0]).abs() <= 1e-5 * got.0[0]);
        }
        eprintln!("{samples} x {samples} sub-points: worst relative error {worst:.2e}");
        assert!(worst <= bound, "{worst} > {bound}");
    }
}

const BOX_IN_SUN: &str = "[mesh]\nmax_element_size = 0.5\n\
    [materials.white]\nkd = 0.5\n\
    [[objects]]\nname = \"floor\"\nquad = { corner = [-4, 0, -4], u = [0, 0, 8], v = [8, 0, 0] }\nmaterial = \"white\"\n\
    [[objects]]\nname = \"block\"\nbox = { min = [-0.5, 0, -0.5], max = [0.5, 1, 0.5] }\nmaterial = \"white\"\n\
    [sun]\ndirection = [1, 1, 0]\nirradiance = 100\n";

/// A unit box on the floor, a point sun 45 degrees up towards +x: its
/// shadow on the floor ends at x = -1.5 (|z| < 0.5), and the floor under
/// it is black.
#[test]
fn a_sun_shadow_edge_lies_where_the_geometry_puts_it_and_nothing_lights_under_the_box() {
    let s = solve(BOX_IN_SUN);
    let lm = bake(&s, 256, 3);
    let floor = charts(&s, &lm, "floor");
    assert_eq!(floor.len(), 1);
    let c = floor[0];
    let texel = 1.0 / lm.atlas.density;
    let lit = 100.0 * std::f32::consts::FRAC_1_SQRT_2 / std::f32::consts::PI;
    // The row of texels nearest z = 0, by x.
    let all = texels(&lm, c);
    let zrow = all
        .iter()
        .map(|(_, p)| p.z.abs())
        .fold(f32::INFINITY, f32::min);
    let mut row: Vec<(f32, f32)> = all
        .iter()
        .filter(|(_, p)| (p.z.abs() - zrow).abs() < 1e-4 && p.x < -0.5 - texel && p.x > -3.0)
        .map(|&(t, p)| (p.x, light_map(&lm, c.page, t).0[1]))
        .collect();
    row.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(row.len() > 10);
    // Where the value crosses half the lit value (between texel centres).
    let crossing = row
        .windows(2)
        .find(|w| w[0].1 >= 0.5 * lit && w[1].1 < 0.5 * lit)
        .map(|w| w[0].0 + (w[0].1 - 0.5 * lit) / (w[0].1 - w[1].1) * (w[1].0 - w[0].0))
        .expect("a shadow edge along the row");
    eprintln!("shadow edge at x = {crossing:.4} (geometry: -1.5; texel {texel:.4})");
    assert!((crossing + 1.5).abs() <= texel, "edge at {crossing}");
    let far = row.first().unwrap().1;
    assert!(
        (far - lit).abs() <= 0.05 * lit,
        "the lit floor {far} vs {lit}"
    );
    // Wholly under the box (the texel's footprint inside it): black.
    let mut under = 0;
    for (t, p) in &all {
        if p.x.abs() < 0.5 - texel && p.z.abs() < 0.5 - texel {
            assert_eq!(
                light_map(&lm, c.page, *t),
                Rgb::BLACK,
                "under the box at {p}"
            );
            under += 1;
        }
    }
    assert!(under > 10);
}

/// A closed dark room (walls and a ceiling of one-sided quads facing in)
/// on a floor that runs on into the sun: no floor texel whose centre is
/// inside shows light, also those whose footprint crosses the wall.
#[test]
fn a_wall_keeps_the_dark_room_dark() {
    let s = solve(
        "[mesh]\nmax_patch_size = 0.5\nmax_element_size = 0.25\n\
         [materials.white]\nkd = 0.5\n\
         [[objects]]\nname = \"floor\"\nquad = { corner = [0, 0, 0], u = [0, 0, 2], v = [4, 0, 0] }\nmaterial = \"white\"\n\
         [[objects]]\nname = \"room\"\n\
         polygon = [[2, 0, 0], [2, 0, 2], [2, 1, 2], [2, 1, 0]]\nmaterial = \"white\"\n\
         [[objects]]\nname = \"ceiling\"\nquad = { corner = [0, 1, 0], u = [2, 0, 0], v = [0, 0, 2] }\nmaterial = \"white\"\n\
         [[objects]]\nname = \"back\"\npolygon = [[0, 0, 0], [0, 1, 0], [0, 1, 2], [0, 0, 2]]\nmaterial = \"white\"\n\
         [[objects]]\nname = \"side0\"\npolygon = [[0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0]]\nmaterial = \"white\"\n\
         [[objects]]\nname = \"side1\"\npolygon = [[0, 0, 2], [0, 1, 2], [2, 1, 2], [2, 0, 2]]\nmaterial = \"white\"\n\
         [sun]\ndirection = [1, 2, 0.3]\nirradiance = 100\n",
    );
    let m = s.mesh();
    let normal_of = |name: &str| {
        let o = m.object_names().iter().position(|n| n == name).unwrap() as u32;
        m.surfaces()
            .iter()
            .find(|x| x.object.0 == o)
            .unwrap()
            .normal
    };
    // The room's faces point into it, the floor up.
    assert!(normal_of("floor").y > 0.99 && normal_of("room").x < -0.99);
    assert!(normal_of("ceiling").y < -0.99 && normal_of("back").x > 0.99);
    assert!(normal_of("side0").z > 0.99 && normal_of("side1").z < -0.99);
    // A density at which a column of texels centred inside has sub-points
    // (3 x 3, a third of a texel from the centre) beyond the wall.
    let (lm, c, across) = (0..40)
        .find_map(|k| {
            let density = 20.0 + 0.37 * k as f32;
            let options = LightmapOptions {
                size: AtlasSize::Density { density, side: 256 },
                samples: 3,
                ..Default::default()
            };
            let lm = lightmap::bake(&s, &options, &Silent).unwrap();
            let c = charts(&s, &lm, "floor")[0].clone();
            let third = 1.0 / (3.0 * density);
            let across = texels(&lm, &c)
                .iter()
                .filter(|(_, p)| p.x < 2.0 && p.x + third > 2.0 + 0.1 * third)
                .count();
            (across > 0).then_some((lm, c, across))
        })
        .expect("a density that puts sub-points across the wall");
    let (mut lit, mut worst) = (0f32, 0f32);
    for (t, p) in texels(&lm, &c) {
        let v = light_map(&lm, c.page, t).0[1];
        if p.x > 2.5 {
            lit = lit.max(v);
        } else if p.x < 2.0 {
            worst = worst.max(v);
        }
    }
    eprintln!("dark floor at most {worst:.3e} against lit {lit:.3}; {across} texels reach across the wall");
    assert!(lit > 10.0);
    assert!(worst <= 1e-3 * lit, "{worst} leaks in against {lit}");
}

/// For each pair of charts of object `name` that share a mesh edge (by
/// position), the light map read at points along it from either chart:
/// the largest difference over the largest value.
fn seam_mismatch(s: &Solution, lm: &LightMap, name: &str) -> (f32, usize) {
    let m = s.mesh();
    let mine = charts(s, lm, name);
    let key = |p: glam::Vec3| (p * 1e4).round().to_array().map(|v| v as i64);
    let mut edges: std::collections::HashMap<_, Vec<(u32, glam::Vec3, glam::Vec3)>> =
        std::collections::HashMap::new();
    for c in &mine {
        for e in c
            .surfaces
            .iter()
            .flat_map(|&sf| m.surfaces()[sf as usize].patches.clone())
        {
            let patch = &m.patches()[e as usize];
            for el in patch.elements.clone() {
                let (pc, n) = m.element_corners(el as usize);
                for k in 0..n {
                    let (a, b) = (pc[k], pc[(k + 1) % n]);
                    let (ka, kb) = (key(a), key(b));
                    let k2 = if ka < kb { (ka, kb) } else { (kb, ka) };
                    edges.entry(k2).or_default().push((c.surfaces[0], a, b));
                }
            }
        }
    }
    let max = lm.irradiance[0]
        .pixels()
        .iter()
        .map(|p| p.0[1])
        .fold(0f32, f32::max);
    let (mut worst, mut pairs) = (0f32, 0);
    for sides in edges.values() {
        if sides.len() != 2 || sides[0].0 == sides[1].0 {
            continue;
        }
        pairs += 1;
        let (ca, cb) = (
            lm.atlas.chart(sides[0].0).unwrap(),
            lm.atlas.chart(sides[1].0).unwrap(),
        );
        for f in [0.25f32, 0.5, 0.75] {
            let p = sides[0].1.lerp(sides[0].2, f);
            let va = bilinear(lm, ca.page, lm.atlas.texel_of(ca, p));
            let vb = bilinear(lm, cb.page, lm.atlas.texel_of(cb, p));
            worst = worst.max((va.0[1] - vb.0[1]).abs() / max);
        }
    }
    (worst, pairs)
}

/// Seams: a cube under a uniform sky (every face sees the whole sky:
/// H / pi = L everywhere, the closed form) and a sphere lit by a sun.
#[test]
fn texels_facing_each_other_across_seams_agree() {
    let cube = solve(
        "[materials.white]\nkd = 0.5\n\
         [[objects]]\nname = \"cube\"\nbox = { min = [0, 0, 0], max = [1, 1, 1] }\nmaterial = \"white\"\n\
         [sky]\nradiance = 1\n",
    );
    let lm = bake(&cube, 128, 3);
    let (worst, pairs) = seam_mismatch(&cube, &lm, "cube");
    eprintln!("cube: {pairs} seams, worst mismatch {worst:.2e}");
    assert!(pairs >= 12, "the cube's twelve edges, in element edges");
    // Measured 1.2e-7: each face is the closed form.
    assert!(worst <= 0.02, "{worst}");
    for c in charts(&cube, &lm, "cube") {
        for (t, _) in texels(&lm, c) {
            let v = light_map(&lm, c.page, t).0[1];
            assert!((v - 1.0).abs() <= 0.02, "H / pi = {v}, the sky's L = 1");
        }
    }
    let sphere = solve(
        "[materials.white]\nkd = 0.5\n\
         [[objects]]\nname = \"ball\"\nsphere = { center = [0, 0, 0], radius = 1, stacks = 8, slices = 12 }\nmaterial = \"white\"\n\
         [sun]\ndirection = [0.3, 1, 0.2]\nirradiance = 10\n",
    );
    let lm = bake(&sphere, 256, 3);
    let (worst, pairs) = seam_mismatch(&sphere, &lm, "ball");
    eprintln!("sphere: {pairs} seams, worst mismatch {worst:.2e}");
    assert!(pairs > 100);
    // Measured 4.3e-3 of the largest value (2.3e-1 before stitching).
    assert!(worst <= 0.01, "{worst}");
}

/// The packing: every chart's padded rectangle inside its page, and no
/// two charts' lit texels closer than 2 x PADDING (Chebyshev), so each
/// dilated texel reads one chart; on a sphere of triangles and quads,
/// which interlock turned (fill measured 0.705 with profiles of single
/// facets, 0.681 with charts grown within 20 degrees (63 of 96 facets),
/// against 0.633 with shelves of bounding boxes at this size).
#[test]
fn charts_never_share_a_texel_or_its_padding() {
    let sphere = solve(
        "[materials.white]\nkd = 0.5\n\
         [[objects]]\nname = \"ball\"\nsphere = { center = [0, 0, 0], radius = 1, stacks = 8, slices = 12 }\nmaterial = \"white\"\n\
         [sun]\ndirection = [0.3, 1, 0.2]\nirradiance = 10\n",
    );
    let lm = bake(&sphere, 256, 3);
    let side = lm.atlas.size;
    let lighting = lightmap::texels::Lighting::new(&sphere, 3, 0).unwrap();
    let lit = lighting.light_charts(&lm.atlas, &Silent);
    let mut owner: Vec<Vec<u32>> =
        vec![vec![u32::MAX; (side * side) as usize]; lm.atlas.n_pages as usize];
    for (i, (c, texels)) in lm.atlas.charts.iter().zip(&lit).enumerate() {
        assert!(c.page < lm.atlas.n_pages);
        assert!(
            c.at[0] + c.size[0] + 2 * PADDING <= side && c.at[1] + c.size[1] + 2 * PADDING <= side
        );
        for &(x, y, _, _) in texels {
            let o = &mut owner[c.page as usize][(y * side + x) as usize];
            assert_eq!(
                *o,
                u32::MAX,
                "texel ({x}, {y}) lit by charts {} and {i}",
                *o
            );
            *o = i as u32;
        }
    }
    let r = 2 * PADDING as i64 - 1;
    for page in &owner {
        for y in 0..side as i64 {
            for x in 0..side as i64 {
                let a = page[(y * side as i64 + x) as usize];
                if a == u32::MAX {
                    continue;
                }
                for dy in -r..=r {
                    for dx in -r..=r {
                        let (nx, ny) = (x + dx, y + dy);
                        if nx < 0 || ny < 0 || nx >= side as i64 || ny >= side as i64 {
                            continue;
                        }
                        let b = page[(ny * side as i64 + nx) as usize];
                        assert!(
                            b == u32::MAX || b == a,
                            "charts {a} and {b} touch at ({x}, {y})"
                        );
                    }
                }
            }
        }
    }
    eprintln!(
        "sphere at {side}: {} charts, fill {:.3}",
        lm.atlas.charts.len(),
        lm.fill_ratio()
    );
    // Above the 0.633 of shelves, so a fall back to them fails.
    assert!(lm.fill_ratio() >= 0.68, "fill {}", lm.fill_ratio());
}

/// The texel stretch the charts allow: a chart grows over neighbours
/// within 20 degrees of its seed (`atlas::charts::MAX_ANGLE`) and is
/// projected along the seed's normal, so each element's texel area is its
/// 3D area times the density squared times the cosine of its tilt, in
/// [cos 20 deg, 1] (to 1e-3 for f32 rounding); on a sphere of 384 facets
/// (16 stacks, 24 slices: 11.25 and 15 degrees apart) charts do join facets.
#[test]
fn chart_texels_keep_their_area_within_the_stated_stretch() {
    let sphere = solve(
        "[materials.white]\nkd = 0.5\n\
         [[objects]]\nname = \"ball\"\nsphere = { center = [0, 0, 0], radius = 1, stacks = 16, slices = 24 }\nmaterial = \"white\"\n\
         [sun]\ndirection = [0.3, 1, 0.2]\nirradiance = 10\n",
    );
    let lm = bake(&sphere, 256, 1);
    let mesh = sphere.mesh();
    let d2 = lm.atlas.density * lm.atlas.density;
    let cos_max = 20f32.to_radians().cos();
    let (mut lo, mut hi) = (f32::INFINITY, 0f32);
    for e in 0..mesh.elements().len() {
        let s = mesh.patch_of(e).surface;
        let (c, k) = mesh.element_corners(e);
        for j in 1..k - 1 {
            let (a, b, d) = (c[0], c[j], c[j + 1]);
            let area = (b - a).cross(d - a).length() / 2.0;
            let t = |p| lm.atlas.texel_at(s, p).expect("charted");
            let (ta, tb, td) = (t(a), t(b), t(d));
            let texels =
                ((tb[0] - ta[0]) * (td[1] - ta[1]) - (td[0] - ta[0]) * (tb[1] - ta[1])).abs() / 2.0;
            let ratio = texels / (area * d2);
            lo = lo.min(ratio);
            hi = hi.max(ratio);
        }
    }
    eprintln!(
        "{} charts of {} surfaces; texel area / (3D area x density^2) in [{lo:.4}, {hi:.4}]",
        lm.atlas.charts.len(),
        mesh.surfaces().len()
    );
    assert!(lm.atlas.charts.len() < mesh.surfaces().len(), "charts grow");
    assert!(lo >= cos_max - 1e-3 && hi <= 1.0 + 1e-3, "[{lo}, {hi}]");
}

/// The Khronos validator on the baked Cornell box and the textured
/// Cornell box: no errors, no warnings. Skips (printing why) without node
/// or tests/npm/node_modules unless TWOPASS_REQUIRE_TOOLS=1.
#[test]
fn the_khronos_validator_finds_no_errors_in_baked_glbs() {
    let test = "the_khronos_validator_finds_no_errors_in_baked_glbs";
    let Some(validator) = skip::gltf_validator(test) else {
        return;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut settings = Settings::default();
    settings.mesh.max_element_size = Some(100.0);
    let f = twopass::scene::file::load(&root.join("examples/cornell-box/scene.toml")).unwrap();
    let cornell = Solution::compute(&f.scene, &settings, &Silent).unwrap();
    let scene = twopass::Scene::load_obj_dir(&root.join("tests/data/texture/cornell")).unwrap();
    let textured = Solution::compute(&scene, &settings, &Silent).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for (name, s) in [("cornell.glb", &cornell), ("textured.glb", &textured)] {
        let lm = bake(s, 128, 1);
        let path = dir.path().join(name);
        lightmap::write(&path, s, &lm, &Default::default()).unwrap();
        assert!(lightmap::beside(&path, 0, "exr").exists());
        skip::assert_valid_gltf(&validator, &path);
    }
}

fn twopass(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_twopass"))
        .args(args)
        .output()
        .unwrap()
}

/// `twopass bake`: the summary names texels, charts, fill ratio and sizes;
/// a wrong extension, a missing size, a missing input fail with a message
/// naming the problem and leave no file.
#[test]
fn the_bake_command_writes_or_fails_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sol = d.join("plane.tpsol");
    solve(POINT_LIT_PLANE).save(&sol).unwrap();
    let out = d.join("plane.glb");
    let o = twopass(&[
        "bake".as_ref(),
        sol.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--lightmap".as_ref(),
        "64".as_ref(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    for word in [
        "texels lit",
        "charts",
        "fill ratio",
        "MB",
        "atlas",
        "plane.lightmap.exr",
    ] {
        assert!(err.contains(word), "the summary names {word}: {err}");
    }
    for f in ["plane.glb", "plane.lightmap.exr", "plane.lightmap.png"] {
        assert!(d.join(f).exists(), "{f}");
    }
    let before = std::fs::read_dir(d).unwrap().count();
    let cases: [(&[&str], &str); 4] = [
        (&["-o", "x.gltf", "--lightmap", "64"], "must end in .glb"),
        (&["-o", "x.glb"], "--lightmap"),
        (&["-o", "x.glb", "--lightmap", "2"], "lightmap"),
        (&["-o", "x.glb", "--texel-density", "-1"], "texel-density"),
    ];
    for (args, want) in cases {
        let mut a: Vec<std::ffi::OsString> = vec!["bake".into(), sol.clone().into()];
        for x in args {
            a.push(if x.starts_with('x') {
                d.join(x).into()
            } else {
                (*x).into()
            });
        }
        let refs: Vec<&std::ffi::OsStr> = a.iter().map(|s| s.as_os_str()).collect();
        let o = twopass(&refs);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} should fail");
        assert!(err.contains(want), "{args:?}: {err}");
    }
    let missing = d.join("nothing.tpsol");
    let o = twopass(&[
        "bake".as_ref(),
        missing.as_os_str(),
        "-o".as_ref(),
        d.join("y.glb").as_os_str(),
        "--lightmap".as_ref(),
        "64".as_ref(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("nothing.tpsol"));
    assert_eq!(
        std::fs::read_dir(d).unwrap().count(),
        before,
        "no file left behind"
    );
}
