//! The exact, unoccluded form factor from a differential area to a polygon:
//! Lambert's contour formula (as used by Baum, Rushmeier & Winget 1989),
//!
//!   F(dA -> A) = 1/(2 pi) sum_k  gamma_k  n . (R_k x R_k+1) / |R_k x R_k+1|,
//!
//! with R_k the vectors from the point to the polygon's vertices and gamma_k
//! the angle between consecutive ones. The polygon is first clipped to the
//! half-space above the point's tangent plane. This is the independent check
//! of the hemi-cube, and of anything else that estimates form factors.

use crate::math::{DVec3, Vec3};

/// Form factor from the point `p` with unit normal `n` to the planar polygon
/// `polygon`, ignoring occlusion and the polygon's orientation (both faces
/// receive). Computed in f64.
pub fn point_to_polygon(p: Vec3, n: Vec3, polygon: &[Vec3]) -> f64 {
    let p = p.as_dvec3();
    let n = n.as_dvec3().normalize();
    // Clip to the upper half-space: keep the part with (v - p) . n >= 0.
    let mut clipped: Vec<DVec3> = Vec::with_capacity(polygon.len() + 2);
    let m = polygon.len();
    for i in 0..m {
        let a = polygon[i].as_dvec3() - p;
        let b = polygon[(i + 1) % m].as_dvec3() - p;
        let (da, db) = (a.dot(n), b.dot(n));
        if da >= 0.0 {
            clipped.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            clipped.push(a + (b - a) * t);
        }
    }
    if clipped.len() < 3 {
        return 0.0;
    }
    let mut sum = 0.0;
    let k = clipped.len();
    for i in 0..k {
        let a = clipped[i];
        let b = clipped[(i + 1) % k];
        let c = a.cross(b);
        let len = c.length();
        if len < 1e-300 {
            continue;
        }
        let gamma = len.atan2(a.dot(b));
        sum += gamma * n.dot(c) / len;
    }
    (sum / (2.0 * std::f64::consts::PI)).abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Howell B-3: element to a parallel rectangle a x b at height c, with a
    /// corner above the element.
    fn b3(a: f64, b: f64, c: f64) -> f64 {
        let (x, y) = (a / c, b / c);
        let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
        (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / (2.0 * std::f64::consts::PI)
    }

    #[test]
    fn matches_howell_b3() {
        let r = [
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(2.0, 0.0, 1.0),
            Vec3::new(2.0, 1.0, 1.0),
            Vec3::new(0.0, 1.0, 1.0),
        ];
        let f = point_to_polygon(Vec3::ZERO, Vec3::Z, &r);
        assert!((f - b3(2.0, 1.0, 1.0)).abs() < 1e-12);
        assert!((f - 0.167_375_009_914_383_75).abs() < 1e-9);
        // Orientation does not matter.
        let mut rr = r;
        rr.reverse();
        assert!((point_to_polygon(Vec3::ZERO, Vec3::Z, &rr) - f).abs() < 1e-12);
    }

    #[test]
    fn a_huge_polygon_above_approaches_one_and_one_below_gives_zero() {
        let s = 1e4;
        let r = [
            Vec3::new(-s, -s, 1.0),
            Vec3::new(s, -s, 1.0),
            Vec3::new(s, s, 1.0),
            Vec3::new(-s, s, 1.0),
        ];
        assert!((point_to_polygon(Vec3::ZERO, Vec3::Z, &r) - 1.0).abs() < 1e-6);
        assert_eq!(point_to_polygon(Vec3::ZERO, -Vec3::Z, &r), 0.0);
        // A polygon straddling the tangent plane counts only its upper part:
        // a vertical wall x = 1 from z = -1 to 1 sees half of a wall z in [0, 1].
        let wall = |z0: f32, z1: f32| {
            [
                Vec3::new(1.0, -1.0, z0),
                Vec3::new(1.0, 1.0, z0),
                Vec3::new(1.0, 1.0, z1),
                Vec3::new(1.0, -1.0, z1),
            ]
        };
        let a = point_to_polygon(Vec3::ZERO, Vec3::Z, &wall(-1.0, 1.0));
        let b = point_to_polygon(Vec3::ZERO, Vec3::Z, &wall(0.0, 1.0));
        assert!((a - b).abs() < 1e-12);
    }
}
