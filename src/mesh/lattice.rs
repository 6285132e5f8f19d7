//! Lattices: a convex planar piece divided into patches and each patch
//! into elements, the substructuring itself (Cohen et al. 1986). A quad is
//! cut on a regular bilinear lattice, a triangle on a barycentric one; the
//! element lattice refines the patch lattice, so each patch's elements are
//! contiguous and tile it, and the elements of one lattice share its
//! vertices. Corner normals and UVs are interpolated the way positions are.
//!
//! Its own file because it is the one place that decides how many patches
//! and elements a piece gets ([`planned_elements`] predicts that count
//! before anything is built, with the same divisions).

use std::collections::HashMap;

use crate::mesh::{Mesh, NO_VERTEX};
use crate::scene::texture::Vec2;
use crate::scene::MaterialId;

use super::pieces::{Corners, Piece};
use super::texture;
use super::weld::Welder;

/// Sizes actually used for one polygon.
#[derive(Debug, Clone, Copy)]
pub(super) struct Sizes {
    pub(super) patch: f32,
    pub(super) element: f32,
}

impl Mesh {
    /// Meshes quad `piece` of `surface` on a bilinear lattice: patches of
    /// at most `s.patch`, each of elements of at most `s.element`.
    pub(super) fn mesh_quad(
        &mut self,
        piece: Corners<4>,
        surface: u32,
        s: Sizes,
        material: MaterialId,
        w: &mut Welder,
    ) {
        let (q, qn) = (piece.p, piece.n);
        let lu = (q[1] - q[0]).length().max((q[2] - q[3]).length());
        let lv = (q[3] - q[0]).length().max((q[2] - q[1]).length());
        let (pu, ku) = divisions(lu, s);
        let (pv, kv) = divisions(lv, s);
        let (nu, nv) = (pu * ku, pv * kv);
        let point = |i: u32, j: u32| {
            let (a, b) = (i as f32 / nu as f32, j as f32 / nv as f32);
            let lo = q[0] * (1.0 - a) + q[1] * a;
            let hi = q[3] * (1.0 - a) + q[2] * a;
            lo * (1.0 - b) + hi * b
        };
        let normal_at = |i: u32, j: u32| {
            let (a, b) = (i as f32 / nu as f32, j as f32 / nv as f32);
            let lo = qn[0] * (1.0 - a) + qn[1] * a;
            let hi = qn[3] * (1.0 - a) + qn[2] * a;
            (lo * (1.0 - b) + hi * b).normalize_or(qn[0])
        };
        let mut ids = vec![0u32; ((nu + 1) * (nv + 1)) as usize];
        for j in 0..=nv {
            for i in 0..=nu {
                ids[(j * (nu + 1) + i) as usize] =
                    self.vertex(w, point(i, j), normal_at(i, j), material);
            }
        }
        let id = |i: u32, j: u32| ids[(j * (nu + 1) + i) as usize];
        let uvs = |c: [(u32, u32); 4]| {
            piece.uv.map(|uv| {
                c.map(|(i, j)| texture::quad_uv(&uv, i as f32 / nu as f32, j as f32 / nv as f32))
            })
        };
        for pj in 0..pv {
            for pi in 0..pu {
                let (i0, j0) = (pi * ku, pj * kv);
                let corners = [
                    point(i0, j0),
                    point(i0 + ku, j0),
                    point(i0 + ku, j0 + kv),
                    point(i0, j0 + kv),
                ];
                let patch = self.push_patch(&corners, surface);
                for j in j0..j0 + kv {
                    for i in i0..i0 + ku {
                        let c = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
                        self.push_element(c.map(|(i, j)| id(i, j)), patch, uvs(c));
                    }
                }
            }
        }
    }

    /// Meshes triangle `piece` of `surface` on a barycentric lattice: the
    /// coarse "up" and "down" triangles are patches, the fine ones elements.
    pub(super) fn mesh_triangle(
        &mut self,
        piece: Corners<3>,
        surface: u32,
        s: Sizes,
        material: MaterialId,
        w: &mut Welder,
    ) {
        let (t, tn) = (piece.p, piece.n);
        let l = (t[1] - t[0])
            .length()
            .max((t[2] - t[1]).length())
            .max((t[0] - t[2]).length());
        let (np, ke) = divisions(l, s);
        let n = np * ke;
        let point = |i: u32, j: u32| {
            let (a, b) = (i as f32 / n as f32, j as f32 / n as f32);
            t[0] * (1.0 - a - b).max(0.0) + t[1] * a + t[2] * b
        };
        let normal_at = |i: u32, j: u32| {
            let (a, b) = (i as f32 / n as f32, j as f32 / n as f32);
            (tn[0] * (1.0 - a - b).max(0.0) + tn[1] * a + tn[2] * b).normalize_or(tn[0])
        };
        let mut ids: HashMap<(u32, u32), u32> = HashMap::new();
        for j in 0..=n {
            for i in 0..=n - j {
                let v = self.vertex(w, point(i, j), normal_at(i, j), material);
                ids.insert((i, j), v);
            }
        }
        let id = |i: u32, j: u32| ids[&(i, j)];
        // Lattice corners of the "up" and "down" triangles at (i, j).
        let up = |i: u32, j: u32| [(i, j), (i + 1, j), (i, j + 1)];
        let down = |i: u32, j: u32| [(i + 1, j), (i + 1, j + 1), (i, j + 1)];
        let ids_of = |c: [(u32, u32); 3]| {
            let [a, b, d] = c.map(|(i, j)| id(i, j));
            [a, b, d, NO_VERTEX]
        };
        let uvs = |c: [(u32, u32); 3]| -> Option<[Vec2; 4]> {
            let uv = piece.uv?;
            let at = |(i, j): (u32, u32)| {
                texture::triangle_uv(&uv, i as f32 / n as f32, j as f32 / n as f32)
            };
            Some([at(c[0]), at(c[1]), at(c[2]), Vec2::ZERO])
        };
        let element = |m: &mut Mesh, c: [(u32, u32); 3], patch: u32| {
            m.push_element(ids_of(c), patch, uvs(c));
        };
        for cj in 0..np {
            for ci in 0..np - cj {
                let (i0, j0) = (ci * ke, cj * ke);
                // The coarse "up" triangle (ci, cj).
                let corners = [point(i0, j0), point(i0 + ke, j0), point(i0, j0 + ke)];
                let patch = self.push_patch(&corners, surface);
                for b in 0..ke {
                    for a in 0..ke - b {
                        element(self, up(i0 + a, j0 + b), patch);
                        if a + b + 1 < ke {
                            element(self, down(i0 + a, j0 + b), patch);
                        }
                    }
                }
                // The coarse "down" triangle (ci, cj), where it exists.
                if ci + cj + 1 < np {
                    let corners = [
                        point(i0 + ke, j0),
                        point(i0 + ke, j0 + ke),
                        point(i0, j0 + ke),
                    ];
                    let patch = self.push_patch(&corners, surface);
                    for b in 0..ke {
                        for a in 0..ke {
                            if a + b + 1 >= ke {
                                element(self, down(i0 + a, j0 + b), patch);
                            }
                            if a + b >= ke {
                                element(self, up(i0 + a, j0 + b), patch);
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Patches along a length, and elements per patch along it.
fn divisions(length: f32, s: Sizes) -> (u32, u32) {
    let np = (length / s.patch).ceil().max(1.0) as u32;
    let ke = (length / np as f32 / s.element).ceil().max(1.0) as u32;
    (np, ke)
}

pub(super) fn planned_elements(p: &Piece, s: Sizes) -> f64 {
    match p {
        Piece::Quad(Corners { p: q, .. }) => {
            let lu = (q[1] - q[0]).length().max((q[2] - q[3]).length());
            let lv = (q[3] - q[0]).length().max((q[2] - q[1]).length());
            let ((a, b), (c, d)) = (divisions_f(lu, s), divisions_f(lv, s));
            a * b * c * d
        }
        Piece::Tri(Corners { p: t, .. }) => {
            let l = (t[1] - t[0])
                .length()
                .max((t[2] - t[1]).length())
                .max((t[0] - t[2]).length());
            let (a, b) = divisions_f(l, s);
            (a * b) * (a * b)
        }
    }
}

/// As [`divisions`], in f64 so that absurd sizes do not overflow.
fn divisions_f(length: f32, s: Sizes) -> (f64, f64) {
    let np = (length as f64 / s.patch as f64).ceil().max(1.0);
    let ke = (length as f64 / np / s.element as f64).ceil().max(1.0);
    (np, ke)
}
