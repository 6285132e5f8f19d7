//! The first bounce of the lights that are not polygons (the sun, point
//! and spot lights) by shadow rays, for both preprocesses: at a point
//! (the ray-cast receivers, and the ray-cast shooters' stratified points,
//! `raycast::transport`), and as the mean over an element (hemi-cube
//! elements) by stratified points.
//!
//! Shadow rays pass thin filter sheets the preprocess follows as windows,
//! weighted by their transmittance ([`Tracer::transmittance`]); every
//! other surface blocks. The sky is not here: the hemi-cube finds it in
//! its empty pixels, the ray-cast preprocess in its rays that escape.

use rayon::prelude::*;

use super::tracer::{stream, Tracer};
use crate::base::color::Rgb;
use crate::base::math::{HashStream, Vec3};
use crate::mesh::Mesh;
use crate::scene::light::Lights;
use crate::scene::settings::Settings;

/// Points per element where the hemi-cube preprocess shoots shadow rays to
/// the sun and the point lights (a 4 x 4 stratified grid): the element's
/// value is its mean irradiance, so a shadow edge across it is partial.
pub const ELEMENT_SHADOW_POINTS: u32 = 16;

/// Irradiance per kind of source at one place (W m^-2).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DirectLight {
    pub sky: Rgb,
    pub sun: Rgb,
    pub points: Rgb,
}

impl DirectLight {
    pub fn total(&self) -> Rgb {
        self.sky + self.sun + self.points
    }
}

/// Sun and point-light irradiance at `p` (unit normal `n`), one shadow
/// ray to each sun (a direction in its disc from `rng`) and each point
/// light: `(sun, points)`.
pub(super) fn at_point(
    tracer: &Tracer,
    lights: &Lights,
    p: Vec3,
    n: Vec3,
    rng: &mut HashStream,
) -> (Rgb, Rgb) {
    (
        suns_at(tracer, lights, p, n, rng),
        points_at(tracer, lights, p, n),
    )
}

/// The suns' irradiance at `p`: one shadow ray each, towards a direction
/// in its disc from `rng`.
pub(super) fn suns_at(
    tracer: &Tracer,
    lights: &Lights,
    p: Vec3,
    n: Vec3,
    rng: &mut HashStream,
) -> Rgb {
    let o = p + n * tracer.eps;
    let mut sun = Rgb::BLACK;
    for s in &lights.suns {
        let (u, v) = (rng.uniform(), rng.uniform());
        let d = s.sample_direction(u, v);
        let cos = n.dot(d);
        if cos > 0.0 {
            let t = tracer.transmittance(o, d, f32::INFINITY);
            if !t.is_black() {
                sun += s.irradiance * t * cos;
            }
        }
    }
    sun
}

/// The point lights' irradiance at `p`, `I(d) cos / r^2` by one shadow
/// ray each.
pub(super) fn points_at(tracer: &Tracer, lights: &Lights, p: Vec3, n: Vec3) -> Rgb {
    let o = p + n * tracer.eps;
    let mut points = Rgb::BLACK;
    for l in &lights.points {
        if let Some((h, w)) = l.irradiance_at(p, n) {
            let w = w - n * tracer.eps;
            let dist = w.length();
            let t = tracer.transmittance(o, w / dist, dist * (1.0 - 1e-4));
            if !t.is_black() {
                points += h * t;
            }
        }
    }
    points
}

/// Mean sun and point-light irradiance over element `e`, by `k` points
/// at the centres of a `sqrt(k) x sqrt(k)` grid over it (a midpoint rule:
/// smooth light such as a point light's falloff is integrated to second
/// order; a shadow edge across the element gives a partial value), each
/// point weighted by the area it stands for. `rng` picks directions in a
/// sun's disc.
pub(super) fn over_element(
    tracer: &Tracer,
    lights: &Lights,
    e: usize,
    k: u32,
    rng: &mut HashStream,
) -> (Rgb, Rgb) {
    let n = tracer.mesh.surface_of(e).normal;
    let (c, corners) = tracer.mesh.element_corners(e);
    let side = ((k as f32).sqrt() as u32).max(1);
    let (mut sun, mut points, mut weights) = (Rgb::BLACK, Rgb::BLACK, 0.0);
    for i in 0..side * side {
        let a = ((i % side) as f32 + 0.5) / side as f32;
        let b = ((i / side) as f32 + 0.5) / side as f32;
        let (p, w) = if corners == 3 {
            // The square-root map is area-uniform.
            let s = a.sqrt();
            (
                c[0] * (1.0 - s) + c[1] * (s * (1.0 - b)) + c[2] * (s * b),
                1.0,
            )
        } else {
            // Bilinear, weighted by its Jacobian.
            let p = (c[0] * (1.0 - a) + c[1] * a) * (1.0 - b) + (c[3] * (1.0 - a) + c[2] * a) * b;
            let du = (c[1] - c[0]) * (1.0 - b) + (c[2] - c[3]) * b;
            let dv = (c[3] - c[0]) * (1.0 - a) + (c[2] - c[1]) * a;
            (p, du.cross(dv).length())
        };
        let (s, q) = at_point(tracer, lights, p, n, rng);
        sun += s * w;
        points += q * w;
        weights += w;
    }
    let w = 1.0 / weights.max(f32::MIN_POSITIVE);
    (sun * w, points * w)
}

/// The hemi-cube preprocess's direct light from the mesh's suns and point
/// lights: per element, its mean irradiance ([`ELEMENT_SHADOW_POINTS`]
/// shadow points each, [`over_element`]), on all cores, deterministic. `sky` is each
/// element's sky irradiance from its hemi-cube (empty: none). Empty when
/// the mesh has no such lights and no sky.
pub fn element_direct_light(mesh: &Mesh, settings: &Settings, sky: &[Rgb]) -> Vec<DirectLight> {
    let lights = mesh.lights();
    let n = mesh.elements().len();
    if lights.suns.is_empty() && lights.points.is_empty() {
        if sky.is_empty() {
            return Vec::new();
        }
        return sky
            .iter()
            .map(|&s| DirectLight {
                sky: s,
                ..Default::default()
            })
            .collect();
    }
    let tracer = Tracer::new(mesh, settings);
    let seed = settings.hemicube.seed;
    (0..n)
        .into_par_iter()
        .with_min_len(64)
        .map(|e| {
            let mut rng = stream(seed, 0x5a7, e as u64);
            let (sun, points) = over_element(&tracer, lights, e, ELEMENT_SHADOW_POINTS, &mut rng);
            DirectLight {
                sky: sky.get(e).copied().unwrap_or(Rgb::BLACK),
                sun,
                points,
            }
        })
        .collect()
}
