//! Export: a saved [`Solution`] baked into files other programs read: glTF
//! 2.0 (GLB, or `.gltf` with an embedded buffer) for engines and viewers,
//! binary PLY with vertex colours for MeshLab and CloudCompare.
//!
//! The two-pass method's preprocess is view-independent, so its diffuse
//! part can be drawn by any rasteriser as a Gouraud-shaded mesh: this
//! module writes exactly what the two-pass image's diffuse part
//! interpolates (`postprocess::display`), per vertex.
//!
//! Convention for values above 1 (docs/export.md): materials are
//! `KHR_materials_unlit`; `COLOR_0` is `clamp(L x 2^exposure, 0, 1)`
//! (linear, float VEC3), with `exposure` in stops as for `twopass render`'s
//! PNG output, and the unscaled radiance L (W sr^-1 m^-2) is in the float
//! VEC3 attribute `_RADIANCE`; `asset.extras.twopass` records the exposure.
//! On textured primitives both hold the irradiance part H / pi, which the
//! viewer multiplies by `baseColorFactor` (kd) and `baseColorTexture`.
//! Baking rules (winding, vertex and triangle counts): [`bake`].
//!
//! ```no_run
//! use twopass::output::export::{self, ExportOptions};
//! let solution = twopass::Solution::load("room.tpsol".as_ref())?;
//! let glb: Vec<u8> = export::glb(&solution, &ExportOptions::default())?;
//! # Ok::<(), twopass::Error>(())
//! ```

pub mod bake;
pub mod gltf;
mod ply;
pub mod seal;

use std::path::Path;

use crate::base::error::{Error, Location, Result};
use crate::output::falsecolor::Scale;
use crate::Solution;
pub use bake::{bake, Baked};

/// What the vertex colours show.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Quantity {
    /// The outgoing diffuse radiance (the default; see the module).
    #[default]
    Radiance,
    /// The illuminance (lux) on the surface at each vertex
    /// ([`crate::render::postprocess::Postprocess::vertex_irradiance`] x
    /// 683, `scene::units::luminous`): `COLOR_0` its false colour (viridis
    /// on `scale`, the automatic one when `None`, linear or over
    /// `decades`), `_ILLUMINANCE` (float SCALAR; PLY `illuminance`) the
    /// lux; every element baked untextured (H does not show the texture).
    Illuminance {
        scale: Option<f64>,
        decades: Option<f64>,
    },
}

/// How to export.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportOptions {
    /// Exposure in stops: `COLOR_0` (and PLY's colours) show the radiance
    /// times 2^exposure, clamped to [0, 1]. The default is `twopass
    /// render`'s (0).
    pub exposure: f32,
    /// glTF: add a node holding the scene's camera (after the objects'
    /// nodes) when the solution has one.
    pub camera: bool,
    /// Split element edges at T-junctions so the mesh is watertight
    /// ([`seal`]); the default. Off, each element is its own
    /// `corners - 2` triangles (the counts [`bake`] documents).
    pub seal: bool,
    /// What the vertex colours show ([`Quantity::Radiance`] by default).
    pub quantity: Quantity,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            exposure: crate::scene::settings::RenderSettings::default().exposure,
            camera: true,
            seal: true,
            quantity: Quantity::Radiance,
        }
    }
}

impl ExportOptions {
    /// The factor the exposure applies: 2^exposure.
    pub fn scale(&self) -> f32 {
        2f32.powf(self.exposure)
    }

    /// The false-colour scale of an illuminance export of `lux` (the
    /// given top, or the automatic one); `None` for radiance.
    pub fn illuminance_scale(&self, lux: &[f32]) -> Result<Option<Scale>> {
        let Quantity::Illuminance { scale, decades } = self.quantity else {
            return Ok(None);
        };
        match scale {
            Some(m) => Scale::new(m, decades).map(Some),
            None => {
                let v: Vec<f64> = lux.iter().map(|&l| l as f64).collect();
                Scale::auto(&v, decades).map(Some)
            }
        }
    }

    /// A finite exposure within render's range, [-64, 64] stops; an
    /// illuminance scale's top and decades as `render --falsecolor` takes
    /// them.
    pub fn validate(&self) -> Result<()> {
        if let Quantity::Illuminance { scale, decades } = self.quantity {
            Scale::new(scale.unwrap_or(1.0), decades)?;
        }
        if !(self.exposure.is_finite() && self.exposure.abs() <= 64.0) {
            return Err(Error::setting(
                "exposure",
                self.exposure,
                "must lie in [-64, 64] stops",
            ));
        }
        Ok(())
    }
}

/// The file formats, chosen by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Binary glTF (`.glb`).
    Glb,
    /// glTF JSON with the buffer as a base64 data URI (`.gltf`).
    Gltf,
    /// Binary little-endian PLY (`.ply`).
    Ply,
}

impl Format {
    /// The format of `path`'s extension (case-insensitive); an error naming
    /// the file otherwise.
    pub fn of_path(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("glb") => Ok(Format::Glb),
            Some("gltf") => Ok(Format::Gltf),
            Some("ply") => Ok(Format::Ply),
            _ => Err(Error::invalid(
                Location::file(path),
                "cannot tell the export format: the output must end in .glb, .gltf or .ply",
            )),
        }
    }
}

/// What an export wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Exported {
    pub format: Format,
    pub bytes: usize,
    pub vertices: usize,
    pub triangles: usize,
}

/// The solution as binary glTF (GLB), in memory.
pub fn glb(solution: &Solution, options: &ExportOptions) -> Result<Vec<u8>> {
    Ok(encode(solution, options, Format::Glb)?.0)
}

/// The solution as a self-contained `.gltf` (JSON, buffer in a data URI).
pub fn gltf(solution: &Solution, options: &ExportOptions) -> Result<Vec<u8>> {
    Ok(encode(solution, options, Format::Gltf)?.0)
}

/// The solution as binary little-endian PLY.
pub fn ply(solution: &Solution, options: &ExportOptions) -> Result<Vec<u8>> {
    Ok(encode(solution, options, Format::Ply)?.0)
}

/// The bytes of `format`, with the baked vertex and triangle counts.
pub fn encode(
    solution: &Solution,
    options: &ExportOptions,
    format: Format,
) -> Result<(Vec<u8>, usize, usize)> {
    options.validate()?;
    let lux = match options.quantity {
        Quantity::Radiance => None,
        Quantity::Illuminance { .. } => Some(vertex_lux(solution)?),
    };
    // PLY has no textures: it takes every element untextured (B / pi);
    // nor does illuminance, which the texture does not change.
    let textures = format != Format::Ply && lux.is_none();
    let baked = bake::bake_lux(solution, textures, options.seal, lux.as_deref());
    let scale = match &lux {
        Some(_) => {
            let all: Vec<f32> = baked
                .primitives()
                .flat_map(|p| p.illuminance.iter().copied())
                .collect();
            options.illuminance_scale(&all)?
        }
        None => None,
    };
    let bytes = match format {
        Format::Glb => gltf::pack_glb(&gltf::document(solution, &baked, options, scale)?)?,
        Format::Gltf => gltf::pack_gltf(&gltf::document(solution, &baked, options, scale)?),
        Format::Ply => ply::encode(&baked, options, scale),
    };
    Ok((bytes, baked.n_vertices(), baked.n_triangles()))
}

/// The illuminance (lux) at every mesh vertex of `solution`:
/// [`crate::render::postprocess::Postprocess::vertex_irradiance`] at its
/// defaults (16 direct estimates, 256 gather rays on black surfaces, as
/// `twopass illuminance`'s sensors), x 683 by the luminance weights.
pub fn vertex_lux(solution: &Solution) -> Result<Vec<f32>> {
    use crate::render::postprocess::{IrradianceSettings, Postprocess};
    let render = crate::scene::settings::RenderSettings {
        direct: crate::scene::settings::DirectLighting::Pixel,
        ..Default::default()
    };
    let post = Postprocess::new(solution, &render)?;
    Ok(post
        .vertex_irradiance(&IrradianceSettings::default())
        .into_iter()
        .map(|h| crate::scene::units::luminous(h) as f32)
        .collect())
}

/// Writes the solution to `path` in the format its extension names,
/// atomically (a failed export leaves no partial file).
pub fn write(path: &Path, solution: &Solution, options: &ExportOptions) -> Result<Exported> {
    let format = Format::of_path(path)?;
    let (bytes, vertices, triangles) = encode(solution, options, format)?;
    crate::base::image::atomic_write(path, |f| {
        use std::io::Write;
        f.write_all(&bytes).map_err(|e| Error::io(path, e))
    })?;
    Ok(Exported {
        format,
        bytes: bytes.len(),
        vertices,
        triangles,
    })
}
