//! The first bounce of the light sources (suns, point and spot lights,
//! any [`Light`]) by shadow rays through the light interface alone, for
//! both preprocesses: at a point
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
use crate::scene::light::{Light, LightSample, Lights};
use crate::scene::settings::Settings;

/// Points per element where the hemi-cube preprocess shoots shadow rays to
/// the light sources (a 4 x 4 stratified grid): the element's
/// value is its mean irradiance, so a shadow edge across it is partial.
pub const ELEMENT_SHADOW_POINTS: u32 = 16;

/// Irradiance at one place by how it arrives (W m^-2): from the sky (the
/// hemi-cube's empty pixels) and from the light sources (shadow rays).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DirectLight {
    pub sky: Rgb,
    pub sources: Rgb,
}

impl DirectLight {
    pub fn total(&self) -> Rgb {
        self.sky + self.sources
    }
}

/// Shadow rays per point towards an extended source (a disc sun's
/// penumbrae) where a receiver's value is final (the ray-cast vertices);
/// a delta source needs one.
pub const EXTENDED_SOURCE_RAYS: u32 = 16;

/// What one light sample taken at `p` gives the surface there (unit
/// normal `n`): `E cos` where a shadow ray from `eps` off the surface
/// reaches the light through the filters the preprocess follows
/// ([`Tracer::transmittance`]). The light is sampled at the surface point
/// itself, so the inverse square law is the surface's.
fn shadowed(tracer: &Tracer, p: Vec3, n: Vec3, s: LightSample) -> Rgb {
    let cos = n.dot(s.direction);
    if cos <= 0.0 {
        return Rgb::BLACK;
    }
    let t = tracer.transmittance(p + n * tracer.eps, s.direction, s.distance);
    if t.is_black() {
        return Rgb::BLACK;
    }
    s.irradiance * t * cos
}

/// The light sources' irradiance at `p` (unit normal `n`): one shadow ray
/// to each (directions in a sun's disc from `rng`).
pub(super) fn at_point(
    tracer: &Tracer,
    lights: &Lights,
    p: Vec3,
    n: Vec3,
    rng: &mut HashStream,
) -> Rgb {
    mean_irradiance(tracer, lights, p, n, rng, |_| 1)
}

/// The light sources' irradiance at `p` (unit normal `n`) where the value
/// is final (a ray-cast receiver): the mean of [`EXTENDED_SOURCE_RAYS`]
/// shadow rays to an extended source, one to a delta one
/// ([`rays_per_receiver`]).
pub(super) fn at_receiver(
    tracer: &Tracer,
    lights: &Lights,
    p: Vec3,
    n: Vec3,
    rng: &mut HashStream,
) -> Rgb {
    mean_irradiance(tracer, lights, p, n, rng, rays_per_receiver)
}

/// The sum over the sources of each one's mean of `rays(light)` shadowed
/// samples at `p`, in the sources' order (so estimators stay seeded by
/// point and light).
fn mean_irradiance(
    tracer: &Tracer,
    lights: &Lights,
    p: Vec3,
    n: Vec3,
    rng: &mut HashStream,
    rays: fn(&dyn Light) -> u32,
) -> Rgb {
    let mut h = Rgb::BLACK;
    for light in lights.sources() {
        let k = rays(light.as_ref());
        let mut sum = Rgb::BLACK;
        for _ in 0..k {
            if let Some(s) = light.sample(p, &mut || (rng.uniform(), rng.uniform())) {
                sum += shadowed(tracer, p, n, s);
            }
        }
        h += sum * (1.0 / k as f32);
    }
    h
}

/// Shadow rays [`at_receiver`] casts towards `light`.
pub(super) fn rays_per_receiver(light: &dyn Light) -> u32 {
    if light.is_extended() {
        EXTENDED_SOURCE_RAYS
    } else {
        1
    }
}

/// Mean light-source irradiance over element `e`, by `k` points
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
) -> Rgb {
    let n = tracer.mesh.surface_of(e).normal;
    let (c, corners) = tracer.mesh.element_corners(e);
    let side = ((k as f32).sqrt() as u32).max(1);
    let (mut h, mut weights) = (Rgb::BLACK, 0.0);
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
        h += at_point(tracer, lights, p, n, rng) * w;
        weights += w;
    }
    h * (1.0 / weights.max(f32::MIN_POSITIVE))
}

/// The hemi-cube preprocess's direct light from the mesh's light sources: per element, its mean irradiance ([`ELEMENT_SHADOW_POINTS`]
/// shadow points each, [`over_element`]), on all cores, deterministic. `sky` is each
/// element's sky irradiance from its hemi-cube (empty: none). Empty when
/// the mesh has no sources and no sky.
pub fn element_direct_light(mesh: &Mesh, settings: &Settings, sky: &[Rgb]) -> Vec<DirectLight> {
    let lights = mesh.lights();
    let n = mesh.elements().len();
    if lights.sources().is_empty() {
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
            DirectLight {
                sky: sky.get(e).copied().unwrap_or(Rgb::BLACK),
                sources: over_element(&tracer, lights, e, ELEMENT_SHADOW_POINTS, &mut rng),
            }
        })
        .collect()
}
