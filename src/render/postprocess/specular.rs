//! The specular part of the postprocess: reflection and transmission
//! frusta (the paper's sections 3.21-3.23).
//!
//! A frustum stands at the surface point around the mirror (or refracted)
//! direction; its full apex angle is the material's spread and its n x n
//! pixels are ray cast through their centres. The specular intensity is
//! k x sum_ij W_ij I_in(ij), W the [`WeightTable`] of the lobe, I_in what a
//! pixel sees: Gouraud diffuse + emission + that surface's own specular
//! intensity, recursively to `specular_depth` bounces (resolution
//! `frustum[0]` on the first, `frustum[1]` after). Spread 0 is an ideal
//! mirror: one ray along the mirror direction, no table.
//!
//! Each frustum is turned about its axis by a random angle from the image
//! pixel's key (the paper's antialiasing); rays of a frustum that leave on
//! the wrong side of the surface (below it for reflection, above it for
//! transmission) are blocked by the surface itself and bring nothing; the
//! path tracer does the same.
//!
//! Transmission: Snell's law with the material's index (entering from the
//! front, leaving from inside a one-sided solid); total internal reflection
//! sends the transmitted share along the mirror direction. Dielectrics
//! split ks / tf by the Fresnel reflectance, thin sheets keep the direction
//! and use the thin-slab reflectance 2r / (1 + r). A translucency map
//! ([`SpreadMap`]) sets the transmission spread per point, from a few
//! quantised levels whose tables are built up front.

use std::collections::HashMap;
use std::sync::atomic::Ordering;
use std::time::Instant;

use super::{DisplayElement, Postprocess};
use crate::base::color::Rgb;
use crate::base::error::Result;
use crate::base::math::{hash_u64, hash_unit, Frame, Vec3};
use crate::mesh::Mesh;
use crate::scene::lobe::{Lobe, SpecularSplit, WeightTable};
use crate::scene::material::{Material, SpreadMap};
use crate::scene::settings::{FrustumVisibility, RenderSettings};
use crate::visibility::raster::{self, ItemBuffer, Window, NO_ITEM};
use glam::Vec4;

/// What the postprocess needs of each material's specular terms.
#[derive(Debug, Clone, Copy, Default)]
struct Kind {
    specular: bool,
    /// Needs frusta (a lobe wider than an ideal mirror somewhere).
    glossy: bool,
}

/// Per-material specular data and the weight tables, shared read-only by
/// every thread.
#[derive(Debug)]
pub(super) struct Specular {
    kinds: Vec<Kind>,
    maps: Vec<Option<SpreadMap>>,
    /// Keyed by (spread bits, resolution).
    tables: HashMap<(u32, u32), WeightTable>,
    frustum: [u32; 2],
    rotate: bool,
}

impl Specular {
    pub(super) fn new(mesh: &Mesh, settings: &RenderSettings) -> Result<Specular> {
        let mut kinds = Vec::new();
        let mut maps = Vec::new();
        let mut spreads = Vec::new();
        for m in mesh.materials() {
            let map = m.tspread_map.as_ref().map(SpreadMap::load).transpose()?;
            let reflects = !m.ks.is_black();
            let transmits = !m.tf.is_black();
            let mut glossy = false;
            if reflects {
                spreads.push(m.spread);
                glossy |= Lobe::new(m.spread).is_some();
            }
            if transmits {
                match &map {
                    Some(map) => {
                        spreads.extend(map.levels());
                        glossy = true;
                    }
                    None => {
                        spreads.push(m.tspread);
                        glossy |= Lobe::new(m.tspread).is_some();
                    }
                }
            }
            kinds.push(Kind {
                specular: reflects || transmits,
                glossy,
            });
            maps.push(map);
        }
        let mut tables = HashMap::new();
        for spread in spreads {
            let Some(lobe) = Lobe::new(spread) else {
                continue;
            };
            for res in settings.frustum {
                tables
                    .entry((spread.to_bits(), res))
                    .or_insert_with(|| WeightTable::new(lobe, res));
            }
        }
        Ok(Specular {
            kinds,
            maps,
            tables,
            frustum: settings.frustum,
            rotate: settings.rotate_frusta,
        })
    }

    pub(super) fn is_specular(&self, material: u32) -> bool {
        self.kinds[material as usize].specular
    }

    pub(super) fn is_glossy(&self, material: u32) -> bool {
        self.kinds[material as usize].glossy
    }

    /// The transmission spread of `m` at `p` on `el`'s surface.
    fn tspread(&self, mesh: &Mesh, el: &DisplayElement, m: &Material, p: Vec3) -> f32 {
        let Some(map) = &self.maps[el.material as usize] else {
            return m.tspread;
        };
        let s = &mesh.surfaces()[el.surface as usize];
        let front = if s.is_back { -s.normal } else { s.normal };
        map.spread_at(s.point, front, p)
    }

    /// The table for `spread` at the resolution of bounce `bounces`; `None`
    /// for an ideal mirror.
    fn table(&self, spread: f32, bounces: u32) -> Option<std::borrow::Cow<'_, WeightTable>> {
        if spread == 0.0 {
            return None;
        }
        let res = self.frustum[(bounces as usize).min(1)];
        match self.tables.get(&(spread.to_bits(), res)) {
            Some(t) => Some(std::borrow::Cow::Borrowed(t)),
            // Spreads too small to resolve (ideal mirrors), or none of the
            // scene's own (those are all built up front).
            None => {
                Lobe::new(spread).map(|lobe| std::borrow::Cow::Owned(WeightTable::new(lobe, res)))
            }
        }
    }
}

impl Postprocess<'_> {
    /// The specular radiance leaving element `e` at `p` towards `-d` (`d`
    /// unit, towards the surface), after `bounces` specular bounces; `w` the
    /// Gouraud weights of `p`;
    /// `inside`: the ray meets a one-sided solid from within.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn specular_with(
        &self,
        e: u32,
        p: Vec3,
        d: Vec3,
        bounces: u32,
        key: u64,
        inside: bool,
        w: &[f32; 4],
    ) -> Rgb {
        let t0 = (bounces == 0).then(Instant::now);
        let el = &self.elements[e as usize];
        let mesh = self.solution.mesh();
        let m = &mesh.materials()[el.material as usize];
        let ng = if inside { -el.normal } else { el.normal };
        let ns = self.shading_normal(el, w);
        let split = SpecularSplit::new(m, d, ng, if inside { -ns } else { ns }, inside);
        let mut out = Rgb::BLACK;
        if !split.reflect.is_black() {
            out += split.reflect * self.gather(p, ng, split.reflected, 1.0, m.spread, bounces, key);
            out += split.reflect * self.glint(p, ng, split.reflected, 1.0, m.spread);
        }
        if !split.transmit.is_black() {
            let spread = self.specular.tspread(mesh, el, m, p);
            let side = if split.transmits_through { -1.0 } else { 1.0 };
            out += split.transmit
                * self.gather(
                    p,
                    ng,
                    split.transmitted,
                    side,
                    spread,
                    bounces,
                    hash_u64(key ^ 0x7f4a_7c15),
                );
            out += split.transmit * self.glint(p, ng, split.transmitted, side, spread);
        }
        if let Some(t0) = t0 {
            self.specular_nanos
                .fetch_add(t0.elapsed().as_nanos() as u64, Ordering::Relaxed);
        }
        out
    }

    /// The light sources seen through the lobe of `spread` about
    /// `axis` at `p`, on `side` of `ng` (as [`Postprocess::gather`]): each
    /// light's irradiance times the lobe's density towards it, where a
    /// shadow ray reaches it ([`Postprocess::transmittance`]: through
    /// window panes). A frustum's pixels cannot see a delta light,
    /// so this is its share of the lobe integral (the path tracer adds the
    /// same); an ideal mirror (no lobe) sees none. A disc sun counts as a
    /// point sun here. The lights are sampled from `p` itself, the shadow
    /// rays leave from the offset origin (a point light's direction from
    /// the offset point would be off by up to `eps / r`, percents in a
    /// narrow lobe: issue 22, `tests/punctual_refs.rs`).
    fn glint(&self, p: Vec3, ng: Vec3, axis: Vec3, side: f32, spread: f32) -> Rgb {
        let lights = self.solution.mesh().lights();
        if lights.sources().is_empty() {
            return Rgb::BLACK;
        }
        let Some(lobe) = Lobe::new(spread) else {
            return Rgb::BLACK;
        };
        let origin = p + ng * (self.eps * side);
        let axis = axis.normalize();
        let mut sum = Rgb::BLACK;
        // (0, 0) is the disc's centre: a disc sun counts as a point sun.
        for l in lights.sample_all(p, &mut || (0.0, 0.0)) {
            let pdf = lobe.pdf(l.direction.dot(axis) as f64) as f32;
            if pdf > 0.0 && l.direction.dot(ng) * side > 0.0 {
                sum += l.irradiance * self.transmittance(origin, l.direction, l.distance) * pdf;
            }
        }
        sum
    }

    /// The share of a light's radiance reaching `o` along unit `d` from up
    /// to `t_max` away ([`crate::visibility::accel::Bvh::transmittance`]):
    /// black behind an opaque surface, through thin clear sheets (`thin`,
    /// transmission spread 0, no translucency map) their specular
    /// transmittance at that angle ([`Material::pane_transmittance`]); the
    /// path tracer's shadow rays do the same.
    pub(super) fn transmittance(&self, o: Vec3, d: Vec3, t_max: f32) -> Rgb {
        let materials = self.solution.mesh().materials();
        self.bvh().transmittance(o, d, t_max, self.eps, |hit| {
            let el = &self.elements[hit.id as usize];
            materials[el.material as usize].pane_transmittance(d, el.normal)
        })
    }

    /// Radiance gathered at `p` by a frustum of `spread` about `axis` (one
    /// ray for an ideal mirror), leaving on `side` (+1 the side of `ng`, -1
    /// the other).
    #[allow(clippy::too_many_arguments)]
    fn gather(
        &self,
        p: Vec3,
        ng: Vec3,
        axis: Vec3,
        side: f32,
        spread: f32,
        bounces: u32,
        key: u64,
    ) -> Rgb {
        let origin = p + ng * (self.eps * side);
        let next = bounces + 1;
        self.frusta.fetch_add(1, Ordering::Relaxed);
        let Some(table) = self.specular.table(spread, bounces) else {
            self.frustum_rays.fetch_add(1, Ordering::Relaxed);
            if axis.dot(ng) * side <= 0.0 {
                return Rgb::BLACK;
            }
            return self.trace_with(origin, axis.normalize(), next, hash_u64(key), true);
        };
        let angle = if self.specular.rotate {
            std::f32::consts::TAU * hash_unit(key, 0x6a09_e667)
        } else {
            0.0
        };
        let frame = Frame::from_normal(axis.normalize()).rotated(angle);
        if self.settings.frustum_visibility == FrustumVisibility::Zbuffer {
            return self.gather_zbuffered(origin, ng, side, &table, frame, next, key);
        }
        let mut sum = Rgb::BLACK;
        let mut rays = 0;
        for &(pixel, local, w) in &table.samples {
            let dir = frame.to_world(local);
            if dir.dot(ng) * side <= 0.0 {
                continue; // blocked by the surface itself
            }
            rays += 1;
            sum += self.trace(origin, dir, next, hash_u64(key ^ (pixel as u64 + 1))) * w;
        }
        self.frustum_rays.fetch_add(rays, Ordering::Relaxed);
        sum
    }

    /// [`Postprocess::gather`] by the paper's z-buffer: the elements the BVH
    /// culls to the frustum drawn into an n x n item buffer in the frame of
    /// `frame` (z along the axis); each pixel then shades what it shows at
    /// the point its centre's ray meets, exactly as a cast ray would.
    #[allow(clippy::too_many_arguments)]
    fn gather_zbuffered(
        &self,
        origin: Vec3,
        ng: Vec3,
        side: f32,
        table: &WeightTable,
        frame: Frame,
        next: u32,
        key: u64,
    ) -> Rgb {
        let n = table.resolution;
        let ext = (table.lobe.half_angle).tan();
        let near = self.eps * 0.01;
        let dir = |x: f32, y: f32| frame.to_world(Vec3::new(x, y, 1.0));
        let corners = [
            dir(-ext, -ext),
            dir(ext, -ext),
            dir(ext, ext),
            dir(-ext, ext),
        ];
        let mut planes = [Vec4::ZERO; 5];
        for k in 0..4 {
            let mut m = corners[k].cross(corners[(k + 1) % 4]);
            if m.dot(frame.n) < 0.0 {
                m = -m;
            }
            planes[k] = m.extend(-m.dot(origin));
        }
        planes[4] = frame.n.extend(-frame.n.dot(origin) - near);
        let mut list = Vec::new();
        self.bvh().cull(&planes, &mut list);
        list.sort_unstable();
        list.dedup();
        let window = Window {
            left: -ext,
            right: ext,
            bottom: -ext,
            top: ext,
            near,
            width: n,
            height: n,
        };
        let mut buf = ItemBuffer::new(n, n);
        let mesh = self.solution.mesh();
        let mut v = [Vec3::ZERO; 4];
        for &e in &list {
            let el = &mesh.elements()[e as usize];
            let k = el.n_vertices();
            for (i, &id) in el.vertex_ids().iter().enumerate() {
                v[i] = frame.to_local(mesh.positions()[id as usize] - origin);
            }
            raster::draw_polygon(&window, &mut buf, &v[..k], e);
        }
        let mut sum = Rgb::BLACK;
        let mut rays = 0;
        for &(pixel, local, w) in &table.samples {
            let d = frame.to_world(local);
            if d.dot(ng) * side <= 0.0 {
                continue;
            }
            rays += 1;
            // Table rows run up from y = -ext, buffer rows down from the top.
            let item = buf.item(pixel % n, n - 1 - pixel / n);
            if item == NO_ITEM {
                sum += self.sky(d) * w;
                continue;
            }
            let el = &self.elements[item as usize];
            let denom = el.normal.dot(d);
            if denom == 0.0 {
                continue;
            }
            let t = el.normal.dot(el.origin - origin) / denom;
            let key = hash_u64(key ^ (pixel as u64 + 1));
            sum += self.shade_hit(item, origin + d * t.max(0.0), d, next, key, false) * w;
        }
        self.frustum_rays.fetch_add(rays, Ordering::Relaxed);
        sum
    }
}
