//! The result of the preprocess: the mesh and the diffuse radiosity at every
//! element and vertex. It is view-independent; the postprocess renders any
//! number of views from it without seeing solver internals.
//!
//! This file holds the [`Solution`] and [`Solution::compute`], which picks
//! the preprocess and drives it; the parts live in submodules: `system`
//! (the hemi-cube preprocess's system from the mesh, and its solve),
//! `adaptive` (which elements a refinement pass splits), `vertex` (vertex
//! radiosities from element ones) and `save` (the `.tpsol` file).

mod adaptive;
mod save;
pub use save::fnv1a64;
mod system;
mod vertex;

use std::time::Instant;

use crate::base::color::Rgb;
use crate::base::error::{Error, Result};
use crate::base::progress::Progress;
use crate::mesh::Mesh;
use crate::radiosity::raycast::{self, RaycastReport};
use crate::radiosity::{FormFactorStats, FormFactors, SolveReport};
use crate::scene::settings::{Method, Settings, AUTO_HEMICUBE_PAIRS};
use crate::scene::Scene;
pub use system::solve_mesh;
pub(crate) use vertex::fill_from_neighbours;
use vertex::vertex_radiosity;

/// Most element-to-patch pairs a mesh may have (each stored factor takes 8
/// bytes, twice during the solve): about 16 GB in the worst case.
pub const MAX_FORM_FACTORS: f64 = 1e9;

/// How the preprocess went: sizes, timings and numerical symptoms.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct PreprocessReport {
    pub n_surfaces: usize,
    pub n_patches: usize,
    pub n_elements: usize,
    pub n_vertices: usize,
    pub hemicube_resolution: u32,
    pub form_factors: FormFactorStats,
    pub n_form_factors: usize,
    /// Factors stored for paths through mirror and filter windows.
    pub n_window_factors: usize,
    pub solve: SolveReport,
    pub seconds_mesh: f64,
    pub seconds_form_factors: f64,
    pub seconds_solve: f64,
    /// Adaptive subdivision passes that split elements.
    pub refinement_passes: u32,
    /// Which preprocess ran: `hemicube` or `raycast`.
    #[serde(default)]
    pub method: String,
    /// The ray-cast preprocess's figures (when it ran).
    #[serde(default)]
    pub raycast: Option<RaycastReport>,
}

/// The diffuse solution of a scene: view-independent, it can be saved
/// ([`Solution::save`]) and rendered from any number of views.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Solution {
    mesh: Mesh,
    element_radiosity: Vec<Rgb>,
    vertex_radiosity: Vec<Rgb>,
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
        match method {
            Method::Raycast => {
                Solution::compute_raycast(mesh, settings, t0, seconds_mesh, progress)
            }
            _ => Solution::compute_hemicube(mesh, settings, seconds_mesh, progress),
        }
    }

    /// The ray-cast preprocess (Wallace, Elmquist & Haines 1989) on `mesh`,
    /// built `seconds_mesh` after `t0`.
    fn compute_raycast(
        mesh: Mesh,
        settings: &Settings,
        t0: Instant,
        seconds_mesh: f64,
        progress: &dyn Progress,
    ) -> Result<Solution> {
        if settings.mesh.adaptive_passes > 0 {
            return Err(Error::setting(
                "adaptive_passes",
                settings.mesh.adaptive_passes,
                "adaptive subdivision needs the hemi-cube preprocess (--preprocess hemicube); the ray-cast one receives at every vertex",
            ));
        }
        let r = raycast::solve(&mesh, settings, t0, progress);
        let report = PreprocessReport {
            n_surfaces: mesh.surfaces().len(),
            n_patches: r.report.clusters,
            n_elements: mesh.elements().len(),
            n_vertices: mesh.n_vertices(),
            hemicube_resolution: 0,
            form_factors: FormFactorStats::default(),
            n_form_factors: 0,
            n_window_factors: 0,
            solve: r.solve,
            seconds_mesh,
            seconds_form_factors: r.report.seconds_clusters + r.report.seconds_transport,
            seconds_solve: r.report.seconds_solve
                + r.report.seconds_direct
                + r.report.seconds_gather,
            refinement_passes: 0,
            method: "raycast".into(),
            raycast: Some(r.report),
        };
        Ok(Solution {
            mesh,
            element_radiosity: r.element_radiosity,
            vertex_radiosity: r.vertex_radiosity,
            report,
            camera: None,
        })
    }

    /// The hemi-cube preprocess (the paper's 3.1) on `mesh`: form factors,
    /// progressive refinement, then the adaptive passes.
    fn compute_hemicube(
        mesh: Mesh,
        settings: &Settings,
        seconds_mesh: f64,
        progress: &dyn Progress,
    ) -> Result<Solution> {
        // Each element stores a factor for every patch it sees: refuse
        // meshes whose worst case would not fit in memory.
        let worst = mesh.elements().len() as f64 * mesh.patches().len() as f64;
        if worst > MAX_FORM_FACTORS {
            return Err(Error::setting(
                "max_patch_size",
                format!("{:?}", settings.mesh.max_patch_size),
                format!(
                    "{} elements x {} patches could need {:.0} GB of form factors for the hemi-cube preprocess; use --preprocess raycast (memory linear in the scene), or larger patches or elements",
                    mesh.elements().len(),
                    mesh.patches().len(),
                    worst * 16.0 / 1e9
                ),
            ));
        }
        let t1 = Instant::now();
        let mut ff =
            FormFactors::compute(&mesh, &settings.hemicube, settings.solver.mode, progress);
        let mut seconds_form_factors = t1.elapsed().as_secs_f64();
        let t2 = Instant::now();
        let (mut element_radiosity, mut solve) = solve_mesh(&mesh, &ff, settings, progress);
        let mut seconds_solve = t2.elapsed().as_secs_f64();
        // Adaptive subdivision: split where the radiosity varies too much,
        // compute hemi-cubes for the new elements only, solve again.
        let mut mesh = mesh;
        let mut refinements = 0;
        let budget = match settings.mesh.adaptive_max_elements {
            0 => 4 * mesh.elements().len(),
            n => n,
        };
        for _ in 0..settings.mesh.adaptive_passes {
            let Some((fine, origin)) =
                adaptive::refined(&mesh, &ff, &element_radiosity, settings, budget)
            else {
                break;
            };
            let t = Instant::now();
            ff = FormFactors::compute_reusing(
                &fine,
                &settings.hemicube,
                settings.solver.mode,
                Some((&ff, &origin)),
                progress,
            );
            seconds_form_factors += t.elapsed().as_secs_f64();
            let t = Instant::now();
            (element_radiosity, solve) = solve_mesh(&fine, &ff, settings, progress);
            seconds_solve += t.elapsed().as_secs_f64();
            mesh = fine;
            refinements += 1;
        }

        let report = PreprocessReport {
            n_surfaces: mesh.surfaces().len(),
            n_patches: mesh.patches().len(),
            n_elements: mesh.elements().len(),
            n_vertices: mesh.n_vertices(),
            hemicube_resolution: settings.hemicube.resolution,
            form_factors: *ff.stats(),
            n_form_factors: ff.n_entries(),
            n_window_factors: (0..mesh.elements().len())
                .map(|e| ff.through_row(e).len())
                .sum(),
            solve,
            seconds_mesh,
            seconds_form_factors,
            seconds_solve,
            refinement_passes: refinements,
            method: "hemicube".into(),
            raycast: None,
        };
        let buried: Vec<bool> = (0..mesh.elements().len())
            .map(|e| ff.is_buried(e))
            .collect();
        Ok(Solution::new(mesh, element_radiosity, &buried, report))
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
