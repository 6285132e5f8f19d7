//! Light maps: a saved [`Solution`] baked into a UV atlas and a texture of
//! its lighting over it, as the engines that show baked lighting take it
//! (three.js, Babylon.js, Godot, Unity, Unreal): a second UV set
//! (`TEXCOORD_1`) in which no two surfaces overlap, and per texel the
//! irradiance the solution gives there, so a large wall of few vertices
//! still shows a sharp sun patch and soft contact shadows.
//!
//! Stages: [`atlas`] charts the mesh's surfaces and packs them;
//! [`texels`] lights each texel (direct light by shadow rays at its
//! sub-points, the rest from the solution's split, no leaks); here the
//! empty texels are dilated from their neighbours, [`seams`] stitches the
//! cuts through smooth surfaces, the mesh is baked
//! sealed (`export::seal`) with one vertex per surface, and the GLB is
//! written with the light map (docs/export.md states the convention).
//!
//! Invariants (`tests/lightmap.rs`): texels equal the closed forms (a
//! plane under a point light: rho I cos^3 / (pi h^2); a sun's shadow edge
//! behind a box where the geometry puts it); nothing lights the floor
//! under a box or the dark side of a wall; texels across a seam agree; the
//! Khronos validator finds nothing.

pub mod atlas;
pub mod seams;
pub mod texels;

use std::path::{Path, PathBuf};

use crate::base::color::Rgb;
use crate::base::error::{Error, Result};
use crate::base::image::{atomic_write, Image};
use crate::base::progress::Progress;
use crate::output::export::bake::{bake_charted, Baked};
use crate::output::export::gltf::{self, PagePngs};
use crate::output::export::ExportOptions;
use crate::Solution;

pub use atlas::{Atlas, AtlasSize};

/// How to bake a light map.
#[derive(Debug, Clone, PartialEq)]
pub struct LightmapOptions {
    pub size: AtlasSize,
    /// Sub-points on a side of each texel (1..=8; 3 gives 9 per texel).
    pub samples: u32,
    /// The GLB's exposure (stops) and camera node, as `export`'s.
    pub export: ExportOptions,
    pub seed: u64,
    /// Chart the surfaces even where the input has its own light-map UVs
    /// (`TEXCOORD_1`), which are otherwise kept as the atlas.
    pub rechart: bool,
}

impl Default for LightmapOptions {
    fn default() -> Self {
        LightmapOptions {
            size: AtlasSize::Side(1024),
            samples: 3,
            export: ExportOptions::default(),
            seed: 0,
            rechart: false,
        }
    }
}

/// A baked light map.
#[derive(Debug)]
pub struct LightMap {
    pub atlas: Atlas,
    /// Per page: the radiance L each texel shows (W sr^-1 m^-2).
    pub radiance: Vec<Image>,
    /// Per page: the light map, L / kd (`texels`).
    pub irradiance: Vec<Image>,
    /// Texels lit from the solution (before the dilation).
    pub covered: u64,
    /// The mesh as baked, with `TEXCOORD_1`.
    pub baked: Baked,
    /// Seconds: the atlas, the texels.
    pub seconds_atlas: f64,
    pub seconds_texels: f64,
}

impl LightMap {
    /// Covered texels over all pages' texels.
    pub fn fill_ratio(&self) -> f64 {
        let total = self.atlas.n_pages as f64 * (self.atlas.size as f64).powi(2);
        self.covered as f64 / total.max(1.0)
    }
}

/// Bakes `solution`'s light map.
pub fn bake(
    solution: &Solution,
    options: &LightmapOptions,
    progress: &dyn Progress,
) -> Result<LightMap> {
    options.export.validate()?;
    let t0 = std::time::Instant::now();
    let mesh = solution.mesh();
    let keep_input = !options.rechart && mesh.light_uv_input().n_surfaces > 0;
    let atlas = match options.size {
        AtlasSize::Side(side) | AtlasSize::Density { side, .. } if keep_input => {
            Atlas::from_input(mesh, side)?
        }
        size => Atlas::build(mesh, size)?,
    };
    let seconds_atlas = t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    let lighting = texels::Lighting::new(solution, options.samples, options.seed)?;
    let total: u64 = atlas.charts.iter().map(texels::padded_texels).sum();
    progress.start("texels", total);
    let lit = lighting.light_charts(&atlas, progress);
    progress.finish();
    let side = atlas.size;
    let n = (side * side) as usize;
    let pages = atlas.n_pages as usize;
    let mut radiance = vec![vec![Rgb::BLACK; n]; pages];
    let mut irradiance = vec![vec![Rgb::BLACK; n]; pages];
    let mut covered_mask = vec![vec![false; n]; pages];
    let mut covered = 0u64;
    // A texel two charts light (input islands that touch: charted ones
    // never do) takes their mean.
    let mut shared: Vec<(usize, usize)> = Vec::new();
    let mut count = vec![vec![0u32; n]; pages];
    for (c, texels) in atlas.charts.iter().zip(&lit) {
        let g = c.page as usize;
        for &(x, y, l, m) in texels {
            let i = (y * side + x) as usize;
            radiance[g][i] += l;
            irradiance[g][i] += m;
            count[g][i] += 1;
            if count[g][i] == 2 {
                shared.push((g, i));
            }
            if !covered_mask[g][i] {
                covered_mask[g][i] = true;
                covered += 1;
            }
        }
    }
    for (g, i) in shared {
        let inv = 1.0 / count[g][i] as f32;
        radiance[g][i] *= inv;
        irradiance[g][i] *= inv;
    }
    for g in 0..pages {
        dilate(
            side,
            &mut covered_mask[g],
            &mut [&mut radiance[g], &mut irradiance[g]],
            atlas::PADDING + 1,
        );
    }
    let seam_points = seams::seam_points(mesh, &atlas);
    for layer in [&mut radiance, &mut irradiance] {
        seams::stitch(&seam_points, side, layer);
        for px in layer.iter_mut().flatten() {
            *px = px.map(|v| v.max(0.0));
        }
    }
    let seconds_texels = t1.elapsed().as_secs_f64();
    let page_of: Vec<u32> = (0..mesh.surfaces().len() as u32)
        .map(|s| atlas.chart(s).map_or(0, |c| c.page))
        .collect();
    let mut baked = bake_charted(solution, true, options.export.seal, Some(&page_of));
    for o in &mut baked.objects {
        for p in &mut o.primitives {
            p.uv1 = p
                .surfaces
                .iter()
                .zip(&p.positions)
                .map(|(&s, &q)| atlas.uv(s, q.into()).unwrap_or([0.0; 2]))
                .collect();
        }
    }
    let image = |px: Vec<Rgb>| Image::from_pixels(side, side, px);
    Ok(LightMap {
        atlas,
        radiance: radiance.into_iter().map(image).collect(),
        irradiance: irradiance.into_iter().map(image).collect(),
        covered,
        baked,
        seconds_atlas,
        seconds_texels,
    })
}

/// Fills texels outside every chart from their covered neighbours (the
/// mean of the covered ones among the eight), `passes` rings outwards, so
/// bilinear filtering and mip-mapping at a chart's edge read its own light,
/// not black.
fn dilate(side: u32, covered: &mut [bool], layers: &mut [&mut Vec<Rgb>], passes: u32) {
    let s = side as i64;
    for _ in 0..passes {
        let mut fill: Vec<(usize, Vec<Rgb>)> = Vec::new();
        for y in 0..s {
            for x in 0..s {
                let i = (y * s + x) as usize;
                if covered[i] {
                    continue;
                }
                let mut sums = vec![Rgb::BLACK; layers.len()];
                let mut k = 0;
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let (nx, ny) = (x + dx, y + dy);
                        if (dx, dy) == (0, 0) || nx < 0 || ny < 0 || nx >= s || ny >= s {
                            continue;
                        }
                        let j = (ny * s + nx) as usize;
                        if covered[j] {
                            for (sum, layer) in sums.iter_mut().zip(layers.iter()) {
                                *sum += layer[j];
                            }
                            k += 1;
                        }
                    }
                }
                if k > 0 {
                    let inv = 1.0 / k as f32;
                    fill.push((i, sums.into_iter().map(|v| v * inv).collect()));
                }
            }
        }
        if fill.is_empty() {
            break;
        }
        for (i, vals) in fill {
            covered[i] = true;
            for (layer, v) in layers.iter_mut().zip(vals) {
                layer[i] = v;
            }
        }
    }
}

/// The files [`write`] makes beside the GLB: per page, the HDR light map
/// (EXR, linear, L / kd) and its 8-bit sRGB PNG (after the exposure), page
/// 0 as `OUT.lightmap.exr` / `.png`, page k as `OUT.lightmap-k.exr`.
pub fn beside(glb: &Path, page: u32, ext: &str) -> PathBuf {
    let stem = glb
        .file_stem()
        .map_or("out".into(), |s| s.to_string_lossy().into_owned());
    let name = match page {
        0 => format!("{stem}.lightmap.{ext}"),
        k => format!("{stem}.lightmap-{k}.{ext}"),
    };
    glb.with_file_name(name)
}

/// What [`write`] wrote.
#[derive(Debug, Clone)]
pub struct Written {
    pub files: Vec<(PathBuf, usize)>,
}

/// The GLB of `lm` (with `TEXCOORD_1`, the lit and light-map images per
/// page), in memory.
pub fn glb(solution: &Solution, lm: &LightMap, export: &ExportOptions) -> Result<Vec<u8>> {
    let mut pages = Vec::new();
    for (l, m) in lm.radiance.iter().zip(&lm.irradiance) {
        pages.push(PagePngs {
            lit: l.to_png(export.exposure)?,
            light_map: m.to_png(export.exposure)?,
        });
    }
    let doc = gltf::document_lit(solution, &lm.baked, export, &pages)?;
    gltf::pack_glb(&doc)
}

/// Writes `path` (it must end in `.glb`) and, beside it, each page's light
/// map as EXR and PNG ([`beside`]); every file atomically, the GLB last.
pub fn write(
    path: &Path,
    solution: &Solution,
    lm: &LightMap,
    export: &ExportOptions,
) -> Result<Written> {
    if !path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("glb"))
    {
        return Err(Error::invalid(
            crate::base::error::Location::file(path),
            "the light-mapped output must end in .glb",
        ));
    }
    let bytes = glb(solution, lm, export)?;
    let mut files = Vec::new();
    for (g, m) in lm.irradiance.iter().enumerate() {
        for ext in ["exr", "png"] {
            let p = beside(path, g as u32, ext);
            m.write(&p, export.exposure)?;
            let size = std::fs::metadata(&p).map_err(|e| Error::io(&p, e))?.len();
            files.push((p, size as usize));
        }
    }
    atomic_write(path, |f| {
        use std::io::Write;
        f.write_all(&bytes).map_err(|e| Error::io(path, e))
    })?;
    files.insert(0, (path.to_path_buf(), bytes.len()));
    Ok(Written { files })
}
