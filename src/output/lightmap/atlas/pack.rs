//! Packing charts by their outline rather than their bounding box.
//!
//! Each chart, at a texel density and in each of its four quarter turns,
//! is rasterised conservatively into a *profile*: per column of its padded
//! rectangle, the rows from the first to the last texel its elements touch,
//! widened by [`PADDING`] texels every way (so two charts' profiles never
//! share a texel, and their covered texels stay `2 PADDING` apart, as the
//! padded rectangles kept them). Charts, largest first, are dropped onto a
//! page's skyline (per column, the first row below everything placed) at
//! the column and turn where their lowest texel ends highest, the
//! bottom-left rule of skyline packing (Jylänki 2010, "A thousand ways to
//! pack the bin", with profiles in place of rectangles). A triangle's
//! slanted side leaves a slanted skyline, into which the next triangle
//! drops turned the other way; a shelf of bounding boxes leaves half of
//! every triangle's rectangle empty.
//!
//! Invariant (`tests/lightmap.rs`): no texel lies in two charts' profiles,
//! and every chart's padded rectangle lies inside its page.

use rayon::prelude::*;

use super::{Frame, MAX_SIZE, PADDING};

/// A chart's footprint at one density and turn: for each column of its
/// padded rectangle (`w x h` texels), the rows `[top, bottom)` it covers,
/// padding included (`top == bottom` for a column it does not touch).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Profile {
    pub w: u32,
    pub h: u32,
    pub top: Vec<u32>,
    pub bottom: Vec<u32>,
    /// The largest `bottom`.
    pub low: u32,
}

/// A chart's plane coordinates (relative to its bounding box's corner)
/// turned `k` quarter turns: `(x, y) -> (y, extent_x - x)` each.
pub(super) fn turn(p: [f32; 2], extent: [f32; 2], k: u32) -> [f32; 2] {
    let (mut p, mut e) = (p, extent);
    for _ in 0..k % 4 {
        p = [p[1], e[0] - p[0]];
        e = [e[1], e[0]];
    }
    p
}

/// The extent after `k` quarter turns.
pub(super) fn turned_extent(extent: [f32; 2], k: u32) -> [f32; 2] {
    if k % 2 == 0 {
        extent
    } else {
        [extent[1], extent[0]]
    }
}

/// Interior texels of an extent at `density`: at least one each way.
pub(super) fn interior_of(extent: [f32; 2], density: f32) -> [u32; 2] {
    let t = |e: f32| ((e * density).ceil() as u32).clamp(1, MAX_SIZE);
    [t(extent[0]), t(extent[1])]
}

/// The profile of `f` turned `k` quarter turns at `density`.
pub(super) fn profile(f: &Frame, density: f32, k: u32) -> Profile {
    let extent = turned_extent(f.extent, k);
    let size = interior_of(extent, density);
    let (w, h) = (size[0] + 2 * PADDING, size[1] + 2 * PADDING);
    let mut top = vec![u32::MAX; w as usize];
    let mut bottom = vec![0u32; w as usize];
    let pad = PADDING as f32;
    let mut pts: Vec<[f32; 2]> = Vec::with_capacity(4);
    for poly in &f.polygons {
        pts.clear();
        pts.extend(poly.iter().map(|&p| {
            let q = turn(p, f.extent, k);
            [pad + q[0] * density, pad + q[1] * density]
        }));
        let (x0, x1) = pts
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), p| {
                (a.min(p[0]), b.max(p[0]))
            });
        let c0 = (x0.floor().max(0.0) as u32).min(w - 1);
        let c1 = (x1.ceil() as u32).clamp(c0 + 1, w);
        for c in c0..c1 {
            let Some((y0, y1)) = slab_range(&pts, c as f32, c as f32 + 1.0) else {
                continue;
            };
            let r0 = (y0.floor().max(0.0) as u32).min(h - 1);
            let r1 = (y1.ceil() as u32).clamp(r0 + 1, h);
            top[c as usize] = top[c as usize].min(r0);
            bottom[c as usize] = bottom[c as usize].max(r1);
        }
    }
    // Widen by the padding every way (diagonals too).
    let p = PADDING as i64;
    let (mut t2, mut b2) = (vec![u32::MAX; w as usize], vec![0u32; w as usize]);
    for c in 0..w as i64 {
        for d in -p..=p {
            let j = c + d;
            if j < 0 || j >= w as i64 || top[j as usize] == u32::MAX {
                continue;
            }
            let (j, c) = (j as usize, c as usize);
            t2[c] = t2[c].min(top[j].saturating_sub(PADDING));
            b2[c] = b2[c].max((bottom[j] + PADDING).min(h));
        }
    }
    for c in 0..w as usize {
        if t2[c] == u32::MAX {
            (t2[c], b2[c]) = (0, 0);
        }
    }
    let low = b2.iter().copied().max().unwrap_or(0);
    Profile {
        w,
        h,
        top: t2,
        bottom: b2,
        low,
    }
}

/// The range of `y` over convex polygon `pts` within `x0 <= x <= x1`.
fn slab_range(pts: &[[f32; 2]], x0: f32, x1: f32) -> Option<(f32, f32)> {
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    let n = pts.len();
    for i in 0..n {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        let dx = b[0] - a[0];
        let (t0, t1) = if dx == 0.0 {
            if a[0] < x0 || a[0] > x1 {
                continue;
            }
            (0.0, 1.0)
        } else {
            let (u, v) = ((x0 - a[0]) / dx, (x1 - a[0]) / dx);
            let (u, v) = (u.min(v).max(0.0), u.max(v).min(1.0));
            if u > v {
                continue;
            }
            (u, v)
        };
        for t in [t0, t1] {
            let y = a[1] + t * (b[1] - a[1]);
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// Where a chart went: its page, turn and padded rectangle's corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Place {
    pub page: u32,
    pub turn: u32,
    pub at: [u32; 2],
}

/// The lowest end of `p` dropped onto `sky` at some column: `(low, x, y)`,
/// bottom-left (the lowest texel highest, then the top, then the left).
fn best_drop(sky: &[u32], p: &Profile, side: u32) -> Option<(u32, u32, u32)> {
    if p.w > side || p.h > side {
        return None;
    }
    let mut best: Option<(u32, u32, u32)> = None;
    for x in 0..=(side - p.w) {
        let limit = best.map_or(u32::MAX, |b| b.0);
        let mut y = 0u32;
        let cols = &sky[x as usize..(x + p.w) as usize];
        let mut over = false;
        for ((&s, &t), &b) in cols.iter().zip(&p.top).zip(&p.bottom) {
            if t < b {
                y = y.max(s.saturating_sub(t));
                if y + p.low >= limit {
                    over = true;
                    break;
                }
            }
        }
        if over || y + p.h > side {
            continue;
        }
        let cand = (y + p.low, y, x);
        if best.is_none_or(|b| cand < b) {
            best = Some(cand);
        }
    }
    best
}

/// The best of a chart's four turns dropped onto `sky`: `(turn, x, y)`.
fn best_turn(sky: &[u32], turns: &[Profile; 4], side: u32) -> Option<(u32, u32, u32)> {
    let mut best: Option<((u32, u32, u32), u32)> = None;
    for (k, p) in turns.iter().enumerate() {
        if let Some(d) = best_drop(sky, p, side) {
            if best.is_none_or(|b| d < b.0) {
                best = Some((d, k as u32));
            }
        }
    }
    best.map(|((_, y, x), k)| (k, x, y))
}

/// Packs `frames` at `density` into pages of `side` by their profiles:
/// `None` if one does not fit a page, or (with `one_page`) if they need
/// more than one.
pub(super) fn pack(
    frames: &[Frame],
    density: f32,
    side: u32,
    one_page: bool,
) -> Option<(Vec<Place>, u32)> {
    let profiles: Vec<[Profile; 4]> = frames
        .par_iter()
        .map(|f| std::array::from_fn(|k| profile(f, density, k as u32)))
        .collect();
    let area = |p: &Profile| -> u64 {
        p.top
            .iter()
            .zip(&p.bottom)
            .map(|(&t, &b)| (b - t) as u64)
            .sum()
    };
    let mut order: Vec<usize> = (0..frames.len()).collect();
    let key = |i: usize| {
        let p = &profiles[i][0];
        (p.w.max(p.h), area(p))
    };
    order.sort_by(|&a, &b| key(b).cmp(&key(a)).then(a.cmp(&b)));
    let mut skies: Vec<Vec<u32>> = vec![vec![0; side as usize]];
    let mut places = vec![
        Place {
            page: 0,
            turn: 0,
            at: [0, 0],
        };
        frames.len()
    ];
    for &i in &order {
        let placed = skies
            .iter()
            .enumerate()
            .find_map(|(g, sky)| best_turn(sky, &profiles[i], side).map(|b| (g, b)));
        let (g, (k, x, y)) = match placed {
            Some(p) => p,
            None => {
                if one_page {
                    return None;
                }
                let sky = vec![0; side as usize];
                let b = best_turn(&sky, &profiles[i], side)?;
                skies.push(sky);
                (skies.len() - 1, b)
            }
        };
        let p = &profiles[i][k as usize];
        let sky = &mut skies[g];
        for (c, (&t, &b)) in p.top.iter().zip(&p.bottom).enumerate() {
            if t < b {
                sky[x as usize + c] = y + b;
            }
        }
        places[i] = Place {
            page: g as u32,
            turn: k,
            at: [x, y],
        };
    }
    Some((places, skies.len() as u32))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::math::Vec3;

    fn frame(polygons: Vec<Vec<[f32; 2]>>, extent: [f32; 2]) -> Frame {
        Frame {
            surfaces: vec![0],
            origin: Vec3::ZERO,
            u: Vec3::X,
            v: Vec3::Y,
            min: [0.0; 2],
            extent,
            polygons,
        }
    }

    /// A quarter turn four times is the identity; one maps the corners
    /// of the extent onto the turned extent's.
    #[test]
    fn turns_map_the_box_onto_itself() {
        let e = [3.0, 1.0];
        for p in [[0.0, 0.0], [3.0, 1.0], [1.5, 0.25]] {
            assert_eq!(turn(p, e, 4), p);
            let q = turn(p, e, 1);
            let te = turned_extent(e, 1);
            assert!((0.0..=te[0]).contains(&q[0]) && (0.0..=te[1]).contains(&q[1]));
        }
    }

    /// A right triangle's profile: full columns at its right angle, one
    /// texel high (plus padding) at its tip; a square fills its rectangle.
    #[test]
    fn profiles_follow_the_outline() {
        let tri = frame(vec![vec![[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]]], [4.0, 4.0]);
        let p = profile(&tri, 1.0, 0);
        assert_eq!((p.w, p.h), (4 + 2 * PADDING, 4 + 2 * PADDING));
        let pad = PADDING as usize;
        // Column 0 of the interior touches rows 0..4; the last touches 0..1
        // (the hypotenuse passes its corner), widened by the padding.
        assert_eq!(p.bottom[pad + 3] - p.top[pad + 3], 2 + 2 * PADDING);
        assert_eq!(p.bottom[pad] - p.top[pad], 4 + 2 * PADDING);
        let sq = frame(
            vec![vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]],
            [2.0, 2.0],
        );
        let p = profile(&sq, 1.0, 0);
        assert!(p.top.iter().all(|&t| t == 0) && p.bottom.iter().all(|&b| b == p.h));
    }

    /// Two right triangles whose padded rectangles could not share a page
    /// of 16 (10 + 10 > 16 either way) do: the second drops turned into
    /// the first's slant.
    #[test]
    fn triangles_interlock() {
        let tri = || frame(vec![vec![[0.0, 0.0], [8.0, 0.0], [0.0, 8.0]]], [8.0, 8.0]);
        let frames = vec![tri(), tri()];
        let (places, pages) = pack(&frames, 1.0, 16, true).expect("they fit");
        assert_eq!(pages, 1);
        assert_ne!(places[0].turn, places[1].turn);
    }
}
