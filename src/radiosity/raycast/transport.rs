//! The shooters' level of the ray-cast preprocess: Monte Carlo transport
//! between [`Clusters`] and its progressive-refinement solution.
//!
//! Each cluster's rays estimate what *it* sees (its row F_ji, summing to at
//! most 1 exactly); it is shot by reciprocity, F_ij = A_j F_ji / A_i, so
//! every receiver's irradiance is gathered over its own hemisphere, as the
//! hemi-cube's rows are. (Counting the rays that land on a cluster instead
//! adds the noise of their number even where the radiance is uniform: a
//! furnace was off by 1 %.) The energy bookkeeping is the hemi-cube
//! solver's: emitted = absorbed + escaped + unshot, where what a shot does
//! not deliver counts as escaped.

use std::time::Instant;

use rayon::prelude::*;

use super::cluster::{AreaSampler, Clusters};
use super::Materials;
use crate::base::color::Rgb;
use crate::base::math::Frame;
use crate::base::progress::Progress;
use crate::radiosity::direct_light::at_point;
use crate::radiosity::report::SolveReport;
use crate::radiosity::tracer::{cosine_direction, near_distance, stream, Tracer};
use crate::scene::light::patches::SkyPatches;
use crate::scene::settings::SolverSettings;

/// Per shooter, `(receiver, F_ij per band)`, and each cluster's
/// irradiance from the sky its rays that escape see (empty without a sky);
/// with sky patches, also by patch at unit radiance (`sky_bins[c * n_bins
/// + b]`, the same rays: [`super::sky_basis`]).
pub(super) struct Columns {
    start: Vec<usize>,
    entries: Vec<(u32, [f32; 3])>,
    pub sky: Vec<Rgb>,
    pub sky_bins: Vec<Rgb>,
}

impl Columns {
    fn of(&self, c: usize) -> &[(u32, [f32; 3])] {
        &self.entries[self.start[c]..self.start[c + 1]]
    }
}

/// One cluster's transport rays: what it sees, `(cluster, F_ji per band)`.
type Row = Vec<(u32, [f32; 3])>;

/// Traces `rays` cosine-distributed rays from the unburied elements of
/// every cluster (stratified by area) and returns the transport by
/// reciprocity (see the module doc); with `patches`, the escaping rays
/// are binned by the patch they leave through as well.
#[allow(clippy::too_many_arguments)]
pub(super) fn transport(
    tracer: &Tracer,
    clusters: &Clusters,
    buried: &[bool],
    open_area: &[f64],
    rays: u32,
    seed: u64,
    patches: Option<&SkyPatches>,
    progress: &dyn Progress,
) -> Columns {
    let n_c = clusters.len();
    progress.start("transport", n_c as u64);
    // Rows: what each cluster sees, in fractions of its rays.
    let sky = tracer.mesh.lights().sky;
    let n_bins = patches.map_or(0, |p| p.len());
    let rows: Vec<(Row, Rgb, Vec<Rgb>)> = (0..n_c)
        .into_par_iter()
        .map(|c| {
            let picks = clusters.area_sampler(c, tracer.mesh, buried);
            progress.advance(1);
            if picks.total() <= 0.0 {
                return (Vec::new(), Rgb::BLACK, vec![Rgb::BLACK; n_bins]);
            }
            trace_row(tracer, clusters, &picks, c, rays, seed, patches)
        })
        .collect();
    let sky_irradiance = match sky {
        Some(_) => rows.iter().map(|r| r.1).collect(),
        None => Vec::new(),
    };
    let mut sky_bins = Vec::with_capacity(n_c * n_bins);
    let rows: Vec<Row> = rows
        .into_iter()
        .map(|r| {
            sky_bins.extend(r.2);
            r.0
        })
        .collect();
    progress.finish();
    let (start, entries) = by_reciprocity(&rows, open_area);
    Columns {
        start,
        entries,
        sky: sky_irradiance,
        sky_bins,
    }
}

/// Cluster `c`'s row, the sky irradiance its escaping rays see and, with
/// `patches`, that per patch at unit radiance: the per-cluster work of
/// [`transport`], run in parallel over the clusters.
fn trace_row(
    tracer: &Tracer,
    clusters: &Clusters,
    picks: &AreaSampler,
    c: usize,
    rays: u32,
    seed: u64,
    patches: Option<&SkyPatches>,
) -> (Row, Rgb, Vec<Rgb>) {
    let mesh = tracer.mesh;
    let sky = mesh.lights().sky;
    let mut sky_sum = Rgb::BLACK;
    let mut bins = vec![Rgb::BLACK; patches.map_or(0, |p| p.len())];
    let mut hits: Vec<(u32, [f32; 3])> = Vec::with_capacity(rays as usize);
    let mut rng = stream(seed, 0x7a5, c as u64);
    let mut valid = 0u32;
    for k in 0..rays {
        let e = picks.pick(k, rays, rng.uniform());
        let p = tracer.sample_element(e, rng.uniform(), rng.uniform());
        let n = mesh.surface_of(e).normal;
        let d = cosine_direction(&Frame::from_normal(n), rng.uniform(), rng.uniform());
        let near = near_distance(mesh.elements()[e].area);
        let before = hits.len();
        let mut rejected = false;
        let escape = tracer.follow(p + n * tracer.eps, d, rng.uniform(), |l| {
            if l.back && hits.len() == before && l.t < near {
                // The start lies under geometry standing on it.
                rejected = true;
            } else if !l.back {
                let w = l.throughput;
                hits.push((clusters.of(l.element as usize), [w.r(), w.g(), w.b()]));
            }
        });
        valid += !rejected as u32;
        if let (Some((d, w)), Some(sky), false) = (escape, sky, rejected) {
            sky_sum += sky.radiance(d) * w;
            if let Some(p) = patches {
                bins[p.bin(d)] += w;
            }
        }
    }
    let share = 1.0 / valid.max(1) as f32;
    // Cosine-distributed rays: H = pi mean(L).
    let sky_h = sky_sum * (std::f32::consts::PI * share);
    bins.iter_mut()
        .for_each(|h| *h *= std::f32::consts::PI * share);
    hits.sort_unstable_by_key(|h| h.0);
    let mut row: Vec<(u32, [f32; 3])> = Vec::new();
    for (to, w) in hits {
        let w = w.map(|x| x * share);
        match row.last_mut() {
            Some(last) if last.0 == to => (0..3).for_each(|b| last.1[b] += w[b]),
            _ => row.push((to, w)),
        }
    }
    (row, sky_h, bins)
}

/// The rows turned into columns (`start`, `entries`) by reciprocity:
/// shooter i delivers A_j F_ji / A_i to j, which is what [`Shooter`] reads.
fn by_reciprocity(rows: &[Row], open_area: &[f64]) -> (Vec<usize>, Vec<(u32, [f32; 3])>) {
    let n_c = rows.len();
    let mut start = vec![0usize; n_c + 1];
    for row in rows {
        for &(i, _) in row {
            start[i as usize + 1] += 1;
        }
    }
    for c in 0..n_c {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut entries = vec![(0u32, [0f32; 3]); start[n_c]];
    for (j, row) in rows.iter().enumerate() {
        for &(i, w) in row {
            let r = (open_area[j] / open_area[i as usize]) as f32;
            entries[fill[i as usize]] = (j as u32, w.map(|x| x * r));
            fill[i as usize] += 1;
        }
    }
    (start, entries)
}

/// The converged cluster light: irradiance per cluster (W m^-2), all of
/// it and the part that did not come straight from emitters the shadow
/// rays sample.
pub(super) struct ClusterLight {
    pub total: Vec<Rgb>,
    pub indirect: Vec<Rgb>,
    pub report: SolveReport,
}

/// The cluster system in shooting terms.
struct Shooter<'a> {
    columns: &'a Columns,
    open_area: &'a [f64],
    kd: Vec<[f64; 3]>,
    td: Vec<[f64; 3]>,
    /// Share of what arrives at a window cluster that it passes on.
    forward: Vec<[f64; 3]>,
    /// Where each cluster's transmitted light leaves: (twin cluster, share).
    twin_share: Vec<Vec<(u32, f64)>>,
    unshot: Vec<[f64; 3]>,
    total: Vec<[f64; 3]>,
    direct: Vec<[f64; 3]>,
    absorbed: f64,
    escaped: f64,
    shots: u64,
}

impl Shooter<'_> {
    /// Shoots cluster `c`'s unshot power. `direct` records it as direct
    /// light; `bounce` passes what it lights on (off in direct-only mode).
    fn shoot(&mut self, c: usize, direct: bool, bounce: bool) {
        let power = std::mem::take(&mut self.unshot[c]);
        self.shots += 1;
        let mut consumed = 0.0;
        for &(to, w) in self.columns.of(c) {
            let j = to as usize;
            let (rho, td, fwd) = (self.kd[j], self.td[j], self.forward[j]);
            for b in 0..3 {
                let p = power[b] * w[b] as f64;
                self.total[j][b] += p / self.open_area[j];
                if direct {
                    self.direct[j][b] += p / self.open_area[j];
                }
                consumed += p * (1.0 - fwd[b]);
                if bounce {
                    self.absorbed += p * (1.0 - rho[b] - td[b] - fwd[b]);
                    self.unshot[j][b] += p * rho[b];
                    for &(tc, s) in &self.twin_share[j] {
                        self.unshot[tc as usize][b] += p * td[b] * s;
                    }
                } else {
                    self.absorbed += p * (1.0 - fwd[b]);
                }
            }
        }
        self.escaped += power.iter().sum::<f64>() - consumed;
    }
}

/// A cluster's diffuse reflectance: its (one) material's, or on a textured
/// surface the area-weighted mean of its elements' mean reflectances (what
/// it reflects of an irradiance spread evenly over it).
fn cluster_reflectance(
    mesh: &crate::mesh::Mesh,
    clusters: &Clusters,
    materials: &Materials,
    c: usize,
) -> [f64; 3] {
    let members = clusters.members(c);
    if !members
        .iter()
        .any(|&e| mesh.element_uvs(e as usize).is_some())
    {
        return rgb64(materials.kd[members[0] as usize]);
    }
    let mut sum = [0f64; 3];
    let mut area = 0.0;
    for &e in members {
        let a = mesh.elements()[e as usize].area;
        let kd = rgb64(materials.kd[e as usize]);
        for b in 0..3 {
            sum[b] += kd[b] * a;
        }
        area += a;
    }
    sum.map(|v| if area > 0.0 { v / area } else { 0.0 })
}

impl Shooter<'_> {
    /// Cluster `c` receives the irradiance `h` straight from the sky, the
    /// suns or the point lights (its first bounce); `direct` records it as
    /// direct light (the vertices' shadow rays count the suns and points
    /// again, their gather the sky); `bounce` as in [`Shooter::shoot`].
    /// Returns the power delivered, less what a window passes on (counted
    /// where it lands).
    fn receive(&mut self, c: usize, h: Rgb, direct: bool, bounce: bool) -> f64 {
        let (rho, td, fwd) = (self.kd[c], self.td[c], self.forward[c]);
        let h = rgb64(h);
        let mut input = 0.0;
        for b in 0..3 {
            let p = h[b] * self.open_area[c];
            self.total[c][b] += h[b];
            if direct {
                self.direct[c][b] += h[b];
            }
            input += p * (1.0 - fwd[b]);
            if bounce {
                self.absorbed += p * (1.0 - rho[b] - td[b] - fwd[b]);
                self.unshot[c][b] += p * rho[b];
                for i in 0..self.twin_share[c].len() {
                    let (tc, s) = self.twin_share[c][i];
                    self.unshot[tc as usize][b] += p * td[b] * s;
                }
            } else {
                self.absorbed += p * (1.0 - fwd[b]);
            }
        }
        input
    }

    /// Every cluster's first bounce of the sky (`sky`, from its transport
    /// rays that escape) and of the light sources (`sources`, shadow
    /// rays), into the report's input powers.
    fn receive_daylight(
        &mut self,
        sky: &[Rgb],
        sources: &[Rgb],
        bounce: bool,
        report: &mut SolveReport,
    ) {
        for (c, &h) in sky.iter().enumerate() {
            report.sky_power += self.receive(c, h, false, bounce);
        }
        for (c, &h) in sources.iter().enumerate() {
            report.source_power += self.receive(c, h, true, bounce);
        }
    }
}

fn rgb64(c: Rgb) -> [f64; 3] {
    [c.r() as f64, c.g() as f64, c.b() as f64]
}

/// The cluster system the solve runs on: the transport between the
/// clusters, their unburied areas, which elements are buried, the tracer
/// (the mesh, its windows) and the elements' materials.
pub(super) struct ClusterSystem<'a> {
    pub columns: &'a Columns,
    pub clusters: &'a Clusters,
    pub open_area: &'a [f64],
    pub buried: &'a [bool],
    pub tracer: &'a Tracer<'a>,
    pub materials: &'a Materials,
}

/// Progressive refinement on the clusters: the sampled emitters' own light
/// first (the direct light), then sweeps over every cluster with unshot
/// power until the residual falls below the threshold, the shot cap or
/// `deadline`; the ambient term fills in what is left if asked. `sky` is
/// each cluster's irradiance straight from the sky (`Columns::sky`, or
/// one patch's `Columns::sky_bins`), `sources` from the light sources.
pub(super) fn solve(
    system: &ClusterSystem,
    sky: &[Rgb],
    sources: &[Rgb],
    settings: &SolverSettings,
    direct_only: bool,
    deadline: Option<Instant>,
    progress: &dyn Progress,
) -> ClusterLight {
    let (mut sh, lights, emitted) = system.shooter();
    let mut report = SolveReport {
        emitted_power: emitted,
        ..Default::default()
    };
    system.check_delivery(&mut report);
    let input = sh.first_bounce(sky, sources, &lights, direct_only, &mut report);
    sh.sweeps(settings, input, deadline, progress, &mut report);
    sh.into_light(settings, report)
}

impl<'a> ClusterSystem<'a> {
    /// The element that stands for cluster `c`'s material (its first).
    fn first(&self, c: usize) -> usize {
        self.clusters.members(c)[0] as usize
    }

    /// Where each cluster's transmitted light leaves: (twin cluster, share
    /// of its unburied area), empty where its material transmits nothing.
    fn twin_shares(&self) -> Vec<Vec<(u32, f64)>> {
        let (clusters, mesh) = (self.clusters, self.tracer.mesh);
        (0..clusters.len())
            .map(|c| {
                let mut v: Vec<(u32, f64)> = Vec::new();
                if self.materials.td[self.first(c)].max_component() <= 0.0 {
                    return v;
                }
                for &e in clusters.members(c) {
                    if self.buried[e as usize] {
                        continue;
                    }
                    let el = &mesh.elements()[e as usize];
                    let (tc, share) = (clusters.of(el.twin as usize), el.area / self.open_area[c]);
                    match v.iter_mut().find(|x| x.0 == tc) {
                        Some(x) => x.1 += share,
                        None => v.push((tc, share)),
                    }
                }
                v
            })
            .collect()
    }

    /// The emitters' power per cluster (the first unshot power), which
    /// clusters hold emitters that shadow rays sample, and the total
    /// emitted power: what the solve starts from.
    fn emission(&self) -> (Vec<[f64; 3]>, Vec<bool>, f64) {
        let (materials, mesh) = (self.materials, self.tracer.mesh);
        let n_c = self.clusters.len();
        let mut unshot = vec![[0f64; 3]; n_c];
        let mut lights = vec![false; n_c];
        let mut emitted = 0.0;
        for c in 0..n_c {
            for &e in self.clusters.members(c) {
                let e = e as usize;
                if self.buried[e] {
                    continue;
                }
                let em = rgb64(materials.emission[e]);
                for b in 0..3 {
                    unshot[c][b] += em[b] * mesh.elements()[e].area;
                    emitted += em[b] * mesh.elements()[e].area;
                }
                lights[c] |= materials.light[e];
            }
        }
        (unshot, lights, emitted)
    }

    /// The system in shooting terms, with [`ClusterSystem::emission`]'s
    /// light clusters and emitted power for the report.
    fn shooter(&self) -> (Shooter<'a>, Vec<bool>, f64) {
        let (mesh, materials, tracer) = (self.tracer.mesh, self.materials, self.tracer);
        let n_c = self.clusters.len();
        let twin_share = self.twin_shares();
        let (unshot, lights, emitted) = self.emission();
        let sh = Shooter {
            columns: self.columns,
            open_area: self.open_area,
            kd: (0..n_c)
                .map(|c| cluster_reflectance(mesh, self.clusters, materials, c))
                .collect(),
            td: (0..n_c)
                .map(|c| rgb64(materials.td[self.first(c)]))
                .collect(),
            forward: (0..n_c)
                .map(|c| rgb64(tracer.forward(self.first(c))))
                .collect(),
            twin_share,
            unshot,
            total: vec![[0f64; 3]; n_c],
            direct: vec![[0f64; 3]; n_c],
            absorbed: 0.0,
            escaped: 0.0,
            shots: 0,
        };
        (sh, lights, emitted)
    }

    /// Into the report, how far the transport's columns deliver more than
    /// they were shot (a sign of too few rays or broken geometry).
    fn check_delivery(&self, report: &mut SolveReport) {
        for c in 0..self.clusters.len() {
            let delivered = self
                .columns
                .of(c)
                .iter()
                .map(|(_, w)| w.iter().sum::<f32>())
                .sum::<f32>()
                / 3.0;
            report.max_delivery_ratio = report.max_delivery_ratio.max(delivered as f64);
            report.patches_over_delivering += (delivered > 1.01) as usize;
        }
    }
}

impl Shooter<'_> {
    /// The first bounce: the sky and the light sources received, then the
    /// clusters of sampled emitters shot as direct light (in direct-only
    /// mode, the other emitters once, unbounced). Returns the input power
    /// that the residual is measured against.
    fn first_bounce(
        &mut self,
        sky: &[Rgb],
        sources: &[Rgb],
        lights: &[bool],
        direct_only: bool,
        report: &mut SolveReport,
    ) -> f64 {
        let n_c = self.unshot.len();
        self.receive_daylight(sky, sources, !direct_only, report);
        let input = report.input_power();
        for c in (0..n_c).filter(|&c| lights[c]) {
            self.shoot(c, true, !direct_only);
        }
        if direct_only {
            // Emitters the gather finds shoot once; nothing bounces.
            for c in 0..n_c {
                if self.unshot[c].iter().any(|&v| v > 0.0) {
                    self.shoot(c, false, false);
                }
            }
        }
        input
    }

    /// Sweeps of progressive refinement until the residual (against
    /// `input`) falls below the threshold, the shot cap or `deadline`;
    /// the residual, unshot power and convergence go to the report.
    fn sweeps(
        &mut self,
        settings: &SolverSettings,
        input: f64,
        deadline: Option<Instant>,
        progress: &dyn Progress,
        report: &mut SolveReport,
    ) {
        let n_c = self.unshot.len();
        progress.start("solve", 100);
        let mut last_pct = 0;
        let threshold = settings.threshold;
        loop {
            let total: f64 = self.unshot.iter().map(|u| u.iter().sum::<f64>()).sum();
            report.residual = if input > 0.0 { total / input } else { 0.0 };
            report.unshot_power = total;
            if input > 0.0 {
                let done = ((report.residual.max(threshold).ln() / threshold.ln()) * 100.0)
                    .clamp(0.0, 100.0) as u64;
                if done > last_pct {
                    progress.advance(done - last_pct);
                    last_pct = done;
                }
            }
            if total <= 0.0 || report.residual <= threshold {
                report.converged = true;
                break;
            }
            if self.shots >= settings.max_shots || deadline.is_some_and(|d| Instant::now() > d) {
                break;
            }
            // A sweep: every cluster with unshot power above a share of the
            // threshold, in order (deterministic).
            let floor = threshold * input / n_c as f64 * 0.1;
            for c in 0..n_c {
                if self.unshot[c].iter().sum::<f64>() > floor && self.shots < settings.max_shots {
                    self.shoot(c, false, true);
                }
            }
        }
        progress.finish();
    }

    /// The solution as cluster irradiances, with the ambient term (if
    /// asked and not converged) added, and the bookkeeping completed in
    /// the report.
    fn into_light(self, settings: &SolverSettings, mut report: SolveReport) -> ClusterLight {
        let (sh, open_area) = (&self, self.open_area);
        let n_c = sh.unshot.len();
        report.shots = sh.shots;
        report.absorbed_power = sh.absorbed;
        report.escaped_power = sh.escaped;
        // Ambient: what is still unshot, spread as Cohen et al. 1988 do.
        let mut ambient = [0f64; 3];
        if settings.ambient && !report.converged {
            let area: f64 = open_area.iter().sum();
            for b in 0..3 {
                let rho: f64 = (0..n_c).map(|c| sh.kd[c][b] * open_area[c]).sum::<f64>() / area;
                let u: f64 = sh.unshot.iter().map(|u| u[b]).sum::<f64>() / area;
                ambient[b] = u / (1.0 - rho).max(1e-3);
            }
            report.ambient = ambient;
        }
        let rgb = |v: [f64; 3], minus: [f64; 3]| {
            Rgb::new(
                (v[0] - minus[0] + ambient[0]) as f32,
                (v[1] - minus[1] + ambient[1]) as f32,
                (v[2] - minus[2] + ambient[2]) as f32,
            )
        };
        ClusterLight {
            total: (0..n_c).map(|c| rgb(sh.total[c], [0.0; 3])).collect(),
            indirect: (0..n_c).map(|c| rgb(sh.total[c], sh.direct[c])).collect(),
            report,
        }
    }
}

/// Points per cluster where the ray-cast preprocess shoots shadow rays to
/// the light sources, stratified over its unburied area.
pub const CLUSTER_SHADOW_POINTS: u32 = 64;

/// Each cluster's mean light-source irradiance over its unburied elements
/// ([`CLUSTER_SHADOW_POINTS`] points stratified by area): its first
/// bounce, which the cluster solve then carries on. Empty without
/// sources.
pub(super) fn cluster_sources(
    tracer: &Tracer,
    clusters: &Clusters,
    buried: &[bool],
    seed: u64,
) -> Vec<Rgb> {
    let mesh = tracer.mesh;
    let lights = mesh.lights();
    if lights.sources().is_empty() {
        return Vec::new();
    }
    let k = CLUSTER_SHADOW_POINTS;
    (0..clusters.len())
        .into_par_iter()
        .map(|c| {
            let picks = clusters.area_sampler(c, mesh, buried);
            if picks.total() <= 0.0 {
                return Rgb::BLACK;
            }
            let mut rng = stream(seed, 0x5c1, c as u64);
            let mut h = Rgb::BLACK;
            for i in 0..k {
                let e = picks.pick(i, k, rng.uniform());
                let p = tracer.sample_element(e, rng.uniform(), rng.uniform());
                let n = mesh.surface_of(e).normal;
                h += at_point(tracer, lights, p, n, &mut rng);
            }
            h * (1.0 / k as f32)
        })
        .collect()
}
