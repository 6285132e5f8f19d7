//! The ray-cast preprocess, for scenes of many small polygons: memory and
//! time grow about linearly with the scene instead of as elements x patches.
//!
//! Three levels, each held in what it needs and no more:
//!
//! 1. **Shooters** are [`Clusters`] of elements ([`transport`]). Each
//!    cluster casts `transport_rays` cosine-distributed rays from its own
//!    elements; the fraction landing on each other cluster is the factor to
//!    it (Malley's method, as in Wallace, Elmquist & Haines 1989 and Sillion
//!    & Puech 1994, 4.5), and it is shot by reciprocity. Progressive
//!    refinement solves the cluster system to the solver's threshold (Cohen
//!    et al. 1988), with the hemi-cube solver's energy bookkeeping.
//!    Storage: one sparse column per cluster.
//! 2. **Direct light** ([`receivers`]) reaches every *vertex* of the mesh by shadow rays to
//!    points on the emitters (`light_samples` per vertex, stratified over
//!    the emitters' power), so shadows are as sharp as the mesh.
//! 3. **Indirect light** at every vertex is a final gather (Lischinski,
//!    Tampieri & Greenberg 1992; Smits, Arvo & Greenberg 1994): cosine-
//!    distributed rays, each bringing back the radiosity where it lands,
//!    that is the direct light interpolated there plus the cluster
//!    solution's indirect light. Emitters that shadow rays sample are not
//!    counted again by the gather.
//!
//! Vertices are the receivers: the display interpolates exactly what was
//! computed, and a sliver triangle costs nothing extra. A vertex whose
//! gather sees mostly the backs of one-sided faces lies inside a closed
//! object (the floor under a block) and takes its neighbours' value; backs
//! met right beside the vertex (where a wall stands on a floor) are left out
//! of its mean rather than darkening it.
//!
//! Rays are cast by [`tracer`]. Planar mirrors and filters ([`Mesh::mirror_surfaces`]) pass rays on,
//! reflected or straight, attenuated as in the hemi-cube preprocess (3.12);
//! translucent sheets (`td`) pass on light to their twin face.
//!
//! Invariants (tests in `tests/raycast.rs`): a closed white furnace gives
//! B = E / (1 - rho) at every vertex; the energy bookkeeping closes; the
//! image agrees with the hemi-cube preprocess on a scene both can solve.

use std::time::{Duration, Instant};

use crate::base::color::Rgb;
use crate::base::error::{Error, Result};
use crate::base::progress::Progress;
use crate::mesh::{Mesh, NO_TWIN};
use crate::radiosity::direct_light;
use crate::radiosity::direct_split::{all_small, emitting_patches, DirectSplit};
use crate::radiosity::report::{
    MethodReport, PreprocessReport, Preprocessed, RaycastReport, SolveReport,
};
use crate::radiosity::tracer::{self, Tracer};
use crate::scene::light::patches::SkyPatches;
use crate::scene::settings::{Mode, Settings};

pub mod cluster;
mod receivers;
mod refine;
mod sky_basis;
mod transport;

use cluster::Clusters;
pub use receivers::RECEIVER_INSET;
use receivers::{DirectLight, Field, Receivers};
pub use sky_basis::{solve_sky_basis, SkyBasis};

/// Emitters are sampled by shadow rays unless they cover more than this
/// share of the scene's area (a furnace), where the gather finds them well.
pub const LIGHT_SAMPLING_AREA_SHARE: f64 = 0.25;

/// Shooter clusters when the setting is 0: one per this many elements,
/// within [`AUTO_CLUSTERS_MIN`]..=[`AUTO_CLUSTERS_MAX`].
pub const ELEMENTS_PER_CLUSTER: usize = 64;
pub const AUTO_CLUSTERS_MIN: usize = 256;
pub const AUTO_CLUSTERS_MAX: usize = 4096;

/// One receiver's final gather: its indirect irradiance, and whether it is
/// buried (its hemisphere sees mostly backs).
pub type GatherValue = (Rgb, bool);

/// Where the final gather runs: the stage that dominates a big scene, and
/// the one that splits, since each receiver's rays are seeded by the
/// receiver alone.
#[derive(Clone, Copy)]
pub enum Gather<'a> {
    /// Every receiver, here.
    Here,
    /// Shared out by the caller: given the number of receivers and the rays
    /// each, it returns every receiver's value, in order, made by
    /// [`gather_range`] wherever it likes (other processes, other machines).
    /// The time limit cannot thin such a gather, so it is refused with one.
    Elsewhere(&'a (dyn Fn(usize, u32) -> Result<Vec<GatherValue>> + Sync)),
}

impl std::fmt::Debug for Gather<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Gather::Here => write!(f, "Gather::Here"),
            Gather::Elsewhere(_) => write!(f, "Gather::Elsewhere"),
        }
    }
}

/// The stages' result: radiosity at every vertex and element, and the
/// reports.
#[derive(Debug)]
struct RaycastSolution {
    /// The mesh receiver refinement made (`None`: the input mesh).
    pub mesh: Option<Mesh>,
    pub vertex_radiosity: Vec<Rgb>,
    pub element_radiosity: Vec<Rgb>,
    pub direct_split: DirectSplit,
    pub solve: SolveReport,
    pub report: RaycastReport,
}

/// What each element does with light: diffuse reflectance, transmittance
/// to its twin, emitted radiosity, and whether shadow rays sample it.
struct Materials {
    kd: Vec<Rgb>,
    td: Vec<Rgb>,
    emission: Vec<Rgb>,
    light: Vec<bool>,
}

impl Materials {
    fn new(mesh: &Mesh, light_samples: u32) -> Materials {
        let n = mesh.elements().len();
        let kd = (0..n).map(|e| mesh.reflectance(e)).collect();
        let td = (0..n)
            .map(|e| match mesh.elements()[e].twin {
                NO_TWIN => Rgb::BLACK,
                _ => mesh.material_of(e).td,
            })
            .collect();
        let emission: Vec<Rgb> = (0..n).map(|e| mesh.emitted_radiosity(e)).collect();
        let area = |e: usize| mesh.elements()[e].area;
        let emits = |e: usize| emission[e].max_component() > 0.0;
        let total: f64 = (0..n).map(area).sum();
        let emitting: f64 = (0..n).filter(|&e| emits(e)).map(area).sum();
        let sample =
            light_samples > 0 && emitting > 0.0 && emitting <= LIGHT_SAMPLING_AREA_SHARE * total;
        let light = (0..n).map(|e| sample && emits(e)).collect();
        Materials {
            kd,
            td,
            emission,
            light,
        }
    }
}

/// The ray-cast preprocess (Wallace, Elmquist & Haines 1989) on `mesh`,
/// built `seconds_mesh` after `t0`, when the whole preprocess began (for
/// the time limit).
pub fn solve(
    mesh: Mesh,
    settings: &Settings,
    t0: Instant,
    seconds_mesh: f64,
    progress: &dyn Progress,
    gather: Gather,
) -> Result<Preprocessed> {
    if settings.mesh.adaptive_passes > 0 {
        return Err(Error::setting(
            "adaptive_passes",
            settings.mesh.adaptive_passes,
            "adaptive subdivision needs the hemi-cube preprocess (--preprocess hemicube); the ray-cast one receives at every vertex",
        ));
    }
    if let (Gather::Elsewhere(_), Some(limit)) = (gather, settings.solver.time_limit) {
        return Err(Error::setting(
            "time_limit",
            limit,
            "a gather shared out to other processes cannot be thinned to a time limit: leave it out",
        ));
    }
    let r = run(&mesh, settings, t0, progress, gather)?;
    let mesh = r.mesh.unwrap_or(mesh);
    let report = PreprocessReport {
        n_surfaces: mesh.surfaces().len(),
        n_patches: mesh.patches().len(),
        n_elements: mesh.elements().len(),
        n_vertices: mesh.n_vertices(),
        solve: r.solve,
        seconds_mesh,
        method: MethodReport::Raycast(r.report),
    };
    Ok(Preprocessed {
        mesh,
        element_radiosity: r.element_radiosity,
        vertex_radiosity: r.vertex_radiosity,
        direct_split: r.direct_split,
        report,
    })
}

/// Runs the stages on a mesh; `started` is when the whole preprocess began
/// (for the time limit).
fn run(
    mesh: &Mesh,
    settings: &Settings,
    started: Instant,
    progress: &dyn Progress,
    gather: Gather,
) -> Result<RaycastSolution> {
    let stages = Stages::new(mesh, settings, started, progress);
    let mut report = stages.report();
    let level = stages.clusters(&mut report);
    let columns = stages.transport(&level, None, &mut report);
    let (sources, light) = stages.cluster_solve(&level, &columns, &mut report);
    drop(columns);
    let (receivers, direct) = stages.direct_light(&level.tracer, sources.len(), &mut report);
    let refined = stages.refine(&level.tracer, &direct, &mut report);
    let gathered = match gather {
        Gather::Here => {
            let all = 0..receivers.len();
            stages.gather(&level, &receivers, &direct, &light, all, &mut report)
        }
        Gather::Elsewhere(share_out) => {
            let t = Instant::now();
            let rays = stages.gather_rays(receivers.len(), &report);
            let values = share_out(receivers.len(), rays)?;
            if values.len() != receivers.len() {
                return Err(Error::setting(
                    "gather",
                    values.len(),
                    format!(
                        "the shared-out gather returned that many values for {} receivers",
                        receivers.len()
                    ),
                ));
            }
            report.gather_rays_per_vertex = rays;
            report.gather_rays = receivers.len() as u64 * rays as u64;
            report.seconds_gather = t.elapsed().as_secs_f64();
            values
        }
    };
    let Some(refined) = refined else {
        let (vertex_radiosity, element_radiosity, direct_split) =
            stages.radiosity(&level.tracer, &receivers, &direct, &gathered, &mut report);
        return Ok(RaycastSolution {
            mesh: None,
            vertex_radiosity,
            element_radiosity,
            direct_split,
            solve: light.report,
            report,
        });
    };
    // The refined receivers: direct light their own, indirect carried from
    // the gather at the input vertices.
    drop(level);
    let gathered = refined.carry(&gathered);
    let fine = Stages {
        mesh: &refined.mesh,
        materials: Materials::new(&refined.mesh, settings.raycast.light_samples),
        ..stages
    };
    let tracer = Tracer::new(&refined.mesh, settings);
    let receivers = Receivers::new(&tracer);
    let (vertex_radiosity, element_radiosity, direct_split) =
        fine.radiosity(&tracer, &receivers, &refined.direct, &gathered, &mut report);
    drop((fine, receivers, tracer));
    Ok(RaycastSolution {
        mesh: Some(refined.mesh),
        vertex_radiosity,
        element_radiosity,
        direct_split,
        solve: light.report,
        report,
    })
}

/// The final gather of the receivers in `range` (`rays` each) of the
/// ray-cast preprocess of `mesh`: what a [`Gather::Elsewhere`] shares out.
/// It runs the stages before the gather (clusters, transport, the cluster
/// solution, direct light: deterministic, so every process that runs them
/// gets the same), then gathers only `range`.
pub fn gather_range(
    mesh: &Mesh,
    settings: &Settings,
    range: std::ops::Range<usize>,
    rays: u32,
    progress: &dyn Progress,
) -> Result<Vec<GatherValue>> {
    let stages = Stages::new(mesh, settings, Instant::now(), progress);
    let mut report = stages.report();
    let level = stages.clusters(&mut report);
    let columns = stages.transport(&level, None, &mut report);
    let (sources, light) = stages.cluster_solve(&level, &columns, &mut report);
    drop(columns);
    let (receivers, direct) = stages.direct_light(&level.tracer, sources.len(), &mut report);
    if range.start > range.end || range.end > receivers.len() {
        return Err(Error::setting(
            "gather range",
            format!("{}..{}", range.start, range.end),
            format!("the preprocess has {} receivers", receivers.len()),
        ));
    }
    let field = stages.field(&level, &direct, &light);
    Ok(receivers::gather(
        &level.tracer,
        &receivers,
        &stages.materials,
        &field,
        rays,
        stages.seed,
        range,
        progress,
    ))
}

/// What every stage of [`run`] reads, so each takes only what the stages
/// before it made.
struct Stages<'a> {
    mesh: &'a Mesh,
    settings: &'a Settings,
    /// When the whole preprocess began (for the time limit).
    started: Instant,
    progress: &'a dyn Progress,
    seed: u64,
    direct_only: bool,
    materials: Materials,
}

/// The shooters' level as the clusters stage leaves it: the clusters, the
/// tracer, the elements that neither shoot nor receive and each cluster's
/// unburied area.
struct ClusterLevel<'a> {
    clusters: Clusters,
    tracer: Tracer<'a>,
    buried: Vec<bool>,
    open_area: Vec<f64>,
}

impl<'a> Stages<'a> {
    /// Clusters, and the elements that neither shoot nor receive: those
    /// inside closed objects (or interpenetrating geometry).
    fn clusters(&self, report: &mut RaycastReport) -> ClusterLevel<'a> {
        let (mesh, rs) = (self.mesh, &self.settings.raycast);
        let n_e = mesh.elements().len();
        let t = Instant::now();
        let target = match rs.clusters {
            0 => (n_e / ELEMENTS_PER_CLUSTER).clamp(AUTO_CLUSTERS_MIN, AUTO_CLUSTERS_MAX),
            n => n as usize,
        };
        let clusters = Clusters::build(mesh, target);
        let n_c = clusters.len();
        report.clusters = n_c;
        let tracer = Tracer::new(mesh, self.settings);
        let buried = tracer::buried_elements(&tracer, self.seed);
        let open_area: Vec<f64> = (0..n_c)
            .map(|c| {
                let members = clusters.members(c).iter().map(|&e| e as usize);
                let a: f64 = members
                    .filter(|&e| !buried[e])
                    .map(|e| mesh.elements()[e].area)
                    .sum();
                if a > 0.0 {
                    a
                } else {
                    clusters.area(c)
                }
            })
            .collect();
        report.seconds_clusters = t.elapsed().as_secs_f64();
        ClusterLevel {
            clusters,
            tracer,
            buried,
            open_area,
        }
    }

    /// The transport between the clusters ([`transport::transport`]),
    /// with the sky binned by `patches` if given.
    fn transport(
        &self,
        level: &ClusterLevel,
        patches: Option<&SkyPatches>,
        report: &mut RaycastReport,
    ) -> transport::Columns {
        let t = Instant::now();
        let m = self.settings.raycast.transport_rays;
        let columns = transport::transport(
            &level.tracer,
            &level.clusters,
            &level.buried,
            &level.open_area,
            m,
            self.seed,
            patches,
            self.progress,
        );
        report.transport_rays = level.clusters.len() as u64 * m as u64;
        report.seconds_transport = t.elapsed().as_secs_f64();
        columns
    }

    /// The clusters' light-source irradiance and the cluster solve
    /// ([`transport::solve`]).
    fn cluster_solve(
        &self,
        level: &ClusterLevel,
        columns: &transport::Columns,
        report: &mut RaycastReport,
    ) -> (Vec<Rgb>, transport::ClusterLight) {
        // The cluster solve is cheap; leave most of a time limit to the gather.
        let t = Instant::now();
        let deadline = self
            .settings
            .solver
            .time_limit
            .map(|s| self.started + Duration::from_secs_f64(s * 0.5));
        let (tracer, clusters, buried) = (&level.tracer, &level.clusters, &level.buried);
        let sources = transport::cluster_sources(tracer, clusters, buried, self.seed);
        let system = transport::ClusterSystem {
            columns,
            clusters,
            open_area: &level.open_area,
            buried,
            tracer,
            materials: &self.materials,
        };
        let light = transport::solve(
            &system,
            &columns.sky,
            &sources,
            &self.settings.solver,
            self.direct_only,
            deadline,
            self.progress,
        );
        report.seconds_solve = t.elapsed().as_secs_f64();
        (sources, light)
    }

    /// The receivers (the vertices) and their direct light by shadow rays;
    /// `n_sources` is how many clusters shot their own (for the ray count).
    fn direct_light(
        &self,
        tracer: &Tracer,
        n_sources: usize,
        report: &mut RaycastReport,
    ) -> (Receivers, Vec<Rgb>) {
        let rs = &self.settings.raycast;
        let t = Instant::now();
        let receivers = Receivers::new(tracer);
        let n_v = receivers.len();
        let ns = if report.lights_sampled {
            rs.light_samples
        } else {
            0
        };
        let light = DirectLight::new(tracer, &self.materials, ns, self.seed);
        let direct = receivers::direct_light(&light, self.mesh, &receivers, self.progress);
        // With the vertices' rays to the light sources, and the clusters' (see
        // `transport`).
        let lights = self.mesh.lights().sources();
        let per_vertex: u64 = lights
            .iter()
            .map(|l| direct_light::rays_per_receiver(l.as_ref()) as u64)
            .sum();
        report.shadow_rays = n_v as u64 * (ns as u64 + per_vertex)
            + (n_sources as u64) * transport::CLUSTER_SHADOW_POINTS as u64 * lights.len() as u64;
        report.seconds_direct = t.elapsed().as_secs_f64();
        (receivers, direct)
    }

    /// Receivers that follow the light ([`refine`]): the mesh refined where
    /// the direct light changes across elements, with the direct light at
    /// its receivers.
    fn refine(
        &self,
        tracer: &Tracer,
        direct: &[Rgb],
        report: &mut RaycastReport,
    ) -> Option<refine::Refined> {
        let ns = if report.lights_sampled {
            self.settings.raycast.light_samples
        } else {
            0
        };
        refine::refine(
            tracer,
            &self.materials,
            ns,
            direct,
            self.settings,
            self.seed,
            self.progress,
            &mut report.refine,
        )
    }

    /// The stages' shared state for `mesh`.
    fn new(
        mesh: &'a Mesh,
        settings: &'a Settings,
        started: Instant,
        progress: &'a dyn Progress,
    ) -> Stages<'a> {
        Stages {
            mesh,
            settings,
            started,
            progress,
            seed: settings.hemicube.seed,
            direct_only: settings.solver.mode == Mode::Direct,
            materials: Materials::new(mesh, settings.raycast.light_samples),
        }
    }

    /// The report the stages fill in, with what they read of it set: whether
    /// any emitter is sampled by shadow rays.
    fn report(&self) -> RaycastReport {
        RaycastReport {
            lights_sampled: self.materials.light.iter().any(|&l| l),
            ..Default::default()
        }
    }

    /// Gather rays per receiver: the setting, thinned to what a time limit
    /// leaves at the rate the transport ran.
    fn gather_rays(&self, n_v: usize, report: &RaycastReport) -> u32 {
        let mut ng = self.settings.raycast.gather_rays;
        if let Some(limit) = self.settings.solver.time_limit {
            let left = limit - self.started.elapsed().as_secs_f64();
            let rate = report.transport_rays as f64 / report.seconds_transport.max(1e-3);
            ng = ng.min((left.max(0.0) * rate * 0.8 / n_v.max(1) as f64) as u32);
        }
        ng
    }

    /// What a gather ray brings back where it lands.
    fn field<'b>(
        &self,
        level: &'b ClusterLevel,
        direct: &'b [Rgb],
        light: &'b transport::ClusterLight,
    ) -> Field<'b> {
        Field {
            direct,
            clusters: &level.clusters,
            cluster_total: &light.total,
            cluster_indirect: &light.indirect,
            direct_only: self.direct_only,
        }
    }

    /// The final gather of indirect light at the receivers of `range`,
    /// thinned to what a time limit leaves; per vertex, (irradiance,
    /// buried).
    fn gather(
        &self,
        level: &ClusterLevel,
        receivers: &Receivers,
        direct: &[Rgb],
        light: &transport::ClusterLight,
        range: std::ops::Range<usize>,
        report: &mut RaycastReport,
    ) -> Vec<GatherValue> {
        let t = Instant::now();
        let n_v = receivers.len();
        let ng = self.gather_rays(n_v, report);
        report.gather_rays_per_vertex = ng;
        let field = self.field(level, direct, light);
        let (tracer, materials) = (&level.tracer, &self.materials);
        let gathered = receivers::gather(
            tracer,
            receivers,
            materials,
            &field,
            ng,
            self.seed,
            range,
            self.progress,
        );
        report.gather_rays = n_v as u64 * ng as u64;
        report.seconds_gather = t.elapsed().as_secs_f64();
        gathered
    }

    /// Radiosity at every vertex (a buried one takes its neighbours') and
    /// every element (the mean of its vertices'), and the vertex
    /// radiosities without the direct light of the sampled emitters and
    /// the light sources (the shadow-ray stage's `direct`: a renderer adds
    /// it back per pixel, [`DirectSplit`]).
    fn radiosity(
        &self,
        tracer: &Tracer,
        receivers: &Receivers,
        direct: &[Rgb],
        gathered: &[(Rgb, bool)],
        report: &mut RaycastReport,
    ) -> (Vec<Rgb>, Vec<Rgb>, DirectSplit) {
        let irradiance: Vec<Option<Rgb>> = (0..receivers.len())
            .map(|v| (!gathered[v].1).then(|| direct[v] + gathered[v].0))
            .collect();
        // The renderer adds back the light sources' direct light and, when
        // every sampled emitter is small enough for it, the emitters'
        // (`emitting_patches`); otherwise the emitters' direct light stays
        // here with the rest, as the vertices' estimate does not keep it
        // per emitter.
        let m = &self.materials;
        let all_small = all_small(self.mesh, |e| m.light[e]);
        let kept = if all_small || self.mesh.lights().sources().is_empty() {
            None
        } else {
            Some(receivers::source_light(tracer, receivers, self.seed))
        };
        let indirect: Vec<Option<Rgb>> = (0..receivers.len())
            .map(|v| {
                (!gathered[v].1).then(|| match (&kept, all_small) {
                    (_, true) => gathered[v].0,
                    (Some(src), false) => gathered[v].0 + direct[v] - src[v],
                    (None, false) => gathered[v].0 + direct[v],
                })
            })
            .collect();
        report.buried_vertices = gathered.iter().filter(|g| g.1).count();
        let vertex_radiosity = receivers::radiosity(tracer, receivers, m, &irradiance, &irradiance);
        let split = DirectSplit {
            emitters: match all_small {
                true => emitting_patches(self.mesh, |e| m.light[e]),
                false => Vec::new(),
            },
            vertex_radiosity: receivers::radiosity(tracer, receivers, m, &indirect, &irradiance),
        };
        let element_radiosity = self
            .mesh
            .elements()
            .iter()
            .map(|el| {
                let ids = el.vertex_ids();
                let sum = ids
                    .iter()
                    .fold(Rgb::BLACK, |s, &v| s + vertex_radiosity[v as usize]);
                sum * (1.0 / ids.len() as f32)
            })
            .collect();
        (vertex_radiosity, element_radiosity, split)
    }
}
