//! The solver against `tests/data/radiosity_cases.json`: alone on the listed
//! exact form factors, and end to end (mesh the faces, hemi-cube factors,
//! progressive refinement).
//!
//! Tolerances.
//! - Solver alone: the direct solution to 1e-5 relative (the solver runs to
//!   a residual of 1e-10; f32 storage of B and F limits it).
//! - Furnaces (a1-a3) end to end: B = E / (1 - rho) on every face within
//!   0.5 %, on any mesh: it only needs closed rows.
//! - Other cases end to end: the face averages of a subdivided solver
//!   approach `continuous_limit_numeric.B_extrapolated`, within 0.5 % (the
//!   emitter) and 1 % (other faces) at 8 elements a side (measured: 0.35 %
//!   and 0.55 % at most); the power balance
//!   sum A B = sum A E / (1 - rho) of a closed uniform box within 0.5 %.

mod common;

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;

use common::*;
use serde_json::Value;
use twopass::base::progress::Silent;
use twopass::radiosity::hemicube::{solve_progressive, FormFactors, System};
use twopass::scene::settings::{Settings, SolverSettings};
use twopass::scene::{mtl, obj};
use twopass::{Rgb, Solution};

/// A value per patch as RGB (grey cases replicate their one value).
fn rgb_values(v: &Value) -> Vec<[f64; 3]> {
    let grey = v["channels"].as_array().unwrap().len() == 1;
    v["values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| {
            if grey {
                [x.as_f64().unwrap(); 3]
            } else {
                v3(x)
            }
        })
        .collect()
}

fn solution_b(case: &Value, key: &str) -> Vec<[f64; 3]> {
    case[key]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| {
            if x.is_array() {
                v3(x)
            } else {
                [x.as_f64().unwrap(); 3]
            }
        })
        .collect()
}

#[test]
fn solver_alone_reproduces_the_direct_solutions() {
    let cases = json("radiosity_cases.json");
    for case in cases["cases"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        let rows: Vec<Vec<f64>> = case["form_factors"]["matrix"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                r.as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect()
            })
            .collect();
        let n = rows.len();
        let ff = FormFactors::from_dense(&rows);
        let areas: Vec<f64> = case["patches"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["area"].as_f64().unwrap())
            .collect();
        let e = rgb_values(&case["emission"]);
        let rho = rgb_values(&case["reflectance"]);
        let to_rgb = |v: &[f64; 3]| Rgb::new(v[0] as f32, v[1] as f32, v[2] as f32);
        let patch: Vec<u32> = (0..n as u32).collect();
        let sys = System {
            element_patch: &patch,
            element_area: &areas,
            patch_area: &areas,
            reflectance: &rho.iter().map(to_rgb).collect::<Vec<_>>(),
            transmittance: &[],
            twin: &[],
            emission: &e.iter().map(to_rgb).collect::<Vec<_>>(),
            form_factors: &ff,
            chain_attenuation: &Default::default(),
            forward: &[],
            direct: &[],
        };
        let settings = SolverSettings {
            threshold: 1e-10,
            ..Default::default()
        };
        let (b, report) = solve_progressive(&sys, &settings, &Silent);
        assert!(report.converged, "{id}");
        let want = solution_b(&case["solution"], "B");
        for i in 0..n {
            for c in 0..3 {
                let (got, w) = (b[i][c] as f64, want[i][c]);
                assert!(
                    (got - w).abs() <= 1e-5 * w.abs().max(1e-3),
                    "{id} patch {i} band {c}: {got} vs {w}"
                );
            }
        }
        // Energy bookkeeping: emitted = absorbed + escaped + unshot.
        let closing = report.emitted_power
            - report.absorbed_power
            - report.escaped_power
            - report.unshot_power;
        assert!(
            closing.abs() < 1e-6 * report.emitted_power,
            "{id}: {report:?}"
        );
        let escaped = case["checks"]["escaped_power_W"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .sum::<f64>();
        let scale = if case["emission"]["channels"].as_array().unwrap().len() == 1 {
            3.0
        } else {
            1.0
        };
        assert!(
            (report.escaped_power - scale * escaped).abs() < 1e-4 * report.emitted_power,
            "{id}: escaped {} vs {}",
            report.escaped_power,
            scale * escaped
        );
    }
}

/// The case's faces as an OBJ scene, one object and material per face:
/// Kd = rho, Ke = E / pi (radiance).
fn case_scene(case: &Value) -> twopass::Scene {
    let e = rgb_values(&case["emission"]);
    let rho = rgb_values(&case["reflectance"]);
    let mut objtext = String::from("mtllib m.mtl\n");
    let mut mtltext = String::new();
    let mut n = 0;
    for (i, p) in case["patches"].as_array().unwrap().iter().enumerate() {
        let name = p["name"].as_str().unwrap();
        writeln!(
            mtltext,
            "newmtl m{i}\nKd {} {} {}\nKe {} {} {}",
            rho[i][0],
            rho[i][1],
            rho[i][2],
            e[i][0] / PI,
            e[i][1] / PI,
            e[i][2] / PI
        )
        .unwrap();
        writeln!(objtext, "o {name}\nusemtl m{i}").unwrap();
        let vs = p["vertices"].as_array().unwrap();
        for v in vs {
            let v = v3(v);
            writeln!(objtext, "v {} {} {}", v[0], v[1], v[2]).unwrap();
        }
        writeln!(
            objtext,
            "f {}",
            (1..=vs.len())
                .map(|k| (n + k).to_string())
                .collect::<Vec<_>>()
                .join(" ")
        )
        .unwrap();
        n += vs.len();
    }
    let s = obj::parse(&objtext, Path::new("case.obj"), |_| {
        mtl::parse(&mtltext, Path::new("m.mtl"))
    })
    .unwrap();
    s.validate().unwrap();
    s
}

fn solve_case(case: &Value, elements_per_side: f32) -> (Solution, Vec<[f64; 3]>, Vec<f64>) {
    let scene = case_scene(case);
    let mut settings = Settings::default();
    settings.mesh.max_element_size = Some(1.0 / elements_per_side);
    settings.mesh.max_patch_size = Some(0.25);
    settings.solver.threshold = 1e-7;
    let sol = Solution::compute(&scene, &settings, &Silent).unwrap();
    let mut avgs = Vec::new();
    let mut areas = Vec::new();
    for p in case["patches"].as_array().unwrap() {
        let b = sol
            .object_mean_radiosity(p["name"].as_str().unwrap())
            .unwrap();
        avgs.push([b[0] as f64, b[1] as f64, b[2] as f64]);
        areas.push(p["area"].as_f64().unwrap());
    }
    (sol, avgs, areas)
}

#[test]
fn white_furnaces_give_e_over_one_minus_rho_on_any_mesh() {
    let cases = json("radiosity_cases.json");
    for id in [
        "a1_white_furnace_cube_grey",
        "a2_white_furnace_cube_rgb",
        "a3_generalised_furnace_cube",
    ] {
        let case = cases["cases"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["id"] == id)
            .unwrap();
        let want = solution_b(&case["solution"], "B");
        for per_side in [1.0, 3.0, 8.0] {
            let (sol, avgs, _) = solve_case(case, per_side);
            for (i, b) in avgs.iter().enumerate() {
                for c in 0..3 {
                    let rel = (b[c] - want[i][c]).abs() / want[i][c];
                    assert!(
                        rel < 0.005,
                        "{id} at {per_side}/side, face {i} band {c}: {} vs {}",
                        b[c],
                        want[i][c]
                    );
                }
            }
            // Every element, not just the averages.
            for (e, b) in sol.element_radiosity().iter().enumerate() {
                let i = sol.mesh().surface_of(e).object.0 as usize;
                for c in 0..3 {
                    assert!(
                        (b[c] as f64 - want[i][c]).abs() < 0.005 * want[i][c],
                        "{id}: element {e}"
                    );
                }
            }
        }
    }
}

#[test]
fn subdivided_solutions_approach_the_continuous_limit() {
    let cases = json("radiosity_cases.json");
    for id in [
        "b1_cube_floor_emitter_grey",
        "b2_cube_floor_emitter_rgb",
        "d1_box_2x1x1_floor_emitter",
        "c1_two_parallel_squares_open",
    ] {
        let case = cases["cases"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["id"] == id)
            .unwrap();
        let want = solution_b(&case["continuous_limit_numeric"], "B_extrapolated");
        let (_, avgs, areas) = solve_case(case, 8.0);
        let mut report = String::new();
        for (i, b) in avgs.iter().enumerate() {
            for c in 0..3 {
                let rel = (b[c] - want[i][c]).abs() / want[i][c];
                let tol = if i == 0 { 0.005 } else { 0.01 };
                writeln!(
                    report,
                    "{id} face {i} band {c}: {:.5} vs {:.5} ({:+.2} %)",
                    b[c],
                    want[i][c],
                    100.0 * (b[c] / want[i][c] - 1.0)
                )
                .unwrap();
                assert!(rel < tol, "{report}");
            }
        }
        if case["closed_enclosure"].as_bool().unwrap() {
            // sum A B = sum A E / (1 - rho) for uniform rho.
            let e = rgb_values(&case["emission"]);
            let rho = rgb_values(&case["reflectance"]);
            for c in 0..3 {
                let lhs: f64 = avgs.iter().zip(&areas).map(|(b, a)| b[c] * a).sum();
                let rhs: f64 =
                    e.iter().zip(&areas).map(|(e, a)| e[c] * a).sum::<f64>() / (1.0 - rho[0][c]);
                assert!(
                    (lhs - rhs).abs() < 0.005 * rhs,
                    "{id} band {c}: {lhs} vs {rhs}"
                );
            }
        }
        println!("{report}");
    }
}
