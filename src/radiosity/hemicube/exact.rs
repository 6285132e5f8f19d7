//! The exact, unoccluded form factor from a differential area to a polygon:
//! Lambert's contour formula (as used by Baum, Rushmeier & Winget 1989),
//!
//!   F(dA -> A) = 1/(2 pi) sum_k  gamma_k  n . (R_k x R_k+1) / |R_k x R_k+1|,
//!
//! with R_k the vectors from the point to the polygon's vertices and gamma_k
//! the angle between consecutive ones. The polygon is first clipped to the
//! half-space above the point's tangent plane. This is the independent check
//! of the hemi-cube, and of anything else that estimates form factors.

use crate::base::math::{DVec3, Vec3};

/// Form factor from the point `p` with unit normal `n` to the planar polygon
/// `polygon`, ignoring occlusion and the polygon's orientation (both faces
/// receive). Computed in f64.
pub fn point_to_polygon(p: Vec3, n: Vec3, polygon: &[Vec3]) -> f64 {
    let poly: Vec<DVec3> = polygon.iter().map(|v| v.as_dvec3()).collect();
    point_to_polygon_f64(p.as_dvec3(), n.as_dvec3().normalize(), &poly)
}

/// [`point_to_polygon`] in f64 throughout: `n` must be a unit vector.
pub fn point_to_polygon_f64(p: DVec3, n: DVec3, polygon: &[DVec3]) -> f64 {
    // Clip to the upper half-space: keep the part with (v - p) . n >= 0.
    let mut clipped = [DVec3::ZERO; 16];
    let mut k = 0;
    let m = polygon.len();
    let mut heap: Vec<DVec3> = Vec::new();
    let big = m + 2 > clipped.len();
    for i in 0..m {
        let a = polygon[i] - p;
        let b = polygon[(i + 1) % m] - p;
        let (da, db) = (a.dot(n), b.dot(n));
        let mut push = |v: DVec3| {
            if big {
                heap.push(v);
            } else {
                clipped[k] = v;
                k += 1;
            }
        };
        if da >= 0.0 {
            push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            push(a + (b - a) * t);
        }
    }
    let pts: &[DVec3] = if big { &heap } else { &clipped[..k] };
    if pts.len() < 3 {
        return 0.0;
    }
    let mut sum = 0.0;
    let k = pts.len();
    for i in 0..k {
        let a = pts[i];
        let b = pts[(i + 1) % k];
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
