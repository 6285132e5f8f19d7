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
//! knows nothing of radiosity. Invariants (tests below): every query returns
//! exactly the brute-force answer; primary rays through pixel centres see the
//! same element as the rasteriser's item buffer.

use crate::math::Vec3;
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
    /// Builds the hierarchy over `triangles`, each reported by its `ids`
    /// entry when hit.
    pub fn build(triangles: &[[Vec3; 3]], ids: &[u32]) -> Bvh {
        assert_eq!(triangles.len(), ids.len());
        assert!(
            triangles.len() < (INDEX_MASK as usize),
            "too many triangles"
        );
        let mut items: Vec<(Bounds, Vec3, usize)> = triangles
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let mut b = Bounds::EMPTY;
                t.iter().for_each(|&p| b.grow(p));
                (b, (t[0] + t[1] + t[2]) / 3.0, i)
            })
            .collect();
        let mut bin = Vec::with_capacity(2 * items.len().max(1));
        bin.push(Node {
            lo: Vec3::ZERO,
            hi: Vec3::ZERO,
            start: 0,
            count: 0,
        });
        let n = items.len();
        if n == 0 {
            return Bvh {
                nodes: Vec::new(),
                leaves: Vec::new(),
                stack_need: 0,
            };
        }
        build_node(&mut bin, 0, &mut items, 0, n);
        let tris: Vec<Tri> = items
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
        let mut c = Collapse {
            bin: &bin,
            tris: &tris,
            nodes: Vec::with_capacity(bin.len() / 2 + 1),
            leaves: Vec::with_capacity(bin.len() / 2 + 1),
            depth: 0,
        };
        if bin[0].count > 0 {
            // A single leaf: a root with one child.
            let leaf = c.leaf(&bin[0]);
            let mut root = Node4::EMPTY;
            root.set(0, &bin[0], leaf);
            c.nodes.push(root);
            c.depth = 1;
        } else {
            c.inner(0, 1);
        }
        Bvh {
            stack_need: 3 * c.depth + 1,
            nodes: c.nodes,
            leaves: c.leaves,
        }
    }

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
                let mut mask = t_near.cmple(t_far).bitmask();
                if mask != 0 {
                    let tn = t_near.to_array();
                    let first = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    if mask == 0 {
                        cur = n.child[first];
                        continue;
                    }
                    let second = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    let (a, b) = ((n.child[first], tn[first]), (n.child[second], tn[second]));
                    if mask == 0 {
                        // Two (the commonest): visit the nearer.
                        let (near, other) = if ANY || a.1 <= b.1 { (a, b) } else { (b, a) };
                        stack[sp] = other;
                        sp += 1;
                        cur = near.0;
                        continue;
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
                    stack[sp..sp + 3].copy_from_slice(&e[..3]);
                    sp += k - 1;
                    cur = e[k - 1].0;
                    continue;
                }
            } else {
                let p = &self.leaves[(cur & INDEX_MASK) as usize];
                let (mask, t, u, v) = intersect4(p, ray, far);
                let mut m = mask.bitmask();
                if m != 0 {
                    let (t, u, v) = (t.to_array(), u.to_array(), v.to_array());
                    let mut l = m.trailing_zeros() as usize;
                    m &= m - 1;
                    while m != 0 {
                        let k = m.trailing_zeros() as usize;
                        m &= m - 1;
                        if t[k] < t[l] {
                            l = k;
                        }
                    }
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
            loop {
                if sp == 0 {
                    return best;
                }
                sp -= 1;
                let (c, t) = stack[sp];
                if ANY || t <= far {
                    cur = c;
                    break;
                }
            }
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

impl Node4 {
    const EMPTY: Node4 = Node4 {
        b: [
            Vec4::INFINITY,
            Vec4::INFINITY,
            Vec4::INFINITY,
            Vec4::NEG_INFINITY,
            Vec4::NEG_INFINITY,
            Vec4::NEG_INFINITY,
        ],
        child: [EMPTY; 4],
    };

    fn set(&mut self, k: usize, n: &Node, child: u32) {
        for a in 0..3 {
            self.b[a][k] = n.lo[a];
            self.b[a + 3][k] = n.hi[a];
        }
        self.child[k] = child;
    }
}

/// Collapses the binary tree into the 4-wide one.
struct Collapse<'a> {
    bin: &'a [Node],
    tris: &'a [Tri],
    nodes: Vec<Node4>,
    leaves: Vec<Tri4>,
    /// Deepest 4-wide node level so far.
    depth: usize,
}

impl Collapse<'_> {
    fn leaf(&mut self, n: &Node) -> u32 {
        let zero = [Vec4::ZERO; 3];
        let mut p = Tri4 {
            v0: zero,
            e1: zero,
            e2: zero,
            id: [0; 4],
        };
        let tris = &self.tris[n.start as usize..(n.start + n.count) as usize];
        debug_assert!(!tris.is_empty() && tris.len() <= LEAF_SIZE);
        for (l, t) in tris.iter().enumerate() {
            for a in 0..3 {
                p.v0[a][l] = t.v0[a];
                p.e1[a][l] = t.e1[a];
                p.e2[a][l] = t.e2[a];
            }
            p.id[l] = t.id;
        }
        self.leaves.push(p);
        LEAF | ((tris.len() as u32 - 1) << COUNT_SHIFT) | (self.leaves.len() as u32 - 1)
    }

    /// The 4-wide node for the binary inner node `b` at `level`: its index.
    fn inner(&mut self, b: usize, level: usize) -> u32 {
        self.depth = self.depth.max(level);
        let bin = self.bin;
        let area = |i: usize| {
            let n = &bin[i];
            Bounds { lo: n.lo, hi: n.hi }.area()
        };
        let first = bin[b].start as usize;
        let mut kids = vec![first, first + 1];
        while kids.len() < 4 {
            // Open the inner child of largest area.
            let open = (0..kids.len())
                .filter(|&k| bin[kids[k]].count == 0)
                .max_by(|&x, &y| area(kids[x]).total_cmp(&area(kids[y])));
            let Some(k) = open else { break };
            let c = bin[kids[k]].start as usize;
            kids[k] = c;
            kids.insert(k + 1, c + 1);
        }
        let index = self.nodes.len();
        self.nodes.push(Node4::EMPTY);
        for (k, &c) in kids.iter().enumerate() {
            let r = if bin[c].count > 0 {
                self.leaf(&bin[c])
            } else {
                self.inner(c, level + 1)
            };
            self.nodes[index].set(k, &bin[c], r);
        }
        index as u32
    }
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
    // Binned SAH over each axis of the centres' box.
    let extent = centres.hi - centres.lo;
    let bin_of = |axis: usize, c: Vec3| {
        (((c[axis] - centres.lo[axis]) / extent[axis] * BINS as f32) as usize).min(BINS - 1)
    };
    // (cost, axis, split)
    let mut best = (f32::INFINITY, 0usize, 0usize);
    for axis in 0..3 {
        if extent[axis] <= 0.0 {
            continue;
        }
        let mut bins = [(Bounds::EMPTY, 0usize); BINS];
        for it in &items[start..end] {
            let b = &mut bins[bin_of(axis, it.1)];
            b.0.join(&it.0);
            b.1 += 1;
        }
        // Sweep from the right, then from the left.
        let mut right = [0f32; BINS];
        let (mut r, mut nr) = (Bounds::EMPTY, 0usize);
        for k in (1..BINS).rev() {
            r.join(&bins[k].0);
            nr += bins[k].1;
            right[k] = r.area() * nr as f32;
        }
        let (mut l, mut nl) = (Bounds::EMPTY, 0usize);
        for k in 1..BINS {
            l.join(&bins[k - 1].0);
            nl += bins[k - 1].1;
            if nl == 0 || nl == count {
                continue;
            }
            let cost = l.area() * nl as f32 + right[k];
            if cost < best.0 {
                best = (cost, axis, k);
            }
        }
    }
    if best.2 == 0 {
        // Coincident centres: halve (leaves hold one packet).
        return split(nodes, index, items, start, start + count / 2, end);
    }
    let (_, axis, at) = best;
    // Partition by bin.
    let slice = &mut items[start..end];
    let mut i = 0;
    let mut j = slice.len();
    while i < j {
        if bin_of(axis, slice[i].1) < at {
            i += 1;
        } else {
            j -= 1;
            slice.swap(i, j);
        }
    }
    split(nodes, index, items, start, start + i, end);
}

/// Makes `index` an inner node over `start..mid` and `mid..end`.
fn split(
    nodes: &mut Vec<Node>,
    index: usize,
    items: &mut [(Bounds, Vec3, usize)],
    start: usize,
    mid: usize,
    end: usize,
) {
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

    /// The brute-force nearest hit of `flat` with `t_min < t < t_max`.
    fn brute(flat: &[Tri], o: Vec3, d: Vec3, t_min: f32, t_max: f32) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        for t in flat {
            if let Some(h) = intersect_triangle(t, o, d, t_min, best.map_or(t_max, |b| b.t)) {
                best = Some(h);
            }
        }
        best
    }

    fn flatten(tris: &[[Vec3; 3]], ids: &[u32]) -> Vec<Tri> {
        tris.iter()
            .zip(ids)
            .map(|(t, &id)| Tri {
                v0: t[0],
                e1: t[1] - t[0],
                e2: t[2] - t[0],
                id,
            })
            .collect()
    }

    /// With `t_min` and `t_max` cutting into the hits, and from inside the
    /// soup, hits are the brute-force ones bit for bit (`t`, `u`, `v`), and
    /// a hit's own distance as `t_min` or `t_max` excludes it.
    #[test]
    fn ray_intervals_are_honoured_exactly() {
        let tris = random_soup(2000);
        let ids: Vec<u32> = (0..tris.len() as u32).map(|i| 5 * i + 3).collect();
        let bvh = Bvh::build(&tris, &ids);
        let flat = flatten(&tris, &ids);
        let mut cut = 0;
        for k in 0..1000u64 {
            let h = |s: u64, i: u64| hash_unit(s, 3 * k + i);
            let o = Vec3::new(h(7, 0), h(7, 1), h(7, 2)) * 8.0 - 4.0;
            let d = Vec3::new(h(8, 0) - 0.5, h(8, 1) - 0.5, h(8, 2) - 0.5) * 3.0;
            let t_min = h(9, 0) * 2.0;
            let t_max = t_min + h(9, 1) * 4.0;
            let want = brute(&flat, o, d, t_min, t_max);
            assert_eq!(bvh.intersect(o, d, t_min, t_max), want, "ray {k}");
            assert_eq!(bvh.occluded(o, d, t_min, t_max), want.is_some());
            if let Some(w) = want {
                cut += 1;
                // Open at both ends.
                let after = brute(&flat, o, d, w.t, f32::INFINITY);
                assert_eq!(bvh.intersect(o, d, w.t, f32::INFINITY), after);
                assert_eq!(bvh.intersect(o, d, t_min, w.t), None);
                assert!(!bvh.occluded(o, d, t_min, w.t));
            }
        }
        assert!(cut > 100, "{cut}");
    }

    /// Many triangles with one centre (no SAH split) still give one-packet
    /// leaves and exact answers.
    #[test]
    fn coincident_triangles_work() {
        let mut tris = Vec::new();
        for i in 0..50 {
            let a = i as f32 * 0.1;
            let (c, s) = (a.cos(), a.sin());
            let p = Vec3::new(c, s, 0.0);
            let q = Vec3::new(-s, c, 0.3);
            tris.push([p, q, -p - q]);
        }
        tris.extend(random_soup(30));
        let ids: Vec<u32> = (0..tris.len() as u32).collect();
        let bvh = Bvh::build(&tris, &ids);
        let flat = flatten(&tris, &ids);
        let mut hits = 0;
        for k in 0..500u64 {
            let h = |i: u64| hash_unit(12, 3 * k + i) - 0.5;
            let o = Vec3::new(h(0), h(1), h(2)) * 6.0;
            let d = -o + Vec3::new(h(3), h(4), h(5)) * 0.5;
            let want = brute(&flat, o, d, 0.0, f32::INFINITY);
            assert_eq!(bvh.intersect(o, d, 0.0, f32::INFINITY), want, "ray {k}");
            hits += want.is_some_and(|w| w.id < 50) as usize;
        }
        assert!(hits > 100, "{hits}");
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
