//! The ray-cast preprocess's sky basis (issue 21): the vertex radiosity
//! of a sky-lit scene per unit radiance of each sky patch, from one run
//! of the stages, the contract of the hemi-cube basis (`crate::daylight`).
//!
//! Sky light enters the ray-cast preprocess in two places, and both are
//! binned by the patch the escaping ray leaves through
//! ([`SkyPatches::bin`]), on the same rays as the point-in-time solution:
//!
//! 1. the transport: each cluster's escaping rays are its first bounce
//!    ([`super::transport::Columns::sky_bins`]), and the cluster system is
//!    solved once per patch with that first bounce alone (rayon over the
//!    patches; the columns are shared);
//! 2. the final gather: a ray that escapes adds `pi w` to its patch; one
//!    that lands adds its throughput times the landed element's `kd`
//!    times that cluster's per-patch indirect light to every patch at once
//!    (and `td` times its twin's), so the gather is traced once.
//!
//! Each patch's vertex radiosity is then made as the point-in-time one
//! (`receivers::radiosity`: `kd H`, `td H(twin)`, buried vertices from
//! their neighbours), which is linear in `H`. So for any sky vector `L_b`,
//! `sum_b L_b B_b` differs from the point-in-time solution under that sky
//! only by the patch's mean radiance standing for the sky across it (and
//! by the solver's threshold), not by Monte Carlo noise: the rays are the
//! same.
//!
//! Memory: the per-patch cluster light (`2 x 12` bytes per cluster x
//! patch) and the vertex basis, 12 bytes per vertex x patch (RGB f32),
//! the gathered irradiance turned into radiosity in place, a group of
//! patches at a time.
//!
//! The basis scene holds no light sources and no emission (it is the sky
//! alone, `Scene::daylight_only`), so no direct light is sampled and
//! receiver refinement has nothing to follow: the receivers are the input
//! mesh's vertices.

use std::time::Instant;

use rayon::prelude::*;

use super::receivers::{self, Ray, Receivers};
use super::transport::{self, ClusterLight, ClusterSystem, Columns};
use super::{ClusterLevel, GatherValue, Materials, Stages};
use crate::base::color::Rgb;
use crate::base::error::{Error, Result};
use crate::base::progress::{Progress, Silent};
use crate::mesh::Mesh;
use crate::radiosity::direct_split::DirectSplit;
use crate::radiosity::report::{
    MethodReport, PreprocessReport, Preprocessed, RaycastReport, SolveReport,
};
use crate::radiosity::tracer::Tracer;
use crate::scene::light::patches::SkyPatches;
use crate::scene::settings::Settings;

/// Receivers per unit of parallel work and of progress.
const CHUNK: usize = 256;

/// The per-patch vertex radiosities of the ray-cast preprocess.
#[derive(Debug)]
pub struct SkyBasis {
    /// Vertex-major: vertex `v`'s radiosity from bin `b` at unit radiance
    /// is `vertex[v * n_bins + b]` (W m^-2 per W sr^-1 m^-2).
    pub vertex: Vec<Rgb>,
    pub n_bins: usize,
    /// The largest residual of the per-patch cluster solves and how many
    /// stopped above the solver's threshold.
    pub max_residual: f64,
    pub unconverged: usize,
    /// The per-patch cluster solves and vertex radiosities, seconds (the
    /// binned transport and gather are in the preprocess's report).
    pub seconds_basis: f64,
}

/// The ray-cast preprocess of the sky-lit `mesh` (no light sources, no
/// emission) under its own sky (the representative solution) and, from
/// the same rays, its sky basis over `patches`. `t0` and `seconds_mesh`
/// as [`super::solve`].
pub fn solve_sky_basis(
    mesh: Mesh,
    settings: &Settings,
    t0: Instant,
    seconds_mesh: f64,
    patches: &SkyPatches,
    progress: &dyn Progress,
) -> Result<(Preprocessed, SkyBasis)> {
    if settings.mesh.adaptive_passes > 0 {
        return Err(Error::setting(
            "adaptive_passes",
            settings.mesh.adaptive_passes,
            "adaptive subdivision needs the hemi-cube preprocess (--preprocess hemicube); the ray-cast one receives at every vertex",
        ));
    }
    let stages = Stages::new(&mesh, settings, t0, progress);
    if !mesh.lights().sources().is_empty()
        || stages
            .materials
            .emission
            .iter()
            .any(|e| e.max_component() > 0.0)
    {
        return Err(Error::setting(
            "sky basis",
            "lights",
            "the ray-cast sky basis is of the sky alone: the scene must hold no light sources and no emission",
        ));
    }
    let (light, report, basis) = run(&stages, patches, progress);
    drop(stages);
    let (vertex_radiosity, element_radiosity, direct_split, solve) = light;
    let report = PreprocessReport {
        n_surfaces: mesh.surfaces().len(),
        n_patches: mesh.patches().len(),
        n_elements: mesh.elements().len(),
        n_vertices: mesh.n_vertices(),
        solve,
        seconds_mesh,
        method: MethodReport::Raycast(report),
    };
    let p = Preprocessed {
        mesh,
        element_radiosity,
        vertex_radiosity,
        direct_split,
        report,
    };
    Ok((p, basis))
}

/// The representative solution: vertex and element radiosity, direct
/// split, solve report.
type Representative = (Vec<Rgb>, Vec<Rgb>, DirectSplit, SolveReport);

/// The stages of [`solve_sky_basis`] on `stages`' mesh.
fn run(
    stages: &Stages,
    patches: &SkyPatches,
    progress: &dyn Progress,
) -> (Representative, RaycastReport, SkyBasis) {
    let mut report = stages.report();
    let level = stages.clusters(&mut report);
    let columns = stages.transport(&level, Some(patches), &mut report);
    let (sources, light) = stages.cluster_solve(&level, &columns, &mut report);
    let t = Instant::now();
    let (bins, max_residual, unconverged) = per_patch(stages, &level, &columns, patches.len());
    drop(columns);
    let mut seconds_basis = t.elapsed().as_secs_f64();
    let (receivers, direct) = stages.direct_light(&level.tracer, sources.len(), &mut report);
    let t = Instant::now();
    let ng = stages.gather_rays(receivers.len(), &report);
    report.gather_rays_per_vertex = ng;
    let field = stages.field(&level, &direct, &light);
    let binned = Binned {
        tracer: &level.tracer,
        receivers: &receivers,
        materials: &stages.materials,
        field: &field,
        level: &level,
        bins: &bins,
        patches,
    };
    let (gathered, mut vertex) = binned.gather(ng, stages.seed, progress);
    report.gather_rays = receivers.len() as u64 * ng as u64;
    report.seconds_gather = t.elapsed().as_secs_f64();
    let (vertex_radiosity, element_radiosity, direct_split) =
        stages.radiosity(&level.tracer, &receivers, &direct, &gathered, &mut report);
    let t = Instant::now();
    let n_bins = patches.len();
    into_radiosity(
        stages,
        &level.tracer,
        &receivers,
        &gathered,
        &mut vertex,
        n_bins,
    );
    seconds_basis += t.elapsed().as_secs_f64();
    let basis = SkyBasis {
        vertex,
        n_bins,
        max_residual,
        unconverged,
        seconds_basis,
    };
    let representative = (
        vertex_radiosity,
        element_radiosity,
        direct_split,
        light.report,
    );
    (representative, report, basis)
}

/// Every cluster's light per patch, cluster-major (`[c * n_bins + b]`):
/// the total and the indirect part (what the gather reads on the twin and
/// on the landed face), by one cluster solve per patch with that patch's
/// first bounce alone; with the largest residual and the unconverged count.
fn per_patch(
    stages: &Stages,
    level: &ClusterLevel,
    columns: &Columns,
    n_bins: usize,
) -> (PatchLight, f64, usize) {
    let n_c = level.clusters.len();
    let system = ClusterSystem {
        columns,
        clusters: &level.clusters,
        open_area: &level.open_area,
        buried: &level.buried,
        tracer: &level.tracer,
        materials: &stages.materials,
    };
    let solver = &stages.settings.solver;
    stages.progress.start("sky patches", n_bins as u64);
    let solved: Vec<ClusterLight> = (0..n_bins)
        .into_par_iter()
        .map(|b| {
            let sky: Vec<Rgb> = (0..n_c).map(|c| columns.sky_bins[c * n_bins + b]).collect();
            let light = transport::solve(
                &system,
                &sky,
                &[],
                solver,
                stages.direct_only,
                None,
                &Silent,
            );
            stages.progress.advance(1);
            light
        })
        .collect();
    stages.progress.finish();
    let max_residual = solved.iter().map(|l| l.report.residual).fold(0.0, f64::max);
    let unconverged = solved
        .iter()
        .filter(|l| !l.report.converged && l.report.residual > solver.threshold)
        .count();
    let mut light = PatchLight {
        total: vec![Rgb::BLACK; n_c * n_bins],
        indirect: vec![Rgb::BLACK; n_c * n_bins],
        n_bins,
    };
    for (b, s) in solved.iter().enumerate() {
        for c in 0..n_c {
            light.total[c * n_bins + b] = s.total[c];
            light.indirect[c * n_bins + b] = s.indirect[c];
        }
    }
    (light, max_residual, unconverged)
}

/// The clusters' light per patch at unit radiance ([`per_patch`]).
struct PatchLight {
    total: Vec<Rgb>,
    indirect: Vec<Rgb>,
    n_bins: usize,
}

impl PatchLight {
    fn total(&self, c: usize) -> &[Rgb] {
        &self.total[c * self.n_bins..(c + 1) * self.n_bins]
    }
    fn indirect(&self, c: usize) -> &[Rgb] {
        &self.indirect[c * self.n_bins..(c + 1) * self.n_bins]
    }
}

/// What the binned gather reads.
struct Binned<'a> {
    tracer: &'a Tracer<'a>,
    receivers: &'a Receivers,
    materials: &'a Materials,
    /// The representative sky's field, for the representative solution.
    field: &'a receivers::Field<'a>,
    level: &'a ClusterLevel<'a>,
    bins: &'a PatchLight,
    patches: &'a SkyPatches,
}

impl Binned<'_> {
    /// The final gather of every receiver, `rays` each (the point-in-time
    /// gather's rays, `receivers::gather_at`): the representative sky's
    /// (irradiance, buried) per vertex, and the irradiance per patch at
    /// unit radiance, vertex-major.
    fn gather(
        &self,
        rays: u32,
        seed: u64,
        progress: &dyn Progress,
    ) -> (Vec<GatherValue>, Vec<Rgb>) {
        let n_v = self.receivers.len();
        let nb = self.bins.n_bins;
        progress.start("gather", n_v as u64);
        let rows: Vec<(GatherValue, Vec<Rgb>)> = (0..n_v)
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|v| {
                if v % CHUNK == 0 {
                    progress.advance(CHUNK.min(n_v - v) as u64);
                }
                self.at(v, rays, seed)
            })
            .collect();
        progress.finish();
        let mut gathered = Vec::with_capacity(n_v);
        let mut by_bin = Vec::with_capacity(n_v * nb);
        for (g, row) in rows {
            gathered.push(g);
            by_bin.extend(row);
        }
        (gathered, by_bin)
    }

    /// Receiver `v`'s gather ([`Binned::gather`]).
    fn at(&self, v: usize, rays: u32, seed: u64) -> (GatherValue, Vec<Rgb>) {
        let (field, materials, nb) = (self.field, self.materials, self.bins.n_bins);
        let mut row = vec![Rgb::BLACK; nb];
        let Some(e) = self.receivers.element(v) else {
            return ((Rgb::BLACK, false), row);
        };
        if field.direct_only && rays == 0 {
            return ((Rgb::BLACK, false), row);
        }
        let clusters = &self.level.clusters;
        if rays == 0 {
            let c = clusters.of(e) as usize;
            row.copy_from_slice(self.bins.indirect(c));
            return ((field.cluster_indirect[c], false), row);
        }
        let sky = self.tracer.mesh.lights().sky;
        let mut sum = Rgb::BLACK;
        let pi = std::f32::consts::PI;
        let (valid, backs) = receivers::gather_at(
            self.tracer,
            self.receivers,
            v,
            rays,
            seed,
            |ray| match ray {
                Ray::Lands(l) => {
                    sum += field.at(self.tracer, materials, l);
                    if field.direct_only {
                        return;
                    }
                    let e = l.element as usize;
                    let kd = materials.kd[e] * l.throughput;
                    let ind = self.bins.indirect(clusters.of(e) as usize);
                    for (acc, &h) in row.iter_mut().zip(ind) {
                        *acc += kd * h;
                    }
                    if materials.td[e].max_component() > 0.0 {
                        let twin = self.tracer.mesh.elements()[e].twin as usize;
                        let td = materials.td[e] * l.throughput;
                        let tot = self.bins.total(clusters.of(twin) as usize);
                        for (acc, &h) in row.iter_mut().zip(tot) {
                            *acc += td * h;
                        }
                    }
                }
                Ray::Escapes(d, w) => {
                    if let Some(sky) = sky {
                        sum += sky.radiance(d) * w * pi;
                    }
                    row[self.patches.bin(d)] += w * pi;
                }
            },
        );
        let share = 1.0 / valid.max(1) as f32;
        row.iter_mut().for_each(|h| *h *= share);
        ((sum * share, backs * 2 > rays || valid == 0), row)
    }
}

/// The gathered per-patch irradiance `vertex` (vertex-major, `n_bins` a
/// vertex) turned into vertex radiosity in place, as the representative
/// solution's (`receivers::radiosity`, buried vertices from their
/// neighbours); groups of patches in parallel.
fn into_radiosity(
    stages: &Stages,
    tracer: &Tracer,
    receivers: &Receivers,
    gathered: &[GatherValue],
    vertex: &mut [Rgb],
    n_bins: usize,
) {
    let n_v = receivers.len();
    let group = 4 * rayon::current_num_threads().max(1);
    stages.progress.start("sky basis radiosity", n_bins as u64);
    for first in (0..n_bins).step_by(group) {
        let bins: Vec<usize> = (first..(first + group).min(n_bins)).collect();
        let view: &[Rgb] = vertex;
        let done: Vec<Vec<Rgb>> = bins
            .par_iter()
            .map(|&b| {
                let h: Vec<Option<Rgb>> = (0..n_v)
                    .map(|v| (!gathered[v].1).then(|| view[v * n_bins + b]))
                    .collect();
                receivers::radiosity(tracer, receivers, &stages.materials, &h, &h)
            })
            .collect();
        for (&b, values) in bins.iter().zip(&done) {
            for (v, &x) in values.iter().enumerate() {
                vertex[v * n_bins + b] = x;
            }
        }
        stages.progress.advance(bins.len() as u64);
    }
    stages.progress.finish();
}
