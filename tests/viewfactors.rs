//! `viewfactors` in both accuracies against closed forms: the cases of
//! `tests/data/formfactors.json` (Howell's catalogue) in exact mode, a thin
//! strip standing on its edge next to a large surface (Howell C-14, the
//! configuration a hemi-cube point-samples badly) in both modes, and
//! closure of an enclosure with an obstacle in it (the enclosure rule
//! sum_j F_ij = 1, independent of how factors are computed) in exact mode.

mod common;

use common::*;
use twopass::base::progress::Silent;
use twopass::viewfactors::{self, Accuracy, ViewFactorSettings, ViewFactors};

const EXACT: ViewFactorSettings = ViewFactorSettings {
    resolution: 256,
    subdivisions: 24,
    seed: 0,
    accuracy: Accuracy::Exact,
};

fn case_scene(case: &serde_json::Value) -> twopass::Scene {
    let polys: Vec<(String, Vec<Vec<[f64; 3]>>)> = case["surfaces"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|s| {
            Some((
                s["name"].as_str().unwrap().to_string(),
                surface_polygons(s, 6)?,
            ))
        })
        .collect();
    scene_of(&polys)
}

fn assert_reciprocal(vf: &ViewFactors, rel: f64) {
    for i in 0..vf.f.len() {
        for j in 0..vf.f.len() {
            let a = vf.surfaces[i].area * vf.f[i][j];
            let b = vf.surfaces[j].area * vf.f[j][i];
            assert!((a - b).abs() <= rel * a.max(b) + 1e-15, "{i} {j}: {a} {b}");
        }
    }
}

#[test]
fn exact_mode_matches_every_closed_form_area_case() {
    let cases = json("formfactors.json");
    let mut report = String::new();
    for case in cases["cases"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        let surfaces = case["surfaces"].as_array().unwrap();
        let vf = viewfactors::compute(&case_scene(case), &EXACT, &Silent).unwrap();
        assert_reciprocal(&vf, 1e-12);
        assert_eq!(vf.reciprocity.max_correction, 0.0);
        for f in case["factors"].as_array().unwrap() {
            let (from, to) = (f["from"].as_str().unwrap(), f["to"].as_str().unwrap());
            let from_s = surfaces.iter().find(|s| s["name"] == from).unwrap();
            if from_s["type"] == "differential_element" {
                continue;
            }
            let spheres = surfaces.iter().any(|s| s["type"] == "sphere");
            // Disks: their 64-gon's own factor. Spheres are tessellated
            // (6 x 12 facets, coarse to keep the obstructed concentric case
            // fast): the facets' O(h^2) departure from the true sphere, not
            // the integration, sets the tolerance.
            let expect = f["polygon_approximation"]["F"]
                .as_f64()
                .unwrap_or(f["analytic"].as_f64().unwrap());
            let tol = if spheres {
                1e-2
            } else {
                (1e-3 * expect).max(1e-9)
            };
            let got = vf.get(from, to).unwrap();
            let line = format!(
                "{id:40} {from:>10} -> {to:<10} F = {expect:.8} got {got:.8} rel {:+.2e}\n",
                (got - expect) / expect.max(1e-30)
            );
            report.push_str(&line);
            assert!((got - expect).abs() <= tol, "{report}");
        }
    }
    println!("{report}");
}

/// Howell C-14: from a rectangle of width `w` to a perpendicular one of
/// height `h` sharing an edge of length `l`.
fn c14(w: f64, h: f64, l: f64) -> f64 {
    let (hh, ww) = (h / l, w / l);
    let (h2, w2) = (hh * hh, ww * ww);
    let s = (h2 + w2).sqrt();
    let a = (1.0 + w2) * (1.0 + h2) / (1.0 + w2 + h2);
    let b = w2 * (1.0 + w2 + h2) / ((1.0 + w2) * (w2 + h2));
    let c = h2 * (1.0 + h2 + w2) / ((1.0 + h2) * (h2 + w2));
    (ww * (1.0 / ww).atan() + hh * (1.0 / hh).atan() - s * (1.0 / s).atan()
        + 0.25 * (a.ln() + w2 * b.ln() + h2 * c.ln()))
        / (std::f64::consts::PI * ww)
}

/// A 1 x 1 floor (z = 0, facing up) and a strip 1 long and `h` high
/// standing on its edge x = 0 (facing +x), sharing that edge.
fn strip_scene(h: f64) -> twopass::Scene {
    scene_of(&[
        (
            "floor".into(),
            vec![vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ]],
        ),
        (
            "strip".into(),
            vec![vec![
                [0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 1.0, h],
                [0.0, 0.0, h],
            ]],
        ),
    ])
}

#[test]
fn c14_formula_reproduces_the_catalogued_common_edge_value() {
    // The JSON's C-14 unit squares: 0.2000437...
    let cases = json("formfactors.json");
    let case = cases["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == "C14_unit_squares_common_edge")
        .unwrap();
    let want = case["analytic_summary"]["A1->A2"].as_f64().unwrap();
    assert!(
        (c14(1.0, 1.0, 1.0) - want).abs() < 1e-12,
        "{} {want}",
        c14(1.0, 1.0, 1.0)
    );
}

#[test]
fn a_thin_strip_on_its_edge_is_right_both_ways_in_both_modes() {
    for h in [0.02, 0.005] {
        let scene = strip_scene(h);
        let floor_to_strip = c14(1.0, h, 1.0);
        let strip_to_floor = floor_to_strip / h;
        let default = ViewFactorSettings {
            resolution: 128,
            subdivisions: 12,
            ..Default::default()
        };
        for (settings, tol) in [(default, 1e-2), (EXACT, 1e-3)] {
            let vf = viewfactors::compute(&scene, &settings, &Silent).unwrap();
            let a = vf.get("floor", "strip").unwrap();
            let b = vf.get("strip", "floor").unwrap();
            let msg = format!(
                "h {h} {:?}: floor->strip {a} (closed form {floor_to_strip}), strip->floor {b} ({strip_to_floor}); {}",
                settings.accuracy,
                vf.summary()
            );
            assert!((a / floor_to_strip - 1.0).abs() < tol, "{msg}");
            assert!((b / strip_to_floor - 1.0).abs() < tol, "{msg}");
            assert_reciprocal(&vf, 1e-12);
            if settings.accuracy == Accuracy::Hemicube {
                // The hemi-cubes on the floor see the strip edge-on: that
                // direction is the one the rule replaced.
                let pair = vf.reciprocity.pair.clone().unwrap();
                assert_eq!(pair, ("floor".to_string(), "strip".to_string()), "{msg}");
            }
        }
    }
}

#[test]
fn an_enclosure_with_an_obstacle_closes_in_exact_mode() {
    // A 2 x 1 x 1 room (inward faces) with a 0.4 cube (outward faces)
    // standing off the floor: every row sums to 1, which needs the
    // obstruction right (without it the floor would see the whole ceiling
    // and the cube too, over 1).
    let mut polys = Vec::new();
    let names = ["x0", "x1", "y0", "y1", "z0", "z1"];
    let to64 = |f: Vec<twopass::base::math::Vec3>| -> Vec<[f64; 3]> {
        f.iter()
            .map(|v| [v.x as f64, v.y as f64, v.z as f64])
            .collect()
    };
    let room = twopass::scene::file::box_faces(
        twopass::base::math::Vec3::ZERO,
        twopass::base::math::Vec3::new(2.0, 1.0, 1.0),
    );
    for (mut f, n) in room.into_iter().zip(names) {
        f.reverse();
        polys.push((n.to_string(), vec![to64(f)]));
    }
    let cube = twopass::scene::file::box_faces(
        twopass::base::math::Vec3::new(0.7, 0.3, 0.2),
        twopass::base::math::Vec3::new(1.1, 0.7, 0.6),
    );
    polys.push(("cube".into(), cube.into_iter().map(to64).collect()));
    let vf = viewfactors::compute(&scene_of(&polys), &EXACT, &Silent).unwrap();
    for (i, s) in vf.closure.iter().enumerate() {
        assert!(
            (s - 1.0).abs() < 2e-3,
            "row {i} sums to {s}; {}",
            vf.summary()
        );
    }
    // The convex cube sees nothing of itself; each face sees the room.
    assert_eq!(vf.get("cube", "cube"), Some(0.0));
    assert_reciprocal(&vf, 1e-12);
    let again = viewfactors::compute(&scene_of(&polys), &EXACT, &Silent).unwrap();
    assert_eq!(vf, again, "deterministic");
}

/// The rectangle on the plane `axis = at` over `[a0, a1] x [b0, b1]` of the
/// other two axes (in cyclic order), facing `+axis` when `up`.
fn face(axis: usize, at: f64, a: (f64, f64), b: (f64, f64), up: bool) -> Vec<[f64; 3]> {
    let p = |u: f64, v: f64| {
        let mut r = [0.0; 3];
        r[axis] = at;
        r[(axis + 1) % 3] = u;
        r[(axis + 2) % 3] = v;
        r
    };
    let mut c = vec![p(a.0, b.0), p(a.1, b.0), p(a.1, b.1), p(a.0, b.1)];
    if !up {
        c.reverse();
    }
    c
}

#[test]
fn the_hundred_surface_room_closes_to_a_thousandth_in_exact_mode() {
    // `cargo bench --bench viewfactors`'s room: 5 x 4 x 3 in 1 m squares
    // (94 surfaces, inward) and a 1 x 1 x 0.8 box 0.1 above the floor (6,
    // outward): 4950 pairs, many partly hidden by the box, most of them
    // small (F < 0.05). Every row of a closed enclosure sums to 1, so the
    // closure is an exact check of the obstructed factors' sum. The issue
    // asks for 0.1 %: bound 1e-3 on every row (before, with the one-level
    // estimator on small obstructed pairs: 3.7e-3; measured in the output).
    let mut polys: Vec<(String, Vec<Vec<[f64; 3]>>)> = Vec::new();
    let size = [5.0, 4.0, 3.0];
    for axis in 0..3 {
        let (ua, va) = ((axis + 1) % 3, (axis + 2) % 3);
        for (side, at) in [(0, 0.0), (1, size[axis])] {
            for i in 0..size[ua] as usize {
                for j in 0..size[va] as usize {
                    let (u, v) = (i as f64, j as f64);
                    let c = face(axis, at, (u, u + 1.0), (v, v + 1.0), side == 0);
                    polys.push((format!("w{axis}{side}_{i}_{j}"), vec![c]));
                }
            }
        }
    }
    let (lo, hi) = ([2.0, 1.5, 0.1], [3.0, 2.5, 0.9]);
    for axis in 0..3 {
        let (ua, va) = ((axis + 1) % 3, (axis + 2) % 3);
        for (side, at, up) in [(0, lo[axis], false), (1, hi[axis], true)] {
            let c = face(axis, at, (lo[ua], hi[ua]), (lo[va], hi[va]), up);
            polys.push((format!("box{axis}{side}"), vec![c]));
        }
    }
    assert_eq!(polys.len(), 100);
    let t = std::time::Instant::now();
    let vf = viewfactors::compute(&scene_of(&polys), &EXACT, &Silent).unwrap();
    let worst = vf
        .closure
        .iter()
        .map(|s| (s - 1.0).abs())
        .fold(0.0, f64::max);
    println!(
        "100-surface room: worst |row sum - 1| {worst:.2e} in {:.2} s",
        t.elapsed().as_secs_f64()
    );
    assert!(worst < 1e-3, "{}", vf.summary());
    assert_reciprocal(&vf, 1e-12);
}
