//! Seam stitching: where one smooth surface is cut into two charts (a
//! sphere's facets, two coplanar polygons welded together), the texels on
//! either side of the cut are far apart in the atlas, so bilinear filtering
//! reads different texels at the same point of the edge and a seam shows.
//!
//! Rule: an element edge whose two vertices are shared (welded, so the
//! shading is continuous) by elements of two charts is a seam; along it,
//! at points half a texel apart, the light map read bilinearly from each
//! chart is driven to their mean by a few passes of corrections spread
//! over the four texels each read uses, in proportion to their bilinear
//! weights (a Gauss-Seidel sweep of the least-squares problem that
//! lightmappers such as Bakery and lightmapper.h solve). Creases (vertices
//! not shared: a cube's edges) are left alone: their two sides are lit
//! differently. Invariant (`tests/lightmap.rs`): across every seam of a
//! sunlit sphere the two reads agree within the stated bound.

use std::collections::HashMap;

use crate::base::color::Rgb;
use crate::mesh::Mesh;

use super::atlas::Atlas;

/// Correction passes.
const PASSES: usize = 16;

/// One point of a seam: its page and its texel coordinates in either chart.
#[derive(Debug, Clone, Copy)]
pub struct SeamPoint {
    pub page: [u32; 2],
    pub at: [[f32; 2]; 2],
}

/// Every seam point of `mesh`'s charts in `atlas`.
pub fn seam_points(mesh: &Mesh, atlas: &Atlas) -> Vec<SeamPoint> {
    // (smaller vertex, larger vertex) -> the surfaces whose elements use it.
    let mut edges: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    for (e, el) in mesh.elements().iter().enumerate() {
        let s = mesh.patch_of(e).surface;
        let ids = el.vertex_ids();
        for k in 0..ids.len() {
            let (a, b) = (ids[k], ids[(k + 1) % ids.len()]);
            let list = edges.entry((a.min(b), a.max(b))).or_default();
            if !list.contains(&s) {
                list.push(s);
            }
        }
    }
    let mut keys: Vec<_> = edges.keys().copied().collect();
    keys.sort_unstable();
    let mut out = Vec::new();
    for key in keys {
        let surfaces = &edges[&key];
        if surfaces.len() != 2 {
            continue;
        }
        let (Some(ca), Some(cb)) = (atlas.chart(surfaces[0]), atlas.chart(surfaces[1])) else {
            continue;
        };
        if std::ptr::eq(ca, cb) {
            // Inside one chart (coplanar neighbours joined): no cut.
            continue;
        }
        let (pa, pb) = (
            mesh.positions()[key.0 as usize],
            mesh.positions()[key.1 as usize],
        );
        let n = ((pb - pa).length() * atlas.density * 2.0).ceil().max(1.0) as usize;
        for i in 0..=n {
            let p = pa.lerp(pb, i as f32 / n as f32);
            out.push(SeamPoint {
                page: [ca.page, cb.page],
                at: [
                    atlas.texel_at(surfaces[0], p).unwrap_or([0.0; 2]),
                    atlas.texel_at(surfaces[1], p).unwrap_or([0.0; 2]),
                ],
            });
        }
    }
    out
}

/// The four texels and bilinear weights of a read at texel coordinates
/// `t` in a page of `side` (clamped to the page).
fn footprint(t: [f32; 2], side: u32) -> [(usize, f32); 4] {
    let max = (side - 1) as f32;
    let x = (t[0] - 0.5).clamp(0.0, max);
    let y = (t[1] - 0.5).clamp(0.0, max);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (x1, y1) = ((x0 + 1.0).min(max), (y0 + 1.0).min(max));
    let i = |x: f32, y: f32| (y as u32 * side + x as u32) as usize;
    [
        (i(x0, y0), (1.0 - fx) * (1.0 - fy)),
        (i(x1, y0), fx * (1.0 - fy)),
        (i(x0, y1), (1.0 - fx) * fy),
        (i(x1, y1), fx * fy),
    ]
}

/// Drives each seam point's two bilinear reads of `pages` (one image per
/// page) to their mean.
pub fn stitch(points: &[SeamPoint], side: u32, pages: &mut [Vec<Rgb>]) {
    for _ in 0..PASSES {
        for sp in points {
            let fa = footprint(sp.at[0], side);
            let fb = footprint(sp.at[1], side);
            let (ga, gb) = (sp.page[0] as usize, sp.page[1] as usize);
            let read = |img: &Vec<Rgb>, f: &[(usize, f32); 4]| {
                f.iter().fold(Rgb::BLACK, |s, &(i, w)| s + img[i] * w)
            };
            let a = read(&pages[ga], &fa);
            let b = read(&pages[gb], &fb);
            let mean = (a + b) * 0.5;
            // Each read moves to the mean when its texels move by
            // w / sum(w^2) times the difference.
            for (g, f, v) in [(ga, &fa, a), (gb, &fb, b)] {
                let norm: f32 = f.iter().map(|&(_, w)| w * w).sum();
                if norm <= 0.0 {
                    continue;
                }
                let d = (mean - v) * (1.0 / norm);
                for &(i, w) in f.iter() {
                    pages[g][i] += d * w;
                }
            }
        }
    }
}
