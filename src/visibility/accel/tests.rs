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

/// Every ray of `dirs` from `o` traced as a bundle gets exactly the
/// single-ray answer (`t`, `id`, `u`, `v` bit for bit); returns how many hit.
fn bundle_matches_single_rays(bvh: &Bvh, o: Vec3, dirs: &[Vec3], t_min: f32, t_max: f32) -> usize {
    let mut got = vec![None; dirs.len()];
    bvh.intersect_bundle(o, dirs, t_min, t_max, &mut got);
    for (k, (&d, g)) in dirs.iter().zip(&got).enumerate() {
        assert_eq!(
            *g,
            bvh.intersect(o, d, t_min, t_max),
            "ray {k} from {o} along {d}"
        );
    }
    got.iter().filter(|h| h.is_some()).count()
}

/// Bundles of rays from common origins (more rays than a packet, and a
/// packet's remainder), in every direction and in cut `t` ranges, hit
/// what single rays hit, which is the brute-force nearest hit.
#[test]
fn bundles_equal_single_rays_hit_for_hit() {
    let tris = random_soup(3000);
    let ids: Vec<u32> = (0..tris.len() as u32).collect();
    let bvh = Bvh::build(&tris, &ids);
    let flat = flatten(&tris, &ids);
    let mut hits = 0;
    for k in 0..40u64 {
        let h = |s: u64, i: u64| hash_unit(s, 1000 * k + i);
        let o = Vec3::new(h(21, 0), h(21, 1), h(21, 2)) * 10.0 - 5.0;
        let n = 1 + (h(22, 0) * 3.0 * PACKET as f32) as usize;
        let mut dirs: Vec<Vec3> = (0..n as u64)
            .map(|i| {
                Vec3::new(
                    h(23, 3 * i) - 0.5,
                    h(23, 3 * i + 1) - 0.5,
                    h(23, 3 * i + 2) - 0.5,
                )
            })
            .collect();
        // Axis-aligned rays too (zero direction components).
        dirs.extend([Vec3::X, -Vec3::Y, Vec3::Z, Vec3::new(0.0, 0.6, -0.8)]);
        let (t_min, t_max) = if k % 2 == 0 {
            (0.0, f32::INFINITY)
        } else {
            (h(24, 0), 1.0 + h(24, 1) * 6.0)
        };
        hits += bundle_matches_single_rays(&bvh, o, &dirs, t_min, t_max);
        for &d in dirs.iter().take(20) {
            assert_eq!(
                bvh.intersect(o, d, t_min, t_max),
                brute(&flat, o, d, t_min, t_max)
            );
        }
    }
    assert!(hits > 1000, "the rays hit something: {hits}");
    // An empty hierarchy and an empty bundle.
    let mut none = [Some(Hit {
        t: 1.0,
        id: 0,
        u: 0.0,
        v: 0.0,
    })];
    Bvh::build(&[], &[]).intersect_bundle(Vec3::ZERO, &[Vec3::Z], 0.0, 1.0, &mut none);
    assert_eq!(none, [None]);
    bvh.intersect_bundle(Vec3::ZERO, &[], 0.0, 1.0, &mut []);
}

/// Ties: a grid of unit quads in z = 1 whose every triangle is there four
/// times (different ids, so copies land in different leaves), seen from
/// common origins by rays aimed at the grid's vertices and edges and along
/// its lines (grazing edges, lying in boxes' planes). Many rays meet several
/// triangles at exactly their nearest distance; the bundle keeps the one
/// the single-ray walk keeps, every time.
#[test]
fn bundle_ties_resolve_as_single_rays_do() {
    let mut tris = Vec::new();
    for i in -4..4 {
        for j in -4..4 {
            let (x, y) = (i as f32, j as f32);
            let p = |a: f32, b: f32| Vec3::new(x + a, y + b, 1.0);
            for _ in 0..4 {
                tris.push([p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0)]);
                tris.push([p(0.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)]);
            }
        }
    }
    let ids: Vec<u32> = (0..tris.len() as u32).collect();
    let bvh = Bvh::build(&tris, &ids);
    let flat = flatten(&tris, &ids);
    let mut tied = 0;
    for o in [
        Vec3::ZERO,
        Vec3::new(0.5, -0.25, 0.0),
        Vec3::new(-3.0, 2.0, -1.0),
    ] {
        let mut dirs = Vec::new();
        for i in -8..=8 {
            for j in -8..=8 {
                dirs.push(Vec3::new(i as f32 * 0.5, j as f32 * 0.5, 1.0) - o);
            }
        }
        dirs.extend([Vec3::new(0.6, 0.0, 0.8), Vec3::new(0.0, 0.6, 0.8), Vec3::Z]);
        let hits = bundle_matches_single_rays(&bvh, o, &dirs, 0.0, f32::INFINITY);
        assert!(hits * 2 > dirs.len(), "{hits} of {}", dirs.len());
        for &d in &dirs {
            let Some(best) = brute(&flat, o, d, 0.0, f32::INFINITY) else {
                continue;
            };
            let at_best = flat
                .iter()
                .filter(|t| {
                    intersect_triangle(t, o, d, 0.0, f32::INFINITY).is_some_and(|h| h.t == best.t)
                })
                .count();
            tied += (at_best > 1) as usize;
        }
    }
    assert!(tied > 200, "rays meeting ties: {tied}");
}
