//! Receivers that follow the light (issue 19): after the direct-light
//! stage, the elements across which the direct light changes are split, so
//! that sun-patch and shadow edges fall on receivers instead of being
//! smeared between input vertices metres apart.
//!
//! Each pass probes every candidate element (all at first, then the
//! children of the pass before) with the vertices' own estimator
//! ([`DirectLight`]) at its edge midpoints and its centre, each probe
//! stood [`RECEIVER_INSET`] of the way towards the centre, and compares
//! each with what the display interpolates there from the corners (the
//! mean of the edge's ends, of all corners at the centre). Where one
//! differs by more than `refine_threshold` of the larger (or of 5 % of the
//! mean direct light, in the dark), the element is split in four
//! ([`Mesh::refine_traced`]: 2:1 balanced, T-vertices at edge midpoints),
//! so a shadow edge crossing an element between its corners is found too,
//! and a linear gradient (which Gouraud shading reproduces) is left alone.
//! The new receivers get their direct light by shadow rays; so do old
//! vertices whose receiver moved (it stands inset towards its elements,
//! which shrank). Passes stop at `refine_passes`, when nothing differs, or
//! at the budget `refine_max_elements` (the most elements refinement may
//! add: the worst elements are split first, and a pass that would pass the
//! budget with its balance splits fewer).
//!
//! Indirect light is smooth: the gather stays at the input vertices and is
//! carried to the new ones by midpoint averaging ([`Refined::carry`]), which
//! is linear interpolation over the input elements. T-vertices are pinned
//! to their coarse edge (direct and indirect alike), so the display has no
//! seams, as the hemi-cube preprocess's adaptive passes (Cohen et al. 1986;
//! Baum et al. 1991 for the balance).
//!
//! Invariants (`tests/raycast_refine.rs`): the refined mesh is 2:1
//! balanced with every T-vertex pinned; a sun shadow edge lands where the
//! geometry puts it; the furnace and the energy bookkeeping hold; the
//! budget caps the added elements.

use std::time::Instant;

use rayon::prelude::*;

use super::receivers::{lift, DirectLight, Receivers, RECEIVER_INSET};
use super::Materials;
use crate::base::color::Rgb;
use crate::base::math::Vec3;
use crate::base::progress::Progress;
use crate::mesh::Mesh;
use crate::radiosity::direct_split::emitting_patches;
use crate::radiosity::report::RefineReport;
use crate::radiosity::tracer::Tracer;
use crate::radiosity::vertex::pin_hanging;
use crate::scene::settings::{Settings, DEFAULT_ELEMENT_DIVISOR};

/// The dark floor of the criterion: differences are taken relative to at
/// least this share of the mean direct light at the vertices.
const DARK_FLOOR: f32 = 0.05;

/// The refined mesh and what its receivers hold.
pub(super) struct Refined {
    pub mesh: Mesh,
    /// Direct irradiance at every vertex of `mesh`, T-vertices pinned.
    pub direct: Vec<Rgb>,
    /// The vertices of the input mesh (the first ones of `mesh`).
    n_coarse: usize,
    /// For each later vertex, the two older ones it lies midway between.
    parents: Vec<[u32; 2]>,
}

impl Refined {
    /// The gather's (irradiance, buried) at the input vertices carried to
    /// every vertex of the refined mesh: a new vertex takes the mean of its
    /// parents that are not buried, and is buried if both are; T-vertices
    /// are then pinned (they already hold the mean of their edge's ends
    /// unless one end was buried).
    pub fn carry(&self, gathered: &[(Rgb, bool)]) -> Vec<(Rgb, bool)> {
        debug_assert_eq!(gathered.len(), self.n_coarse);
        let mut out = gathered.to_vec();
        for &[a, b] in &self.parents {
            let (ga, gb) = (out[a as usize], out[b as usize]);
            out.push(match (ga.1, gb.1) {
                (false, false) => ((ga.0 + gb.0) * 0.5, false),
                (false, true) => ga,
                (true, false) => gb,
                (true, true) => (Rgb::BLACK, true),
            });
        }
        let mut h: Vec<Option<[f64; 3]>> = out.iter().map(|g| (!g.1).then(|| wide(g.0))).collect();
        pin_hanging(&self.mesh, &mut h);
        for (o, h) in out.iter_mut().zip(&h) {
            if let Some(h) = h {
                o.0 = narrow(*h);
            }
        }
        out
    }
}

fn wide(c: Rgb) -> [f64; 3] {
    [c.r() as f64, c.g() as f64, c.b() as f64]
}

fn narrow(c: [f64; 3]) -> Rgb {
    Rgb::new(c[0] as f32, c[1] as f32, c[2] as f32)
}

/// Refines the tracer's mesh where the direct light `direct` (at its
/// receivers) changes across elements; `None` when nothing needed it (or
/// refinement is off, or no light reaches receivers directly).
#[allow(clippy::too_many_arguments)]
pub(super) fn refine(
    tracer: &Tracer,
    materials: &Materials,
    light_samples: u32,
    direct: &[Rgb],
    settings: &Settings,
    seed: u64,
    progress: &dyn Progress,
    report: &mut RefineReport,
) -> Option<Refined> {
    let t = Instant::now();
    let coarse = tracer.mesh;
    let (settings, min_size) = (&settings.raycast, min_size(coarse, settings));
    report.max_elements = settings.refine_max_elements as usize;
    let light = DirectLight::new(tracer, materials, light_samples, seed);
    // Only lights that cast edges need receivers that follow them: light
    // sources (suns, points) and emitting surfaces small against the
    // receivers' spacing (`PIXEL_EMITTER_SPACINGS`). A light wider than
    // that casts penumbrae the vertices already resolve (Sibenik's nave
    // quad, 43 spacings wide: refining for it doubled the solve and
    // changed little).
    let sharp = !coarse.lights().sources().is_empty()
        || !emitting_patches(coarse, |e| materials.light[e]).is_empty();
    if settings.refine_passes == 0 || !light.any() || !sharp {
        return None;
    }
    let mean = direct.iter().map(|d| d.sum() as f64).sum::<f64>() / direct.len().max(1) as f64;
    let criterion = Criterion {
        threshold: settings.refine_threshold,
        floor: DARK_FLOOR * mean as f32,
        min_size,
    };
    let budget = coarse.elements().len() + settings.refine_max_elements as usize;
    let mut mesh: Option<Mesh> = None;
    let mut direct = direct.to_vec();
    let mut candidate = vec![true; coarse.elements().len()];
    let mut parents: Vec<[u32; 2]> = Vec::new();
    let mut receivers = Receivers::on(coarse, tracer.eps);
    let rays = light.rays_per_point();
    for pass in 0..settings.refine_passes {
        let cur = mesh.as_ref().unwrap_or(coarse);
        progress.start("refine receivers", cur.elements().len() as u64);
        let errors = probe(
            cur, &light, &direct, &candidate, &criterion, pass, tracer.eps,
        );
        progress.finish();
        let probes: u64 = (errors.iter().enumerate())
            .filter(|(_, x)| x.is_some())
            .map(|(e, _)| cur.elements()[e].n_vertices() as u64 + 1)
            .sum();
        report.shadow_rays += probes * rays;
        let mut marked: Vec<(f32, usize)> = (errors.iter().enumerate())
            .filter_map(|(e, &x)| x.filter(|&x| x > 1.0).map(|x| (x, e)))
            .collect();
        if marked.is_empty() {
            break;
        }
        marked.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        // Four children for one, before the balance's splits.
        let left = budget.saturating_sub(cur.elements().len()) / 3;
        if marked.len() > left {
            marked.truncate(left);
            report.budget_reached = true;
        }
        let Some((fine, origin, new)) = split_within(cur, &marked, budget) else {
            report.budget_reached = true;
            break;
        };
        let next = Receivers::on(&fine, tracer.eps);
        let (lit, n_lit) = relight(&fine, &light, &receivers, &next, &direct);
        direct = lit;
        report.shadow_rays += n_lit * rays;
        candidate = origin.iter().map(|o| o.is_none()).collect();
        parents.extend(new);
        receivers = next;
        mesh = Some(fine);
        report.passes += 1;
        if report.budget_reached {
            break;
        }
    }
    let mesh = mesh?;
    let mut pinned: Vec<Option<[f64; 3]>> = direct.iter().map(|&d| Some(wide(d))).collect();
    pin_hanging(&mesh, &mut pinned);
    let direct = pinned
        .into_iter()
        .map(|d| narrow(d.unwrap_or_default()))
        .collect();
    report.added_elements = mesh.elements().len() - coarse.elements().len();
    report.added_vertices = mesh.n_vertices() - coarse.n_vertices();
    report.seconds = t.elapsed().as_secs_f64();
    Some(Refined {
        mesh,
        direct,
        n_coarse: coarse.n_vertices(),
        parents,
    })
}

/// Elements are not split below this edge length: the mesh's
/// `adaptive_min_size`, by default the element size / 16 (four levels;
/// the hemi-cube's passes stop at / 8, but a ray-cast receiver costs a few
/// shadow rays, not a hemi-cube: on the daylight room the fourth level
/// takes the clamped error from 0.085 to 0.075). Elements already finer (a
/// chair's thousands of small triangles) are not even probed: they cost
/// no more than their vertices.
fn min_size(mesh: &Mesh, settings: &Settings) -> f32 {
    settings.mesh.adaptive_min_size.unwrap_or_else(|| {
        let size = settings.mesh.max_element_size;
        size.unwrap_or(mesh.diagonal() / DEFAULT_ELEMENT_DIVISOR) / 16.0
    })
}

/// When a probe's difference from the interpolated value splits.
struct Criterion {
    threshold: f32,
    floor: f32,
    /// Elements whose longest edge's half is below this are left alone.
    min_size: f32,
}

impl Criterion {
    /// The difference of `probe` from `interpolated` in units of the
    /// threshold: above 1 splits.
    fn error(&self, probe: f32, interpolated: f32) -> f32 {
        let scale = probe.max(interpolated).max(self.floor);
        if scale <= 0.0 {
            return 0.0;
        }
        (probe - interpolated).abs() / (self.threshold * scale)
    }
}

/// Per element of `mesh`, the largest probe error ([`Criterion::error`])
/// of the candidates; `None` for the others, emitters and elements too
/// small to split (not probed).
fn probe(
    mesh: &Mesh,
    light: &DirectLight,
    direct: &[Rgb],
    candidate: &[bool],
    criterion: &Criterion,
    pass: u32,
    eps: f32,
) -> Vec<Option<f32>> {
    (0..mesh.elements().len())
        .into_par_iter()
        .with_min_len(64)
        .map(|e| {
            if !candidate[e] || mesh.material_of(e).is_emitter() {
                return None;
            }
            let el = &mesh.elements()[e];
            let ids = el.vertex_ids();
            let n = ids.len();
            let pos = |v: u32| mesh.positions()[v as usize];
            let longest = (0..n)
                .map(|k| (pos(ids[k]) - pos(ids[(k + 1) % n])).length())
                .fold(0.0, f32::max);
            if longest * 0.5 < criterion.min_size {
                return None;
            }
            let at = |p: Vec3, nv: Vec3, k: usize| {
                let o = p + (el.centre - p) * RECEIVER_INSET;
                let o = o + nv * lift(o, el.area.sqrt() as f32, eps);
                // Items past every vertex: the probes' own streams.
                let key = (1 << 62) | (pass as u64) << 56 | (e as u64) << 3 | k as u64;
                light.at(o, nv, key).sum()
            };
            let nrm = |v: u32| mesh.normals()[v as usize];
            let d = |v: u32| direct[v as usize].sum();
            let mut worst: f32 = 0.0;
            for k in 0..n {
                let (a, b) = (ids[k], ids[(k + 1) % n]);
                let nv = (nrm(a) + nrm(b)).normalize_or(nrm(a));
                let p = (pos(a) + pos(b)) * 0.5;
                worst = worst.max(criterion.error(at(p, nv, k), 0.5 * (d(a) + d(b))));
            }
            let nv = ids.iter().map(|&v| nrm(v)).sum::<Vec3>();
            let nv = nv.normalize_or(nrm(ids[0]));
            let mean = ids.iter().map(|&v| d(v)).sum::<f32>() / n as f32;
            Some(worst.max(criterion.error(at(el.centre, nv, n), mean)))
        })
        .collect()
}

/// `mesh` refined at the `marked` elements (worst first), balance
/// included, within `budget` elements: the marks are halved, worst kept,
/// until it fits; `None` if not even one fits.
#[allow(clippy::type_complexity)]
fn split_within(
    mesh: &Mesh,
    marked: &[(f32, usize)],
    budget: usize,
) -> Option<(Mesh, Vec<Option<u32>>, Vec<[u32; 2]>)> {
    let mut take = marked.len();
    while take > 0 {
        let mut split = vec![false; mesh.elements().len()];
        for &(_, e) in &marked[..take] {
            split[e] = true;
        }
        let refined = mesh.refine_traced(&split);
        if refined.0.elements().len() <= budget {
            return Some(refined);
        }
        take /= 2;
    }
    None
}

/// The direct light at the receivers `next` of the refined `fine`: kept
/// from `direct` (at the receivers `before` of the mesh before) where a
/// receiver stayed, by shadow rays where it is new or moved; and how many
/// receivers that lit.
fn relight(
    fine: &Mesh,
    light: &DirectLight,
    before: &Receivers,
    next: &Receivers,
    direct: &[Rgb],
) -> (Vec<Rgb>, u64) {
    let lit: Vec<(Rgb, bool)> = (0..next.len())
        .into_par_iter()
        .with_min_len(256)
        .map(|v| {
            let Some(o) = next.origin(v) else {
                return (Rgb::BLACK, false);
            };
            if v < before.len() && before.origin(v) == Some(o) {
                return (direct[v], false);
            }
            (light.at(o, fine.normals()[v], v as u64), true)
        })
        .collect();
    let n = lit.iter().filter(|l| l.1).count() as u64;
    (lit.into_iter().map(|l| l.0).collect(), n)
}
