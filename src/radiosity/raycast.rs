//! The ray-cast preprocess, for scenes of many small polygons: memory and
//! time grow about linearly with the scene instead of as elements x patches.
//!
//! Three levels, each held in what it needs and no more:
//!
//! 1. **Shooters** are [`Clusters`] of elements. Each cluster shoots
//!    `transport_rays` cosine-distributed rays from its own elements; the
//!    fraction that lands on each other cluster is its form factor (Malley's
//!    method, as in Wallace, Elmquist & Haines 1989 and Sillion & Puech
//!    1994, 4.5). Progressive refinement then solves the cluster system to
//!    the solver's threshold (Cohen et al. 1988), shooting power, with the
//!    same energy bookkeeping as the hemi-cube solver. Storage: one sparse
//!    row per cluster.
//! 2. **Direct light** reaches every *vertex* of the mesh by shadow rays to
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
//! Planar mirrors and filters ([`Mesh::mirror_surfaces`]) pass rays on,
//! reflected or straight, attenuated as in the hemi-cube preprocess (3.12);
//! translucent sheets (`td`) pass on light to their twin face.
//!
//! Invariants (tests in `tests/raycast.rs`): a closed white furnace gives
//! B = E / (1 - rho) at every vertex; the energy bookkeeping closes; the
//! image agrees with the hemi-cube preprocess on a scene both can solve.

use std::time::Instant;

use rayon::prelude::*;

use super::cluster::Clusters;
use super::SolveReport;
use crate::accel::Bvh;
use crate::color::Rgb;
use crate::math::{hash_u64, Frame, Vec3};
use crate::mesh::{Mesh, NO_TWIN};
use crate::progress::Progress;
use crate::settings::{Mode, Settings};

/// Emitters are sampled by shadow rays unless they cover more than this
/// share of the scene's area (a furnace), where the gather finds them well.
pub const LIGHT_SAMPLING_AREA_SHARE: f64 = 0.25;

/// Shooter clusters when the setting is 0: one per this many elements,
/// within [`AUTO_CLUSTERS_MIN`]..=[`AUTO_CLUSTERS_MAX`].
pub const ELEMENTS_PER_CLUSTER: usize = 64;
pub const AUTO_CLUSTERS_MIN: usize = 256;
pub const AUTO_CLUSTERS_MAX: usize = 4096;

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
    pub seconds_direct: f64,
    pub seconds_gather: f64,
}

/// The result: radiosity at every vertex and element, and the reports.
#[derive(Debug)]
pub struct RaycastSolution {
    pub vertex_radiosity: Vec<Rgb>,
    pub element_radiosity: Vec<Rgb>,
    pub solve: SolveReport,
    pub report: RaycastReport,
    pub seconds_solve: f64,
}

/// Where a ray lands: the element (on the side it was met), the vertices
/// of the triangle it met with their interpolation weights, and the
/// throughput of the mirrors and filters it passed.
#[derive(Debug, Clone, Copy)]
struct Landing {
    element: u32,
    vertices: [u32; 3],
    weights: [f32; 3],
    t: f32,
    /// The back of a one-sided face (black, absorbs everything).
    back: bool,
    throughput: Rgb,
    through_window: bool,
}

/// Ray casting over the mesh: front elements in a BVH, sides resolved on
/// hit, windows followed.
struct Tracer<'a> {
    mesh: &'a Mesh,
    bvh: Bvh,
    /// BVH id -> (element, first corner of the sub-triangle).
    triangles: Vec<(u32, u8)>,
    /// Per element, its window (index into `windows`) or `u32::MAX`.
    window_of: Vec<u32>,
    /// (reflect, filter, plane normal) of each window.
    windows: Vec<(Rgb, Rgb, Vec3)>,
    mirror_depth: u32,
    twin_vertex: Vec<u32>,
    eps: f32,
}

impl<'a> Tracer<'a> {
    fn new(mesh: &'a Mesh, settings: &Settings) -> Tracer<'a> {
        let mut tris = Vec::with_capacity(2 * mesh.elements().len());
        let mut triangles = Vec::with_capacity(2 * mesh.elements().len());
        for e in 0..mesh.elements().len() {
            if mesh.surface_of(e).is_back {
                continue;
            }
            let (c, n) = mesh.element_corners(e);
            for k in 1..n - 1 {
                tris.push([c[0], c[k], c[k + 1]]);
                triangles.push((e as u32, k as u8));
            }
        }
        let ids: Vec<u32> = (0..tris.len() as u32).collect();
        let bvh = Bvh::build(&tris, &ids);
        let depth = if settings.solver.mode == Mode::Full {
            settings.hemicube.mirror_depth
        } else {
            0
        };
        let mut window_of = vec![u32::MAX; mesh.elements().len()];
        let mut windows = Vec::new();
        if depth > 0 {
            for w in mesh.mirror_surfaces(settings.hemicube.mirror_spread) {
                let s = &mesh.surfaces()[w.surface as usize];
                let (reflect, filter) = mesh.materials()[s.material.0 as usize].window_weights();
                let (r, f) = if w.reflect {
                    (reflect, Rgb::BLACK)
                } else {
                    (Rgb::BLACK, filter)
                };
                for p in w.patches.clone() {
                    for e in mesh.patches()[p as usize].elements.clone() {
                        let slot = &mut window_of[e as usize];
                        if *slot == u32::MAX {
                            *slot = windows.len() as u32;
                            windows.push((r, f, w.normal));
                        } else {
                            // A surface both mirror and filter.
                            let old = &mut windows[*slot as usize];
                            old.0 += r;
                            old.1 += f;
                        }
                    }
                }
            }
        }
        let mut twin_vertex = vec![u32::MAX; mesh.n_vertices()];
        for el in mesh.elements() {
            if el.twin == NO_TWIN {
                continue;
            }
            let t = &mesh.elements()[el.twin as usize];
            let n = el.n_vertices();
            for k in 0..n {
                twin_vertex[el.vertices[n - 1 - k] as usize] = t.vertices[k];
            }
        }
        Tracer {
            mesh,
            bvh,
            triangles,
            window_of,
            windows,
            mirror_depth: depth,
            twin_vertex,
            eps: mesh.diagonal() * 1e-5,
        }
    }

    /// Follows a ray from `o` along unit `d`, calling `land` for every
    /// surface it stops on (the window it passes, then what lies beyond);
    /// `u` picks between reflecting and passing through a window that does
    /// both.
    fn follow(&self, mut o: Vec3, mut d: Vec3, mut u: f32, mut land: impl FnMut(Landing)) {
        let mut throughput = Rgb::WHITE;
        let mut through_window = false;
        for depth in 0..=self.mirror_depth {
            let Some(hit) = self.bvh.intersect(o, d, 0.0, f32::INFINITY) else {
                return;
            };
            let (front, k) = self.triangles[hit.id as usize];
            let el = &self.mesh.elements()[front as usize];
            let normal = self.mesh.surface_of(front as usize).normal;
            let k = k as usize;
            let vs = [el.vertices[0], el.vertices[k], el.vertices[k + 1]];
            let weights = [1.0 - hit.u - hit.v, hit.u, hit.v];
            let facing = normal.dot(d) < 0.0;
            let (element, vertices, back) = if facing {
                (front, vs, false)
            } else if el.twin != NO_TWIN {
                (el.twin, vs.map(|v| self.twin_vertex[v as usize]), false)
            } else {
                (front, vs, true)
            };
            land(Landing {
                element,
                vertices,
                weights,
                t: hit.t,
                back,
                throughput,
                through_window,
            });
            let w = self.window_of[element as usize];
            if back || w == u32::MAX || depth == self.mirror_depth {
                return;
            }
            let (r, f, n) = self.windows[w as usize];
            let (lr, lf) = (r.sum(), f.sum());
            if lr + lf <= 0.0 {
                return;
            }
            let p = o + d * hit.t;
            let pr = lr / (lr + lf);
            if u < pr {
                u /= pr;
                throughput = throughput * r * (1.0 / pr);
                d = (d - n * (2.0 * d.dot(n))).normalize();
            } else {
                u = (u - pr) / (1.0 - pr);
                throughput = throughput * f * (1.0 / (1.0 - pr));
            }
            o = p + d * self.eps;
            through_window = true;
        }
    }

    /// A uniform point on element `e` from two uniform numbers.
    fn sample_element(&self, e: usize, a: f32, b: f32) -> Vec3 {
        let (c, n) = self.mesh.element_corners(e);
        if n == 3 {
            return triangle_point(c[0], c[1], c[2], a, b);
        }
        let a0 = (c[1] - c[0]).cross(c[2] - c[0]).length();
        let a1 = (c[2] - c[0]).cross(c[3] - c[0]).length();
        let split = a0 / (a0 + a1).max(f32::MIN_POSITIVE);
        if a < split {
            triangle_point(c[0], c[1], c[2], a / split, b)
        } else {
            let u = ((a - split) / (1.0 - split).max(f32::MIN_POSITIVE)).min(1.0);
            triangle_point(c[0], c[2], c[3], u, b)
        }
    }
}

/// Backs of one-sided faces met closer than this to a ray's start (twice
/// the size of the element it starts on) mean the start lies under
/// geometry standing on the surface (a column on a floor): such rays are
/// left out rather than counted dark.
fn near_distance(area: f64) -> f32 {
    2.0 * area.sqrt() as f32
}

/// Receivers stand this share (a third) of the way from their vertex to the mean
/// centre of its elements: where a vertex lies on a concave edge (every
/// corner of a moulding's triangles) the value at the very edge is the
/// darkest of its triangles, and interpolating it would darken them all.
pub const RECEIVER_INSET: f32 = 1.0 / 3.0;

/// Probe rays per element for [`buried_elements`].
const BURIED_PROBES: u32 = 16;

/// Elements whose hemisphere sees the backs of one-sided faces in more
/// than half of [`BURIED_PROBES`] cosine-distributed directions from their
/// centre: they lie inside a closed object.
fn buried_elements(tracer: &Tracer, seed: u64) -> Vec<bool> {
    let mesh = tracer.mesh;
    (0..mesh.elements().len())
        .into_par_iter()
        .with_min_len(256)
        .map(|e| {
            let n = mesh.surface_of(e).normal;
            let o = mesh.elements()[e].centre + n * tracer.eps;
            let frame = Frame::from_normal(n);
            let mut rng = Stream::new(seed, 0xb0, e as u64);
            let mut backs = 0;
            for k in 0..BURIED_PROBES {
                let a = ((k % 4) as f32 + rng.next()) / 4.0;
                let b = ((k / 4) as f32 + rng.next()) / 4.0;
                let d = cosine_direction(&frame, a, b);
                if let Some(hit) = tracer.bvh.intersect(o, d, 0.0, f32::INFINITY) {
                    let (front, _) = tracer.triangles[hit.id as usize];
                    let el = &mesh.elements()[front as usize];
                    if el.twin == NO_TWIN && mesh.surface_of(front as usize).normal.dot(d) >= 0.0 {
                        backs += 1;
                    }
                }
            }
            backs * 2 > BURIED_PROBES
        })
        .collect()
}

/// A uniform point on a triangle (the square-root map).
fn triangle_point(a: Vec3, b: Vec3, c: Vec3, u: f32, v: f32) -> Vec3 {
    let s = u.sqrt();
    a * (1.0 - s) + b * (s * (1.0 - v)) + c * (s * v)
}

/// A cosine-distributed direction about `frame.n` from a point of the unit
/// square.
fn cosine_direction(frame: &Frame, u: f32, v: f32) -> Vec3 {
    let r = u.sqrt();
    let phi = std::f32::consts::TAU * v;
    let z = (1.0 - u).max(0.0).sqrt();
    frame.to_world(Vec3::new(r * phi.cos(), r * phi.sin(), z))
}

/// A deterministic stream of uniform numbers.
struct Stream(u64);
impl Stream {
    fn new(seed: u64, a: u64, b: u64) -> Stream {
        Stream(hash_u64(
            seed ^ hash_u64(a ^ hash_u64(b.wrapping_add(0x51))),
        ))
    }
    fn next(&mut self) -> f32 {
        self.0 = hash_u64(self.0);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

fn rgb64(c: Rgb) -> [f64; 3] {
    [c.r() as f64, c.g() as f64, c.b() as f64]
}

fn to_rgb(v: [f64; 3]) -> Rgb {
    Rgb::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

/// Cluster transport rows: per cluster, `(target, fraction per band)`;
/// `BACK` marks what lands on the black backs of one-sided faces.
const BACK: u32 = u32::MAX;

/// Runs the ray-cast preprocess on a mesh.
pub fn solve(
    mesh: &Mesh,
    settings: &Settings,
    started: Instant,
    progress: &dyn Progress,
) -> RaycastSolution {
    let rs = &settings.raycast;
    let seed = settings.hemicube.seed;
    let mode = settings.solver.mode;
    let mut report = RaycastReport::default();
    let n_e = mesh.elements().len();
    let n_v = mesh.n_vertices();

    // Materials per element.
    let kd: Vec<Rgb> = (0..n_e).map(|e| mesh.material_of(e).kd).collect();
    let td: Vec<Rgb> = (0..n_e)
        .map(|e| {
            if mesh.elements()[e].twin == NO_TWIN {
                Rgb::BLACK
            } else {
                mesh.material_of(e).td
            }
        })
        .collect();
    let emission: Vec<Rgb> = (0..n_e)
        .map(|e| {
            if mesh.surface_of(e).is_back {
                Rgb::BLACK
            } else {
                mesh.material_of(e).emitted_radiosity()
            }
        })
        .collect();
    let total_area: f64 = mesh.elements().iter().map(|e| e.area).sum();
    let emitting_area: f64 = (0..n_e)
        .filter(|&e| emission[e].max_component() > 0.0)
        .map(|e| mesh.elements()[e].area)
        .sum();
    let sample_lights = emitting_area > 0.0
        && emitting_area <= LIGHT_SAMPLING_AREA_SHARE * total_area
        && rs.light_samples > 0;
    report.lights_sampled = sample_lights;
    let sampled = |e: usize| sample_lights && emission[e].max_component() > 0.0;

    // 1. Clusters.
    let t = Instant::now();
    let target = match rs.clusters {
        0 => (n_e / ELEMENTS_PER_CLUSTER).clamp(AUTO_CLUSTERS_MIN, AUTO_CLUSTERS_MAX),
        n => n as usize,
    };
    let clusters = Clusters::build(mesh, target);
    let n_c = clusters.len();
    report.clusters = n_c;
    let tracer = Tracer::new(mesh, settings);
    // Elements inside closed objects (or interpenetrating geometry) neither
    // shoot nor count in their cluster's receiving area.
    let buried = buried_elements(&tracer, seed);
    let open_area: Vec<f64> = (0..n_c)
        .map(|c| {
            let a: f64 = clusters
                .members(c)
                .iter()
                .filter(|&&e| !buried[e as usize])
                .map(|&e| mesh.elements()[e as usize].area)
                .sum();
            if a > 0.0 {
                a
            } else {
                clusters.area(c)
            }
        })
        .collect();
    report.seconds_clusters = t.elapsed().as_secs_f64();

    // 2. Transport.
    let t = Instant::now();
    let m = rs.transport_rays;
    progress.start("transport", n_c as u64);
    let rows: Vec<Vec<(u32, [f32; 3])>> = (0..n_c)
        .into_par_iter()
        .map(|c| {
            let members = clusters.members(c);
            let mut cdf = Vec::with_capacity(members.len());
            let mut acc = 0.0;
            for &e in members {
                if !buried[e as usize] {
                    acc += mesh.elements()[e as usize].area;
                }
                cdf.push(acc);
            }
            if acc <= 0.0 {
                progress.advance(1);
                return Vec::new();
            }
            let mut hits: Vec<(u32, [f32; 3])> = Vec::with_capacity(m as usize);
            let mut rng = Stream::new(seed, 0x7a5, c as u64);
            let mut valid = 0u32;
            for k in 0..m {
                let x = (k as f64 + rng.next() as f64) / m as f64 * acc;
                let i = cdf.partition_point(|&v| v < x).min(members.len() - 1);
                let e = members[i] as usize;
                let p = tracer.sample_element(e, rng.next(), rng.next());
                let n = mesh.surface_of(e).normal;
                let d = cosine_direction(&Frame::from_normal(n), rng.next(), rng.next());
                let near = near_distance(mesh.elements()[e].area);
                let before = hits.len();
                let mut rejected = false;
                tracer.follow(p + n * tracer.eps, d, rng.next(), |l| {
                    if l.back && hits.len() == before && l.t < near {
                        // A back right beside the start: the point lies
                        // under geometry standing on its element.
                        rejected = true;
                        return;
                    }
                    let to = if l.back {
                        BACK
                    } else {
                        clusters.of(l.element as usize)
                    };
                    let w = l.throughput;
                    hits.push((to, [w.r(), w.g(), w.b()]));
                });
                if !rejected {
                    valid += 1;
                }
            }
            let share = 1.0 / valid.max(1) as f32;
            for h in &mut hits {
                for b in 0..3 {
                    h.1[b] *= share;
                }
            }
            hits.sort_unstable_by_key(|h| h.0);
            let mut row: Vec<(u32, [f32; 3])> = Vec::new();
            for (to, w) in hits {
                match row.last_mut() {
                    Some(last) if last.0 == to => {
                        for b in 0..3 {
                            last.1[b] += w[b];
                        }
                    }
                    _ => row.push((to, w)),
                }
            }
            progress.advance(1);
            row
        })
        .collect();
    progress.finish();
    report.transport_rays = n_c as u64 * m as u64;
    report.seconds_transport = t.elapsed().as_secs_f64();

    // 3. The cluster system, by progressive refinement.
    let t = Instant::now();
    let cluster_kd: Vec<Rgb> = (0..n_c)
        .map(|c| kd[clusters.members(c)[0] as usize])
        .collect();
    let cluster_td: Vec<Rgb> = (0..n_c)
        .map(|c| td[clusters.members(c)[0] as usize])
        .collect();
    // Share of what arrives at a window cluster that it passes on.
    let cluster_forward: Vec<Rgb> = (0..n_c)
        .map(|c| {
            let w = tracer.window_of[clusters.members(c)[0] as usize];
            if w == u32::MAX {
                Rgb::BLACK
            } else {
                let (r, f, _) = tracer.windows[w as usize];
                r + f
            }
        })
        .collect();
    // Where each cluster's transmitted light leaves: (twin cluster, area share).
    let twin_share: Vec<Vec<(u32, f64)>> = (0..n_c)
        .map(|c| {
            if cluster_td[c].max_component() <= 0.0 {
                return Vec::new();
            }
            let mut v: Vec<(u32, f64)> = Vec::new();
            for &e in clusters.members(c) {
                let el = &mesh.elements()[e as usize];
                let tc = clusters.of(el.twin as usize);
                let share = el.area / clusters.area(c);
                match v.iter_mut().find(|x| x.0 == tc) {
                    Some(x) => x.1 += share,
                    None => v.push((tc, share)),
                }
            }
            v
        })
        .collect();
    let mut unshot = vec![[0f64; 3]; n_c];
    let mut emitted_by_lights = vec![false; n_c];
    let mut emitted = 0.0;
    for c in 0..n_c {
        for &e in clusters.members(c) {
            if buried[e as usize] {
                continue;
            }
            let a = mesh.elements()[e as usize].area;
            let em = rgb64(emission[e as usize]);
            for b in 0..3 {
                unshot[c][b] += em[b] * a;
                emitted += em[b] * a;
            }
            if sampled(e as usize) {
                emitted_by_lights[c] = true;
            }
        }
    }
    let mut h_total = vec![[0f64; 3]; n_c];
    let mut h_direct = vec![[0f64; 3]; n_c];
    let mut solve = SolveReport {
        emitted_power: emitted,
        max_delivery_ratio: 0.0,
        ..Default::default()
    };
    // Each cluster's rays estimate what *it* sees (its row, F_ji, summing
    // to at most 1 exactly); it is shot by reciprocity, F_ij = A_j F_ji /
    // A_i, so every receiver's irradiance is gathered over its own
    // hemisphere, as the hemi-cube's rows are. (Counting the rays that
    // land on it instead would add the noise of their number even where
    // the radiance is uniform: a furnace would be off by ~1 %.)
    let columns = {
        let mut count = vec![0usize; n_c + 1];
        for row in &rows {
            for &(i, _) in row {
                if i != BACK {
                    count[i as usize + 1] += 1;
                }
            }
        }
        for c in 0..n_c {
            count[c + 1] += count[c];
        }
        let mut fill = count.clone();
        let mut out = vec![(0u32, [0f32; 3]); count[n_c]];
        for (j, row) in rows.iter().enumerate() {
            for &(i, w) in row {
                if i == BACK {
                    continue;
                }
                let r = (open_area[j] / open_area[i as usize]) as f32;
                out[fill[i as usize]] = (j as u32, [w[0] * r, w[1] * r, w[2] * r]);
                fill[i as usize] += 1;
            }
        }
        (count, out)
    };
    drop(rows);
    let column = |c: usize| &columns.1[columns.0[c]..columns.0[c + 1]];
    for c in 0..n_c {
        let delivered: f32 = column(c)
            .iter()
            .map(|(_, w)| w[0] + w[1] + w[2])
            .sum::<f32>()
            / 3.0;
        solve.max_delivery_ratio = solve.max_delivery_ratio.max(delivered as f64);
        solve.patches_over_delivering += (delivered > 1.01) as usize;
    }
    let direct_only = mode == Mode::Direct;
    let (mut absorbed, mut escaped) = (0.0f64, 0.0f64);
    let mut shoot = |c: usize,
                     power: [f64; 3],
                     unshot: &mut Vec<[f64; 3]>,
                     h_total: &mut Vec<[f64; 3]>,
                     h_direct: Option<&mut Vec<[f64; 3]>>,
                     reflect: bool| {
        let mut consumed = 0.0;
        let mut h_direct = h_direct;
        for &(to, w) in column(c) {
            let j = to as usize;
            let area = open_area[j];
            let (rho, tdj, fwd) = (
                rgb64(cluster_kd[j]),
                rgb64(cluster_td[j]),
                rgb64(cluster_forward[j]),
            );
            for b in 0..3 {
                let p = power[b] * w[b] as f64;
                h_total[j][b] += p / area;
                if let Some(hd) = h_direct.as_deref_mut() {
                    hd[j][b] += p / area;
                }
                absorbed += p * (1.0 - rho[b] - tdj[b] - fwd[b]);
                consumed += p * (1.0 - fwd[b]);
                if reflect {
                    unshot[j][b] += p * rho[b];
                    for &(tc, s) in &twin_share[j] {
                        unshot[tc as usize][b] += p * tdj[b] * s;
                    }
                } else {
                    // Not passed on: what would be reflected stays absorbed
                    // in the bookkeeping of a direct-only solution.
                    absorbed += p * (rho[b] + tdj[b]);
                }
            }
        }
        let shot: f64 = power.iter().sum();
        escaped += shot - consumed;
    };
    // The sampled emitters' own light first: it is the direct light.
    for c in 0..n_c {
        if emitted_by_lights[c] {
            let p = std::mem::take(&mut unshot[c]);
            shoot(
                c,
                p,
                &mut unshot,
                &mut h_total,
                Some(&mut h_direct),
                !direct_only,
            );
            solve.shots += 1;
        }
    }
    if direct_only {
        // Emitters the gather finds shoot once; nothing bounces.
        for c in 0..n_c {
            if unshot[c].iter().any(|&v| v > 0.0) {
                let p = std::mem::take(&mut unshot[c]);
                shoot(c, p, &mut unshot, &mut h_total, None, false);
                solve.shots += 1;
            }
        }
    }
    progress.start("solve", 100);
    let mut last_pct = 0;
    let threshold = settings.solver.threshold;
    let deadline = settings.solver.time_limit.map(|s| {
        // The cluster solve is cheap; leave most of the time to the gather.
        started + std::time::Duration::from_secs_f64(s * 0.5)
    });
    loop {
        let total: f64 = unshot.iter().map(|u| u[0] + u[1] + u[2]).sum();
        solve.residual = if emitted > 0.0 { total / emitted } else { 0.0 };
        solve.unshot_power = total;
        if emitted > 0.0 {
            let done = ((solve.residual.max(threshold).ln() / threshold.ln()) * 100.0)
                .clamp(0.0, 100.0) as u64;
            if done > last_pct {
                progress.advance(done - last_pct);
                last_pct = done;
            }
        }
        if total <= 0.0 || solve.residual <= threshold {
            solve.converged = true;
            break;
        }
        if solve.shots >= settings.solver.max_shots || deadline.is_some_and(|d| Instant::now() > d)
        {
            break;
        }
        // A sweep: every cluster with unshot power above a share of the
        // threshold, in order (Gauss-Seidel order keeps it deterministic).
        let floor = threshold * emitted / n_c as f64 * 0.1;
        for c in 0..n_c {
            if unshot[c].iter().sum::<f64>() > floor && solve.shots < settings.solver.max_shots {
                let p = std::mem::take(&mut unshot[c]);
                shoot(c, p, &mut unshot, &mut h_total, None, true);
                solve.shots += 1;
            }
        }
    }
    progress.finish();
    solve.absorbed_power = absorbed;
    solve.escaped_power = escaped;
    // Ambient: what is still unshot, spread as Cohen et al. 1988 do.
    let mut ambient = [0f64; 3];
    if settings.solver.ambient && !solve.converged {
        for b in 0..3 {
            let rho_avg: f64 = (0..n_c)
                .map(|c| cluster_kd[c][b] as f64 * clusters.area(c))
                .sum::<f64>()
                / total_area;
            let u: f64 = unshot.iter().map(|u| u[b]).sum::<f64>() / total_area;
            ambient[b] = u / (1.0 - rho_avg).max(1e-3);
        }
        solve.ambient = ambient;
    }
    let h_indirect: Vec<Rgb> = (0..n_c)
        .map(|c| {
            to_rgb([
                h_total[c][0] - h_direct[c][0] + ambient[0],
                h_total[c][1] - h_direct[c][1] + ambient[1],
                h_total[c][2] - h_direct[c][2] + ambient[2],
            ])
        })
        .collect();
    let h_cluster_total: Vec<Rgb> = (0..n_c)
        .map(|c| {
            to_rgb([
                h_total[c][0] + ambient[0],
                h_total[c][1] + ambient[1],
                h_total[c][2] + ambient[2],
            ])
        })
        .collect();
    let seconds_solve = t.elapsed().as_secs_f64();

    // Receivers: each vertex, with one of its elements (same material and
    // side: vertices are welded by both), a point just off the surface and
    // nudged into its elements, and its local size.
    let mut vertex_element = vec![u32::MAX; n_v];
    let mut inward = vec![Vec3::ZERO; n_v];
    let mut local_area = vec![(0f64, 0u32); n_v];
    for (e, el) in mesh.elements().iter().enumerate() {
        for &v in el.vertex_ids() {
            let v = v as usize;
            if vertex_element[v] == u32::MAX {
                vertex_element[v] = e as u32;
            }
            inward[v] += el.centre - mesh.positions()[v];
            local_area[v].0 += el.area;
            local_area[v].1 += 1;
        }
    }
    let eps = tracer.eps;
    let origin = |v: usize| {
        let n = mesh.normals()[v];
        let mean = inward[v] / local_area[v].1.max(1) as f32;
        let inw = mean - n * mean.dot(n);
        mesh.positions()[v] + n * eps + inw.normalize_or_zero() * (2.0 * eps) + inw * RECEIVER_INSET
    };
    let chunk = 256;

    // 4. Direct light at every vertex by shadow rays.
    let t = Instant::now();
    let lights: Vec<usize> = (0..n_e).filter(|&e| sampled(e)).collect();
    let mut light_cdf = Vec::with_capacity(lights.len());
    let mut light_total = 0.0;
    for &e in &lights {
        light_total += emission[e].sum() as f64 * mesh.elements()[e].area;
        light_cdf.push(light_total);
    }
    let ns = if sample_lights { rs.light_samples } else { 0 };
    progress.start("direct light", n_v as u64);
    let h_vertex_direct: Vec<Rgb> = (0..n_v)
        .into_par_iter()
        .with_min_len(chunk)
        .map(|v| {
            let mut h = Rgb::BLACK;
            if ns > 0 && vertex_element[v] != u32::MAX {
                let o = origin(v);
                let nv = mesh.normals()[v];
                let mut rng = Stream::new(seed, 0xd1, v as u64);
                for k in 0..ns {
                    let x = (k as f64 + rng.next() as f64) / ns as f64 * light_total;
                    let i = light_cdf.partition_point(|&c| c < x).min(lights.len() - 1);
                    let l = lights[i];
                    let p = tracer.sample_element(l, rng.next(), rng.next());
                    let w = p - o;
                    let d2 = w.length_squared();
                    if d2 <= 0.0 {
                        continue;
                    }
                    let d = d2.sqrt();
                    let cos_l = -mesh.surface_of(l).normal.dot(w) / d;
                    let cos_v = nv.dot(w) / d;
                    if cos_l <= 0.0 || cos_v <= 0.0 {
                        continue;
                    }
                    if tracer.bvh.occluded(o, w, 0.0, 1.0 - 1e-4) {
                        continue;
                    }
                    let lum = emission[l].sum();
                    let f = cos_v * cos_l * light_total as f32 / (std::f32::consts::PI * d2 * lum);
                    h += emission[l] * f;
                }
                h *= 1.0 / ns as f32;
            }
            if v % chunk == 0 {
                progress.advance(chunk.min(n_v - v) as u64);
            }
            h
        })
        .collect();
    progress.finish();
    report.shadow_rays = n_v as u64 * ns as u64;
    report.seconds_direct = t.elapsed().as_secs_f64();

    // 5. Final gather.
    let t = Instant::now();
    let mut ng = rs.gather_rays;
    if let Some(limit) = settings.solver.time_limit {
        // Thin the gather to what the time left allows, at the rate the
        // transport ran.
        let left = limit - started.elapsed().as_secs_f64();
        let rate = report.transport_rays as f64 / report.seconds_transport.max(1e-3);
        let fit = (left.max(0.0) * rate * 0.8 / n_v.max(1) as f64) as u32;
        ng = ng.min(fit);
    }
    report.gather_rays_per_vertex = ng;
    let hit_value = |l: &Landing| -> Rgb {
        let e = l.element as usize;
        let mut b = Rgb::BLACK;
        if !sampled(e) || l.through_window {
            b += emission[e];
        }
        if !direct_only {
            let mut hd = Rgb::BLACK;
            for k in 0..3 {
                hd += h_vertex_direct[l.vertices[k] as usize] * l.weights[k];
            }
            b += kd[e] * (hd + h_indirect[clusters.of(e) as usize]);
            if td[e].max_component() > 0.0 {
                let twin = mesh.elements()[e].twin as usize;
                b += td[e] * h_cluster_total[clusters.of(twin) as usize];
            }
        }
        b * l.throughput
    };
    progress.start("gather", n_v as u64);
    let gathered: Vec<(Rgb, bool)> = (0..n_v)
        .into_par_iter()
        .with_min_len(chunk)
        .map(|v| {
            let out = if vertex_element[v] == u32::MAX {
                (Rgb::BLACK, false)
            } else if ng == 0 {
                let c = clusters.of(vertex_element[v] as usize) as usize;
                (
                    if direct_only {
                        Rgb::BLACK
                    } else {
                        h_indirect[c]
                    },
                    false,
                )
            } else {
                let o = origin(v);
                let nv = mesh.normals()[v];
                let frame = Frame::from_normal(nv);
                let near = 2.0 * ((local_area[v].0 / local_area[v].1.max(1) as f64).sqrt() as f32);
                let mut rng = Stream::new(seed, 0x9a7, v as u64);
                let side = (ng as f64).sqrt() as u32;
                let (mut sum, mut valid, mut backs) = (Rgb::BLACK, 0u32, 0u32);
                for k in 0..ng {
                    let (a, b) = if k < side * side {
                        (
                            ((k % side) as f32 + rng.next()) / side as f32,
                            ((k / side) as f32 + rng.next()) / side as f32,
                        )
                    } else {
                        (rng.next(), rng.next())
                    };
                    let d = cosine_direction(&frame, a, b);
                    let mut near_back = false;
                    let mut first = true;
                    tracer.follow(o, d, rng.next(), |l| {
                        if first && l.back {
                            backs += 1;
                            near_back = l.t < near;
                        }
                        first = false;
                        if !l.back {
                            sum += hit_value(&l);
                        }
                    });
                    if !near_back {
                        valid += 1;
                    }
                }
                let buried = backs * 2 > ng || valid == 0;
                (sum * (1.0 / valid.max(1) as f32), buried)
            };
            if v % chunk == 0 {
                progress.advance(chunk.min(n_v - v) as u64);
            }
            out
        })
        .collect();
    progress.finish();
    report.gather_rays = n_v as u64 * ng as u64;
    report.seconds_gather = t.elapsed().as_secs_f64();

    // Vertex radiosity B = E + kd H + td H(twin).
    let irradiance: Vec<Rgb> = (0..n_v)
        .map(|v| h_vertex_direct[v] + gathered[v].0)
        .collect();
    let mut value: Vec<Option<Rgb>> = (0..n_v)
        .map(|v| {
            let e = vertex_element[v];
            if e == u32::MAX || gathered[v].1 {
                return None;
            }
            let e = e as usize;
            let mut b = emission[e] + kd[e] * irradiance[v];
            let tw = tracer.twin_vertex[v];
            if td[e].max_component() > 0.0 && tw != u32::MAX {
                b += td[e] * irradiance[tw as usize];
            }
            Some(b)
        })
        .collect();
    report.buried_vertices = (0..n_v)
        .filter(|&v| vertex_element[v] != u32::MAX && gathered[v].1)
        .count();
    // Buried vertices take the mean of their unburied neighbours.
    for _ in 0..8 {
        let missing: Vec<usize> = (0..n_v)
            .filter(|&v| value[v].is_none() && vertex_element[v] != u32::MAX)
            .collect();
        if missing.is_empty() {
            break;
        }
        let mut fill = vec![(Rgb::BLACK, 0u32); n_v];
        for el in mesh.elements() {
            let ids = el.vertex_ids();
            for &a in ids {
                if value[a as usize].is_some() {
                    continue;
                }
                for &b in ids {
                    if let Some(vb) = value[b as usize] {
                        fill[a as usize].0 += vb;
                        fill[a as usize].1 += 1;
                    }
                }
            }
        }
        for v in missing {
            let (s, k) = fill[v];
            if k > 0 {
                value[v] = Some(s * (1.0 / k as f32));
            }
        }
    }
    let vertex_radiosity: Vec<Rgb> = value
        .into_iter()
        .enumerate()
        .map(|(v, b)| {
            b.unwrap_or_else(|| {
                // No neighbour to take from: its own emission.
                let e = vertex_element[v];
                if e == u32::MAX {
                    Rgb::BLACK
                } else {
                    emission[e as usize]
                }
            })
        })
        .collect();
    let element_radiosity: Vec<Rgb> = mesh
        .elements()
        .iter()
        .map(|el| {
            let ids = el.vertex_ids();
            let mut s = Rgb::BLACK;
            for &v in ids {
                s += vertex_radiosity[v as usize];
            }
            s * (1.0 / ids.len() as f32)
        })
        .collect();
    RaycastSolution {
        vertex_radiosity,
        element_radiosity,
        solve,
        report,
        seconds_solve,
    }
}
