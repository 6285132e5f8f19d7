//! View factors where the closed-form catalogue does not reach (issue 22):
//! elongated surfaces (Howell C-11's 20 x 1 strips 1 apart) and the Cornell
//! room with its two blocks standing between its surfaces, in both modes,
//! against an independent reference: area-to-area Monte Carlo with
//! ray-cast obstruction, made by the seeded script
//! `tests/data/viewfactors/make_mc_reference.py` (numpy, 2e7 samples a
//! pair, its standard error stored beside each value, about 2.5e-4
//! relative). The strips also have the closed form, which checks the
//! script's estimator itself.
//!
//! Bounds: the targets plus three standard errors of the
//! reference: exact mode 0.1 % with obstruction, default (hemi-cube) mode
//! 1 %. Measured figures are printed and stated beside each bound. The
//! small obstructed pairs have their own seeds (the script's
//! `--only-small`).

mod common;

use common::*;
use twopass::base::progress::Silent;
use twopass::viewfactors::{self, Accuracy, ViewFactorSettings};
use twopass::Scene;

fn reference() -> serde_json::Value {
    json("viewfactors/mc_reference.json")
}

fn cornell_room() -> Scene {
    Scene::load_obj_files(&[data("viewfactors/cornell_room.obj")]).unwrap()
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

fn strips() -> Scene {
    scene_of(&[
        (
            "A".into(),
            vec![vec![
                [0.0, 0.0, 0.0],
                [20.0, 0.0, 0.0],
                [20.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ]],
        ),
        (
            "B".into(),
            vec![vec![
                [0.0, 0.0, 1.0],
                [0.0, 1.0, 1.0],
                [20.0, 1.0, 1.0],
                [20.0, 0.0, 1.0],
            ]],
        ),
    ])
}

#[test]
fn long_strips_in_both_modes_and_the_reference_script() {
    // Default mode: 1.9 % off before issue 22 (24 elements along 20 gave
    // the 1-wide strip two across), measured 0.19 % with elements sized by
    // the root of the area; bound 1 %. Exact: measured 1e-7, bound 1e-4.
    let exact_f = parallel_rectangles(20.0, 1.0, 1.0);
    let r = &reference()["strips_20x1_d1"];
    let (mc, se) = (
        r["F"].as_f64().unwrap(),
        r["standard_error"].as_f64().unwrap(),
    );
    assert!((r["closed_form_c11"].as_f64().unwrap() - exact_f).abs() < 1e-12);
    println!(
        "strips: closed form {exact_f:.6}, Monte Carlo {mc:.6} +- {se:.1e} ({:+.2} sigma)",
        (mc - exact_f) / se
    );
    assert!((mc - exact_f).abs() < 4.0 * se, "the script's estimator");
    let default = viewfactors::compute(&strips(), &ViewFactorSettings::default(), &Silent).unwrap();
    let exact = viewfactors::compute(
        &strips(),
        &ViewFactorSettings {
            accuracy: Accuracy::Exact,
            ..Default::default()
        },
        &Silent,
    )
    .unwrap();
    let (d, e) = (default.get("A", "B").unwrap(), exact.get("A", "B").unwrap());
    let (rd, re) = (d / exact_f - 1.0, e / exact_f - 1.0);
    println!("strips: default {d:.6} ({rd:+.2e}), exact {e:.6} ({re:+.2e})");
    assert!(rd.abs() < 0.01, "default mode {rd:+.2e}");
    assert!(re.abs() < 1e-4, "exact mode {re:+.2e}");
}

#[test]
fn the_cornell_room_with_its_blocks_in_both_modes() {
    // Pairs with the blocks between them (the floor under the blocks sees
    // nothing), and smaller pairs (F 0.03 to 0.12) each partly hidden by
    // the other block (`cornell_room_small`; standard errors 5e-4 of F,
    // floor -> tall block 6e-3: the block stands on the floor, an
    // unbounded integrand for the Monte Carlo estimate). Exact mode: every obstructed
    // pair integrated to 1e-4 with exact visibility at each point
    // (measured in the output; before issue 22, obstructed pairs refined
    // one level: floor -> ceiling -3.9 %). Default mode within 1 %.
    let r = reference();
    let scene = cornell_room();
    let exact = viewfactors::compute(
        &scene,
        &ViewFactorSettings {
            accuracy: Accuracy::Exact,
            ..Default::default()
        },
        &Silent,
    )
    .unwrap();
    let default = viewfactors::compute(&scene, &ViewFactorSettings::default(), &Silent).unwrap();
    let mut report = String::new();
    let mut failed = false;
    let cases = r["cornell_room"]
        .as_array()
        .unwrap()
        .iter()
        .chain(r["cornell_room_small"].as_array().unwrap());
    for case in cases {
        let (from, to) = (case["from"].as_str().unwrap(), case["to"].as_str().unwrap());
        let (mc, se) = (
            case["F"].as_f64().unwrap(),
            case["standard_error"].as_f64().unwrap(),
        );
        let e = exact.get(from, to).unwrap();
        let d = default.get(from, to).unwrap();
        let (ok_e, ok_d) = (
            (e - mc).abs() <= 1e-3 * mc + 3.0 * se,
            (d - mc).abs() <= 1e-2 * mc + 3.0 * se,
        );
        failed |= !(ok_e && ok_d);
        report.push_str(&format!(
            "{from:>12} -> {to:<8} Monte Carlo {mc:.6} +- {se:.1e}; exact {e:.6} ({:+.2e}{}), default {d:.6} ({:+.2e}{})\n",
            e / mc - 1.0,
            if ok_e { "" } else { " FAIL" },
            d / mc - 1.0,
            if ok_d { "" } else { " FAIL" },
        ));
    }
    println!("{report}");
    assert!(!failed, "{report}");
}
