//! The view-factor matrix in shares of rows (issue 23: rows spread over
//! processes or machines): shares that cover every surface once, made in
//! any order, assemble to bitwise the matrix of one `viewfactors::compute`,
//! in both accuracies; a hemi-cube row computed alone is bitwise the row of
//! the whole computation; shares that leave a gap, overlap or come from
//! another model are refused.

mod common;

use common::*;
use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::mesh::Mesh;
use twopass::radiosity::hemicube::FormFactors;
use twopass::scene::settings::{HemicubeSettings, MeshSettings, Mode};
use twopass::viewfactors::{self, Accuracy, RowsPart, ViewFactorSettings};

/// A 2 x 1 x 1 room (inward faces, one polygon each) with a 0.4 cube
/// (outward, six polygons in one surface: its sums run over several
/// polygons and elements) standing off the floor.
fn room() -> twopass::Scene {
    let to64 = |f: Vec<Vec3>| -> Vec<[f64; 3]> {
        f.iter()
            .map(|v| [v.x as f64, v.y as f64, v.z as f64])
            .collect()
    };
    let mut polys = Vec::new();
    let room = twopass::scene::file::box_faces(Vec3::ZERO, Vec3::new(2.0, 1.0, 1.0));
    for (mut f, n) in room.into_iter().zip(["x0", "x1", "y0", "y1", "z0", "z1"]) {
        f.reverse();
        polys.push((n.to_string(), vec![to64(f)]));
    }
    let cube = twopass::scene::file::box_faces(Vec3::new(0.7, 0.3, 0.2), Vec3::new(1.1, 0.7, 0.6));
    polys.push(("cube".into(), cube.into_iter().map(to64).collect()));
    scene_of(&polys)
}

fn settings(accuracy: Accuracy) -> ViewFactorSettings {
    ViewFactorSettings {
        resolution: 64,
        subdivisions: 6,
        seed: 3,
        accuracy,
    }
}

#[test]
fn shares_of_rows_in_any_order_assemble_to_the_whole_matrix() {
    let scene = room();
    assert_eq!(scene.objects().len(), 7);
    for accuracy in [Accuracy::Hemicube, Accuracy::Exact] {
        let s = settings(accuracy);
        let whole = viewfactors::compute(&scene, &s, &Silent).unwrap();
        // (The exact mode's shares cost a whole computation each split.)
        let splits = match accuracy {
            Accuracy::Hemicube => vec![
                vec![4..7, 0..2, 2..4],
                vec![6..7, 0..6],
                vec![0..1, 1..2, 2..3, 3..4, 4..5, 5..6, 6..7],
                vec![3..3, 0..7],
            ],
            Accuracy::Exact => vec![vec![6..7, 0..1, 2..6, 1..2], vec![3..3, 0..7]],
        };
        for split in splits {
            // Made in the order given (the cube's row last or first).
            let parts: Vec<RowsPart> = split
                .iter()
                .map(|r| viewfactors::compute_rows(&scene, &s, r.clone(), &Silent).unwrap())
                .collect();
            let got = viewfactors::assemble(&scene, &s, parts).unwrap();
            assert_eq!(got, whole, "{accuracy:?} {split:?}");
        }
    }
}

#[test]
fn a_hemicube_row_computed_alone_is_the_row_of_the_whole() {
    let scene = room();
    let mesh = Mesh::build(&scene, &MeshSettings::default()).unwrap();
    let hc = HemicubeSettings {
        resolution: 64,
        rotate: true,
        seed: 7,
        mirror_depth: 0,
        mirror_spread: 0.0,
    };
    let whole = FormFactors::compute(&mesh, &hc, Mode::Diffuse, &Silent);
    let n = mesh.elements().len();
    assert!(n > 70, "{n} elements");
    // A scattered selection, out of order, across the chunks of 64.
    let picked: Vec<usize> = (0..n).rev().step_by(3).collect();
    let rows = FormFactors::element_rows(&mesh, &hc, Mode::Diffuse, &picked, &Silent);
    assert_eq!(rows.len(), picked.len());
    for (&e, row) in picked.iter().zip(&rows) {
        assert_eq!(row.as_slice(), whole.row(e), "element {e}");
        assert!(!row.is_empty(), "element {e} sees something");
    }
}

#[test]
fn shares_that_do_not_cover_the_rows_once_are_refused() {
    let scene = room();
    for accuracy in [Accuracy::Hemicube, Accuracy::Exact] {
        let s = settings(accuracy);
        let part =
            |r: std::ops::Range<usize>| viewfactors::compute_rows(&scene, &s, r, &Silent).unwrap();
        let a = part(0..3);
        let b = part(3..7);
        let mut bad = b.clone();
        bad.values.pop();
        let err = viewfactors::assemble(&scene, &s, vec![a.clone(), bad]).unwrap_err();
        assert!(err.to_string().contains("another model"), "{err}");
        assert!(viewfactors::compute_rows(&scene, &s, 5..9, &Silent).is_err());
        if accuracy == Accuracy::Exact {
            continue; // the cover is checked before either mode's values
        }
        let gap = viewfactors::assemble(&scene, &s, vec![a.clone(), part(4..7)]);
        assert!(gap.unwrap_err().to_string().contains("row 3 is next"));
        let overlap = viewfactors::assemble(&scene, &s, vec![a.clone(), b.clone(), part(2..4)]);
        assert!(overlap.is_err());
        let short = viewfactors::assemble(&scene, &s, vec![a]);
        assert!(short.unwrap_err().to_string().contains("7 surfaces"));
    }
}
