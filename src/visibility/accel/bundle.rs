//! Common-origin bundles: the nearest hits of many rays leaving one point
//! (a final gather's hemisphere of rays from one receiver), traced
//! [`PACKET`] rays at a time through the 4-wide hierarchy.
//!
//! Why. A single ray's walk waits on memory at every node and leaf it
//! fetches; the rays of one receiver fetch mostly the same ones. A packet
//! fetches each node once for all its rays that reach it (masked traversal,
//! Wald et al. 2001; the mask per stack entry as in Overbeck et al. 2008's
//! ranged traversal, here a bit set), and the shared origin makes part of
//! each test common to the packet: per node the box planes' offsets from
//! the origin (`lo - o`, `hi - o`), per leaf Möller-Trumbore's `s = o - v0`,
//! `q = s x e1` and the distance's numerator `e2 . q`, none of which depends
//! on the direction.
//!
//! Exactness. Each ray's arithmetic is the single-ray walk's, operation for
//! operation (the shared terms are the same expressions of the same
//! inputs), so every box entry and exit and every `t, u, v` is bit for bit
//! what [`Bvh::intersect`] computes, and a triangle is accepted by the same
//! tests. Only the order in which nodes are visited differs (nearest entry
//! over the packet first), and that decides which of two triangles in
//! different leaves at the same distance a ray keeps (the walk keeps the
//! first it meets), and, where rounding puts a box's entry a hair past a
//! hit inside it, whether that hit is found at all. A packet ray that meets
//! a second hit, or leaves out a box, within [`NEAR_TIE`] of its nearest
//! hit is traced again alone, so every answer equals `intersect`'s, ties
//! included (`tests.rs`; all 6M rays of `cargo bench --bench gather --
//! rays` on Sibenik, where a relative window alone missed one ray whose
//! hit lay 1e-6 from an origin at 10).
//!
//! Speed: not faster than single rays on Sibenik's gather (BENCHMARKS.md,
//! "The gather's rays per second").

use super::*;

/// Rays per packet: one bit each of a `u64` mask.
pub const PACKET: usize = 64;

/// Relative distance within which a packet ray's outcome could go the
/// other way in the single-ray walk's order: a box it leaves out whose
/// entry lies no more than this beyond its nearest hit so far, or a second
/// hit no more than this from it (relative to the hit's distance and to
/// the origin's coordinates, see `Rays::margin`). Rounding puts a box's
/// computed entry a few ulps (2^-23 = 1.2e-7 each) of those past a hit
/// inside it; this covers that many times over.
const NEAR_TIE: f32 = 1e-4;

/// One packet's rays, splatted for the 4-lane tests.
struct Rays {
    d: [[Vec4; 3]; PACKET],
    inv: [[Vec4; 3]; PACKET],
    /// Per ray and axis the entry plane's index into `Node4::b` (see
    /// `Ray4::near`).
    near: [[u8; 3]; PACKET],
    /// Per ray the nearest hit so far (else `t_max`).
    far: [f32; PACKET],
    /// [`NEAR_TIE`] times the origin's largest coordinate: the absolute
    /// part of the rounding (`lo - o`, `o - v0` are rounded at the
    /// origin's magnitude, which matters for hits right beside it).
    slack: f32,
}

impl Rays {
    /// How far from a ray's nearest hit `far` a decision counts as close.
    #[inline(always)]
    fn margin(&self, far: f32) -> f32 {
        far * NEAR_TIE + self.slack
    }
}

/// A node still to visit: its reference, the rays whose walk reached it,
/// and the nearest of their entry distances.
#[derive(Clone, Copy)]
struct Entry {
    node: u32,
    rays: u64,
    t_near: f32,
}

impl Bvh {
    /// The nearest hit with `t_min < t < t_max` of each ray from `o` along
    /// `dirs[i]`, into `out[i]`: exactly `intersect(o, dirs[i], t_min,
    /// t_max)` for every ray, faster when the rays share nodes (see the
    /// module doc).
    pub fn intersect_bundle(
        &self,
        o: Vec3,
        dirs: &[Vec3],
        t_min: f32,
        t_max: f32,
        out: &mut [Option<Hit>],
    ) {
        assert_eq!(dirs.len(), out.len(), "one answer per ray");
        if self.leaves.is_empty() {
            out.fill(None);
            return;
        }
        let mut stack = Vec::with_capacity(self.stack_need);
        for (d, h) in dirs.chunks(PACKET).zip(out.chunks_mut(PACKET)) {
            let ties = self.packet(o, d, t_min, t_max, h, &mut stack);
            let mut m = ties;
            while m != 0 {
                let r = m.trailing_zeros() as usize;
                m &= m - 1;
                h[r] = self.intersect(o, d[r], t_min, t_max);
            }
        }
    }

    /// Traces up to [`PACKET`] rays from `o` into `out`; returns the rays
    /// whose answer the single-ray walk's order could decide (a tie, or a
    /// near one, between leaves: to be traced again alone).
    fn packet(
        &self,
        o: Vec3,
        dirs: &[Vec3],
        t_min: f32,
        t_max: f32,
        out: &mut [Option<Hit>],
        stack: &mut Vec<Entry>,
    ) -> u64 {
        let n = dirs.len();
        debug_assert!(n <= PACKET);
        let mut rays = Rays {
            d: [[Vec4::ZERO; 3]; PACKET],
            inv: [[Vec4::ZERO; 3]; PACKET],
            near: [[0; 3]; PACKET],
            far: [t_max; PACKET],
            slack: NEAR_TIE * o.abs().max_element(),
        };
        for (r, &d) in dirs.iter().enumerate() {
            let inv = safe_inverse(d);
            rays.d[r] = [Vec4::splat(d.x), Vec4::splat(d.y), Vec4::splat(d.z)];
            rays.inv[r] = [Vec4::splat(inv.x), Vec4::splat(inv.y), Vec4::splat(inv.z)];
            rays.near[r] = [
                3 * (inv.x < 0.0) as u8,
                1 + 3 * (inv.y < 0.0) as u8,
                2 + 3 * (inv.z < 0.0) as u8,
            ];
        }
        out.fill(None);
        let o4 = [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)];
        let t_min4 = Vec4::splat(t_min);
        let mut ties = 0u64;
        stack.clear();
        let mut cur = Entry {
            node: 0,
            rays: if n == PACKET { u64::MAX } else { (1 << n) - 1 },
            t_near: t_min,
        };
        loop {
            if cur.node & LEAF == 0 {
                ties |= self.visit_node(&rays, &o4, t_min4, cur, stack);
            } else {
                ties |= self.visit_leaf(&mut rays, &o4, t_min4, cur, out);
            }
            // The next entry with a ray whose nearest hit lies beyond it.
            loop {
                let Some(mut e) = stack.pop() else {
                    return ties;
                };
                let mut m = e.rays;
                while m != 0 {
                    let r = m.trailing_zeros() as usize;
                    m &= m - 1;
                    if rays.far[r] < e.t_near {
                        e.rays &= !(1 << r);
                        if e.t_near <= rays.far[r] + rays.margin(rays.far[r]) {
                            ties |= 1 << r;
                        }
                    }
                }
                if e.rays != 0 {
                    cur = e;
                    break;
                }
            }
        }
    }

    /// Meets the rays of `e` with the inner node's four child boxes and
    /// pushes each child some ray enters, with those rays, the nearest
    /// (by the packet's nearest entry) last. Returns the rays that left
    /// out a box they would enter but for a nearest hit within
    /// [`NEAR_TIE`] of its entry.
    #[inline(always)]
    fn visit_node(
        &self,
        rays: &Rays,
        o4: &[Vec4; 3],
        t_min4: Vec4,
        e: Entry,
        stack: &mut Vec<Entry>,
    ) -> u64 {
        let n = &self.nodes[e.node as usize];
        // The planes' offsets from the common origin: `n.b[k] - o` as the
        // single ray computes them.
        let b = [
            n.b[0] - o4[0],
            n.b[1] - o4[1],
            n.b[2] - o4[2],
            n.b[3] - o4[0],
            n.b[4] - o4[1],
            n.b[5] - o4[2],
        ];
        let mut ties = 0u64;
        let mut child_rays = [0u64; 4];
        let mut nearest = Vec4::INFINITY;
        let mut m = e.rays;
        while m != 0 {
            let r = m.trailing_zeros() as usize;
            m &= m - 1;
            let [nx, ny, nz] = rays.near[r].map(usize::from);
            let (fx, fy, fz) = (nx ^ 3, (ny + 3) % 6, (nz + 3) % 6);
            let [ix, iy, iz] = rays.inv[r];
            let t_near = (b[nx] * ix).max(b[ny] * iy).max((b[nz] * iz).max(t_min4));
            let far = Vec4::splat(rays.far[r]);
            let t_exit = (b[fx] * ix).min(b[fy] * iy).min(b[fz] * iz);
            let hit = t_near.cmple(t_exit.min(far));
            let mut k = hit.bitmask();
            if k != 0xf {
                let close = t_near.cmple(t_exit)
                    & t_near.cmple(far + Vec4::splat(rays.margin(rays.far[r])));
                if (close & !hit).any() {
                    ties |= 1 << r;
                }
                if k == 0 {
                    continue;
                }
            }
            nearest = nearest.min(Vec4::select(hit, t_near, Vec4::INFINITY));
            while k != 0 {
                child_rays[k.trailing_zeros() as usize] |= 1 << r;
                k &= k - 1;
            }
        }
        // Push far to near (insertion into at most four).
        let nearest = nearest.to_array();
        let mut order = [(0u32, 0u64, 0f32); 4];
        let mut len = 0;
        for k in 0..4 {
            if child_rays[k] == 0 {
                continue;
            }
            let x = (n.child[k], child_rays[k], nearest[k]);
            let mut j = len;
            while j > 0 && order[j - 1].2 < x.2 {
                order[j] = order[j - 1];
                j -= 1;
            }
            order[j] = x;
            len += 1;
        }
        for &(node, rays, t_near) in &order[..len] {
            stack.push(Entry { node, rays, t_near });
        }
        ties
    }

    /// Meets the rays of `e` with the leaf's triangles, keeping each ray's
    /// nearest hit in `out` and `rays.far`; returns the rays that met a
    /// triangle within [`NEAR_TIE`] of their nearest hit so far (a tie
    /// with another leaf, which the single-ray walk's order may decide).
    #[inline(always)]
    fn visit_leaf(
        &self,
        rays: &mut Rays,
        o4: &[Vec4; 3],
        t_min4: Vec4,
        e: Entry,
        out: &mut [Option<Hit>],
    ) -> u64 {
        let p = &self.leaves[(e.node & INDEX_MASK) as usize];
        let [e1x, e1y, e1z] = p.e1;
        let [e2x, e2y, e2z] = p.e2;
        // What `intersect4` computes from the origin alone.
        let sx = o4[0] - p.v0[0];
        let sy = o4[1] - p.v0[1];
        let sz = o4[2] - p.v0[2];
        let qx = sy * e1z - e1y * sz;
        let qy = sz * e1x - e1z * sx;
        let qz = sx * e1y - e1x * sy;
        let t_num = e2x * qx + e2y * qy + e2z * qz;
        let mut ties = 0u64;
        let mut m = e.rays;
        while m != 0 {
            let r = m.trailing_zeros() as usize;
            m &= m - 1;
            let [dx, dy, dz] = rays.d[r];
            // The rest of `intersect4`, term for term.
            let px = dy * e2z - e2y * dz;
            let py = dz * e2x - e2z * dx;
            let pz = dx * e2y - e2x * dy;
            let det = e1x * px + e1y * py + e1z * pz;
            let inv = Vec4::ONE / det;
            let u = (sx * px + sy * py + sz * pz) * inv;
            let ok = det.abs().cmpge(Vec4::splat(1e-20)) & u.cmpge(Vec4::ZERO) & u.cmple(Vec4::ONE);
            let v = (dx * qx + dy * qy + dz * qz) * inv;
            let t = t_num * inv;
            let ok = ok & v.cmpge(Vec4::ZERO) & (u + v).cmple(Vec4::ONE) & t.cmpgt(t_min4);
            let far = Vec4::splat(rays.far[r]);
            if out[r].is_some() {
                let m = Vec4::splat(rays.margin(rays.far[r]));
                let near_tie = t.cmpge(far - m) & t.cmple(far + m);
                if (ok & near_tie).any() {
                    ties |= 1 << r;
                }
            }
            let nearer = (ok & t.cmplt(far)).bitmask();
            if nearer != 0 {
                let (t, u, v) = (t.to_array(), u.to_array(), v.to_array());
                let l = nearest_lane(nearer, &t);
                rays.far[r] = t[l];
                out[r] = Some(Hit {
                    t: t[l],
                    id: p.id[l],
                    u: u[l],
                    v: v[l],
                });
            }
        }
        ties
    }
}

/// The direction's reciprocal as the single-ray walk takes it (a zero
/// component made tiny, so a ray in a box's plane stays inside it).
#[inline(always)]
pub(super) fn safe_inverse(d: Vec3) -> Vec3 {
    Vec3::ONE
        / d.map(|c| {
            if c.abs() < 1e-30 {
                1e-30f32.copysign(c)
            } else {
                c
            }
        })
}
