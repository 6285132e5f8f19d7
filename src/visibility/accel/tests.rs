//! The hierarchy against brute force: every query returns exactly the
//! nearest (or any) hit of all triangles.

use super::*;
use crate::base::math::hash_unit;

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
            if let Some(h) = intersect_triangle(t, o, d, 0.0, best.map_or(f32::INFINITY, |b| b.t)) {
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
