//! Splitting an input polygon into convex planar pieces, the shapes the
//! lattices of [`super::lattice`] can divide: a triangle stays itself, a
//! flat convex quad stays a quad, a larger flat convex polygon becomes a fan
//! from its centroid and anything else is triangulated. Each corner carries
//! its shading normal (turned to the front side) and, on a textured
//! material, its UV.
//!
//! Its own file because it is pure polygon geometry, decided once per
//! polygon before any patch exists; the lattices only see its pieces.

use crate::base::math::{self, Vec3};
use crate::scene::material::Material;
use crate::scene::texture::Vec2;
use crate::scene::Polygon;

use super::texture;

/// The corners of a convex planar piece of a polygon: positions, shading
/// normals and, on a textured surface, UVs.
#[derive(Clone, Copy)]
pub(super) struct Corners<const N: usize> {
    pub(super) p: [Vec3; N],
    pub(super) n: [Vec3; N],
    pub(super) uv: Option<[Vec2; N]>,
}

/// A convex planar piece of a polygon.
pub(super) enum Piece {
    Quad(Corners<4>),
    Tri(Corners<3>),
}

/// The convex planar pieces of `poly` (plane normal `normal`), their
/// corners with shading normals and, where `material` is textured, UVs.
pub(super) fn polygon_pieces(poly: &Polygon, material: &Material, normal: Vec3) -> Vec<Piece> {
    // Shading normals: the file's, turned to the front side, else the plane's.
    let corner_normals: Vec<Vec3> = match &poly.normals {
        Some(ns) => ns
            .iter()
            .map(|n| {
                let n = n.normalize_or(normal);
                if n.dot(normal) < 0.0 {
                    -n
                } else {
                    n
                }
            })
            .collect(),
        None => vec![normal; poly.vertices.len()],
    };
    // UVs only where they are used: a textured material.
    let uvs = poly
        .uvs
        .as_ref()
        .filter(|uv| material.kd_map.is_some() && uv.len() == poly.vertices.len());
    split_into_pieces(&poly.vertices, &corner_normals, uvs, normal)
}

/// Splits a polygon into convex planar quads and triangles, each corner
/// with its shading normal and (when `uvs` is given) its UV.
fn split_into_pieces(
    vs: &[Vec3],
    ns: &[Vec3],
    uvs: Option<&Vec<Vec2>>,
    normal: Vec3,
) -> Vec<Piece> {
    let tri = |a: usize, b: usize, c: usize| {
        Piece::Tri(Corners {
            p: [vs[a], vs[b], vs[c]],
            n: [ns[a], ns[b], ns[c]],
            uv: uvs.map(|uv| [uv[a], uv[b], uv[c]]),
        })
    };
    if vs.len() == 3 {
        return vec![tri(0, 1, 2)];
    }
    let flat_convex = math::is_convex(vs, normal) && math::non_planarity(vs, normal) < 1e-5;
    if vs.len() == 4 && flat_convex {
        return vec![Piece::Quad(Corners {
            p: [vs[0], vs[1], vs[2], vs[3]],
            n: [ns[0], ns[1], ns[2], ns[3]],
            uv: uvs.map(|uv| [uv[0], uv[1], uv[2], uv[3]]),
        })];
    }
    if vs.len() > 4 && flat_convex {
        // A fan from the centroid keeps the triangles well shaped (a
        // polygonal disk becomes pie slices, not slivers).
        let c = math::polygon_centroid(vs);
        let nc = ns.iter().copied().sum::<Vec3>().normalize_or(normal);
        let uc = uvs.map(|uv| texture::uv_of_point(vs, uv, c, normal));
        let m = vs.len();
        return (0..m)
            .map(|k| {
                let j = (k + 1) % m;
                Piece::Tri(Corners {
                    p: [c, vs[k], vs[j]],
                    n: [nc, ns[k], ns[j]],
                    uv: uvs.zip(uc).map(|(uv, uc)| [uc, uv[k], uv[j]]),
                })
            })
            .collect();
    }
    math::triangulate(vs, normal)
        .into_iter()
        .filter(|&[a, b, c]| math::polygon_area(&[vs[a], vs[b], vs[c]]) > 0.0)
        .map(|[a, b, c]| tri(a, b, c))
        .collect()
}
