//! Gouraud display: an element's corners in a 2-D frame of its plane, and
//! the interpolation of the vertex radiosities (bilinear on quads,
//! barycentric on triangles) and shading normals at a point of it. Its own
//! file because primary samples and frustum rays alike shade through it:
//! it is the one place the postprocess turns a solution into radiance.

use crate::base::color::Rgb;
use crate::base::math::{Frame, Vec3};
use crate::mesh::Mesh;

use super::Postprocess;

/// An element ready for interpolation: its plane, a 2-D frame in it, and its
/// corners in that frame.
#[derive(Clone, Copy)]
pub(super) struct DisplayElement {
    pub(super) normal: Vec3,
    pub(super) origin: Vec3,
    frame: Frame,
    corners: [[f32; 2]; 4],
    vertices: [u32; 4],
    quad: bool,
    pub(super) emitter: bool,
    pub(super) material: u32,
    pub(super) surface: u32,
    pub(super) twin: u32,
    /// Shown as its irradiance times a texture ([`Postprocess::diffuse_with`]).
    pub(super) textured: bool,
    /// A parallelogram quad's bilinear map is affine: (u, v) = M (q - c0),
    /// M = [e f]^-1 as `[m00, m01, m10, m11]`, precomputed (the primary
    /// samples spent two fifths of a render inverting it afresh).
    affine: Option<[f32; 4]>,
}

impl DisplayElement {
    /// Element `e` of `mesh`, framed in its plane.
    pub(super) fn new(mesh: &Mesh, e: usize) -> DisplayElement {
        let el = &mesh.elements()[e];
        let surface = mesh.surface_of(e);
        let normal = surface.normal;
        let frame = Frame::from_normal(normal);
        let origin = mesh.positions()[el.vertices[0] as usize];
        let mut corners = [[0f32; 2]; 4];
        for (k, &v) in el.vertex_ids().iter().enumerate() {
            let d = mesh.positions()[v as usize] - origin;
            corners[k] = [d.dot(frame.t), d.dot(frame.b)];
        }
        DisplayElement {
            normal,
            origin,
            frame,
            corners,
            vertices: el.vertices,
            quad: el.n_vertices() == 4,
            emitter: !surface.is_back && mesh.material_of(e).is_emitter(),
            material: surface.material.0,
            surface: mesh.patch_of(e).surface,
            twin: el.twin,
            textured: mesh.element_uvs(e).is_some(),
            affine: if el.n_vertices() == 4 {
                parallelogram_inverse(&corners)
            } else {
                None
            },
        }
    }
}

impl Postprocess<'_> {
    /// Gouraud weights of the corners of `el` at the point `p` of its plane.
    pub(super) fn weights(el: &DisplayElement, p: Vec3) -> [f32; 4] {
        let d = p - el.origin;
        let q = [d.dot(el.frame.t), d.dot(el.frame.b)];
        if let Some(m) = el.affine {
            let h = [q[0] - el.corners[0][0], q[1] - el.corners[0][1]];
            let u = (m[0] * h[0] + m[1] * h[1]).clamp(0.0, 1.0);
            let v = (m[2] * h[0] + m[3] * h[1]).clamp(0.0, 1.0);
            [(1.0 - u) * (1.0 - v), u * (1.0 - v), u * v, (1.0 - u) * v]
        } else if el.quad {
            let (u, v) = inverse_bilinear(q, &el.corners);
            [(1.0 - u) * (1.0 - v), u * (1.0 - v), u * v, (1.0 - u) * v]
        } else {
            let w = barycentric(q, &el.corners);
            [w[0], w[1], w[2], 0.0]
        }
    }

    /// Gouraud-interpolated diffuse radiance B / pi of element `e` (`el`)
    /// at the point whose corner weights ([`Postprocess::weights`]) are
    /// `w`; on a textured element, its irradiance times the texel's
    /// reflectance there ([`crate::mesh::Mesh::textured_radiosity`]).
    pub(super) fn diffuse_with(&self, e: u32, el: &DisplayElement, w: &[f32; 4]) -> Rgb {
        self.diffuse_from(self.solution.vertex_radiosity(), e, el, w)
    }

    /// [`Postprocess::diffuse_with`] without the direct light the render
    /// adds per pixel ([`Postprocess::direct_radiance`]): the solution's
    /// rest where it computes direct light per pixel, all of it otherwise.
    pub(super) fn diffuse_rest_with(&self, e: u32, el: &DisplayElement, w: &[f32; 4]) -> Rgb {
        match &self.pixel_direct {
            Some((_, rest)) => self.diffuse_from(rest, e, el, w),
            None => self.diffuse_with(e, el, w),
        }
    }

    /// [`Postprocess::diffuse_from`] as a linear map of the vertex values:
    /// the displayed radiance of element `e` (`el`) at corner weights `w`
    /// is `offset + sum_k c_k b[v_k] / pi` for any vertex values `b`
    /// (`offset` already radiance), returned as `(offset, [(v_k, c_k /
    /// pi)], corners)`.
    pub(super) fn linear_display(
        &self,
        e: u32,
        el: &DisplayElement,
        w: &[f32; 4],
    ) -> (Rgb, [(u32, Rgb); 4], usize) {
        let n = if el.quad { 4 } else { 3 };
        let inv_pi = std::f32::consts::FRAC_1_PI;
        let mut out = [(0u32, Rgb::BLACK); 4];
        if el.textured {
            if let Some((offset, c)) = self.solution.mesh().textured_weights(e as usize, w) {
                for k in 0..n {
                    out[k] = (el.vertices[k], c[k] * inv_pi);
                }
                return (offset * inv_pi, out, n);
            }
        }
        for k in 0..n {
            out[k] = (el.vertices[k], Rgb::splat(w[k] * inv_pi));
        }
        (Rgb::BLACK, out, n)
    }

    /// The Gouraud-interpolated `b / pi` (vertex values `b`) of element
    /// `e` at corner weights `w`, textured elements as their irradiance
    /// times the texel.
    fn diffuse_from(&self, b: &[Rgb], e: u32, el: &DisplayElement, w: &[f32; 4]) -> Rgb {
        if el.textured {
            if let Some(t) = self.solution.mesh().textured_radiosity(e as usize, b, w) {
                return t * std::f32::consts::FRAC_1_PI;
            }
        }
        let n = if el.quad { 4 } else { 3 };
        let mut sum = Rgb::BLACK;
        for k in 0..n {
            sum += b[el.vertices[k] as usize] * w[k];
        }
        sum * std::f32::consts::FRAC_1_PI
    }

    /// The interpolated shading normal of `el` from the corner weights `w`
    /// of a point, on its front side.
    pub(super) fn shading_normal(&self, el: &DisplayElement, w: &[f32; 4]) -> Vec3 {
        let normals = self.solution.mesh().normals();
        let n = if el.quad { 4 } else { 3 };
        let mut sum = Vec3::ZERO;
        for k in 0..n {
            sum += normals[el.vertices[k] as usize] * w[k];
        }
        let sum = if sum.dot(el.normal) < 0.0 { -sum } else { sum };
        sum.try_normalize().unwrap_or(el.normal)
    }
}

/// Barycentric weights of `p` in the triangle `c[0..3]`, clamped to it.
fn barycentric(p: [f32; 2], c: &[[f32; 2]; 4]) -> [f32; 3] {
    let cross = |a: [f32; 2], b: [f32; 2]| a[0] * b[1] - a[1] * b[0];
    let sub = |a: [f32; 2], b: [f32; 2]| [a[0] - b[0], a[1] - b[1]];
    let area = cross(sub(c[1], c[0]), sub(c[2], c[0]));
    if area == 0.0 {
        return [1.0 / 3.0; 3];
    }
    let w1 = cross(sub(p, c[0]), sub(c[2], c[0])) / area;
    let w2 = cross(sub(c[1], c[0]), sub(p, c[0])) / area;
    let w1 = w1.clamp(0.0, 1.0);
    let w2 = w2.clamp(0.0, 1.0 - w1);
    [1.0 - w1 - w2, w1, w2]
}

/// The inverse of the affine map (u, v) -> c0 + u e + v f of the quad `c`
/// when it is a parallelogram to float precision (`g = c0 - c1 + c2 - c3`
/// vanishes beside its edges), where [`inverse_bilinear`] takes its linear
/// branch; `None` otherwise or when it is degenerate.
fn parallelogram_inverse(c: &[[f32; 2]; 4]) -> Option<[f32; 4]> {
    let e = [c[1][0] - c[0][0], c[1][1] - c[0][1]];
    let f = [c[3][0] - c[0][0], c[3][1] - c[0][1]];
    let g = [
        c[0][0] - c[1][0] + c[2][0] - c[3][0],
        c[0][1] - c[1][1] + c[2][1] - c[3][1],
    ];
    let det = e[0] * f[1] - e[1] * f[0];
    let size = e[0].abs() + e[1].abs() + f[0].abs() + f[1].abs();
    if det == 0.0 || !det.is_finite() || g[0].abs() + g[1].abs() > 1e-6 * size {
        return None;
    }
    Some([f[1] / det, -f[0] / det, -e[1] / det, e[0] / det])
}

/// The bilinear coordinates `(u, v)` of `p` in the quad `c` (corners at
/// (0,0), (1,0), (1,1), (0,1)), clamped to [0, 1].
fn inverse_bilinear(p: [f32; 2], c: &[[f32; 2]; 4]) -> (f32, f32) {
    let cross = |a: [f32; 2], b: [f32; 2]| a[0] * b[1] - a[1] * b[0];
    let e = [c[1][0] - c[0][0], c[1][1] - c[0][1]];
    let f = [c[3][0] - c[0][0], c[3][1] - c[0][1]];
    let g = [
        c[0][0] - c[1][0] + c[2][0] - c[3][0],
        c[0][1] - c[1][1] + c[2][1] - c[3][1],
    ];
    let h = [p[0] - c[0][0], p[1] - c[0][1]];
    let k2 = cross(g, f);
    let k1 = cross(e, f) + cross(h, g);
    let k0 = cross(h, e);
    let scale = cross(e, f).abs().max(f32::MIN_POSITIVE);
    let v = if k2.abs() < 1e-5 * scale {
        // A parallelogram: the equation in v is linear.
        if k1 == 0.0 {
            0.0
        } else {
            -k0 / k1
        }
    } else {
        let disc = (k1 * k1 - 4.0 * k0 * k2).max(0.0).sqrt();
        let v1 = (-k1 - disc) / (2.0 * k2);
        let v2 = (-k1 + disc) / (2.0 * k2);
        if (-0.01..=1.01).contains(&v1) {
            v1
        } else {
            v2
        }
    };
    let den = [e[0] + g[0] * v, e[1] + g[1] * v];
    let u = if den[0].abs() > den[1].abs() {
        (h[0] - f[0] * v) / den[0]
    } else if den[1] != 0.0 {
        (h[1] - f[1] * v) / den[1]
    } else {
        0.0
    };
    (u.clamp(0.0, 1.0), v.clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_bilinear_inverts_the_bilinear_map() {
        let quads = [
            [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]],
            [[0.0, 0.0], [3.0, 0.0], [2.5, 2.0], [0.5, 2.0]],
            [[0.0, 0.0], [1.0, 0.2], [1.3, 1.1], [-0.2, 0.9]],
        ];
        for c in &quads {
            for i in 0..=10 {
                for j in 0..=10 {
                    let (u, v) = (i as f32 / 10.0, j as f32 / 10.0);
                    let p = [
                        c[0][0] * (1.0 - u) * (1.0 - v)
                            + c[1][0] * u * (1.0 - v)
                            + c[2][0] * u * v
                            + c[3][0] * (1.0 - u) * v,
                        c[0][1] * (1.0 - u) * (1.0 - v)
                            + c[1][1] * u * (1.0 - v)
                            + c[2][1] * u * v
                            + c[3][1] * (1.0 - u) * v,
                    ];
                    let (a, b) = inverse_bilinear(p, c);
                    assert!(
                        (a - u).abs() < 1e-4 && (b - v).abs() < 1e-4,
                        "{c:?} {u} {v} -> {a} {b}"
                    );
                }
            }
        }
    }

    /// The precomputed affine inverse of a parallelogram gives the point's
    /// known (u, v) as the general inverse does; a trapezoid has none.
    #[test]
    fn a_parallelograms_affine_inverse_gives_the_known_coordinates() {
        let par = [[1.0, 2.0], [4.0, 2.5], [4.5, 4.5], [1.5, 4.0]];
        let m = parallelogram_inverse(&par).expect("a parallelogram");
        for i in 0..=8 {
            for j in 0..=8 {
                let (u, v) = (i as f32 / 8.0, j as f32 / 8.0);
                let p = [
                    par[0][0] + u * (par[1][0] - par[0][0]) + v * (par[3][0] - par[0][0]),
                    par[0][1] + u * (par[1][1] - par[0][1]) + v * (par[3][1] - par[0][1]),
                ];
                let h = [p[0] - par[0][0], p[1] - par[0][1]];
                let (a, b) = (m[0] * h[0] + m[1] * h[1], m[2] * h[0] + m[3] * h[1]);
                assert!(
                    (a - u).abs() < 1e-5 && (b - v).abs() < 1e-5,
                    "{u} {v}: {a} {b}"
                );
                let (a2, b2) = inverse_bilinear(p, &par);
                assert!((a - a2).abs() < 1e-5 && (b - b2).abs() < 1e-5);
            }
        }
        let trapezoid = [[0.0, 0.0], [3.0, 0.0], [2.5, 2.0], [0.5, 2.0]];
        assert!(parallelogram_inverse(&trapezoid).is_none());
        let flat = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 0.0]];
        assert!(parallelogram_inverse(&flat).is_none());
    }

    /// Barycentric weights at known points of a right triangle, where they
    /// are the coordinates scaled by the legs (w1 = x / 2, w2 = y / 1), and
    /// on a skewed triangle the weights of points made from known weights
    /// (linear precision, which the interpolation needs); outside, clamped.
    #[test]
    fn barycentric_weights_are_the_known_coordinates_and_rebuild_the_point() {
        let c = [[0.0, 0.0], [2.0, 0.0], [0.0, 1.0], [0.0, 0.0]];
        for (p, want) in [
            ([0.0, 0.0], [1.0, 0.0, 0.0]),
            ([2.0, 0.0], [0.0, 1.0, 0.0]),
            ([0.0, 1.0], [0.0, 0.0, 1.0]),
            ([0.5, 0.25], [0.5, 0.25, 0.25]),
            ([1.0, 0.5], [0.0, 0.5, 0.5]),
            ([0.2, 0.7], [0.2, 0.1, 0.7]),
        ] {
            let w = barycentric(p, &c);
            for k in 0..3 {
                assert!((w[k] - want[k]).abs() < 1e-6, "{p:?}: {w:?} vs {want:?}");
            }
        }
        let t = [[0.3, -0.2], [2.1, 0.4], [-0.5, 1.7], [0.0, 0.0]];
        for want in [[0.2, 0.3, 0.5], [0.6, 0.1, 0.3], [0.0, 0.25, 0.75]] {
            let p = [
                want[0] * t[0][0] + want[1] * t[1][0] + want[2] * t[2][0],
                want[0] * t[0][1] + want[1] * t[1][1] + want[2] * t[2][1],
            ];
            let w = barycentric(p, &t);
            for k in 0..3 {
                assert!((w[k] - want[k]).abs() < 1e-5, "{p:?}: {w:?} vs {want:?}");
            }
        }
        // Outside (a supersample past the element's edge): clamped onto it.
        let w = barycentric([3.0, 3.0], &t);
        assert!(w.iter().all(|&x| x >= 0.0) && (w.iter().sum::<f32>() - 1.0).abs() < 1e-6);
    }
}
