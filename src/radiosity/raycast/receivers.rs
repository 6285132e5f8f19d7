//! The receivers' level of the ray-cast preprocess: every mesh vertex,
//! lit by shadow rays to the emitters and by a final gather of the cluster
//! solution (Lischinski, Tampieri & Greenberg 1992).
//!
//! A receiver stands [`RECEIVER_INSET`] of the way from its vertex to the
//! mean centre of its elements, just off the surface: where a vertex lies on
//! a concave edge (every corner of a moulding's triangles) the value at the
//! very edge is the darkest of its triangles, and interpolating it darkened
//! a whole model (Sibenik: 4 % in the mean, 18.1 -> 10.2 % error).

use rayon::prelude::*;

use super::cluster::Clusters;
use super::Materials;
use crate::base::color::Rgb;
use crate::base::math::{Frame, Vec3};
use crate::base::progress::Progress;
use crate::mesh::Mesh;
use crate::radiosity::direct_light::at_receiver;
use crate::radiosity::tracer::{cosine_direction, near_distance, stream, Landing, Tracer};
use crate::radiosity::vertex::fill_from_neighbours;

/// Receivers stand this share of the way from their vertex to the mean
/// centre of its elements.
pub const RECEIVER_INSET: f32 = 1.0 / 3.0;

/// Vertices per unit of parallel work and of progress.
const CHUNK: usize = 256;

/// How far a receiver at `p`, among elements of about `size` across,
/// stands off its surface: a thousandth of the elements, at most the
/// tracer's `eps` and at least a few float steps of `p`'s coordinates. Not
/// `eps` itself: beside a far-away part (a 4 km ground outside a 5 m room:
/// eps 5.6 cm) that lifted the floor's receivers over the window sill's
/// shadow and moved every shadow edge by centimetres.
pub(super) fn lift(p: Vec3, size: f32, eps: f32) -> f32 {
    (1e-3 * size).min(eps).max(p.abs().max_element() * 4e-6)
}

/// Where each vertex receives.
pub(super) struct Receivers {
    /// One element of each vertex (its material and side: vertices are
    /// welded by both), `u32::MAX` for a vertex no element uses.
    element: Vec<u32>,
    origin: Vec<Vec3>,
    /// Backs nearer than this are beside the vertex ([`near_distance`]).
    near: Vec<f32>,
}

impl Receivers {
    pub fn new(tracer: &Tracer) -> Receivers {
        Receivers::on(tracer.mesh, tracer.eps)
    }

    /// The receivers of `mesh` (a refinement of the tracer's, or the
    /// tracer's own), standing `eps` off the surface.
    pub fn on(mesh: &Mesh, eps: f32) -> Receivers {
        let n_v = mesh.n_vertices();
        let mut element = vec![u32::MAX; n_v];
        let mut towards = vec![Vec3::ZERO; n_v];
        let mut area = vec![(0f64, 0u32); n_v];
        for (e, el) in mesh.elements().iter().enumerate() {
            for &v in el.vertex_ids() {
                let v = v as usize;
                if element[v] == u32::MAX {
                    element[v] = e as u32;
                }
                towards[v] += el.centre - mesh.positions()[v];
                area[v].0 += el.area;
                area[v].1 += 1;
            }
        }
        let mut lifts = vec![0f32; n_v];
        let mut origin: Vec<Vec3> = (0..n_v)
            .map(|v| {
                let (n, p) = (mesh.normals()[v], mesh.positions()[v]);
                let mean = towards[v] / area[v].1.max(1) as f32;
                let inward = mean - n * mean.dot(n);
                let size = (area[v].0 / area[v].1.max(1) as f64).sqrt() as f32;
                lifts[v] = lift(p, size, eps);
                p + n * lifts[v]
                    + inward.normalize_or_zero() * (2.0 * lifts[v])
                    + inward * RECEIVER_INSET
            })
            .collect();
        // The inset runs in the plane normal to the vertex's (smooth)
        // normal, which on a curved surface faceted into flat elements
        // leaves its elements' planes: where their centres lie off to one
        // side (beside finer neighbours, after refinement), a receiver
        // inside a sphere stood behind its own facet, in its shadow (the
        // integrating sphere's refined vertices got no direct light at all).
        // Raise it along the normal until it stands `lift` in front of the
        // plane of every element of the vertex.
        let mut raise = vec![0f32; n_v];
        for (e, el) in mesh.elements().iter().enumerate() {
            let ne = mesh.patch_of(e).normal;
            for &v in el.vertex_ids() {
                let v = v as usize;
                let n = mesh.normals()[v];
                let along = n.dot(ne);
                if along < 0.1 {
                    continue;
                }
                let height = ne.dot(origin[v] - mesh.positions()[v]);
                // (Flat neighbourhoods stand exactly `lift` off: left bitwise as they were.)
                if height < 0.999 * lifts[v] {
                    raise[v] = raise[v].max((lifts[v] - height) / along);
                }
            }
        }
        for v in 0..n_v {
            origin[v] += mesh.normals()[v] * raise[v];
        }
        let near = area
            .iter()
            .map(|&(a, k)| near_distance(a / k.max(1) as f64))
            .collect();
        Receivers {
            element,
            origin,
            near,
        }
    }

    pub fn len(&self) -> usize {
        self.element.len()
    }

    /// The element that stands for vertex `v` (its material and side);
    /// `None` for a vertex no element uses.
    pub fn element(&self, v: usize) -> Option<usize> {
        (self.element[v] != u32::MAX).then(|| self.element[v] as usize)
    }

    /// Where vertex `v` receives; `None` for a vertex no element uses.
    pub fn origin(&self, v: usize) -> Option<Vec3> {
        (self.element[v] != u32::MAX).then(|| self.origin[v])
    }
}

/// The direct light's estimator at any point: `samples` shadow rays
/// stratified over the power of the emitters `materials.light` marks, plus
/// the light sources ([`at_receiver`]). One estimator for the vertices and
/// for refinement's probes, so the two agree where they meet.
pub(super) struct DirectLight<'a> {
    tracer: &'a Tracer<'a>,
    materials: &'a Materials,
    /// The sampled emitters and the running sum of their power.
    lights: Vec<usize>,
    cdf: Vec<f64>,
    total: f64,
    samples: u32,
    seed: u64,
}

impl<'a> DirectLight<'a> {
    pub fn new(
        tracer: &'a Tracer<'a>,
        materials: &'a Materials,
        samples: u32,
        seed: u64,
    ) -> DirectLight<'a> {
        let mesh = tracer.mesh;
        let lights: Vec<usize> = (0..mesh.elements().len())
            .filter(|&e| materials.light[e])
            .collect();
        let mut cdf = Vec::with_capacity(lights.len());
        let mut total = 0.0;
        for &e in &lights {
            total += materials.emission[e].sum() as f64 * mesh.elements()[e].area;
            cdf.push(total);
        }
        DirectLight {
            tracer,
            materials,
            lights,
            cdf,
            total,
            samples,
            seed,
        }
    }

    /// Whether any light reaches receivers directly (else every estimate
    /// is black).
    pub fn any(&self) -> bool {
        !self.tracer.mesh.lights().sources().is_empty()
            || (self.samples > 0 && !self.lights.is_empty())
    }

    /// Shadow rays per estimate.
    pub fn rays_per_point(&self) -> u64 {
        let sources: u64 = (self.tracer.mesh.lights().sources().iter())
            .map(|l| crate::radiosity::direct_light::rays_per_receiver(l.as_ref()) as u64)
            .sum();
        sources
            + if self.lights.is_empty() {
                0
            } else {
                self.samples as u64
            }
    }

    /// Irradiance at `o` (already off the surface) facing unit `nv`, its
    /// random streams those of item `key`.
    pub fn at(&self, o: Vec3, nv: Vec3, key: u64) -> Rgb {
        let (tracer, materials, seed) = (self.tracer, self.materials, self.seed);
        let (lights, samples, total) = (&self.lights, self.samples, self.total);
        let mesh = tracer.mesh;
        let daylight = sources(tracer, o, nv, seed, key);
        if samples == 0 || lights.is_empty() {
            return daylight;
        }
        let mut h = Rgb::BLACK;
        let mut rng = stream(seed, 0xd1, key);
        for k in 0..samples {
            let x = (k as f64 + rng.uniform() as f64) / samples as f64 * total;
            let l = lights[self.cdf.partition_point(|&c| c < x).min(lights.len() - 1)];
            let w = tracer.sample_element(l, rng.uniform(), rng.uniform()) - o;
            let d2 = w.length_squared();
            if d2 <= 0.0 {
                continue;
            }
            let d = d2.sqrt();
            let cos_l = -mesh.surface_of(l).normal.dot(w) / d;
            let cos_v = nv.dot(w) / d;
            if cos_l <= 0.0 || cos_v <= 0.0 || tracer.bvh.occluded(o, w, 0.0, 1.0 - 1e-4) {
                continue;
            }
            // E cos cos / (pi d^2) over the density of picking the point.
            let e = materials.emission[l];
            h += e * (cos_v * cos_l * total as f32 / (std::f32::consts::PI * d2 * e.sum()));
        }
        h * (1.0 / samples as f32) + daylight
    }
}

/// Irradiance at every receiver of `mesh` by `light` ([`DirectLight`]),
/// each vertex's streams its own.
pub(super) fn direct_light(
    light: &DirectLight,
    mesh: &Mesh,
    receivers: &Receivers,
    progress: &dyn Progress,
) -> Vec<Rgb> {
    let n_v = receivers.len();
    progress.start("direct light", n_v as u64);
    let out = (0..n_v)
        .into_par_iter()
        .with_min_len(CHUNK)
        .map(|v| {
            if v % CHUNK == 0 {
                progress.advance(CHUNK.min(n_v - v) as u64);
            }
            match receivers.origin(v) {
                None => Rgb::BLACK,
                Some(o) => light.at(o, mesh.normals()[v], v as u64),
            }
        })
        .collect();
    progress.finish();
    out
}

/// The light sources' part of [`direct_light`] at every receiver, the
/// same shadow rays (each vertex's streams its own).
pub(super) fn source_light(tracer: &Tracer, receivers: &Receivers, seed: u64) -> Vec<Rgb> {
    let mesh = tracer.mesh;
    (0..receivers.len())
        .into_par_iter()
        .with_min_len(CHUNK)
        .map(|v| match receivers.origin(v) {
            None => Rgb::BLACK,
            Some(o) => sources(tracer, o, mesh.normals()[v], seed, v as u64),
        })
        .collect()
}

/// The light sources' irradiance at the receiver `o` of vertex `v`
/// (normal `n`) by shadow rays ([`at_receiver`]).
fn sources(tracer: &Tracer, o: Vec3, n: Vec3, seed: u64, v: u64) -> Rgb {
    let lights = tracer.mesh.lights();
    if lights.sources().is_empty() {
        return Rgb::BLACK;
    }
    let mut rng = stream(seed, 0xd5, v);
    // The receiver already stands off the surface.
    at_receiver(tracer, lights, o - n * tracer.eps, n, &mut rng)
}

/// What the gather needs of the solution: direct irradiance at every
/// vertex and the cluster solution's irradiance.
pub(super) struct Field<'a> {
    pub direct: &'a [Rgb],
    pub clusters: &'a Clusters,
    pub cluster_total: &'a [Rgb],
    pub cluster_indirect: &'a [Rgb],
    /// Only light straight from emitters (Figure 10a).
    pub direct_only: bool,
}

impl Field<'_> {
    /// The radiosity a gather ray brings back from where it lands: emission
    /// the shadow rays did not count, plus kd times the direct light
    /// interpolated there and the cluster's indirect light, plus td times
    /// the light on the other face.
    pub fn at(&self, tracer: &Tracer, materials: &Materials, l: &Landing) -> Rgb {
        let e = l.element as usize;
        let mut b = Rgb::BLACK;
        if !materials.light[e] || l.through_window {
            b += materials.emission[e];
        }
        if !self.direct_only {
            let mut hd = Rgb::BLACK;
            for k in 0..3 {
                hd += self.direct[l.vertices[k] as usize] * l.weights[k];
            }
            b += materials.kd[e] * (hd + self.cluster_indirect[self.clusters.of(e) as usize]);
            if materials.td[e].max_component() > 0.0 {
                let twin = tracer.mesh.elements()[e].twin as usize;
                b += materials.td[e] * self.cluster_total[self.clusters.of(twin) as usize];
            }
        }
        b * l.throughput
    }
}

/// Irradiance at the receivers of `range` by `rays` cosine rays
/// (stratified), and whether each is buried (more than half its rays meet
/// backs, or all of them meet backs beside it). With no rays, each receiver
/// takes its cluster's indirect light (a preview). A receiver's rays are
/// seeded by its index alone, so the gather of any split of the receivers
/// is bitwise the whole one.
#[allow(clippy::too_many_arguments)]
pub(super) fn gather(
    tracer: &Tracer,
    receivers: &Receivers,
    materials: &Materials,
    field: &Field,
    rays: u32,
    seed: u64,
    range: std::ops::Range<usize>,
    progress: &dyn Progress,
) -> Vec<(Rgb, bool)> {
    let mesh = tracer.mesh;
    let n_v = range.end;
    progress.start("gather", range.len() as u64);
    let out = range
        .into_par_iter()
        .with_min_len(CHUNK)
        .map(|v| {
            if v % CHUNK == 0 {
                progress.advance(CHUNK.min(n_v - v) as u64);
            }
            let e = receivers.element[v];
            if e == u32::MAX || field.direct_only && rays == 0 {
                return (Rgb::BLACK, false);
            }
            if rays == 0 {
                let c = field.clusters.of(e as usize) as usize;
                return (field.cluster_indirect[c], false);
            }
            let sky = mesh.lights().sky;
            let mut sum = Rgb::BLACK;
            let (valid, backs) = gather_at(tracer, receivers, v, rays, seed, |ray| match ray {
                Ray::Lands(l) => sum += field.at(tracer, materials, l),
                // An escaping ray sees the sky: B = pi L for the mean.
                Ray::Escapes(d, w) => {
                    if let Some(sky) = sky {
                        sum += sky.radiance(d) * w * std::f32::consts::PI;
                    }
                }
            });
            (
                sum * (1.0 / valid.max(1) as f32),
                backs * 2 > rays || valid == 0,
            )
        })
        .collect();
    progress.finish();
    out
}

/// Where a gather ray went: onto a front face, or out of the scene (its
/// last direction and throughput).
pub(super) enum Ray<'a> {
    Lands(&'a Landing),
    Escapes(Vec3, Rgb),
}

/// Receiver `v`'s `rays` gather rays (cosine-distributed about its
/// normal, stratified, seeded by `v` alone), each landing on a front face
/// and each escape given to `visit`. Returns how many rays count (those not starting under
/// a back beside the receiver) and how many first met a back.
pub(super) fn gather_at(
    tracer: &Tracer,
    receivers: &Receivers,
    v: usize,
    rays: u32,
    seed: u64,
    mut visit: impl FnMut(Ray),
) -> (u32, u32) {
    let frame = Frame::from_normal(tracer.mesh.normals()[v]);
    let side = (rays as f64).sqrt() as u32;
    let mut rng = stream(seed, 0x9a7, v as u64);
    let (mut valid, mut backs) = (0u32, 0u32);
    for k in 0..rays {
        let (a, b) = if k < side * side {
            (
                ((k % side) as f32 + rng.uniform()) / side as f32,
                ((k / side) as f32 + rng.uniform()) / side as f32,
            )
        } else {
            (rng.uniform(), rng.uniform())
        };
        let d = cosine_direction(&frame, a, b);
        let mut near_back = false;
        let mut first = true;
        let out = tracer.follow(receivers.origin[v], d, rng.uniform(), |l| {
            if first && l.back {
                backs += 1;
                near_back = l.t < receivers.near[v];
            }
            first = false;
            if !l.back {
                visit(Ray::Lands(&l));
            }
        });
        valid += !near_back as u32;
        if let Some((d, w)) = out {
            visit(Ray::Escapes(d, w));
        }
    }
    (valid, backs)
}

/// Vertex radiosity B = E + kd H + td H(twin) from the irradiance `h` on
/// the front of every receiver and `twin` (what its twin's side passes
/// on: the whole irradiance there, also where `h` leaves the direct light
/// out, [`crate::radiosity::direct_split`]); buried receivers (`None` in
/// `h`) take their neighbours' value, or their own emission where no
/// neighbour has one.
pub(super) fn radiosity(
    tracer: &Tracer,
    receivers: &Receivers,
    materials: &Materials,
    h: &[Option<Rgb>],
    twin: &[Option<Rgb>],
) -> Vec<Rgb> {
    let n_v = receivers.len();
    let mut value: Vec<Option<[f64; 3]>> = (0..n_v)
        .map(|v| {
            let e = receivers.element[v];
            if e == u32::MAX {
                return None;
            }
            let (e, hv) = (e as usize, h[v]?);
            // On a textured surface the vertex's mean reflectance, which
            // the display divides by (crate::mesh::Mesh::textured_radiosity).
            let kd = match tracer.mesh.element_uvs(e) {
                Some(_) => tracer.mesh.vertex_reflectance(v).unwrap_or(materials.kd[e]),
                None => materials.kd[e],
            };
            let mut b = materials.emission[e] + kd * hv;
            let tw = tracer.twin_vertex[v];
            if materials.td[e].max_component() > 0.0 && tw != u32::MAX {
                b += materials.td[e] * twin[tw as usize].or(twin[v]).unwrap_or(hv);
            }
            Some([b.r() as f64, b.g() as f64, b.b() as f64])
        })
        .collect();
    fill_from_neighbours(tracer.mesh, &mut value);
    value
        .iter()
        .zip(&receivers.element)
        .map(|(b, &e)| match (b, e) {
            (Some(b), _) => Rgb::new(b[0] as f32, b[1] as f32, b[2] as f32),
            (None, u32::MAX) => Rgb::BLACK,
            (None, e) => materials.emission[e as usize],
        })
        .collect()
}
