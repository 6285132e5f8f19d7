//! Single-threaded closest-hit benchmark: twopass's BVH (src/visibility/accel/, a
//! 4-wide SAH hierarchy) against obvhs 0.4 CWBVH on the same rays.
//!     cargo run --release --manifest-path bench/obvhs/Cargo.toml
#![allow(dead_code)]
use twopass::visibility::accel;

use std::hint::black_box;
use std::time::{Duration, Instant};

use glam::{Vec3A, vec3a};
use glam30::Vec3;
use obvhs::{
    BvhBuildParams,
    cwbvh::{CwBvh, builder::build_cwbvh_from_tris},
    ray::{Ray, RayHit},
    rt_triangle::RtTriangle,
    triangle::Triangle,
};

/// obvhs' CWBVH node test clamps the entry distance to a hard-coded 1e-4
/// (cwbvh/node.rs EPSILON, ignoring ray.tmin), so use the same t_min for both.
const T_MIN: f32 = 1e-4;
const REPS: usize = 3;
const REPS_FRUSTUM: usize = 2;

// ---------------------------------------------------------------- rng
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        // splitmix64
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^ (z >> 31)
    }
    fn f(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
    fn v3(&mut self) -> Vec3 {
        Vec3::new(self.f(), self.f(), self.f())
    }
    fn unit(&mut self) -> Vec3 {
        let z = 2.0 * self.f() - 1.0;
        let phi = std::f32::consts::TAU * self.f();
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    }
}

fn frame(n: Vec3) -> (Vec3, Vec3) {
    let a = if n.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let t = n.cross(a).normalize();
    (t, n.cross(t))
}

// ---------------------------------------------------------------- scenes
struct Scene {
    name: String,
    tris: Vec<[Vec3; 3]>,
    lo: Vec3,
    hi: Vec3,
    /// Rejects ray origins (inside a sphere).
    blocked: Box<dyn Fn(Vec3) -> bool>,
    /// Preferred side of a surface point (None: either).
    side: Box<dyn Fn(Vec3) -> Option<Vec3>>,
}

fn soup(n: usize, seed: u64) -> Scene {
    let l = 10.0f32;
    // Mean free path ~ l/4: n * area/2 / l^3 = 4/l  =>  area = 8 l^2 / n.
    let area = 8.0 * l * l / n as f32;
    let edge = (2.0 * area).sqrt() * 1.3;
    let mut r = Rng(seed);
    let tris = (0..n)
        .map(|_| {
            let c = r.v3() * l;
            let a = r.unit() * edge * (0.5 + r.f());
            let b = r.unit() * edge * (0.5 + r.f());
            [c, c + a, c + b]
        })
        .collect();
    Scene {
        name: "soup".into(),
        tris,
        lo: Vec3::ZERO,
        hi: Vec3::splat(l),
        blocked: Box::new(|_| false),
        side: Box::new(|_| None),
    }
}

fn quad(out: &mut Vec<[Vec3; 3]>, a: Vec3, b: Vec3, c: Vec3, d: Vec3) {
    out.push([a, b, c]);
    out.push([a, c, d]);
}

fn uv_sphere(out: &mut Vec<[Vec3; 3]>, c: Vec3, r: f32, stacks: usize, slices: usize) {
    let p = |i: usize, j: usize| {
        let th = std::f32::consts::PI * i as f32 / stacks as f32;
        let ph = std::f32::consts::TAU * j as f32 / slices as f32;
        c + r * Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin())
    };
    for i in 0..stacks {
        for j in 0..slices {
            let (a, b, cc, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            if i == 0 {
                out.push([a, b, cc]);
            } else if i == stacks - 1 {
                out.push([a, b, d]);
            } else {
                quad(out, a, b, cc, d);
            }
        }
    }
}

fn room(nx: usize, ny: usize, nz: usize) -> Scene {
    let cell = 2.0f32;
    let hi = Vec3::new(nx as f32, ny as f32, nz as f32) * cell;
    let lo = Vec3::ZERO;
    let mut t = Vec::new();
    let c = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    let (x0, y0, z0, x1, y1, z1) = (lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
    // six inward-facing walls
    quad(&mut t, c(x0, y0, z0), c(x1, y0, z0), c(x1, y0, z1), c(x0, y0, z1));
    quad(&mut t, c(x0, y1, z0), c(x0, y1, z1), c(x1, y1, z1), c(x1, y1, z0));
    quad(&mut t, c(x0, y0, z0), c(x0, y0, z1), c(x0, y1, z1), c(x0, y1, z0));
    quad(&mut t, c(x1, y0, z0), c(x1, y1, z0), c(x1, y1, z1), c(x1, y0, z1));
    quad(&mut t, c(x0, y0, z0), c(x0, y1, z0), c(x1, y1, z0), c(x1, y0, z0));
    quad(&mut t, c(x0, y0, z1), c(x1, y0, z1), c(x1, y1, z1), c(x0, y1, z1));
    let rad = 0.35 * cell;
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                let ctr = (Vec3::new(i as f32, j as f32, k as f32) + 0.5) * cell;
                uv_sphere(&mut t, ctr, rad, 8, 12);
            }
        }
    }
    let n = nx * ny * nz;
    Scene {
        name: format!("room+{n}sph"),
        tris: t,
        lo,
        hi,
        blocked: Box::new(move |p: Vec3| {
            let ctr = ((p / cell).floor() + 0.5) * cell;
            (p - ctr).length() < rad * 1.02
        }),
        side: Box::new(move |p: Vec3| {
            let ctr = ((p / cell).floor() + 0.5) * cell;
            if (p - ctr).length() < rad * 1.01 {
                Some(p - ctr)
            } else {
                Some((lo + hi) * 0.5 - p)
            }
        }),
    }
}

// ---------------------------------------------------------------- rays
struct Rays {
    kind: &'static str,
    o: Vec<Vec3>,
    d: Vec<Vec3>,
}

fn incoherent(s: &Scene, n: usize, seed: u64) -> Rays {
    let mut r = Rng(seed);
    let (mut o, mut d) = (Vec::with_capacity(n), Vec::with_capacity(n));
    while o.len() < n {
        let p = s.lo + r.v3() * (s.hi - s.lo);
        if (s.blocked)(p) {
            continue;
        }
        o.push(p);
        d.push(r.unit());
    }
    Rays { kind: "incoherent", o, d }
}

fn frustum(s: &Scene, points: usize, seed: u64) -> Rays {
    let mut r = Rng(seed);
    // area-weighted triangle sampling
    let mut cdf = Vec::with_capacity(s.tris.len());
    let mut acc = 0.0f64;
    for t in &s.tris {
        acc += (t[1] - t[0]).cross(t[2] - t[0]).length() as f64;
        cdf.push(acc);
    }
    let half = 0.4f32 / 2.0; // cone of 0.4 rad full angle -> 0.2 rad half-angle
    let cos_half = half.cos();
    let (mut o, mut d) = (Vec::new(), Vec::new());
    for _ in 0..points {
        let x = r.f() as f64 * acc;
        let ti = cdf.partition_point(|&c| c < x).min(s.tris.len() - 1);
        let t = s.tris[ti];
        let (mut a, mut b) = (r.f(), r.f());
        if a + b > 1.0 {
            a = 1.0 - a;
            b = 1.0 - b;
        }
        let p = t[0] + a * (t[1] - t[0]) + b * (t[2] - t[0]);
        let mut nrm = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
        if r.f() < 0.5 {
            nrm = -nrm; // either side of the surface (soups are two-sided)
        }
        // room: the side facing the free space (away from a sphere's centre,
        // into the room for walls)
        if let Some(pref) = (s.side)(p) {
            if nrm.dot(pref) < 0.0 {
                nrm = -nrm;
            }
        }
        // central direction within hemisphere, at most pi/2 - half from normal
        let max_th = std::f32::consts::FRAC_PI_2 - half;
        let cz = 1.0 - r.f() * (1.0 - max_th.cos());
        let phi = std::f32::consts::TAU * r.f();
        let sz = (1.0 - cz * cz).sqrt();
        let (tu, tv) = frame(nrm);
        let axis = (tu * (sz * phi.cos()) + tv * (sz * phi.sin()) + nrm * cz).normalize();
        let (au, av) = frame(axis);
        let org = p + nrm * 2e-4;
        // 15x15 stratified jittered samples of the cone's solid angle
        for i in 0..15 {
            for j in 0..15 {
                let u = (i as f32 + r.f()) / 15.0;
                let v = (j as f32 + r.f()) / 15.0;
                let z = 1.0 - u * (1.0 - cos_half);
                let ph = std::f32::consts::TAU * v;
                let sr = (1.0 - z * z).sqrt();
                o.push(org);
                d.push((au * (sr * ph.cos()) + av * (sr * ph.sin()) + axis * z).normalize());
            }
        }
    }
    Rays { kind: "frustum", o, d }
}

// ---------------------------------------------------------------- timing
fn best_of<F: FnMut() -> Vec<f32>>(mut f: F) -> (f64, Vec<f32>) {
    let mut best = f64::INFINITY;
    let mut out = Vec::new();
    for _ in 0..REPS {
        let t = Instant::now();
        out = black_box(f());
        best = best.min(t.elapsed().as_secs_f64());
    }
    (best, out)
}

fn a3(v: Vec3) -> Vec3A {
    vec3a(v.x, v.y, v.z)
}

/// Closest hit with obvhs; returns (t, original triangle index).
#[inline(never)]
fn cw_trace(bvh: &CwBvh, tris: &[RtTriangle], ro: &[Vec3A], rd: &[Vec3A], out: &mut Vec<(f32, u32)>) {
    out.clear();
    for (o, d) in ro.iter().zip(rd) {
        let ray = Ray::new(*o, *d, T_MIN, f32::INFINITY);
        let mut hit = RayHit::none();
        out.push(if bvh.ray_traverse(ray, &mut hit, |ray, id| tris[id].intersect(ray)) {
            (hit.t, bvh.primitive_indices[hit.primitive_id as usize])
        } else {
            (f32::INFINITY, u32::MAX)
        });
    }
}

#[inline(never)]
fn ours_trace(bvh: &accel::Bvh, ro: &[Vec3], rd: &[Vec3], out: &mut Vec<(f32, u32)>) {
    out.clear();
    for (&o, &d) in ro.iter().zip(rd) {
        out.push(bvh.intersect(o, d, T_MIN, f32::INFINITY).map_or((f32::INFINITY, u32::MAX), |h| (h.t, h.id)));
    }
}

fn bad(x: f32, y: f32) -> bool {
    if x.is_infinite() || y.is_infinite() {
        x.is_infinite() != y.is_infinite()
    } else {
        (x - y).abs() > 1e-3 * x.abs().max(y.abs())
    }
}

fn main() {
    let t0 = Instant::now();
    let scenes = vec![
        soup(1400, 1),
        soup(11000, 2),
        soup(100000, 3),
        room(2, 2, 2),
        room(4, 4, 4),
        room(10, 6, 10),
    ];
    println!(
        "{:<13} {:>6} {:<10} {:>5} | {:>6} {:>6} {:>5} | {:>4} {:>4} {:>5} {:>5} | {:>6} {:>6}",
        "scene", "tris", "rays", "Mray", "ours", "obvhs", "ob/us", "mism", "t<1m", "idmis", "hit%", "bld us", "bld ob"
    );
    for (si, s) in scenes.iter().enumerate() {
        if std::env::var("SMALL").is_ok() && s.tris.len() > 2000 {
            continue;
        }
        let ids: Vec<u32> = (0..s.tris.len() as u32).collect();
        // builds (best of REPS)
        let mut b_ours = Duration::MAX;
        let mut ours = None;
        for _ in 0..REPS {
            let t = Instant::now();
            let b = accel::Bvh::build(&s.tris, &ids);
            b_ours = b_ours.min(t.elapsed());
            ours = Some(b);
        }
        let ours = ours.unwrap();
        let otris: Vec<Triangle> = s
            .tris
            .iter()
            .map(|t| Triangle { v0: a3(t[0]), v1: a3(t[1]), v2: a3(t[2]) })
            .collect();
        let mut b_cw = Duration::MAX;
        let mut cw = None;
        for _ in 0..REPS {
            let t = Instant::now();
            let b = build_cwbvh_from_tris(&otris, BvhBuildParams::medium_build(), &mut Duration::default());
            b_cw = b_cw.min(t.elapsed());
            cw = Some(b);
        }
        let cw = cw.unwrap();
        // Reorder triangles to BVH order (as in obvhs' cornell_box_cwbvh example), untimed.
        let cw_rt: Vec<RtTriangle> =
            cw.primitive_indices.iter().map(|&i| RtTriangle::from(&otris[i as usize])).collect();

        for kind in 0..2 {
            let rays = if kind == 0 {
                incoherent(s, 1_000_000, 100 + si as u64)
            } else {
                frustum(s, 20_000, 200 + si as u64)
            };
            let n = rays.o.len();
            let ro: Vec<Vec3A> = rays.o.iter().map(|&v| a3(v)).collect();
            let rd: Vec<Vec3A> = rays.d.iter().map(|&v| a3(v)).collect();

            let (mut r_ours, mut r_cw) = (Vec::with_capacity(n), Vec::with_capacity(n));
            let (mut t_ours, mut t_cw) = (f64::INFINITY, f64::INFINITY);
            let reps = if kind == 0 { REPS } else { REPS_FRUSTUM };
            for _ in 0..reps {
                // interleaved, so background load hits both alike
                let t = Instant::now();
                ours_trace(&ours, &rays.o, &rays.d, &mut r_ours);
                t_ours = t_ours.min(t.elapsed().as_secs_f64());
                black_box(&r_ours);
                let t = Instant::now();
                cw_trace(&cw, &cw_rt, &ro, &rd, &mut r_cw);
                t_cw = t_cw.min(t.elapsed().as_secs_f64());
                black_box(&r_cw);
            }
            let mut mism = 0;
            let mut near = 0;
            let mut idm = 0;
            let mut shown = 0;
            for i in 0..n {
                let ((x, a), (y, b)) = (r_ours[i], r_cw[i]);
                idm += (a != b) as usize;
                if bad(x, y) {
                    mism += 1;
                    near += (x.min(y) < 1e-3) as usize;
                    if std::env::var("DBG").is_ok() && shown < 5 {
                        shown += 1;
                        let bary = |id: u32| -> String {
                            if id == u32::MAX { return "-".into(); }
                            let t = s.tris[id as usize];
                            let f = |v: Vec3| glam30::DVec3::new(v.x as f64, v.y as f64, v.z as f64);
                            let (o, d) = (f(rays.o[i]), f(rays.d[i]));
                            let (v0, e1, e2) = (f(t[0]), f(t[1]) - f(t[0]), f(t[2]) - f(t[0]));
                            let pv = d.cross(e2); let det = e1.dot(pv); let sv = o - v0;
                            let u = sv.dot(pv) / det; let q = sv.cross(e1); let v = d.dot(q) / det;
                            format!("f64 u={u:.2e} v={v:.2e} w={:.2e} t={:.6}", 1.0 - u - v, e2.dot(q) / det)
                        };
                        eprintln!("  ray {i}: ours t={x} id={a} [{}]  obvhs t={y} id={b} [{}]", bary(a), bary(b));
                    }
                }
            }
            let hits = r_ours.iter().filter(|h| h.0.is_finite()).count();
            let m = |t: f64| n as f64 / t / 1e6;
            println!(
                "{:<13} {:>6} {:<10} {:>5.2} | {:>6.2} {:>6.2} {:>5.2} | {:>4} {:>4} {:>5} {:>5.1} | {:>6.1} {:>6.1}",
                s.name,
                s.tris.len(),
                rays.kind,
                n as f64 / 1e6,
                m(t_ours),
                m(t_cw),
                m(t_cw) / m(t_ours),
                mism,
                near,
                idm,
                100.0 * hits as f64 / n as f64,
                b_ours.as_secs_f64() * 1e3,
                b_cw.as_secs_f64() * 1e3,
            );
        }
    }
    eprintln!("total {:.1}s", t0.elapsed().as_secs_f64());
}
