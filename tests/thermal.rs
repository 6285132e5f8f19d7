//! The net radiation method (`twopass::thermal`) against textbook closed
//! forms, each cited where it is used, on geometry that goes through the
//! view factors (so what is checked is the whole chain: model -> view
//! factors -> heat exchange). The view factors in the references are
//! Howell's closed forms (C-11, parallel rectangles), not twopass's.
//!
//! References: Modest, "Radiative Heat Transfer" (3rd ed., 2013), chapter
//! 5; Incropera & DeWitt, "Fundamentals of Heat and Mass Transfer", section
//! 13.3 (the network forms); Siegel & Howell, "Thermal Radiation Heat
//! Transfer", chapter 6 (cavities).

mod common;

use std::f64::consts::PI;

use common::*;
use twopass::base::progress::Silent;
use twopass::thermal::{self, Condition, Problem, SurfaceSpec, STEFAN_BOLTZMANN as SIGMA};
use twopass::viewfactors::{self, Accuracy, ViewFactorSettings, ViewFactors};

const EXACT: ViewFactorSettings = ViewFactorSettings {
    resolution: 256,
    subdivisions: 24,
    seed: 0,
    accuracy: Accuracy::Exact,
};

const HEMICUBE: ViewFactorSettings = ViewFactorSettings {
    resolution: 128,
    subdivisions: 12,
    seed: 0,
    accuracy: Accuracy::Hemicube,
};

type Polys = Vec<Vec<[f64; 3]>>;

/// The six inward faces of the box `[0, w] x [0, w] x [0, h]`, in the order
/// x0, x1, y0, y1, z0 (floor), z1 (ceiling).
fn box_inward(w: f64, h: f64) -> Vec<Vec<[f64; 3]>> {
    use twopass::base::math::Vec3;
    twopass::scene::file::box_faces(Vec3::ZERO, Vec3::new(w as f32, w as f32, h as f32))
        .into_iter()
        .map(|mut f| {
            f.reverse();
            f.iter()
                .map(|v| [v.x as f64, v.y as f64, v.z as f64])
                .collect()
        })
        .collect()
}

fn temperature(emissivity: f64, t: f64) -> SurfaceSpec {
    SurfaceSpec {
        emissivity,
        condition: Condition::Temperature(t),
    }
}

fn flux(emissivity: f64, q: f64) -> SurfaceSpec {
    SurfaceSpec {
        emissivity,
        condition: Condition::HeatFlux(q),
    }
}

fn rel(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs()
}

/// Howell C-11: aligned parallel a x b rectangles at distance c.
fn parallel_rectangles(a: f64, b: f64, c: f64) -> f64 {
    let (x, y) = (a / c, b / c);
    let (x1, y1) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    2.0 / (PI * x * y)
        * (((1.0 + x * x) * (1.0 + y * y) / (1.0 + x * x + y * y))
            .sqrt()
            .ln()
            + x * y1 * (x / y1).atan()
            + y * x1 * (y / x1).atan()
            - x * x.atan()
            - y * y.atan())
}

/// A square `w x w` floor (1) and ceiling (2) at height `h`, the four walls
/// one re-radiating surface R.
fn floor_ceiling_walls(w: f64, h: f64) -> twopass::Scene {
    let mut f = box_inward(w, h);
    let ceiling = f.pop().unwrap();
    let floor = f.pop().unwrap();
    scene_of(&[
        ("floor".into(), vec![floor]),
        ("ceiling".into(), vec![ceiling]),
        ("walls".into(), f),
    ])
}

/// The three-surface enclosure with one re-radiating surface R (Incropera
/// & DeWitt eq. 13.30; Modest example 5.4): with `E_b = sigma T^4` and the
/// network's resistances, `Q_1 = (E_b1 - E_b2) / (R_1 + R_eq + R_2)`,
/// `R_k = (1 - eps_k) / (eps_k A_k)`, `1 / R_eq = A_1 F_12 + 1 / (1 / (A_1
/// F_1R) + 1 / (A_2 F_2R))`; `J_R` is the mean of `J_1`, `J_2` weighted by
/// `A_1 F_1R`, `A_2 F_2R`, and `sigma T_R^4 = J_R`. Returns (Q_1, T_R).
fn three_surface(a: f64, f12: f64, (e1, t1): (f64, f64), (e2, t2): (f64, f64)) -> (f64, f64) {
    let (eb1, eb2) = (SIGMA * t1.powi(4), SIGMA * t2.powi(4));
    let (r1, r2) = ((1.0 - e1) / (e1 * a), (1.0 - e2) / (e2 * a));
    let g1r = a * (1.0 - f12);
    let req = 1.0 / (a * f12 + 1.0 / (2.0 / g1r));
    let q1 = (eb1 - eb2) / (r1 + req + r2);
    let (j1, j2) = (eb1 - q1 * r1, eb2 + q1 * r2);
    let jr = (j1 + j2) / 2.0;
    (q1, (jr / SIGMA).powf(0.25))
}

fn solve_box(vf: &ViewFactors, hot: (f64, f64), cold: (f64, f64)) -> thermal::Exchange {
    let problem = Problem {
        surfaces: vec![
            temperature(hot.0, hot.1),
            temperature(cold.0, cold.1),
            flux(0.3, 0.0),
        ],
        surroundings_temperature: None,
    };
    thermal::solve(vf, &problem).unwrap()
}

#[test]
fn three_surface_enclosure_with_a_reradiating_surface() {
    // A 1 x 1 floor at 1000 K (eps 0.8), the ceiling 0.5 above at 500 K
    // (eps 0.4), re-radiating walls. Exact view factors (1e-5): the heat
    // rate within 1e-4 of the network formula (measured 3.5e-9).
    let (w, h) = (1.0, 0.5);
    let vf = viewfactors::compute(&floor_ceiling_walls(w, h), &EXACT, &Silent).unwrap();
    let (hot, cold) = ((0.8, 1000.0), (0.4, 500.0));
    let x = solve_box(&vf, hot, cold);
    let (q1, t_r) = three_surface(w * w, parallel_rectangles(w, w, h), hot, cold);
    let s = &x.surfaces;
    println!(
        "Q1 {} (formula {q1}, rel {:.2e}); T_R {} ({t_r}); Q2 {} Q_R {}; {:?}",
        s[0].heat_rate,
        rel(s[0].heat_rate, q1),
        s[2].temperature,
        s[1].heat_rate,
        s[2].heat_rate,
        x.summary
    );
    assert!(rel(s[0].heat_rate, q1) < 1e-4);
    assert!(rel(s[1].heat_rate, -q1) < 1e-4);
    assert!(rel(s[2].temperature, t_r) < 1e-4);
    assert_eq!(s[2].heat_flux, 0.0);
    // Closed: the surroundings see (almost) nothing, the balance closes.
    assert!(x.summary.surroundings_view.abs() < 1e-4);
    assert!(x.summary.balance_relative < 1e-9, "{:?}", x.summary);
    // Each surface's own identities: q = J - G = eps (E_b - G).
    for (k, (e, t)) in [hot, cold].into_iter().enumerate() {
        let want = e * (SIGMA * t.powi(4) - s[k].irradiation);
        assert!(rel(s[k].heat_flux, want) < 1e-9);
    }
}

#[test]
fn large_parallel_plates_approach_the_infinite_plates_formula() {
    // Infinite parallel plates (Modest eq. 5.28): q = sigma (T1^4 - T2^4)
    // / (1/eps1 + 1/eps2 - 1). Approximated by w x w plates 1 apart closed
    // by re-radiating sides: the three-surface formula's deficit is about
    // (1 - F_12) / 2 in the conductance, O(1/w). Measured (exact mode):
    // w = 10: 3.3 %, w = 40: 0.88 % off; bounds: within 1.2 % at w = 40,
    // the error falling at least 3x from w = 10 to 40, and each within
    // 2e-4 of the finite box's formula (measured 4e-8).
    let (hot, cold): ((f64, f64), (f64, f64)) = ((0.8, 1000.0), (0.4, 500.0));
    let infinite = SIGMA * (hot.1.powi(4) - cold.1.powi(4)) / (1.0 / hot.0 + 1.0 / cold.0 - 1.0);
    let mut errs = Vec::new();
    for w in [10.0, 40.0] {
        let vf = viewfactors::compute(&floor_ceiling_walls(w, 1.0), &EXACT, &Silent).unwrap();
        let x = solve_box(&vf, hot, cold);
        let (q1, _) = three_surface(w * w, parallel_rectangles(w, w, 1.0), hot, cold);
        let got = x.surfaces[0].heat_flux;
        println!(
            "w {w}: q {got} W/m2, infinite plates {infinite}, box formula {}, rel to box {:.2e}",
            q1 / (w * w),
            rel(got * w * w, q1)
        );
        assert!(rel(got * w * w, q1) < 2e-4);
        errs.push(rel(got, infinite));
    }
    println!("departure from infinite plates at w = 10, 40: {errs:?}");
    assert!(errs[1] < 0.012 && errs[0] > 3.0 * errs[1], "{errs:?}");
}

/// A closed convex body 1 inside an enclosure 2 (Modest eq. 5.27, concentric
/// spheres and long cylinders): `Q_1 = A_1 sigma (T1^4 - T2^4) / (1/eps1 +
/// (A_1/A_2) (1/eps2 - 1))`.
fn enclosed_body(a1: f64, a2: f64, (e1, t1): (f64, f64), (e2, t2): (f64, f64)) -> f64 {
    a1 * SIGMA * (t1.powi(4) - t2.powi(4)) / (1.0 / e1 + a1 / a2 * (1.0 / e2 - 1.0))
}

fn solve_two(
    scene: &twopass::Scene,
    settings: &ViewFactorSettings,
    hot: (f64, f64),
    cold: (f64, f64),
) -> thermal::Exchange {
    let vf = viewfactors::compute(scene, settings, &Silent).unwrap();
    let problem = Problem {
        surfaces: vec![temperature(hot.0, hot.1), temperature(cold.0, cold.1)],
        surroundings_temperature: None,
    };
    thermal::solve(&vf, &problem).unwrap()
}

#[test]
fn concentric_spheres_converge_with_tessellation() {
    // Spheres r1 = 0.5 (outward, eps 0.5, 800 K) inside r2 = 1 (inward,
    // eps 0.3, 300 K): Q_1 by eq. 5.27 with A_1/A_2 = 1/4. The inner sphere
    // has n x 2n facets, the outer 2n x 4n (similar tessellations would
    // keep A_1/A_2 = 1/4 exactly and hide the tessellation), so the
    // areas' O(1/n^2) departure shows. Hemi-cube mode (128, 12).
    // Measured errors against the true spheres' value: n = 4: 1.04e-1,
    // 8: 2.6e-2, 12: 1.1e-2, roughly 1/n^2; bounds: each step falls by 2x,
    // n = 12 within 1.5 %; against eq. 5.27 with the facets' own areas
    // (measured up to 6.0e-4, the view factors' accuracy) within 2e-3.
    let (hot, cold) = ((0.5, 800.0), (0.3, 300.0));
    let want = enclosed_body(PI, 4.0 * PI, hot, cold);
    let mut errs = Vec::new();
    for n in [4, 8, 12] {
        let scene = scene_of(&[
            (
                "inner".into(),
                sphere_polygons([0.0; 3], 0.5, n, 2 * n, false),
            ),
            (
                "outer".into(),
                sphere_polygons([0.0; 3], 1.0, 2 * n, 4 * n, true),
            ),
        ]);
        let x = solve_two(&scene, &HEMICUBE, hot, cold);
        let (a1, a2) = (x.surfaces[0].area, x.surfaces[1].area);
        let facets = enclosed_body(a1, a2, hot, cold);
        let got = x.surfaces[0].heat_rate;
        println!(
            "n {n}: Q1 {got} W, true spheres {want}, facets' areas {facets} (rel {:.2e}); {}",
            rel(got, facets),
            x.summary.view_factors
        );
        assert!(rel(got, facets) < 2e-3);
        errs.push(rel(got, want));
    }
    println!("concentric spheres, error at n = 4, 8, 12: {errs:?}");
    assert!(errs[0] > 2.0 * errs[1] && errs[1] > 2.0 * errs[2] && errs[2] < 0.015);
}

/// A closed cylinder (prism) of `n` sides, radius `r`, from z = 0 to `l`.
fn can(r: f64, l: f64, n: usize, inward: bool) -> Polys {
    let p = |k: usize, z: f64| {
        let a = 2.0 * PI * k as f64 / n as f64;
        [r * a.cos(), r * a.sin(), z]
    };
    let mut out: Polys = (0..n)
        .map(|k| vec![p(k, 0.0), p(k + 1, 0.0), p(k + 1, l), p(k, l)])
        .collect();
    out.push((0..n).rev().map(|k| p(k, 0.0)).collect());
    out.push((0..n).map(|k| p(k, l)).collect());
    if inward {
        out.iter_mut().for_each(|f| f.reverse());
    }
    out
}

#[test]
fn concentric_cylinders_converge_with_tessellation() {
    // Long concentric cylinders (Modest eq. 5.27 with A_1/A_2 = r1/r2 for
    // infinite ones): here closed cans r1 = 0.5, length 4 (eps 0.5, 800 K)
    // inside r2 = 1, length 5 (eps 0.3, 300 K), centred; the formula holds
    // for the cans with their true areas (lateral + ends: A_1/A_2 =
    // 0.5 (4 + 0.5) / (5 + 1) = 0.375), and the long-cylinder ratio 0.5 is
    // its limit with length. Inner n sides, outer 2n. Hemi-cube mode at
    // 24 subdivisions (at 12 the outer can's row closes to 0.9944 only:
    // the point collocation at its concave corners). Measured errors
    // against the true cans' value: n = 8: 2.6e-2, 16: 6.2e-3, 32: 1.6e-3
    // (1/n^2); bounds: 3x per doubling, n = 32 within 2.5e-3; against eq.
    // 5.27 with the facets' own areas (measured up to 4.9e-4) within 2e-3.
    let (hot, cold) = ((0.5, 800.0), (0.3, 300.0));
    let (a1, a2) = (2.0 * PI * 0.5 * (4.0 + 0.5), 2.0 * PI * (5.0 + 1.0));
    let want = enclosed_body(a1, a2, hot, cold);
    let mut errs = Vec::new();
    for n in [8, 16, 32] {
        let mut inner = can(0.5, 4.0, n, false);
        for f in &mut inner {
            f.iter_mut().for_each(|v| v[2] += 0.5);
        }
        let scene = scene_of(&[
            ("inner".into(), inner),
            ("outer".into(), can(1.0, 5.0, 2 * n, true)),
        ]);
        let settings = ViewFactorSettings {
            subdivisions: 24,
            ..HEMICUBE
        };
        let x = solve_two(&scene, &settings, hot, cold);
        let facets = enclosed_body(x.surfaces[0].area, x.surfaces[1].area, hot, cold);
        let got = x.surfaces[0].heat_rate;
        println!(
            "n {n}: Q1 {got} W, true cans {want}, facets' areas {facets} (rel {:.2e}); {}",
            rel(got, facets),
            x.summary.view_factors
        );
        assert!(rel(got, facets) < 2e-3);
        errs.push(rel(got, want));
    }
    println!("concentric cylinders, error at n = 8, 16, 32: {errs:?}");
    assert!(errs[0] > 3.0 * errs[1] && errs[1] > 3.0 * errs[2] && errs[2] < 2.5e-3);
}

#[test]
fn a_cavitys_apparent_emissivity() {
    // An isothermal diffuse cavity treated as one surface of uniform
    // radiosity (Siegel & Howell section 6.3; Modest eq. 5.31): with the
    // opening's share f = A_open / A_walls, the apparent emissivity is
    // eps_a = Q / (A_open sigma T^4) = eps / (eps + f (1 - eps)). A cube
    // open on top (f = 1/5), walls eps 0.5 at 1000 K, cold surroundings:
    // eps_a = 0.5 / 0.6 = 0.8333. Exact view factors: within 1e-4
    // (measured 7e-9).
    let mut faces = box_inward(1.0, 1.0);
    faces.pop();
    let vf = viewfactors::compute(&scene_of(&[("cavity".into(), faces)]), &EXACT, &Silent).unwrap();
    for eps in [0.2, 0.5, 0.9] {
        let problem = Problem {
            surfaces: vec![temperature(eps, 1000.0)],
            surroundings_temperature: None,
        };
        let x = thermal::solve(&vf, &problem).unwrap();
        let apparent = x.surfaces[0].heat_rate / (SIGMA * 1000f64.powi(4));
        let want = eps / (eps + 0.2 * (1.0 - eps));
        println!("eps {eps}: apparent {apparent} (formula {want})");
        assert!(rel(apparent, want) < 1e-4);
        assert!((x.summary.surroundings_view - 1.0 / 5.0).abs() < 1e-5);
        assert!(x.summary.balance_relative < 1e-9);
    }
}

/// The six faces of a box as six surfaces, the ceiling left open.
fn open_box() -> ViewFactors {
    let mut faces = box_inward(1.0, 0.7);
    faces.pop();
    let names = ["x0", "x1", "y0", "y1", "floor"];
    let polys: Vec<(String, Polys)> = faces
        .into_iter()
        .zip(names)
        .map(|(f, n)| (n.to_string(), vec![f]))
        .collect();
    viewfactors::compute(&scene_of(&polys), &EXACT, &Silent).unwrap()
}

#[test]
fn gebhart_factors_close_are_reciprocal_and_give_the_same_heat_rates() {
    // Independent route to the same heat rates: Q_i = eps_i A_i E_bi -
    // sum_j eps_j A_j B_ji E_bj - E_bs sum_k A_k F_ks (delta_ki eps_i +
    // (1 - eps_k) B_ki) (what i absorbs of the others' and the
    // surroundings' emission). Rows of B sum to 1 and eps_i A_i B_ij =
    // eps_j A_j B_ji (Modest section 5.4), to rounding.
    let vf = open_box();
    let eps = [0.2, 0.5, 0.9, 0.35, 0.7];
    let temps = [400.0, 650.0, 300.0, 900.0, 520.0];
    let t_s = 280.0;
    let b = thermal::gebhart(&vf, &eps).unwrap();
    let n = eps.len();
    assert_eq!(b.to.len(), n + 1);
    let a: Vec<f64> = vf.surfaces.iter().map(|s| s.area).collect();
    for i in 0..n {
        let sum: f64 = b.b[i].iter().sum();
        assert!((sum - 1.0).abs() < 1e-12, "row {i} sums to {sum}");
        for j in 0..n {
            let (x, y) = (eps[i] * a[i] * b.b[i][j], eps[j] * a[j] * b.b[j][i]);
            assert!((x - y).abs() <= 1e-12 * x.max(y), "{i} {j}: {x} {y}");
        }
    }
    let problem = Problem {
        surfaces: (0..n).map(|i| temperature(eps[i], temps[i])).collect(),
        surroundings_temperature: Some(t_s),
    };
    let x = thermal::solve(&vf, &problem).unwrap();
    let eb: Vec<f64> = temps.iter().map(|t| SIGMA * t.powi(4)).collect();
    let ebs = SIGMA * t_s.powi(4);
    let f_s = thermal::surroundings_factors(&vf);
    for i in 0..n {
        let from_others: f64 = (0..n).map(|j| eps[j] * a[j] * b.b[j][i] * eb[j]).sum();
        let from_surroundings: f64 = (0..n)
            .map(|k| {
                let own = if k == i { eps[i] } else { 0.0 };
                a[k] * f_s[k] * (own + (1.0 - eps[k]) * b.b[k][i])
            })
            .sum::<f64>()
            * ebs;
        let q = eps[i] * a[i] * eb[i] - from_others - from_surroundings;
        let got = x.surfaces[i].heat_rate;
        assert!(
            (got - q).abs() <= 1e-9 * got.abs().max(q.abs()),
            "{i}: net radiation {got}, Gebhart {q}"
        );
    }
    assert!(x.summary.balance_relative < 1e-9, "{:?}", x.summary);
}

#[test]
fn imposed_fluxes_give_back_the_temperatures_that_cause_them() {
    // Solve with temperatures, impose the fluxes found on two surfaces and
    // solve again: the temperatures come back (to 1e-9).
    let vf = open_box();
    let eps = [0.2, 0.5, 0.9, 0.35, 0.7];
    let temps = [400.0, 650.0, 300.0, 900.0, 520.0];
    let first = Problem {
        surfaces: (0..5).map(|i| temperature(eps[i], temps[i])).collect(),
        surroundings_temperature: Some(280.0),
    };
    let x = thermal::solve(&vf, &first).unwrap();
    let mut second = first.clone();
    for i in [1, 3] {
        second.surfaces[i] = flux(eps[i], x.surfaces[i].heat_flux);
    }
    let y = thermal::solve(&vf, &second).unwrap();
    for i in 0..5 {
        assert!(rel(y.surfaces[i].temperature, temps[i]) < 1e-9);
        assert!((y.surfaces[i].heat_rate - x.surfaces[i].heat_rate).abs() < 1e-6);
    }
}

#[test]
fn undetermined_and_impossible_problems_are_refused() {
    let vf = viewfactors::compute(&floor_ceiling_walls(1.0, 0.5), &EXACT, &Silent).unwrap();
    // A closed enclosure with every flux imposed: temperatures undetermined.
    let all_flux = Problem {
        surfaces: vec![flux(0.5, 100.0), flux(0.5, -100.0), flux(0.5, 0.0)],
        surroundings_temperature: None,
    };
    let e = thermal::solve(&vf, &all_flux).unwrap_err().to_string();
    assert!(e.contains("undetermined"), "{e}");
    // A surface asked to absorb more than eps G: no temperature does it.
    let too_cold = Problem {
        surfaces: vec![temperature(0.5, 500.0), flux(0.5, -1e6), flux(0.5, 0.0)],
        surroundings_temperature: None,
    };
    let e = thermal::solve(&vf, &too_cold).unwrap_err().to_string();
    assert!(e.contains("surface ceiling") && e.contains("0 K"), "{e}");
    // Library callers get the same range checks as the file.
    let bad = Problem {
        surfaces: vec![
            temperature(1.2, 500.0),
            temperature(0.5, -1.0),
            flux(0.5, 0.0),
        ],
        surroundings_temperature: Some(0.0),
    };
    let e = thermal::solve(&vf, &bad).unwrap_err().to_string();
    assert!(
        e.contains("emissivity 1.2") && e.contains("-1 K") && e.contains("surroundings"),
        "{e}"
    );
}
