//! The result of the preprocess: the mesh and the diffuse radiosity at every
//! element and vertex. It is view-independent; the postprocess renders any
//! number of views from it without seeing solver internals.
//!
//! This file holds the [`Solution`] and [`Solution::compute`], which picks
//! the preprocess ([`radiosity::hemicube`] or [`radiosity::raycast`]) and
//! wraps its result; `save` writes and reads the `.tpsol` file.

mod save;
pub use save::fnv1a64;

use std::time::Instant;

use crate::base::color::Rgb;
use crate::base::error::{Error, Result};
use crate::base::progress::Progress;
use crate::mesh::Mesh;
use crate::radiosity::raycast::{Gather, GatherValue};
use crate::radiosity::vertex::vertex_radiosity;
use crate::radiosity::{self, DirectSplit, PreprocessReport};
use crate::scene::settings::{Method, Settings, AUTO_HEMICUBE_PAIRS};
use crate::scene::Scene;

/// The diffuse solution of a scene: view-independent, it can be saved
/// ([`Solution::save`]) and rendered from any number of views.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Solution {
    mesh: Mesh,
    element_radiosity: Vec<Rgb>,
    vertex_radiosity: Vec<Rgb>,
    /// The vertex radiosities without the direct light, which the
    /// renderer adds back per pixel ([`DirectSplit`]); absent in a solution
    /// made elsewhere ([`Solution::new`]) or saved before it, which renders
    /// with its direct light interpolated.
    #[serde(default)]
    direct_split: Option<DirectSplit>,
    report: PreprocessReport,
    /// The scene's camera, if it had one: the default view of `render
    /// x.tpsol`, `export` and `view` (absent in files saved before it).
    #[serde(default)]
    camera: Option<crate::scene::camera::Camera>,
}

impl Solution {
    /// Runs the whole preprocess: mesh, form factors, solve.
    pub fn compute(
        scene: &Scene,
        settings: &Settings,
        progress: &dyn Progress,
    ) -> Result<Solution> {
        Solution::compute_with(scene, settings, progress, Gather::Here)
    }

    /// [`Solution::compute`], the ray-cast preprocess's final gather done
    /// where `gather` says (shared out to other processes by the caller,
    /// each running [`Solution::gather_range`]); bitwise the same solution.
    /// The hemi-cube preprocess has no gather and ignores it.
    pub fn compute_with(
        scene: &Scene,
        settings: &Settings,
        progress: &dyn Progress,
        gather: Gather,
    ) -> Result<Solution> {
        let (mesh, method, t0, seconds_mesh) = Solution::mesh_for(scene, settings)?;
        let p = match method {
            Method::Raycast => {
                radiosity::raycast::solve(mesh, settings, t0, seconds_mesh, progress, gather)?
            }
            _ => radiosity::hemicube::solve(mesh, settings, seconds_mesh, progress)?,
        };
        Ok(Solution::from_preprocessed(p))
    }

    /// The ray-cast preprocess's final gather at receivers `range`, `rays`
    /// each, of `scene` solved with `settings`: one part of a
    /// [`Gather::Elsewhere`]. Refused where the settings pick the
    /// hemi-cube preprocess, which has no gather.
    pub fn gather_range(
        scene: &Scene,
        settings: &Settings,
        range: std::ops::Range<usize>,
        rays: u32,
        progress: &dyn Progress,
    ) -> Result<Vec<GatherValue>> {
        let (mesh, method, _, _) = Solution::mesh_for(scene, settings)?;
        if method != Method::Raycast {
            return Err(Error::setting(
                "method",
                "hemicube",
                "the hemi-cube preprocess has no final gather to share out",
            ));
        }
        radiosity::raycast::gather_range(&mesh, settings, range, rays, progress)
    }

    /// The validated settings' mesh of `scene`, the preprocess they pick
    /// for it, when meshing began and how long it took.
    fn mesh_for(scene: &Scene, settings: &Settings) -> Result<(Mesh, Method, Instant, f64)> {
        settings.validate()?;
        // Loaders validate where they read the lights; this guards the API.
        scene
            .lights()
            .validate(&crate::base::error::Location::file("the scene's lights"))?;
        let t0 = Instant::now();
        let mesh = Mesh::build(scene, &settings.mesh)?;
        let seconds_mesh = t0.elapsed().as_secs_f64();
        // Each element stores a factor for every patch it sees: the worst
        // case picks the preprocess.
        let worst = mesh.elements().len() as f64 * mesh.patches().len() as f64;
        let method = match settings.solver.method {
            Method::Auto if worst <= AUTO_HEMICUBE_PAIRS => Method::Hemicube,
            Method::Auto => Method::Raycast,
            m => m,
        };
        Ok((mesh, method, t0, seconds_mesh))
    }

    /// The solution of a preprocess's result (its direct split kept).
    pub(crate) fn from_preprocessed(p: radiosity::Preprocessed) -> Solution {
        Solution {
            mesh: p.mesh,
            element_radiosity: p.element_radiosity,
            vertex_radiosity: p.vertex_radiosity,
            direct_split: Some(p.direct_split),
            report: p.report,
            camera: None,
        }
    }

    /// A solution from element radiosities computed elsewhere; `buried`
    /// marks elements left out of the vertex averages (empty: none).
    pub fn new(
        mesh: Mesh,
        element_radiosity: Vec<Rgb>,
        buried: &[bool],
        report: PreprocessReport,
    ) -> Solution {
        let vertex_radiosity = vertex_radiosity(&mesh, &element_radiosity, buried);
        Solution {
            mesh,
            element_radiosity,
            vertex_radiosity,
            direct_split: None,
            report,
            camera: None,
        }
    }

    /// The scene's camera saved with the solution, if any.
    pub fn camera(&self) -> Option<&crate::scene::camera::Camera> {
        self.camera.as_ref()
    }

    /// Saves `camera` (the scene's) with the solution: the default view of
    /// whatever renders it later.
    pub fn set_camera(&mut self, camera: Option<crate::scene::camera::Camera>) {
        self.camera = camera;
    }

    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// Radiosity B (W m^-2) of each element, emission included.
    pub fn element_radiosity(&self) -> &[Rgb] {
        &self.element_radiosity
    }
    /// Radiosity at each mesh vertex: the area-weighted average of the
    /// unburied elements around it, extrapolated at surface boundaries.
    pub fn vertex_radiosity(&self) -> &[Rgb] {
        &self.vertex_radiosity
    }
    /// The vertex radiosities without the direct light of the light
    /// sources and of the emitting patches it names, if the preprocess
    /// kept it apart.
    pub fn direct_split(&self) -> Option<&DirectSplit> {
        self.direct_split.as_ref()
    }
    pub fn report(&self) -> &PreprocessReport {
        &self.report
    }

    /// Area-weighted mean radiosity of the elements of the surfaces of one
    /// object, by name.
    pub fn object_mean_radiosity(&self, name: &str) -> Option<Rgb> {
        let mesh = &self.mesh;
        let mut sum = [0f64; 3];
        let mut area = 0.0;
        for (e, el) in mesh.elements().iter().enumerate() {
            let s = mesh.surface_of(e);
            if mesh.object_names()[s.object.0 as usize] == name {
                for c in 0..3 {
                    sum[c] += self.element_radiosity[e][c] as f64 * el.area;
                }
                area += el.area;
            }
        }
        (area > 0.0).then(|| {
            Rgb::new(
                (sum[0] / area) as f32,
                (sum[1] / area) as f32,
                (sum[2] / area) as f32,
            )
        })
    }
}
