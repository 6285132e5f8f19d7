//! Pass 1, the preprocess: the diffuse radiosity of every element and
//! vertex of the mesh (W m^-2, per band; E = pi L_e), by one of two
//! preprocesses that share the parts below and never use each other.
//!
//! - [`hemicube`]: the hemi-cube preprocess (the paper's 3.1). Hemi-cube
//!   form factors from every element to the patches it sees, then a
//!   progressive-refinement solution (Cohen, Chen, Wallace & Greenberg
//!   1988) of
//!
//!     B_e = E_e + rho_e sum_j F_ej B_j,
//!
//!   where `e` runs over elements, `j` over patches and `B_j` is the area
//!   average of patch `j`'s elements (Cohen et al. 1986 substructuring),
//!   and adaptive subdivision passes. Each shot takes the patch with the
//!   most unshot power and adds `rho_e F_ej dB_j` to every element that
//!   sees it; the elements' gains become their patches' unshot radiosity.
//!   Invariants (tests in `progressive` and in `tests/`): with closed rows
//!   the furnace B = E / (1 - rho) holds on any mesh; the solver alone
//!   reproduces the direct solution of small systems; the energy
//!   bookkeeping closes (emitted = absorbed + escaped + unshot).
//! - [`raycast`]: the ray-cast preprocess (Wallace, Elmquist & Haines
//!   1989), for scenes of many small polygons: shooter clusters, direct
//!   light and a final gather at every vertex, memory linear in the scene.
//!
//! Shared by both: `tracer` (rays over the mesh, with its windows and
//! sides), [`direct_light`] (the first bounce of the lights that are not
//! polygons, by shadow rays), [`direct_split`] (the vertex values without
//! the direct light, which a renderer adds back per pixel), `vertex` (vertex radiosities from element
//! ones) and [`report`] (what a preprocess returns, [`Preprocessed`], and
//! how it went, [`PreprocessReport`], with the energy bookkeeping both
//! solvers fill, [`SolveReport`]). [`crate::solution`] picks a preprocess
//! and wraps its result.

pub mod direct_light;
pub mod direct_split;
pub mod hemicube;
pub mod raycast;
pub mod report;
mod tracer;
pub(crate) mod vertex;

pub use direct_light::DirectLight;
pub use direct_split::DirectSplit;
pub use report::{HemicubeReport, MethodReport, PreprocessReport, Preprocessed, SolveReport};
