//! Light-map UVs the input already has (glTF `TEXCOORD_1`, the second UV
//! set that Blender and the engines make for baked lighting).
//!
//! Each surface keeps its polygon's light-map UVs as an affine map of its
//! plane,
//!
//!   uv(p) = uv0 + [(p - o) . du, (p - o) . dv],
//!
//! fitted to its corners by least squares (exact on a triangle, which is
//! what every glTF polygon is). Every element of the surface, however it
//! is subdivided or refined, lies in that plane, so the map carries the
//! second UV set through subdivision without a per-corner copy: a point's
//! light-map UV is the input's barycentric interpolation at that point.
//!
//! What the input gets wrong is counted here with the first polygon's
//! place (file, mesh, primitive, triangle), for the bake to refuse or warn
//! about (`output::lightmap::atlas`): corners outside [0, 1], and surfaces
//! with no light-map UVs beside ones that have them.

use serde::{Deserialize, Serialize};

use crate::base::math::Vec3;
use crate::scene::texture::Vec2;
use crate::scene::Scene;

use super::{Mesh, Surface};

/// Light-map UVs of one surface as an affine map of its plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LightUv {
    pub origin: Vec3,
    pub du: Vec3,
    pub dv: Vec3,
    pub uv0: Vec2,
}

impl LightUv {
    /// The light-map UV of point `p` of the surface.
    pub fn at(&self, p: Vec3) -> Vec2 {
        let d = p - self.origin;
        self.uv0 + Vec2::new(d.dot(self.du), d.dot(self.dv))
    }

    /// The map of a planar polygon with corner UVs `uvs`: the affine map
    /// of its plane (normal `normal`) nearest them in least squares, exact
    /// on a triangle; `None` if the corners span no area.
    pub fn fit(vertices: &[Vec3], uvs: &[Vec2], normal: Vec3) -> Option<LightUv> {
        let (o, t0) = (*vertices.first()?, *uvs.first()?);
        let t = normal.any_orthonormal_vector();
        let b = normal.cross(t);
        // y = M x over the corners relative to the first: M = (sum y x^T)
        // (sum x x^T)^-1, in f64.
        let (mut xx, mut yx) = ([[0f64; 2]; 2], [[0f64; 2]; 2]);
        for (p, uv) in vertices.iter().zip(uvs).skip(1) {
            let d = *p - o;
            let x = [d.dot(t) as f64, d.dot(b) as f64];
            let y = [(uv.x - t0.x) as f64, (uv.y - t0.y) as f64];
            for i in 0..2 {
                for j in 0..2 {
                    xx[i][j] += x[i] * x[j];
                    yx[i][j] += y[i] * x[j];
                }
            }
        }
        let det = xx[0][0] * xx[1][1] - xx[0][1] * xx[1][0];
        let scale = xx[0][0] + xx[1][1];
        if det.is_nan() || det <= 1e-12 * scale * scale {
            return None;
        }
        let inv = [
            [xx[1][1] / det, -xx[0][1] / det],
            [-xx[1][0] / det, xx[0][0] / det],
        ];
        let m = |i: usize, j: usize| (yx[i][0] * inv[0][j] + yx[i][1] * inv[1][j]) as f32;
        Some(LightUv {
            origin: o,
            du: t * m(0, 0) + b * m(0, 1),
            dv: t * m(1, 0) + b * m(1, 1),
            uv0: t0,
        })
    }
}

/// What the input's light-map UVs are: how many surfaces have them, and
/// what is wrong with them (each a count and the first polygon's place).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LightUvInput {
    pub n_surfaces: u32,
    /// Polygons with a corner outside [0, 1] (by more than 1e-4).
    pub outside: Option<(u32, String)>,
    /// Polygons without light-map UVs beside ones with them.
    pub missing: Option<(u32, String)>,
}

/// Each surface's light-map UVs from its polygon, and what is wrong with
/// them; empty and `None` when no polygon has any.
pub(super) fn maps(scene: &Scene, surfaces: &[Surface]) -> (Vec<Option<LightUv>>, LightUvInput) {
    let polygons = scene.polygons();
    if polygons.iter().all(|p| p.light_uvs.is_none()) {
        return (Vec::new(), LightUvInput::default());
    }
    let mut input = LightUvInput::default();
    let note = |slot: &mut Option<(u32, String)>, at: &crate::base::error::Location| match slot {
        Some((n, _)) => *n += 1,
        None => *slot = Some((1, at.to_string())),
    };
    for p in polygons {
        match &p.light_uvs {
            Some(uvs) => {
                let out = |v: f32| !(-1e-4..=1.0 + 1e-4).contains(&v);
                if uvs.iter().any(|uv| out(uv.x) || out(uv.y)) {
                    note(&mut input.outside, &p.source);
                }
            }
            None => note(&mut input.missing, &p.source),
        }
    }
    let maps: Vec<Option<LightUv>> = surfaces
        .iter()
        .map(|s| {
            let p = &polygons[s.polygon];
            LightUv::fit(&p.vertices, p.light_uvs.as_ref()?, s.normal)
        })
        .collect();
    input.n_surfaces = maps.iter().filter(|m| m.is_some()).count() as u32;
    (maps, input)
}

impl Mesh {
    /// Surface `s`'s light-map UVs from the input, if it has them.
    pub fn light_uv(&self, s: u32) -> Option<&LightUv> {
        self.light_uvs.get(s as usize).and_then(|m| m.as_ref())
    }

    /// What the input's light-map UVs are ([`LightUvInput`]).
    pub fn light_uv_input(&self) -> &LightUvInput {
        &self.light_uv_input
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a triangle the fitted map gives each corner its UV, and a point
    /// its barycentric interpolation.
    #[test]
    fn a_triangle_map_is_its_barycentric_interpolation() {
        let v = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 1.0),
            Vec3::new(0.5, 3.0, 0.0),
        ];
        let uv = [
            Vec2::new(0.1, 0.2),
            Vec2::new(0.7, 0.25),
            Vec2::new(0.3, 0.9),
        ];
        let n = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
        let m = LightUv::fit(&v, &uv, n).expect("a triangle");
        for k in 0..3 {
            assert!((m.at(v[k]) - uv[k]).abs().max_element() < 1e-6);
        }
        let w = [0.2, 0.5, 0.3];
        let p = v[0] * w[0] + v[1] * w[1] + v[2] * w[2];
        let want = uv[0] * w[0] + uv[1] * w[1] + uv[2] * w[2];
        assert!((m.at(p) - want).abs().max_element() < 1e-6);
    }
}
