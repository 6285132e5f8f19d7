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
use crate::Solution;
pub use bake::{bake, Baked};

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
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            exposure: crate::scene::settings::RenderSettings::default().exposure,
            camera: true,
            seal: true,
        }
    }
}

impl ExportOptions {
    /// The factor the exposure applies: 2^exposure.
    pub fn scale(&self) -> f32 {
        2f32.powf(self.exposure)
    }

    /// A finite exposure within render's range, [-64, 64] stops.
    pub fn validate(&self) -> Result<()> {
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
    // PLY has no textures: it takes every element untextured (B / pi).
    let baked = bake::bake_with(solution, format != Format::Ply, options.seal);
    let bytes = match format {
        Format::Glb => gltf::pack_glb(&gltf::document(solution, &baked, options)?)?,
        Format::Gltf => gltf::pack_gltf(&gltf::document(solution, &baked, options)?),
        Format::Ply => ply::encode(&baked, options),
    };
    Ok((bytes, baked.n_vertices(), baked.n_triangles()))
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
