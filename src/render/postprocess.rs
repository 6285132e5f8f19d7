//! Pass 2, the postprocess: the view-dependent image of a [`Solution`]
//! (the paper's section 3.2).
//!
//! For each image sample the visible element is found by z-buffering the
//! mesh at the supersampled resolution (the [`crate::visibility::raster`] item
//! buffer, drawn in horizontal bands in parallel, each band drawing only the
//! elements the [`Bvh`] culls to its frustum); its diffuse intensity is the
//! Gouraud (bilinear on quads, barycentric on triangles) interpolation of
//! the vertex radiosities, shown as radiance L = B / pi. Emitters are part of
//! B (B = E + rho H), so they show their emitted radiance. A textured
//! element shows its interpolated irradiance times the texel's reflectance
//! at full resolution ([`crate::mesh::Mesh::textured_radiosity`]), for
//! primary samples and frustum rays alike.
//!
//! Where the surface is specular, the specular intensity is added by
//! reflection and transmission frusta (`postprocess/specular.rs`): low-resolution views
//! along the mirror and refracted directions whose pixels are weighted by a
//! precomputed table of the lobe ([`crate::scene::lobe`]), recursively. The frusta
//! are ray cast through exactly their pixel centres with the same BVH (the
//! same point sampling as z-buffering them, at a cost that grows with the
//! log of the scene size).
//!
//! Pixels whose samples see both an emitter and something else are rendered
//! again at `edge_spp`: a pixel's true value exceeds 1 as soon as a few
//! percent of it sees the light, so clamped-error metrics and the eye are
//! dominated by those outline pixels.
//!
//! A sample or frustum ray that meets no surface sees the sky
//! ([`crate::scene::light::Sky`]) in its direction, so mirrors and glossy surfaces
//! reflect it and windows show it; pixels whose samples see both the
//! (non-black) sky and a surface are refined at `edge_spp` too (themselves
//! only: the sky is large, so the emitters' dilation to the neighbours is
//! not needed). Suns and point lights are delta lights: not seen directly,
//! nor in ideal mirrors; glossy lobes show them (`specular::glint`).
//!
//! The backs of one-sided surfaces are black (seen from inside, a
//! transmitting solid still shows what its frusta see); the back of a
//! two-sided pair is its twin.

//!
//! This file holds the driver and what every part shares (the display
//! elements, the BVH, a ray's shading); the parts live in their own files:
//! `primary` (the camera's z-buffered samples), `display` (Gouraud
//! interpolation), `edges` (outline refinement) and `specular` (the
//! frusta).

mod direct;
mod display;
mod edges;
mod gather;
mod irradiance;
mod primary;
mod specular;

pub use gather::{GatherHit, GatherRay};

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;
use std::time::Instant;

use crate::base::color::Rgb;
use crate::base::error::{Error, Result};
use crate::base::image::Image;
use crate::base::math::Vec3;
use crate::base::progress::Progress;
use crate::mesh::NO_TWIN;
use crate::scene::camera::Camera;
use crate::scene::settings::{grid_side, DirectLighting, RenderSettings};
use crate::solution::Solution;
use crate::visibility::accel::Bvh;

use crate::render::direct::DirectLights;
use display::DisplayElement;
pub use irradiance::{IrradianceSettings, KD_MIN};
use primary::{Primary, Shading};
use specular::Specular;

/// How the render went.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RenderReport {
    pub width: u32,
    pub height: u32,
    pub spp: u32,
    /// Pixels re-rendered at `edge_spp` because they straddle an emitter's
    /// outline.
    pub refined_pixels: usize,
    pub edge_spp: u32,
    /// Reflection and transmission frusta gathered (ideal mirrors: one ray).
    pub frusta: u64,
    /// Rays cast for them.
    pub frustum_rays: u64,
    /// Seconds spent in the specular part, summed over threads.
    pub specular_seconds: f64,
    pub seconds: f64,
}

/// Renders the solution as seen by `camera`: diffuse, plus the specular
/// postprocess where the scene has specular materials.
pub fn render(
    solution: &Solution,
    camera: &Camera,
    settings: &RenderSettings,
    progress: &dyn Progress,
) -> Result<(Image, RenderReport)> {
    Postprocess::new(solution, settings)?.render(camera, progress)
}

/// The postprocess of one solution: display elements, the ray-casting
/// hierarchy and the frustum weight tables, built once and shared by every
/// view and thread.
pub struct Postprocess<'a> {
    solution: &'a Solution,
    settings: RenderSettings,
    elements: Vec<DisplayElement>,
    /// Over the elements of front surfaces (a two-sided pair's back is its
    /// front's twin); built on first use, so a diffuse-only frame, which
    /// needs no rays, does not wait for it ([`Postprocess::bvh`]).
    bvh: OnceLock<Bvh>,
    specular: Specular,
    /// Elements left out of primary visibility.
    hidden: Vec<bool>,
    /// With `direct = "pixel"` and a solution that kept its direct light
    /// apart: the emitting polygons each sample's shadow rays aim at, and
    /// the vertex radiosities without their and the light sources' direct
    /// light (`direct`).
    pixel_direct: Option<(DirectLights, &'a [Rgb])>,
    eps: f32,
    frusta: AtomicU64,
    frustum_rays: AtomicU64,
    specular_nanos: AtomicU64,
}

impl std::fmt::Debug for Postprocess<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Postprocess")
            .field("elements", &self.elements.len())
            .field("settings", &self.settings)
            .finish()
    }
}

impl<'a> Postprocess<'a> {
    /// Prepares the postprocess: validates the settings, builds the BVH,
    /// loads translucency maps (errors name the file) and builds the weight
    /// tables of every spread and resolution the scene needs.
    pub fn new(solution: &'a Solution, settings: &RenderSettings) -> Result<Postprocess<'a>> {
        settings.validate()?;
        let mesh = solution.mesh();
        let elements: Vec<DisplayElement> = (0..mesh.elements().len())
            .map(|e| DisplayElement::new(mesh, e))
            .collect();
        let specular = Specular::new(mesh, settings)?;
        let pixel_direct = match (settings.direct, solution.direct_split()) {
            (DirectLighting::Pixel, Some(split)) => Some((
                DirectLights::new(mesh, split),
                split.vertex_radiosity.as_slice(),
            )),
            _ => None,
        };
        Ok(Postprocess {
            solution,
            settings: *settings,
            pixel_direct,
            hidden: vec![false; elements.len()],
            elements,
            bvh: OnceLock::new(),
            specular,
            eps: mesh.diagonal() * 1e-5,
            frusta: AtomicU64::new(0),
            frustum_rays: AtomicU64::new(0),
            specular_nanos: AtomicU64::new(0),
        })
    }

    /// Leaves the named objects out of primary visibility (a cut-away view:
    /// they still light the scene and show in reflections). Unknown names
    /// are an error.
    pub fn hide_objects(&mut self, names: &[&str]) -> Result<()> {
        let mesh = self.solution.mesh();
        for name in names {
            let Some(id) = mesh.object_names().iter().position(|n| n == name) else {
                return Err(Error::setting(
                    "hide",
                    name,
                    "names no object of the scene (see `twopass info`)",
                ));
            };
            for e in 0..self.elements.len() {
                if mesh.surface_of(e).object.0 as usize == id {
                    self.hidden[e] = true;
                }
            }
        }
        Ok(())
    }

    /// The ray-casting hierarchy over the front surfaces' triangles, built
    /// the first time a ray or a frustum needs it.
    fn bvh(&self) -> &Bvh {
        self.bvh.get_or_init(|| {
            let (tris, corners) = self.solution.mesh().front_triangles();
            let ids: Vec<u32> = corners.iter().map(|&(e, _)| e).collect();
            Bvh::build(&tris, &ids)
        })
    }

    /// Radiance arriving at `origin` along `dir` (any length): what a
    /// frustum pixel or an ideal-mirror ray sees, with the specular part of
    /// what it sees after `bounces` earlier specular bounces; `key` seeds the
    /// rotations of the frusta further down.
    pub fn incoming(&self, origin: Vec3, dir: Vec3, bounces: u32, key: u64) -> Rgb {
        self.trace(origin, dir.normalize(), bounces, key)
    }

    /// [`Postprocess::incoming`] for a unit `dir`.
    fn trace(&self, origin: Vec3, dir: Vec3, bounces: u32, key: u64) -> Rgb {
        self.trace_with(origin, dir, bounces, key, false)
    }

    /// [`Postprocess::trace`]; `sharp`: the hit's direct light by a shadow
    /// ray there ([`Postprocess::shade`]).
    fn trace_with(&self, origin: Vec3, dir: Vec3, bounces: u32, key: u64, sharp: bool) -> Rgb {
        match self.bvh().intersect(origin, dir, 0.0, f32::INFINITY) {
            Some(hit) => self.shade_hit(hit.id, origin + dir * hit.t, dir, bounces, key, sharp),
            None => self.sky(dir),
        }
    }

    /// What a ray that meets no surface brings back along unit `dir`
    /// ([`crate::scene::light::Lights::escaped_radiance`]: the sky's
    /// radiance, black without one).
    fn sky(&self, dir: Vec3) -> Rgb {
        self.solution.mesh().lights().escaped_radiance(dir)
    }

    /// What a ray along unit `dir` brings back from front-surface element
    /// `e`, met at `p` on either side.
    fn shade_hit(&self, e: u32, p: Vec3, dir: Vec3, bounces: u32, key: u64, sharp: bool) -> Rgb {
        let el = &self.elements[e as usize];
        if el.normal.dot(dir) < 0.0 {
            self.shade(e, p, dir, bounces, key, false, sharp)
        } else if el.twin != NO_TWIN {
            self.shade(el.twin, p, dir, bounces, key, false, sharp)
        } else {
            // Inside a one-sided solid: no diffuse unknown on this side.
            self.shade(e, p, dir, bounces, key, true, sharp)
        }
    }

    /// Diffuse (with emission) plus specular radiance leaving element `e` at
    /// `p` towards `-dir`. `sharp` (an ideal mirror's or clear pane's ray,
    /// one per image sample): with direct light at the pixel, the rest of
    /// the solution plus one direct-light estimate at `p`, so a mirror
    /// shows the room as the camera sees it; a glossy frustum's pixels,
    /// averaged by the lobe, take the whole interpolated solution.
    #[allow(clippy::too_many_arguments)]
    fn shade(
        &self,
        e: u32,
        p: Vec3,
        dir: Vec3,
        bounces: u32,
        key: u64,
        inside: bool,
        sharp: bool,
    ) -> Rgb {
        let el = &self.elements[e as usize];
        let w = Self::weights(el, p);
        let mut l = if inside {
            Rgb::BLACK
        } else if sharp && self.pixel_direct.is_some() {
            let plan = direct::DirectPlan::new(1, 1, key);
            let mut tally = crate::render::direct::Tally::default();
            let d = self.direct_radiance(e, el, p, &w, &plan, 0, &mut tally);
            self.diffuse_rest_with(e, el, &w) + d.map(|c| c.max(0.0))
        } else {
            self.diffuse_with(e, el, &w)
        };
        if bounces < self.settings.specular_depth && self.specular.is_specular(el.material) {
            l += self.specular_with(e, p, dir, bounces, key, inside, &w);
        }
        l
    }

    /// Renders the view `camera`.
    pub fn render(
        &self,
        camera: &Camera,
        progress: &dyn Progress,
    ) -> Result<(Image, RenderReport)> {
        self.render_showing(camera, progress, Shading::Radiance)
    }

    /// The irradiance H (W m^-2 per band) on the surface seen at each
    /// pixel of `camera`, as Radiance's `rpict -i`: the same primary
    /// samples, outline refinement and per-pixel direct light as
    /// [`Postprocess::render`], each sample showing the irradiance of its
    /// visible point (`irradiance`: the direct light by shadow rays plus
    /// `(B_rest - E) / kd`, the gather on black surfaces) instead of the
    /// radiance leaving it; no specular part (H does not depend on it).
    /// A pixel is the mean over its samples that see the front of a
    /// surface; one that sees none (only the sky, or backs of one-sided
    /// surfaces) is NaN in every band: no surface, no value.
    pub fn render_irradiance(
        &self,
        camera: &Camera,
        progress: &dyn Progress,
    ) -> Result<(Image, RenderReport)> {
        self.render_showing(camera, progress, Shading::Irradiance)
    }

    fn render_showing(
        &self,
        camera: &Camera,
        progress: &dyn Progress,
        shading: Shading,
    ) -> Result<(Image, RenderReport)> {
        camera.validate(&crate::base::error::Location::file(""))?;
        let t0 = Instant::now();
        self.frusta.store(0, Ordering::Relaxed);
        self.frustum_rays.store(0, Ordering::Relaxed);
        self.specular_nanos.store(0, Ordering::Relaxed);
        let view = camera.view();
        let primary = Primary::new(self, view).showing(shading);
        let settings = &self.settings;
        let s = grid_side(settings.spp).unwrap_or(1);
        let (w, h) = (camera.width, camera.height);
        let (mut image, coverage) = primary.first_pass(s, progress);
        let refine = edges::outline_pixels(&coverage, w, h);
        // Pass 2: emitter outlines at edge_spp.
        let es = if settings.edge_spp > settings.spp {
            grid_side(settings.edge_spp).unwrap_or(0)
        } else {
            0
        };
        if es > 0 && !refine.is_empty() {
            edges::refine(&primary, &mut image, &refine, es);
        }
        let report = RenderReport {
            width: w,
            height: h,
            spp: settings.spp,
            refined_pixels: if es > 0 { refine.len() } else { 0 },
            edge_spp: if es > 0 { settings.edge_spp } else { 0 },
            frusta: self.frusta.load(Ordering::Relaxed),
            frustum_rays: self.frustum_rays.load(Ordering::Relaxed),
            specular_seconds: self.specular_nanos.load(Ordering::Relaxed) as f64 * 1e-9,
            seconds: t0.elapsed().as_secs_f64(),
        };
        Ok((image, report))
    }

    /// The diffuse-only image of the view `camera`, for previews and the
    /// walkthrough: at each pixel centre (one sample, no outline
    /// refinement) the Gouraud-interpolated radiance B / pi of the visible
    /// element ([`Postprocess::diffuse_with`]; textured elements their
    /// irradiance times the texel), the sky where no surface is seen, black
    /// on the back of a one-sided surface; no specular part, whatever the
    /// settings. It is what a rasteriser of the baked mesh (the vertex
    /// radiosities as vertex colours) draws, sampled at pixel centres: the
    /// samples of [`Postprocess::render`] at `spp = 1`, `edge_spp = 0` and
    /// `specular_depth = 0` (up to the rounding of the band windows), but
    /// drawn without the BVH, which this never builds.
    pub fn render_diffuse(&self, camera: &Camera) -> Result<Image> {
        camera.validate(&crate::base::error::Location::file(""))?;
        Ok(Primary::new(self, camera.view()).diffuse_pass())
    }
}
