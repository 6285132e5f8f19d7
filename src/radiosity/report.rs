//! What a preprocess returns, whichever ran: the mesh with its element and
//! vertex radiosities ([`Preprocessed`]) and the report of how it went
//! ([`PreprocessReport`]), with the energy bookkeeping both solvers fill
//! ([`SolveReport`]) and each preprocess's own figures ([`FormFactorStats`],
//! [`RaycastReport`]).

use crate::base::color::Rgb;
use crate::mesh::Mesh;

/// The result of a preprocess: the mesh it solved (refined, for adaptive
/// passes), the radiosity of every element and vertex, and the report.
#[derive(Debug, Clone)]
pub struct Preprocessed {
    pub mesh: Mesh,
    pub element_radiosity: Vec<Rgb>,
    pub vertex_radiosity: Vec<Rgb>,
    /// The vertex radiosities without the direct light a renderer adds
    /// back per pixel.
    pub direct_split: crate::radiosity::direct_split::DirectSplit,
    pub report: PreprocessReport,
}

/// How the preprocess went: sizes, timings and numerical symptoms.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct PreprocessReport {
    /// The mesh's sizes (patches: the mesh's, whichever preprocess ran).
    pub n_surfaces: usize,
    pub n_patches: usize,
    pub n_elements: usize,
    pub n_vertices: usize,
    /// The energy bookkeeping, which both solvers fill.
    pub solve: SolveReport,
    pub seconds_mesh: f64,
    /// Which preprocess ran, with what it alone did.
    pub method: MethodReport,
}

/// The figures of the preprocess that ran, each in its own terms.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MethodReport {
    Hemicube(HemicubeReport),
    Raycast(RaycastReport),
}

impl Default for MethodReport {
    fn default() -> MethodReport {
        MethodReport::Hemicube(HemicubeReport::default())
    }
}

impl PreprocessReport {
    /// `hemicube` or `raycast`, as `--preprocess` names them.
    pub fn method_name(&self) -> &'static str {
        match self.method {
            MethodReport::Hemicube(_) => "hemicube",
            MethodReport::Raycast(_) => "raycast",
        }
    }

    /// The hemi-cube preprocess's figures, if it ran.
    pub fn hemicube(&self) -> Option<&HemicubeReport> {
        match &self.method {
            MethodReport::Hemicube(h) => Some(h),
            MethodReport::Raycast(_) => None,
        }
    }

    /// The ray-cast preprocess's figures, if it ran.
    pub fn raycast(&self) -> Option<&RaycastReport> {
        match &self.method {
            MethodReport::Raycast(r) => Some(r),
            MethodReport::Hemicube(_) => None,
        }
    }

    /// Seconds after the mesh: the form factors and the solve, or the
    /// ray-cast stages.
    pub fn seconds_after_mesh(&self) -> f64 {
        match &self.method {
            MethodReport::Hemicube(h) => h.seconds_form_factors + h.seconds_solve,
            MethodReport::Raycast(r) => {
                r.seconds_clusters
                    + r.seconds_transport
                    + r.seconds_solve
                    + r.seconds_direct
                    + r.refine.seconds
                    + r.seconds_gather
            }
        }
    }
}

/// What the hemi-cube preprocess did.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HemicubeReport {
    pub resolution: u32,
    pub form_factors: FormFactorStats,
    pub n_form_factors: usize,
    /// Factors stored for paths through mirror and filter windows.
    pub n_window_factors: usize,
    pub seconds_form_factors: f64,
    pub seconds_solve: f64,
    /// Adaptive subdivision passes that split elements.
    pub refinement_passes: u32,
}

/// What the solver did.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolveReport {
    pub shots: u64,
    /// Unshot power over emitted power when it stopped.
    pub residual: f64,
    pub converged: bool,
    /// Total emitted power, W (sum of bands).
    pub emitted_power: f64,
    /// Power absorbed by the elements, and lost to the outside (rays that
    /// saw nothing), W; emitted = absorbed + escaped + unshot.
    pub absorbed_power: f64,
    pub escaped_power: f64,
    pub unshot_power: f64,
    /// Largest ratio of the power a patch's shot delivers to the power it
    /// shoots (sum_e A_e F_ej / A_j; above 1 the hemi-cube's lack of
    /// reciprocity creates energy), and how many patches exceed 1.01.
    pub max_delivery_ratio: f64,
    pub patches_over_delivering: usize,
    /// The ambient radiosity added for display (zero unless asked for).
    pub ambient: [f64; 3],
    /// Power the sky and the light sources (suns, point lights, any
    /// [`crate::scene::light::Light`]) deliver to the surfaces straight
    /// (their first bounce), W (sum of bands); the bookkeeping's input is
    /// `emitted + sky + source` ([`SolveReport::input_power`]). What
    /// windows pass on counts where it lands, not at the window.
    pub sky_power: f64,
    pub source_power: f64,
}

impl SolveReport {
    /// All the power that entered: emitted by polygons and delivered by
    /// the sky and the light sources. input = absorbed + escaped + unshot.
    pub fn input_power(&self) -> f64 {
        self.emitted_power + self.sky_power + self.source_power
    }
}

/// Numerical symptoms of the form factors, counted rather than corrected.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FormFactorStats {
    pub n_rows: usize,
    /// Smallest and largest row sum (closure: 1 for a closed scene).
    pub min_row_sum: f64,
    pub max_row_sum: f64,
    /// Rows whose sum exceeds 1 by more than 1e-4 (cannot happen with one
    /// item per pixel; a sign of a broken table or buffer).
    pub rows_above_one: usize,
    /// Elements whose hemi-cube saw the back of a one-sided polygon over more
    /// than 1 % of its solid angle (elements inside closed objects, or
    /// geometry facing the wrong way).
    pub rows_seeing_backs: usize,
    /// Largest such back-face fraction.
    pub max_back_fraction: f64,
    /// Elements buried inside closed objects (see [`BURIED_BACK_FRACTION`](crate::radiosity::hemicube::BURIED_BACK_FRACTION)).
    pub buried: usize,
}

/// What the ray-cast preprocess did.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RaycastReport {
    pub clusters: usize,
    /// Rays cast in each stage.
    pub transport_rays: u64,
    pub shadow_rays: u64,
    pub gather_rays: u64,
    /// Final-gather rays per vertex actually used (fewer than asked when a
    /// time limit thinned them).
    pub gather_rays_per_vertex: u32,
    /// Emitters sampled by shadow rays (else found by the gather).
    pub lights_sampled: bool,
    /// Vertices inside closed objects, given their neighbours' value.
    pub buried_vertices: usize,
    pub seconds_clusters: f64,
    pub seconds_transport: f64,
    /// The cluster solve alone.
    #[serde(default)]
    pub seconds_solve: f64,
    pub seconds_direct: f64,
    pub seconds_gather: f64,
    /// Receiver refinement (`raycast::refine`): passes that split, the
    /// elements and vertices it added, the cap on added elements (the
    /// memory budget) and whether it stopped there, its shadow rays (probes
    /// and new vertices) and time.
    #[serde(default)]
    pub refine: RefineReport,
}

/// What the ray-cast preprocess's receiver refinement did.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RefineReport {
    pub passes: u32,
    pub added_elements: usize,
    pub added_vertices: usize,
    pub max_elements: usize,
    pub budget_reached: bool,
    pub shadow_rays: u64,
    pub seconds: f64,
}
