//! Settings of both passes: plain data with documented defaults and ranges,
//! shared by the TOML scene file, the CLI and the library API.
//!
//! Sizes are in scene units; where a size is left unset it is derived from the
//! scene's bounding-box diagonal, so a scene in millimetres and the same scene
//! in metres mesh alike.

use serde::{Deserialize, Serialize};

use crate::base::error::{Error, Result};

/// Meshing: patches (shooters) and elements (receivers), Cohen et al. 1986.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MeshSettings {
    /// Largest patch edge, scene units. Default: diagonal / [`DEFAULT_PATCH_DIVISOR`].
    pub max_patch_size: Option<f32>,
    /// Largest element edge, scene units. Default: diagonal / [`DEFAULT_ELEMENT_DIVISOR`].
    pub max_element_size: Option<f32>,
    /// Passes of adaptive subdivision (0: off): after each solve, elements
    /// whose vertex radiosities differ by more than `adaptive_threshold`
    /// (relative) are split in four and the scene is solved again.
    pub adaptive_passes: u32,
    /// Relative radiosity difference across an element that splits it.
    pub adaptive_threshold: f32,
    /// Elements are not split below this edge length. Default: the element
    /// size / 8.
    pub adaptive_min_size: Option<f32>,
    /// Subdivision stops before the mesh would exceed this many elements
    /// (0: four times the initial count).
    pub adaptive_max_elements: usize,
}

/// Default patch size: the scene diagonal over this.
pub const DEFAULT_PATCH_DIVISOR: f32 = 10.0;
/// Default element size: the scene diagonal over this.
pub const DEFAULT_ELEMENT_DIVISOR: f32 = 45.0;
/// Largest number of elements a scene may be meshed into.
pub const MAX_ELEMENTS: usize = 4_000_000;

impl Default for MeshSettings {
    fn default() -> Self {
        MeshSettings {
            max_patch_size: None,
            max_element_size: None,
            adaptive_passes: 0,
            adaptive_threshold: 0.25,
            adaptive_min_size: None,
            adaptive_max_elements: 0,
        }
    }
}

impl MeshSettings {
    pub fn validate(&self) -> Result<()> {
        if self.adaptive_passes > 8 {
            return Err(Error::setting(
                "adaptive_passes",
                self.adaptive_passes,
                "must lie in 0..=8",
            ));
        }
        if !(self.adaptive_threshold.is_finite() && self.adaptive_threshold > 0.0) {
            return Err(Error::setting(
                "adaptive_threshold",
                self.adaptive_threshold,
                "must be positive",
            ));
        }
        if let Some(v) = self.adaptive_min_size {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::setting(
                    "adaptive_min_size",
                    v,
                    "must be a positive, finite size",
                ));
            }
        }
        for (name, v) in [
            ("max_patch_size", self.max_patch_size),
            ("max_element_size", self.max_element_size),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return Err(Error::setting(name, v, "must be a positive, finite size"));
                }
            }
        }
        Ok(())
    }
}

/// The hemi-cube (Cohen & Greenberg 1985).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HemicubeSettings {
    /// Pixels along the top face's side (the side faces are `resolution` x
    /// `resolution / 2`); even, 4..=4096. The paper uses 50, 150 and 200.
    pub resolution: u32,
    /// Turn each element's hemi-cube by a pseudo-random angle about its normal
    /// (seeded, deterministic) so aliasing becomes unstructured noise.
    pub rotate: bool,
    /// Seed of the rotations.
    pub seed: u64,
    /// How many mirror or filter windows deep the preprocess follows light
    /// (the paper's 3.12): 0 turns specular-to-diffuse transfer off, 1 sees
    /// through one mirror, 2 through a mirror seen in a mirror.
    pub mirror_depth: u32,
    /// Planar specular surfaces with a spread up to this (radians) act as
    /// mirrors in the preprocess; the default, 0, takes ideal mirrors only.
    pub mirror_spread: f32,
}

impl Default for HemicubeSettings {
    fn default() -> Self {
        HemicubeSettings {
            resolution: 100,
            rotate: true,
            seed: 0,
            mirror_depth: 1,
            mirror_spread: 0.0,
        }
    }
}

impl HemicubeSettings {
    pub fn validate(&self) -> Result<()> {
        let r = self.resolution;
        if !(4..=4096).contains(&r) || r % 2 != 0 {
            return Err(Error::setting(
                "hemicube resolution",
                r,
                "must be an even number in 4..=4096",
            ));
        }
        if self.mirror_depth > 2 {
            return Err(Error::setting(
                "mirror_depth",
                self.mirror_depth,
                "must be 0, 1 or 2",
            ));
        }
        if !(self.mirror_spread.is_finite() && (0.0..=1.0).contains(&self.mirror_spread)) {
            return Err(Error::setting(
                "mirror_spread",
                self.mirror_spread,
                "must lie in [0, 1] radians",
            ));
        }
        Ok(())
    }
}

/// Which transfers the preprocess includes: the paper's Figure 10 compares
/// them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Light straight from the emitters only (Figure 10a).
    Direct,
    /// Full radiosity without specular-to-diffuse transfer (Figure 10b).
    Diffuse,
    /// Everything, mirrors and filters included (Figure 10c).
    #[default]
    Full,
}

/// How a frustum finds what its pixels see (the same point sampling either
/// way: the pixel centres).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FrustumVisibility {
    /// One BVH ray per pixel centre: cost grows with log(scene size).
    #[default]
    Raycast,
    /// The paper's low-resolution z-buffer: the elements the BVH culls to
    /// the frustum drawn into an n x n item buffer (cost grows with what the
    /// frustum holds).
    Zbuffer,
}

/// The progressive-refinement solver (Cohen, Chen, Wallace, Greenberg 1988).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverSettings {
    /// Stop when the unshot power over the total emitted power falls below
    /// this (summed over the three bands). In (0, 1).
    pub threshold: f64,
    /// Stop after this many shots at most.
    pub max_shots: u64,
    /// Add the ambient term of Cohen et al. 1988 to the displayed radiosity
    /// (for previews stopped early; it has no effect on a converged solution).
    pub ambient: bool,
    /// Which transfers to include.
    pub mode: Mode,
    /// Which preprocess computes the solution.
    pub method: Method,
    /// Wall-clock seconds the preprocess may take (None: no limit). The
    /// hemi-cube solver stops shooting when it is spent; the ray-cast one
    /// also thins its final gather to fit. `ambient` fills in what is left
    /// unshot.
    pub time_limit: Option<f64>,
}

/// Which preprocess computes the diffuse solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The hemi-cube where its element x patch factors fit
    /// ([`AUTO_HEMICUBE_PAIRS`]), the ray-cast preprocess beyond.
    #[default]
    Auto,
    /// Hemi-cubes at every element seeing every patch (the paper's):
    /// memory grows as elements x patches.
    Hemicube,
    /// Clustered shooters with ray-cast transport, vertex receivers lit by
    /// shadow rays and a final gather: memory grows linearly.
    Raycast,
}

/// `auto` takes the hemi-cube up to this many element-patch pairs (about
/// 0.4 GB of factors in the worst case), the ray-cast preprocess above.
pub const AUTO_HEMICUBE_PAIRS: f64 = 2.5e7;

/// The ray-cast preprocess for large scenes: shooter clusters, Monte Carlo
/// cluster-to-cluster transport, then every mesh vertex lit by shadow rays
/// to the emitters and a final gather of the cluster solution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RaycastSettings {
    /// Shooter clusters to aim for (0: one per 64 elements, 256..=4096).
    pub clusters: u32,
    /// Rays each cluster shoots to find its transport, 16..=1048576.
    pub transport_rays: u32,
    /// Shadow rays from each vertex to the emitters, 0..=65536.
    pub light_samples: u32,
    /// Final-gather rays from each vertex, 0..=65536 (0: each vertex takes
    /// its cluster's indirect light, a quick preview).
    pub gather_rays: u32,
}

impl Default for RaycastSettings {
    fn default() -> Self {
        RaycastSettings {
            clusters: 0,
            transport_rays: 1024,
            light_samples: 64,
            gather_rays: 256,
        }
    }
}

impl RaycastSettings {
    pub fn validate(&self) -> Result<()> {
        if self.clusters > 1 << 20 {
            return Err(Error::setting(
                "clusters",
                self.clusters,
                "must lie in 0..=1048576",
            ));
        }
        if !(16..=1 << 20).contains(&self.transport_rays) {
            return Err(Error::setting(
                "transport_rays",
                self.transport_rays,
                "must lie in 16..=1048576",
            ));
        }
        for (name, v) in [
            ("light_samples", self.light_samples),
            ("gather_rays", self.gather_rays),
        ] {
            if v > 65536 {
                return Err(Error::setting(name, v, "must lie in 0..=65536"));
            }
        }
        Ok(())
    }
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            threshold: 1e-4,
            max_shots: 10_000_000,
            ambient: false,
            mode: Mode::Full,
            method: Method::Auto,
            time_limit: None,
        }
    }
}

impl SolverSettings {
    pub fn validate(&self) -> Result<()> {
        if !(self.threshold > 0.0 && self.threshold < 1.0) {
            return Err(Error::setting(
                "solver threshold",
                self.threshold,
                "must lie in (0, 1)",
            ));
        }
        if self.max_shots == 0 {
            return Err(Error::setting("max_shots", 0, "must be at least 1"));
        }
        if let Some(t) = self.time_limit {
            if !(t.is_finite() && t > 0.0) {
                return Err(Error::setting(
                    "time_limit",
                    t,
                    "must be a positive number of seconds",
                ));
            }
        }
        Ok(())
    }
}

/// Pass 2 display of the diffuse solution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RenderSettings {
    /// Samples per pixel on a regular n x n grid; a perfect square, 1..=1024.
    pub spp: u32,
    /// Samples per pixel where a pixel straddles an emitter's outline (a
    /// perfect square, >= spp): clamped-error metrics are dominated by those
    /// pixels, whose true value exceeds 1 as soon as ~6 % of them see the
    /// light. 0 turns the refinement off.
    pub edge_spp: u32,
    /// Exposure in stops for display PNGs (the EXR stays linear radiance).
    pub exposure: f32,
    /// Specular bounces followed by the postprocess (the paper: 2); beyond
    /// them specular surfaces count as diffuse. 0 shows the diffuse
    /// solution only.
    pub specular_depth: u32,
    /// Frustum resolution (pixels per side) on the first bounce and on
    /// every later one (the paper: 15 then 10).
    pub frustum: [u32; 2],
    /// Frusta per image pixel on glossy surfaces (each stands for an equal
    /// share of the pixel's samples there); ideal mirrors are followed for
    /// every sample.
    pub frusta_per_pixel: u32,
    /// Rotate each frustum about its axis by a random angle per image
    /// pixel (the paper's antialiasing, Figure 6b); off shows the plaid
    /// aliasing of Figure 6a.
    pub rotate_frusta: bool,
    /// Seed of the frustum rotations.
    pub seed: u64,
    /// Ray casting or z-buffering of the frusta.
    pub frustum_visibility: FrustumVisibility,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            spp: 64,
            edge_spp: 256,
            exposure: 0.0,
            specular_depth: 2,
            frustum: [15, 10],
            frusta_per_pixel: 1,
            rotate_frusta: true,
            seed: 0,
            frustum_visibility: FrustumVisibility::Raycast,
        }
    }
}

/// The side of the sample grid for `spp` samples, if it is a perfect square.
pub fn grid_side(spp: u32) -> Option<u32> {
    let s = (spp as f64).sqrt().round() as u32;
    (s * s == spp && s > 0).then_some(s)
}

impl RenderSettings {
    pub fn validate(&self) -> Result<()> {
        if !(1..=1024).contains(&self.spp) || grid_side(self.spp).is_none() {
            return Err(Error::setting(
                "spp",
                self.spp,
                "must be a perfect square in 1..=1024 (1, 4, 9, 16, ...)",
            ));
        }
        if self.edge_spp != 0
            && (!(1..=65536).contains(&self.edge_spp) || grid_side(self.edge_spp).is_none())
        {
            return Err(Error::setting(
                "edge_spp",
                self.edge_spp,
                "must be 0 or a perfect square in 1..=65536",
            ));
        }
        if !(self.exposure.is_finite() && self.exposure.abs() <= 64.0) {
            return Err(Error::setting(
                "exposure",
                self.exposure,
                "must lie in [-64, 64] stops",
            ));
        }
        if self.specular_depth > 8 {
            return Err(Error::setting(
                "specular_depth",
                self.specular_depth,
                "must lie in 0..=8 (each bounce multiplies the cost by a frustum)",
            ));
        }
        for n in self.frustum {
            if !(1..=64).contains(&n) {
                return Err(Error::setting(
                    "frustum",
                    n,
                    "frustum resolutions must lie in 1..=64",
                ));
            }
        }
        if !(1..=64).contains(&self.frusta_per_pixel) {
            return Err(Error::setting(
                "frusta_per_pixel",
                self.frusta_per_pixel,
                "must lie in 1..=64",
            ));
        }
        Ok(())
    }
}

/// All settings of one render.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    pub mesh: MeshSettings,
    pub hemicube: HemicubeSettings,
    pub solver: SolverSettings,
    pub raycast: RaycastSettings,
    pub render: RenderSettings,
}

impl Settings {
    pub fn validate(&self) -> Result<()> {
        self.mesh.validate()?;
        self.hemicube.validate()?;
        self.solver.validate()?;
        self.raycast.validate()?;
        self.render.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_absurd_values_are_not() {
        assert!(Settings::default().validate().is_ok());
        let mut s = Settings::default();
        s.hemicube.resolution = 0;
        assert!(s.validate().is_err());
        s.hemicube.resolution = 101;
        assert!(s.validate().is_err());
        let mut s = Settings::default();
        s.render.spp = 15;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("perfect square"));
        let mut s = Settings::default();
        s.mesh.max_element_size = Some(-1.0);
        assert!(s.validate().is_err());
        let mut s = Settings::default();
        s.solver.threshold = 0.0;
        assert!(s.validate().is_err());
        assert_eq!(grid_side(16), Some(4));
        assert_eq!(grid_side(17), None);
    }
}
