//! Pass 1, the preprocess: hemi-cube form factors from every element to the
//! patches it sees, then a progressive-refinement solution (Cohen, Chen,
//! Wallace & Greenberg 1988) of
//!
//!   B_e = E_e + rho_e sum_j F_ej B_j,
//!
//! where `e` runs over elements, `j` over patches and `B_j` is the area
//! average of patch `j`'s elements (Cohen et al. 1986 substructuring). Each
//! shot takes the patch with the most unshot power and adds
//! `rho_e F_ej dB_j` to every element that sees it; the elements' gains
//! become their patches' unshot radiosity. Radiosity is in W m^-2, per band;
//! E = pi L_e.
//!
//! Invariants (tests in `progressive` and in `tests/`): with closed rows
//! the furnace B = E / (1 - rho) holds on any mesh; the solver alone
//! reproduces the direct solution of small systems; the energy bookkeeping
//! closes (emitted = absorbed + escaped + unshot).
//!
//! The parts: [`form_factors`] finds and stores the factors, [`progressive`]
//! solves by shooting (with `direct`, the first bounce of the lights that
//! are not polygons), [`solution`] holds the result and runs the stages;
//! [`cluster`] and [`raycast`] are the ray-cast preprocess.

pub mod cluster;
mod direct;
pub mod form_factors;
pub mod progressive;
pub mod raycast;
pub mod solution;

pub use form_factors::{occluders, FormFactorStats, FormFactors, BURIED_BACK_FRACTION};
pub use progressive::{solve_progressive, SolveReport, System};
pub use raycast::daylight::DirectLight;
pub use solution::{PreprocessReport, Solution};
