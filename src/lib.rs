//! # twopass
//!
//! A global-illumination renderer implementing the two-pass method of
//! Wallace, Cohen & Greenberg, "A Two-Pass Solution to the Rendering
//! Equation: A Synthesis of Ray Tracing and Radiosity Methods" (SIGGRAPH
//! 1987).
//!
//! Data flows one way, as in the method:
//!
//! ```text
//! scene -> mesh -> radiosity (hemicube | raycast; -> visibility) -> Solution
//!       -> render (postprocess | pathtrace; -> visibility) -> image, output
//! ```
//!
//! - [`base`]: the ground types: colour, geometry, the error type,
//!   progress, images.
//! - [`scene`]: OBJ/MTL, glTF and TOML scene files become one [`Scene`],
//!   with its camera, materials, lights, textures and settings. Lights
//!   that are not polygons go through one interface
//!   ([`scene::light::Light`]: sample a direction from a point, power,
//!   whether it is a delta light; the sky is what escaping rays see), the
//!   only way both preprocesses and both renderers reach them.
//! - [`mesh`]: polygons become patches (shooters) and elements (receivers).
//! - [`visibility`]: what a point sees, by rays through the [`Bvh`]
//!   ([`visibility::accel`], with the one shadow-ray rule through thin
//!   sheets, `Bvh::transmittance`) or by the [`visibility::raster`] item
//!   buffer.
//! - [`radiosity`]: pass 1, the preprocess, by the hemi-cube
//!   ([`radiosity::hemicube`], form factors and progressive refinement;
//!   [`radiosity::hemicube::exact`] has the closed form) or by ray casting
//!   ([`radiosity::raycast`]), with what the two share.
//! - [`solution`]: the view-independent [`Solution`], which picks and runs
//!   a preprocess, and its `.tpsol` file.
//! - [`render`]: pass 2, the view-dependent image of a solution
//!   ([`render::postprocess`]), and the reference path tracer
//!   ([`render::pathtrace`]).
//! - [`output`]: a solution baked to glTF 2.0 (GLB) and PLY for other
//!   programs ([`output::export`]), and the walkthrough viewer
//!   ([`output::view`]).
//! - [`viewfactors`]: surface-to-surface view factors, as heat-transfer
//!   engineers use them, with the same hemi-cube.
//! - [`thermal`]: radiative heat exchange between grey surfaces on those
//!   view factors (the net radiation method, Gebhart factors).
//!
//! [`Bvh`]: visibility::accel::Bvh
//!
//! ```no_run
//! use twopass::{Camera, Scene, Settings, Solution, base::progress::Silent};
//! let scene = Scene::load_obj_files(&["room.obj"])?;
//! let settings = Settings::default();
//! let solution = Solution::compute(&scene, &settings, &Silent)?;
//! let camera = Camera::load("camera.json".as_ref())?;
//! let (image, _) = twopass::render::postprocess::render(&solution, &camera, &settings.render, &Silent)?;
//! image.write("room.exr".as_ref(), 0.0)?;
//! # Ok::<(), twopass::Error>(())
//! ```

#![forbid(unsafe_code)]
#![warn(missing_debug_implementations)]

pub mod base;

pub mod scene;

pub mod mesh;

pub mod visibility;

pub mod radiosity;

pub mod solution;

/// Daylight coefficients: the solution for every sky patch from one
/// preprocess (after `solution`).
pub mod daylight;

pub mod render;

pub mod output;

/// Lighting analysis: lux at sensors from a solution (after `render`).
pub mod analysis;

pub mod viewfactors;

pub mod thermal;

pub use base::color::Rgb;
pub use base::error::{Error, Result};
pub use base::image::Image;
pub use mesh::Mesh;
pub use scene::camera::Camera;
pub use scene::material::Material;
pub use scene::settings::Settings;
pub use scene::Scene;
pub use solution::Solution;
