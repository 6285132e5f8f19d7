//! The atlas the input already has: its light-map UVs (glTF `TEXCOORD_1`,
//! [`crate::mesh::light_uv`]) scaled to one page of `side` texels, instead
//! of charting.
//!
//! Charts are the input's UV islands (front surfaces whose corners meet at
//! one place with one UV), so their texels are lit in parallel as charted
//! ones are; a texel two islands touch takes the mean of both (the
//! assembly in `lightmap`). The back of a two-sided surface shows its
//! front's texels: one UV set has room for one side.
//!
//! Refused, naming the first polygon's place: corners outside [0, 1] (a
//! light map does not wrap), and surfaces without light-map UVs beside ones
//! that have them. Counted and reported: texel centres inside two
//! surfaces' UVs (overlapping islands).

use std::collections::HashMap;

use crate::base::error::{Error, Location, Result};
use crate::base::math::Vec3;
use crate::mesh::light_uv::LightUv;
use crate::mesh::Mesh;

use super::{Atlas, Chart, PADDING};

/// Builds the atlas of `mesh`'s own light-map UVs at `side` texels.
pub(super) fn build(mesh: &Mesh, side: u32) -> Result<Atlas> {
    let input = mesh.light_uv_input();
    if let Some((n, first)) = &input.outside {
        return Err(Error::invalid(
            Location::file(first),
            format!(
                "TEXCOORD_1 leaves [0, 1] on {n} triangle(s) (first here): a light map cannot wrap; \
                 give --rechart to chart the surfaces anew"
            ),
        ));
    }
    if let Some((n, first)) = &input.missing {
        return Err(Error::invalid(
            Location::file(first),
            format!(
                "{n} polygon(s) have no TEXCOORD_1 beside {} that have (first here): \
                 give --rechart to chart every surface anew",
                input.n_surfaces
            ),
        ));
    }
    let n = mesh.surfaces().len();
    let maps: Vec<Option<LightUv>> = (0..n as u32).map(|s| mesh.light_uv(s).copied()).collect();
    let mut elements: Vec<Vec<usize>> = vec![Vec::new(); n];
    for e in 0..mesh.elements().len() {
        elements[mesh.patch_of(e).surface as usize].push(e);
    }
    let texel = |s: usize, p: Vec3| -> [f32; 2] {
        let uv = maps[s].map_or(glam::Vec2::ZERO, |m| m.at(p));
        [uv.x * side as f32, uv.y * side as f32]
    };
    let islands = islands(mesh, &maps, &elements);
    let mut charts = Vec::new();
    let mut chart_of_surface = vec![u32::MAX; n];
    for surfaces in islands {
        let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
        for &s in &surfaces {
            for &e in &elements[s as usize] {
                let (c, k) = mesh.element_corners(e);
                for &p in &c[..k] {
                    let t = texel(s as usize, p);
                    for a in 0..2 {
                        lo[a] = lo[a].min(t[a]);
                        hi[a] = hi[a].max(t[a]);
                    }
                }
            }
        }
        let at = lo.map(|v| {
            (v.floor().max(0.0) as u32)
                .min(side - 1)
                .saturating_sub(PADDING)
        });
        let size: [u32; 2] = std::array::from_fn(|a| {
            let end = ((hi[a].ceil().max(0.0) as u32) + PADDING).min(side);
            end.max(at[a] + 2 * PADDING + 1).min(side) - at[a] - 2 * PADDING
        });
        for &s in &surfaces {
            chart_of_surface[s as usize] = charts.len() as u32;
        }
        charts.push(Chart {
            surfaces,
            origin: Vec3::ZERO,
            u: Vec3::X,
            v: Vec3::Y,
            min: [0.0; 2],
            size,
            page: 0,
            at,
        });
    }
    // The back of a two-sided surface shows its front's texels.
    for (s, surface) in mesh.surfaces().iter().enumerate() {
        if surface.is_back && s > 0 && !elements[s].is_empty() {
            chart_of_surface[s] = chart_of_surface[s - 1];
        }
    }
    let (mut area, mut texels) = (0f64, 0f64);
    for (s, list) in elements.iter().enumerate() {
        for &e in list {
            let (c, k) = mesh.element_corners(e);
            for j in 1..k - 1 {
                let (a, b, d) = (c[0], c[j], c[j + 1]);
                area += (b - a).cross(d - a).length() as f64 / 2.0;
                let (ta, tb, td) = (texel(s, a), texel(s, b), texel(s, d));
                texels += cross2(ta, tb, td).abs() as f64 / 2.0;
            }
        }
    }
    let density = if area > 0.0 {
        (texels / area).sqrt() as f32
    } else {
        1.0
    };
    let overlapping = overlapping_texels(mesh, &elements, &charts, side, &texel);
    Ok(Atlas {
        size: side,
        density,
        n_pages: 1,
        charts,
        chart_of_surface,
        input: Some(maps),
        overlapping_texels: overlapping,
    })
}

/// Twice the signed area of 2D triangle `a b c`.
fn cross2(a: [f32; 2], b: [f32; 2], c: [f32; 2]) -> f32 {
    (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
}

/// The front surfaces with elements grouped into UV islands: two join
/// where a corner of each lies at one place (to 1e-6 of the scene) with
/// one UV (to 1e-6), by union-find, each island's members ascending.
fn islands(mesh: &Mesh, maps: &[Option<LightUv>], elements: &[Vec<usize>]) -> Vec<Vec<u32>> {
    let n = maps.len();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn root(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            let up = parent[parent[i as usize] as usize];
            parent[i as usize] = up;
            i = up;
        }
        i
    }
    let q = 1e6 / mesh.diagonal().max(f32::MIN_POSITIVE);
    let mut first: HashMap<[i64; 5], u32> = HashMap::new();
    let front = |s: usize| !mesh.surfaces()[s].is_back && !elements[s].is_empty();
    for s in (0..n).filter(|&s| front(s)) {
        let Some(m) = maps[s] else { continue };
        for &e in &elements[s] {
            let (c, k) = mesh.element_corners(e);
            for &p in &c[..k] {
                let uv = m.at(p);
                let key = [
                    (p.x * q).round() as i64,
                    (p.y * q).round() as i64,
                    (p.z * q).round() as i64,
                    (uv.x * 1e6).round() as i64,
                    (uv.y * 1e6).round() as i64,
                ];
                let f = *first.entry(key).or_insert(s as u32);
                let (ra, rb) = (root(&mut parent, f), root(&mut parent, s as u32));
                if ra != rb {
                    parent[ra.max(rb) as usize] = ra.min(rb);
                }
            }
        }
    }
    let mut groups: Vec<Vec<u32>> = Vec::new();
    let mut index = vec![u32::MAX; n];
    for s in (0..n).filter(|&s| front(s)) {
        let r = root(&mut parent, s as u32) as usize;
        if index[r] == u32::MAX {
            index[r] = groups.len() as u32;
            groups.push(Vec::new());
        }
        groups[index[r] as usize].push(s as u32);
    }
    groups
}

/// Texel centres strictly inside the UVs of two different surfaces.
fn overlapping_texels(
    mesh: &Mesh,
    elements: &[Vec<usize>],
    charts: &[Chart],
    side: u32,
    texel: &dyn Fn(usize, Vec3) -> [f32; 2],
) -> u64 {
    let mut owner = vec![u32::MAX; (side * side) as usize];
    let mut overlapping = vec![false; (side * side) as usize];
    for &s in charts.iter().flat_map(|c| &c.surfaces) {
        for &e in &elements[s as usize] {
            let (c, k) = mesh.element_corners(e);
            let t: Vec<[f32; 2]> = c[..k].iter().map(|&p| texel(s as usize, p)).collect();
            for j in 1..k - 1 {
                let tri = [t[0], t[j], t[j + 1]];
                let d = cross2(tri[0], tri[1], tri[2]);
                if d == 0.0 {
                    continue;
                }
                let lo = |a: usize| tri.iter().map(|v| v[a]).fold(f32::INFINITY, f32::min);
                let hi = |a: usize| tri.iter().map(|v| v[a]).fold(f32::NEG_INFINITY, f32::max);
                let x0 = (lo(0).floor().max(0.0) as u32).min(side);
                let x1 = (hi(0).ceil().max(0.0) as u32).min(side);
                let y0 = (lo(1).floor().max(0.0) as u32).min(side);
                let y1 = (hi(1).ceil().max(0.0) as u32).min(side);
                for y in y0..y1 {
                    for x in x0..x1 {
                        let p = [x as f32 + 0.5, y as f32 + 0.5];
                        let inside = (0..3).all(|i| cross2(tri[i], tri[(i + 1) % 3], p) / d > 1e-4);
                        if !inside {
                            continue;
                        }
                        let i = (y * side + x) as usize;
                        if owner[i] == u32::MAX {
                            owner[i] = s;
                        } else if owner[i] != s {
                            overlapping[i] = true;
                        }
                    }
                }
            }
        }
    }
    overlapping.iter().filter(|&&o| o).count() as u64
}
