//! The scene file's built-in primitives (`quad`, `box`, `sphere`,
//! `cylinder`): their tables, their checks and the faces they are made of.
//! Its own file because generating geometry is a concept apart from reading
//! the file: the face generators are public (tests and the hemi-cube's own
//! tests build boxes and spheres with them).

use serde::Deserialize;

use crate::base::math::Vec3;

/// A primitive's faces: corners (counter-clockwise seen from the front) and,
/// for curved shapes, each corner's exact normal.
pub(super) type Faces = Vec<(Vec<Vec3>, Option<Vec<Vec3>>)>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BoxDef {
    min: [f32; 3],
    max: [f32; 3],
    /// Faces point into the box (a room) instead of out of it (a block).
    #[serde(default)]
    inward: bool,
}

fn default_stacks() -> u32 {
    8
}
fn default_slices() -> u32 {
    12
}
fn yes() -> bool {
    true
}

/// A sphere faceted into `stacks x slices` patches (the paper's Figure 7
/// uses 96: 8 x 12), with exact normals for smooth shading.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SphereDef {
    center: [f32; 3],
    radius: f32,
    #[serde(default = "default_stacks")]
    stacks: u32,
    #[serde(default = "default_slices")]
    slices: u32,
    /// Faces point to the centre (a dome or an enclosing sphere).
    #[serde(default)]
    inward: bool,
}

/// A cylinder from `base` to `top`, faceted into `slices`, with caps.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CylinderDef {
    base: [f32; 3],
    top: [f32; 3],
    radius: f32,
    #[serde(default = "default_slices")]
    slices: u32,
    #[serde(default = "yes")]
    caps: bool,
    #[serde(default)]
    inward: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct QuadDef {
    corner: [f32; 3],
    u: [f32; 3],
    v: [f32; 3],
}

/// Whether a facet count `n` is outside `lo..=1024`.
fn bad_count(n: u32, lo: u32) -> bool {
    !(lo..=1024).contains(&n)
}

impl QuadDef {
    /// The quad's corners: corner, corner + u, corner + u + v, corner + v.
    pub(super) fn faces(&self) -> Faces {
        let (c, u, v) = (
            Vec3::from(self.corner),
            Vec3::from(self.u),
            Vec3::from(self.v),
        );
        vec![(vec![c, c + u, c + u + v, c + v], None)]
    }
}

impl BoxDef {
    /// The six faces, or why the box of object `label` is invalid.
    pub(super) fn faces(&self, label: &str) -> Result<Faces, String> {
        let (lo, hi) = (Vec3::from(self.min), Vec3::from(self.max));
        if !(lo.cmplt(hi).all()) {
            return Err(format!(
                "object `{label}`: box min {lo} must be below max {hi} on every axis"
            ));
        }
        let mut out = Vec::new();
        for mut face in box_faces(lo, hi) {
            if self.inward {
                face.reverse();
            }
            out.push((face, None));
        }
        Ok(out)
    }
}

impl SphereDef {
    /// The sphere's faces with their normals, or why the sphere of object
    /// `label` is invalid.
    pub(super) fn faces(&self, label: &str) -> Result<Faces, String> {
        if !(self.radius.is_finite() && self.radius > 0.0)
            || bad_count(self.stacks, 2)
            || bad_count(self.slices, 3)
        {
            return Err(format!(
                "object `{label}`: sphere needs radius > 0, stacks in 2..=1024, slices in 3..=1024"
            ));
        }
        Ok(sphere_faces(
            Vec3::from(self.center),
            self.radius,
            self.stacks,
            self.slices,
            self.inward,
        )
        .into_iter()
        .map(|(vs, ns)| (vs, Some(ns)))
        .collect())
    }
}

impl CylinderDef {
    /// The cylinder's faces (normals on its side), or why the cylinder of
    /// object `label` is invalid.
    pub(super) fn faces(&self, label: &str) -> Result<Faces, String> {
        let (b, t) = (Vec3::from(self.base), Vec3::from(self.top));
        if !(self.radius.is_finite() && self.radius > 0.0)
            || bad_count(self.slices, 3)
            || (t - b).length() == 0.0
        {
            return Err(format!(
                "object `{label}`: cylinder needs radius > 0, slices in 3..=1024 and base != top"
            ));
        }
        Ok(cylinder_faces(
            b,
            t,
            self.radius,
            self.slices,
            self.caps,
            self.inward,
        ))
    }
}

/// A UV sphere: quads between latitudes (planar trapezoids), triangles at
/// the poles, each corner with the sphere's exact normal; counter-clockwise
/// seen from outside unless `inward`.
pub fn sphere_faces(
    c: Vec3,
    r: f32,
    stacks: u32,
    slices: u32,
    inward: bool,
) -> Vec<(Vec<Vec3>, Vec<Vec3>)> {
    let dir = |i: u32, j: u32| {
        let th = std::f32::consts::PI * i as f32 / stacks as f32;
        let ph = std::f32::consts::TAU * (j % slices) as f32 / slices as f32;
        Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin())
    };
    let mut out = Vec::new();
    for i in 0..stacks {
        for j in 0..slices {
            // Counter-clockwise from outside, +y the pole.
            let ring: Vec<Vec3> = if i == 0 {
                vec![dir(0, 0), dir(1, j + 1), dir(1, j)]
            } else if i == stacks - 1 {
                vec![dir(i, j), dir(i, j + 1), dir(stacks, 0)]
            } else {
                vec![dir(i, j), dir(i, j + 1), dir(i + 1, j + 1), dir(i + 1, j)]
            };
            let mut vs: Vec<Vec3> = ring.iter().map(|d| c + *d * r).collect();
            let mut ns = ring;
            if inward {
                vs.reverse();
                ns.reverse();
                ns.iter_mut().for_each(|n| *n = -*n);
            }
            out.push((vs, ns));
        }
    }
    out
}

/// A cylinder's side quads (exact normals) and, with `caps`, its two end
/// polygons (flat); counter-clockwise seen from outside unless `inward`.
pub fn cylinder_faces(
    base: Vec3,
    top: Vec3,
    r: f32,
    slices: u32,
    caps: bool,
    inward: bool,
) -> Vec<(Vec<Vec3>, Option<Vec<Vec3>>)> {
    let axis = (top - base).normalize();
    let f = crate::base::math::Frame::from_normal(axis);
    let radial = |j: u32| {
        let ph = std::f32::consts::TAU * (j % slices) as f32 / slices as f32;
        f.t * ph.cos() + f.b * ph.sin()
    };
    let mut out = Vec::new();
    let fix = |mut vs: Vec<Vec3>, ns: Option<Vec<Vec3>>| {
        if inward {
            vs.reverse();
            let ns = ns.map(|mut n| {
                n.reverse();
                n.iter_mut().for_each(|v| *v = -*v);
                n
            });
            (vs, ns)
        } else {
            (vs, ns)
        }
    };
    for j in 0..slices {
        let (a, b) = (radial(j), radial(j + 1));
        let vs = vec![base + a * r, base + b * r, top + b * r, top + a * r];
        out.push(fix(vs, Some(vec![a, b, b, a])));
    }
    if caps {
        let top_cap: Vec<Vec3> = (0..slices).map(|j| top + radial(j) * r).collect();
        let mut bottom_cap: Vec<Vec3> = (0..slices).map(|j| base + radial(j) * r).collect();
        bottom_cap.reverse();
        out.push(fix(top_cap, None));
        out.push(fix(bottom_cap, None));
    }
    out
}

/// The six faces of an axis-aligned box, counter-clockwise seen from outside.
pub fn box_faces(lo: Vec3, hi: Vec3) -> Vec<Vec<Vec3>> {
    let p = |x: bool, y: bool, z: bool| {
        Vec3::new(
            if x { hi.x } else { lo.x },
            if y { hi.y } else { lo.y },
            if z { hi.z } else { lo.z },
        )
    };
    let (f, t) = (false, true);
    vec![
        vec![p(f, f, f), p(f, f, t), p(f, t, t), p(f, t, f)], // -x
        vec![p(t, f, f), p(t, t, f), p(t, t, t), p(t, f, t)], // +x
        vec![p(f, f, f), p(t, f, f), p(t, f, t), p(f, f, t)], // -y
        vec![p(f, t, f), p(f, t, t), p(t, t, t), p(t, t, f)], // +y
        vec![p(f, f, f), p(f, t, f), p(t, t, f), p(t, f, f)], // -z
        vec![p(f, f, t), p(t, f, t), p(t, t, t), p(f, t, t)], // +z
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::math::{polygon_centroid, polygon_normal};

    #[test]
    fn box_faces_point_outwards() {
        let (lo, hi) = (Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0));
        let c = (lo + hi) * 0.5;
        for f in box_faces(lo, hi) {
            let n = polygon_normal(&f).unwrap();
            assert!(n.dot(polygon_centroid(&f) - c) > 0.0);
        }
    }

    #[test]
    fn sphere_and_cylinder_faces_point_outwards_with_matching_normals() {
        let c = Vec3::new(1.0, 2.0, 3.0);
        let faces = sphere_faces(c, 0.5, 8, 12, false);
        assert_eq!(faces.len(), 96);
        let area: f64 = faces
            .iter()
            .map(|(v, _)| crate::base::math::polygon_area(v))
            .sum();
        // Inscribed: a little below 4 pi r^2.
        let sphere = 4.0 * std::f64::consts::PI * 0.25;
        assert!(area < sphere && area > 0.95 * sphere, "{area}");
        for (vs, ns) in &faces {
            let n = polygon_normal(vs).unwrap();
            assert!(n.dot(polygon_centroid(vs) - c) > 0.0);
            for (v, vn) in vs.iter().zip(ns) {
                assert!(((*v - c).normalize() - *vn).length() < 1e-5);
            }
        }
        let (b, t) = (Vec3::ZERO, Vec3::new(0.0, 0.0, 2.0));
        for (vs, _) in cylinder_faces(b, t, 1.0, 16, true, false) {
            let n = polygon_normal(&vs).unwrap();
            let cen = polygon_centroid(&vs);
            assert!(
                n.dot(cen - Vec3::new(0.0, 0.0, cen.z.clamp(0.1, 1.9))) > 0.0 || n.z.abs() > 0.99
            );
            assert!(n.z.abs() < 1e-5 || n.z.signum() == (cen.z - 1.0).signum());
        }
    }
}
