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
//! scene -> mesh -> hemicube (-> raster) -> radiosity -> Solution
//!       -> postprocess (-> raster) -> image
//! ```
//!
//! - [`scene`]: OBJ/MTL and TOML scene files become one [`Scene`].
//! - [`mesh`]: polygons become patches (shooters) and elements (receivers).
//! - [`hemicube`]: form factors from a point by the hemi-cube, drawn with
//!   the [`raster`] item buffer; [`hemicube::exact`] has the closed form.
//! - [`radiosity`]: the preprocess, progressive refinement; its result, the
//!   view-independent [`Solution`].
//! - [`postprocess`]: the view-dependent image of a solution.
//! - [`export`]: a solution baked to glTF 2.0 (GLB) and PLY for other
//!   programs.
//! - [`viewfactors`]: surface-to-surface view factors, as heat-transfer
//!   engineers use them, with the same hemi-cube.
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
pub mod mesh;
pub mod output;
pub mod radiosity;
pub mod render;
pub mod scene;
pub mod solution;
pub mod viewfactors;
pub mod visibility;

pub use base::color::Rgb;
pub use base::error::{Error, Result};
pub use base::image::Image;
pub use mesh::Mesh;
pub use scene::camera::Camera;
pub use scene::material::Material;
pub use scene::settings::Settings;
pub use scene::Scene;
pub use solution::Solution;
