//! The light-map atlas: a second UV set in which no two surfaces overlap.
//!
//! Charts are the mesh's surfaces (one side of one scene polygon) grown
//! over neighbours within [`charts::MAX_ANGLE`] of the seed's normal
//! ([`charts`]): a wall that a model cuts into many triangles, or a gently
//! curved vault, is one chart. Each unfolds by projecting along its seed's
//! normal (flat parts exactly, tilted ones with a bounded stretch), in the
//! frame (among its first patches' edge directions) whose bounding box is
//! smallest. Or the input's own light-map UVs are the atlas ([`input`]).
//! Charts are padded by [`PADDING`] texels on every side (room
//! for bilinear filtering and the dilation) and packed into square pages
//! by their outline, in any of four quarter turns ([`pack`]: a skyline of
//! the charts' column profiles, so triangles interlock where shelves of
//! bounding boxes left half of each empty). Several pages are made when a
//! texel density is asked for and one page would not hold it.
//!
//! Why not xatlas: the only Rust bindings on crates.io (`xatlas-rs` 0.1.3,
//! 2019) build (14 s on one core) but bind an xatlas of that year and do
//! not expose the atlas's size, which its texel UVs need. Current xatlas
//! (PyPI `xatlas`, `bench/xatlas/sibenik_fill.py`) on Sibenik's triangles
//! at 2048 with 1 texel of padding: 6 240 charts, fill 0.622 by this
//! module's count, against 0.49 here (BENCHMARKS.md).
//!
//! Invariant (`tests/lightmap.rs`): no texel is in two charts' padded
//! profiles, every chart's padded rectangle lies inside its page, and a
//! point of a surface maps inside its chart.

pub mod charts;
mod input;
mod pack;

use crate::base::error::{Error, Result};
use crate::base::math::Vec3;
use crate::mesh::light_uv::LightUv;
use crate::mesh::Mesh;

/// Texels of padding on each side of a chart: 2 between neighbours, one
/// ring of dilation each, enough for bilinear filtering without mipmaps
/// (with shelf packing, 2 a side measured fill 0.27 on Sibenik at 2048, 1
/// a side 0.37).
pub const PADDING: u32 = 1;

/// The largest page side.
pub const MAX_SIZE: u32 = 8192;

/// One chart: a surface's plane frame and its place in a page.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Its surfaces (`Mesh::surfaces` indices), coplanar neighbours.
    pub surfaces: Vec<u32>,
    /// The plane frame: a point and two unit axes in the plane.
    pub origin: Vec3,
    pub u: Vec3,
    pub v: Vec3,
    /// The chart's lowest plane coordinates (its bounding box's corner).
    pub min: [f32; 2],
    /// Its interior size in texels (without padding).
    pub size: [u32; 2],
    /// Its page and the texel of its padded rectangle's top-left corner.
    pub page: u32,
    pub at: [u32; 2],
}

/// The charts packed into pages of `size` x `size` texels at `density`
/// texels per unit length.
#[derive(Debug, Clone)]
pub struct Atlas {
    pub size: u32,
    pub density: f32,
    pub n_pages: u32,
    pub charts: Vec<Chart>,
    /// Each surface's chart (`u32::MAX`: the surface has no elements).
    pub chart_of_surface: Vec<u32>,
    /// The input's own light-map UVs per surface, when the atlas is theirs
    /// ([`Atlas::from_input`]) rather than charted.
    pub input: Option<Vec<Option<LightUv>>>,
    /// Texel centres inside two surfaces' input UVs (0 when charted).
    pub overlapping_texels: u64,
}

/// How big the atlas is to be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AtlasSize {
    /// One page of this many texels on a side, the density fitted to fill it.
    Side(u32),
    /// This many texels per unit length, in pages of `side` (several if
    /// needed).
    Density { density: f32, side: u32 },
}

impl Atlas {
    /// Charts and packs `mesh`'s surfaces.
    pub fn build(mesh: &Mesh, size: AtlasSize) -> Result<Atlas> {
        let frames = frames(mesh);
        let side = match size {
            AtlasSize::Side(s) | AtlasSize::Density { side: s, .. } => s,
        };
        if !(4..=MAX_SIZE).contains(&side) {
            return Err(Error::setting(
                "lightmap",
                side,
                format!("the atlas side must lie in [4, {MAX_SIZE}] texels"),
            ));
        }
        let density = match size {
            AtlasSize::Density { density, .. } => {
                if !(density.is_finite() && density > 0.0) {
                    return Err(Error::setting(
                        "texel-density",
                        density,
                        "must be a positive number of texels per unit length",
                    ));
                }
                density
            }
            AtlasSize::Side(s) => fit_density(&frames, s)?,
        };
        let (charts, n_pages) = pack(&frames, density, side, matches!(size, AtlasSize::Side(_)))
            .ok_or_else(|| {
                Error::setting(
                    "lightmap",
                    side,
                    "a chart is larger than one page at this texel density: lower --texel-density",
                )
            })?;
        let mut chart_of_surface = vec![u32::MAX; mesh.surfaces().len()];
        for (i, c) in charts.iter().enumerate() {
            for &s in &c.surfaces {
                chart_of_surface[s as usize] = i as u32;
            }
        }
        Ok(Atlas {
            size: side,
            density,
            n_pages,
            charts,
            chart_of_surface,
            input: None,
            overlapping_texels: 0,
        })
    }

    /// The atlas of the light-map UVs `mesh`'s input already has (glTF
    /// `TEXCOORD_1`) on one page of `side` texels ([`input`]): an error
    /// naming the first polygon where they leave [0, 1] or are missing.
    pub fn from_input(mesh: &Mesh, side: u32) -> Result<Atlas> {
        if !(4..=MAX_SIZE).contains(&side) {
            return Err(Error::setting(
                "lightmap",
                side,
                format!("the atlas side must lie in [4, {MAX_SIZE}] texels"),
            ));
        }
        input::build(mesh, side)
    }

    /// The chart of surface `s`, if it has one.
    pub fn chart(&self, s: u32) -> Option<&Chart> {
        let i = *self.chart_of_surface.get(s as usize)?;
        self.charts.get(i as usize)
    }

    /// Point `p` of chart `c` in its page's texel coordinates (texel
    /// centres at half-integers, (0, 0) the page's top-left), by its
    /// plane frame (a charted atlas; [`Atlas::texel_at`] for any).
    pub fn texel_of(&self, c: &Chart, p: Vec3) -> [f32; 2] {
        let d = p - c.origin;
        let s = [d.dot(c.u) - c.min[0], d.dot(c.v) - c.min[1]];
        [
            (c.at[0] + PADDING) as f32 + s[0] * self.density,
            (c.at[1] + PADDING) as f32 + s[1] * self.density,
        ]
    }

    /// The world point of chart `c` at page texel coordinates `x`.
    pub fn point_of(&self, c: &Chart, x: [f32; 2]) -> Vec3 {
        let s = (x[0] - (c.at[0] + PADDING) as f32) / self.density + c.min[0];
        let t = (x[1] - (c.at[1] + PADDING) as f32) / self.density + c.min[1];
        c.origin + c.u * s + c.v * t
    }

    /// Point `p` of surface `s` in its page's texel coordinates, from the
    /// input's UVs or its chart's frame.
    pub fn texel_at(&self, s: u32, p: Vec3) -> Option<[f32; 2]> {
        if let Some(maps) = &self.input {
            let uv = maps.get(s as usize)?.as_ref()?.at(p);
            return Some([uv.x * self.size as f32, uv.y * self.size as f32]);
        }
        Some(self.texel_of(self.chart(s)?, p))
    }

    /// Point `p` of surface `s` as a glTF UV of its page ((0, 0) top-left):
    /// the input's own where the atlas is theirs.
    pub fn uv(&self, s: u32, p: Vec3) -> Option<[f32; 2]> {
        if let Some(maps) = &self.input {
            return maps.get(s as usize)?.as_ref().map(|m| m.at(p).to_array());
        }
        let x = self.texel_of(self.chart(s)?, p);
        Some([x[0] / self.size as f32, x[1] / self.size as f32])
    }
}

/// A surface's plane frame and its extent in it.
#[derive(Debug, Clone)]
struct Frame {
    surfaces: Vec<u32>,
    origin: Vec3,
    u: Vec3,
    v: Vec3,
    min: [f32; 2],
    extent: [f32; 2],
    /// Its elements' outlines in plane coordinates relative to `min`.
    polygons: Vec<Vec<[f32; 2]>>,
}

/// Each chart: the frame of smallest bounding box among its first
/// patches' edge directions.
fn frames(mesh: &Mesh) -> Vec<Frame> {
    let mut elements: Vec<Vec<usize>> = vec![Vec::new(); mesh.surfaces().len()];
    for e in 0..mesh.elements().len() {
        elements[mesh.patch_of(e).surface as usize].push(e);
    }
    let mut out = Vec::new();
    for charts::Group {
        surfaces: group,
        normal: n,
    } in charts::grow(mesh, &elements)
    {
        let polys: Vec<Vec<Vec3>> = group
            .iter()
            .flat_map(|&g| elements[g as usize].iter())
            .map(|&e| {
                let (c, n) = mesh.element_corners(e);
                c[..n].to_vec()
            })
            .collect();
        let pts: Vec<Vec3> = polys.iter().flatten().copied().collect();
        let mut dirs: Vec<Vec3> = Vec::new();
        let patches = group
            .iter()
            .flat_map(|&g| mesh.surfaces()[g as usize].patches.clone())
            .take(8);
        for p in patches {
            let patch = &mesh.patches()[p as usize];
            let k = patch.n_corners as usize;
            for i in 0..k {
                let d = patch.corners[(i + 1) % k] - patch.corners[i];
                let d = d - n * d.dot(n);
                if let Some(d) = d.try_normalize() {
                    dirs.push(d);
                }
            }
        }
        if dirs.is_empty() {
            dirs.push(n.any_orthonormal_vector());
        }
        let origin = pts[0];
        let mut best: Option<Frame> = None;
        for u in dirs {
            let v = n.cross(u);
            let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
            for &p in &pts {
                let d = p - origin;
                let q = [d.dot(u), d.dot(v)];
                for a in 0..2 {
                    lo[a] = lo[a].min(q[a]);
                    hi[a] = hi[a].max(q[a]);
                }
            }
            let extent = [hi[0] - lo[0], hi[1] - lo[1]];
            let better = best
                .as_ref()
                .is_none_or(|b| extent[0] * extent[1] < b.extent[0] * b.extent[1] * (1.0 - 1e-4));
            if better {
                best = Some(Frame {
                    surfaces: group.clone(),
                    origin,
                    u,
                    v,
                    min: lo,
                    extent,
                    polygons: Vec::new(),
                });
            }
        }
        if let Some(mut f) = best {
            f.polygons = polys
                .iter()
                .map(|poly| {
                    poly.iter()
                        .map(|&p| {
                            let d = p - f.origin;
                            [d.dot(f.u) - f.min[0], d.dot(f.v) - f.min[1]]
                        })
                        .collect()
                })
                .collect();
            out.push(f);
        }
    }
    out
}

/// Packs the charts at `density` into pages of `side` ([`pack`]), each
/// chart's frame turned as it was placed: `None` if one does not fit a
/// page, or (with `one_page`) if they need more than one.
fn pack(frames: &[Frame], density: f32, side: u32, one_page: bool) -> Option<(Vec<Chart>, u32)> {
    let (places, n_pages) = pack::pack(frames, density, side, one_page)?;
    let charts = frames
        .iter()
        .zip(places)
        .map(|(f, place)| {
            let (mut u, mut v, mut min, mut extent) = (f.u, f.v, f.min, f.extent);
            for _ in 0..place.turn {
                // (x, y) -> (y, extent_x - x): u' = v, v' = -u.
                (u, v) = (v, -u);
                min = [min[1], -(min[0] + extent[0])];
                extent = [extent[1], extent[0]];
            }
            Chart {
                surfaces: f.surfaces.clone(),
                origin: f.origin,
                u,
                v,
                min,
                size: pack::interior_of(extent, density),
                page: place.page,
                at: place.at,
            }
        })
        .collect();
    Some((charts, if frames.is_empty() { 1 } else { n_pages }))
}

/// The largest density (to 0.5 %) at which every chart fits one page of
/// `side`, by bisection from the density that would fill it unpadded.
fn fit_density(frames: &[Frame], side: u32) -> Result<f32> {
    let area: f64 = frames
        .iter()
        .map(|f| (f.extent[0] * f.extent[1]) as f64)
        .sum();
    let fits = |d: f32| pack(frames, d, side, true).is_some();
    let mut hi = if area > 0.0 {
        (side as f64 / area.sqrt()) as f32
    } else {
        1.0
    };
    let mut lo = hi;
    while !fits(lo) {
        lo *= 0.5;
        if lo < hi * 1e-6 {
            return Err(Error::setting(
                "lightmap",
                side,
                format!(
                    "{} charts with {PADDING} texels of padding do not fit one page: \
                     give --texel-density to spread them over several pages",
                    frames.len()
                ),
            ));
        }
    }
    if fits(hi) {
        return Ok(hi);
    }
    for _ in 0..40 {
        if hi / lo < 1.005 {
            break;
        }
        let mid = 0.5 * (lo + hi);
        if fits(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}
