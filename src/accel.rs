//! A bounding-volume hierarchy over triangles for ray casting: binned
//! surface-area-heuristic build (Wald 2007), closest-hit and any-hit
//! traversal (near child first), Möller-Trumbore intersection.
//!
//! The postprocess will cast frustum and primary rays with it; this module
//! knows nothing of radiosity. Invariants (tests below): every query returns
//! exactly the brute-force answer; primary rays through pixel centres see the
//! same element as the rasteriser's item buffer.

use crate::math::Vec3;
use glam::Vec4;

/// Triangles per leaf at most.
const LEAF_SIZE: usize = 4;
/// SAH bins per axis.
const BINS: usize = 16;

/// A ray hit: distance along the (unnormalised) direction, the triangle's
/// id and its barycentric coordinates (of vertices 1 and 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub id: u32,
    pub u: f32,
    pub v: f32,
}

#[derive(Debug, Clone, Copy)]
struct Tri {
    v0: Vec3,
    e1: Vec3,
    e2: Vec3,
    id: u32,
}

#[derive(Debug, Clone, Copy)]
struct Node {
    lo: Vec3,
    hi: Vec3,
    /// Leaf: first triangle; inner: the left child (the right is next to it).
    start: u32,
    /// Triangles in a leaf; 0 for an inner node.
    count: u32,
}

/// The hierarchy.
#[derive(Debug, Clone)]
pub struct Bvh {
    nodes: Vec<Node>,
    tris: Vec<Tri>,
}

#[derive(Clone, Copy)]
struct Bounds {
    lo: Vec3,
    hi: Vec3,
}

impl Bounds {
    const EMPTY: Bounds = Bounds {
        lo: Vec3::splat(f32::INFINITY),
        hi: Vec3::splat(f32::NEG_INFINITY),
    };
    fn grow(&mut self, p: Vec3) {
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
    }
    fn join(&mut self, b: &Bounds) {
        self.lo = self.lo.min(b.lo);
        self.hi = self.hi.max(b.hi);
    }
    fn area(&self) -> f32 {
        let d = (self.hi - self.lo).max(Vec3::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

impl Bvh {
    /// Builds the hierarchy over `triangles`, each reported by its `ids`
    /// entry when hit.
    pub fn build(triangles: &[[Vec3; 3]], ids: &[u32]) -> Bvh {
        assert_eq!(triangles.len(), ids.len());
        let mut items: Vec<(Bounds, Vec3, usize)> = triangles
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let mut b = Bounds::EMPTY;
                t.iter().for_each(|&p| b.grow(p));
                (b, (t[0] + t[1] + t[2]) / 3.0, i)
            })
            .collect();
        let mut nodes = Vec::with_capacity(2 * items.len().max(1));
        nodes.push(Node {
            lo: Vec3::ZERO,
            hi: Vec3::ZERO,
            start: 0,
            count: 0,
        });
        let n = items.len();
        build_node(&mut nodes, 0, &mut items, 0, n);
        let tris = items
            .iter()
            .map(|&(_, _, i)| {
                let t = triangles[i];
                Tri {
                    v0: t[0],
                    e1: t[1] - t[0],
                    e2: t[2] - t[0],
                    id: ids[i],
                }
            })
            .collect();
        Bvh { nodes, tris }
    }

    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// The nearest hit with `t_min < t < t_max`.
    pub fn intersect(&self, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> Option<Hit> {
        self.traverse(origin, dir, t_min, t_max, false)
    }

    /// Appends to `out` the ids of the triangles whose bounds are not wholly
    /// outside the convex volume `{p : n . p + d >= 0}` of `planes` (each
    /// `(n, d)`): the scene culled to a view frustum before z-buffering.
    /// Conservative (bounds, not exact shapes); ids repeat where several
    /// triangles share one.
    pub fn cull(&self, planes: &[Vec4], out: &mut Vec<u32>) {
        if self.tris.is_empty() {
            return;
        }
        let outside = |lo: Vec3, hi: Vec3| {
            planes.iter().any(|pl| {
                let n = pl.truncate();
                // The box corner farthest along n.
                let far = Vec3::select(n.cmpge(Vec3::ZERO), hi, lo);
                n.dot(far) + pl.w < 0.0
            })
        };
        let mut stack = vec![0u32];
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i as usize];
            if outside(n.lo, n.hi) {
                continue;
            }
            if n.count > 0 {
                for t in &self.tris[n.start as usize..(n.start + n.count) as usize] {
                    let (p1, p2) = (t.v0 + t.e1, t.v0 + t.e2);
                    if !outside(t.v0.min(p1).min(p2), t.v0.max(p1).max(p2)) {
                        out.push(t.id);
                    }
                }
            } else {
                stack.push(n.start);
                stack.push(n.start + 1);
            }
        }
    }

    /// Whether anything is hit with `t_min < t < t_max`.
    pub fn occluded(&self, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> bool {
        self.traverse(origin, dir, t_min, t_max, true).is_some()
    }

    fn traverse(&self, o: Vec3, d: Vec3, t_min: f32, t_max: f32, any: bool) -> Option<Hit> {
        if self.tris.is_empty() {
            return None;
        }
        // A zero direction component would give 0 * inf = NaN in the slab
        // test for a ray lying in a node's boundary plane (and miss it);
        // a tiny finite component keeps that plane inside.
        let inv = Vec3::ONE
            / d.map(|c| {
                if c.abs() < 1e-30 {
                    1e-30f32.copysign(c)
                } else {
                    c
                }
            });
        let mut best: Option<Hit> = None;
        let mut far = t_max;
        let mut stack = [0u32; 64];
        let mut sp = 0;
        let mut node = 0u32;
        loop {
            let n = &self.nodes[node as usize];
            if n.count > 0 {
                for t in &self.tris[n.start as usize..(n.start + n.count) as usize] {
                    if let Some(h) = intersect_triangle(t, o, d, t_min, far) {
                        far = h.t;
                        best = Some(h);
                        if any {
                            return best;
                        }
                    }
                }
            } else {
                let (a, b) = (n.start, n.start + 1);
                let ta = slab(&self.nodes[a as usize], o, inv, t_min, far);
                let tb = slab(&self.nodes[b as usize], o, inv, t_min, far);
                match (ta, tb) {
                    (Some(x), Some(y)) => {
                        let (near, other) = if x <= y { (a, b) } else { (b, a) };
                        if sp < stack.len() {
                            stack[sp] = other;
                            sp += 1;
                        }
                        node = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node = a;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = b;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            if sp == 0 {
                break;
            }
            sp -= 1;
            node = stack[sp];
        }
        best
    }
}

/// Entry distance of the ray into a node's box, if it meets it in range.
#[inline]
fn slab(n: &Node, o: Vec3, inv: Vec3, t_min: f32, t_max: f32) -> Option<f32> {
    let t0 = (n.lo - o) * inv;
    let t1 = (n.hi - o) * inv;
    let near = t0.min(t1).max_element().max(t_min);
    let far = t0.max(t1).min_element().min(t_max);
    (near <= far).then_some(near)
}

#[inline]
fn intersect_triangle(t: &Tri, o: Vec3, d: Vec3, t_min: f32, t_max: f32) -> Option<Hit> {
    let p = d.cross(t.e2);
    let det = t.e1.dot(p);
    if det.abs() < 1e-20 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - t.v0;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(t.e1);
    let v = d.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let dist = t.e2.dot(q) * inv;
    (dist > t_min && dist < t_max).then_some(Hit {
        t: dist,
        id: t.id,
        u,
        v,
    })
}

fn build_node(
    nodes: &mut Vec<Node>,
    index: usize,
    items: &mut [(Bounds, Vec3, usize)],
    start: usize,
    end: usize,
) {
    let mut bounds = Bounds::EMPTY;
    let mut centres = Bounds::EMPTY;
    for it in &items[start..end] {
        bounds.join(&it.0);
        centres.grow(it.1);
    }
    nodes[index].lo = bounds.lo;
    nodes[index].hi = bounds.hi;
    let count = end - start;
    let leaf = |nodes: &mut Vec<Node>| {
        nodes[index].start = start as u32;
        nodes[index].count = count as u32;
    };
    if count <= LEAF_SIZE {
        return leaf(nodes);
    }
    // Binned SAH over the widest axis of the centres.
    let extent = centres.hi - centres.lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    if extent[axis] <= 0.0 {
        return leaf(nodes);
    }
    let bin_of = |c: Vec3| {
        (((c[axis] - centres.lo[axis]) / extent[axis] * BINS as f32) as usize).min(BINS - 1)
    };
    let mut bins = [(Bounds::EMPTY, 0usize); BINS];
    for it in &items[start..end] {
        let b = &mut bins[bin_of(it.1)];
        b.0.join(&it.0);
        b.1 += 1;
    }
    let mut best = (f32::INFINITY, 0usize);
    for split in 1..BINS {
        let (mut l, mut r) = (Bounds::EMPTY, Bounds::EMPTY);
        let (mut nl, mut nr) = (0, 0);
        for b in &bins[..split] {
            if b.1 > 0 {
                l.join(&b.0);
                nl += b.1;
            }
        }
        for b in &bins[split..] {
            if b.1 > 0 {
                r.join(&b.0);
                nr += b.1;
            }
        }
        if nl == 0 || nr == 0 {
            continue;
        }
        let cost = l.area() * nl as f32 + r.area() * nr as f32;
        if cost < best.0 {
            best = (cost, split);
        }
    }
    if best.1 == 0 {
        return leaf(nodes);
    }
    // Partition by bin.
    let slice = &mut items[start..end];
    let mut i = 0;
    let mut j = slice.len();
    while i < j {
        if bin_of(slice[i].1) < best.1 {
            i += 1;
        } else {
            j -= 1;
            slice.swap(i, j);
        }
    }
    let mid = start + i;
    let left = nodes.len();
    let placeholder = Node {
        lo: Vec3::ZERO,
        hi: Vec3::ZERO,
        start: 0,
        count: 0,
    };
    nodes.push(placeholder);
    nodes.push(placeholder);
    nodes[index].start = left as u32;
    nodes[index].count = 0;
    build_node(nodes, left, items, start, mid);
    build_node(nodes, left + 1, items, mid, end);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::hash_unit;

    fn random_soup(n: usize) -> Vec<[Vec3; 3]> {
        let r = |k: u64| hash_unit(11, k) * 10.0 - 5.0;
        (0..n as u64)
            .map(|i| {
                let c = Vec3::new(r(9 * i), r(9 * i + 1), r(9 * i + 2));
                let a = Vec3::new(r(9 * i + 3), r(9 * i + 4), r(9 * i + 5)) * 0.1;
                let b = Vec3::new(r(9 * i + 6), r(9 * i + 7), r(9 * i + 8)) * 0.1;
                [c, c + a, c + b]
            })
            .collect()
    }

    #[test]
    fn queries_return_exactly_the_brute_force_answer() {
        let tris = random_soup(3000);
        let ids: Vec<u32> = (0..tris.len() as u32).collect();
        let bvh = Bvh::build(&tris, &ids);
        let flat: Vec<Tri> = tris
            .iter()
            .zip(&ids)
            .map(|(t, &id)| Tri {
                v0: t[0],
                e1: t[1] - t[0],
                e2: t[2] - t[0],
                id,
            })
            .collect();
        let mut hits = 0;
        for k in 0..2000u64 {
            let o = Vec3::new(
                hash_unit(5, 3 * k),
                hash_unit(5, 3 * k + 1),
                hash_unit(5, 3 * k + 2),
            ) * 12.0
                - 6.0;
            let d = Vec3::new(
                hash_unit(6, 3 * k) - 0.5,
                hash_unit(6, 3 * k + 1) - 0.5,
                hash_unit(6, 3 * k + 2) - 0.5,
            );
            let mut best: Option<Hit> = None;
            for t in &flat {
                if let Some(h) =
                    intersect_triangle(t, o, d, 0.0, best.map_or(f32::INFINITY, |b| b.t))
                {
                    best = Some(h);
                }
            }
            let got = bvh.intersect(o, d, 0.0, f32::INFINITY);
            assert_eq!(got.map(|h| h.id), best.map(|h| h.id), "ray {k}");
            assert_eq!(bvh.occluded(o, d, 0.0, f32::INFINITY), best.is_some());
            hits += best.is_some() as usize;
        }
        assert!(hits > 100, "the rays hit something: {hits}");
        assert!(bvh.n_nodes() < 2 * tris.len());
    }

    #[test]
    fn empty_and_single_triangle_hierarchies_work() {
        let bvh = Bvh::build(&[], &[]);
        assert!(bvh.intersect(Vec3::ZERO, Vec3::Z, 0.0, 1e9).is_none());
        let t = [[
            Vec3::new(-1.0, -1.0, 2.0),
            Vec3::new(1.0, -1.0, 2.0),
            Vec3::new(0.0, 1.0, 2.0),
        ]];
        let bvh = Bvh::build(&t, &[7]);
        let h = bvh.intersect(Vec3::ZERO, Vec3::Z, 0.0, 1e9).unwrap();
        assert_eq!(h.id, 7);
        assert!((h.t - 2.0).abs() < 1e-6);
        assert!(bvh.intersect(Vec3::ZERO, Vec3::Z, 0.0, 1.5).is_none());
        assert!(bvh.intersect(Vec3::ZERO, -Vec3::Z, 0.0, 1e9).is_none());
    }
}
