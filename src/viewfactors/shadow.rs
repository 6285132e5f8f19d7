//! The part of a polygon that a point sees past the polygons in between:
//! the polygon minus the central projections of the blockers from the
//! point onto its plane, as convex pieces. Lambert's contour integral of
//! the pieces is then the visible factor `F_v(dA_x -> q)` exactly (to
//! rounding), with no sampling: the polygon-projection method of View3D
//! (Walton, NISTIR 6925, section 2.4), here by convex clipping.
//!
//! A blocker point `b` hides part of `q` from `x` only where it lies
//! strictly between them: above `q`'s plane, below `x`'s height over it,
//! and in front of `x`'s tangent plane. Each (convex) blocker is clipped
//! to that slab first; its projection from `x` is then convex (no point of
//! it goes to infinity), and subtracting a convex polygon from a convex
//! piece leaves at most one convex piece per edge of the blocker.

use glam::DVec2;

use crate::base::math::DVec3;

/// The seen polygon, in the coordinates of its own plane.
#[derive(Debug, Clone)]
pub struct Target {
    origin: DVec3,
    u: DVec3,
    v: DVec3,
    normal: DVec3,
    /// Convex parts (the polygon itself when convex, else its fan
    /// triangles), counter-clockwise in (u, v).
    parts: Vec<Vec<DVec2>>,
    lo: DVec2,
    hi: DVec2,
    /// Pieces below this area are dropped (slivers of rounding).
    tiny: f64,
}

impl Target {
    /// `vertices` in order, `normal` the unit normal of their winding.
    pub fn new(vertices: &[DVec3], normal: DVec3) -> Target {
        let origin = vertices[0];
        let u = normal.any_orthonormal_vector();
        let v = normal.cross(u);
        let flat: Vec<DVec2> = vertices
            .iter()
            .map(|&p| DVec2::new((p - origin).dot(u), (p - origin).dot(v)))
            .collect();
        let parts = convex_parts(&flat);
        let lo = flat.iter().fold(DVec2::INFINITY, |a, &b| a.min(b));
        let hi = flat.iter().fold(DVec2::NEG_INFINITY, |a, &b| a.max(b));
        let size = (hi - lo).max_element();
        Target {
            origin,
            u,
            v,
            normal,
            parts,
            lo,
            hi,
            tiny: 1e-14 * size * size,
        }
    }

    fn lift(&self, p: DVec2) -> DVec3 {
        self.origin + self.u * p.x + self.v * p.y
    }

    /// The visible pieces of the polygon from `x` (tangent plane normal
    /// `nx`) past `blockers` (convex polygons), lifted back to 3D; `None`
    /// when no blocker's shadow falls on it (the polygon is whole).
    /// `eps` is the length below which a blocker touches `x`'s plane.
    pub fn visible_pieces(
        &self,
        x: DVec3,
        nx: DVec3,
        blockers: &[Vec<DVec3>],
        eps: f64,
    ) -> Option<Vec<Vec<DVec3>>> {
        let hx = (x - self.origin).dot(self.normal);
        if hx <= 0.0 {
            return Some(Vec::new());
        }
        let mut pieces: Option<Vec<Vec<DVec2>>> = None;
        for b in blockers {
            let Some(shadow) = self.shadow(x, nx, hx, b, eps) else {
                continue;
            };
            let current = pieces.get_or_insert_with(|| self.parts.clone());
            let mut next = Vec::with_capacity(current.len() + 4);
            for p in current.drain(..) {
                subtract(p, &shadow, self.tiny, &mut next);
            }
            *current = next;
            if current.is_empty() {
                break;
            }
        }
        pieces.map(|ps| {
            ps.into_iter()
                .map(|p| p.into_iter().map(|q| self.lift(q)).collect())
                .collect()
        })
    }

    /// The projection of blocker `b` from `x` onto the plane, clipped to
    /// the slab where it can hide anything; `None` when it misses the
    /// polygon's bounds.
    fn shadow(&self, x: DVec3, nx: DVec3, hx: f64, b: &[DVec3], eps: f64) -> Option<Vec<DVec2>> {
        let height = |p: DVec3| (p - self.origin).dot(self.normal);
        let mut poly: Vec<DVec3> = b.to_vec();
        // Above q's plane, below x's height (strictly: a point at x's
        // height projects to infinity), in front of x's tangent plane.
        poly = clip(&poly, height);
        poly = clip(&poly, |p| hx * (1.0 - 1e-9) - height(p));
        poly = clip(&poly, |p| (p - x).dot(nx) - eps);
        if poly.len() < 3 {
            return None;
        }
        let mut flat: Vec<DVec2> = poly
            .iter()
            .map(|&p| {
                let y = x + (p - x) * (hx / (hx - height(p)));
                DVec2::new((y - self.origin).dot(self.u), (y - self.origin).dot(self.v))
            })
            .collect();
        let area = signed_area(&flat);
        if area.abs() <= self.tiny {
            return None;
        }
        if area < 0.0 {
            flat.reverse();
        }
        let lo = flat.iter().fold(DVec2::INFINITY, |a, &b| a.min(b));
        let hi = flat.iter().fold(DVec2::NEG_INFINITY, |a, &b| a.max(b));
        if lo.cmpge(self.hi).any() || hi.cmple(self.lo).any() {
            return None;
        }
        Some(flat)
    }
}

/// Sutherland-Hodgman against one half-space: keeps `side(p) >= 0`.
fn clip<
    P: Copy + std::ops::Sub<Output = P> + std::ops::Mul<f64, Output = P> + std::ops::Add<Output = P>,
>(
    poly: &[P],
    side: impl Fn(P) -> f64,
) -> Vec<P> {
    let m = poly.len();
    let mut out = Vec::with_capacity(m + 1);
    for i in 0..m {
        let (a, b) = (poly[i], poly[(i + 1) % m]);
        let (da, db) = (side(a), side(b));
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            out.push(a + (b - a) * (da / (da - db)));
        }
    }
    out
}

fn signed_area(p: &[DVec2]) -> f64 {
    let m = p.len();
    (0..m).map(|i| p[i].perp_dot(p[(i + 1) % m])).sum::<f64>() / 2.0
}

/// Whether a polygon is convex (counter-clockwise, no reflex corner).
fn is_convex(p: &[DVec2]) -> bool {
    let m = p.len();
    (0..m).all(|i| {
        let (a, b, c) = (p[i], p[(i + 1) % m], p[(i + 2) % m]);
        (b - a).perp_dot(c - b) >= 0.0
    })
}

/// The polygon counter-clockwise as one piece if convex, else its fan.
fn convex_parts(p: &[DVec2]) -> Vec<Vec<DVec2>> {
    let mut p = p.to_vec();
    if signed_area(&p) < 0.0 {
        p.reverse();
    }
    if is_convex(&p) {
        return vec![p];
    }
    (1..p.len() - 1)
        .map(|k| vec![p[0], p[k], p[k + 1]])
        .filter(|t| signed_area(t) > 0.0)
        .collect()
}

/// Whether convex `a` and `b` overlap with positive area (no separating
/// edge line; touching counts as apart).
fn overlap(a: &[DVec2], b: &[DVec2], tiny: f64) -> bool {
    let apart = |p: &[DVec2], q: &[DVec2]| {
        let m = p.len();
        (0..m).any(|i| {
            let (s, e) = (p[i], p[(i + 1) % m]);
            let len = (e - s).length();
            let tol = tiny.sqrt().max(1e-300);
            len > 0.0 && q.iter().all(|&r| (e - s).perp_dot(r - s) / len <= tol)
        })
    };
    // An edge of p with all of q on its right (outside) separates them.
    !apart(a, b) && !apart(b, a)
}

/// `p` minus convex `b`, as convex pieces appended to `out`: the part of
/// `p` outside each edge of `b` in turn, the rest going on to the next.
fn subtract(p: Vec<DVec2>, b: &[DVec2], tiny: f64, out: &mut Vec<Vec<DVec2>>) {
    if !overlap(&p, b, tiny) {
        out.push(p);
        return;
    }
    let mut rest = p;
    let m = b.len();
    for i in 0..m {
        let (s, e) = (b[i], b[(i + 1) % m]);
        let d = e - s;
        let outside = clip(&rest, |q| -d.perp_dot(q - s));
        if outside.len() >= 3 && signed_area(&outside) > tiny {
            out.push(outside);
        }
        rest = clip(&rest, |q| d.perp_dot(q - s));
        if rest.len() < 3 || signed_area(&rest) <= tiny {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(z: f64, s: f64) -> Vec<DVec3> {
        vec![
            DVec3::new(-s, -s, z),
            DVec3::new(s, -s, z),
            DVec3::new(s, s, z),
            DVec3::new(-s, s, z),
        ]
    }

    fn area3(pieces: &[Vec<DVec3>]) -> f64 {
        pieces
            .iter()
            .map(|p| {
                crate::base::math::newell(&p.iter().map(|v| v.as_vec3()).collect::<Vec<_>>())
                    .length()
                    / 2.0
            })
            .sum()
    }

    #[test]
    fn a_centred_blocker_at_half_height_hides_a_quarter() {
        // q: the 2 x 2 square at z = 0 facing up; x at z = 2; a square of
        // half-side 0.25 at z = 1 (half way) casts a shadow twice its
        // size: 1 x 1 of q's 4 is hidden.
        let q = square(0.0, 1.0);
        let t = Target::new(&q, DVec3::Z);
        let x = DVec3::new(0.0, 0.0, 2.0);
        let blocker = square(1.0, 0.25);
        let pieces = t.visible_pieces(x, -DVec3::Z, &[blocker], 1e-9).unwrap();
        assert!((area3(&pieces) - 3.0).abs() < 1e-12, "{}", area3(&pieces));
        // A blocker above x, or below q's plane, hides nothing.
        for z in [2.5, -0.5] {
            assert!(t
                .visible_pieces(x, -DVec3::Z, &[square(z, 0.25)], 1e-9)
                .is_none());
        }
    }

    #[test]
    fn a_blocker_covering_the_view_hides_everything() {
        let t = Target::new(&square(0.0, 1.0), DVec3::Z);
        let x = DVec3::new(0.0, 0.0, 2.0);
        let pieces = t
            .visible_pieces(x, -DVec3::Z, &[square(1.0, 0.6)], 1e-9)
            .unwrap();
        assert!(pieces.is_empty());
    }
}
