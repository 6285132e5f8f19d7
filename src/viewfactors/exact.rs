//! The accurate mode of `viewfactors`: the factor between two polygons by
//! area integration of the exact point-to-polygon factor (Lambert's contour
//! integral, [`crate::radiosity::hemicube::exact`]), as NIST's View3D does.
//!
//! For each pair of polygons `p`, `q` the product `A_p F_pq = A_q F_qp` is
//! computed once, integrating over the smaller of the two:
//!
//!   A_p F_pq = int_p F(dA_x -> q) V(x, q) dA_x,
//!
//! with a degree-5 7-point Gauss rule on triangles, refined adaptively (each
//! triangle split in four where the split changes the estimate by more
//! than its share of the tolerance): the integrand is smooth except near a
//! shared edge or a small gap (a log singularity), where the refinement
//! concentrates. The result is reciprocal by construction.
//!
//! Obstruction. Triangles of other polygons whose bounds meet the bounds of
//! the pair and that are not entirely behind (or in) the plane of `p` or of
//! `q` are candidate blockers. Without candidates the contour integral is
//! used as it is (exact). With them, the visible factor `F_v(x -> q)` at
//! each integration point is found by any-hit rays through the BVH:
//!
//! - a screen of 28 Gauss points per triangle of `q`: all visible gives the
//!   contour integral, all hidden 0;
//! - otherwise (`x` sees `q` partly) `q`'s triangles are subdivided
//!   adaptively: every one until its unoccluded factor is below
//!   [`MIN_SPLIT_FACTOR`] (a blocker's shadow can fall between a large
//!   triangle's test points: without this the Cornell room's floor saw
//!   3.9 % too much ceiling), then a
//!   sub-triangle whose 7 Gauss points and 3 (inset) corners are all
//!   visible takes its own exact contour integral, all hidden 0, and a
//!   mixed one is split again until its unoccluded factor is below
//!   [`POINT_REL_TOL`] of `F(x -> q)` or [`MAX_INNER_DEPTH`]; a mixed leaf
//!   takes its factor times its kernel-weighted visible fraction, so the
//!   error is a fraction of the leaves along the shadow's outline;
//! - the outer integral over `p` is refined adaptively like the
//!   unobstructed one, to [`OBSTRUCTED_REL_TOL`] of the pair's product
//!   (the visible factor has kinks along penumbrae, so the tolerance is
//!   looser than the unobstructed [`REL_TOL`]), at most
//!   [`MAX_DEPTH_OBSTRUCTED`] levels.
//!
//! Measured against an independent Monte Carlo estimate with obstruction
//! (`tests/data/viewfactors/make_mc_reference.py`) in `tests/viewfactors_mc.rs`.
//!
//! Surfaces are one-sided (front faces emit and receive). Work is spread
//! over all cores by pair; sums are taken in a fixed order (deterministic).

use rayon::prelude::*;

use crate::base::math::{DVec3, Vec3};
use crate::base::progress::Progress;
use crate::radiosity::hemicube::exact::point_to_polygon_f64;
use crate::visibility::accel::Bvh;
use glam::Vec4;

/// Dunavant's degree-5 rule: (barycentric a, b, weight) for the orbit
/// (a, b, b) and its permutations, after the centroid.
const W0: f64 = 0.225;
const ORBITS: [(f64, f64, f64); 2] = [
    (
        0.059_715_871_789_770,
        0.470_142_064_105_115,
        0.132_394_152_788_506,
    ),
    (
        0.797_426_985_353_087,
        0.101_286_507_323_456,
        0.125_939_180_544_827,
    ),
];

/// Relative tolerance of each pair's integral, and the absolute floor
/// (on `F`, times the integration area).
pub const REL_TOL: f64 = 2e-6;
const ABS_TOL: f64 = 1e-9;
/// Relative tolerance of an obstructed pair's integral.
pub const OBSTRUCTED_REL_TOL: f64 = 1e-3;
/// Relative tolerance of a point's visible factor: where a mixed
/// sub-triangle's unoccluded factor falls below it (times `F(x -> q)`),
/// its visible fraction is estimated instead of refined.
pub const POINT_REL_TOL: f64 = 1e-4;
/// Deepest refinement (4^depth triangles): unobstructed, obstructed
/// (outer) and of the visibility on the seen polygon (inner).
const MAX_DEPTH: u32 = 12;
pub const MAX_DEPTH_OBSTRUCTED: u32 = 3;
pub const MAX_INNER_DEPTH: u32 = 6;
/// An inner sub-triangle whose unoccluded factor from `x` is above this
/// is split whatever its test points say (a blocker's shadow can fall
/// between them); about three levels on the Cornell room's floor.
pub const MIN_SPLIT_FACTOR: f64 = 2e-3;
/// Obstructed pairs whose coarse factor `F(outer -> inner)` is below this
/// are integrated cheaply (see `Pair::fine`).
pub const FINE_PAIR_FACTOR: f64 = 0.05;

/// The 7 Gauss points and weights (summing to 1) of a triangle.
fn gauss(t: &[DVec3; 3]) -> [(DVec3, f64); 7] {
    let at = |a: f64, b: f64, c: f64| t[0] * a + t[1] * b + t[2] * c;
    let mut out = [(at(1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0), W0); 7];
    let mut k = 1;
    for &(a, b, w) in &ORBITS {
        out[k] = (at(a, b, b), w);
        out[k + 1] = (at(b, a, b), w);
        out[k + 2] = (at(b, b, a), w);
        k += 3;
    }
    out
}

fn split(t: &[DVec3; 3]) -> [[DVec3; 3]; 4] {
    let (m01, m12, m20) = (
        (t[0] + t[1]) / 2.0,
        (t[1] + t[2]) / 2.0,
        (t[2] + t[0]) / 2.0,
    );
    [
        [t[0], m01, m20],
        [m01, t[1], m12],
        [m20, m12, t[2]],
        [m01, m12, m20],
    ]
}

fn tri_area(t: &[DVec3; 3]) -> f64 {
    (t[1] - t[0]).cross(t[2] - t[0]).length() / 2.0
}

/// One polygon, prepared.
#[derive(Debug, Clone)]
pub struct Poly {
    pub vertices: Vec<DVec3>,
    pub normal: DVec3,
    pub area: f64,
    /// Its fan triangles.
    tris: Vec<[DVec3; 3]>,
    /// Inner-rule points of the obstructed case: (point, weight x area).
    inner: Vec<(DVec3, f64)>,
    lo: DVec3,
    hi: DVec3,
}

impl Poly {
    pub fn new(vertices: &[Vec3]) -> Poly {
        let v: Vec<DVec3> = vertices.iter().map(|p| p.as_dvec3()).collect();
        let nn = crate::base::math::newell(vertices);
        let area = nn.length() / 2.0;
        let normal = nn.normalize_or_zero();
        let tris: Vec<[DVec3; 3]> = (1..v.len().saturating_sub(1))
            .map(|k| [v[0], v[k], v[k + 1]])
            .collect();
        let inner = tris
            .iter()
            .flat_map(|t| split(t).into_iter())
            .flat_map(|t| {
                let a = tri_area(&t);
                gauss(&t).into_iter().map(move |(p, w)| (p, w * a))
            })
            .collect();
        let lo = v.iter().fold(DVec3::INFINITY, |a, &b| a.min(b));
        let hi = v.iter().fold(DVec3::NEG_INFINITY, |a, &b| a.max(b));
        Poly {
            vertices: v,
            normal,
            area,
            tris,
            inner,
            lo,
            hi,
        }
    }

    /// Height of `x` above the plane (along the normal).
    fn height(&self, x: DVec3) -> f64 {
        (x - self.vertices[0]).dot(self.normal)
    }

    /// Whether every vertex of `other` lies on or behind this plane.
    fn all_behind(&self, other: &[DVec3], eps: f64) -> bool {
        other.iter().all(|&v| self.height(v) <= eps)
    }
}

/// What integrating one pair needs.
struct Pair<'a> {
    /// Integrated over (the smaller).
    outer: &'a Poly,
    /// Seen (the contour).
    inner: &'a Poly,
    bvh: &'a Bvh,
    obstructed: bool,
    /// Obstructed and large (coarse factor at least [`FINE_PAIR_FACTOR`]):
    /// refined as the module doc says; small obstructed pairs keep the
    /// cheap ratio estimator and one level (a tessellated sphere's 2500
    /// facet pairs would otherwise take minutes).
    fine: bool,
    eps: f64,
}

impl Pair<'_> {
    /// `F(dA_x -> inner)` with visibility.
    fn point(&self, x: DVec3) -> f64 {
        if self.inner.height(x) <= 0.0 {
            return 0.0;
        }
        let f = point_to_polygon_f64(x, self.outer.normal, &self.inner.vertices);
        if !self.obstructed || f == 0.0 {
            return f;
        }
        let (mut seen, mut hidden) = (false, false);
        for &(y, w) in &self.inner.inner {
            if self.kernel(x, y, w) == 0.0 {
                continue;
            }
            if self.visible(x, y) {
                seen = true;
            } else {
                hidden = true;
            }
            if seen && hidden {
                break;
            }
        }
        match (seen, hidden) {
            (_, false) => f,
            (false, true) => 0.0,
            (true, true) if !self.fine => {
                // The ratio estimator: the visible share of the kernel.
                let (mut vis, mut all) = (0.0, 0.0);
                for &(y, w) in &self.inner.inner {
                    let k = self.kernel(x, y, w);
                    if k > 0.0 {
                        all += k;
                        if self.visible(x, y) {
                            vis += k;
                        }
                    }
                }
                if all > 0.0 {
                    f * vis / all
                } else {
                    f
                }
            }
            (true, true) => {
                let tol = POINT_REL_TOL * f;
                self.inner
                    .tris
                    .iter()
                    .map(|t| {
                        let ft = point_to_polygon_f64(x, self.outer.normal, t);
                        self.visible_part(x, t, ft, tol, 0)
                    })
                    .sum()
            }
        }
    }

    /// The kernel `cos cos / r^4 (r^2 folded)` of the ray x -> y, times `w`.
    fn kernel(&self, x: DVec3, y: DVec3, w: f64) -> f64 {
        let d = y - x;
        let r2 = d.length_squared();
        w * d.dot(self.outer.normal).max(0.0) * (-d).dot(self.inner.normal).max(0.0) / (r2 * r2)
    }

    /// Whether the segment x -> y is free (stopping short of both ends).
    fn visible(&self, x: DVec3, y: DVec3) -> bool {
        let d = y - x;
        let t0 = (self.eps / d.length()).min(0.25) as f32;
        !self.bvh.occluded(x.as_vec3(), d.as_vec3(), t0, 1.0 - t0)
    }

    /// The visible part of the factor `ft` from `x` to the triangle `t` of
    /// the inner polygon, by adaptive subdivision (module doc).
    fn visible_part(&self, x: DVec3, t: &[DVec3; 3], ft: f64, tol: f64, depth: u32) -> f64 {
        if ft == 0.0 {
            return 0.0;
        }
        let (mut seen, mut all) = (0.0, 0.0);
        let (mut any_seen, mut any_hidden) = (false, false);
        for (y, w) in gauss(t) {
            let k = self.kernel(x, y, w);
            let v = self.visible(x, y);
            (any_seen, any_hidden) = (any_seen || v, any_hidden || !v);
            all += k;
            if v {
                seen += k;
            }
        }
        let centre = (t[0] + t[1] + t[2]) / 3.0;
        for &c in t {
            let v = self.visible(x, c + (centre - c) * 0.02);
            (any_seen, any_hidden) = (any_seen || v, any_hidden || !v);
        }
        // Below the minimum depth a triangle is split whatever its test
        // points say: a blocker's shadow can fall between them.
        if ft <= MIN_SPLIT_FACTOR || depth >= MAX_INNER_DEPTH {
            if !any_hidden {
                return ft;
            }
            if !any_seen {
                return 0.0;
            }
        }
        if ft <= tol || depth >= MAX_INNER_DEPTH {
            return if all > 0.0 { ft * seen / all } else { ft };
        }
        split(t)
            .iter()
            .map(|k| {
                let fk = point_to_polygon_f64(x, self.outer.normal, k);
                self.visible_part(x, k, fk, tol, depth + 1)
            })
            .sum()
    }

    fn rule(&self, t: &[DVec3; 3]) -> f64 {
        let a = tri_area(t);
        gauss(t)
            .iter()
            .map(|&(p, w)| w * self.point(p))
            .sum::<f64>()
            * a
    }

    /// Adaptive integral over `t` to within `tol`, given its coarse estimate.
    fn adapt(&self, t: &[DVec3; 3], coarse: f64, tol: f64, depth: u32) -> f64 {
        let kids = split(t);
        let fine: [f64; 4] = kids.map(|k| self.rule(&k));
        let sum: f64 = fine.iter().sum();
        let limit = if self.fine {
            MAX_DEPTH_OBSTRUCTED
        } else if self.obstructed {
            1
        } else {
            MAX_DEPTH
        };
        if (sum - coarse).abs() <= tol || depth >= limit {
            return sum;
        }
        kids.iter()
            .zip(fine)
            .map(|(k, c)| self.adapt(k, c, tol / 4.0, depth + 1))
            .sum()
    }

    /// `A_outer F(outer -> inner)`.
    fn integrate(mut self) -> f64 {
        let mut coarse: Vec<f64> = self.outer.tris.iter().map(|t| self.rule(t)).collect();
        let mut total: f64 = coarse.iter().sum();
        if self.obstructed && total >= FINE_PAIR_FACTOR * self.outer.area {
            self.fine = true;
            coarse = self.outer.tris.iter().map(|t| self.rule(t)).collect();
            total = coarse.iter().sum();
        }
        let rel = if self.fine {
            OBSTRUCTED_REL_TOL
        } else {
            REL_TOL
        };
        let tol = rel * total.abs() + ABS_TOL * self.outer.area;
        self.outer
            .tris
            .iter()
            .zip(coarse)
            .map(|(t, c)| {
                let share = tri_area(t) / self.outer.area.max(f64::MIN_POSITIVE);
                self.adapt(t, c, tol * share, 0)
            })
            .sum()
    }
}

/// The products `A_p F_pq` (= `A_q F_qp`) for the given pairs of `polys`,
/// `p < q`; `bvh` holds the triangles of every polygon, with the polygon's
/// index as id, for the obstruction tests.
pub fn pair_products(
    polys: &[Poly],
    bvh: &Bvh,
    pairs: &[(u32, u32)],
    scale: f64,
    progress: &dyn Progress,
) -> Vec<f64> {
    let eps = 1e-6 * scale;
    progress.start("exact view factors", pairs.len() as u64);
    let out = pairs
        .par_iter()
        .map(|&(i, j)| {
            let (p, q) = (&polys[i as usize], &polys[j as usize]);
            let v = pair(p, q, i, j, bvh, eps);
            progress.advance(1);
            v
        })
        .collect();
    progress.finish();
    out
}

fn pair(p: &Poly, q: &Poly, i: u32, j: u32, bvh: &Bvh, eps: f64) -> f64 {
    if p.area <= 0.0
        || q.area <= 0.0
        || p.all_behind(&q.vertices, eps)
        || q.all_behind(&p.vertices, eps)
    {
        return 0.0;
    }
    let obstructed = has_blocker(p, q, i, j, bvh, eps);
    let (outer, inner) = if p.area <= q.area { (p, q) } else { (q, p) };
    Pair {
        outer,
        inner,
        bvh,
        obstructed,
        fine: false,
        eps,
    }
    .integrate()
}

/// Whether any triangle other than `p`'s and `q`'s may lie between them.
fn has_blocker(p: &Poly, q: &Poly, i: u32, j: u32, bvh: &Bvh, eps: f64) -> bool {
    let (lo, hi) = (p.lo.min(q.lo) + eps, p.hi.max(q.hi) - eps);
    let (lo, hi) = (lo.min(hi), hi.max(lo));
    let mut planes = vec![
        Vec4::new(1.0, 0.0, 0.0, -lo.x as f32),
        Vec4::new(-1.0, 0.0, 0.0, hi.x as f32),
        Vec4::new(0.0, 1.0, 0.0, -lo.y as f32),
        Vec4::new(0.0, -1.0, 0.0, hi.y as f32),
        Vec4::new(0.0, 0.0, 1.0, -lo.z as f32),
        Vec4::new(0.0, 0.0, -1.0, hi.z as f32),
    ];
    for s in [p, q] {
        let n = s.normal;
        let d = -n.dot(s.vertices[0]) - eps;
        planes.push(Vec4::new(n.x as f32, n.y as f32, n.z as f32, d as f32));
    }
    let mut ids = Vec::new();
    bvh.cull(&planes, &mut ids);
    ids.iter().any(|&id| id != i && id != j)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_integrates_quintics_exactly() {
        let t = [
            DVec3::ZERO,
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        // int over the triangle of x^5 = 2 * 1 * 2^5 / (6 * 7) ... by the
        // formula int x^a = 2A a! / (a + 2)! x1^a for a vertex at (x1, 0).
        let got: f64 = gauss(&t).iter().map(|(p, w)| w * p.x.powi(5)).sum::<f64>() * tri_area(&t);
        let want = 2.0 * 1.0 * 120.0 / 5040.0 * 32.0;
        assert!((got - want).abs() < 1e-12, "{got} {want}");
    }
}
