//! Settings of both passes: plain data with documented defaults and ranges,
//! shared by the TOML scene file, the CLI and the library API.
//!
//! Sizes are in scene units; where a size is left unset it is derived from the
//! scene's bounding-box diagonal, so a scene in millimetres and the same scene
//! in metres mesh alike.

use serde::{Deserialize, Serialize};

use crate::base::error::{Error, Result};

mod declare;
use declare::{settings_group, value_enum};

settings_group! {
    /// Meshing: patches (shooters) and elements (receivers), Cohen et al. 1986.
    pub struct MeshSettings, flags MeshFlags {
        /// Largest patch edge, scene units. Default: diagonal / [`DEFAULT_PATCH_DIVISOR`].
        max_patch_size: Option<f32> = None,
            flag f32 => Some, [long = "patch-size", value_name = "PATCH_SIZE",
                help = "Largest patch edge in scene units [default: scene diagonal / 10]"];
        /// Largest element edge, scene units. Default: diagonal / [`DEFAULT_ELEMENT_DIVISOR`].
        max_element_size: Option<f32> = None,
            flag f32 => Some, [long = "element-size", value_name = "ELEMENT_SIZE",
                help = "Largest element edge in scene units [default: scene diagonal / 45]"];
        /// Passes of adaptive subdivision (0: off): after each solve, elements
        /// whose vertex radiosities differ by more than `adaptive_threshold`
        /// (relative) are split in four and the scene is solved again.
        adaptive_passes: u32 = 0,
            flag u32, [long = "adaptive", value_name = "ADAPTIVE",
                help = "Passes of adaptive subdivision where the radiosity varies across an element, 0..=8 [default: 0]"];
        /// Relative radiosity difference across an element that splits it.
        adaptive_threshold: f32 = 0.25,
            flag f32, [long,
                help = "Relative difference between an element's radiosity and the value interpolated at its centre that splits it [default: 0.25]"];
        /// Elements are not split below this edge length. Default: the element
        /// size / 8.
        adaptive_min_size: Option<f32> = None, flag f32 => Some, [skip];
        /// Subdivision stops before the mesh would exceed this many elements
        /// (0: four times the initial count).
        adaptive_max_elements: usize = 0, flag usize, [skip];
    }
}

/// Default patch size: the scene diagonal over this.
pub const DEFAULT_PATCH_DIVISOR: f32 = 10.0;
/// Default element size: the scene diagonal over this.
pub const DEFAULT_ELEMENT_DIVISOR: f32 = 45.0;
/// Largest number of elements a scene may be meshed into.
pub const MAX_ELEMENTS: usize = 4_000_000;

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

settings_group! {
    /// The hemi-cube (Cohen & Greenberg 1985).
    pub struct HemicubeSettings, flags HemicubeFlags {
        /// Pixels along the top face's side (the side faces are `resolution` x
        /// `resolution / 2`); even, 4..=4096. The paper uses 50, 150 and 200.
        resolution: u32 = 100,
            flag u32, [long = "hemicube-resolution", value_name = "HEMICUBE_RESOLUTION",
                help = "Hemi-cube resolution, even, 4..=4096 [default: 100]"];
        /// Turn each element's hemi-cube by a pseudo-random angle about its normal
        /// (seeded, deterministic) so aliasing becomes unstructured noise.
        rotate: bool = true,
            flag bool => std::ops::Not::not, [long = "no-rotate", num_args = 0,
                default_missing_value = "true", hide_possible_values = true,
                help = "Do not rotate each element's hemi-cube about its normal (rotation turns aliasing into noise)"];
        /// Seed of the rotations.
        seed: u64 = 0,
            flag u64, [long,
                help = "Seed of all pseudo-random choices (hemi-cube and frustum rotations, path-tracer samples) [default: 0]"];
        /// How many mirror or filter windows deep the preprocess follows light
        /// (the paper's 3.12): 0 turns specular-to-diffuse transfer off, 1 sees
        /// through one mirror, 2 through a mirror seen in a mirror.
        mirror_depth: u32 = 1,
            flag u32, [long,
                help = "Mirrors (and filters) followed by the preprocess, 0..=2 deep [default: 1]"];
        /// Planar specular surfaces with a spread up to this (radians) act as
        /// mirrors in the preprocess; the default, 0, takes ideal mirrors only.
        mirror_spread: f32 = 0.0, flag f32, [skip];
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

value_enum!(Mode { Direct = "direct", Diffuse = "diffuse", Full = "full" });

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

value_enum!(FrustumVisibility { Raycast = "raycast", Zbuffer = "zbuffer" });

/// Where a rendered image's direct light comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DirectLighting {
    /// Shadow rays at every pixel sample to the emitting polygons and the
    /// light sources, the solution supplying the rest (Chen, Rushmeier,
    /// Miller & Turner 1991): sharp shadows and sun patches.
    #[default]
    Pixel,
    /// Interpolated between the solution's vertices with the rest (the
    /// paper's method, kept for its figures).
    Interpolated,
}

value_enum!(DirectLighting { Pixel = "pixel", Interpolated = "interpolated" });

settings_group! {
    /// The progressive-refinement solver (Cohen, Chen, Wallace, Greenberg 1988).
    pub struct SolverSettings, flags SolverFlags {
        /// Stop when the unshot power over the total emitted power falls below
        /// this (summed over the three bands). In (0, 1).
        threshold: f64 = 1e-4,
            flag f64, [long,
                help = "Stop shooting when unshot power / emitted power falls below this [default: 1e-4]"];
        /// Stop after this many shots at most.
        max_shots: u64 = 10_000_000,
            flag u64, [long, help = "Stop after this many shots at most [default: 10000000]"];
        /// Add the ambient term of Cohen et al. 1988 to the displayed radiosity
        /// (for previews stopped early; it has no effect on a converged solution).
        ambient: bool = false,
            flag bool, [long, num_args = 0, default_missing_value = "true",
                hide_possible_values = true,
                help = "Add the ambient term of Cohen et al. 1988 to a solution stopped early (previews)"];
        /// Which transfers to include.
        mode: Mode = Mode::Full,
            flag Mode, [long, value_enum,
                help = "Transfers to include: direct (light straight from emitters), diffuse (radiosity without specular-to-diffuse), full [default: full]"];
        /// Which preprocess computes the solution.
        method: Method = Method::Auto,
            flag Method, [long = "preprocess", value_name = "PREPROCESS", value_enum,
                help = "Preprocess: hemicube (the paper's; memory grows as elements x patches), raycast (clustered shooters, vertex receivers; memory linear in the scene), or auto (hemicube while its factors fit in 0.4 GB) [default: auto]"];
        /// Wall-clock seconds the preprocess may take (None: no limit). The
        /// hemi-cube solver stops shooting when it is spent; the ray-cast one
        /// also thins its final gather to fit. `ambient` fills in what is left
        /// unshot.
        time_limit: Option<f64> = None,
            flag f64 => Some, [long,
                help = "Seconds the preprocess may take: shooting stops (use --ambient to fill in) and the ray-cast final gather is thinned to fit. With --method pathtrace: stop after the pass that crosses this many seconds"];
    }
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

value_enum!(Method { Auto = "auto", Hemicube = "hemicube", Raycast = "raycast" });

/// `auto` takes the hemi-cube up to this many element-patch pairs (about
/// 0.4 GB of factors in the worst case), the ray-cast preprocess above.
pub const AUTO_HEMICUBE_PAIRS: f64 = 2.5e7;

settings_group! {
    /// The ray-cast preprocess for large scenes: shooter clusters, Monte Carlo
    /// cluster-to-cluster transport, then every mesh vertex lit by shadow rays
    /// to the emitters and a final gather of the cluster solution.
    pub struct RaycastSettings, flags RaycastFlags {
        /// Shooter clusters to aim for (0: one per 64 elements, 256..=4096).
        clusters: u32 = 0,
            flag u32, [long,
                help = "Ray-cast preprocess: shooter clusters to aim for; 0 = one per 64 elements, 256..=4096 [default: 0]"];
        /// Rays each cluster shoots to find its transport, 16..=1048576.
        transport_rays: u32 = 1024,
            flag u32, [long,
                help = "Ray-cast preprocess: rays each cluster shoots to find its transport [default: 1024]"];
        /// Shadow rays from each vertex to the emitters, 0..=65536.
        light_samples: u32 = 64,
            flag u32, [long,
                help = "Ray-cast preprocess: shadow rays from each vertex to the emitters [default: 64]"];
        /// Final-gather rays from each vertex, 0..=65536 (0: each vertex takes
        /// its cluster's indirect light, a quick preview).
        gather_rays: u32 = 256,
            flag u32, [long,
                help = "Ray-cast preprocess: final-gather rays from each vertex; 0 = a quick preview from the cluster solution [default: 256]"];
        /// Passes of receiver refinement, 0..=8 (0: off): elements across
        /// which the direct light changes by more than `refine_threshold`
        /// are split in four, 2:1 balanced (`radiosity::raycast::refine`).
        refine_passes: u32 = 4,
            flag u32, [long,
                help = "Ray-cast preprocess: passes splitting elements where the direct light changes across them (shadow and sun-patch edges), 0..=8; 0 = receive at the input vertices only [default: 4]"];
        /// Relative change of the direct light across an element (a probe
        /// against the value interpolated there) that splits it, (0, 1].
        refine_threshold: f32 = 0.25,
            flag f32, [long,
                help = "Ray-cast preprocess: relative difference between the direct light probed on an element and the value interpolated there that splits it [default: 0.25]"];
        /// The most elements the refinement may add (its memory budget:
        /// about 2 kB an element at peak, measured: Sibenik +211 MB for +96k).
        refine_max_elements: u32 = 100_000,
            flag u32, [long,
                help = "Ray-cast preprocess: the most elements receiver refinement may add (its memory budget, about 2 kB each at peak, measured on Sibenik) [default: 100000]"];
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
        if self.refine_passes > 8 {
            return Err(Error::setting(
                "refine_passes",
                self.refine_passes,
                "must lie in 0..=8",
            ));
        }
        if !(self.refine_threshold > 0.0 && self.refine_threshold <= 1.0) {
            return Err(Error::setting(
                "refine_threshold",
                self.refine_threshold,
                "must lie in (0, 1]",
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

settings_group! {
    /// Pass 2 display of the diffuse solution.
    pub struct RenderSettings, flags RenderFlags {
        /// Samples per pixel on a regular n x n grid; a perfect square, 1..=1024.
        spp: u32 = 64,
            flag u32, [long,
                help = "Samples per pixel [default: 64]: a perfect square up to 1024 for the two-pass method; any count up to 1000000 for --method pathtrace (stratified)"];
        /// Samples per pixel where a pixel straddles an emitter's outline (a
        /// perfect square, >= spp): clamped-error metrics are dominated by those
        /// pixels, whose true value exceeds 1 as soon as ~6 % of them see the
        /// light. 0 turns the refinement off.
        edge_spp: u32 = 256,
            flag u32, [long,
                help = "Samples per pixel on pixels straddling an emitter's outline, a perfect square; 0 = off [default: 256]"];
        /// Exposure in stops for display PNGs (the EXR stays linear radiance).
        exposure: f32 = 0.0,
            flag f32, [long, help = "Exposure in stops for PNG output [default: 0]"];
        /// Specular bounces followed by the postprocess (the paper: 2); beyond
        /// them specular surfaces count as diffuse. 0 shows the diffuse
        /// solution only.
        specular_depth: u32 = 2,
            flag u32, [long,
                help = "Specular bounces the postprocess follows; beyond them specular surfaces count as diffuse; 0 = diffuse only. Ideal mirrors and clear glass cost one ray a bounce, but each glossy bounce multiplies the cost by up to its frustum's pixel count [default: 2]"];
        /// Frustum resolution (pixels per side) on the first bounce and on
        /// every later one (the paper: 15 then 10).
        frustum: [u32; 2] = [15, 10],
            flag Vec<u32> => frustum_pair, [long, value_delimiter = ',', num_args = 1..=2,
                help = "Frustum resolution on the first bounce and after it, e.g. `15,10` (one number: both) [default: 15,10]"];
        /// Frusta per image pixel on glossy surfaces (each stands for an equal
        /// share of the pixel's samples there); ideal mirrors are followed for
        /// every sample.
        frusta_per_pixel: u32 = 1,
            flag u32, [long, help = "Frusta per image pixel on glossy surfaces [default: 1]"];
        /// Rotate each frustum about its axis by a random angle per image
        /// pixel (the paper's antialiasing, Figure 6b); off shows the plaid
        /// aliasing of Figure 6a.
        rotate_frusta: bool = true,
            flag bool => std::ops::Not::not, [long = "no-frustum-rotation", num_args = 0,
                default_missing_value = "true", hide_possible_values = true,
                help = "Do not rotate the frusta per pixel (shows the paper's Figure 6a plaid aliasing)"];
        /// Seed of the frustum rotations. No flag of its own: the CLI's
        /// `--seed` (the hemi-cube's) sets both.
        seed: u64 = 0, flag u64, [skip];
        /// Direct light by shadow rays at every pixel sample, or
        /// interpolated from the solution (the paper's).
        direct: DirectLighting = DirectLighting::Pixel,
            flag DirectLighting, [long, value_enum,
                help = "Direct light of emitters, suns and point lights: shadow rays at every pixel sample (sharp shadows), or interpolated between the solution's vertices as the paper does [default: pixel]"];
        /// Direct-light estimates per pixel (`direct = "pixel"`): spread
        /// over a stratified subset of the pixel's samples when fewer than
        /// `spp`, several per sample when more; each casts one shadow ray to
        /// the emitting polygons and one to each light source.
        direct_samples: u32 = 16,
            flag u32, [long,
                help = "Direct-light shadow-ray estimates per pixel with --direct pixel, over a stratified subset of the pixel's samples [default: 16]"];
        /// Ray casting or z-buffering of the frusta.
        frustum_visibility: FrustumVisibility = FrustumVisibility::Raycast,
            flag FrustumVisibility, [long, value_enum,
                help = "How frusta see: one BVH ray per pixel centre, or the paper's z-buffer of the culled scene (the same point sampling) [default: raycast]"];
    }
}

/// `--frustum 15,10` (or `15`, both bounces alike); clap gives one or two.
fn frustum_pair(v: Vec<u32>) -> [u32; 2] {
    [v[0], *v.get(1).unwrap_or(&v[0])]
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
        if !(1..=65536).contains(&self.direct_samples) {
            return Err(Error::setting(
                "direct_samples",
                self.direct_samples,
                "must be 1..=65536",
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
