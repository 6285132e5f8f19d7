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
//! Obstruction. Polygons whose bounds meet the bounds of the pair and
//! that are not entirely behind (or in) the plane of `p` or of `q` are
//! candidate blockers. Without candidates the contour integral is used as
//! it is (exact). With them, the visible factor `F_v(x -> q)` at each
//! integration point is the contour integral of the part of `q` that `x`
//! sees, `q` minus the blockers' projections from `x`
//! ([`super::shadow`]): exact at each point, so the only error left is the
//! outer quadrature's. `F_v` has kinks along the penumbrae (and the pair
//! is often small), so the outer integral of a pair with candidates is
//! refined globally: each triangle's error estimate is the change its
//! split into four makes, and the triangle with the largest is split next
//! until their sum is below [`OBSTRUCTED_REL_TOL`] of the pair's product
//! plus [`OBSTRUCTED_ABS_TOL`] of the smaller polygon's area, or [`OBSTRUCTED_BUDGET`] rule evaluations,
//! or [`MAX_DEPTH`] levels. (A local, area-shared tolerance, as for the
//! smooth unobstructed integrand, would demand far deeper refinement along
//! a kink line than its share of the error needs.)
//!
//! Measured against an independent Monte Carlo estimate with obstruction
//! (`tests/data/viewfactors/make_mc_reference.py`) in `tests/viewfactors_mc.rs`.
//!
//! Surfaces are one-sided (front faces emit and receive). Work is spread
//! over all cores by pair; sums are taken in a fixed order (deterministic).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use rayon::prelude::*;

use super::shadow::Target;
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
/// Relative tolerance of an obstructed pair's integral (the sum of its
/// triangles' error estimates): a tenth of the 0.1 % the mode promises.
pub const OBSTRUCTED_REL_TOL: f64 = 1e-4;
/// The absolute floor of an obstructed pair's error, as a share of the
/// outer (smaller) polygon's area: a polygon's products with all others
/// sum to its area, so pairs far below the row's scale (a tessellated
/// sphere's facets, each hidden in part by an inner sphere) stop at a
/// hundred-thousandth of the row instead of a ten-thousandth of their own
/// small value, which took the concentric-spheres case 8 min of CPU.
pub const OBSTRUCTED_ABS_TOL: f64 = 1e-5;
/// The most rule evaluations (7 points each) an obstructed pair may take
/// before its refinement stops where it stands.
pub const OBSTRUCTED_BUDGET: usize = 40_000;
/// Deepest refinement (4^depth triangles).
pub const MAX_DEPTH: u32 = 12;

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
    /// Itself when convex, else its fan triangles: its parts as a blocker.
    convex: Vec<Vec<DVec3>>,
    /// Itself as the seen polygon of an obstructed pair.
    target: Target,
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
        let convex = if is_convex(&v, normal) {
            vec![v.clone()]
        } else {
            tris.iter().map(|t| t.to_vec()).collect()
        };
        let target = Target::new(&v, normal);
        let lo = v.iter().fold(DVec3::INFINITY, |a, &b| a.min(b));
        let hi = v.iter().fold(DVec3::NEG_INFINITY, |a, &b| a.max(b));
        Poly {
            vertices: v,
            normal,
            area,
            tris,
            convex,
            target,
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

/// Whether a planar polygon turns the same way at every corner.
fn is_convex(v: &[DVec3], normal: DVec3) -> bool {
    let m = v.len();
    (0..m).all(|i| {
        let (a, b, c) = (v[i], v[(i + 1) % m], v[(i + 2) % m]);
        (b - a).cross(c - b).dot(normal) >= 0.0
    })
}

/// What integrating one pair needs.
struct Pair<'a> {
    /// Integrated over (the smaller).
    outer: &'a Poly,
    /// Seen (the contour).
    inner: &'a Poly,
    /// Convex parts of the candidate blockers (empty: unobstructed).
    blockers: Vec<Vec<DVec3>>,
    eps: f64,
}

/// A triangle of an obstructed pair's outer refinement: its four
/// children's rule values, and the change they make (its error estimate).
struct Cell {
    t: [DVec3; 3],
    depth: u32,
    kids: [f64; 4],
    err: f64,
}

impl PartialEq for Cell {
    fn eq(&self, other: &Self) -> bool {
        self.err.total_cmp(&other.err) == Ordering::Equal
    }
}
impl Eq for Cell {}
impl PartialOrd for Cell {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Cell {
    fn cmp(&self, other: &Self) -> Ordering {
        self.err.total_cmp(&other.err)
    }
}

impl Pair<'_> {
    /// `F(dA_x -> inner)` with visibility.
    fn point(&self, x: DVec3) -> f64 {
        if self.inner.height(x) <= 0.0 {
            return 0.0;
        }
        let n = self.outer.normal;
        let f = point_to_polygon_f64(x, n, &self.inner.vertices);
        if self.blockers.is_empty() || f == 0.0 {
            return f;
        }
        match self
            .inner
            .target
            .visible_pieces(x, n, &self.blockers, self.eps)
        {
            None => f,
            Some(pieces) => pieces.iter().map(|p| point_to_polygon_f64(x, n, p)).sum(),
        }
    }

    fn rule(&self, t: &[DVec3; 3]) -> f64 {
        let a = tri_area(t);
        gauss(t)
            .iter()
            .map(|&(p, w)| w * self.point(p))
            .sum::<f64>()
            * a
    }

    /// Adaptive integral over `t` to within `tol`, given its coarse
    /// estimate (unobstructed pairs: a smooth integrand).
    fn adapt(&self, t: &[DVec3; 3], coarse: f64, tol: f64, depth: u32) -> f64 {
        let kids = split(t);
        let fine: [f64; 4] = kids.map(|k| self.rule(&k));
        let sum: f64 = fine.iter().sum();
        if (sum - coarse).abs() <= tol || depth >= MAX_DEPTH {
            return sum;
        }
        kids.iter()
            .zip(fine)
            .map(|(k, c)| self.adapt(k, c, tol / 4.0, depth + 1))
            .sum()
    }

    fn cell(&self, t: [DVec3; 3], coarse: f64, depth: u32) -> Cell {
        let kids = split(&t).map(|k| self.rule(&k));
        let err = (kids.iter().sum::<f64>() - coarse).abs();
        Cell {
            t,
            depth,
            kids,
            err,
        }
    }

    /// The obstructed pair's integral by global refinement (module doc):
    /// (value, the sum of the leaves' error estimates, converged).
    fn refine_globally(&self) -> (f64, f64, bool) {
        let mut heap: BinaryHeap<Cell> = self
            .outer
            .tris
            .iter()
            .map(|t| self.cell(*t, self.rule(t), 0))
            .collect();
        let mut rules = heap.len() * 5;
        let mut done: Vec<Cell> = Vec::new();
        let value = |h: &BinaryHeap<Cell>, d: &[Cell]| -> f64 {
            h.iter().chain(d).map(|c| c.kids.iter().sum::<f64>()).sum()
        };
        let mut total = value(&heap, &done);
        let mut err: f64 = heap.iter().map(|c| c.err).sum();
        loop {
            let tol = OBSTRUCTED_REL_TOL * total.abs() + OBSTRUCTED_ABS_TOL * self.outer.area;
            if err <= tol {
                break;
            }
            if rules >= OBSTRUCTED_BUDGET {
                let err = heap.iter().chain(&done).map(|c| c.err).sum();
                return (value(&heap, &done), err, false);
            }
            let Some(c) = heap.pop() else { break };
            if c.depth >= MAX_DEPTH {
                done.push(c);
                if heap.is_empty() {
                    break;
                }
                continue;
            }
            err -= c.err;
            total -= c.kids.iter().sum::<f64>();
            for (k, v) in split(&c.t).into_iter().zip(c.kids) {
                let kid = self.cell(k, v, c.depth + 1);
                err += kid.err;
                total += kid.kids.iter().sum::<f64>();
                heap.push(kid);
            }
            rules += 16;
        }
        let err: f64 = heap.iter().chain(&done).map(|c| c.err).sum();
        let tol = OBSTRUCTED_REL_TOL * total.abs() + OBSTRUCTED_ABS_TOL * self.outer.area;
        (value(&heap, &done), err, err <= tol)
    }

    /// `A_outer F(outer -> inner)`: (value, error estimate, converged).
    fn integrate(self) -> (f64, f64, bool) {
        if !self.blockers.is_empty() {
            return self.refine_globally();
        }
        let coarse: Vec<f64> = self.outer.tris.iter().map(|t| self.rule(t)).collect();
        let total: f64 = coarse.iter().sum();
        let tol = REL_TOL * total.abs() + ABS_TOL * self.outer.area;
        let v = self
            .outer
            .tris
            .iter()
            .zip(coarse)
            .map(|(t, c)| {
                let share = tri_area(t) / self.outer.area.max(f64::MIN_POSITIVE);
                self.adapt(t, c, tol * share, 0)
            })
            .sum();
        (v, tol, true)
    }
}

/// One pair's product `A_p F_pq`, the estimate of its error, and whether
/// the refinement met its tolerance within its budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairProduct {
    pub value: f64,
    pub error: f64,
    pub converged: bool,
}

/// The products `A_p F_pq` (= `A_q F_qp`) for the given pairs of `polys`,
/// `p < q`; `bvh` holds the triangles of every polygon, with the polygon's
/// index as id, for finding the candidate blockers.
pub fn pair_products(
    polys: &[Poly],
    bvh: &Bvh,
    pairs: &[(u32, u32)],
    scale: f64,
    progress: &dyn Progress,
) -> Vec<PairProduct> {
    let eps = 1e-6 * scale;
    progress.start("exact view factors", pairs.len() as u64);
    let out = pairs
        .par_iter()
        .map(|&(i, j)| {
            let v = pair(polys, i, j, bvh, eps);
            progress.advance(1);
            v
        })
        .collect();
    progress.finish();
    out
}

fn pair(polys: &[Poly], i: u32, j: u32, bvh: &Bvh, eps: f64) -> PairProduct {
    let (p, q) = (&polys[i as usize], &polys[j as usize]);
    if p.area <= 0.0
        || q.area <= 0.0
        || p.all_behind(&q.vertices, eps)
        || q.all_behind(&p.vertices, eps)
    {
        return PairProduct {
            value: 0.0,
            error: 0.0,
            converged: true,
        };
    }
    let blockers = candidate_blockers(p, q, i, j, bvh, eps)
        .into_iter()
        .flat_map(|k| polys[k as usize].convex.iter().cloned())
        .collect();
    let (outer, inner) = if p.area <= q.area { (p, q) } else { (q, p) };
    let (value, error, converged) = Pair {
        outer,
        inner,
        blockers,
        eps,
    }
    .integrate();
    PairProduct {
        value,
        error,
        converged,
    }
}

/// The polygons other than `p` and `q` that may lie between them (sorted).
fn candidate_blockers(p: &Poly, q: &Poly, i: u32, j: u32, bvh: &Bvh, eps: f64) -> Vec<u32> {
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
    ids.retain(|&id| id != i && id != j);
    ids.sort_unstable();
    ids.dedup();
    ids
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
