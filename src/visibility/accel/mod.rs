//! A bounding-volume hierarchy over triangles for ray casting: binned
//! surface-area-heuristic build (Wald 2007; 16 bins on each of the three
//! axes) of a binary tree, collapsed into
//! a 4-wide tree for traversal; closest-hit and any-hit traversal (nearest
//! child first), Möller-Trumbore intersection four triangles at a time.
//!
//! Layout. The binary SAH tree (leaves of at most `LEAF_SIZE` = 4
//! triangles) is collapsed top-down: each 4-wide node takes the two children
//! of a binary node and repeatedly opens the child of largest surface area
//! until it has four. A `Node4` stores its children's boxes in SoA form,
//! `[lo_x, lo_y, lo_z, hi_x, hi_y, hi_z]` as six `Vec4`s (one lane per child;
//! an empty lane has the inverted box `+inf..-inf`, which no ray enters),
//! and four child references: an inner node's index, or a leaf flag, the
//! leaf's triangle count and the index of its `Tri4`, a packet of the
//! leaf's (up to four) triangles as `v0`, `e1`, `e2` in SoA `Vec4`s. Every
//! leaf is exactly one packet (the build splits coincident centroids at the
//! median rather than making bigger leaves); unused lanes have zero edges,
//! whose zero determinant never hits.
//!
//! Traversal. One SSE slab test per node meets all four child boxes: the
//! ray's sign picks, per axis, which of `lo`/`hi` is the entry plane (so no
//! min/max of the two slab distances is needed), and the per-lane entry and
//! exit distances, clamped to `[t_min, t_far]`, give a hit mask. Hit
//! children are pushed far to near with their entry distances, the nearest
//! is visited next, and a popped entry whose entry distance is past the
//! current nearest hit is dropped. Leaves run one 4-lane Möller-Trumbore.
//!
//! Exactness. Every per-lane operation is the scalar one of the previous
//! binary traversal (`intersect_triangle`, kept as the tests' reference) in
//! the same order (no reciprocal estimates, no fused
//! multiply-add), so each box's entry/exit distances and each triangle's
//! `t, u, v` are bit for bit what the scalar code computes, and a triangle
//! is accepted by the same tests (`t_min < t < t_far`, `0 <= u <= 1`,
//! `v >= 0`, `u + v <= 1`, `|det| >= 1e-20`): queries return the
//! brute-force nearest hit (tests below).
//!
//! Speed (single thread, `/tmp/obtry`: 1M incoherent rays from random free
//! points, and "frustum" bundles of 225 rays in a 0.4 rad cone from surface
//! points; 2-core x86_64, SSE2 only; Mrays/s, the previous binary BVH ->
//! this one, and obvhs 0.4 CWBVH on the same rays for scale):
//!
//! | scene         | tris   | incoherent          | frustum             |
//! |---------------|--------|---------------------|---------------------|
//! | soup          | 1400   | 0.83 -> 2.39 (1.57) | 2.13 -> 3.94 (2.69) |
//! | soup          | 11000  | 0.72 -> 1.96 (1.32) | 1.56 -> 3.07 (2.08) |
//! | soup          | 100000 | 0.40 -> 1.06 (0.69) | 1.08 -> 1.90 (1.18) |
//! | room, 8 sph   | 1356   | 1.62 -> 5.72 (4.66) | 2.98 -> 7.02 (5.67) |
//! | room, 64 sph  | 10764  | 1.58 -> 4.22 (2.67) | 2.43 -> 5.12 (3.15) |
//! | room, 600 sph | 100812 | 0.99 -> 2.20 (1.10) | 1.40 -> 3.27 (1.90) |
//!
//! that is 2.2-3.5x on incoherent and 1.75-2.35x on frustum rays. The 4-wide
//! layout and packet triangle test give about 2x everywhere; the SAH over
//! all three axes (rather than the widest only) adds about 1.5x in the room
//! scenes, little in the soups. On all 66M queries of that benchmark
//! (closest and any hit, two `t` ranges) the answers equal the previous
//! hierarchy's bit for bit. Builds take up to 1.6x as long (46 ms for the
//! 100k-triangle room).
//!
//! The postprocess will cast frustum and primary rays with it; this module
//! knows nothing of radiosity. The queries live here, the build (binned SAH,
//! collapse) in `build.rs`, the tests in `tests.rs`: the three share only
//! the node layout above. Invariants (`tests.rs`): every query returns
//! exactly the brute-force answer; primary rays through pixel centres see the
//! same element as the rasteriser's item buffer.

use crate::base::math::Vec3;
use glam::{BVec4A, Vec4};

/// Triangles per leaf at most (one [`Tri4`] packet).
const LEAF_SIZE: usize = 4;
/// SAH bins per axis.
const BINS: usize = 16;
/// Child reference flag: a leaf (otherwise an inner node's index).
const LEAF: u32 = 1 << 31;
/// A leaf reference's triangle count less one, at this shift (2 bits).
const COUNT_SHIFT: u32 = 29;
/// A leaf reference's packet index.
const INDEX_MASK: u32 = (1 << COUNT_SHIFT) - 1;
/// An empty child lane.
const EMPTY: u32 = u32::MAX;
/// Traversal stack entries kept on the machine stack, for shallow trees and
/// for deeper ones (which need more zeroing per query); deeper still use a
/// heap stack.
const SHORT_STACK: usize = 32;
const STACK: usize = 256;

/// A ray hit: distance along the (unnormalised) direction, the triangle's
/// id and its barycentric coordinates (of vertices 1 and 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub id: u32,
    pub u: f32,
    pub v: f32,
}

/// A triangle as Möller-Trumbore wants it (build-time, and the tests'
/// reference).
#[derive(Debug, Clone, Copy)]
struct Tri {
    v0: Vec3,
    e1: Vec3,
    e2: Vec3,
    id: u32,
}

/// A node of the binary build tree.
#[derive(Debug, Clone, Copy)]
struct Node {
    lo: Vec3,
    hi: Vec3,
    /// Leaf: first triangle; inner: the left child (the right is next to it).
    start: u32,
    /// Triangles in a leaf; 0 for an inner node.
    count: u32,
}

/// A 4-wide node: its children's boxes, one lane each.
#[derive(Debug, Clone, Copy)]
struct Node4 {
    /// `lo_x, lo_y, lo_z, hi_x, hi_y, hi_z`.
    b: [Vec4; 6],
    /// Inner node index, `LEAF | (count - 1) << COUNT_SHIFT | packet`, or
    /// `EMPTY`.
    child: [u32; 4],
}

/// A leaf's triangles, one lane each (`x, y, z` of each vector).
#[derive(Debug, Clone, Copy)]
struct Tri4 {
    v0: [Vec4; 3],
    e1: [Vec4; 3],
    e2: [Vec4; 3],
    id: [u32; 4],
}

/// The hierarchy.
#[derive(Debug, Clone)]
pub struct Bvh {
    /// The root is node 0.
    nodes: Vec<Node4>,
    leaves: Vec<Tri4>,
    /// Most traversal stack entries a query can need.
    stack_need: usize,
}

/// The ray, splatted for the 4-lane tests.
struct Ray4 {
    o: [Vec4; 3],
    d: [Vec4; 3],
    inv: [Vec4; 3],
    /// Per axis, the index into `Node4::b` of the entry plane; the exit
    /// plane is 3 further on, modulo 6.
    near: [usize; 3],
    t_min: Vec4,
}

impl Bvh {
    /// Nodes of the (4-wide) hierarchy.
    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// The nearest hit with `t_min < t < t_max`.
    pub fn intersect(&self, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> Option<Hit> {
        self.traverse::<false>(origin, dir, t_min, t_max)
    }

    /// Appends to `out` the ids of the triangles whose bounds are not wholly
    /// outside the convex volume `{p : n . p + d >= 0}` of `planes` (each
    /// `(n, d)`): the scene culled to a view frustum before z-buffering.
    /// Conservative (bounds, not exact shapes); ids repeat where several
    /// triangles share one.
    pub fn cull(&self, planes: &[Vec4], out: &mut Vec<u32>) {
        if self.leaves.is_empty() {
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
            for k in 0..4 {
                let c = n.child[k];
                if c == EMPTY {
                    continue;
                }
                let lo = Vec3::new(n.b[0][k], n.b[1][k], n.b[2][k]);
                let hi = Vec3::new(n.b[3][k], n.b[4][k], n.b[5][k]);
                if outside(lo, hi) {
                    continue;
                }
                if c & LEAF == 0 {
                    stack.push(c);
                    continue;
                }
                let p = &self.leaves[(c & INDEX_MASK) as usize];
                for l in 0..leaf_count(c) {
                    let lane = |v: &[Vec4; 3]| Vec3::new(v[0][l], v[1][l], v[2][l]);
                    let v0 = lane(&p.v0);
                    let (p1, p2) = (v0 + lane(&p.e1), v0 + lane(&p.e2));
                    if !outside(v0.min(p1).min(p2), v0.max(p1).max(p2)) {
                        out.push(p.id[l]);
                    }
                }
            }
        }
    }

    /// Whether anything is hit with `t_min < t < t_max`.
    pub fn occluded(&self, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> bool {
        self.traverse::<true>(origin, dir, t_min, t_max).is_some()
    }

    fn traverse<const ANY: bool>(&self, o: Vec3, d: Vec3, t_min: f32, t_max: f32) -> Option<Hit> {
        if self.leaves.is_empty() {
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
        let ray = Ray4 {
            o: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
            d: [Vec4::splat(d.x), Vec4::splat(d.y), Vec4::splat(d.z)],
            inv: [Vec4::splat(inv.x), Vec4::splat(inv.y), Vec4::splat(inv.z)],
            near: [
                3 * (inv.x < 0.0) as usize,
                1 + 3 * (inv.y < 0.0) as usize,
                2 + 3 * (inv.z < 0.0) as usize,
            ],
            t_min: Vec4::splat(t_min),
        };
        if self.stack_need <= SHORT_STACK {
            let mut stack = [(0u32, 0f32); SHORT_STACK];
            self.walk::<ANY>(&ray, t_max, &mut stack)
        } else if self.stack_need <= STACK {
            let mut stack = [(0u32, 0f32); STACK];
            self.walk::<ANY>(&ray, t_max, &mut stack)
        } else {
            let mut stack = vec![(0u32, 0f32); self.stack_need];
            self.walk::<ANY>(&ray, t_max, &mut stack)
        }
    }

    #[inline(always)]
    fn walk<const ANY: bool>(
        &self,
        ray: &Ray4,
        t_max: f32,
        stack: &mut [(u32, f32)],
    ) -> Option<Hit> {
        let [nx, ny, nz] = ray.near;
        let (fx, fy, fz) = (nx ^ 3, (ny + 3) % 6, (nz + 3) % 6);
        let [ox, oy, oz] = ray.o;
        let [ix, iy, iz] = ray.inv;
        let mut best: Option<Hit> = None;
        let mut far = t_max;
        let mut sp = 0;
        let mut cur = 0u32;
        loop {
            if cur & LEAF == 0 {
                let n = &self.nodes[cur as usize];
                let t_near = ((n.b[nx] - ox) * ix)
                    .max((n.b[ny] - oy) * iy)
                    .max(((n.b[nz] - oz) * iz).max(ray.t_min));
                let t_far = ((n.b[fx] - ox) * ix)
                    .min((n.b[fy] - oy) * iy)
                    .min(((n.b[fz] - oz) * iz).min(Vec4::splat(far)));
                let mask = t_near.cmple(t_far).bitmask();
                if mask != 0 {
                    cur = descend::<ANY>(n, mask, t_near.to_array(), stack, &mut sp);
                    continue;
                }
            } else {
                let p = &self.leaves[(cur & INDEX_MASK) as usize];
                let (mask, t, u, v) = intersect4(p, ray, far);
                let m = mask.bitmask();
                if m != 0 {
                    let (t, u, v) = (t.to_array(), u.to_array(), v.to_array());
                    let l = nearest_lane(m, &t);
                    far = t[l];
                    best = Some(Hit {
                        t: t[l],
                        id: p.id[l],
                        u: u[l],
                        v: v[l],
                    });
                    if ANY {
                        return best;
                    }
                }
            }
            match pop::<ANY>(stack, &mut sp, far) {
                Some(c) => cur = c,
                None => return best,
            }
        }
    }
}

/// The child of `n` to visit next, of those whose boxes the ray meets
/// (`mask`, at `tn`, not empty), the others pushed onto `stack` far to near
/// (unsorted for an any-hit query): the walk's ordering, apart so the walk
/// reads as a loop.
#[inline(always)]
fn descend<const ANY: bool>(
    n: &Node4,
    mut mask: u32,
    tn: [f32; 4],
    stack: &mut [(u32, f32)],
    sp: &mut usize,
) -> u32 {
    let first = mask.trailing_zeros() as usize;
    mask &= mask - 1;
    if mask == 0 {
        return n.child[first];
    }
    let second = mask.trailing_zeros() as usize;
    mask &= mask - 1;
    let (a, b) = ((n.child[first], tn[first]), (n.child[second], tn[second]));
    if mask == 0 {
        // Two (the commonest): visit the nearer.
        let (near, other) = if ANY || a.1 <= b.1 { (a, b) } else { (b, a) };
        stack[*sp] = other;
        *sp += 1;
        return near.0;
    }
    // Three or four: sort far to near (insertion), push all
    // but the nearest and visit it.
    let mut e = [a, b, (0, 0.0), (0, 0.0)];
    if e[0].1 < e[1].1 {
        e.swap(0, 1);
    }
    let mut k = 2;
    while mask != 0 {
        let l = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        let x = (n.child[l], tn[l]);
        let mut j = k;
        while j > 0 && e[j - 1].1 < x.1 {
            e[j] = e[j - 1];
            j -= 1;
        }
        e[j] = x;
        k += 1;
    }
    // (A fixed-size copy: the third entry may be junk
    // above the new top; `stack_need` leaves room.)
    stack[*sp..*sp + 3].copy_from_slice(&e[..3]);
    *sp += k - 1;
    e[k - 1].0
}

/// The lane of the nearest hit among the lanes `m` (not empty) of a leaf.
#[inline(always)]
fn nearest_lane(mut m: u32, t: &[f32; 4]) -> usize {
    let mut l = m.trailing_zeros() as usize;
    m &= m - 1;
    while m != 0 {
        let k = m.trailing_zeros() as usize;
        m &= m - 1;
        if t[k] < t[l] {
            l = k;
        }
    }
    l
}

/// The next node to visit from `stack`, skipping those entered beyond the
/// nearest hit so far (`far`; an any-hit query skips none); `None` when the
/// walk is done.
#[inline(always)]
fn pop<const ANY: bool>(stack: &[(u32, f32)], sp: &mut usize, far: f32) -> Option<u32> {
    loop {
        if *sp == 0 {
            return None;
        }
        *sp -= 1;
        let (c, t) = stack[*sp];
        if ANY || t <= far {
            return Some(c);
        }
    }
}

fn leaf_count(c: u32) -> usize {
    (((c & !LEAF) >> COUNT_SHIFT) + 1) as usize
}

/// Möller-Trumbore on a packet: the lanes hit with `t_min < t < t_max`, and
/// their `t, u, v`. Each lane's arithmetic is [`intersect_triangle`]'s.
#[inline(always)]
fn intersect4(p: &Tri4, r: &Ray4, t_max: f32) -> (BVec4A, Vec4, Vec4, Vec4) {
    let [dx, dy, dz] = r.d;
    let [e1x, e1y, e1z] = p.e1;
    let [e2x, e2y, e2z] = p.e2;
    // p = d x e2
    let px = dy * e2z - e2y * dz;
    let py = dz * e2x - e2z * dx;
    let pz = dx * e2y - e2x * dy;
    let det = e1x * px + e1y * py + e1z * pz;
    let inv = Vec4::ONE / det;
    let sx = r.o[0] - p.v0[0];
    let sy = r.o[1] - p.v0[1];
    let sz = r.o[2] - p.v0[2];
    let u = (sx * px + sy * py + sz * pz) * inv;
    let ok = det.abs().cmpge(Vec4::splat(1e-20)) & u.cmpge(Vec4::ZERO) & u.cmple(Vec4::ONE);
    // q = s x e1
    let qx = sy * e1z - e1y * sz;
    let qy = sz * e1x - e1z * sx;
    let qz = sx * e1y - e1x * sy;
    let v = (dx * qx + dy * qy + dz * qz) * inv;
    let t = (e2x * qx + e2y * qy + e2z * qz) * inv;
    let ok = ok
        & v.cmpge(Vec4::ZERO)
        & (u + v).cmple(Vec4::ONE)
        & t.cmpgt(r.t_min)
        & t.cmplt(Vec4::splat(t_max));
    (ok, t, u, v)
}

/// The scalar Möller-Trumbore every lane of [`intersect4`] repeats.
#[cfg(test)]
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

mod build;
mod shadow;
pub use shadow::MAX_SHEETS;
#[cfg(test)]
mod tests;
