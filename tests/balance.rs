//! The adaptive refinement is 2:1 balanced (a restricted quadtree, Baum et
//! al. 1991): no element has a neighbour across an edge more than one level
//! finer, so the only T-vertices are edge midpoints.
//!
//! Checked by brute force over the elements' edges, geometrically: for
//! every two edges of coplanar, like-facing elements of one material (what
//! the mesh welds into one surface) that lie on one line and overlap, the
//! longer is at most twice the shorter; every vertex inside another
//! element's edge of the same polygon is that edge's midpoint; every
//! recorded T-vertex is the
//! midpoint of a whole element edge (not of a half). The checker is shown
//! to catch a hand-made unbalanced tiling; with the balance turned off in
//! `Mesh::refine` the two refinement tests fail (4 and 4 violations on the
//! square, 208 and 208 on the Cornell box).

mod common;

use common::cornell_scene;
use twopass::base::color::Rgb;
use twopass::base::error::Location;
use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::mesh::Mesh;
use twopass::scene::material::Material;
use twopass::scene::settings::{MeshSettings, Settings};
use twopass::scene::{Object, ObjectMeshing, Polygon, Scene};
use twopass::Solution;

/// A planar element: corners, unit normal, material.
struct Poly {
    corners: Vec<Vec3>,
    normal: Vec3,
    material: u32,
    /// The mesh's surface (a polygon's side).
    surface: u32,
}

fn polys(mesh: &Mesh) -> Vec<Poly> {
    let pos = mesh.positions();
    mesh.elements()
        .iter()
        .map(|el| {
            let patch = &mesh.patches()[el.patch as usize];
            Poly {
                corners: el.vertex_ids().iter().map(|&v| pos[v as usize]).collect(),
                normal: patch.normal,
                material: mesh.surfaces()[patch.surface as usize].material.0,
                surface: patch.surface,
            }
        })
        .collect()
}

fn edges(p: &Poly) -> impl Iterator<Item = (Vec3, Vec3)> + '_ {
    let n = p.corners.len();
    (0..n).map(move |k| (p.corners[k], p.corners[(k + 1) % n]))
}

/// Whether `q` and `p` lie on one plane, facing the same way, of one
/// material.
fn same_surface(p: &Poly, q: &Poly, eps: f32) -> bool {
    p.material == q.material
        && p.normal.dot(q.normal) > 0.9999
        && q.corners
            .iter()
            .all(|&c| (c - p.corners[0]).dot(p.normal).abs() < eps)
}

/// The violations: (longer / shorter edge ratio above 2, vertices inside
/// an edge off its midpoint). The second counts only vertices of elements
/// of the edge's own surface: separate polygons that meet (the Cornell
/// ceiling's, around the lamp) are meshed on lattices of their own, and
/// meet off midpoints before any refinement (128 such vertices there).
fn violations(polys: &[Poly], eps: f32) -> (usize, usize) {
    let (mut ratio, mut off_mid) = (0, 0);
    for (i, p) in polys.iter().enumerate() {
        for (j, q) in polys.iter().enumerate() {
            if i == j || !same_surface(p, q, eps) {
                continue;
            }
            for (a, b) in edges(p) {
                let len = (b - a).length();
                let dir = (b - a) / len;
                let along = |c: Vec3| -> Option<f32> {
                    let t = (c - a).dot(dir);
                    ((c - a - dir * t).length() < eps).then_some(t)
                };
                for (c, d) in edges(q) {
                    // On the line of a-b, overlapping it by more than eps.
                    let (Some(tc), Some(td)) = (along(c), along(d)) else {
                        continue;
                    };
                    let overlap = tc.max(td).min(len) - tc.min(td).max(0.0);
                    if overlap > eps && len > 2.0 * (td - tc).abs() + eps {
                        ratio += 1;
                    }
                }
                for &c in &q.corners {
                    if p.surface != q.surface {
                        break;
                    }
                    if let Some(t) = along(c) {
                        if t > eps && t < len - eps && (t - 0.5 * len).abs() > eps {
                            off_mid += 1;
                        }
                    }
                }
            }
        }
    }
    (ratio, off_mid)
}

/// Every recorded T-vertex `(m, a, b)`: `m` the midpoint of `a`-`b`, and
/// `a`-`b` an element's edge. Returns how many are not.
fn t_vertices_not_on_element_edges(mesh: &Mesh) -> usize {
    let pos = mesh.positions();
    let mut edge_set = std::collections::HashSet::new();
    for el in mesh.elements() {
        let ids = el.vertex_ids();
        for k in 0..ids.len() {
            let (a, b) = (ids[k], ids[(k + 1) % ids.len()]);
            edge_set.insert((a.min(b), a.max(b)));
        }
    }
    mesh.hanging_vertices()
        .iter()
        .filter(|&&(m, a, b)| {
            let mid = (pos[a as usize] + pos[b as usize]) * 0.5;
            (pos[m as usize] - mid).length() > 1e-5 || !edge_set.contains(&(a.min(b), a.max(b)))
        })
        .count()
}

fn square_scene() -> Scene {
    let mut s = Scene::new();
    let m = s.add_material(Material::diffuse("m", Rgb::splat(0.5)));
    let o = s.add_object(Object {
        name: "o".into(),
        meshing: ObjectMeshing::default(),
        source: Location::file("t"),
    });
    s.add_polygon(Polygon {
        vertices: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
        normals: None,
        uvs: None,
        light_uvs: None,
        material: m,
        object: o,
        source: Location::file("t"),
    });
    s
}

/// The checker itself: a square with four squares a quarter its side
/// beside it (two levels finer) is caught on
/// both counts; two quarter-size ones beside it (one level finer) are
/// not.
#[test]
fn the_checker_catches_an_unbalanced_tiling() {
    let sq = |x: f32, y: f32, s: f32| Poly {
        corners: vec![
            Vec3::new(x, y, 0.0),
            Vec3::new(x + s, y, 0.0),
            Vec3::new(x + s, y + s, 0.0),
            Vec3::new(x, y + s, 0.0),
        ],
        normal: Vec3::Z,
        material: 0,
        surface: 0,
    };
    // A 0.5 square at (0, 0) and, right of it, a column of four 0.125
    // squares: two levels finer along its edge.
    let mut unbalanced = vec![sq(0.0, 0.0, 0.5)];
    for k in 0..4 {
        unbalanced.push(sq(0.5, 0.125 * k as f32, 0.125));
    }
    let (ratio, off_mid) = violations(&unbalanced, 1e-5);
    assert!(ratio >= 4, "{ratio}");
    assert!(off_mid >= 2, "{off_mid}");
    let mut balanced = vec![sq(0.0, 0.0, 0.5)];
    balanced.push(sq(0.5, 0.0, 0.25));
    balanced.push(sq(0.5, 0.25, 0.25));
    assert_eq!(violations(&balanced, 1e-5), (0, 0));
}

/// A unit square of 16 elements: a corner element split, then its inner
/// child, then that one's inner child. Without the balance that leaves
/// elements three levels apart; with it every neighbour is within one
/// level and more elements are split than marked.
#[test]
fn nested_refinement_is_balanced() {
    let mut mesh = Mesh::build(
        &square_scene(),
        &MeshSettings {
            max_patch_size: Some(0.5),
            max_element_size: Some(0.25),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(mesh.elements().len(), 16);
    let mut target = Vec3::new(0.125, 0.125, 0.0);
    let mut marked = 0;
    for _ in 0..3 {
        // The element whose centre is nearest `target`.
        let e = (0..mesh.elements().len())
            .min_by(|&i, &j| {
                let d = |k: usize| (mesh.elements()[k].centre - target).length();
                d(i).total_cmp(&d(j))
            })
            .unwrap();
        let size = (mesh.elements()[e].area as f32).sqrt();
        let mut split = vec![false; mesh.elements().len()];
        split[e] = true;
        marked += 1;
        // Next: its inner child (towards the square's centre).
        target = mesh.elements()[e].centre + Vec3::new(size * 0.25, size * 0.25, 0.0);
        mesh = mesh.refine(&split).0;
        assert_eq!(violations(&polys(&mesh), 1e-5), (0, 0));
        assert_eq!(t_vertices_not_on_element_edges(&mesh), 0);
    }
    let area: f64 = mesh.elements().iter().map(|e| e.area).sum();
    assert!((area - 1.0).abs() < 1e-6);
    // Three marked splits alone would give 16 + 3 * 3 elements.
    assert!(
        mesh.elements().len() > 16 + 3 * marked,
        "{} elements",
        mesh.elements().len()
    );
    assert!(!mesh.hanging_vertices().is_empty());
}

/// The Cornell box after three adaptive passes: balanced, T-vertices only
/// at midpoints.
#[test]
fn adaptive_cornell_mesh_is_balanced() {
    let mut s = Settings::default();
    s.mesh.max_patch_size = Some(50.0);
    s.mesh.max_element_size = Some(42.0);
    s.mesh.adaptive_passes = 3;
    s.mesh.adaptive_threshold = 0.06;
    let sol = Solution::compute(&cornell_scene(), &s, &Silent).unwrap();
    assert_eq!(sol.report().hemicube().unwrap().refinement_passes, 3);
    let mesh = sol.mesh();
    assert!(mesh.hanging_vertices().len() > 100);
    // Millimetre scene: 1e-3 mm tolerance.
    assert_eq!(violations(&polys(mesh), 1e-3), (0, 0));
    assert_eq!(t_vertices_not_on_element_edges(mesh), 0);
}

/// The ray-cast preprocess's receiver refinement (issue 19) on the
/// daylight room (its point sun; the direct light only, which is what
/// refinement follows): the textured floor, refined along the sun patch's
/// and the block's shadow edges, is balanced with T-vertices only at
/// midpoints; every T-vertex's radiosity is pinned to the mean of its
/// coarse edge's ends; the floor's corner UVs follow the positions (its
/// OBJ maps u = x, v = z up to the loader's flip: an affine map, checked
/// on every corner).
#[test]
fn raycast_refined_daylight_floor_is_balanced_pinned_and_textured() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/daylight-room/scene.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("disc = true", "disc = false");
    let mut f = twopass::scene::file::parse(&text, &path).unwrap();
    f.settings.solver.method = twopass::scene::settings::Method::Raycast;
    f.settings.solver.mode = twopass::scene::settings::Mode::Direct;
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).unwrap();
    let refine = sol.report().raycast().unwrap().refine;
    assert!(
        refine.passes >= 3 && refine.added_elements > 1000,
        "{refine:?}"
    );
    let mesh = sol.mesh();
    let floor = |e: usize| mesh.element_uvs(e).is_some();
    let all = polys(mesh);
    let floor_polys: Vec<Poly> = (0..all.len())
        .filter(|&e| floor(e))
        .map(|e| Poly {
            corners: all[e].corners.clone(),
            ..all[e]
        })
        .collect();
    assert!(floor_polys.len() > 2000, "{}", floor_polys.len());
    // Metre scene: 10 micrometres.
    assert_eq!(violations(&floor_polys, 1e-5), (0, 0));
    assert_eq!(t_vertices_not_on_element_edges(mesh), 0);
    // What the display interpolates: on the textured floor the irradiance,
    // the radiosity over the vertex's mean reflectance.
    let b: Vec<f32> = (0..mesh.n_vertices())
        .map(|v| {
            let kd = mesh
                .vertex_reflectance(v)
                .map_or(1.0, |r| if r.g() > 0.0 { r.g() } else { 1.0 });
            sol.vertex_radiosity()[v].g() / kd
        })
        .collect();
    let mut pinned = 0;
    // The floor under the block is buried (unseen; its vertices take their
    // neighbours' values after the pinning): left out.
    let under_block = |v: u32| {
        let p = mesh.positions()[v as usize];
        (1.79..=2.61).contains(&p.x) && (2.29..=3.31).contains(&p.z)
    };
    for &(m, a, c) in mesh.hanging_vertices() {
        if [m, a, c].into_iter().any(under_block) {
            continue;
        }
        let mean = (b[a as usize] + b[c as usize]) * 0.5;
        let d = (b[m as usize] - mean).abs();
        assert!(
            d <= 1e-4 * mean.max(1.0),
            "{m} at {:?}: {:?} against {mean:?}",
            mesh.positions()[m as usize],
            b[m as usize]
        );
        pinned += 1;
    }
    assert!(pinned > 100, "{pinned}");
    // u = x and v = +-z (the loader's flip): with one sign for v over the
    // floor, fixed by the first corner that moves in z.
    let mut v_sign = 0.0;
    for e in (0..mesh.elements().len()).filter(|&e| floor(e)) {
        let (c, n) = mesh.element_corners(e);
        let uv = mesh.element_uvs(e).unwrap();
        for k in 1..n {
            let (d, duv) = (c[k] - c[0], uv[k] - uv[0]);
            if v_sign == 0.0 && d.z.abs() > 1e-3 {
                v_sign = (duv.y / d.z).signum();
            }
            assert!((duv.x - d.x).abs() < 1e-4, "element {e} corner {k}: u");
            assert!(
                (duv.y - v_sign * d.z).abs() < 1e-4,
                "element {e} corner {k}: v"
            );
        }
    }
}
