//! Geometry foundations shared by every module: orthonormal frames and the
//! polygon helpers (Newell normal, area, planarity, convexity, triangulation).
//!
//! Geometry is `glam::Vec3` (f32); sums that decide form factors or energy use
//! f64 where it matters.

pub use glam::{DVec3, Vec3};

/// An orthonormal frame `(t, b, n)`: `local_from_world` maps world directions
/// into the frame, where `n` is +z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub t: Vec3,
    pub b: Vec3,
    pub n: Vec3,
}

impl Frame {
    /// A frame around a unit normal (Duff et al. 2017, "Building an
    /// orthonormal basis, revisited": branchless and continuous almost
    /// everywhere).
    pub fn from_normal(n: Vec3) -> Frame {
        let sign = 1.0f32.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let t = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let bb = Vec3::new(b, sign + n.y * n.y * a, -n.y);
        Frame { t, b: bb, n }
    }

    /// The same frame turned by `angle` radians about its normal.
    pub fn rotated(self, angle: f32) -> Frame {
        let (s, c) = angle.sin_cos();
        Frame {
            t: self.t * c + self.b * s,
            b: self.b * c - self.t * s,
            n: self.n,
        }
    }

    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.t), v.dot(self.b), v.dot(self.n))
    }

    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.t * v.x + self.b * v.y + self.n * v.z
    }
}

/// Newell's vector: its direction is the normal of a counter-clockwise polygon,
/// its length twice the polygon's area (exact for planar polygons, robust for
/// slightly non-planar ones). Computed in f64.
pub fn newell(vertices: &[Vec3]) -> DVec3 {
    let mut n = DVec3::ZERO;
    for i in 0..vertices.len() {
        let a = vertices[i].as_dvec3();
        let b = vertices[(i + 1) % vertices.len()].as_dvec3();
        n += DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    n
}

/// Area of a planar polygon.
pub fn polygon_area(vertices: &[Vec3]) -> f64 {
    0.5 * newell(vertices).length()
}

/// Unit normal of a polygon (counter-clockwise front), or `None` when the
/// polygon is degenerate (zero area or fewer than three vertices).
pub fn polygon_normal(vertices: &[Vec3]) -> Option<Vec3> {
    if vertices.len() < 3 {
        return None;
    }
    let n = newell(vertices);
    let len = n.length();
    let scale = polygon_extent(vertices) as f64;
    let usable = len.is_finite() && len > 1e-12 * scale * scale;
    if !usable {
        return None;
    }
    Some((n / len).as_vec3())
}

/// Largest distance between the polygon's bounding-box corners.
pub fn polygon_extent(vertices: &[Vec3]) -> f32 {
    let (lo, hi) = bounds(vertices.iter().copied());
    (hi - lo).length()
}

/// Axis-aligned bounds of a set of points.
pub fn bounds(points: impl IntoIterator<Item = Vec3>) -> (Vec3, Vec3) {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for p in points {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    (lo, hi)
}

/// Centroid of a planar polygon (area-weighted, by fan triangles).
pub fn polygon_centroid(vertices: &[Vec3]) -> Vec3 {
    let o = vertices[0].as_dvec3();
    let mut sum = DVec3::ZERO;
    let mut area = 0.0;
    for i in 1..vertices.len() - 1 {
        let a = vertices[i].as_dvec3();
        let b = vertices[i + 1].as_dvec3();
        let w = (a - o).cross(b - o).length();
        sum += (o + a + b) / 3.0 * w;
        area += w;
    }
    if area > 0.0 {
        (sum / area).as_vec3()
    } else {
        vertices.iter().copied().sum::<Vec3>() / vertices.len() as f32
    }
}

/// Largest distance of a vertex from the polygon's mean plane, relative to the
/// polygon's extent (0 for an exactly planar polygon).
pub fn non_planarity(vertices: &[Vec3], normal: Vec3) -> f32 {
    let c = vertices.iter().copied().sum::<Vec3>() / vertices.len() as f32;
    let d = vertices
        .iter()
        .map(|v| (*v - c).dot(normal).abs())
        .fold(0.0, f32::max);
    d / polygon_extent(vertices).max(f32::MIN_POSITIVE)
}

/// Whether a planar polygon is convex (all turns the same way about `normal`).
pub fn is_convex(vertices: &[Vec3], normal: Vec3) -> bool {
    let n = vertices.len();
    (0..n).all(|i| {
        let a = vertices[i];
        let b = vertices[(i + 1) % n];
        let c = vertices[(i + 2) % n];
        (b - a).cross(c - b).dot(normal) >= -1e-7 * (b - a).length() * (c - b).length()
    })
}

/// Triangulates a simple planar polygon by ear clipping; returns index
/// triples, counter-clockwise about `normal`. A convex polygon gives a fan.
pub fn triangulate(vertices: &[Vec3], normal: Vec3) -> Vec<[usize; 3]> {
    let n = vertices.len();
    if n < 3 {
        return Vec::new();
    }
    if is_convex(vertices, normal) {
        return (1..n - 1).map(|i| [0, i, i + 1]).collect();
    }
    let mut idx: Vec<usize> = (0..n).collect();
    let mut out = Vec::with_capacity(n - 2);
    let mut guard = 0;
    while idx.len() > 3 && guard < 10 * n * n {
        guard += 1;
        let m = idx.len();
        let mut clipped = false;
        for k in 0..m {
            let (ia, ib, ic) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            let (a, b, c) = (vertices[ia], vertices[ib], vertices[ic]);
            if (b - a).cross(c - b).dot(normal) <= 0.0 {
                continue; // reflex or degenerate corner
            }
            let inside = idx.iter().any(|&j| {
                j != ia && j != ib && j != ic && point_in_triangle(vertices[j], a, b, c, normal)
            });
            if !inside {
                out.push([ia, ib, ic]);
                idx.remove(k);
                clipped = true;
                break;
            }
        }
        if !clipped {
            break;
        }
    }
    if idx.len() == 3 {
        out.push([idx[0], idx[1], idx[2]]);
    } else {
        // Not simple (self-intersecting); fall back to a fan of what is left.
        for i in 1..idx.len().saturating_sub(1) {
            out.push([idx[0], idx[i], idx[i + 1]]);
        }
    }
    out
}

fn point_in_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3, n: Vec3) -> bool {
    let e0 = (b - a).cross(p - a).dot(n);
    let e1 = (c - b).cross(p - b).dot(n);
    let e2 = (a - c).cross(p - c).dot(n);
    e0 >= 0.0 && e1 >= 0.0 && e2 >= 0.0
}

/// A SplitMix64 step: a tiny, well-mixed hash for deterministic per-item
/// random numbers (hemi-cube rotations, sample jitter) from a seed and an
/// index, independent of thread scheduling.
pub fn hash_u64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// A uniform number in [0, 1) from a hash.
pub fn hash_unit(seed: u64, index: u64) -> f32 {
    (hash_u64(seed ^ hash_u64(index)) >> 40) as f32 / (1u64 << 24) as f32
}

/// A pseudo-random permutation of `0..n` indexed by `seed` (Kensler 2013,
/// "Correlated Multi-Jittered Sampling", Pixar: a hash that is a bijection
/// on the next power of two, walked until it lands below `n`): where `i`
/// goes. Shared by the path tracer's and the postprocess's stratification.
pub fn permute(mut i: u32, n: u32, seed: u32) -> u32 {
    debug_assert!(i < n);
    if n <= 1 {
        return 0;
    }
    let mut w = n - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    let p = seed;
    loop {
        i ^= p;
        i = i.wrapping_mul(0xe170_893d);
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i = i.wrapping_mul(0x0929_eb3f);
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | p >> 27);
        i = i.wrapping_mul(0x6935_fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dc_b303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e50_1cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860_a3df);
        i &= w;
        i ^= i >> 5;
        if i < n {
            break;
        }
    }
    // In 64 bits: Kensler's 32-bit `(i + p) % n` wraps for large `p`, and
    // is then no bijection.
    ((u64::from(i) + u64::from(p)) % u64::from(n)) as u32
}

/// A deterministic stream of uniform numbers in [0, 1): SplitMix64 steps
/// from a seed, one stream per sample or item so that results do not depend
/// on thread scheduling.
#[derive(Debug, Clone, Copy)]
pub struct HashStream(pub u64);

impl HashStream {
    pub fn uniform(&mut self) -> f32 {
        self.0 = hash_u64(self.0);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// A cosine-distributed direction about +z (pdf cos / pi) from a point of
/// the unit square (Malley's method: uniform on the disc, lifted).
pub fn cosine_hemisphere(u: f32, v: f32) -> Vec3 {
    let r = u.sqrt();
    let phi = std::f32::consts::TAU * v;
    Vec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u).max(0.0).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every seed's permutation of 0..n hits each index once, and two seeds
    /// give different orders.
    #[test]
    fn permute_is_a_bijection_of_0_to_n() {
        for n in [1u32, 2, 3, 7, 16, 64, 100, 256, 1000] {
            for seed in [0u32, 1, 0xdead_beef, 12345, u32::MAX] {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let j = permute(i, n, seed);
                    assert!(j < n && !seen[j as usize], "n {n} seed {seed}: {i} -> {j}");
                    seen[j as usize] = true;
                }
            }
            if n >= 16 {
                let a: Vec<u32> = (0..n).map(|i| permute(i, n, 1)).collect();
                let b: Vec<u32> = (0..n).map(|i| permute(i, n, 2)).collect();
                assert_ne!(a, b);
            }
        }
    }

    #[test]
    fn frame_is_orthonormal_for_many_normals() {
        for i in 0..200 {
            let a = i as f32 * 0.37;
            let b = i as f32 * 0.11 - 1.0;
            let n = Vec3::new(a.cos() * b.cos(), a.sin() * b.cos(), b.sin()).normalize();
            for f in [Frame::from_normal(n), Frame::from_normal(n).rotated(a)] {
                assert!((f.t.length() - 1.0).abs() < 1e-5);
                assert!((f.b.length() - 1.0).abs() < 1e-5);
                assert!(f.t.dot(f.b).abs() < 1e-5 && f.t.dot(f.n).abs() < 1e-5);
                assert!(f.b.dot(f.n).abs() < 1e-5);
                // right-handed: t x b = n
                assert!((f.t.cross(f.b) - f.n).length() < 1e-4);
            }
        }
        let f = Frame::from_normal(Vec3::new(0.0, 0.0, -1.0));
        assert!((f.t.cross(f.b) - f.n).length() < 1e-5);
    }

    #[test]
    fn newell_gives_area_and_counter_clockwise_normal() {
        let sq = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 3.0, 0.0),
            Vec3::new(0.0, 3.0, 0.0),
        ];
        assert!((polygon_area(&sq) - 6.0).abs() < 1e-12);
        assert_eq!(polygon_normal(&sq), Some(Vec3::Z));
        let mut rev = sq;
        rev.reverse();
        assert_eq!(polygon_normal(&rev), Some(-Vec3::Z));
        let line = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
        assert_eq!(polygon_normal(&line), None);
    }

    #[test]
    fn ear_clipping_covers_a_concave_polygon_exactly() {
        // An L shape of area 3.
        let l = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(1.0, 2.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
        ];
        assert!(!is_convex(&l, Vec3::Z));
        let tris = triangulate(&l, Vec3::Z);
        assert_eq!(tris.len(), 4);
        let area: f64 = tris
            .iter()
            .map(|t| polygon_area(&[l[t[0]], l[t[1]], l[t[2]]]))
            .sum();
        assert!((area - 3.0).abs() < 1e-9);
        for t in &tris {
            let n = polygon_normal(&[l[t[0]], l[t[1]], l[t[2]]]).unwrap();
            assert!(n.dot(Vec3::Z) > 0.99);
        }
    }

    /// The hash is SplitMix64 (Steele, Lea & Flood 2014; Vigna's
    /// `splitmix64.c`): its published output for seed 1234567 (the stream
    /// is state += 0x9e3779b97f4a7c15, output mix(state), so output k is
    /// `hash_u64(seed + k golden)`), and `hash_unit` / `HashStream` values
    /// worked out from that definition in Python (24 high bits / 2^24).
    /// Uniformity is tested in tests/hash_uniformity.rs; this pins the
    /// values, on which every saved render and reference depends.
    #[test]
    fn hash_is_splitmix64_with_its_published_values() {
        const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;
        let published: [u64; 5] = [
            6457827717110365317,
            3203168211198807973,
            9817491932198370423,
            4593380528125082431,
            16408922859458223821,
        ];
        for (k, &want) in published.iter().enumerate() {
            let state = 1234567u64.wrapping_add(GOLDEN.wrapping_mul(k as u64));
            assert_eq!(hash_u64(state), want, "output {k}");
        }
        assert_eq!(hash_u64(0), 0xe220_a839_7b1d_cdaf);
        // (seed, index, 24-bit value): hash_unit = value / 2^24 exactly.
        for (seed, index, bits) in [
            (0u64, 0u64, 10946269u32),
            (7, 3, 15237289),
            (8, 3, 4524486),
            (12345, 1_000_000, 278218),
            (u64::MAX, u64::MAX, 6490388),
        ] {
            let want = bits as f32 / (1u32 << 24) as f32;
            assert_eq!(hash_unit(seed, index), want, "({seed}, {index})");
        }
        let mut s = HashStream(12345);
        for bits in [2232706u32, 265568, 11139974] {
            assert_eq!(s.uniform(), bits as f32 / (1u32 << 24) as f32);
        }
    }
}
