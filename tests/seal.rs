//! Exported meshes are watertight at T-vertices (`output::export::seal`):
//! a closed room with a block standing in it, refined adaptively so that
//! elements meet finer neighbours, exports with every edge (by exact
//! position) shared by exactly two triangles on each closed object; the
//! unsealed export of the same solution is not (so the check can fail); and
//! sealing changes no shown value: each sealed vertex carries the unsealed
//! mesh's interpolation at its place (or, at a split element's centre, its
//! corners' mean).

mod export_read;

use std::collections::HashMap;
use std::f32::consts::PI;
use std::sync::OnceLock;

use export_read::{read_glb, Node};
use twopass::base::progress::Silent;
use twopass::output::export::{self, ExportOptions};
use twopass::{Settings, Solution};

/// A closed 4 x 3 x 4 room (faces in), a 1 x 1 x 1 block on its floor
/// (faces out) and a small lamp under the ceiling, two adaptive passes.
fn refined() -> &'static Solution {
    static S: OnceLock<Solution> = OnceLock::new();
    S.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("scene.toml");
        std::fs::write(
            &path,
            "[mesh]\nmax_patch_size = 1.0\nmax_element_size = 0.5\nadaptive_passes = 2\n\
             adaptive_threshold = 0.05\n\
             [materials.white]\nkd = 0.7\n\
             [materials.lamp]\nkd = 0\nemission = 20\n\
             [[objects]]\nname = \"room\"\nbox = { min = [0, 0, 0], max = [4, 3, 4], inward = true }\nmaterial = \"white\"\n\
             [[objects]]\nname = \"block\"\nbox = { min = [1.5, 0, 1.5], max = [2.5, 1, 2.5] }\nmaterial = \"white\"\n\
             [[objects]]\nname = \"lamp\"\nquad = { corner = [1.8, 2.99, 1.8], u = [0.4, 0, 0], v = [0, 0, 0.4] }\nmaterial = \"lamp\"\n",
        )
        .unwrap();
        let f = twopass::scene::file::load(&path).unwrap();
        let settings: Settings = f.settings;
        Solution::compute(&f.scene, &settings, &Silent).unwrap()
    })
}

fn nodes(seal: bool) -> Vec<Node> {
    let opts = ExportOptions {
        seal,
        ..Default::default()
    };
    read_glb(&export::glb(refined(), &opts).unwrap()).2
}

/// Each undirected edge of `node`'s triangles, by the exact bits of its
/// ends' positions, with the number of triangles using it.
fn edge_uses(node: &Node) -> HashMap<([u32; 3], [u32; 3]), usize> {
    let mut uses = HashMap::new();
    for p in &node.prims {
        for t in &p.triangles {
            for k in 0..3 {
                let a = p.positions[t[k] as usize].map(f32::to_bits);
                let b = p.positions[t[(k + 1) % 3] as usize].map(f32::to_bits);
                *uses.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
    }
    uses
}

fn badly_shared(node: &Node) -> usize {
    edge_uses(node).values().filter(|&&n| n != 2).count()
}

#[test]
fn closed_objects_export_watertight_at_t_vertices() {
    let s = refined();
    assert!(
        s.mesh().hanging_vertices().len() > 10,
        "the scene should have T-vertices ({} found)",
        s.mesh().hanging_vertices().len()
    );
    let (sealed, unsealed) = (nodes(true), nodes(false));
    let open = unsealed.iter().find(|n| n.name == "room").unwrap();
    assert!(
        badly_shared(open) > 0,
        "room: unsealed, the T-vertices should leave open edges"
    );
    for name in ["room", "block"] {
        let closed = sealed.iter().find(|n| n.name == name).unwrap();
        assert_eq!(
            badly_shared(closed),
            0,
            "{name}: every edge of a closed object is shared by exactly two triangles"
        );
    }
}

/// The barycentric coordinates of `p` in triangle `t` when `p` lies in its
/// plane and inside it (within `tol` of its size).
fn inside(t: [[f32; 3]; 3], p: [f32; 3], tol: f32) -> Option<[f32; 3]> {
    let v = |a: [f32; 3], b: [f32; 3]| glam::Vec3::from(b) - glam::Vec3::from(a);
    let (e1, e2, d) = (v(t[0], t[1]), v(t[0], t[2]), v(t[0], p));
    let n = e1.cross(e2);
    let area2 = n.length();
    if area2 <= 0.0 || (d.dot(n) / area2).abs() > tol * e1.length().max(e2.length()) {
        return None;
    }
    let nn = n.dot(n);
    let b1 = d.cross(e2).dot(n) / nn;
    let b2 = e1.cross(d).dot(n) / nn;
    let b0 = 1.0 - b1 - b2;
    let bs = [b0, b1, b2];
    bs.iter().all(|&b| b >= -tol).then_some(bs)
}

#[test]
fn sealing_keeps_every_shown_value() {
    let s = refined();
    let b = s.vertex_radiosity();
    // The elements' centres and their corners' mean radiance, per object.
    let mut centres: Vec<(u32, [f32; 3], [f32; 3])> = Vec::new();
    for (e, el) in s.mesh().elements().iter().enumerate() {
        let (c, n) = s.mesh().element_corners(e);
        let mean = c[..n].iter().copied().sum::<glam::Vec3>() / n as f32;
        let l: [f32; 3] = std::array::from_fn(|k| {
            el.vertex_ids()
                .iter()
                .map(|&v| b[v as usize].0[k] / PI)
                .sum::<f32>()
                / n as f32
        });
        centres.push((s.mesh().surface_of(e).object.0, mean.to_array(), l));
    }
    let (sealed, unsealed) = (nodes(true), nodes(false));
    let close =
        |a: [f32; 3], b: [f32; 3]| (0..3).all(|k| (a[k] - b[k]).abs() <= 1e-5 * (1.0 + b[k].abs()));
    let mut checked = 0;
    for (obj, (sn, un)) in sealed.iter().zip(&unsealed).enumerate() {
        for sp in &sn.prims {
            for (i, &p) in sp.positions.iter().enumerate() {
                let l = sp.radiance[i];
                let centre = centres
                    .iter()
                    .any(|&(o, c, m)| o == obj as u32 && close(c, p) && close(l, m));
                let interpolated = un.prims.iter().any(|up| {
                    up.triangles.iter().any(|t| {
                        let tri = t.map(|j| up.positions[j as usize]);
                        inside(tri, p, 1e-5).is_some_and(|w| {
                            let want = std::array::from_fn(|k| {
                                (0..3).map(|c| w[c] * up.radiance[t[c] as usize][k]).sum()
                            });
                            close(l, want)
                        })
                    })
                });
                assert!(
                    centre || interpolated,
                    "{}: vertex {i} at {p:?} shows {l:?}, which the unsealed mesh does not",
                    sn.name
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 100);
}
