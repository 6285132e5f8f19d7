//! Textured elements: each element of a surface whose material has a
//! `kd_map` (and whose polygon has UVs) keeps the UVs of its corners,
//! interpolated over the lattice the way positions are, and its mean
//! reflectance
//!
//!   rho_e = kd x (1 / A_e) integral over e of texel(uv) dA,
//!
//! the reflectance the radiosity system uses for it (a quad is taken as two
//! triangles, each weighted by its area). The display shows the texture at
//! full resolution, as light-map bakers do: the irradiance times the
//! texel's reflectance,
//!
//!   B(x) = E + H_interp(x) x kd texel(uv(x)),   H_v = (B_v - E) / rho_v
//!
//! (per band), with H interpolated from the vertices as B is and rho_v the
//! area-weighted mean reflectance of the textured elements about vertex v
//! (what the vertex radiosity B_v averages over). Dividing each vertex by
//! its own mean, rather than the element's (B_interp / rho_e), keeps the
//! image continuous across element edges where the means differ (every
//! edge of a checker finer than the mesh) and exact where the irradiance is
//! uniform.
//!
//! Untextured elements keep `kd` exactly (no UVs are stored for them), so an
//! untextured scene is solved and displayed bit for bit as before.

use rayon::prelude::*;

use crate::base::color::Rgb;
use crate::mesh::{Mesh, NO_TWIN};
use crate::scene::material::Material;
use crate::scene::texture::Vec2;

impl Mesh {
    /// The UVs of element `e`'s corners (unused fourth for a triangle), if
    /// it is textured.
    pub fn element_uvs(&self, e: usize) -> Option<&[Vec2; 4]> {
        self.element_uvs.get(e).and_then(|u| u.as_ref())
    }

    /// Whether any element is textured.
    pub fn is_textured(&self) -> bool {
        self.element_uvs.iter().any(|u| u.is_some())
    }

    /// The diffuse reflectance of element `e` in the radiosity system: its
    /// material's `kd`, times the mean of its texture over the element's UV
    /// footprint where it is textured.
    pub fn reflectance(&self, e: usize) -> Rgb {
        match self.element_uvs(e) {
            Some(_) => self.element_reflectance[e],
            None => self.material_of(e).kd,
        }
    }

    /// The UV at the point of element `e` whose Gouraud corner weights are
    /// `w` (bilinear on quads, barycentric on triangles), if textured.
    pub fn uv_at(&self, e: usize, w: &[f32; 4]) -> Option<Vec2> {
        let uv = self.element_uvs(e)?;
        let n = self.elements[e].n_vertices();
        Some((0..n).map(|k| uv[k] * w[k]).sum())
    }

    /// The mean reflectance of the textured elements about vertex `v`
    /// (area-weighted), if any is textured.
    pub fn vertex_reflectance(&self, v: usize) -> Option<Rgb> {
        self.vertex_reflectance.get(v).copied()
    }

    /// The displayed diffuse radiosity of textured element `e` at the point
    /// whose corner weights are `w`, from the vertex radiosities `b`: the
    /// interpolated irradiance times the texel's reflectance there,
    /// E + sum_k w_k (B_k - E) / rho_k x kd texel(uv) per band (a vertex of
    /// mean reflectance 0 counts 0). `None` on an untextured element.
    pub fn textured_radiosity(&self, e: usize, b: &[Rgb], w: &[f32; 4]) -> Option<Rgb> {
        let (corner_uv, material, emitted) = self.textured_element(e)?;
        let el = &self.elements[e];
        let mut uv = Vec2::ZERO;
        let mut h = Rgb::BLACK;
        for (k, &v) in el.vertex_ids().iter().enumerate() {
            uv += corner_uv[k] * w[k];
            let v = v as usize;
            h += (b[v] - emitted) * self.vertex_inv_reflectance[v] * w[k];
        }
        Some(emitted + h * material.kd_at(uv))
    }

    /// [`textured_radiosity`](Self::textured_radiosity) as a linear map of
    /// the vertex values: `offset + sum_k c_k b[v_k]` with `c_k = w_k
    /// kd(uv) / rho_k` and `offset = E (1 - sum_k c_k)` (`E` the emitted
    /// radiosity), for callers that interpolate many vertex arrays at one
    /// point (daylight coefficients). `None` on an untextured element.
    pub fn textured_weights(&self, e: usize, w: &[f32; 4]) -> Option<(Rgb, [Rgb; 4])> {
        let (corner_uv, material, emitted) = self.textured_element(e)?;
        let el = &self.elements[e];
        let mut uv = Vec2::ZERO;
        for (k, _) in el.vertex_ids().iter().enumerate() {
            uv += corner_uv[k] * w[k];
        }
        let kd = material.kd_at(uv);
        let mut c = [Rgb::BLACK; 4];
        let mut sum = Rgb::BLACK;
        for (k, &v) in el.vertex_ids().iter().enumerate() {
            c[k] = self.vertex_inv_reflectance[v as usize] * kd * w[k];
            sum += c[k];
        }
        Some((emitted * (Rgb::WHITE - sum), c))
    }

    /// What the textured display of element `e` reads: its corner UVs, its
    /// material, and the radiosity it emits (none on a back face); `None`
    /// on an untextured element.
    fn textured_element(&self, e: usize) -> Option<(&[Vec2; 4], &Material, Rgb)> {
        let corner_uv = self.element_uvs.get(e)?.as_ref()?;
        let surface = self.surface_of(e);
        let material = &self.materials[surface.material.0 as usize];
        let emitted = if surface.is_back {
            Rgb::BLACK
        } else {
            material.emitted_radiosity()
        };
        Some((corner_uv, material, emitted))
    }

    /// The mean reflectance of textured element `e` over its UV footprint.
    fn mean_reflectance(&self, e: usize, uv: &[Vec2; 4]) -> Rgb {
        let m = self.material_of(e);
        let Some(map) = &m.kd_map else {
            return m.kd;
        };
        let (c, n) = self.element_corners(e);
        let mut sum = Rgb::BLACK;
        let mut area = 0.0;
        for k in 1..n - 1 {
            let a = (c[k] - c[0]).cross(c[k + 1] - c[0]).length();
            sum += map.mean_over_triangle([uv[0], uv[k], uv[k + 1]]) * a;
            area += a;
        }
        let mean = if area > 0.0 {
            sum * (1.0 / area)
        } else {
            map.mean_over_triangle([uv[0], uv[1], uv[2]])
        };
        m.kd * mean
    }

    /// Fills the mean reflectance of the textured elements marked in
    /// `fresh` (all when `None`), in parallel; a back face takes its
    /// front twin's (same footprint).
    pub(super) fn update_reflectances(&mut self, fresh: Option<&[bool]>) {
        if self.element_uvs.is_empty() {
            self.element_reflectance.clear();
            self.vertex_reflectance.clear();
            self.vertex_inv_reflectance.clear();
            return;
        }
        let n = self.elements.len();
        self.element_uvs.resize(n, None);
        self.element_reflectance.resize(n, Rgb::BLACK);
        let is_back = |m: &Mesh, e: usize| m.surface_of(e).is_back && m.elements[e].twin != NO_TWIN;
        let todo = |e: usize| fresh.is_none_or(|f| f[e]);
        let values: Vec<(usize, Rgb)> = (0..n)
            .into_par_iter()
            .filter(|&e| todo(e) && !is_back(self, e))
            .filter_map(|e| Some((e, self.mean_reflectance(e, self.element_uvs(e)?))))
            .collect();
        for (e, v) in values {
            self.element_reflectance[e] = v;
        }
        for e in 0..n {
            if todo(e) && is_back(self, e) && self.element_uvs(e).is_some() {
                self.element_reflectance[e] =
                    self.element_reflectance[self.elements[e].twin as usize];
            }
        }
        // Vertex means over the textured elements about each vertex.
        let mut sum = vec![([0f64; 3], 0f64); self.positions.len()];
        for e in 0..n {
            if self.element_uvs(e).is_none() {
                continue;
            }
            let (rho, a) = (self.element_reflectance[e], self.elements[e].area);
            for &v in self.elements[e].vertex_ids() {
                let s = &mut sum[v as usize];
                for c in 0..3 {
                    s.0[c] += rho.0[c] as f64 * a;
                }
                s.1 += a;
            }
        }
        self.vertex_reflectance = sum
            .into_iter()
            .map(|(s, a)| {
                let m = |c: usize| if a > 0.0 { (s[c] / a) as f32 } else { 0.0 };
                Rgb::new(m(0), m(1), m(2))
            })
            .collect();
        self.vertex_inv_reflectance = self
            .vertex_reflectance
            .iter()
            .map(|r| r.map(|v| if v > 0.0 { 1.0 / v } else { 0.0 }))
            .collect();
    }
}

/// The UV at lattice point `(a, b)` of a quad (bilinear).
pub(super) fn quad_uv(uv: &[Vec2; 4], a: f32, b: f32) -> Vec2 {
    let lo = uv[0] * (1.0 - a) + uv[1] * a;
    let hi = uv[3] * (1.0 - a) + uv[2] * a;
    lo * (1.0 - b) + hi * b
}

/// The UV at lattice point `(a, b)` of a triangle (barycentric).
pub(super) fn triangle_uv(uv: &[Vec2; 3], a: f32, b: f32) -> Vec2 {
    uv[0] * (1.0 - a - b).max(0.0) + uv[1] * a + uv[2] * b
}

/// The UV of point `p` of the convex planar polygon `vs` whose corners have
/// the UVs `uv`: barycentric in the triangle of the fan from corner 0 that
/// holds it (exact for an affine mapping, which a planar polygon's UVs
/// are when they come from a projection).
pub(super) fn uv_of_point(
    vs: &[crate::base::math::Vec3],
    uv: &[Vec2],
    p: crate::base::math::Vec3,
    normal: crate::base::math::Vec3,
) -> Vec2 {
    let mut best = (f32::NEG_INFINITY, uv[0]);
    for k in 1..vs.len() - 1 {
        let (a, b, c) = (vs[0], vs[k], vs[k + 1]);
        let area = (b - a).cross(c - a).dot(normal);
        if area <= 0.0 {
            continue;
        }
        let wb = (p - a).cross(c - a).dot(normal) / area;
        let wc = (b - a).cross(p - a).dot(normal) / area;
        let wa = 1.0 - wb - wc;
        // The triangle that holds p has all weights >= 0.
        let inside = wa.min(wb).min(wc);
        if inside > best.0 {
            best = (inside, uv[0] * wa + uv[k] * wb + uv[k + 1] * wc);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::base::error::Location;
    use crate::base::math::Vec3;
    use crate::scene::material::Material;
    use crate::scene::settings::MeshSettings;
    use crate::scene::texture::{Texture, TextureMap, Wrap};
    use crate::scene::{Object, ObjectMeshing, Polygon, Scene};

    /// Polygons in z = 0 with UVs u = x / 2, v = 1 - y (an affine map), on a
    /// two-sided textured material.
    fn scene(polys: &[Vec<Vec3>]) -> Scene {
        let mut s = Scene::new();
        let mut m = Material::diffuse("t", Rgb::splat(0.8));
        m.two_sided = true;
        let t = Texture::from_texels("c", 2, 1, vec![[0; 3], [255; 3]], true);
        m.kd_map = Some(TextureMap {
            texture: Arc::new(t),
            wrap: [Wrap::Clamp; 2],
        });
        let mid = s.add_material(m);
        let oid = s.add_object(Object {
            name: "o".into(),
            meshing: ObjectMeshing::default(),
            source: Location::file("t"),
        });
        for p in polys {
            s.add_polygon(Polygon {
                vertices: p.clone(),
                normals: None,
                uvs: Some(p.iter().map(|v| Vec2::new(v.x / 2.0, 1.0 - v.y)).collect()),
                light_uvs: None,
                material: mid,
                object: oid,
                source: Location::file("t"),
            });
        }
        s
    }

    #[test]
    fn corner_uvs_follow_positions_on_lattices_fans_and_twins() {
        let v = |x: f32, y: f32| Vec3::new(x, y, 0.0);
        let quad = vec![v(0.0, 0.0), v(2.0, 0.0), v(2.0, 1.0), v(0.0, 1.0)];
        let tri = vec![v(3.0, 0.0), v(4.0, 0.0), v(3.0, 1.0)];
        let pentagon = vec![
            v(5.0, 0.0),
            v(6.0, 0.0),
            v(6.5, 0.6),
            v(5.5, 1.2),
            v(4.8, 0.6),
        ];
        let s = scene(&[quad, tri, pentagon]);
        let settings = MeshSettings {
            max_patch_size: Some(0.5),
            max_element_size: Some(0.2),
            ..Default::default()
        };
        let mesh = Mesh::build(&s, &settings).unwrap();
        assert!(mesh.is_textured());
        for e in 0..mesh.elements().len() {
            let uv = mesh.element_uvs(e).expect("every element is textured");
            let (c, n) = mesh.element_corners(e);
            for k in 0..n {
                let want = Vec2::new(c[k].x / 2.0, 1.0 - c[k].y);
                assert!(
                    (uv[k] - want).length() < 1e-5,
                    "element {e} corner {k}: {} vs {want}",
                    uv[k]
                );
            }
            // The twin (back face) sees the same texel at the same place.
            let t = mesh.elements()[e].twin as usize;
            assert_eq!(mesh.reflectance(t), mesh.reflectance(e));
            // uv_at with a corner's weights is that corner's UV.
            let mut w = [0.0; 4];
            w[1] = 1.0;
            assert_eq!(mesh.uv_at(e, &w), Some(uv[1]));
        }
    }

    #[test]
    fn an_element_reflectance_is_kd_times_the_texture_mean() {
        // The left half of the 2 x 1 texture is black, the right white;
        // clamped, so u < 0.25 is 0, u > 0.75 is 1, a ramp between.
        let v = |x: f32, y: f32| Vec3::new(x, y, 0.0);
        let s = scene(&[vec![v(0.0, 0.0), v(2.0, 0.0), v(2.0, 1.0), v(0.0, 1.0)]]);
        let settings = MeshSettings {
            max_patch_size: Some(0.5),
            max_element_size: Some(0.5),
            ..Default::default()
        };
        let mesh = Mesh::build(&s, &settings).unwrap();
        for e in 0..mesh.elements().len() {
            let x = mesh.elements()[e].centre.x;
            let rho = mesh.reflectance(e).0[0];
            // Element u from x/2 - 0.125 to x/2 + 0.125; the ramp's mean.
            let (a, b) = (x / 2.0 - 0.125, x / 2.0 + 0.125);
            let ramp = |u: f32| ((u - 0.25) / 0.5).clamp(0.0, 1.0);
            let n = 1000;
            let mean: f32 = (0..n)
                .map(|i| ramp(a + (b - a) * (i as f32 + 0.5) / n as f32))
                .sum::<f32>()
                / n as f32;
            assert!(
                (rho - 0.8 * mean).abs() < 0.01,
                "x = {x}: {rho} vs {}",
                0.8 * mean
            );
        }
        // Display under a uniform irradiance H = 2: the vertex radiosities
        // are the area averages of rho_e H, rho_v H, and the image shows
        // kd texel H exactly.
        let b: Vec<Rgb> = (0..mesh.n_vertices())
            .map(|v| mesh.vertex_reflectance(v).unwrap() * 2.0)
            .collect();
        for e in 0..mesh.elements().len() {
            for w in [[0.25; 4], [0.1, 0.2, 0.3, 0.4], [0.0, 1.0, 0.0, 0.0]] {
                let uv = mesh.uv_at(e, &w).unwrap();
                let shown = mesh.textured_radiosity(e, &b, &w).unwrap().0[0];
                let want = mesh.material_of(e).kd_at(uv).0[0] * 2.0;
                assert!((shown - want).abs() < 1e-5, "{shown} vs {want}");
            }
        }
    }
}
