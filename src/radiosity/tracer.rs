//! Ray casting over a mesh for the ray-cast preprocess: front elements in a
//! BVH, the side met resolved on hit (a two-sided face's back is its twin),
//! planar mirrors and filters followed as windows (3.12), and the sampling
//! helpers every stage shares.

use rayon::prelude::*;

use crate::base::color::Rgb;
use crate::base::math::{cosine_hemisphere, hash_u64, Frame, HashStream, Vec3};
use crate::mesh::{Mesh, NO_TWIN};
use crate::scene::settings::{Mode, Settings};
use crate::visibility::accel::Bvh;

/// Where a ray lands: the element (on the side it was met), the vertices
/// of the triangle it met with their interpolation weights, and the
/// throughput of the mirrors and filters it passed.
#[derive(Debug, Clone, Copy)]
pub(super) struct Landing {
    pub element: u32,
    pub vertices: [u32; 3],
    pub weights: [f32; 3],
    pub t: f32,
    /// The back of a one-sided face (black, absorbs everything).
    pub back: bool,
    pub throughput: Rgb,
    pub through_window: bool,
}

/// What a hit on a BVH triangle needs of the mesh, in one 32-byte line:
/// the front element, its surface normal, its twin and the triangle's
/// three vertex ids. Reading these from the mesh (the triangle's element
/// and corner, the element, its patch, its surface) was four dependent
/// cache misses after every hit, about a fifth of the gather's time on
/// Sibenik (BENCHMARKS.md, issue 19).
#[derive(Debug, Clone, Copy)]
#[repr(align(32))]
struct Front {
    normal: Vec3,
    element: u32,
    twin: u32,
    vertices: [u32; 3],
}

/// The mesh as rays see it.
pub(super) struct Tracer<'a> {
    pub mesh: &'a Mesh,
    pub bvh: Bvh,
    /// Per BVH id, its triangle's [`Front`].
    fronts: Vec<Front>,
    /// Per element, its window (index into `windows`) or `u32::MAX`.
    window_of: Vec<u32>,
    /// (reflect, filter, plane normal) of each window.
    windows: Vec<(Rgb, Rgb, Vec3)>,
    mirror_depth: u32,
    /// The vertex at the same place on the other face (`u32::MAX`: none).
    pub twin_vertex: Vec<u32>,
    /// Offset off surfaces, scene units.
    pub eps: f32,
}

impl<'a> Tracer<'a> {
    pub fn new(mesh: &'a Mesh, settings: &Settings) -> Tracer<'a> {
        let (tris, triangles) = mesh.front_triangles();
        let ids: Vec<u32> = (0..tris.len() as u32).collect();
        let bvh = Bvh::build(&tris, &ids);
        let fronts = triangles
            .iter()
            .map(|&(e, k)| {
                let el = &mesh.elements()[e as usize];
                let k = k as usize;
                Front {
                    normal: mesh.surface_of(e as usize).normal,
                    element: e,
                    twin: el.twin,
                    vertices: [el.vertices[0], el.vertices[k], el.vertices[k + 1]],
                }
            })
            .collect();
        let depth = if settings.solver.mode == Mode::Full {
            settings.hemicube.mirror_depth
        } else {
            0
        };
        let mut window_of = vec![u32::MAX; mesh.elements().len()];
        let mut windows: Vec<(Rgb, Rgb, Vec3)> = Vec::new();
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
            // Twins list their corners in reverse order.
            let t = &mesh.elements()[el.twin as usize];
            let n = el.n_vertices();
            for k in 0..n {
                twin_vertex[el.vertices[n - 1 - k] as usize] = t.vertices[k];
            }
        }
        Tracer {
            mesh,
            bvh,
            fronts,
            window_of,
            windows,
            mirror_depth: depth,
            twin_vertex,
            eps: mesh.diagonal() * 1e-5,
        }
    }

    /// The share of the light arriving at element `e` that it passes on as
    /// a window (not absorbed there).
    pub fn forward(&self, e: usize) -> Rgb {
        match self.window_of[e] {
            u32::MAX => Rgb::BLACK,
            w => self.windows[w as usize].0 + self.windows[w as usize].1,
        }
    }

    /// Follows a ray from `o` along unit `d`, calling `land` for every
    /// surface it stops on (the window it passes, then what lies beyond);
    /// `u` picks between reflecting and passing through a window that does
    /// both.
    ///
    /// Returns where the ray leaves the scene (its last direction and
    /// throughput) when it meets nothing more: there it sees the sky.
    pub fn follow(
        &self,
        mut o: Vec3,
        mut d: Vec3,
        mut u: f32,
        mut land: impl FnMut(Landing),
    ) -> Option<(Vec3, Rgb)> {
        let mut throughput = Rgb::WHITE;
        let mut through_window = false;
        for depth in 0..=self.mirror_depth {
            let Some(hit) = self.bvh.intersect(o, d, 0.0, f32::INFINITY) else {
                return Some((d, throughput));
            };
            let f = &self.fronts[hit.id as usize];
            let (front, vs) = (f.element, f.vertices);
            let weights = [1.0 - hit.u - hit.v, hit.u, hit.v];
            let (element, vertices, back) = if f.normal.dot(d) < 0.0 {
                (front, vs, false)
            } else if f.twin != NO_TWIN {
                (f.twin, vs.map(|v| self.twin_vertex[v as usize]), false)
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
                return None;
            }
            let (r, f, n) = self.windows[w as usize];
            let (lr, lf) = (r.sum(), f.sum());
            if lr + lf <= 0.0 {
                return None;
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
        None
    }

    /// The share of light that travels from `o` along unit `d` for up to
    /// `t_max` without meeting an opaque surface: black if it meets one,
    /// else the product of the filters' transmittance it passes (thin
    /// filter sheets the preprocess follows as windows, 3.12; a mirror
    /// blocks, as do backs of one-sided faces).
    pub fn transmittance(&self, o: Vec3, d: Vec3, t_max: f32) -> Rgb {
        self.bvh.transmittance(o, d, t_max, self.eps, |hit| {
            let f = &self.fronts[hit.id as usize];
            let element = if f.normal.dot(d) < 0.0 {
                f.element
            } else if f.twin != NO_TWIN {
                f.twin
            } else {
                return None;
            };
            match self.window_of[element as usize] {
                u32::MAX => None,
                w => Some(self.windows[w as usize].1),
            }
        })
    }

    /// A uniform point on element `e` from two uniform numbers.
    pub fn sample_element(&self, e: usize, a: f32, b: f32) -> Vec3 {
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

/// A uniform point on a triangle (the square-root map).
fn triangle_point(a: Vec3, b: Vec3, c: Vec3, u: f32, v: f32) -> Vec3 {
    let s = u.sqrt();
    a * (1.0 - s) + b * (s * (1.0 - v)) + c * (s * v)
}

/// A cosine-distributed direction about `frame.n`.
pub(super) fn cosine_direction(frame: &Frame, u: f32, v: f32) -> Vec3 {
    frame.to_world(cosine_hemisphere(u, v))
}

/// The random stream of item `b` of stage `a`.
pub(super) fn stream(seed: u64, a: u64, b: u64) -> HashStream {
    HashStream(hash_u64(
        seed ^ hash_u64(a ^ hash_u64(b.wrapping_add(0x51))),
    ))
}

/// Backs of one-sided faces met closer than this to a ray's start (twice
/// the size of the element it starts on) mean the start lies under
/// geometry standing on the surface (a column on a floor): such rays are
/// left out rather than counted dark.
pub(super) fn near_distance(area: f64) -> f32 {
    2.0 * area.sqrt() as f32
}

/// Probe rays per element for [`buried_elements`].
const BURIED_PROBES: u32 = 16;

/// Elements whose hemisphere sees the backs of one-sided faces in more
/// than half of [`BURIED_PROBES`] cosine-distributed directions from their
/// centre: they lie inside a closed object.
pub(super) fn buried_elements(tracer: &Tracer, seed: u64) -> Vec<bool> {
    let mesh = tracer.mesh;
    (0..mesh.elements().len())
        .into_par_iter()
        .with_min_len(256)
        .map(|e| {
            let n = mesh.surface_of(e).normal;
            let o = mesh.elements()[e].centre + n * tracer.eps;
            let frame = Frame::from_normal(n);
            let mut rng = stream(seed, 0xb0, e as u64);
            let mut backs = 0;
            for k in 0..BURIED_PROBES {
                let a = ((k % 4) as f32 + rng.uniform()) / 4.0;
                let b = ((k / 4) as f32 + rng.uniform()) / 4.0;
                let d = cosine_direction(&frame, a, b);
                if let Some(hit) = tracer.bvh.intersect(o, d, 0.0, f32::INFINITY) {
                    let f = &tracer.fronts[hit.id as usize];
                    if f.twin == NO_TWIN && f.normal.dot(d) >= 0.0 {
                        backs += 1;
                    }
                }
            }
            backs * 2 > BURIED_PROBES
        })
        .collect()
}
