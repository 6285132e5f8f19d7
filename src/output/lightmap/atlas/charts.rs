//! Charting: which surfaces share one chart, and the direction each chart
//! is projected along.
//!
//! A chart grows from its largest surface over neighbours (surfaces with
//! two element corners at one place: welded or not, since real models such
//! as Sibenik's mouldings repeat their vertices per face) of its material
//! whose normal lies within [`MAX_ANGLE`] of the seed's, largest neighbours first, as long
//! as its elements projected along the seed's normal do not overlap one
//! another. The chart is then unfolded by that orthographic projection
//! (`atlas::frames`): exact on the flat parts, and on a tilted element a
//! shortening by cos(angle) across the tilt only, so the texel stretch is
//! bounded: a chart's texel area over its 3D area times the density
//! squared lies in [cos [`MAX_ANGLE`], 1] (tested in `tests/lightmap.rs`).
//! This is the height-field case of xatlas's chart growing (normal
//! deviation as the cost, Sander et al. 2002's planarity), without its
//! LSCM step: a developable surface bent further (a column's whole round)
//! is cut where it leaves the cone.

use std::collections::HashMap;

use crate::base::math::Vec3;
use crate::mesh::Mesh;

/// The largest angle (radians) between a chart's surfaces and its seed:
/// 20 degrees, so texels keep at least cos 20 = 0.940 of their area. (At
/// 25 degrees Sibenik's fill was 0.499 at 2048, but a coarse sphere's
/// facets, 22.5 degrees apart, joined into bands that pack worse than
/// single facets: 0.661 against 0.705.)
pub const MAX_ANGLE: f32 = 20.0 * std::f32::consts::PI / 180.0;

/// One chart's surfaces (ascending) and the direction they are projected
/// along.
#[derive(Debug, Clone)]
pub(super) struct Group {
    pub surfaces: Vec<u32>,
    pub normal: Vec3,
}

/// Projected triangles of a growing chart, binned on a grid for the
/// overlap test.
struct Footprint {
    u: Vec3,
    v: Vec3,
    cell: f32,
    grid: HashMap<(i32, i32), Vec<u32>>,
    tris: Vec<[[f32; 2]; 3]>,
}

impl Footprint {
    fn new(normal: Vec3, cell: f32) -> Footprint {
        let u = normal.any_orthonormal_vector();
        Footprint {
            u,
            v: normal.cross(u),
            cell,
            grid: HashMap::new(),
            tris: Vec::new(),
        }
    }

    fn project(&self, p: Vec3) -> [f32; 2] {
        [p.dot(self.u), p.dot(self.v)]
    }

    fn cells(&self, t: &[[f32; 2]; 3]) -> impl Iterator<Item = (i32, i32)> {
        let lo = |a: usize| t.iter().map(|p| p[a]).fold(f32::INFINITY, f32::min);
        let hi = |a: usize| t.iter().map(|p| p[a]).fold(f32::NEG_INFINITY, f32::max);
        let c = |x: f32| (x / self.cell).floor() as i32;
        let (x0, x1, y0, y1) = (c(lo(0)), c(hi(0)), c(lo(1)), c(hi(1)));
        // A triangle far larger than a cell is binned coarsely (clamped), so
        // a huge floor costs no more than 64 x 64 cells.
        let (x1, y1) = (x1.min(x0 + 63), y1.min(y0 + 63));
        (y0..=y1).flat_map(move |y| (x0..=x1).map(move |x| (x, y)))
    }

    /// Whether any of `tris` overlaps one already in (interiors meeting).
    fn overlaps(&self, tris: &[[[f32; 2]; 3]]) -> bool {
        tris.iter().any(|t| {
            self.cells(t).any(|k| {
                self.grid
                    .get(&k)
                    .is_some_and(|list| list.iter().any(|&i| overlap(&self.tris[i as usize], t)))
            })
        })
    }

    fn add(&mut self, tris: Vec<[[f32; 2]; 3]>) {
        for t in tris {
            let i = self.tris.len() as u32;
            let cells: Vec<(i32, i32)> = self.cells(&t).collect();
            for k in cells {
                self.grid.entry(k).or_default().push(i);
            }
            self.tris.push(t);
        }
    }
}

/// Whether two 2D triangles' interiors meet (separating axes, with a
/// margin of 1e-4 of their size so triangles sharing an edge or a corner
/// do not count).
fn overlap(a: &[[f32; 2]; 3], b: &[[f32; 2]; 3]) -> bool {
    let size = a
        .iter()
        .chain(b)
        .flat_map(|p| p.iter())
        .fold(0f32, |m, &x| m.max(x.abs()))
        .max(1e-30);
    let extent = |t: &[[f32; 2]; 3]| {
        let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
        for p in t {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        hi[0] - lo[0] + hi[1] - lo[1]
    };
    let margin = 1e-4 * extent(a).min(extent(b)).max(1e-7 * size);
    for t in [a, b] {
        for i in 0..3 {
            let (p, q) = (t[i], t[(i + 1) % 3]);
            let n = [q[1] - p[1], p[0] - q[0]];
            let len = (n[0] * n[0] + n[1] * n[1]).sqrt();
            if len == 0.0 {
                continue;
            }
            let proj = |t: &[[f32; 2]; 3]| {
                t.iter()
                    .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), r| {
                        let d = (r[0] * n[0] + r[1] * n[1]) / len;
                        (lo.min(d), hi.max(d))
                    })
            };
            let ((a0, a1), (b0, b1)) = (proj(a), proj(b));
            if a1 <= b0 + margin || b1 <= a0 + margin {
                return false;
            }
        }
    }
    true
}

/// The charts of `mesh`'s surfaces with elements (`elements[s]` lists
/// surface `s`'s), in the order of their seeds (largest first).
pub(super) fn grow(mesh: &Mesh, elements: &[Vec<usize>]) -> Vec<Group> {
    let n = mesh.surfaces().len();
    let neighbours = neighbours(mesh, elements);
    let area = |s: usize| -> f64 {
        let r = mesh.surfaces()[s].patches.clone();
        mesh.patches()[r.start as usize..r.end as usize]
            .iter()
            .map(|p| p.area)
            .sum()
    };
    let areas: Vec<f64> = (0..n).map(area).collect();
    let mut order: Vec<usize> = (0..n).filter(|&s| !elements[s].is_empty()).collect();
    order.sort_by(|&a, &b| areas[b].total_cmp(&areas[a]).then(a.cmp(&b)));
    let cos_max = MAX_ANGLE.cos();
    let cell = mesh.diagonal() / 256.0;
    let mut chart_of = vec![u32::MAX; n];
    let mut rejected = vec![u32::MAX; n];
    let mut groups = Vec::new();
    for &seed in &order {
        if chart_of[seed] != u32::MAX {
            continue;
        }
        let id = groups.len() as u32;
        let (normal, material) = (mesh.surfaces()[seed].normal, mesh.surfaces()[seed].material);
        let mut foot = Footprint::new(normal, cell);
        let tris = |foot: &Footprint, s: usize| -> Vec<[[f32; 2]; 3]> {
            let mut out = Vec::new();
            for &e in &elements[s] {
                let (c, k) = mesh.element_corners(e);
                let p: Vec<[f32; 2]> = c[..k].iter().map(|&q| foot.project(q)).collect();
                for j in 1..k - 1 {
                    out.push([p[0], p[j], p[j + 1]]);
                }
            }
            out
        };
        let first = tris(&foot, seed);
        foot.add(first);
        chart_of[seed] = id;
        let mut members = vec![seed as u32];
        // Largest candidate first: a frontier sorted by area.
        let mut frontier: Vec<usize> = Vec::new();
        let push = |frontier: &mut Vec<usize>, s: usize, chart_of: &[u32]| {
            for &t in &neighbours[s] {
                let t = t as usize;
                if chart_of[t] == u32::MAX && !frontier.contains(&t) {
                    frontier.push(t);
                }
            }
        };
        push(&mut frontier, seed, &chart_of);

        while let Some(k) = (0..frontier.len()).max_by(|&a, &b| {
            areas[frontier[a]]
                .total_cmp(&areas[frontier[b]])
                .then(frontier[b].cmp(&frontier[a]))
        }) {
            let s = frontier.swap_remove(k);
            if chart_of[s] != u32::MAX || rejected[s] == id {
                continue;
            }
            let sf = &mesh.surfaces()[s];
            // A material's edge is an edge of the light (L / kd, emission):
            // one chart would filter one side's texels into the other's.
            if sf.normal.dot(normal) < cos_max || sf.material != material {
                rejected[s] = id;
                continue;
            }
            let t = tris(&foot, s);
            if foot.overlaps(&t) {
                rejected[s] = id;
                continue;
            }
            foot.add(t);
            chart_of[s] = id;
            members.push(s as u32);
            push(&mut frontier, s, &chart_of);
        }
        members.sort_unstable();
        groups.push(Group {
            surfaces: members,
            normal,
        });
    }
    groups
}

/// Each surface's neighbours: the surfaces with which it has two element
/// corners at one place (to 1e-6 of the scene's diagonal), ascending.
fn neighbours(mesh: &Mesh, elements: &[Vec<usize>]) -> Vec<Vec<u32>> {
    let q = 1e6 / mesh.diagonal().max(f32::MIN_POSITIVE);
    let mut at: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    for (s, list) in elements.iter().enumerate() {
        for &e in list {
            let (c, k) = mesh.element_corners(e);
            for p in &c[..k] {
                let key = [p.x, p.y, p.z].map(|x| (x * q).round() as i64);
                let users = at.entry(key).or_default();
                if users.last() != Some(&(s as u32)) && !users.contains(&(s as u32)) {
                    users.push(s as u32);
                }
            }
        }
    }
    let mut shared: HashMap<(u32, u32), u32> = HashMap::new();
    for users in at.values() {
        for (i, &a) in users.iter().enumerate() {
            for &b in &users[i + 1..] {
                *shared.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
    }
    let mut out = vec![Vec::new(); elements.len()];
    let mut pairs: Vec<(u32, u32)> = shared
        .into_iter()
        .filter(|&(_, k)| k >= 2)
        .map(|(p, _)| p)
        .collect();
    pairs.sort_unstable();
    for (a, b) in pairs {
        out[a as usize].push(b);
        out[b as usize].push(a);
    }
    for list in &mut out {
        list.sort_unstable();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Triangles sharing an edge do not overlap; one inside another and
    /// two crossing do.
    #[test]
    fn overlap_counts_interiors_only() {
        let a = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        let b = [[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert!(!overlap(&a, &b));
        let inner = [[0.1, 0.1], [0.3, 0.1], [0.1, 0.3]];
        assert!(overlap(&a, &inner));
        let crossing = [[0.4, -0.5], [0.6, -0.5], [0.5, 2.0]];
        assert!(overlap(&a, &crossing));
        let apart = [[2.0, 0.0], [3.0, 0.0], [2.0, 1.0]];
        assert!(!overlap(&a, &apart));
    }
}
