//! The emitting polygons the renderer samples per pixel, and their
//! geometry: a split's patches merged into as few convex polygons as
//! describe them exactly, Lambert's contour formula for each one's
//! unoccluded irradiance, and directions uniform in their solid angle
//! (Arvo 1995). Its own file because it is plain geometry, apart from the
//! estimator that uses it (`direct`).

use crate::base::color::Rgb;
use crate::base::math::Vec3;
use crate::mesh::Mesh;
use crate::radiosity::DirectSplit;

/// Corners an emitting polygon may have (a surface's convex outline).
pub(super) const MAX_CORNERS: usize = 8;

/// One emitting polygon the split left to the renderer: a surface's
/// convex outline where all its patches are named (a lattice of patches
/// is one polygon to the contour formula), else a patch.
#[derive(Debug)]
pub(super) struct Emitter {
    pub(super) corners: [Vec3; MAX_CORNERS],
    n_corners: usize,
    pub(super) normal: Vec3,
    /// Emitted radiance L = E / pi.
    pub(super) radiance: Rgb,
    pub(super) area: f32,
    /// Cumulative areas of the fan triangles (0, k, k + 1), for sampling.
    fan: [f32; MAX_CORNERS - 2],
}

impl Emitter {
    pub(super) fn new(corners: &[Vec3], normal: Vec3, radiance: Rgb) -> Emitter {
        let mut c = [Vec3::ZERO; MAX_CORNERS];
        c[..corners.len()].copy_from_slice(corners);
        let mut fan = [0f32; MAX_CORNERS - 2];
        let mut area = 0.0;
        for k in 1..corners.len() - 1 {
            area += 0.5 * (c[k] - c[0]).cross(c[k + 1] - c[0]).length();
            fan[k - 1] = area;
        }
        Emitter {
            corners: c,
            n_corners: corners.len(),
            normal,
            radiance,
            area,
            fan,
        }
    }

    /// The point of the polygon at `(a, b)` of the unit square, uniform by
    /// area (a fan triangle picked by area with `b`, then reused).
    pub(super) fn point(&self, a: f32, b: f32) -> Vec3 {
        let c = &self.corners;
        let x = b * self.area;
        let n_tri = self.n_corners - 2;
        let k = self.fan[..n_tri]
            .partition_point(|&f| f <= x)
            .min(n_tri - 1);
        let lo = if k == 0 { 0.0 } else { self.fan[k - 1] };
        let b = ((x - lo) / (self.fan[k] - lo).max(f32::MIN_POSITIVE)).clamp(0.0, 1.0);
        let s = a.sqrt();
        c[0] * (1.0 - s) + c[k + 1] * (s * (1.0 - b)) + c[k + 2] * (s * b)
    }

    /// A direction from `p` uniform in the polygon's solid angle (a fan
    /// triangle picked by its solid angle with `pick`, then Arvo's
    /// spherical-triangle sampling with `square`), and that solid angle.
    pub(super) fn sample_direction(
        &self,
        p: Vec3,
        pick: f32,
        square: (f32, f32),
    ) -> Option<(Vec3, f32)> {
        let c = &self.corners;
        let a = (c[0] - p).try_normalize()?;
        let n_tri = self.n_corners - 2;
        let mut omega = [0f32; MAX_CORNERS - 2];
        let mut total = 0.0;
        for k in 0..n_tri {
            let b = (c[k + 1] - p).try_normalize()?;
            let d = (c[k + 2] - p).try_normalize()?;
            total += solid_angle(a, b, d);
            omega[k] = total;
        }
        if total <= 0.0 {
            return None;
        }
        let x = pick * total;
        let k = omega[..n_tri].partition_point(|&o| o <= x).min(n_tri - 1);
        let b = (c[k + 1] - p).normalize();
        let d = (c[k + 2] - p).normalize();
        Some((sample_spherical_triangle(a, b, d, square)?, total))
    }

    /// The unoccluded form factor from the point `p` (unit normal `n`) to
    /// the polygon by Lambert's contour formula, the polygon clipped to
    /// the half-space above the tangent plane (the f32 form of
    /// [`crate::radiosity::hemicube::exact`], which the tests check it
    /// against).
    pub(super) fn point_factor(&self, p: Vec3, n: Vec3) -> f32 {
        let mut pts = [Vec3::ZERO; MAX_CORNERS + 2];
        let mut k = 0;
        let m = self.n_corners;
        for i in 0..m {
            let a = self.corners[i] - p;
            let b = self.corners[(i + 1) % m] - p;
            let (da, db) = (a.dot(n), b.dot(n));
            if da >= 0.0 {
                pts[k] = a;
                k += 1;
            }
            if (da >= 0.0) != (db >= 0.0) {
                pts[k] = a + (b - a) * (da / (da - db));
                k += 1;
            }
        }
        if k < 3 {
            return 0.0;
        }
        let mut sum = 0.0;
        for i in 0..k {
            let (a, b) = (pts[i], pts[(i + 1) % k]);
            let c = a.cross(b);
            let len = c.length();
            if len <= 1e-30 {
                continue;
            }
            let gamma = len.atan2(a.dot(b));
            sum += gamma * n.dot(c) / len;
        }
        (sum * (0.5 * std::f32::consts::FRAC_1_PI)).abs()
    }
}

/// The solid angle of the spherical triangle of unit vectors `a`, `b`,
/// `c` (Van Oosterom & Strackee 1983).
fn solid_angle(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let num = a.dot(b.cross(c)).abs();
    let den = 1.0 + a.dot(b) + b.dot(c) + c.dot(a);
    2.0 * num.atan2(den)
}

/// The angle between unit vectors, accurate near 0 and pi.
fn angle_between(v1: Vec3, v2: Vec3) -> f32 {
    if v1.dot(v2) < 0.0 {
        std::f32::consts::PI - 2.0 * ((v1 + v2).length() / 2.0).min(1.0).asin()
    } else {
        2.0 * ((v2 - v1).length() / 2.0).min(1.0).asin()
    }
}

/// `v` less its component along unit `w`.
fn gram_schmidt(v: Vec3, w: Vec3) -> Vec3 {
    v - w * v.dot(w)
}

/// A direction uniform in the spherical triangle of unit vectors `a`,
/// `b`, `c` from a point of the unit square (Arvo 1995, "Stratified
/// sampling of spherical triangles", in the form of pbrt-v4): `u.0` picks
/// the sub-triangle of the right area, `u.1` the point along its edge.
fn sample_spherical_triangle(a: Vec3, b: Vec3, c: Vec3, u: (f32, f32)) -> Option<Vec3> {
    use std::f32::consts::PI;
    let n_ab = a.cross(b).try_normalize()?;
    let n_bc = b.cross(c).try_normalize()?;
    let n_ca = c.cross(a).try_normalize()?;
    let alpha = angle_between(n_ab, -n_ca);
    let beta = angle_between(n_bc, -n_ab);
    let gamma = angle_between(n_ca, -n_bc);
    let a_pi = alpha + beta + gamma;
    if a_pi - PI <= 0.0 {
        return None;
    }
    let ap_pi = PI + u.0 * (a_pi - PI);
    let (sin_alpha, cos_alpha) = alpha.sin_cos();
    let (sin_ap, cos_ap) = ap_pi.sin_cos();
    let sin_phi = sin_ap * cos_alpha - cos_ap * sin_alpha;
    let cos_phi = cos_ap * cos_alpha + sin_ap * sin_alpha;
    let k1 = cos_phi + cos_alpha;
    let k2 = sin_phi - sin_alpha * a.dot(b);
    let den = (k2 * sin_phi + k1 * cos_phi) * sin_alpha;
    let cos_bp = if den != 0.0 {
        ((k2 + (k2 * cos_phi - k1 * sin_phi) * cos_alpha) / den).clamp(-1.0, 1.0)
    } else {
        1.0
    };
    let sin_bp = (1.0 - cos_bp * cos_bp).max(0.0).sqrt();
    let cp = a * cos_bp + gram_schmidt(c, a).try_normalize()? * sin_bp;
    let cos_theta = 1.0 - u.1 * (1.0 - cp.dot(b));
    let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
    let rest = gram_schmidt(cp, b).try_normalize().unwrap_or(Vec3::ZERO);
    Some((b * cos_theta + rest * sin_theta).normalize())
}

/// The emitting polygons of `split`, as few as exactly describe it:
/// surfaces whose patches are all named, of one material and one plane,
/// whose union is convex (its hull's area is their areas' sum: a
/// luminaire panel exported as a grid of triangles) become that hull, at
/// most [`MAX_CORNERS`] corners; failing that each such surface its own
/// convex outline (a surface is a convex planar piece); other patches stay
/// patches. Fewer polygons mean fewer contour integrals per estimate and,
/// past [`super::ANALYTIC_EMITTERS`], the control variate kept.
pub(super) fn emitters(mesh: &Mesh, split: &DirectSplit) -> Vec<Emitter> {
    use std::collections::BTreeMap;
    let mut by_surface: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
    for &p in &split.emitters {
        by_surface
            .entry(mesh.patches()[p as usize].surface)
            .or_default()
            .push(p);
    }
    let corners = |p: u32| {
        let pt = &mesh.patches()[p as usize];
        pt.corners[..pt.n_corners as usize].to_vec()
    };
    let radiance_of = |p: u32| {
        mesh.emitted_radiosity(mesh.patches()[p as usize].elements.start as usize)
            * std::f32::consts::FRAC_1_PI
    };
    let mut out = Vec::new();
    // Whole surfaces, grouped by radiance and plane.
    let mut groups: Vec<PlaneGroup> = Vec::new();
    let tol = mesh.diagonal() * 1e-5;
    for (surface, patches) in by_surface {
        let sf = &mesh.surfaces()[surface as usize];
        let radiance = radiance_of(patches[0]);
        if patches.len() != sf.patches.len() {
            for p in patches {
                let pt = &mesh.patches()[p as usize];
                out.push(Emitter::new(&corners(p), pt.normal, radiance));
            }
            continue;
        }
        let points: Vec<Vec3> = patches.iter().flat_map(|&p| corners(p)).collect();
        let area: f64 = patches
            .iter()
            .map(|&p| mesh.patches()[p as usize].area)
            .sum();
        let same = groups.iter_mut().find(|g| {
            g.0 == radiance
                && g.1.dot(sf.normal) > 1.0 - 1e-6
                && (sf.point - g.2).dot(g.1).abs() < tol
        });
        match same {
            Some(g) => g.3.push((points, area)),
            None => groups.push((radiance, sf.normal, sf.point, vec![(points, area)])),
        }
    }
    for (radiance, normal, _, pieces) in groups {
        let all: Vec<Vec3> = pieces.iter().flat_map(|p| p.0.iter().copied()).collect();
        let area: f64 = pieces.iter().map(|p| p.1).sum();
        let hull = convex_outline(&all, normal);
        if (3..=MAX_CORNERS).contains(&hull.len())
            && (polygon_area(&hull) - area).abs() <= 1e-3 * area
        {
            out.push(Emitter::new(&hull, normal, radiance));
            continue;
        }
        for (points, _) in pieces {
            let hull = convex_outline(&points, normal);
            if (3..=MAX_CORNERS).contains(&hull.len()) {
                out.push(Emitter::new(&hull, normal, radiance));
            } else {
                // More corners than an emitter holds: its fan in triangles.
                for k in 1..hull.len().saturating_sub(1) {
                    out.push(Emitter::new(
                        &[hull[0], hull[k], hull[k + 1]],
                        normal,
                        radiance,
                    ));
                }
            }
        }
    }
    out
}

/// Whole emitting surfaces of one radiance and plane (radiance, normal, a
/// point of the plane) with each one's corners and area.
type PlaneGroup = (Rgb, Vec3, Vec3, Vec<(Vec<Vec3>, f64)>);

/// The area of the convex polygon `c`.
fn polygon_area(c: &[Vec3]) -> f64 {
    (1..c.len() - 1)
        .map(|k| 0.5 * (c[k] - c[0]).cross(c[k + 1] - c[0]).length() as f64)
        .sum()
}

/// The convex hull of coplanar `points` (plane normal `n`),
/// counter-clockwise about `n`, collinear points dropped (Andrew's
/// monotone chain in the plane's frame).
fn convex_outline(points: &[Vec3], n: Vec3) -> Vec<Vec3> {
    let f = crate::base::math::Frame::from_normal(n);
    let o = points[0];
    let mut q: Vec<(f32, f32, Vec3)> = points
        .iter()
        .map(|&p| ((p - o).dot(f.t), (p - o).dot(f.b), p))
        .collect();
    q.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let scale = q
        .iter()
        .fold(0f32, |m, p| m.max(p.0.abs()).max(p.1.abs()))
        .max(f32::MIN_POSITIVE);
    let cross = |o: &(f32, f32, Vec3), a: &(f32, f32, Vec3), b: &(f32, f32, Vec3)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let tol = 1e-6 * scale * scale;
    let mut hull: Vec<(f32, f32, Vec3)> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f32, f32, Vec3)>> = if pass == 0 {
            Box::new(q.iter())
        } else {
            Box::new(q.iter().rev())
        };
        for p in iter {
            while hull.len() >= start + 2
                && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= tol
            {
                hull.pop();
            }
            hull.push(*p);
        }
        hull.pop();
    }
    hull.into_iter().map(|p| p.2).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::color::Rgb;
    use crate::radiosity::hemicube::exact::point_to_polygon;

    fn hash01(i: u64, salt: u64) -> f32 {
        crate::base::math::hash_unit(salt, i)
    }

    /// Arvo's samples fall inside their triangle, uniformly: the share of
    /// them in a sub-triangle is its share of the solid angle, and the mean
    /// cosine times the solid angle is the contour formula's factor times
    /// pi (the irradiance of a unit-radiance polygon).
    #[test]
    fn spherical_triangle_samples_are_inside_and_uniform_in_solid_angle() {
        let p = Vec3::new(0.1, -0.2, 0.05);
        let n = Vec3::new(0.2, 1.0, -0.1).normalize();
        let v = [
            Vec3::new(-0.4, 1.0, -0.3),
            Vec3::new(0.9, 1.3, 0.2),
            Vec3::new(0.1, 0.7, 1.1),
        ];
        let (a, b, c) = (
            (v[0] - p).normalize(),
            (v[1] - p).normalize(),
            (v[2] - p).normalize(),
        );
        let omega = solid_angle(a, b, c);
        // A sub-triangle: a, b and the midpoint of b c.
        let m = ((v[1] + v[2]) * 0.5 - p).normalize();
        let sub = solid_angle(a, b, m);
        let (n_s, mut inside_sub, mut cos_sum) = (200_000u64, 0u64, 0f64);
        for i in 0..n_s {
            let d = sample_spherical_triangle(a, b, c, (hash01(i, 1), hash01(i, 2)))
                .expect("a proper triangle");
            assert!(
                a.cross(b).dot(d) * a.cross(b).dot(c) >= -1e-5
                    && b.cross(c).dot(d) * b.cross(c).dot(a) >= -1e-5
                    && c.cross(a).dot(d) * c.cross(a).dot(b) >= -1e-5,
                "sample {i} outside"
            );
            // In the sub-triangle (a, b, m): on b's side of the median a m?
            if a.cross(m).dot(d) * a.cross(m).dot(b) >= 0.0 {
                inside_sub += 1;
            }
            cos_sum += n.dot(d).max(0.0) as f64;
        }
        let share = inside_sub as f64 / n_s as f64;
        assert!(
            (share - (sub / omega) as f64).abs() < 0.005,
            "{share} vs {}",
            sub / omega
        );
        let e = cos_sum / n_s as f64 * omega as f64;
        let want = std::f64::consts::PI * point_to_polygon(p, n, &v);
        assert!((e - want).abs() < 0.005 * want, "{e} vs {want}");
    }

    /// The f32 contour formula agrees with the f64 one of the hemi-cube's
    /// checks, clipping included.
    #[test]
    fn the_point_factor_is_lamberts_formula() {
        let quad = [
            Vec3::new(-0.5, 1.0, -0.3),
            Vec3::new(0.5, 1.0, -0.3),
            Vec3::new(0.5, 1.0, 0.3),
            Vec3::new(-0.5, 1.0, 0.3),
        ];
        let em = Emitter::new(&quad, -Vec3::Y, Rgb::WHITE);
        for (p, n) in [
            (Vec3::ZERO, Vec3::Y),
            (
                Vec3::new(0.7, 0.2, 0.1),
                Vec3::new(-0.3, 1.0, 0.2).normalize(),
            ),
            // Tilted so the quad straddles the tangent plane.
            (
                Vec3::new(0.0, 0.5, 0.0),
                Vec3::new(1.0, 0.3, 0.0).normalize(),
            ),
        ] {
            let f = em.point_factor(p, n) as f64;
            let want = point_to_polygon(p, n, &quad);
            assert!((f - want).abs() < 1e-4 * want.max(1e-3), "{f} vs {want}");
        }
    }
}
