//! Hemi-cube form factors against the closed forms of
//! `tests/data/formfactors.json` (Howell's catalogue, Siegel & Howell),
//! against Lambert's exact point-to-polygon formula, and the closure and
//! reciprocity of enclosures.
//!
//! Tolerances. A point factor from one hemi-cube has a pixel-quantisation
//! error of about the number of pixels on the projected outline over the
//! number inside: at resolution 512 a few 1e-4 absolute. Area factors average
//! point factors at element centres over the emitter (`viewfactors`, 24
//! elements along a side by default): far-field and moderate cases come
//! within 1 %, while cases with a common edge or a small gap converge more
//! slowly (the integrand is singular at the edge: O(h log h)) and get the
//! larger tolerance stated in each case. Spheres are tessellated UV spheres,
//! which converge to the true sphere as O(h^2).

mod common;

use std::sync::Arc;

use common::*;
use twopass::base::math::{Frame, Vec3};
use twopass::base::progress::Silent;
use twopass::radiosity::hemicube::occluders;
use twopass::radiosity::hemicube::{exact, DeltaFormFactors, Hemicube, Viewpoint};
use twopass::scene::settings::MeshSettings;
use twopass::viewfactors::{self, ViewFactorSettings};
use twopass::visibility::raster::NO_ITEM;
use twopass::Mesh;

fn f32v(v: [f64; 3]) -> Vec3 {
    Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

/// Point factors from a differential element to every object of `scene`.
fn point_factors(scene: &twopass::Scene, p: Vec3, n: Vec3, resolution: u32) -> Vec<f64> {
    let settings = MeshSettings {
        max_patch_size: Some(f32::MAX),
        max_element_size: Some(f32::MAX),
        ..Default::default()
    };
    let mesh = Mesh::build(scene, &settings).unwrap();
    let occ = occluders(&mesh);
    let mut h = Hemicube::new(Arc::new(DeltaFormFactors::new(resolution)));
    let mut row = Vec::new();
    h.form_factors(
        &Viewpoint {
            origin: p,
            frame: Frame::from_normal(n.normalize()),
            near: 1e-6,
        },
        &occ,
        occ.len(),
        NO_ITEM,
        &mut row,
    );
    let mut out = vec![0.0; scene.objects().len()];
    for (patch, f) in row {
        let s = &mesh.surfaces()[mesh.patches()[patch as usize].surface as usize];
        out[s.object.0 as usize] += f as f64;
    }
    out
}

/// The tolerance (absolute on F) for a case, with the reason.
fn tolerance(id: &str) -> f64 {
    match id {
        // Near field (gap 0.1, 48 elements a side): the point-collocation
        // error of elements near the rims; measured 1.0e-3.
        "C11_rect_2x1_near_field_d0.1" => 3e-3,
        // A shared edge or a small gap: the integrand is singular at the
        // edge; measured below 1.2e-4.
        "C14_unit_squares_common_edge" | "C14_algebra_perpendicular_gap" => 3e-4,
        // Tessellated spheres (12 x 24 facets) against the true sphere:
        // the facets' O(h^2) error; measured up to 1.1e-3.
        "concentric_spheres" | "sphere_to_coaxial_disk" => 2.5e-3,
        // Everything else: within 1 % of F, or 2e-4 absolute for small F:
        // issue 12's stated accuracy for the default mode, kept as the
        // bound although at these settings the measured errors are at most
        // a tenth of it (the printed report gives each).
        _ => 0.0,
    }
}

#[test]
fn every_closed_form_case_agrees_with_the_hemicube() {
    let cases = json("formfactors.json");
    // Coarser than the CLI's defaults (256, 24) to keep the suite fast; the
    // tolerances below hold at these settings.
    let settings = ViewFactorSettings {
        resolution: 128,
        subdivisions: 12,
        seed: 0,
        ..Default::default()
    };
    let mut report = String::new();
    for case in cases["cases"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        let surfaces = case["surfaces"].as_array().unwrap();
        let polys: Vec<(String, Vec<Vec<[f64; 3]>>)> = surfaces
            .iter()
            .filter_map(|s| {
                Some((
                    s["name"].as_str().unwrap().to_string(),
                    surface_polygons(s, 12)?,
                ))
            })
            .collect();
        let scene = scene_of(&polys);
        // The near-field case needs elements small against its 0.1 gap.
        let settings = if id == "C11_rect_2x1_near_field_d0.1" {
            ViewFactorSettings {
                subdivisions: 48,
                ..settings
            }
        } else {
            settings
        };
        let vf = viewfactors::compute(&scene, &settings, &Silent).unwrap();
        for f in case["factors"].as_array().unwrap() {
            let (from, to) = (f["from"].as_str().unwrap(), f["to"].as_str().unwrap());
            // Disks are meshed as their 64-gons: compare with the 64-gon's factor.
            let expect = f["polygon_approximation"]["F"]
                .as_f64()
                .unwrap_or(f["analytic"].as_f64().unwrap());
            let from_surface = surfaces.iter().find(|s| s["name"] == from).unwrap();
            let got = if from_surface["type"] == "differential_element" {
                let k = vf.index(to).unwrap();
                point_factors(
                    &scene,
                    f32v(v3(&from_surface["point"])),
                    f32v(v3(&from_surface["normal"])),
                    512,
                )[k]
            } else {
                vf.get(from, to).unwrap()
            };
            let tol = match tolerance(id) {
                0.0 => (0.01 * expect).max(2e-4),
                t => t,
            };
            writeln!(report, "{id:40} {from:>16} -> {to:<12} F = {expect:.6} got {got:.6} err {:+.2e} tol {tol:.1e}", got - expect).unwrap();
            assert!((got - expect).abs() <= tol, "{report}");
        }
    }
    println!("{report}");
}
use std::fmt::Write as _;

#[test]
fn point_factor_error_falls_as_resolution_grows() {
    // B-3: element to a 2 x 1 rectangle at height 1, corner above.
    let rect = vec![vec![
        [0.0, 0.0, 1.0],
        [0.0, 1.0, 1.0],
        [2.0, 1.0, 1.0],
        [2.0, 0.0, 1.0],
    ]];
    let scene = scene_of(&[("A2".into(), rect)]);
    let exact_f = 0.167_375_009_914_383_75;
    let errs: Vec<f64> = [16, 64, 256]
        .iter()
        .map(|&r| (point_factors(&scene, Vec3::new(0.0, 0.0, 0.0), Vec3::Z, r)[0] - exact_f).abs())
        .collect();
    // The outline's quantisation: first order in the pixel size, so each
    // fourfold resolution divides the error by about 4 (measured 1.85e-3,
    // 4.3e-4, 1.04e-4: ratios 4.3, 4.1); bounds: every ratio above 3, the
    // last error below 2e-4.
    eprintln!("B-3 errors at resolution 16, 64, 256: {errs:?}");
    assert!(
        errs[0] > 3.0 * errs[1] && errs[1] > 3.0 * errs[2] && errs[2] < 2e-4,
        "{errs:?}"
    );
}

#[test]
fn area_factor_error_falls_as_subdivision_grows() {
    // C-14 common edge, the hardest case: refine elements and resolution together.
    let cases = json("formfactors.json");
    let case = cases["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == "C14_unit_squares_common_edge")
        .unwrap();
    let polys: Vec<_> = case["surfaces"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            (
                s["name"].as_str().unwrap().to_string(),
                surface_polygons(s, 8).unwrap(),
            )
        })
        .collect();
    let scene = scene_of(&polys);
    let expect = case["analytic_summary"]["A1->A2"].as_f64().unwrap();
    let errs: Vec<f64> = [(2, 32), (6, 64), (16, 128)]
        .iter()
        .map(|&(sub, res)| {
            let s = ViewFactorSettings {
                resolution: res,
                subdivisions: sub,
                seed: 0,
                ..Default::default()
            };
            (viewfactors::compute(&scene, &s, &Silent)
                .unwrap()
                .get("A1", "A2")
                .unwrap()
                - expect)
                .abs()
        })
        .collect();
    // Measured 2.0e-3, 1.2e-4, 3.3e-5.
    eprintln!("C-14 errors at (2, 32), (6, 64), (16, 128): {errs:?}");
    assert!(errs[0] > errs[1] && errs[1] > errs[2], "{errs:?}");
}

#[test]
fn hemicube_agrees_with_lamberts_formula_at_random_configurations() {
    // Random quads in front of random points, unoccluded: the hemi-cube at
    // resolution 256 agrees with the exact contour integral to within
    // max(1e-5, 1 % of the exact factor). The quantisation error is that of
    // the outline, so relative to the factor it grows as the quad shrinks
    // in view: a relative bound, with an absolute floor for factors below
    // 1e-3 (none here). Measured over the 200 cases (factors 1.6e-3 to
    // 0.22): largest relative error 6.9e-3 (F 0.0125), largest absolute
    // 2.9e-4 (F 0.043).
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = twopass::base::math::hash_u64(seed);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let delta = Arc::new(DeltaFormFactors::new(256));
    let mut h = Hemicube::new(delta);
    let (mut worst_abs, mut worst_rel, mut smallest) = (0f64, 0f64, f64::MAX);
    for _ in 0..200 {
        let p = Vec3::new(rnd() as f32, rnd() as f32, rnd() as f32) * 2.0;
        let n = Vec3::new(rnd() as f32 - 0.5, rnd() as f32 - 0.5, rnd() as f32 - 0.5).normalize();
        let frame = Frame::from_normal(n);
        // A quad 0.3..3 away along a random upward direction, random size.
        let d = frame.to_world(
            Vec3::new(rnd() as f32 - 0.5, rnd() as f32 - 0.5, 0.2 + rnd() as f32).normalize(),
        );
        let c = p + d * (0.3 + 2.7 * rnd() as f32);
        let qn = -d;
        let qf = Frame::from_normal(qn).rotated(rnd() as f32 * 6.0);
        let (a, b) = (0.1 + rnd() as f32, 0.1 + rnd() as f32);
        let corners = [
            c - qf.t * a - qf.b * b,
            c + qf.t * a - qf.b * b,
            c + qf.t * a + qf.b * b,
            c - qf.t * a + qf.b * b,
        ];
        let occ = [twopass::radiosity::hemicube::Occluder {
            corners,
            n_corners: 4,
            normal: qn,
            item: 0,
            two_sided: false,
        }];
        let mut row = Vec::new();
        h.form_factors(
            &Viewpoint {
                origin: p,
                frame,
                near: 1e-6,
            },
            &occ,
            1,
            NO_ITEM,
            &mut row,
        );
        let got: f64 = row.iter().map(|&(_, f)| f as f64).sum();
        let want = exact::point_to_polygon(p, n, &corners);
        let err = (got - want).abs();
        (worst_abs, worst_rel) = (worst_abs.max(err), worst_rel.max(err / want));
        smallest = smallest.min(want);
        assert!(
            err <= (0.01 * want).max(1e-5),
            "hemi-cube {got} exact {want}"
        );
    }
    eprintln!("largest error {worst_abs:.2e} absolute, {worst_rel:.2e} relative; smallest factor {smallest:.2e}");
    // The relative bound is exercised on small factors (the absolute 2e-3
    // it replaces was the whole of them).
    assert!(smallest < 2e-3, "smallest factor {smallest}");
}

/// Howell C-11: aligned parallel a x b rectangles at distance c.
fn parallel_rectangles(a: f64, b: f64, c: f64) -> f64 {
    let (x, y) = (a / c, b / c);
    let (x1, y1) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    2.0 / (std::f64::consts::PI * x * y)
        * (((1.0 + x * x) * (1.0 + y * y) / (1.0 + x * x + y * y))
            .sqrt()
            .ln()
            + x * y1 * (x / y1).atan()
            + y * x1 * (y / x1).atan()
            - x * x.atan()
            - y * y.atan())
}

/// Howell C-14: from a rectangle of width `w` to a perpendicular one of
/// height `h` sharing its edge of length `l`.
fn perpendicular_rectangles(l: f64, w: f64, h: f64) -> f64 {
    let (w, h) = (w / l, h / l);
    let (w2, h2) = (w * w, h * h);
    let r = (w2 + h2).sqrt();
    let log = ((1.0 + w2) * (1.0 + h2) / (1.0 + w2 + h2)).ln()
        + w2 * (w2 * (1.0 + w2 + h2) / ((1.0 + w2) * (w2 + h2))).ln()
        + h2 * (h2 * (1.0 + h2 + w2) / ((1.0 + h2) * (h2 + w2))).ln();
    (w * (1.0 / w).atan() + h * (1.0 / h).atan() - r * (1.0 / r).atan() + 0.25 * log)
        / (std::f64::consts::PI * w)
}

#[test]
fn enclosure_factors_match_the_closed_forms_and_rows_close() {
    // A 2 x 1 x 1 box (inward faces). The output is reciprocal by
    // construction (viewfactors::RECIPROCITY_RULE), so A_i F_ij = A_j F_ji
    // is not tested; instead every factor against Howell's closed forms
    // (C-11 for the opposite faces, C-14 for the adjacent ones), the
    // correction the rule had to make (the raw estimates' reciprocity),
    // and every row's closure. Measured: largest factor error 1.4e-3
    // relative (4.0e-4 absolute), rows off by 2.1e-4, correction 1.35e-3
    // (3.0e-3, 8.5e-4, 3.0e-4 and 1.5e-3 before issue 22's finer elements
    // on the 2 x 1 faces); bounds 5e-3, 6e-4 and 3e-3.
    //
    // The formulas first, at the catalogue's values (tests/data).
    assert!((parallel_rectangles(1.0, 1.0, 1.0) - 0.199_824_895_698_387_46).abs() < 1e-12);
    assert!((perpendicular_rectangles(1.0, 1.0, 1.0) - 0.200_043_776_075_403_16).abs() < 1e-12);
    let extent = [2.0, 1.0, 1.0];
    let lo = [0.0, 0.0, 0.0];
    let faces = twopass::scene::file::box_faces(f32v(lo), f32v(extent));
    let names = ["x0", "x1", "y0", "y1", "z0", "z1"];
    let polys: Vec<_> = faces
        .into_iter()
        .zip(names)
        .map(|(mut f, n)| {
            f.reverse();
            (
                n.to_string(),
                vec![f
                    .iter()
                    .map(|v| [v.x as f64, v.y as f64, v.z as f64])
                    .collect()],
            )
        })
        .collect();
    let scene = scene_of(&polys);
    let s = ViewFactorSettings {
        resolution: 128,
        subdivisions: 12,
        seed: 0,
        ..Default::default()
    };
    let vf = viewfactors::compute(&scene, &s, &Silent).unwrap();
    // The axis a face's normal lies along, from its name.
    let axis = |name: &str| (name.as_bytes()[0] - b'x') as usize;
    let (mut worst, mut worst_rel, mut worst_sum) = (0f64, 0f64, 0f64);
    for (i, row) in vf.f.iter().enumerate() {
        let sum: f64 = row.iter().sum();
        worst_sum = worst_sum.max((sum - 1.0).abs());
        assert!((sum - 1.0).abs() < 6e-4, "row {i} sums to {sum}");
        let p = axis(&vf.surfaces[i].name);
        for (j, &got) in row.iter().enumerate() {
            let q = axis(&vf.surfaces[j].name);
            let want = if i == j {
                0.0
            } else if p == q {
                let (a, b) = ((p + 1) % 3, (p + 2) % 3);
                parallel_rectangles(extent[a], extent[b], extent[p])
            } else {
                // The common edge runs along the third axis.
                let r = 3 - p - q;
                perpendicular_rectangles(extent[r], extent[q], extent[p])
            };
            worst = worst.max((got - want).abs());
            if want > 0.0 {
                worst_rel = worst_rel.max((got - want).abs() / want);
            }
            assert!(
                (got - want).abs() <= 5e-3 * want,
                "F {} -> {} = {got}, closed form {want}",
                vf.surfaces[i].name,
                vf.surfaces[j].name
            );
        }
    }
    let correction = vf.reciprocity.max_correction;
    eprintln!(
        "box: largest error {worst:.2e} ({worst_rel:.2e} relative), row sums off by {worst_sum:.2e}, reciprocity correction {correction:.2e}"
    );
    assert!(
        correction < 3e-3,
        "raw estimates {correction} from reciprocal"
    );
}
