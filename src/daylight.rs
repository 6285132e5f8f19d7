//! Daylight coefficients (issue 21): the radiosity solution of a scene
//! for every sky patch at once, from one preprocess.
//!
//! A radiosity solution is linear in its light sources: the radiosity
//! under a sky given by its patches (a sky vector `L_b`, as `gendaymtx`
//! writes one per hour) is
//!
//! ```text
//! B(sky) = sum_b L_b B_b,
//! ```
//!
//! `B_b` the solution with patch `b` alone at unit radiance (grey,
//! W sr^-1 m^-2). One set of hemi-cube form factors serves every patch:
//! each element's hemi-cube bins its empty pixels' delta form factors by
//! the patch their direction falls in (`F_eb`, so the element's first
//! bounce from patch `b` is `pi L_b F_eb`), and the same system is solved
//! once per patch by shooting (rayon over patches). The mesh is frozen
//! first: adaptive passes, if the settings ask for them, run once under
//! the representative sky, a CIE overcast sky (its solution is kept:
//! [`DaylightCoefficients::solution`], the mesh every sensor gather
//! reads).
//!
//! Downstream in the data flow: scene -> mesh -> hemi-cube preprocess ->
//! this sky basis -> `analysis::annual` (sensor coefficients, the hourly
//! product, the metrics).
//!
//! Invariant (tests in `tests/annual.rs`): `sum_b L_b B_b` of a CIE
//! overcast sky's vector is the point-in-time solution under that sky
//! within the patches' discretisation; one lit patch is the solve with
//! only that patch lit.
//!
//! The ray-cast preprocess (a scene whose factors would not fit, or
//! `--preprocess raycast`) gives the same basis another way
//! ([`crate::radiosity::raycast::solve_sky_basis`]): the rays that escape
//! in its cluster transport and in its final gather are binned by patch,
//! the cluster system is solved once per patch, and the gather is traced
//! once for every patch. Its representative solution is the ray-cast
//! point-in-time one under the CIE overcast sky, bitwise (tests in
//! `tests/raycast_basis.rs`).
//!
//! Left out: with the hemi-cube, the sky seen through mirror and filter
//! windows is not binned by patch (it is reported,
//! [`BasisReport::sky_through_windows`]; the ray-cast basis follows rays
//! through windows and bins them where they leave).

use std::sync::Arc;
use std::time::Instant;

use rayon::prelude::*;

use crate::base::color::Rgb;
use crate::base::error::{Error, Result};
use crate::base::progress::Progress;
use crate::mesh::Mesh;
use crate::radiosity::hemicube::{solve_keeping_factors, solve_sky_basis};
use crate::radiosity::raycast;
use crate::radiosity::vertex::vertex_radiosity_linear;
use crate::scene::light::patches::SkyPatches;
use crate::scene::settings::{Method, Settings, AUTO_HEMICUBE_PAIRS};
use crate::scene::Scene;
use crate::solution::Solution;

/// How the sky basis went.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BasisReport {
    /// Sky bins (ground included).
    pub n_bins: usize,
    pub n_elements: usize,
    pub n_vertices: usize,
    /// Meshing, the hemi-cubes (with the representative solve and any
    /// adaptive passes), and the per-patch solves, seconds.
    pub seconds_mesh: f64,
    pub seconds_preprocess: f64,
    pub seconds_basis: f64,
    /// The largest residual of the per-patch solves and how many did not
    /// converge to the solver's threshold.
    pub max_residual: f64,
    pub unconverged: usize,
    /// The largest factor of an element to sky seen through mirror or
    /// filter windows, which the hemi-cube basis leaves out (0 without
    /// windows, and 0 for the ray-cast basis, which bins those rays).
    pub sky_through_windows: f64,
}

/// The radiosity solution of a scene for every sky patch: the frozen
/// mesh (with its representative solution under a CIE overcast sky), the
/// patches, and per patch the vertex radiosities at unit patch radiance
/// (made without the clamp at 0 of the boundary extrapolation, so that
/// they add up: a patch's value at a boundary vertex may be negative,
/// any sky's sum is the solution's).
#[derive(Debug)]
pub struct DaylightCoefficients {
    solution: Solution,
    patches: SkyPatches,
    /// Vertex-major: vertex `v`'s radiosity from bin `b` is
    /// `vertex[v * n_bins + b]` (W m^-2 per unit patch radiance).
    vertex: Vec<Rgb>,
    report: BasisReport,
}

impl DaylightCoefficients {
    /// The sky basis of `scene` over `patches` (their horizon should be
    /// the scene's): the scene's own lights and emission are left out;
    /// the mesh is built and, as `settings` say, refined under a CIE
    /// overcast sky. The preprocess is the one the settings pick
    /// (`auto`: the hemi-cube while its factors fit); the ray-cast one
    /// refuses adaptive subdivision, as it does for a point-in-time
    /// solution.
    pub fn compute(
        scene: &Scene,
        settings: &Settings,
        patches: SkyPatches,
        progress: &dyn Progress,
    ) -> Result<DaylightCoefficients> {
        settings.validate()?;
        let mut scene = scene.clone();
        scene.daylight_only(Rgb::WHITE);
        if let Some(sky) = &mut scene.lights_mut().sky {
            sky.up = patches.horizon().up;
        }
        let t0 = Instant::now();
        let mesh = Mesh::build(&scene, &settings.mesh)?;
        let seconds_mesh = t0.elapsed().as_secs_f64();
        let pairs = mesh.elements().len() as f64 * mesh.patches().len() as f64;
        let method = match settings.solver.method {
            Method::Auto if pairs <= AUTO_HEMICUBE_PAIRS => Method::Hemicube,
            Method::Auto => Method::Raycast,
            m => m,
        };
        if method == Method::Raycast {
            return DaylightCoefficients::by_raycast(
                mesh,
                settings,
                t0,
                seconds_mesh,
                patches,
                progress,
            );
        }
        let n_bins = patches.len();
        let arc = Arc::new(patches);
        let t1 = Instant::now();
        let (p, ff) = solve_keeping_factors(mesh, settings, seconds_mesh, Some(&arc), progress)?;
        let seconds_preprocess = t1.elapsed().as_secs_f64();
        let t2 = Instant::now();
        let basis = solve_sky_basis(&p.mesh, &ff, settings, n_bins, progress);
        let mesh = &p.mesh;
        let buried: Vec<bool> = (0..mesh.elements().len())
            .map(|e| ff.is_buried(e))
            .collect();
        let per_bin: Vec<Vec<Rgb>> = basis
            .par_iter()
            .map(|(b, _)| vertex_radiosity_linear(mesh, b, &buried))
            .collect();
        let n_vertices = mesh.n_vertices();
        let mut vertex = vec![Rgb::BLACK; n_vertices * n_bins];
        for (b, values) in per_bin.iter().enumerate() {
            for (v, &x) in values.iter().enumerate() {
                vertex[v * n_bins + b] = x;
            }
        }
        let seconds_basis = t2.elapsed().as_secs_f64();
        let sky_through_windows = (0..mesh.elements().len())
            .flat_map(|e| ff.sky_through_windows(e).iter().map(|&(_, f)| f as f64))
            .fold(0.0, f64::max);
        let threshold = settings.solver.threshold;
        let report = BasisReport {
            n_bins,
            n_elements: mesh.elements().len(),
            n_vertices,
            seconds_mesh,
            seconds_preprocess,
            seconds_basis,
            max_residual: basis.iter().map(|(_, r)| r.residual).fold(0.0, f64::max),
            unconverged: basis
                .iter()
                .filter(|(_, r)| !r.converged && r.residual > threshold)
                .count(),
            sky_through_windows,
        };
        let patches = Arc::try_unwrap(arc).unwrap_or_else(|a| (*a).clone());
        Ok(DaylightCoefficients {
            solution: Solution::from_preprocessed(p),
            patches,
            vertex,
            report,
        })
    }

    /// [`DaylightCoefficients::compute`] by the ray-cast preprocess
    /// ([`raycast::solve_sky_basis`]: the escaping rays of the transport
    /// and of the final gather binned by patch, the cluster system solved
    /// once per patch); its representative solution is the ray-cast
    /// point-in-time one under the CIE overcast sky, bitwise.
    fn by_raycast(
        mesh: Mesh,
        settings: &Settings,
        t0: Instant,
        seconds_mesh: f64,
        patches: SkyPatches,
        progress: &dyn Progress,
    ) -> Result<DaylightCoefficients> {
        let (p, basis) =
            raycast::solve_sky_basis(mesh, settings, t0, seconds_mesh, &patches, progress)?;
        let seconds_preprocess = t0.elapsed().as_secs_f64() - seconds_mesh - basis.seconds_basis;
        let report = BasisReport {
            n_bins: basis.n_bins,
            n_elements: p.mesh.elements().len(),
            n_vertices: p.mesh.n_vertices(),
            seconds_mesh,
            seconds_preprocess,
            seconds_basis: basis.seconds_basis,
            max_residual: basis.max_residual,
            unconverged: basis.unconverged,
            // Rays pass on through mirror and filter windows and are
            // binned where they leave: nothing is left out.
            sky_through_windows: 0.0,
        };
        Ok(DaylightCoefficients {
            solution: Solution::from_preprocessed(p),
            patches,
            vertex: basis.vertex,
            report,
        })
    }

    /// The frozen mesh's solution under the representative sky (CIE
    /// overcast, zenith radiance 1): the mesh and display every sensor
    /// gather reads.
    pub fn solution(&self) -> &Solution {
        &self.solution
    }

    pub fn patches(&self) -> &SkyPatches {
        &self.patches
    }

    pub fn n_bins(&self) -> usize {
        self.patches.len()
    }

    pub fn report(&self) -> &BasisReport {
        &self.report
    }

    /// Vertex `v`'s radiosity from each bin at unit radiance, by bin.
    pub fn vertex_row(&self, v: usize) -> &[Rgb] {
        let n = self.n_bins();
        &self.vertex[v * n..(v + 1) * n]
    }

    /// The vertex radiosities under sky vector `radiance` (one value per
    /// bin, W sr^-1 m^-2): `sum_b L_b B_b` (the sun, if any, given to the
    /// sky vector by the caller).
    pub fn vertex_radiosity(&self, radiance: &[f32]) -> Result<Vec<Rgb>> {
        if radiance.len() != self.n_bins() {
            return Err(Error::setting(
                "sky vector",
                radiance.len(),
                format!("needs one radiance per sky bin ({})", self.n_bins()),
            ));
        }
        Ok((0..self.solution.mesh().n_vertices())
            .map(|v| {
                self.vertex_row(v)
                    .iter()
                    .zip(radiance)
                    .fold(Rgb::BLACK, |acc, (&b, &l)| acc + b * l)
            })
            .collect())
    }
}
